#include "peduncle/ui/CloudView.h"

#include <vtkActor.h>
#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkObjectFactory.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkRenderer.h>
#include <vtkUnsignedCharArray.h>

#include "PointPolyData.h"
#include "peduncle/core/LabelSchema.h"

namespace peduncle::ui {

namespace {

/// Trackball camera that leaves every key to Qt: VTK's default style would otherwise reset
/// the camera on 'r', switch to wireframe on 'w' or quit on 'q'.
class QuietTrackballStyle : public vtkInteractorStyleTrackballCamera {
 public:
  static QuietTrackballStyle* New();
  vtkTypeMacro(QuietTrackballStyle, vtkInteractorStyleTrackballCamera) void OnChar() override {}
  void OnKeyPress() override {}
  void OnKeyRelease() override {}
};
vtkStandardNewMacro(QuietTrackballStyle)

}  // namespace

CloudView::CloudView(QWidget* parent) : QVTKOpenGLNativeWidget(parent) {
  auto window = vtkSmartPointer<vtkGenericOpenGLRenderWindow>::New();
  setRenderWindow(window);
  m_renderer = vtkSmartPointer<vtkRenderer>::New();
  m_renderer->SetBackground(0.08, 0.09, 0.11);
  window->AddRenderer(m_renderer);
  auto style = vtkSmartPointer<QuietTrackballStyle>::New();
  window->GetInteractor()->SetInteractorStyle(style);

  m_polyData = vtkSmartPointer<vtkPolyData>::New();
  auto mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
  mapper->SetInputData(m_polyData);
  mapper->SetColorModeToDirectScalars();
  mapper->SetScalarModeToUsePointData();
  mapper->ScalarVisibilityOn();
  m_actor = vtkSmartPointer<vtkActor>::New();
  m_actor->SetMapper(mapper);
  m_actor->GetProperty()->SetPointSize(m_pointSize);
  m_actor->GetProperty()->SetRepresentationToPoints();
  m_actor->GetProperty()->LightingOff();
  m_actor->VisibilityOff();
  m_renderer->AddActor(m_actor);
  setFocusPolicy(Qt::StrongFocus);
}

CloudView::~CloudView() = default;

void CloudView::setCloud(std::shared_ptr<const core::LabeledCloud> cloud) {
  m_cloud = std::move(cloud);
  const vtkIdType n = m_cloud ? static_cast<vtkIdType>(m_cloud->size()) : 0;

  m_colours = detail::setPointGeometry(m_polyData, m_cloud.get());
  m_actor->SetVisibility(n > 0);
  refreshColours();
  resetToSensorView();
}

void CloudView::setColourMode(ColourMode mode) {
  if (mode == m_mode)
    return;
  m_mode = mode;
  refreshColours();
  emit colourModeChanged(mode);
}

void CloudView::refreshColours() {
  if (!m_cloud || !m_colours) {
    render();
    return;
  }
  const std::size_t n = m_cloud->size();
  unsigned char* out = m_colours->GetPointer(0);
  if (m_mode == ColourMode::Rgb) {
    std::memcpy(out, m_cloud->colours().data(), 3 * n);
  } else {
    const auto& schema = core::LabelSchema::instance();
    const auto& labels = m_cloud->labels();
    const core::Rgb unknown{255, 0, 255};
    for (std::size_t i = 0; i < n; ++i) {
      const auto* c = schema.find(labels[i]);
      const core::Rgb& rgb = c ? c->colour : unknown;
      std::memcpy(out + 3 * i, rgb.data(), 3);
    }
  }
  m_colours->Modified();  // in place: the mapper re-uploads colours only
  render();
}

void CloudView::setPointSize(float size) {
  m_pointSize = std::clamp(size, 1.0f, 20.0f);
  m_actor->GetProperty()->SetPointSize(m_pointSize);
  render();
}

void CloudView::resetToSensorView() {
  vtkCamera* camera = m_renderer->GetActiveCamera();
  core::SensorPose pose = m_cloud ? m_cloud->sensorPose() : core::SensorPose{};
  const Eigen::Matrix3f r = pose.orientation.toRotationMatrix();
  Eigen::Vector3f direction = r * Eigen::Vector3f::UnitZ();
  Eigen::Vector3f up = r * -Eigen::Vector3f::UnitY();
  float depth = 1.0f;
  if (m_cloud && !m_cloud->empty()) {
    const Eigen::Vector3f centre = m_cloud->bounds().center();
    depth = (centre - pose.origin).dot(direction);
    if (depth <= 0.0f) {
      // The stored orientation points away from the data (common in PCD files whose
      // VIEWPOINT is not the capturing camera's): fall back to the camera frame itself.
      direction = Eigen::Vector3f::UnitZ();
      up = -Eigen::Vector3f::UnitY();
      depth = std::max(1e-3f, (centre - pose.origin).dot(direction));
    }
  }
  const Eigen::Vector3f focal = pose.origin + depth * direction;
  camera->SetPosition(pose.origin.x(), pose.origin.y(), pose.origin.z());
  camera->SetFocalPoint(focal.x(), focal.y(), focal.z());
  camera->SetViewUp(up.x(), up.y(), up.z());
  camera->SetViewAngle(45.0);  // about a RealSense/Kinect vertical field of view
  m_renderer->ResetCameraClippingRange();
  render();
}

Eigen::Vector3d CloudView::cameraPosition() const {
  double p[3];
  m_renderer->GetActiveCamera()->GetPosition(p);
  return {p[0], p[1], p[2]};
}

Eigen::Vector3d CloudView::cameraDirection() const {
  double d[3];
  m_renderer->GetActiveCamera()->GetDirectionOfProjection(d);
  return {d[0], d[1], d[2]};
}

Eigen::Vector3d CloudView::cameraViewUp() const {
  double u[3];
  m_renderer->GetActiveCamera()->GetViewUp(u);
  return {u[0], u[1], u[2]};
}

void CloudView::render() {
  if (renderWindow())
    renderWindow()->Render();
}

}  // namespace peduncle::ui
