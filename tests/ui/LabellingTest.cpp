// GUI tests of the labelling tool under a real (virtual) display: strokes driven with mouse
// events, undo/redo, locks, lasso, region grow, saving into the file or a sidecar, autosave and
// recovery, and screenshots of each colour mode against committed baselines, compared class
// region by class region so one class drawn in the wrong colour fails.

#include <QCheckBox>
#include <QDir>
#include <QMessageBox>
#include <QPushButton>
#include <QSignalSpy>
#include <QStandardPaths>
#include <QSurfaceFormat>
#include <QTimer>
#include <QtTest/QtTest>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <string>

#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include "CloudCompareFile.h"
#include "TestSupport.h"
#include "UiTestSupport.h"
#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/io/CloudIO.h"
#include "peduncle/core/io/LabelSidecar.h"
#include "peduncle/ui/CloudListPanel.h"
#include "peduncle/ui/CloudView.h"
#include "peduncle/ui/LabelDocument.h"
#include "peduncle/ui/LabelPanel.h"
#include "peduncle/ui/MainWindow.h"

using namespace peduncle;

namespace {

constexpr float kFrontZ = 0.4f;
constexpr float kBackZ = 0.5f;

/// A 10 x 10 cm grid of grey points 1 mm apart at z = 0.4 m in front of the sensor, and a
/// larger grid at z = 0.5 m behind it: the front one hides the middle of the back one.
core::LabeledCloud twoLayers(std::size_t* frontCount) {
  core::LabeledCloud c;
  for (float x = -0.05f; x <= 0.0501f; x += 0.001f)
    for (float y = -0.05f; y <= 0.0501f; y += 0.001f)
      c.addPoint({x, y, kFrontZ}, {150, 150, 150});
  *frontCount = c.size();
  for (float x = -0.08f; x <= 0.0801f; x += 0.002f)
    for (float y = -0.08f; y <= 0.0801f; y += 0.002f)
      c.addPoint({x, y, kBackZ}, {90, 90, 90});
  return c;
}

/// Issue 12's case: a front surface sampled at about 1.7 mm (a jittered grid, as a scan samples
/// it), 10 x 10 cm at z = 0.4 m, and a dense surface (0.8 mm) 10 cm behind it, 16 x 16 cm.
core::LabeledCloud sparseFrontDenseBack(std::size_t* frontCount) {
  core::LabeledCloud c;
  std::mt19937 random(12);
  std::uniform_real_distribution<float> jitter(-0.0003f, 0.0003f);
  for (float x = -0.05f; x <= 0.0501f; x += 0.0017f)
    for (float y = -0.05f; y <= 0.0501f; y += 0.0017f)
      c.addPoint({x + jitter(random), y + jitter(random), kFrontZ}, {150, 150, 150});
  *frontCount = c.size();
  for (float x = -0.08f; x <= 0.0801f; x += 0.0008f)
    for (float y = -0.08f; y <= 0.0801f; y += 0.0008f)
      c.addPoint({x, y, kFrontZ + 0.1f}, {90, 90, 90});
  return c;
}

/// One plane, 2 mm spacing, left half green and right half red (a pepper beside a leaf).
core::LabeledCloud twoColours() {
  core::LabeledCloud c;
  for (float x = -0.06f; x <= 0.0601f; x += 0.002f)
    for (float y = -0.06f; y <= 0.0601f; y += 0.002f)
      c.addPoint({x, y, kFrontZ}, x < 0 ? core::Rgb{40, 150, 50} : core::Rgb{200, 30, 30});
  return c;
}

struct Fixture {
  ui::MainWindow window;
  QSignalSpy loaded{&window, &ui::MainWindow::cloudLoaded};

  /// Opens `path` in the window at `size` (an invalid size: the window's own first-start size).
  bool open(const std::string& path, QSize size = QSize(1100, 760)) {
    if (!test::showWindow(window, size))
      return false;
    const int before = loaded.count();
    window.openFile(QString::fromStdString(path));
    if (loaded.count() == before && !loaded.wait(60000))
      return false;
    QApplication::setActiveWindow(&window);
    window.view()->setFocus();
    window.view()->renderNow();
    return true;
  }
  ui::CloudView* view() { return window.view(); }
  const std::vector<uint32_t>& labels() { return window.document()->cloud().labels(); }
  QPoint centre() { return QPoint(view()->width() / 2, view()->height() / 2); }
  void key(Qt::Key k, Qt::KeyboardModifiers m = Qt::NoModifier) {
    QApplication::setActiveWindow(&window);
    QTest::keyClick(view(), k, m);
  }
  /// A left-button stroke through `points` with real mouse events.
  void stroke(const std::vector<QPoint>& points) { test::stroke(view(), points); }
};

double pixelDistance(const QPoint& a, const QPoint& b) {
  return std::hypot(double(a.x() - b.x()), double(a.y() - b.y()));
}

std::string writeTemp(const test::TempDir& dir, const std::string& name,
                      const core::LabeledCloud& c) {
  const std::string path = dir.file(name);
  if (!core::writeCloud(path, c).ok())
    return {};
  return path;
}

/// Clicks `button` of the application's modal dialog as soon as it appears.
void answerModal(QMessageBox::StandardButton button) {
  QTimer::singleShot(100, [button] {
    auto* box = qobject_cast<QMessageBox*>(QApplication::activeModalWidget());
    if (box)
      box->button(button)->click();
  });
}

/// Mean absolute channel difference and the share of pixels that differ by more than 48.
std::pair<double, double> imageDifference(const QImage& a, const QImage& b) {
  if (a.size() != b.size())
    return {255.0, 1.0};
  double sum = 0;
  std::size_t differing = 0;
  for (int y = 0; y < a.height(); ++y)
    for (int x = 0; x < a.width(); ++x) {
      const QRgb p = a.pixel(x, y), q = b.pixel(x, y);
      const int d = std::abs(qRed(p) - qRed(q)) + std::abs(qGreen(p) - qGreen(q)) +
                    std::abs(qBlue(p) - qBlue(q));
      sum += d / 3.0;
      differing += d > 48;
    }
  const double pixels = double(a.width()) * a.height();
  return {sum / pixels, double(differing) / pixels};
}

/// Paints a stroke on `path`, writes the recovery file and "crashes"; returns the labels.
std::vector<uint32_t> paintAndCrash(const std::string& path) {
  auto* f = new Fixture;
  if (!f->open(path)) {
    delete f;
    return {};
  }
  f->key(Qt::Key_B);
  f->key(Qt::Key_2);
  f->stroke({f->centre(), f->centre() + QPoint(15, 5)});
  std::vector<uint32_t> painted = f->labels();
  if (!f->window.autosaveNow())
    painted.clear();
  f->window.hide();
  delete f;  // a crash: no close, no save
  return painted;
}

/// Largest mean absolute channel difference a class region may have against its baseline: far
/// below the distance between any two class colours (or a class colour and the unlabelled grey).
constexpr double kRegionTolerance = 6.0;

QColor regionMean(const QImage& image, const std::vector<QPoint>& region) {
  double r = 0, g = 0, b = 0;
  for (const QPoint& q : region) {
    const QRgb p = image.pixel(q);
    r += qRed(p);
    g += qGreen(p);
    b += qBlue(p);
  }
  const double n = std::max<double>(1, double(region.size()));
  return QColor(int(std::lround(r / n)), int(std::lround(g / n)), int(std::lround(b / n)));
}

/// Mean absolute channel difference over the region's pixels.
double regionDifference(const QImage& a, const QImage& b, const std::vector<QPoint>& region) {
  if (a.size() != b.size() || region.empty())
    return 255.0;
  double sum = 0;
  for (const QPoint& q : region) {
    const QRgb p = a.pixel(q), r = b.pixel(q);
    sum += (std::abs(qRed(p) - qRed(r)) + std::abs(qGreen(p) - qGreen(r)) +
            std::abs(qBlue(p) - qBlue(r))) /
           3.0;
  }
  return sum / double(region.size());
}

}  // namespace

