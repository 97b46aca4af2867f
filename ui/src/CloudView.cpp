#include "peduncle/ui/CloudView.h"

#include <QVTKOpenGLNativeWidget.h>
#include <vtkActor.h>
#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkIdTypeArray.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkMatrix4x4.h>
#include <vtkObjectFactory.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkRenderer.h>
#include <vtkShaderProperty.h>
#include <vtkUniforms.h>
#include <vtkUnsignedCharArray.h>

#include <QCoreApplication>
#include <QMouseEvent>
#include <QPainter>
#include <QTimer>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <mutex>

#include "JobRunner.h"
#include "PointPolyData.h"
#include "peduncle/core/cloud/LabelSchema.h"

namespace peduncle::ui {

namespace {

/// Trackball camera that leaves every key to Qt (VTK's default style would reset the camera on
/// 'r', switch to wireframe on 'w' or quit on 'q'). While a labelling tool is active the left
/// button belongs to the tool and the right button rotates.
class QuietTrackballStyle : public vtkInteractorStyleTrackballCamera {
 public:
  static QuietTrackballStyle* New();
  vtkTypeMacro(QuietTrackballStyle, vtkInteractorStyleTrackballCamera) void OnChar() override {}
  void OnKeyPress() override {}
  void OnKeyRelease() override {}
  void OnLeftButtonDown() override {
    if (!toolActive)
      vtkInteractorStyleTrackballCamera::OnLeftButtonDown();
  }
  void OnLeftButtonUp() override {
    if (!toolActive)
      vtkInteractorStyleTrackballCamera::OnLeftButtonUp();
  }
  void OnRightButtonDown() override {
    if (toolActive)
      vtkInteractorStyleTrackballCamera::OnLeftButtonDown();  // rotate
    else
      vtkInteractorStyleTrackballCamera::OnRightButtonDown();
  }
  void OnRightButtonUp() override {
    if (toolActive)
      vtkInteractorStyleTrackballCamera::OnLeftButtonUp();
    else
      vtkInteractorStyleTrackballCamera::OnRightButtonUp();
  }
  bool toolActive = false;
};
vtkStandardNewMacro(QuietTrackballStyle)

    /// A point's RGB at a third: context without competing with the colours that carry meaning.
    core::Rgb dimmed(const core::Rgb& rgb) {
  return {static_cast<uint8_t>(rgb[0] / 3), static_cast<uint8_t>(rgb[1] / 3),
          static_cast<uint8_t>(rgb[2] / 3)};
}

/// Diverging blue - grey - red map for scores in [-1, 1].
core::Rgb divergingColour(float t) {
  t = std::clamp(t, -1.0f, 1.0f);
  const float grey = 200.0f;
  const float r = t >= 0 ? grey + (220.0f - grey) * t : grey + (40.0f - grey) * -t;
  const float g = t >= 0 ? grey + (40.0f - grey) * t : grey + (90.0f - grey) * -t;
  const float b = t >= 0 ? grey + (30.0f - grey) * t : grey + (230.0f - grey) * -t;
  return {static_cast<uint8_t>(r), static_cast<uint8_t>(g), static_cast<uint8_t>(b)};
}

}  // namespace

/// Draws the brush circle under the cursor and the lasso being drawn, on top of the 3D view
/// without re-rendering it. Transparent to the mouse.
class BrushOverlay : public QWidget {
 public:
  explicit BrushOverlay(QWidget* parent) : QWidget(parent) {
    setAttribute(Qt::WA_TransparentForMouseEvents);
    setAttribute(Qt::WA_NoSystemBackground);
    setAttribute(Qt::WA_TranslucentBackground);
  }
  void setCircle(const QPoint& centre, int radius, bool visible) {
    m_centre = centre;
    m_radius = radius;
    m_circle = visible;
    update();
  }
  void setLasso(const QVector<QPoint>& lasso) {
    m_lasso = lasso;
    update();
  }

 protected:
  void paintEvent(QPaintEvent*) override {
    QPainter p(this);
    p.setRenderHint(QPainter::Antialiasing);
    if (m_circle) {
      p.setPen(QPen(QColor(0, 0, 0, 160), 3));
      p.drawEllipse(m_centre, m_radius, m_radius);
      p.setPen(QPen(QColor(255, 255, 255, 230), 1));
      p.drawEllipse(m_centre, m_radius, m_radius);
    }
    if (m_lasso.size() > 1) {
      p.setPen(QPen(QColor(255, 255, 255, 230), 1, Qt::DashLine));
      p.drawPolygon(m_lasso.data(), m_lasso.size());
    }
  }

 private:
  QPoint m_centre;
  int m_radius = 0;
  bool m_circle = false;
  QVector<QPoint> m_lasso;
};

/// The VTK widget filling the view: it renders, and hands every mouse event to the view's tools
/// after VTK's interactor (camera navigation) saw it. Events do not propagate to the view: the
/// view forwards the events it gets itself (synthesised ones) here.
class CloudView::RenderWidget : public QVTKOpenGLNativeWidget {
 public:
  explicit RenderWidget(CloudView* view) : QVTKOpenGLNativeWidget(view), m_view(view) {
    setAttribute(Qt::WA_NoMousePropagation);
    setMouseTracking(true);
  }

 protected:
  void mousePressEvent(QMouseEvent* event) override {
    QVTKOpenGLNativeWidget::mousePressEvent(event);
    m_view->toolPress(event);
  }
  void mouseMoveEvent(QMouseEvent* event) override {
    QVTKOpenGLNativeWidget::mouseMoveEvent(event);
    m_view->toolMove(event);
  }
  void mouseReleaseEvent(QMouseEvent* event) override {
    QVTKOpenGLNativeWidget::mouseReleaseEvent(event);
    m_view->toolRelease(event);
  }
  void mouseDoubleClickEvent(QMouseEvent* event) override {
    QVTKOpenGLNativeWidget::mouseDoubleClickEvent(event);
    m_view->toolDoubleClick(event);
  }
  void leaveEvent(QEvent* event) override {
    QVTKOpenGLNativeWidget::leaveEvent(event);
    m_view->toolLeave();
  }
  void resizeEvent(QResizeEvent* event) override {
    QVTKOpenGLNativeWidget::resizeEvent(event);
    m_view->viewResized();
  }