class LabellingTest : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase() { QStandardPaths::setTestModeEnabled(true); }
  void init() { test::resetAppState(); }

  void brushLabelsTheVisibleSurfaceAndUndoRedoRestoreExactly() {
    test::TempDir dir;
    std::size_t front = 0;
    const auto cloud = twoLayers(&front);
    const std::string path = writeTemp(dir, "layers.ply", cloud);
    Fixture f;
    QVERIFY(f.open(path));
    f.key(Qt::Key_B);
    QCOMPARE(f.view()->tool(), ui::Tool::Brush);
    f.key(Qt::Key_2);
    QCOMPARE(f.window.labelPanel()->currentClass(), uint32_t(core::kPeduncle));
    const int radius = f.view()->brushRadius();
    const QPoint c = f.centre();
    const std::vector<uint32_t> before = f.labels();
    f.stroke({c, c + QPoint(6, 0), c + QPoint(12, 0)});
    const std::vector<uint32_t> after = f.labels();

    std::size_t labelledFront = 0, labelledBack = 0, missed = 0;
    for (std::size_t i = 0; i < after.size(); ++i) {
      const bool isFront = i < front;
      if (after[i] == core::kPeduncle)
        (isFront ? labelledFront : labelledBack)++;
      // Every front point well inside the stroke's swept area is labelled.
      const QPoint p = f.view()->projectPoint(cloud.positions()[i]);
      if (isFront && p.x() >= 0 && pixelDistance(p, c) < radius - 2 && after[i] != core::kPeduncle)
        ++missed;
    }
    QVERIFY2(labelledFront > 200, qPrintable(QString::number(labelledFront)));
    QCOMPARE(labelledBack, std::size_t(0));  // hidden behind the front layer
    QCOMPARE(missed, std::size_t(0));
    QVERIFY(f.window.isWindowModified());

    f.key(Qt::Key_Z, Qt::ControlModifier);
    QVERIFY(f.labels() == before);
    QVERIFY(!f.window.isWindowModified());  // back at the saved state
    f.key(Qt::Key_Z, Qt::ControlModifier | Qt::ShiftModifier);
    QVERIFY(f.labels() == after);
    f.key(Qt::Key_Z, Qt::ControlModifier);
    f.key(Qt::Key_Y, Qt::ControlModifier);
    QVERIFY(f.labels() == after);

    // Paint-through reaches the hidden layer.
    f.key(Qt::Key_X);
    QVERIFY(f.view()->paintThrough());
    f.key(Qt::Key_3);
    f.stroke({c, c + QPoint(2, 0)});
    std::size_t otherBack = 0;
    for (std::size_t i = front; i < f.labels().size(); ++i)
      otherBack += f.labels()[i] == core::kOtherPlant;
    QVERIFY2(otherBack > 10, qPrintable(QString::number(otherBack)));

    // The counts the status bar and Label panel show follow every kind of change without a
    // count of the whole cloud, and equal one.
    ui::LabelDocument* doc = f.window.document();
    auto countsAgree = [&] { return doc->labelCounts() == doc->cloud().labelCounts(); };
    QVERIFY(countsAgree());
    QVERIFY(doc->applyEach({30, 2, 2, 17}, {1, 3, 2, 1}) > 0);  // unsorted, a point twice
    QVERIFY(countsAgree());
    QVERIFY(doc->apply({1, 2, 3, 4, 5}, core::kPepper, {core::kOtherPlant}) > 0);
    QVERIFY(countsAgree());
    QVERIFY(doc->undo());
    QVERIFY(countsAgree());
    QVERIFY(doc->redo());
    QVERIFY(doc->apply({2, 9}, core::kUnlabelled) > 0);
    QVERIFY(countsAgree());
  }

  void brushStopsAtASparseSurfaceAtAnyZoom() {
    // Issue 12: at the first-start window size a stroke across a surface sampled at 1.7 mm took
    // points of the surface 10 cm behind it, seen through the gaps; zoomed in, more of them.
    test::TempDir dir;
    std::size_t front = 0;
    const auto cloud = sparseFrontDenseBack(&front);
    Fixture f;
    QVERIFY(f.open(writeTemp(dir, "sparse-front.ply", cloud), QSize()));
    f.key(Qt::Key_B);
    f.key(Qt::Key_2);
    const int radius = f.view()->brushRadius();
    // Gap on screen between two neighbouring front points (the grid's next y) at its middle,
    // which stays on screen while zooming in.
    std::size_t middle = 0;
    for (std::size_t i = 0; i + 1 < front; ++i)
      if (cloud.positions()[i].head<2>().norm() < cloud.positions()[middle].head<2>().norm())
        middle = i;
    auto gap = [&] {
      return pixelDistance(f.view()->projectPoint(cloud.positions()[middle]),
                           f.view()->projectPoint(cloud.positions()[middle + 1]));
    };
    auto strokeAndCount = [&](const char* when) {
      // A stroke along the middle row of the front surface, within its footprint on screen.
      int left = f.view()->width(), right = 0;
      for (std::size_t i = 0; i < front; ++i) {
        const QPoint p = f.view()->projectPoint(cloud.positions()[i]);
        if (p.x() >= 0) {
          left = std::min(left, p.x());
          right = std::max(right, p.x());
        }
      }
      const QPoint c = f.centre();
      const int reach = std::min({c.x() - left, right - c.x(), 200}) - radius - 4;
      QVERIFY2(reach > 10, qPrintable(QString::number(reach)));
      std::vector<QPoint> path;
      for (int k = -4; k <= 4; ++k)
        path.push_back(c + QPoint(reach * k / 4, 0));
      f.stroke(path);
      std::size_t back = 0, frontLabelled = 0, missed = 0;
      for (std::size_t i = 0; i < f.labels().size(); ++i) {
        const bool labelled = f.labels()[i] == core::kPeduncle;
        if (i >= front) {
          back += labelled;
          continue;
        }
        frontLabelled += labelled;
        const QPoint p = f.view()->projectPoint(cloud.positions()[i]);
        const bool under =
            p.x() >= 0 && std::abs(p.y() - c.y()) < radius - 2 && std::abs(p.x() - c.x()) < reach;
        missed += under && !labelled;
      }
      const QString what = QString("%1 (gaps %2 px): %3 front labelled, %4 missed, %5 behind")
                               .arg(when)
                               .arg(gap())
                               .arg(frontLabelled)
                               .arg(missed)
                               .arg(back);
      qInfo("%s", qPrintable(what));
      QVERIFY2(frontLabelled > 50, qPrintable(what));
      QVERIFY2(missed == 0, qPrintable(what));
      QVERIFY2(back == 0, qPrintable(what));
      f.key(Qt::Key_Z, Qt::ControlModifier);
    };
    strokeAndCount("first-start view");
    if (QTest::currentTestFailed())
      return;
    // Zoom in with the wheel until the gaps are several pixels wide.
    QWidget* target = f.view()->focusProxy() ? f.view()->focusProxy() : f.view();
    for (int notch = 0; notch < 40 && gap() < 8.0; ++notch) {
      const QPointF at(f.centre());
      QWheelEvent wheel(at, target->mapToGlobal(at.toPoint()), QPoint(), QPoint(0, 120),
                        Qt::NoButton, Qt::NoModifier, Qt::NoScrollPhase, false);
      QApplication::sendEvent(target, &wheel);
      f.view()->renderNow();
    }
    QVERIFY2(gap() >= 8.0, qPrintable(QString::number(gap())));
    strokeAndCount("zoomed in");
  }

  void lockedClassStaysAndLassoTakesTheInside() {
    test::TempDir dir;
    std::size_t front = 0;
    const auto cloud = twoLayers(&front);
    Fixture f;
    QVERIFY(f.open(writeTemp(dir, "layers.ply", cloud)));
    const QPoint c = f.centre();
    f.key(Qt::Key_B);
    f.key(Qt::Key_2);
    f.stroke({c, c + QPoint(1, 0)});
    const std::vector<uint32_t> peduncle = f.labels();
    f.window.labelPanel()->setLocked(core::kPeduncle, true);
    // A lasso square around the centre, larger than the brushed spot, in pepper.
    f.key(Qt::Key_L);
    QCOMPARE(f.view()->tool(), ui::Tool::Lasso);
    f.key(Qt::Key_1);
    const int h = 60;
    f.stroke({c + QPoint(-h, -h), c + QPoint(h, -h), c + QPoint(h, h), c + QPoint(-h, h),
              c + QPoint(-h, -h + 1)});
    const auto& now = f.labels();
    std::size_t pepper = 0;
    for (std::size_t i = 0; i < now.size(); ++i) {
      if (peduncle[i] == core::kPeduncle)
        QCOMPARE(now[i], uint32_t(core::kPeduncle));  // locked
      if (now[i] == core::kPepper) {
        ++pepper;
        QVERIFY2(i < front, "the lasso took a hidden point");
        const QPoint p = f.view()->projectPoint(cloud.positions()[i]);
        QVERIFY(std::abs(p.x() - c.x()) <= h + 1 && std::abs(p.y() - c.y()) <= h + 1);
      }
    }
    QVERIFY2(pepper > 1000, qPrintable(QString::number(pepper)));
    // The eraser (0) and "fill unlabelled" in one go each, both undoable.
    f.window.labelPanel()->setLocked(core::kPeduncle, false);
    f.window.labelPanel()->setCurrentClass(core::kOtherPlant);
    f.window.document()->fillUnlabelled(core::kOtherPlant);
    QCOMPARE(f.window.document()->cloud().labelCounts().count(core::kUnlabelled), std::size_t(0));
    f.key(Qt::Key_Z, Qt::ControlModifier);
    QVERIFY(f.window.document()->cloud().labelCounts().at(core::kUnlabelled) > 0);
  }

  // Issue 14's big clouds, at a small size (the limits lowered): a sample while the camera
  // moves, and once it stops a frame of the visible points alone that looks like the whole
  // cloud; the brush takes what it takes on the cloud drawn whole.
  void aBigCloudDrawsASampleWhileMovingAndWhatIsVisibleWhenStill() {
    test::TempDir dir;
    std::size_t front = 0;
    const std::string path = writeTemp(dir, "layers.ply", twoLayers(&front));
    Fixture whole, big;
    big.view()->setDrawLimits(5000, 2000);
    QVERIFY(whole.open(path));
    QVERIFY(big.open(path));
    const std::size_t n = big.labels().size();
    QCOMPARE(whole.view()->drawnPoints(), n);
    QVERIFY(whole.view()->showsVisiblePoints());
    const QImage full = whole.view()->grabFramebuffer();

    QVERIFY(!big.view()->showsVisiblePoints());
    QCOMPARE(big.view()->drawnPoints(), std::size_t(2000));
    const QImage sample = big.view()->grabFramebuffer();
    // Found on a worker once the camera stood still for kSettleMs.
    QTRY_VERIFY_WITH_TIMEOUT(big.view()->showsVisiblePoints(), 10000);
    big.view()->renderNow();
    const std::size_t drawn = big.view()->drawnPoints();
    QVERIFY2(drawn > 1000 && drawn < n, qPrintable(QString::number(drawn)));
    const QImage still = big.view()->grabFramebuffer();
    const double sampleOff = imageDifference(full, sample).second;
    const double stillOff = imageDifference(full, still).second;
    qInfo(
        "%zu of %zu points drawn when still; pixels that differ from the whole cloud's frame: "
        "%.4f (the moving sample: %.4f)",
        drawn, n, stillOff, sampleOff);
    QVERIFY2(stillOff < 0.01 && sampleOff > 0.05, qPrintable(QString::number(stillOff)));

    // The same stroke with real mouse events labels the same points.
    for (Fixture* f : {&whole, &big}) {
      f->key(Qt::Key_B);
      f->key(Qt::Key_2);
      f->stroke({f->centre(), f->centre() + QPoint(8, 0), f->centre() + QPoint(16, 4)});
    }
    QVERIFY(std::count(big.labels().begin(), big.labels().end(), core::kPeduncle) > 200);
    QVERIFY(big.labels() == whole.labels());
    QVERIFY(std::count(big.labels().begin() + std::ptrdiff_t(front), big.labels().end(),
                       core::kPeduncle) == 0);

    // Both views drawn now show the same picture (fewer than 1 % of the pixels differ).
    auto framesAgree = [&] {
      for (Fixture* f : {&whole, &big})
        f->view()->renderNow();
      return imageDifference(whole.view()->grabFramebuffer(), big.view()->grabFramebuffer())
                 .second < 0.01;
    };
    // The camera moves: the sample and the last still frame's points, until it stands.
    big.view()->orbit(20);
    big.view()->renderNow();
    QVERIFY(!big.view()->showsVisiblePoints());
    const std::size_t moving = big.view()->drawnPoints();
    QVERIFY2(moving > drawn && moving < drawn + 2000, qPrintable(QString::number(moving)));
    QTRY_VERIFY_WITH_TIMEOUT(big.view()->showsVisiblePoints(), 10000);
    // The painted points keep their colour in every frame: labels over RGB shows them.
    big.view()->setColourMode(ui::ColourMode::Labels);
    whole.view()->setColourMode(ui::ColourMode::Labels);
    whole.view()->orbit(20);
    QVERIFY(framesAgree());
    // Hiding a class: the still frame is found again without it, as the cloud drawn whole
    // shows it (the back layer where the hidden front was).
    for (Fixture* f : {&whole, &big})
      f->view()->setClassVisible(core::kPeduncle, false);
    QVERIFY(!big.view()->showsVisiblePoints());
    QTRY_VERIFY_WITH_TIMEOUT(big.view()->showsVisiblePoints(), 10000);
    QVERIFY(framesAgree());
    for (Fixture* f : {&whole, &big})
      f->view()->setClassVisible(core::kPeduncle, true);
    QTRY_VERIFY_WITH_TIMEOUT(big.view()->showsVisiblePoints(), 10000);
  }

  void hiddenClassesAreNeitherDrawnNorPaintedAndDepthShadingDarkens() {
    test::TempDir dir;
    std::size_t front = 0;
    auto cloud = twoLayers(&front);
    for (std::size_t i = 0; i < front; ++i)
      cloud.labels()[i] = core::kOtherPlant;  // the front layer is "other plant"
    Fixture f;
    QVERIFY(f.open(writeTemp(dir, "layers.ply", cloud)));
    const QImage shown = f.view()->grabFramebuffer();
    // Hide "other plant": the front layer disappears, and a brush now reaches the back layer.
    auto* show = f.window.labelPanel()->findChild<QCheckBox*>("show_other");
    QVERIFY(show);
    show->setChecked(false);
    f.view()->renderNow();
    const QImage hidden = f.view()->grabFramebuffer();
    QVERIFY(imageDifference(shown, hidden).second > 0.05);
    f.key(Qt::Key_B);
    f.key(Qt::Key_1);
    f.stroke({f.centre(), f.centre() + QPoint(3, 0)});
    std::size_t back = 0;
    for (std::size_t i = 0; i < f.labels().size(); ++i) {
      if (i < front)
        QCOMPARE(f.labels()[i], uint32_t(core::kOtherPlant));
      else
        back += f.labels()[i] == core::kPepper;
    }
    QVERIFY2(back > 20, qPrintable(QString::number(back)));
    show->setChecked(true);
    // Depth shading: the far layer gets darker, the picture changes, nothing else does.
    f.view()->setColourMode(ui::ColourMode::Rgb);
    f.view()->renderNow();
    const QImage flat = f.view()->grabFramebuffer();
    f.key(Qt::Key_E);
    QVERIFY(f.view()->eyeDomeLighting());
    f.view()->renderNow();
    const QImage shaded = f.view()->grabFramebuffer();
    auto brightness = [](const QImage& im) {
      double sum = 0;
      for (int y = 0; y < im.height(); ++y)
        for (int x = 0; x < im.width(); ++x)
          sum += qGray(im.pixel(x, y));
      return sum;
    };
    QVERIFY2(brightness(shaded) < brightness(flat) * 0.97,
             qPrintable(QString("%1 vs %2").arg(brightness(shaded)).arg(brightness(flat))));
  }

  void regionGrowStopsAtTheColourBoundary() {
    test::TempDir dir;
    const auto cloud = twoColours();
    Fixture f;
    QVERIFY(f.open(writeTemp(dir, "halves.ply", cloud)));
    QSignalSpy ready(&f.window, &ui::MainWindow::regionGrowReady);
    QSignalSpy preview(&f.window, &ui::MainWindow::regionPreviewChanged);
    f.key(Qt::Key_W);
    QCOMPARE(f.view()->tool(), ui::Tool::RegionGrow);
    QVERIFY(f.window.isRegionGrowReady() || ready.wait(30000));
    f.key(Qt::Key_1);
    // Click on the green (left) half, a quarter of the way across.
    const QPoint seed = f.view()->projectPoint({-0.03f, 0.0f, kFrontZ});
    QTest::mouseClick(f.view(), Qt::LeftButton, {}, seed);
    QVERIFY(preview.wait(30000));
    const auto region = f.window.regionPreview();
    std::size_t green = 0;
    for (std::size_t i = 0; i < cloud.size(); ++i)
      green += cloud.positions()[i].x() < 0;
    QVERIFY(!region.empty());
    for (uint32_t i : region)
      QVERIFY2(cloud.positions()[i].x() < 0, "the grow crossed into the red half");
    QVERIFY2(region.size() > green * 9 / 10,
             qPrintable(QString("%1 of %2").arg(region.size()).arg(green)));
    // Nothing is labelled before the preview is applied; Enter applies it as one step.
    QCOMPARE(f.window.document()->cloud().labelCounts().count(core::kPepper), std::size_t(0));
    f.key(Qt::Key_Return);
    QCOMPARE(f.window.document()->cloud().labelCounts().at(core::kPepper), region.size());
    f.key(Qt::Key_Z, Qt::ControlModifier);
    QCOMPARE(f.window.document()->cloud().labelCounts().count(core::kPepper), std::size_t(0));
  }

  void saveIntoTheFileAndReopen() {
    test::TempDir dir;
    std::size_t front = 0;
    const std::string path = writeTemp(dir, "layers.pcd", twoLayers(&front));
    std::vector<uint32_t> painted;
    {
      Fixture f;
      QVERIFY(f.open(path));
      f.key(Qt::Key_B);
      f.key(Qt::Key_2);
      f.stroke({f.centre(), f.centre() + QPoint(30, 10)});
      painted = f.labels();
      QVERIFY(f.window.isWindowModified());
      f.key(Qt::Key_S, Qt::ControlModifier);
      QVERIFY(!f.window.isWindowModified());
      QVERIFY(!QFileInfo::exists(QString::fromStdString(core::sidecarPath(path))));
    }
    auto reread = core::readCloud(path);
    QVERIFY(reread.ok());
    QVERIFY(reread.value().cloud.labels() == painted);
    Fixture g;
    QVERIFY(g.open(path));
    QVERIFY(g.labels() == painted);
  }

  void aFileThatWouldLoseDataIsNotRewritten() {
    // A PLY mesh (faces) without a label field: Ctrl+S writes a sidecar, the file stays.
    test::TempDir dir;
    std::string mesh =
        "ply\nformat ascii 1.0\nelement vertex 400\nproperty float x\n"
        "property float y\nproperty float z\nelement face 1\n"
        "property list uchar int vertex_indices\nend_header\n";
    for (int i = 0; i < 400; ++i) {
      const int row = i / 20;  // a 20 x 20 grid
      mesh += std::to_string(0.002 * (i % 20 - 10)) + " " + std::to_string(0.002 * (row - 10)) +
              " 0.3\n";
    }
    mesh += "3 0 1 2\n";
    const std::string plyPath = dir.file("mesh.ply");
    test::writeBytes(plyPath, mesh);
    const std::string before = test::readBytes(plyPath);
    Fixture f;
    QVERIFY(f.open(plyPath));
    f.window.document()->fillUnlabelled(core::kOtherPlant);
    QString message, error;
    QVERIFY(f.window.document()->save(&message, &error));
    QVERIFY2(message.contains("mesh.ply.labels") && message.contains("'face'"),
             qPrintable(message));
    QCOMPARE(test::readBytes(plyPath), before);
    QVERIFY(QFileInfo::exists(QString::fromStdString(core::sidecarPath(plyPath))));
    Fixture g;
    QVERIFY(g.open(plyPath));
    QVERIFY(g.labels() == f.labels());
  }

  void aFileWithNaNPointsKeepsThemWhenItsLabelsAreWritten() {
    // A PCD with NaN points and a label field: the labels go into the file, the NaN point
    // stays in it (and keeps its label).
    test::TempDir dir;
    auto withNan = twoColours();
    withNan.positions()[5].x() = std::numeric_limits<float>::quiet_NaN();
    withNan.labels()[5] = core::kPepper;
    const std::string path = dir.file("holes.pcd");
    QVERIFY(core::writeCloud(path, withNan).ok());
    Fixture f;
    QVERIFY(f.open(path));
    f.window.document()->fillUnlabelled(core::kOtherPlant);
    QVERIFY(f.window.saveLabels());
    QVERIFY(!QFileInfo::exists(QString::fromStdString(core::sidecarPath(path))));
    core::ReadOptions keep;
    auto reread = core::readCloud(path, keep);
    QVERIFY(reread.ok());
    QCOMPARE(reread.value().info.dropped, std::size_t(1));
    QVERIFY(reread.value().cloud.labels() == f.labels());
    pcl::PointCloud<pcl::PointXYZRGBL> raw;
    QCOMPARE(pcl::io::loadPCDFile(path, raw), 0);
    QCOMPARE(raw.size(), withNan.size());
    QVERIFY(std::isnan(raw[5].x));
    QCOMPARE(raw[5].label, uint32_t(core::kPepper));
    QCOMPARE(raw[6].label, uint32_t(core::kOtherPlant));
  }

  void aCloudCompareScanRoundTripsThroughPaintAndSave() {
    // CloudCompare's export of a classified scan: double coordinates, alpha, normals, a float
    // scalar_Classification and scalar_Intensity, and an element we do not read. Open, paint
    // with the brush, Ctrl+S: the file is what it was but for the painted classification.
    test::TempDir dir;
    auto scan = test::CloudCompareFile::make(31 * 31);
    scan.ox = 0.0123456789012345;
    scan.oy = -0.0198765432109876;
    scan.oz = 0.4000000012345678;
    scan.nanPoint = 7;
    const std::string path = dir.file("scan.ply");
    test::writeBytes(path, scan.bytes(scan.classification));
    pcl::PCLPointCloud2 before;
    QCOMPARE(pcl::PLYReader().read(path, before), 0);

    Fixture f;
    QVERIFY(f.open(path));
    QCOMPARE(f.window.document()->loaded().info.labelField, std::string("scalar_Classification"));
    f.key(Qt::Key_F);  // frame the scan
    f.view()->renderNow();
    f.key(Qt::Key_B);
    f.key(Qt::Key_2);
    const auto labelsBefore = f.labels();
    f.stroke({f.centre() - QPoint(60, 0), f.centre() + QPoint(60, 0)});
    std::size_t painted = 0;
    for (std::size_t i = 0; i < labelsBefore.size(); ++i)
      painted += f.labels()[i] != labelsBefore[i];
    QVERIFY2(painted >= 10, qPrintable(QString("%1 points painted").arg(painted)));
    QVERIFY(f.window.isWindowModified());
    f.key(Qt::Key_S, Qt::ControlModifier);
    QVERIFY(!f.window.isWindowModified());
    QVERIFY(!QFileInfo::exists(QString::fromStdString(core::sidecarPath(path))));

    // Byte for byte the scan with the new classification (the NaN row keeps its own).
    std::vector<float> expected = scan.classification;
    for (std::size_t k = 0, row = 0; k < f.labels().size(); ++k, ++row) {
      if (row == scan.nanPoint)
        ++row;
      expected[row] = float(f.labels()[k]);
    }
    QVERIFY(test::readBytes(path) == scan.bytes(expected));
    // PCL reads every field back as it was, the classification as painted.
    pcl::PCLPointCloud2 after;
    QCOMPARE(pcl::PLYReader().read(path, after), 0);
    QCOMPARE(after.fields.size(), before.fields.size());
    for (std::size_t k = 0; k < after.fields.size(); ++k) {
      QCOMPARE(after.fields[k].name, before.fields[k].name);
      QCOMPARE(after.fields[k].datatype, before.fields[k].datatype);
    }
    QCOMPARE(after.fields[0].datatype, uint8_t(pcl::PCLPointField::FLOAT64));
    std::size_t labelOffset = 0;
    for (const auto& field : after.fields)
      if (field.name == "scalar_Classification")
        labelOffset = field.offset;
    for (std::size_t i = 0; i < expected.size(); ++i) {
      float v;
      std::memcpy(&v, after.data.data() + i * after.point_step + labelOffset, 4);
      QCOMPARE(v, expected[i]);
      QVERIFY(std::memcmp(after.data.data() + i * after.point_step,
                          before.data.data() + i * before.point_step, labelOffset) == 0);
    }
    Fixture g;
    QVERIFY(g.open(path));
    QVERIFY(g.labels() == f.labels());
  }

  void textCloudsSaveInTheirClassColumnElseASidecarAndAMismatchIsRefused() {
    test::TempDir dir;
    std::size_t front = 0;
    auto cloud = twoLayers(&front);
    // With a class column (our writer's "//X Y Z R G B label"): saved into the file itself.
    {
      const std::string path = dir.file("labelled.xyz");
      QVERIFY(core::writeCloud(path, cloud).ok());
      const std::string before = test::readBytes(path);
      Fixture f;
      QVERIFY(f.open(path));
      f.key(Qt::Key_B);
      f.key(Qt::Key_1);
      f.stroke({f.centre(), f.centre() + QPoint(0, 25)});
      QVERIFY(f.window.saveLabels());
      QVERIFY(!QFileInfo::exists(QString::fromStdString(core::sidecarPath(path))));
      QVERIFY(test::readBytes(path) != before);
      QVERIFY(core::readCloud(path).value().cloud.labels() == f.labels());
    }
    // Without one (x y z r g b): the labels go to a sidecar.
    const std::string path = dir.file("layers.xyz");
    auto writeSixColumns = [&] {
      std::string text;
      for (std::size_t i = 0; i < cloud.size(); ++i) {
        const auto& p = cloud.positions()[i];
        const auto& c = cloud.colours()[i];
        text += QString("%1 %2 %3 %4 %5 %6\n")
                    .arg(double(p.x()), 0, 'g', 9)
                    .arg(double(p.y()), 0, 'g', 9)
                    .arg(double(p.z()), 0, 'g', 9)
                    .arg(c[0])
                    .arg(c[1])
                    .arg(c[2])
                    .toStdString();
      }
      test::writeBytes(path, text);
    };
    writeSixColumns();
    const QString sidecar = QString::fromStdString(core::sidecarPath(path));
    std::vector<uint32_t> painted;
    {
      Fixture f;
      QVERIFY(f.open(path));
      f.key(Qt::Key_B);
      f.key(Qt::Key_1);
      f.stroke({f.centre(), f.centre() + QPoint(0, 25)});
      painted = f.labels();
      QVERIFY(f.window.saveLabels());
      QVERIFY(QFileInfo::exists(sidecar));
    }
    {
      Fixture f;
      QVERIFY(f.open(path));
      QVERIFY(f.labels() == painted);
    }
    // Move one point: the sidecar no longer belongs to the cloud.
    cloud.positions()[17].x() += 1e-3f;
    writeSixColumns();
    Fixture f;
    QVERIFY(f.open(path));
    auto* box = f.window.findChild<QMessageBox*>("errorDialog");
    QVERIFY(box && box->isVisible());
    QVERIFY2(box->text().contains("layers.xyz.labels") && box->text().contains("refusing"),
             qPrintable(box->text()));
    for (uint32_t l : f.labels())
      QCOMPARE(l, uint32_t(core::kUnlabelled));  // the file's own labels, not the sidecar's
    box->accept();
    QVERIFY(QFileInfo::exists(sidecar));  // kept on disk
  }

  void autosaveWritesRecoveryAndTheNextStartOffersIt_data() {
    QTest::addColumn<bool>("onAWorker");
    QTest::newRow("on the GUI thread") << false;
    // As a big cloud's (more than LabelDocument::kAsyncRecoveryAbove points): a snapshot of the
    // labels written on a worker; a save while it runs must not be followed by the file.
    QTest::newRow("on a worker") << true;
  }

  void autosaveWritesRecoveryAndTheNextStartOffersIt() {
    QFETCH(bool, onAWorker);
    test::TempDir dir;
    std::size_t front = 0;
    const std::string path = writeTemp(dir, "layers.ply", twoLayers(&front));
    QSettings().setValue("autosave/strokes", 1);  // a recovery file after every stroke
    const QString recovery = ui::LabelDocument::recoveryPathFor(QString::fromStdString(path));
    std::vector<uint32_t> painted;
    {
      auto* f = new Fixture;
      QVERIFY(f->open(path));
      if (onAWorker)
        f->window.document()->setAsyncRecoveryAbove(100);
      f->key(Qt::Key_B);
      f->key(Qt::Key_2);
      f->stroke({f->centre(), f->centre() + QPoint(20, 20)});
      painted = f->labels();
      f->window.document()->waitForRecovery();
      QVERIFY(QFileInfo::exists(recovery));
      auto saved = core::readSidecar(recovery.toStdString());
      QVERIFY(saved.ok());
      QVERIFY(saved.value().labels == painted);
      // A crash: the window goes away without closing or saving.
      f->window.hide();
      delete f;
    }
    QVERIFY(QFileInfo::exists(recovery));
    Fixture g;
    g.window.resize(1000, 700);
    g.window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&g.window));
    g.window.checkRecovery();
    auto* box = g.window.findChild<QMessageBox*>("recoveryDialog");
    QVERIFY(box && box->isVisible());
    QVERIFY(box->text().contains("layers.ply"));
    auto* restore = box->findChild<QPushButton*>("restoreButton");
    QVERIFY(restore);
    restore->click();
    QVERIFY(g.loaded.count() > 0 || g.loaded.wait(60000));
    QVERIFY(g.labels() == painted);
    QVERIFY(g.window.isWindowModified());  // restored, not yet saved
    if (onAWorker) {
      // A stroke starts a write of the recovery file; the save right after it removes the file
      // once that write has ended, so it does not come back.
      g.window.document()->setAsyncRecoveryAbove(100);
      g.key(Qt::Key_B);
      g.key(Qt::Key_3);
      g.stroke({g.centre() - QPoint(20, 0), g.centre() - QPoint(20, 20)});
      QVERIFY(g.labels() != painted);
    }
    QVERIFY(g.window.saveLabels());
    QVERIFY(!QFileInfo::exists(recovery));
    g.window.document()->waitForRecovery();
    QVERIFY(!QFileInfo::exists(recovery));
  }

  void reopeningTheOpenCloudKeepsItsUnsavedLabels() {
    test::TempDir dir;
    std::size_t front = 0;
    const std::string path = writeTemp(dir, "layers.ply", twoLayers(&front));
    Fixture f;
    QVERIFY(f.open(path));
    f.key(Qt::Key_B);
    f.key(Qt::Key_2);
    f.stroke({f.centre(), f.centre() + QPoint(10, 0)});
    const std::vector<uint32_t> painted = f.labels();
    const int loads = f.loaded.count();
    QVERIFY(f.window.openFile(QString::fromStdString(path)));
    QTest::qWait(300);
    QCOMPARE(f.loaded.count(), loads);  // not reloaded
    QVERIFY(f.labels() == painted);
    QVERIFY(f.window.isWindowModified());
  }

  void laterKeepsTheRecoveryFileUntilTheUserDecides() {
    test::TempDir dir;
    std::size_t front = 0;
    const std::string path = writeTemp(dir, "layers.ply", twoLayers(&front));
    std::vector<uint32_t> painted;
    {
      auto* f = new Fixture;
      QVERIFY(f->open(path));
      f->key(Qt::Key_B);
      f->key(Qt::Key_2);
      f->stroke({f->centre(), f->centre() + QPoint(15, 5)});
      painted = f->labels();
      QVERIFY(f->window.autosaveNow());
      f->window.hide();
      delete f;  // a crash
    }
    {
      // The next start: "Later", then the same cloud opened, painted over and discarded.
      Fixture g;
      g.window.show();
      QVERIFY(QTest::qWaitForWindowExposed(&g.window));
      g.window.checkRecovery();
      auto* box = g.window.findChild<QMessageBox*>("recoveryDialog");
      QVERIFY(box);
      box->reject();
      QVERIFY(g.open(path));
      g.key(Qt::Key_B);
      g.key(Qt::Key_3);
      g.stroke({g.centre(), g.centre() + QPoint(-20, 0)});
      QVERIFY(g.window.autosaveNow());
      answerModal(QMessageBox::Discard);
      QVERIFY(g.window.close());
    }
    // The start after that still offers the first session's labels.
    Fixture h;
    h.window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&h.window));
    h.window.checkRecovery();
    auto* box = h.window.findChild<QMessageBox*>("recoveryDialog");
    QVERIFY(box && box->isVisible());
    box->findChild<QPushButton*>("restoreButton")->click();
    QVERIFY(h.loaded.count() > 0 || h.loaded.wait(60000));
    QVERIFY(h.labels() == painted);
  }

  void discardRemovesTheRecoveryFileAndKeepsTheCloudAsSaved() {
    test::TempDir dir;
    std::size_t front = 0;
    const std::string path = writeTemp(dir, "layers.ply", twoLayers(&front));
    const auto painted = paintAndCrash(path);
    QVERIFY(std::count(painted.begin(), painted.end(), core::kPeduncle) > 0);
    Fixture g;
    g.window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&g.window));
    g.window.checkRecovery();
    auto* box = g.window.findChild<QMessageBox*>("recoveryDialog");
    QVERIFY(box && box->isVisible());
    auto* discard = box->findChild<QPushButton*>("discardButton");
    QVERIFY(discard);
    discard->click();
    QVERIFY(QDir(ui::LabelDocument::recoveryFolder()).entryList(QDir::Files).isEmpty());
    QVERIFY(g.open(path));
    QVERIFY(g.labels() == std::vector<uint32_t>(painted.size(), core::kUnlabelled));
    QVERIFY(!g.window.isWindowModified());
    // Nothing is offered again.
    Fixture h;
    h.window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&h.window));
    h.window.checkRecovery();
    QVERIFY(!h.window.findChild<QMessageBox*>("recoveryDialog"));
  }

  void restoreOntoACloudThatChangedIsRefusedAndKept() {
    test::TempDir dir;
    std::size_t front = 0;
    auto cloud = twoLayers(&front);
    const std::string path = writeTemp(dir, "layers.ply", cloud);
    const auto painted = paintAndCrash(path);
    QVERIFY(!painted.empty());
    // Between the sessions the file changed: same number of points, one of them moved.
    cloud.positions()[7].z() += 0.003f;
    QVERIFY(core::writeCloud(path, cloud).ok());
    Fixture g;
    g.window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&g.window));
    g.window.checkRecovery();
    auto* box = g.window.findChild<QMessageBox*>("recoveryDialog");
    QVERIFY(box && box->isVisible());
    box->findChild<QPushButton*>("restoreButton")->click();
    QVERIFY(g.loaded.count() > 0 || g.loaded.wait(60000));
    QMessageBox* error = nullptr;
    QTRY_VERIFY((error = g.window.findChild<QMessageBox*>("errorDialog")) != nullptr);
    QCOMPARE(error->windowTitle(), QString("Cannot restore labels"));
    QVERIFY2(error->text().contains("the cloud was changed after the labels were saved"),
             qPrintable(error->text()));
    // The cloud is as the file holds it, nothing applied, and the recovery stays for later.
    QVERIFY(g.labels() == std::vector<uint32_t>(painted.size(), core::kUnlabelled));
    QVERIFY(!g.window.isWindowModified());
    const QStringList kept =
        QDir(ui::LabelDocument::recoveryFolder()).entryList({"*.labels.pending"}, QDir::Files);
    QCOMPARE(kept.size(), 1);
  }

  void anUnreadableRecoveryFileIsReportedAndKept() {
    test::TempDir dir;
    std::size_t front = 0;
    const std::string path = writeTemp(dir, "layers.ply", twoLayers(&front));
    const QString recovery = ui::LabelDocument::recoveryPathFor(QString::fromStdString(path));
    QVERIFY(QDir().mkpath(ui::LabelDocument::recoveryFolder()));
    {
      QFile f(recovery);
      QVERIFY(f.open(QIODevice::WriteOnly));
      f.write("peduncle-labels 1\nthis is not what autosave writes\n");
    }
    Fixture g;
    g.window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&g.window));
    g.window.checkRecovery();
    QVERIFY(!g.window.findChild<QMessageBox*>("recoveryDialog"));  // nothing to restore
    auto* warning = g.window.findChild<QMessageBox*>("unreadableRecoveryDialog");
    QVERIFY(warning && warning->isVisible());
    const QString kept = recovery + ".unreadable";
    QVERIFY2(warning->text().contains(kept), qPrintable(warning->text()));
    QVERIFY(warning->text().contains("cannot be read"));
    QVERIFY(QFileInfo::exists(kept));
    warning->accept();
    QTRY_VERIFY(!g.window.findChild<QMessageBox*>("unreadableRecoveryDialog"));
    // Said once: the next start is quiet, and the file is still there.
    g.window.checkRecovery();
    QVERIFY(!g.window.findChild<QMessageBox*>("unreadableRecoveryDialog"));
    QVERIFY(QFileInfo::exists(kept));
  }

  void closeAsksAndPageDownSavesAndMoves() {
    test::TempDir dir;
    std::size_t front = 0;
    const std::string a = writeTemp(dir, "a.ply", twoLayers(&front));
    const std::string b = writeTemp(dir, "b.ply", twoColours());
    Fixture f;
    f.window.openFiles({QString::fromStdString(a), QString::fromStdString(b)});
    QVERIFY(f.open(a));
    f.key(Qt::Key_B);
    f.key(Qt::Key_2);
    f.stroke({f.centre(), f.centre() + QPoint(5, 5)});
    const std::vector<uint32_t> painted = f.labels();
    // Close with unsaved labels: Cancel keeps the window and the labels.
    answerModal(QMessageBox::Cancel);
    QVERIFY(!f.window.close());
    QVERIFY(f.window.isVisible());
    QVERIFY(f.labels() == painted);
    // PageDown saves and opens the next cloud.
    const int before = f.loaded.count();
    f.key(Qt::Key_PageDown);
    QVERIFY(f.loaded.count() > before || f.loaded.wait(60000));
    QCOMPARE(f.window.currentPath(), QString::fromStdString(b));
    QVERIFY(core::readCloud(a).value().cloud.labels() == painted);
    f.window.cloudList()->waitForCounts();
    QVERIFY2(f.window.cloudList()->progressText(QString::fromStdString(a)) != "0.0 %",
             qPrintable(f.window.cloudList()->progressText(QString::fromStdString(a))));
    QCOMPARE(f.window.cloudList()->progressText(QString::fromStdString(b)), QString("0.0 %"));
  }

  void colourModesMatchTheirBaselines() {
    // A fixed scene: the two-colour plane with a labelled stripe and scores rising along x.
    auto cloud = twoColours();
    std::vector<float> scores(cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      cloud.positions()[i].z() = 0.2f;  // closer: the plane fills more of the picture
      const Eigen::Vector3f& p = cloud.positions()[i];
      scores[i] = p.x() * 30.0f;
      if (std::abs(p.y()) < 0.01f)
        cloud.labels()[i] = p.x() < -0.02f  ? core::kOtherPlant
                            : p.x() < 0.02f ? core::kPeduncle
                                            : core::kPepper;
    }
    cloud.setScores(scores);
    // A bare view of a fixed size, so the pictures do not depend on the window's layout.
    ui::CloudView view;
    view.resize(640, 480);
    view.show();
    QVERIFY(QTest::qWaitForWindowExposed(&view));
    view.setCloud(std::make_shared<const core::LabeledCloud>(cloud));
    view.setPointSize(4);
    view.setLabelOpacity(0.6f);
    view.renderNow();
    // Each class's region on screen: the pixel at the centre of each of its points (the 4 px
    // squares do not touch, so a centre pixel shows that point's colour alone).
    std::vector<std::vector<QPoint>> regions(4);
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const QPoint q = view.projectPoint(cloud.positions()[i]);
      if (q.x() >= 0)
        regions[cloud.labels()[i]].push_back(q);
    }
    for (const auto& r : regions)
      QVERIFY2(r.size() > 100, qPrintable(QString("a region of %1 pixels").arg(r.size())));
    const QString baselines = PEDUNCLE_UI_BASELINES;
    const bool update = qEnvironmentVariableIsSet("PEDUNCLE_UPDATE_BASELINES");
    const std::pair<ui::ColourMode, const char*> modes[] = {
        {ui::ColourMode::Rgb, "mode_rgb"},
        {ui::ColourMode::LabelsOverRgb, "mode_labels_over_rgb"},
        {ui::ColourMode::Labels, "mode_labels"},
        {ui::ColourMode::Score, "mode_score"}};
    auto shoot = [&](ui::ColourMode mode) {
      view.setColourMode(mode);
      view.renderNow();
      QApplication::processEvents();
      return view.grabFramebuffer().convertToFormat(QImage::Format_RGB32);
    };
    std::vector<QImage> shots;
    std::map<std::string, QImage> baselineOf;
    for (const auto& [mode, name] : modes) {
      const QImage shot = shoot(mode);
      QCOMPARE(shot.size(), QSize(640, 480));
      const QString file = baselines + "/" + name + ".png";
      if (qEnvironmentVariableIsSet("PEDUNCLE_SCREENSHOT_DIR"))
        shot.save(qEnvironmentVariable("PEDUNCLE_SCREENSHOT_DIR") + "/" + name + ".png");
      if (update)
        QVERIFY(shot.save(file));
      const QImage baseline = QImage(file).convertToFormat(QImage::Format_RGB32);
      QVERIFY2(!baseline.isNull(), qPrintable("no baseline " + file));
      baselineOf[name] = baseline;
      // The whole frame (background, gaps) loosely, each class region tightly.
      const auto [mean, share] = imageDifference(shot, baseline);
      QVERIFY2(mean < 3.0 && share < 0.01,
               qPrintable(QString("%1: mean difference %2, %3 of pixels differ")
                              .arg(name)
                              .arg(mean)
                              .arg(share)));
      for (uint32_t c = 0; c < regions.size(); ++c) {
        const double d = regionDifference(shot, baseline, regions[c]);
        QVERIFY2(
            d <= kRegionTolerance,
            qPrintable(
                QString("%1, class %2: region differs by %3 per channel").arg(name).arg(c).arg(d)));
      }
      shots.push_back(shot);
    }
    // Independent of the baselines: in the labels mode each region has its class's colour
    // from the label schema.
    for (uint32_t c = 0; c < regions.size(); ++c) {
      const core::Rgb expected = core::LabelSchema::instance().find(c)->colour;
      const QColor got = regionMean(shots[2], regions[c]);
      QVERIFY2(std::abs(got.red() - expected[0]) + std::abs(got.green() - expected[1]) +
                       std::abs(got.blue() - expected[2]) <=
                   3 * 12,
               qPrintable(QString("class %1 is drawn %2,%3,%4")
                              .arg(c)
                              .arg(got.red())
                              .arg(got.green())
                              .arg(got.blue())));
    }
    // The modes really differ from each other.
    for (std::size_t i = 0; i < shots.size(); ++i)
      for (std::size_t j = i + 1; j < shots.size(); ++j)
        QVERIFY2(imageDifference(shots[i], shots[j]).second > 0.01,
                 qPrintable(QString("modes %1 and %2 look alike").arg(i).arg(j)));

    // The comparison catches a one-class colour swap: draw with a deliberately wrong palette
    // (peduncle points in the pepper colour and the other way round) and the two regions fail
    // by far, while the regions whose colour is unchanged still pass.
    auto swapped = cloud;
    for (auto& l : swapped.labels())
      l = l == core::kPeduncle ? core::kPepper : l == core::kPepper ? core::kPeduncle : l;
    view.setCloud(std::make_shared<const core::LabeledCloud>(swapped));
    view.renderNow();
    for (const auto& [mode, name] :
         {std::pair<ui::ColourMode, const char*>{ui::ColourMode::Labels, "mode_labels"},
          {ui::ColourMode::LabelsOverRgb, "mode_labels_over_rgb"}}) {
      const QImage wrong = shoot(mode);
      const QImage& baseline = baselineOf[name];
      for (uint32_t c : {core::kPepper, core::kPeduncle}) {
        const double d = regionDifference(wrong, baseline, regions[c]);
        QVERIFY2(
            d > 5 * kRegionTolerance,
            qPrintable(QString("%1: swapped class %2 differs by only %3").arg(name).arg(c).arg(d)));
      }
      for (uint32_t c : {core::kUnlabelled, core::kOtherPlant})
        QVERIFY(regionDifference(wrong, baseline, regions[c]) <= kRegionTolerance);
    }
  }
};

int main(int argc, char** argv) {
  QSurfaceFormat::setDefaultFormat(peduncle::ui::CloudView::defaultSurfaceFormat());
  QApplication app(argc, argv);
  QApplication::setOrganizationName("PeduncleStudioLabellingTests");
  LabellingTest test;
  return QTest::qExec(&test, argc, argv);
}

#include "LabellingTest.moc"