 private:
  CloudView* m_view;
};

struct CloudView::Impl {
  /// One shape of the cut overlays and the pepper it belongs to.
  struct CutActor {
    int pepper = 0;
    bool truth = false;
    vtkSmartPointer<vtkActor> actor;
    core::Rgb colour{};
    float lineWidth = 1;
    double opacity = 1;
  };
  std::vector<CutActor> cutActors;
  vtkSmartPointer<vtkActor> annotationMarker;
  RenderWidget* widget = nullptr;
  vtkSmartPointer<vtkRenderer> renderer;
  vtkSmartPointer<vtkActor> actor;
  vtkSmartPointer<vtkPolyData> polyData;
  vtkSmartPointer<vtkUnsignedCharArray> colours;
  vtkSmartPointer<vtkCellArray> allVerts;
  unsigned long depthObserver = 0;
  vtkMTimeType selectorCameraTime = 0;
  /// The open cloud's surface spacing (ScreenSelector::surfaceSpacing), computed on a worker
  /// when the cloud is set; the selector waits for it the first time a tool needs it.
  struct Spacing {
    std::mutex mutex;
    std::vector<float> values;
    bool ready = false;
  };
  std::shared_ptr<Spacing> spacing;
  std::unique_ptr<JobRunner> spacingRunner = std::make_unique<JobRunner>();
  /// A big cloud's visible points of one pose and the brush's projection that found them.
  struct Visible {
    std::mutex mutex;
    bool ready = false;
    std::array<double, 15> pose{};
    uint64_t generation = 0;
    core::ScreenSelector selector;
    std::vector<uint32_t> points;
  };
  std::shared_ptr<Visible> visible;
  std::unique_ptr<JobRunner> visibleRunner = std::make_unique<JobRunner>();
  vtkRenderWindow* renderWindow() const { return widget->renderWindow(); }
};

QSurfaceFormat CloudView::defaultSurfaceFormat() {
  return QVTKOpenGLNativeWidget::defaultFormat();
}

CloudView::CloudView(QWidget* parent) : QWidget(parent), m_impl(std::make_unique<Impl>()) {
  m_impl->widget = new RenderWidget(this);
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  layout->addWidget(m_impl->widget);
  auto window = vtkSmartPointer<vtkGenericOpenGLRenderWindow>::New();
  m_impl->widget->setRenderWindow(window);
  m_impl->renderer = vtkSmartPointer<vtkRenderer>::New();
  m_impl->renderer->SetBackground(0.08, 0.09, 0.11);
  window->AddRenderer(m_impl->renderer);
  auto style = vtkSmartPointer<QuietTrackballStyle>::New();
  window->GetInteractor()->SetInteractorStyle(style);

  m_impl->polyData = vtkSmartPointer<vtkPolyData>::New();
  auto mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
  mapper->SetInputData(m_impl->polyData);
  mapper->SetColorModeToDirectScalars();
  mapper->SetScalarModeToUsePointData();
  mapper->ScalarVisibilityOn();
  m_impl->actor = vtkSmartPointer<vtkActor>::New();
  m_impl->actor->SetMapper(mapper);
  m_impl->actor->GetProperty()->SetPointSize(m_pointSize);
  m_impl->actor->GetProperty()->SetRepresentationToPoints();
  m_impl->actor->GetProperty()->LightingOff();
  m_impl->actor->VisibilityOff();
  m_impl->renderer->AddActor(m_impl->actor);
  setFocusPolicy(Qt::StrongFocus);
  setFocusProxy(m_impl->widget);
  setMouseTracking(true);
  m_overlay = new BrushOverlay(m_impl->widget);
  m_overlay->resize(m_impl->widget->size());
  m_settle = new QTimer(this);
  m_settle->setSingleShot(true);
  m_settle->setInterval(kSettleMs);
  connect(m_settle, &QTimer::timeout, this, &CloudView::startVisiblePoints);
  auto renderStart = vtkSmartPointer<vtkCallbackCommand>::New();
  renderStart->SetClientData(this);
  renderStart->SetCallback([](vtkObject*, unsigned long, void* view, void*) {
    static_cast<CloudView*>(view)->onRenderStart();
  });
  m_impl->renderer->AddObserver(vtkCommand::StartEvent, renderStart);
}

CloudView::~CloudView() = default;

void CloudView::setCloud(std::shared_ptr<const core::LabeledCloud> cloud) {
  cancelStroke();
  m_cloud = std::move(cloud);
  const vtkIdType n = m_cloud ? static_cast<vtkIdType>(m_cloud->size()) : 0;
  m_impl->visibleRunner->abandon();
  m_impl->visible.reset();
  m_settle->stop();
  ++m_viewGeneration;
  m_display.clear();
  m_slot.clear();
  m_movingSample.clear();
  m_displayStill = false;
  if (isBig()) {
    // A uniform sample that does not follow the file's order: point i is taken when its
    // place in a multiplicative permutation of 0..n-1 falls in the first m_movingPoints.
    const auto total = static_cast<uint64_t>(n);
    m_movingSample.reserve(m_movingPoints);
    for (uint64_t i = 0; i < total; ++i)
      if ((i * 2654435761ull) % total < m_movingPoints)
        m_movingSample.push_back(static_cast<uint32_t>(i));
    m_slot.assign(static_cast<std::size_t>(n), -1);
    m_display = m_movingSample;
    for (std::size_t k = 0; k < m_display.size(); ++k)
      m_slot[m_display[k]] = static_cast<int32_t>(k);
    m_impl->colours = detail::setPointGeometry(m_impl->polyData, m_cloud.get(), &m_display);
  } else {
    m_impl->colours = detail::setPointGeometry(m_impl->polyData, m_cloud.get());
  }
  m_impl->allVerts = m_impl->polyData->GetVerts();
  m_impl->actor->SetVisibility(n > 0);
  m_hovered = -1;
  m_highlight.clear();
  m_selectedPepper = 0;
  setCutPoses({});
  setTruthCuts({});
  setAnnotationMarker(std::nullopt);
  m_selectorDirty = true;
  startSurfaceSpacing();
  m_scoreOverlay.clear();
  m_outcomes.clear();
  updateScoreRange();
  if ((m_mode == ColourMode::Score && !hasScores()) || m_mode == ColourMode::Outcome)
    m_mode = ColourMode::Rgb;
  rebuildVisibility();
  refreshColours();
  resetToFirstView();
  renderNow();  // the first frame now, not on the next event-loop turn
}

void CloudView::setColourMode(ColourMode mode) {
  if (mode == m_mode)
    return;
  m_mode = mode;
  refreshColours();
  emit colourModeChanged(mode);
}

void CloudView::setLabelOpacity(float opacity) {
  m_opacity = std::clamp(opacity, 0.0f, 1.0f);
  if (m_mode == ColourMode::LabelsOverRgb)
    refreshColours();
}

void CloudView::setClassVisible(uint32_t label, bool visible) {
  if (visible == isClassVisible(label))
    return;
  if (visible)
    m_hidden.erase(label);
  else
    m_hidden.insert(label);
  rebuildVisibility();
  if (isBig())
    m_settle->start();  // what the hidden points covered is found again
  scheduleRender();
}

void CloudView::rebuildVisibility() {
  m_selectorDirty = true;
  ++m_viewGeneration;
  if (!m_cloud || m_hidden.empty()) {
    m_shown.clear();
    if (m_impl->allVerts && m_impl->polyData->GetVerts() != m_impl->allVerts) {
      m_impl->polyData->SetVerts(m_impl->allVerts);
      m_impl->polyData->Modified();
    }
    return;
  }
  const auto& labels = m_cloud->labels();
  const std::size_t n = labels.size();
  m_shown.assign(n, 1);
  for (std::size_t i = 0; i < n; ++i)
    m_shown[i] = m_hidden.count(labels[i]) == 0;
  // Vertex cells over the points drawn (all, or a big cloud's m_display).
  const std::size_t drawn = m_display.empty() ? n : m_display.size();
  auto pointOf = [&](std::size_t k) { return m_display.empty() ? k : m_display[k]; };
  std::size_t count = 0;
  for (std::size_t k = 0; k < drawn; ++k)
    count += m_shown[pointOf(k)];
  auto offsets = vtkSmartPointer<vtkIdTypeArray>::New();
  offsets->SetNumberOfValues(static_cast<vtkIdType>(count + 1));
  auto connectivity = vtkSmartPointer<vtkIdTypeArray>::New();
  connectivity->SetNumberOfValues(static_cast<vtkIdType>(count));
  vtkIdType* off = offsets->GetPointer(0);
  vtkIdType* con = connectivity->GetPointer(0);
  vtkIdType k = 0;
  for (std::size_t slot = 0; slot < drawn; ++slot)
    if (m_shown[pointOf(slot)]) {
      off[k] = k;
      con[k++] = static_cast<vtkIdType>(slot);
    }
  off[k] = k;
  auto verts = vtkSmartPointer<vtkCellArray>::New();
  verts->SetData(offsets, connectivity);
  m_impl->polyData->SetVerts(verts);
  m_impl->polyData->Modified();
}

bool CloudView::hasScores() const {
  return !m_scoreOverlay.empty() || (m_cloud && m_cloud->hasScores());
}

void CloudView::setScoreOverlay(std::vector<float> scores) {
  m_scoreOverlay = std::move(scores);
  if (m_cloud && !m_scoreOverlay.empty() && m_scoreOverlay.size() != m_cloud->size())
    m_scoreOverlay.clear();
  updateScoreRange();
  if (m_mode == ColourMode::Score)
    refreshColours();
}

void CloudView::setOutcomes(std::vector<uint8_t> outcomes) {
  m_outcomes = std::move(outcomes);
  if (m_mode == ColourMode::Outcome)
    refreshColours();
}

void CloudView::setOutcomeShown(uint8_t code, bool shown) {
  m_outcomeShown[code & 7] = shown;
  if (m_mode == ColourMode::Outcome)
    refreshColours();
}

core::Rgb CloudView::outcomeColour(uint8_t code) {
  switch (code) {
    case kTruePositive:
      return {40, 210, 90};
    case kFalsePositive:
      return {255, 50, 210};
    case kFalseNegative:
      return {255, 160, 0};
    case kTrueNegative:
      return {60, 100, 170};
    default:
      return {128, 128, 128};
  }
}

void CloudView::flyTo(const Eigen::AlignedBox3f& box) {
  if (box.isEmpty())
    return;
  vtkCamera* camera = m_impl->renderer->GetActiveCamera();
  const Eigen::Vector3d centre = box.center().cast<double>();
  const double radius = std::max(0.01, 0.5 * double(box.diagonal().norm()));
  const double angle = camera->GetViewAngle() * 3.14159265358979 / 180.0;
  const double distance = 2.0 * radius / std::tan(0.5 * angle);
  const Eigen::Vector3d from = centre - distance * cameraDirection();
  camera->SetFocalPoint(centre.x(), centre.y(), centre.z());
  camera->SetPosition(from.x(), from.y(), from.z());
  m_impl->renderer->ResetCameraClippingRange();
  scheduleRender();
}

namespace {

// Cut overlays: small hand-built meshes (a disc, an arrow, a polyline, a marker), each one
// actor with a flat colour, drawn over the points.

Eigen::Vector3f anyPerpendicular(const Eigen::Vector3f& n) {
  return n.unitOrthogonal();
}

vtkSmartPointer<vtkPolyData> makePolyData(const std::vector<Eigen::Vector3f>& points,
                                          vtkSmartPointer<vtkCellArray> lines,
                                          vtkSmartPointer<vtkCellArray> polys) {
  auto pts = vtkSmartPointer<vtkPoints>::New();
  pts->SetNumberOfPoints(static_cast<vtkIdType>(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i)
    pts->SetPoint(static_cast<vtkIdType>(i), points[i].x(), points[i].y(), points[i].z());
  auto pd = vtkSmartPointer<vtkPolyData>::New();
  pd->SetPoints(pts);
  if (lines)
    pd->SetLines(lines);
  if (polys)
    pd->SetPolys(polys);
  return pd;
}

/// A filled disc of `radius` at `centre` across `normal`, with its rim as a line.
vtkSmartPointer<vtkPolyData> discData(const Eigen::Vector3f& centre, Eigen::Vector3f normal,
                                      float radius) {
  constexpr int kSegments = 32;
  if (normal.norm() < 1e-6f)
    normal = Eigen::Vector3f::UnitY();
  normal.normalize();
  const Eigen::Vector3f u = anyPerpendicular(normal), v = normal.cross(u);
  std::vector<Eigen::Vector3f> points{centre};
  for (int k = 0; k < kSegments; ++k) {
    const float a = 6.2831853f * float(k) / float(kSegments);
    points.push_back(centre + radius * (std::cos(a) * u + std::sin(a) * v));
  }
  auto polys = vtkSmartPointer<vtkCellArray>::New();
  auto lines = vtkSmartPointer<vtkCellArray>::New();
  lines->InsertNextCell(kSegments + 1);
  for (int k = 0; k < kSegments; ++k) {
    const vtkIdType tri[3] = {0, 1 + k, 1 + (k + 1) % kSegments};
    polys->InsertNextCell(3, tri);
    lines->InsertCellPoint(1 + k);
  }
  lines->InsertCellPoint(1);
  return makePolyData(points, lines, polys);
}

/// An arrow from `from` to `to`: a shaft line and a cone at the tip.
vtkSmartPointer<vtkPolyData> arrowData(const Eigen::Vector3f& from, const Eigen::Vector3f& to) {
  constexpr int kSegments = 12;
  const Eigen::Vector3f d = to - from;
  const float length = d.norm();
  const Eigen::Vector3f dir =
      length > 1e-6f ? Eigen::Vector3f(d / length) : Eigen::Vector3f::UnitZ();
  const Eigen::Vector3f u = anyPerpendicular(dir), v = dir.cross(u);
  const float coneLength = 0.3f * length, coneRadius = 0.1f * length;
  const Eigen::Vector3f base = to - coneLength * dir;
  std::vector<Eigen::Vector3f> points{from, to};
  for (int k = 0; k < kSegments; ++k) {
    const float a = 6.2831853f * float(k) / float(kSegments);
    points.push_back(base + coneRadius * (std::cos(a) * u + std::sin(a) * v));
  }
  auto lines = vtkSmartPointer<vtkCellArray>::New();
  const vtkIdType shaft[2] = {0, 1};
  lines->InsertNextCell(2, shaft);
  auto polys = vtkSmartPointer<vtkCellArray>::New();
  for (int k = 0; k < kSegments; ++k) {
    const vtkIdType tri[3] = {1, 2 + k, 2 + (k + 1) % kSegments};
    polys->InsertNextCell(3, tri);
  }
  return makePolyData(points, lines, polys);
}

vtkSmartPointer<vtkPolyData> polylineData(const std::vector<Eigen::Vector3f>& line) {
  auto lines = vtkSmartPointer<vtkCellArray>::New();
  lines->InsertNextCell(static_cast<vtkIdType>(line.size()));
  for (std::size_t i = 0; i < line.size(); ++i)
    lines->InsertCellPoint(static_cast<vtkIdType>(i));
  return makePolyData(line, lines, nullptr);
}

/// An octahedron of half-size `size` at `centre`.
vtkSmartPointer<vtkPolyData> markerData(const Eigen::Vector3f& centre, float size) {
  std::vector<Eigen::Vector3f> points;
  for (int axis = 0; axis < 3; ++axis)
    for (const float sign : {1.0f, -1.0f}) {
      Eigen::Vector3f p = centre;
      p[axis] += sign * size;
      points.push_back(p);
    }
  // Vertices: 0 +x, 1 -x, 2 +y, 3 -y, 4 +z, 5 -z.
  auto polys = vtkSmartPointer<vtkCellArray>::New();
  for (const vtkIdType x : {0, 1})
    for (const vtkIdType y : {2, 3})
      for (const vtkIdType z : {4, 5}) {
        const vtkIdType tri[3] = {x, y, z};
        polys->InsertNextCell(3, tri);
      }
  return makePolyData(points, nullptr, polys);
}

vtkSmartPointer<vtkActor> overlayActor(vtkSmartPointer<vtkPolyData> data) {
  auto mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
  mapper->SetInputData(data);
  mapper->ScalarVisibilityOff();
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->LightingOff();
  actor->PickableOff();
  return actor;
}

constexpr float kDiscRadius = 0.008f;     ///< about a stalk's width and a half, metres
constexpr float kArrowLength = 0.04f;     ///< approach arrow, ends at the cut point
constexpr float kMarkerSize = 0.006f;     ///< non-ok peppers, at the fruit centre
const core::Rgb kCutColour{0, 230, 255};  ///< cyan: not a label colour
const core::Rgb kApproachColour{255, 120, 255};
const core::Rgb kNoCutColour{170, 170, 255};
const core::Rgb kTruthColour{120, 255, 120};
const core::Rgb kAnnotationColour{255, 255, 255};

}  // namespace

core::Rgb CloudView::cutColour() {
  return kCutColour;
}

core::Rgb CloudView::truthColour() {
  return kTruthColour;
}

void CloudView::setCutPoses(const std::vector<core::PepperPose>& poses) {
  auto& actors = m_impl->cutActors;
  for (auto it = actors.begin(); it != actors.end();) {
    if (!it->truth) {
      m_impl->renderer->RemoveActor(it->actor);
      it = actors.erase(it);
    } else {
      ++it;
    }
  }
  m_anchors.clear();
  auto add = [&](int id, vtkSmartPointer<vtkPolyData> shape, const core::Rgb& colour, float width,
                 double opacity) {
    Impl::CutActor a;
    a.pepper = id;
    a.actor = overlayActor(std::move(shape));
    a.colour = colour;
    a.lineWidth = width;
    a.opacity = opacity;
    m_impl->renderer->AddActor(a.actor);
    actors.push_back(std::move(a));
  };
  for (const auto& p : poses) {
    Eigen::AlignedBox3f box;
    box.extend(p.fruitCentre - Eigen::Vector3f::Constant(std::max(0.01f, p.fruitRadius)));
    box.extend(p.fruitCentre + Eigen::Vector3f::Constant(std::max(0.01f, p.fruitRadius)));
    if (p.status == core::CutStatus::Ok) {
      add(p.id, discData(p.cutPoint, p.axis, kDiscRadius), kCutColour, 2, 0.55);
      add(p.id, arrowData(p.cutPoint - kArrowLength * p.approach, p.cutPoint), kApproachColour, 3,
          1);
      if (p.centreline.size() >= 2)
        add(p.id, polylineData(p.centreline), kCutColour, 3, 1);
      box.extend(p.cutPoint + Eigen::Vector3f::Constant(0.01f));
      box.extend(p.cutPoint - Eigen::Vector3f::Constant(0.01f));
      m_anchors.push_back({p.id, p.cutPoint, box});
    } else {
      add(p.id, markerData(p.fruitCentre, kMarkerSize), kNoCutColour, 1, 1);
      m_anchors.push_back({p.id, p.fruitCentre, box});
    }
  }
  restyleCutActors();
}

void CloudView::setTruthCuts(const std::vector<core::PepperTruth>& truth) {
  m_truthCuts = truth;
  m_cutDrag = 0;
  m_cutDragPoint = -1;
  rebuildTruthActors();
}

int CloudView::truthCutAt(const QPoint& pos) const {
  int best = 0;
  double bestDistance = std::numeric_limits<double>::max();
  for (const auto& t : m_truthCuts) {
    if (t.cutAxis.norm() < 1e-6f)
      continue;
    const QPoint centre = projectPoint(t.cutPoint);
    if (centre.x() < 0)
      continue;
    // The disc's radius on screen, seen from here (at least a few pixels to aim at).
    const QPoint rim =
        projectPoint(t.cutPoint + kDiscRadius * t.cutAxis.normalized().unitOrthogonal());
    const double radius =
        rim.x() < 0 ? 0.0 : std::hypot(double(rim.x() - centre.x()), double(rim.y() - centre.y()));
    const double d = std::hypot(double(pos.x() - centre.x()), double(pos.y() - centre.y()));
    if (d <= std::max(10.0, radius) && d < bestDistance) {
      bestDistance = d;
      best = t.id;
    }
  }
  return best;
}

void CloudView::rebuildTruthActors() {
  const auto& truth = m_truthCuts;
  auto& actors = m_impl->cutActors;
  for (auto it = actors.begin(); it != actors.end();) {
    if (it->truth) {
      m_impl->renderer->RemoveActor(it->actor);
      it = actors.erase(it);
    } else {
      ++it;
    }
  }
  for (const auto& t : truth) {
    auto add = [&](vtkSmartPointer<vtkPolyData> shape, float width, double opacity) {
      Impl::CutActor a;
      a.pepper = -t.id;  // truth ids are not pose ids: never selected with them
      a.truth = true;
      a.actor = overlayActor(std::move(shape));
      a.colour = kTruthColour;
      a.lineWidth = width;
      a.opacity = opacity;
      m_impl->renderer->AddActor(a.actor);
      actors.push_back(std::move(a));
    };
    if (t.centreline.size() >= 2)
      add(polylineData(t.centreline), 2, 1);
    if (t.cutAxis.norm() > 1e-6f)
      add(discData(t.cutPoint, t.cutAxis, kDiscRadius), 2, 0.35);
  }
  restyleCutActors();
}

void CloudView::setSelectedPepper(int id) {
  m_selectedPepper = id;
  restyleCutActors();
}

void CloudView::restyleCutActors() {
  for (auto& a : m_impl->cutActors) {
    const bool selected = !a.truth && a.pepper == m_selectedPepper && m_selectedPepper != 0;
    const bool dim = !a.truth && m_selectedPepper != 0 && !selected;
    double rgb[3];
    for (int k = 0; k < 3; ++k) {
      const double c = a.colour[k] / 255.0;
      rgb[k] = selected ? 0.5 * c + 0.5 : dim ? 0.6 * c : c;  // towards white when selected
    }
    vtkProperty* prop = a.actor->GetProperty();
    prop->SetColor(rgb);
    prop->SetLineWidth(selected ? 2.0f * a.lineWidth : a.lineWidth);
    prop->SetOpacity(selected ? std::min(1.0, a.opacity + 0.25) : a.opacity);
  }
  scheduleRender();
}

bool CloudView::flyToPepper(int id) {
  for (const auto& a : m_anchors)
    if (a.id == id) {
      flyTo(a.box);
      return true;
    }
  return false;
}

int CloudView::pepperAt(const QPoint& pos) const {
  int best = 0;
  double bestDistance = 14.0;  // pixels
  for (const auto& a : m_anchors) {
    const QPoint q = projectPoint(a.point);
    if (q.x() < 0)
      continue;
    const double d = std::hypot(double(q.x() - pos.x()), double(q.y() - pos.y()));
    if (d < bestDistance) {
      bestDistance = d;
      best = a.id;
    }
  }
  return best;
}

int CloudView::poseActorCount() const {
  return static_cast<int>(std::count_if(m_impl->cutActors.begin(), m_impl->cutActors.end(),
                                        [](const Impl::CutActor& a) { return !a.truth; }));
}

int CloudView::truthActorCount() const {
  return static_cast<int>(m_impl->cutActors.size()) - poseActorCount();
}

void CloudView::setAnnotationMarker(std::optional<Eigen::Vector3f> point) {
  if (m_impl->annotationMarker) {
    m_impl->renderer->RemoveActor(m_impl->annotationMarker);
    m_impl->annotationMarker = nullptr;
  }
  if (point) {
    m_impl->annotationMarker = overlayActor(markerData(*point, 0.003f));
    m_impl->annotationMarker->GetProperty()->SetColor(
        kAnnotationColour[0] / 255.0, kAnnotationColour[1] / 255.0, kAnnotationColour[2] / 255.0);
    m_impl->renderer->AddActor(m_impl->annotationMarker);
  }
  scheduleRender();
}

bool CloudView::hasAnnotationMarker() const {
  return m_impl->annotationMarker != nullptr;
}

void CloudView::updateScoreRange() {
  m_scoreScale = 1.0f;
  const std::vector<float>* source = !m_scoreOverlay.empty()           ? &m_scoreOverlay
                                     : m_cloud && m_cloud->hasScores() ? &m_cloud->scores()
                                                                       : nullptr;
  if (!source)
    return;
  // Symmetric around the decision boundary, at the 98th percentile of |score|.
  std::vector<float> magnitude;
  magnitude.reserve(source->size());
  for (float s : *source)
    if (std::isfinite(s))
      magnitude.push_back(std::abs(s));
  if (magnitude.empty())
    return;
  const std::size_t k = std::min(magnitude.size() - 1, magnitude.size() * 98 / 100);
  std::nth_element(magnitude.begin(), magnitude.begin() + static_cast<std::ptrdiff_t>(k),
                   magnitude.end());
  const float m = std::max(magnitude[k], 1e-6f);
  m_scoreScale = m;
}

void CloudView::setSchema(std::shared_ptr<const core::LabelSchema> schema) {
  m_schema = std::move(schema);
  if (m_cloud)
    refreshColours();
}

core::Rgb CloudView::colourFor(std::size_t i, uint32_t label) const {
  const core::Rgb& rgb = m_cloud->colours()[i];
  const core::LabelClass* c = m_schema->find(label);
  static const core::Rgb kUnknown{255, 0, 255};
  switch (m_mode) {
    case ColourMode::Rgb:
      return rgb;
    case ColourMode::Labels:
      return c ? c->colour : kUnknown;
    case ColourMode::LabelsOverRgb: {
      if (label == core::kUnlabelled)
        return rgb;
      const core::Rgb& lc = c ? c->colour : kUnknown;
      core::Rgb out;
      for (int k = 0; k < 3; ++k)
        out[k] = static_cast<uint8_t>(std::lround(rgb[k] * (1.0f - m_opacity) + lc[k] * m_opacity));
      return out;
    }
    case ColourMode::Score: {
      const float s = !m_scoreOverlay.empty() ? m_scoreOverlay[i]
                      : m_cloud->hasScores()  ? m_cloud->scores()[i]
                                              : std::numeric_limits<float>::quiet_NaN();
      if (!std::isfinite(s))
        return dimmed(rgb);
      return divergingColour(s / m_scoreScale);
    }
    case ColourMode::Outcome: {
      const uint8_t code = i < m_outcomes.size() ? m_outcomes[i] : uint8_t(kOutcomeNone);
      if (code == kOutcomeNone || !m_outcomeShown[code & 7])
        return dimmed(rgb);
      return outcomeColour(code);
    }
  }
  return rgb;
}

void CloudView::writeColour(std::size_t i, const core::Rgb& c) {
  if (!m_slot.empty()) {
    const int32_t k = m_slot[i];  // a big cloud: only the points drawn have a colour
    if (k >= 0)
      writeSlot(static_cast<std::size_t>(k), c);
    return;
  }
  writeSlot(i, c);
}

void CloudView::writeSlot(std::size_t k, const core::Rgb& c) {
  unsigned char* out = m_impl->colours->GetPointer(0) + 3 * k;
  out[0] = c[0];
  out[1] = c[1];
  out[2] = c[2];
}

void CloudView::refreshColours() {
  if (!m_cloud || !m_impl->colours) {
    scheduleRender();
    return;
  }
  const std::size_t n = m_cloud->size();
  if (!m_display.empty()) {
    const auto& labels = m_cloud->labels();
    for (std::size_t k = 0; k < m_display.size(); ++k)
      writeSlot(k, colourFor(m_display[k], labels[m_display[k]]));
  } else if (m_mode == ColourMode::Rgb) {
    std::memcpy(m_impl->colours->GetPointer(0), m_cloud->colours().data(), 3 * n);
  } else {
    const auto& labels = m_cloud->labels();
    for (std::size_t i = 0; i < n; ++i)
      writeColour(i, colourFor(i, labels[i]));
  }
  m_impl->colours->Modified();  // in place: the mapper re-uploads colours only
  scheduleRender();
}

void CloudView::refreshColours(const std::vector<uint32_t>& indices) {
  if (!m_cloud || !m_impl->colours)
    return;
  const auto& labels = m_cloud->labels();
  const std::size_t n = m_cloud->size();
  for (uint32_t i : indices)
    if (i < n)
      writeColour(i, colourFor(i, labels[i]));
  m_impl->colours->Modified();
  // A label change can move points into or out of a hidden class.
  if (!m_hidden.empty())
    rebuildVisibility();
  scheduleRender();
}

void CloudView::setHighlight(std::vector<uint32_t> indices, const core::Rgb& colour) {
  refreshColours(m_highlight);
  m_highlight = std::move(indices);
  m_highlightColour = colour;
  if (!m_highlight.empty())
    showPreview(m_highlight, colour);
}

void CloudView::showPreview(const std::vector<uint32_t>& indices, const core::Rgb& colour) {
  if (!m_cloud || !m_impl->colours)
    return;
  const std::size_t n = m_cloud->size();
  for (uint32_t i : indices)
    if (i < n)
      writeColour(i, colour);
  m_impl->colours->Modified();
  scheduleRender();
}

void CloudView::setPointSize(float size) {
  m_pointSize = std::clamp(size, 1.0f, 20.0f);
  m_impl->actor->GetProperty()->SetPointSize(m_pointSize);
  m_selectorDirty = true;
  ++m_viewGeneration;
  scheduleRender();
}

void CloudView::resetToFirstView() {
  vtkCamera* camera = m_impl->renderer->GetActiveCamera();
  const QSize size = m_impl->widget->size();
  const double aspect = size.height() > 0 ? double(size.width()) / double(size.height()) : 1.0;
  m_firstView = m_cloud ? core::firstViewOf(*m_cloud, aspect) : core::FirstView{};
  const core::FirstView& v = m_firstView;
  camera->SetPosition(v.position.x(), v.position.y(), v.position.z());
  camera->SetFocalPoint(v.focalPoint.x(), v.focalPoint.y(), v.focalPoint.z());
  camera->SetViewUp(v.viewUp.x(), v.viewUp.y(), v.viewUp.z());
  camera->SetViewAngle(v.viewAngle);
  m_impl->renderer->ResetCameraClippingRange();
  scheduleRender();
}

void CloudView::setStandardView(StandardView view) {
  if (!m_cloud || m_cloud->empty())
    return;
  const Eigen::Matrix3f r = m_cloud->sensorPose().orientation.toRotationMatrix();
  Eigen::Vector3f direction = r * Eigen::Vector3f::UnitZ();
  Eigen::Vector3f up = r * -Eigen::Vector3f::UnitY();
  switch (view) {
    case StandardView::Front:
      break;
    case StandardView::Top:  // looking down: the sensor's "down" is +y
      direction = r * Eigen::Vector3f::UnitY();
      up = r * Eigen::Vector3f::UnitZ();
      break;
    case StandardView::Side:  // from the sensor's right, looking left
      direction = r * -Eigen::Vector3f::UnitX();
      up = r * -Eigen::Vector3f::UnitY();
      break;
  }
  const Eigen::Vector3f centre = m_cloud->bounds().center();
  const Eigen::Vector3f from = centre - direction;
  vtkCamera* camera = m_impl->renderer->GetActiveCamera();
  camera->SetFocalPoint(centre.x(), centre.y(), centre.z());
  camera->SetPosition(from.x(), from.y(), from.z());
  camera->SetViewUp(up.x(), up.y(), up.z());
  m_impl->renderer->ResetCamera();  // keeps the direction, fits the cloud
  scheduleRender();
}

void CloudView::focusOnPoint(uint32_t index) {
  if (!m_cloud || index >= m_cloud->size())
    return;
  vtkCamera* camera = m_impl->renderer->GetActiveCamera();
  const Eigen::Vector3d p = m_cloud->positions()[index].cast<double>();
  const Eigen::Vector3d eye = cameraPosition(), dir = cameraDirection();
  const double depth = std::max(1e-3, (p - eye).dot(dir));
  const Eigen::Vector3d from = p - depth * dir;
  camera->SetFocalPoint(p.x(), p.y(), p.z());
  camera->SetPosition(from.x(), from.y(), from.z());
  m_impl->renderer->ResetCameraClippingRange();
  scheduleRender();
}

namespace {

// Depth shading in the fragment shader: points darken with their linear depth between the
// near and far clipping planes (which ResetCameraClippingRange fits to the cloud), so that
// overlapping surfaces separate without any work on the CPU. VTK's eye-dome lighting pass was
// tried first: on clouds as sparse as fused pepper scans it darkens nearly every point.
const char* kDepthShading = R"(//VTK::Light::Impl
  {
    float zNdc = 2.0 * gl_FragCoord.z - 1.0;
    float linear = (2.0 * depthNear * depthFar) /
                   (depthFar + depthNear - zNdc * (depthFar - depthNear));
    float t = clamp((linear - depthNear) / max(depthFar - depthNear, 1e-6), 0.0, 1.0);
    gl_FragData[0].rgb *= mix(1.0, 0.25, t);
  }
)";

void updateDepthUniforms(vtkObject* caller, unsigned long, void* clientData, void*) {
  auto* renderer = static_cast<vtkRenderer*>(caller);
  auto* actor = static_cast<vtkActor*>(clientData);
  double range[2];
  renderer->GetActiveCamera()->GetClippingRange(range);
  vtkUniforms* u = actor->GetShaderProperty()->GetFragmentCustomUniforms();
  u->SetUniformf("depthNear", static_cast<float>(range[0]));
  u->SetUniformf("depthFar", static_cast<float>(range[1]));
}

}  // namespace

void CloudView::setEyeDomeLighting(bool on) {
  if (on == m_edl)
    return;
  m_edl = on;
  vtkShaderProperty* shader = m_impl->actor->GetShaderProperty();
  if (on) {
    auto callback = vtkSmartPointer<vtkCallbackCommand>::New();
    callback->SetCallback(updateDepthUniforms);
    callback->SetClientData(m_impl->actor.Get());
    m_impl->depthObserver = m_impl->renderer->AddObserver(vtkCommand::StartEvent, callback);
    updateDepthUniforms(m_impl->renderer, 0, m_impl->actor.Get(), nullptr);
    shader->AddFragmentShaderReplacement("//VTK::Light::Impl", true, kDepthShading, false);
  } else {
    m_impl->renderer->RemoveObserver(m_impl->depthObserver);
    shader->ClearAllFragmentShaderReplacements();
  }
  scheduleRender();
}

void CloudView::setTool(Tool tool) {
  if (tool == m_tool)
    return;
  cancelStroke();
  m_tool = tool;
  auto* style = QuietTrackballStyle::SafeDownCast(
      m_impl->renderWindow()->GetInteractor()->GetInteractorStyle());
  if (style)
    style->toolActive = tool != Tool::Navigate;
  m_overlay->setCircle(m_lastPos, m_brushRadius, tool == Tool::Brush && underMouse());
  setCursor(tool == Tool::Navigate ? Qt::ArrowCursor : Qt::CrossCursor);
  emit toolChanged(tool);
}

void CloudView::setBrushRadius(int pixels) {
  pixels = std::clamp(pixels, 1, 400);
  if (pixels == m_brushRadius)
    return;
  m_brushRadius = pixels;
  m_overlay->setCircle(m_lastPos, m_brushRadius, m_tool == Tool::Brush && underMouse());
  emit brushRadiusChanged(pixels);
}

bool CloudView::toolUsesLeftButton() const {
  return m_tool != Tool::Navigate && m_cloud && !m_cloud->empty();
}

Eigen::Matrix4f CloudView::viewProjection() const {
  const double aspect = height() > 0 ? double(width()) / double(height()) : 1.0;
  vtkMatrix4x4* m =
      m_impl->renderer->GetActiveCamera()->GetCompositeProjectionTransformMatrix(aspect, -1, 1);
  Eigen::Matrix4f out;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      out(r, c) = static_cast<float>(m->GetElement(r, c));
  return out;
}

void CloudView::startSurfaceSpacing() {
  m_selector.setSpacing(std::shared_ptr<const std::vector<float>>{});
  auto slot = std::make_shared<Impl::Spacing>();
  m_impl->spacing = slot;
  if (!m_cloud || m_cloud->empty()) {
    m_impl->spacingRunner->abandon();
    return;
  }
  std::shared_ptr<const core::LabeledCloud> cloud = m_cloud;
  m_impl->spacingRunner->start(
      [cloud, slot](JobRunner::Context& context) {
        auto values =
            core::ScreenSelector::surfaceSpacing(cloud->positions(), 4, 8.0f, context.progress());
        if (context.cancelled())
          return false;
        const std::lock_guard<std::mutex> lock(slot->mutex);
        slot->values = std::move(values);
        slot->ready = true;
        return true;
      },
      [this](bool) { takeSurfaceSpacing(); });
}

void CloudView::takeSurfaceSpacing() {
  const auto slot = m_impl->spacing;
  if (!slot)
    return;
  const std::lock_guard<std::mutex> lock(slot->mutex);
  if (!slot->ready)
    return;
  m_selector.setSpacing(std::move(slot->values));
  m_impl->spacing.reset();
  m_selectorDirty = true;
  ++m_viewGeneration;  // a big cloud's visible points are found again, with the spacing
  if (isBig())
    m_settle->start();
}

const core::ScreenSelector& CloudView::selector() {
  return updatedSelector(true);
}

const core::ScreenSelector& CloudView::updatedSelector(bool waitForSpacing) {
  if (m_impl->spacing && waitForSpacing && !isBig()) {
    // A brush must not reach through a surface's gaps: wait for the spacing (once per cloud).
    // Not on a big cloud, whose spacing takes long enough (13-27 s at 20M points on 2 cores) to
    // look like a hang: its tools splat by the point size until it arrives.
    m_impl->spacingRunner->wait();
  }
  takeSurfaceSpacing();
  vtkCamera* camera = m_impl->renderer->GetActiveCamera();
  if (isBig()) {
    // A big cloud's projection comes with its visible points: wait for the one on its way.
    const auto pose = poseKey();
    if (visiblePointsOnTheirWay(pose)) {
      m_impl->visibleRunner->wait();
      takeVisiblePoints();
    }
    if (!m_selectorDirty && m_selectorPose == pose)
      return m_selector;
    m_selectorPose = pose;
  }
  if (m_selectorDirty || camera->GetMTime() != m_impl->selectorCameraTime ||
      size() != m_selectorSize) {
    static const std::vector<Eigen::Vector3f> kNone;
    const auto& positions = m_cloud ? m_cloud->positions() : kNone;
    m_selector.setView(positions, viewProjection(), width(), height(), splatRadius(),
                       depthTolerance(), m_shown.empty() ? nullptr : &m_shown);
    m_impl->selectorCameraTime = camera->GetMTime();
    m_selectorSize = size();
    m_selectorDirty = false;
  }
  return m_selector;
}

int64_t CloudView::pointAt(const QPoint& pos) {
  if (!m_cloud || m_cloud->empty())
    return -1;
  // Hovering on a big cloud does not wait for its projection: it comes when the camera stops.
  if (isBig() && m_tool == Tool::Navigate && (m_selectorDirty || m_selectorPose != poseKey()))
    return -1;
  // Hovering in navigation does not wait for the surface spacing; the tools do.
  return updatedSelector(m_tool != Tool::Navigate)
      .pick(float(pos.x()) + 0.5f, float(pos.y()) + 0.5f, 4.0f);
}

std::vector<uint32_t> CloudView::brushSelection(const QPoint& pos) {
  if (!m_cloud || m_cloud->empty())
    return {};
  return selector().selectCircle(float(pos.x()) + 0.5f, float(pos.y()) + 0.5f, float(m_brushRadius),
                                 m_paintThrough);
}

core::Rgb CloudView::strokeColour(std::size_t i) const {
  const auto* cls = m_schema->find(m_paintLabel);
  if (m_mode == ColourMode::Rgb && cls && m_paintLabel != core::kUnlabelled) {
    // Plain RGB shows no labels: preview the stroke half blended so it can be seen.
    const core::Rgb& rgb = m_cloud->colours()[i];
    core::Rgb c;
    for (int k = 0; k < 3; ++k)
      c[k] = static_cast<uint8_t>((rgb[k] + cls->colour[k]) / 2);
    return c;
  }
  return colourFor(i, m_paintLabel);
}

void CloudView::takeIntoStroke(const std::vector<uint32_t>& indices) {
  const auto& labels = m_cloud->labels();
  bool any = false;
  for (uint32_t i : indices) {
    if (m_strokeMark[i] || m_locked.count(labels[i]))
      continue;
    m_strokeMark[i] = 1;
    m_strokeIndices.push_back(i);
    any = true;
    writeColour(i, strokeColour(i));
  }
  if (any) {
    m_impl->colours->Modified();
    scheduleRender();
  }
}

void CloudView::brushAt(const QPoint& pos) {
  takeIntoStroke(brushSelection(pos));
}

void CloudView::brushAlong(const QPoint& from, const QPoint& to) {
  // Fast drags skip pixels between events: stamp along the segment at half-radius steps.
  const QPoint d = to - from;
  const double length = std::hypot(d.x(), d.y());
  const int steps =
      std::max(1, static_cast<int>(std::ceil(length / std::max(1.0, m_brushRadius * 0.5))));
  for (int s = 1; s <= steps; ++s)
    brushAt(from + d * (double(s) / steps));
}

bool CloudView::cancelStroke() {
  if (!m_stroking)
    return false;
  m_stroking = false;
  const std::vector<uint32_t> undo = std::move(m_strokeIndices);
  m_strokeIndices.clear();
  m_strokeMark.clear();
  m_lasso.clear();
  m_overlay->setLasso(m_lasso);
  refreshColours(undo);
  return true;
}

// Events sent to the view itself (not to the widget inside it) go the same way as real ones.
void CloudView::mousePressEvent(QMouseEvent* event) {
  QCoreApplication::sendEvent(m_impl->widget, event);
}

void CloudView::mouseMoveEvent(QMouseEvent* event) {
  QCoreApplication::sendEvent(m_impl->widget, event);
}

void CloudView::mouseReleaseEvent(QMouseEvent* event) {
  QCoreApplication::sendEvent(m_impl->widget, event);
}

void CloudView::mouseDoubleClickEvent(QMouseEvent* event) {
  QCoreApplication::sendEvent(m_impl->widget, event);
}

void CloudView::leaveEvent(QEvent* event) {
  QWidget::leaveEvent(event);
  toolLeave();
}

void CloudView::toolPress(QMouseEvent* event) {
  m_navigatePress = event->button() == Qt::LeftButton && m_tool == Tool::Navigate;
  m_pressPos = event->pos();
  if (event->button() != Qt::LeftButton || !toolUsesLeftButton())
    return;
  m_lastPos = event->pos();
  if (m_tool == Tool::AnnotateCut && m_cloud && !m_cloud->empty()) {
    // On a true cut's disc: drag it (a click without moving still picks the point under it).
    m_cutDrag = truthCutAt(event->pos());
    m_cutDragPoint = -1;
    if (m_cutDrag != 0)
      return;
  }
  if (m_tool == Tool::RegionGrow || m_tool == Tool::AnnotateCut) {
    const int64_t picked = pointAt(event->pos());
    if (picked >= 0 && m_tool == Tool::RegionGrow)
      emit seedPicked(static_cast<uint32_t>(picked));
    if (picked >= 0 && m_tool == Tool::AnnotateCut)
      emit cutPointPicked(static_cast<uint32_t>(picked));
    return;
  }
  m_stroking = true;
  m_strokeMark.assign(m_cloud->size(), 0);
  m_strokeIndices.clear();
  if (m_tool == Tool::Brush) {
    brushAt(event->pos());
  } else {
    m_lasso = {event->pos()};
    m_overlay->setLasso(m_lasso);
  }
}

void CloudView::toolMove(QMouseEvent* event) {
  const QPoint pos = event->pos();
  if (m_cutDrag != 0 && (event->buttons() & Qt::LeftButton)) {
    // The disc follows the visible point nearest the cursor (within 16 px, so it glides along
    // a sparse stalk seen close up; over empty space it waits).
    if ((pos - m_pressPos).manhattanLength() > 3 || m_cutDragPoint >= 0) {
      const int64_t at = selector().pick(float(pos.x()) + 0.5f, float(pos.y()) + 0.5f, 16.0f);
      if (at >= 0 && at != m_cutDragPoint) {
        m_cutDragPoint = at;
        for (auto& t : m_truthCuts)
          if (t.id == m_cutDrag)
            t.cutPoint = m_cloud->positions()[static_cast<std::size_t>(at)];
        rebuildTruthActors();
      }
    }
    m_lastPos = pos;
    return;
  }
  if (m_stroking && m_tool == Tool::Brush) {
    brushAlong(m_lastPos, pos);
  } else if (m_stroking && m_tool == Tool::Lasso) {
    if ((pos - m_lasso.back()).manhattanLength() >= 2) {
      m_lasso.push_back(pos);
      m_overlay->setLasso(m_lasso);
    }
  } else if (event->buttons() == Qt::NoButton) {
    const int64_t hovered = pointAt(pos);
    if (hovered != m_hovered) {
      m_hovered = hovered;
      emit hoveredPoint(hovered);
    }
  }
  m_lastPos = pos;
  if (m_tool == Tool::Brush)
    m_overlay->setCircle(pos, m_brushRadius, true);
}

void CloudView::toolRelease(QMouseEvent* event) {
  if (event->button() == Qt::LeftButton && m_navigatePress && m_tool == Tool::Navigate) {
    m_navigatePress = false;
    // A click, not a rotation: select the pepper under it.
    if ((event->pos() - m_pressPos).manhattanLength() <= 3)
      if (const int id = pepperAt(event->pos()); id != 0)
        emit pepperClicked(id);
    return;
  }
  if (event->button() == Qt::LeftButton && m_cutDrag != 0) {
    const int id = m_cutDrag;
    const int64_t moved = m_cutDragPoint;
    m_cutDrag = 0;
    m_cutDragPoint = -1;
    if (moved >= 0) {
      emit truthCutDragged(id, static_cast<uint32_t>(moved));
    } else if (const int64_t picked = pointAt(event->pos()); picked >= 0) {
      emit cutPointPicked(static_cast<uint32_t>(picked));  // a click on the disc
    }
    return;
  }
  if (event->button() != Qt::LeftButton || !m_stroking)
    return;
  if (m_tool == Tool::Lasso) {
    std::vector<Eigen::Vector2f> polygon;
    for (const QPoint& p : m_lasso)
      polygon.emplace_back(float(p.x()) + 0.5f, float(p.y()) + 0.5f);
    m_lasso.clear();
    m_overlay->setLasso(m_lasso);
    if (polygon.size() >= 3)
      takeIntoStroke(selector().selectPolygon(polygon, m_paintThrough));
  }
  m_stroking = false;
  std::vector<uint32_t> stroke = std::move(m_strokeIndices);
  m_strokeIndices.clear();
  m_strokeMark.clear();
  std::sort(stroke.begin(), stroke.end());
  if (!stroke.empty())
    emit strokeFinished(stroke);
}

void CloudView::toolDoubleClick(QMouseEvent* event) {
  if (event->button() != Qt::LeftButton || m_tool != Tool::Navigate)
    return;
  const int64_t i = pointAt(event->pos());
  if (i >= 0)
    focusOnPoint(static_cast<uint32_t>(i));
}

void CloudView::toolLeave() {
  m_overlay->setCircle(m_lastPos, m_brushRadius, false);
  if (m_hovered != -1) {
    m_hovered = -1;
    emit hoveredPoint(-1);
  }
}

void CloudView::viewResized() {
  m_overlay->resize(m_impl->widget->size());
  m_selectorDirty = true;
}

Eigen::Vector3d CloudView::cameraPosition() const {
  double p[3];
  m_impl->renderer->GetActiveCamera()->GetPosition(p);
  return {p[0], p[1], p[2]};
}

Eigen::Vector3d CloudView::cameraDirection() const {
  double d[3];
  m_impl->renderer->GetActiveCamera()->GetDirectionOfProjection(d);
  return {d[0], d[1], d[2]};
}

Eigen::Vector3d CloudView::cameraViewUp() const {
  double u[3];
  m_impl->renderer->GetActiveCamera()->GetViewUp(u);
  return {u[0], u[1], u[2]};
}

QPoint CloudView::projectPoint(const Eigen::Vector3f& p) const {
  const Eigen::Vector4f c = viewProjection() * p.homogeneous();
  if (c.w() <= 1e-9f)
    return {-1, -1};
  const float x = (c.x() / c.w() * 0.5f + 0.5f) * float(width());
  const float y = (0.5f - c.y() / c.w() * 0.5f) * float(height());
  if (x < 0 || y < 0 || x >= float(width()) || y >= float(height()))
    return {-1, -1};
  return {static_cast<int>(x), static_cast<int>(y)};
}

void CloudView::scheduleRender() {
  // Coalesce: several colour or camera changes in one event-loop turn cost one frame.
  if (m_renderPending)
    return;
  m_renderPending = true;
  QTimer::singleShot(0, this, [this] { renderNow(); });
}

void CloudView::renderNow() {
  m_renderPending = false;
  m_impl->renderer->ResetCameraClippingRange();
  if (m_impl->renderWindow())
    m_impl->renderWindow()->Render();
}

void CloudView::orbit(double degrees) {
  m_impl->renderer->GetActiveCamera()->Azimuth(degrees);
}

QImage CloudView::grabFramebuffer() {
  return m_impl->widget->grabFramebuffer();
}

int CloudView::splatRadius() const {
  // Points are drawn as squares of pointSize device pixels; splat the z-buffer alike.
  return std::max(1, static_cast<int>(std::lround(m_pointSize / devicePixelRatioF() / 2.0)));
}

float CloudView::depthTolerance() const {
  // A small share of the viewing distance (a surface, not what lies behind).
  return static_cast<float>(
      std::max(0.001, 0.006 * m_impl->renderer->GetActiveCamera()->GetDistance()));
}

bool CloudView::visiblePointsOnTheirWay(const std::array<double, 15>& pose) const {
  return m_impl->visible && m_impl->visible->pose == pose &&
         m_impl->visible->generation == m_viewGeneration;
}

bool CloudView::isBig() const {
  return m_cloud && m_cloud->size() > m_fullDrawLimit;
}

std::size_t CloudView::drawnPoints() const {
  return m_impl->polyData->GetNumberOfVerts();
}

bool CloudView::showsVisiblePoints() const {
  return !isBig() ||
         (m_displayStill && m_displayPose == poseKey() && m_displayGeneration == m_viewGeneration);
}

std::array<double, 15> CloudView::poseKey() const {
  vtkCamera* c = m_impl->renderer->GetActiveCamera();
  std::array<double, 15> key{};
  c->GetPosition(&key[0]);
  c->GetFocalPoint(&key[3]);
  c->GetViewUp(&key[6]);
  key[9] = c->GetViewAngle();
  key[10] = c->GetParallelProjection() ? c->GetParallelScale() : 0.0;
  key[11] = width();
  key[12] = height();
  key[13] = m_pointSize;
  key[14] = devicePixelRatioF();
  return key;
}

void CloudView::setDisplay(std::vector<uint32_t> indices, bool still) {
  for (uint32_t i : m_display)
    m_slot[i] = -1;
  m_display = std::move(indices);
  for (std::size_t k = 0; k < m_display.size(); ++k)
    m_slot[m_display[k]] = static_cast<int32_t>(k);
  m_displayStill = still;
  m_impl->colours = detail::setPointGeometry(m_impl->polyData, m_cloud.get(), &m_display);
  m_impl->allVerts = m_impl->polyData->GetVerts();
  const bool selectorDirty = m_selectorDirty;
  const uint64_t generation = m_viewGeneration;
  rebuildVisibility();              // the hidden classes' cells over the new points
  m_selectorDirty = selectorDirty;  // the cloud's visibility did not change, only what is drawn
  m_viewGeneration = generation;
  refreshColours();
  if (!m_highlight.empty())
    showPreview(m_highlight, m_highlightColour);
  for (uint32_t i : m_strokeIndices)
    writeColour(i, strokeColour(i));
}

void CloudView::onRenderStart() {
  if (!isBig())
    return;
  const auto pose = poseKey();
  if (m_displayStill && pose == m_displayPose)
    return;
  // The camera moved: until it stops, the sample and what the last still frame showed (real
  // points, so a zoomed-in view keeps its detail as it turns; the sample fills in the rest).
  if (m_displayStill) {
    std::vector<uint32_t> moving;
    moving.reserve(m_display.size() + m_movingSample.size());
    std::set_union(m_display.begin(), m_display.end(), m_movingSample.begin(), m_movingSample.end(),
                   std::back_inserter(moving));
    setDisplay(std::move(moving), false);
  }
  if (!visiblePointsOnTheirWay(pose))
    m_settle->start();
}

void CloudView::startVisiblePoints() {
  if (!isBig())
    return;
  const auto pose = poseKey();
  if (m_displayStill && pose == m_displayPose && m_displayGeneration == m_viewGeneration)
    return;
  if (visiblePointsOnTheirWay(pose))
    return;
  takeSurfaceSpacing();
  auto slot = std::make_shared<Impl::Visible>();
  slot->pose = pose;
  slot->generation = m_viewGeneration;
  m_impl->visible = slot;
  std::shared_ptr<const core::LabeledCloud> cloud = m_cloud;
  auto shown = std::make_shared<const std::vector<uint8_t>>(m_shown);
  auto spacing = m_selector.sharedSpacing();
  const Eigen::Matrix4f vp = viewProjection();
  const int w = width(), h = height();
  const int splat = splatRadius();
  const float tolerance = depthTolerance();
  // A cell is a drawn point's square, in widget pixels.
  const int cell = std::max(1, static_cast<int>(std::lround(m_pointSize / devicePixelRatioF())));
  m_impl->visibleRunner->start(
      [=](JobRunner::Context& context) {
        core::ScreenSelector selector;
        selector.setSpacing(spacing);
        selector.setView(cloud->positions(), vp, w, h, splat, tolerance,
                         shown->empty() ? nullptr : shown.get(), context.progress());
        if (context.cancelled())
          return false;
        auto points = selector.visiblePoints(cell);
        const std::lock_guard<std::mutex> lock(slot->mutex);
        slot->selector = std::move(selector);
        slot->points = std::move(points);
        slot->ready = true;
        return true;
      },
      [this](bool) { takeVisiblePoints(); });
}

void CloudView::takeVisiblePoints() {
  const auto slot = m_impl->visible;
  if (!slot)
    return;
  const std::lock_guard<std::mutex> lock(slot->mutex);
  if (!slot->ready)
    return;
  m_impl->visible.reset();
  if (!isBig() || slot->pose != poseKey() || slot->generation != m_viewGeneration) {
    if (isBig())
      m_settle->start();  // a newer pose or visibility: found again once it stands
    return;
  }
  m_selector = std::move(slot->selector);
  m_selectorPose = slot->pose;
  m_selectorSize = size();
  m_selectorDirty = false;
  m_impl->selectorCameraTime = m_impl->renderer->GetActiveCamera()->GetMTime();
  m_displayPose = slot->pose;
  m_displayGeneration = slot->generation;
  setDisplay(std::move(slot->points), true);
  scheduleRender();
}

void CloudView::waitForSurfaceSpacing() {
  if (m_impl->spacing)
    m_impl->spacingRunner->wait();
  takeSurfaceSpacing();
}

void CloudView::settleNow() {
  m_settle->stop();
  startVisiblePoints();
  m_impl->visibleRunner->wait();
  takeVisiblePoints();
  renderNow();
}

}  // namespace peduncle::ui
