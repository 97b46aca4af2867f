// GUI tests of the main window under a real (virtual) display: open clouds, render, grab the
// frame buffer and look at the pixels; bad files give a dialog and keep the open cloud.

#include <QAction>
#include <QDialogButtonBox>
#include <QDockWidget>
#include <QLabel>
#include <QLineEdit>
#include <QMessageBox>
#include <QMimeData>
#include <QProgressBar>
#include <QPushButton>
#include <QScrollArea>
#include <QSignalSpy>
#include <QStandardPaths>
#include <QSurfaceFormat>
#include <QTimer>
#include <QtTest/QtTest>
#include <set>

#include "TestSupport.h"
#include "UiTestSupport.h"
#include "peduncle/core/io/CloudIO.h"
#include "peduncle/ui/CloudView.h"
#include "peduncle/ui/MainWindow.h"

using namespace peduncle;

namespace {

/// Share of pixels that differ from the view's background, and the number of distinct colours.
struct ImageStats {
  double foreground = 0;
  std::size_t colours = 0;
};

ImageStats statsOf(const QImage& image) {
  ImageStats s;
  if (image.isNull())
    return s;
  const QRgb background = qRgb(20, 23, 28);  // CloudView's background, 0.08 0.09 0.11
  std::set<QRgb> colours;
  std::size_t fg = 0;
  for (int y = 0; y < image.height(); ++y)
    for (int x = 0; x < image.width(); ++x) {
      const QRgb p = image.pixel(x, y) | 0xff000000u;
      if (std::abs(qRed(p) - qRed(background)) + std::abs(qGreen(p) - qGreen(background)) +
              std::abs(qBlue(p) - qBlue(background)) >
          12)
        ++fg;
      if (colours.size() < 100000)
        colours.insert(p);
    }
  s.foreground = double(fg) / double(image.width() * image.height());
  s.colours = colours.size();
  return s;
}

QImage grab(ui::MainWindow& w) {
  QApplication::processEvents();
  return w.view()->grabFramebuffer();
}

QString describeCamera(const ui::CloudView& v) {
  auto p = v.cameraPosition(), d = v.cameraDirection(), u = v.cameraViewUp();
  return QString("position (%1 %2 %3) direction (%4 %5 %6) up (%7 %8 %9)")
      .arg(p.x())
      .arg(p.y())
      .arg(p.z())
      .arg(d.x())
      .arg(d.y())
      .arg(d.z())
      .arg(u.x())
      .arg(u.y())
      .arg(u.z());
}

bool waitLoaded(ui::MainWindow& w, QSignalSpy& spy) {
  return spy.count() > 0 || spy.wait(60000);
}

}  // namespace

class MainWindowTest : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase() { QStandardPaths::setTestModeEnabled(true); }

  void firstStartGivesTheViewMostOfTheWindow() {
    // Issue 12: at first start the docks left the 3D view a third of a 1200 px window.
    for (const QSize size : {QSize(1200, 800), QSize(1600, 1000)}) {
      test::resetAppState();  // no saved layout: a first start
      ui::MainWindow w;
      w.resize(size);
      w.show();
      QVERIFY(QTest::qWaitForWindowExposed(&w));
      QTRY_COMPARE(w.width(), size.width());
      auto* clouds = w.findChild<QDockWidget*>("cloudsDock");
      auto* labels = w.findChild<QDockWidget*>("labelsDock");
      QVERIFY(clouds && labels);
      const double share = double(w.view()->width()) / double(w.width());
      const QString what = QString("%1 px window: view %2 px (%3), clouds %4 px, labels %5 px")
                               .arg(size.width())
                               .arg(w.view()->width())
                               .arg(share, 0, 'f', 2)
                               .arg(clouds->width())
                               .arg(labels->width());
      qInfo("%s", qPrintable(what));
      // Most of the window (it was a third of 1200 px): more than half, and more than the
      // docks beside it together.
      QVERIFY2(share > 0.5 && w.view()->width() > clouds->width() + labels->width(),
               qPrintable(what));
      // The docks stay usable: both shown, the labels' page fits without clipping.
      QVERIFY2(clouds->isVisible() && clouds->width() >= 160, qPrintable(what));
      auto* area = qobject_cast<QScrollArea*>(labels->widget());
      QVERIFY(area && area->widget());
      QVERIFY2(labels->isVisible() &&
                   area->viewport()->width() >= area->widget()->minimumSizeHint().width(),
               qPrintable(what + QString(", labels page needs %1 px, has %2")
                                     .arg(area->widget()->minimumSizeHint().width())
                                     .arg(area->viewport()->width())));
      if (qEnvironmentVariableIsSet("PEDUNCLE_SCREENSHOT_DIR"))
        w.grab().save(qEnvironmentVariable("PEDUNCLE_SCREENSHOT_DIR") +
                      QString("/ui_first_start_%1.png").arg(size.width()));
      // A wider page (Review: its chart) widens the docks when raised, unclipped.
      auto* review = w.findChild<QDockWidget*>("reviewDock");
      QVERIFY(review);
      review->raise();
      auto* page = qobject_cast<QScrollArea*>(review->widget());
      QVERIFY(page && page->widget());
      QTRY_VERIFY2(page->viewport()->width() >= page->widget()->minimumSizeHint().width(),
                   qPrintable(QString("review page needs %1 px, has %2")
                                  .arg(page->widget()->minimumSizeHint().width())
                                  .arg(page->viewport()->width())));
    }
  }

  void opensARealCaptureAndRendersIt() {
    ui::MainWindow w;
    w.resize(1000, 750);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QSignalSpy loaded(&w, &ui::MainWindow::cloudLoaded);
    w.openFile(QString::fromStdString(test::dataFile("milk_cartoon_all_small_clorox.pcd")));
    QVERIFY(waitLoaded(w, loaded));
    QVERIFY(w.current());
    QCOMPARE(w.current()->cloud.size(), std::size_t(241407));
    QVERIFY(w.windowTitle().contains("milk_cartoon_all_small_clorox.pcd"));
    const QImage image = grab(w);
    const ImageStats s = statsOf(image);
    if (qEnvironmentVariableIsSet("PEDUNCLE_SCREENSHOT_DIR"))
      image.save(qEnvironmentVariable("PEDUNCLE_SCREENSHOT_DIR") + "/ui_real_capture.png");
    // The capture fills much of the view from the sensor position, in its real colours.
    QVERIFY2(s.foreground > 0.25, qPrintable(QString("foreground %1").arg(s.foreground)));
    QVERIFY2(s.colours > 500, qPrintable(QString("colours %1").arg(s.colours)));
  }

  void startsAtTheSensorViewAndRReturnsToIt() {
    ui::MainWindow w;
    w.resize(900, 700);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QSignalSpy loaded(&w, &ui::MainWindow::cloudLoaded);
    w.openFile(QString::fromStdString(test::dataFile("milk_cartoon_all_small_clorox.pcd")));
    QVERIFY(waitLoaded(w, loaded));
    auto* view = w.view();
    auto atSensorView = [&] {
      return view->cameraPosition().isZero(1e-9) &&
             (view->cameraDirection() - Eigen::Vector3d(0, 0, 1)).norm() < 1e-6 &&
             (view->cameraViewUp() - Eigen::Vector3d(0, -1, 0)).norm() < 1e-6;
    };
    QVERIFY2(atSensorView(), qPrintable(describeCamera(*view)));
    // Orbit away with the mouse (left drag rotates), then press R.
    const QPoint c(view->width() / 2, view->height() / 2);
    std::vector<QPoint> orbit{c};
    for (int dx = 0; dx <= 150; dx += 15)
      orbit.push_back(c + QPoint(dx, -30));
    test::stroke(view, orbit);
    const QImage rotated = grab(w);
    QVERIFY2((view->cameraDirection() - Eigen::Vector3d(0, 0, 1)).norm() > 1e-3,
             qPrintable(describeCamera(*view)));
    // No window manager under Xvfb: make the window active so its shortcuts apply.
    QApplication::setActiveWindow(&w);
    QTRY_VERIFY(w.isActiveWindow());
    view->setFocus();
    QTest::keyClick(view, Qt::Key_R);
    QVERIFY2(atSensorView(), qPrintable(describeCamera(*view)));
    QVERIFY(grab(w) != rotated);
  }

  void aPoseLessCloudFiftyMetresAwayIsFramedAndRReturnsThere() {
    test::TempDir dir;
    auto cloud = test::makeCloud(20000, false);
    for (auto& p : cloud.positions())
      p = Eigen::Vector3f(50.0f + p.x(), 20.0f + 0.3f * p.y(), 3.0f + p.z());
    const std::string path = dir.file("far.ply");
    QVERIFY(core::writeCloud(path, cloud).ok());
    ui::MainWindow w;
    w.resize(900, 700);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QSignalSpy loaded(&w, &ui::MainWindow::cloudLoaded);
    w.openFile(QString::fromStdString(path));
    QVERIFY(waitLoaded(w, loaded));
    auto* view = w.view();
    QCOMPARE(view->firstView().kind, core::FirstView::Kind::Framed);
    auto inView = [&] {
      std::size_t inside = 0;
      for (std::size_t i = 0; i < cloud.size(); i += 7)
        if (view->projectPoint(w.current()->cloud.positions()[i]).x() >= 0)
          ++inside;
      return double(inside) / double((cloud.size() + 6) / 7);
    };
    QVERIFY2(inView() == 1.0,
             qPrintable(QString("in view %1; %2").arg(inView()).arg(describeCamera(*view))));
    const ImageStats s = statsOf(grab(w));
    QVERIFY2(s.foreground > 0.05, qPrintable(QString("foreground %1").arg(s.foreground)));
    auto* status = w.findChild<QLabel*>("statusLabel");
    QVERIFY(status);
    QVERIFY2(status->text().contains("Framed view: the file has no sensor pose"),
             qPrintable(status->text()));
    // Orbit away, then R returns to the framed view.
    const Eigen::Vector3d first = view->cameraPosition();
    view->orbit(60.0);
    QVERIFY((view->cameraPosition() - first).norm() > 1.0);
    QApplication::setActiveWindow(&w);
    QTRY_VERIFY(w.isActiveWindow());
    view->setFocus();
    QTest::keyClick(view, Qt::Key_R);
    QVERIFY2((view->cameraPosition() - first).norm() < 1e-6, qPrintable(describeCamera(*view)));
    QCOMPARE(inView(), 1.0);
  }

  void aCloudInMillimetresIsWarnedAbout() {
    test::TempDir dir;
    auto sample = core::readCloud(PEDUNCLE_SAMPLE_DIR "/sample_01_red.ply");
    QVERIFY(sample.ok());
    auto cloud = sample.value().cloud;
    for (auto& p : cloud.positions())
      p *= 1000.0f;
    const std::string path = dir.file("mm.ply");
    QVERIFY(core::writeCloud(path, cloud).ok());
    ui::MainWindow w;
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QSignalSpy loaded(&w, &ui::MainWindow::cloudLoaded);
    w.openFile(QString::fromStdString(path));
    QVERIFY(waitLoaded(w, loaded));
    auto* box = w.findChild<QMessageBox*>("unitsWarningDialog");
    QVERIFY(box);
    QVERIFY2(box->text().contains("mm.ply") && box->text().contains("millimetres") &&
                 box->text().contains("0.001"),
             qPrintable(box->text()));
    auto* status = w.findChild<QLabel*>("statusLabel");
    QVERIFY2(status->text().contains("looks like millimetres"), qPrintable(status->text()));
    box->accept();
  }

  void colourByLabelChangesThePicture() {
    test::TempDir dir;
    auto cloud = test::makeCloud(20000, false);
    for (std::size_t i = 0; i < cloud.size(); ++i)
      cloud.colours()[i] = {90, 90, 90};
    const std::string path = dir.file("labelled.ply");
    QVERIFY(core::writeCloud(path, cloud).ok());
    ui::MainWindow w;
    w.resize(800, 600);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QSignalSpy loaded(&w, &ui::MainWindow::cloudLoaded);
    w.openFile(QString::fromStdString(path));
    QVERIFY(waitLoaded(w, loaded));
    w.view()->setColourMode(ui::ColourMode::Rgb);
    const ImageStats grey = statsOf(grab(w));
    w.view()->setColourMode(ui::ColourMode::Labels);
    const QImage labelled = grab(w);
    const ImageStats byLabel = statsOf(labelled);
    // Grey points give a handful of colours; four label colours give more, the yellow of
    // peduncle points among them.
    QVERIFY2(byLabel.colours > grey.colours,
             qPrintable(QString("%1 vs %2").arg(byLabel.colours).arg(grey.colours)));
    bool sawPeduncleYellow = false;
    for (int y = 0; y < labelled.height() && !sawPeduncleYellow; ++y)
      for (int x = 0; x < labelled.width(); ++x) {
        const QRgb p = labelled.pixel(x, y);
        if (qRed(p) > 240 && qGreen(p) > 200 && qBlue(p) < 30) {
          sawPeduncleYellow = true;
          break;
        }
      }
    QVERIFY(sawPeduncleYellow);
  }

  void aBadFileGivesADialogAndKeepsTheOpenCloud() {
    test::TempDir dir;
    const std::string good = test::dataFile("table_scene_mug_stereo_textured.pcd");
    const std::string bad = dir.file("broken.ply");
    test::writeBytes(bad,
                     "ply\nformat binary_little_endian 1.0\nelement vertex 1000\n"
                     "property float x\nproperty float y\nproperty float z\nend_header\n"
                     "short");
    ui::MainWindow w;
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QSignalSpy loaded(&w, &ui::MainWindow::cloudLoaded);
    QSignalSpy failed(&w, &ui::MainWindow::loadFailed);
    w.openFile(QString::fromStdString(good));
    QVERIFY(waitLoaded(w, loaded));
    w.openFile(QString::fromStdString(bad));
    QVERIFY(failed.count() > 0 || failed.wait(30000));
    auto* box = w.findChild<QMessageBox*>("loadErrorDialog");
    QVERIFY(box);
    QVERIFY(box->isVisible());
    QVERIFY2(box->text().contains("broken.ply") && box->text().contains("truncated binary body"),
             qPrintable(box->text()));
    QCOMPARE(w.currentPath(), QString::fromStdString(good));
    QVERIFY(w.current() && w.current()->cloud.size() == 209280);
    box->accept();
    // A missing file too.
    w.openFile(QString::fromStdString(dir.file("missing.pcd")));
    QVERIFY(failed.count() > 1 || failed.wait(30000));
    QVERIFY(failed.last().at(1).toString().contains("no such file"));
  }

  void dropAndRecentFiles() {
    test::TempDir dir;
    const std::string path = dir.file("dropped.pcd");
    QVERIFY(core::writeCloud(path, test::makeCloud(500, false)).ok());
    ui::MainWindow w;
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QSignalSpy loaded(&w, &ui::MainWindow::cloudLoaded);
    QMimeData mime;
    mime.setUrls({QUrl::fromLocalFile(QString::fromStdString(path))});
    QDragEnterEvent enter(QPoint(10, 10), Qt::CopyAction, &mime, Qt::LeftButton, Qt::NoModifier);
    QApplication::sendEvent(&w, &enter);
    QVERIFY(enter.isAccepted());
    QDropEvent drop(QPointF(10, 10), Qt::CopyAction, &mime, Qt::LeftButton, Qt::NoModifier);
    QApplication::sendEvent(&w, &drop);
    QVERIFY(waitLoaded(w, loaded));
    QCOMPARE(w.current()->cloud.size(), std::size_t(500));
    QCOMPARE(w.recentFiles().value(0), QFileInfo(QString::fromStdString(path)).absoluteFilePath());
  }

  void anRgbdFrameConvertsOnAWorkerWithProgressAndOpens() {
    // A 32 x 24 frame: colour with Qt, 16-bit depth 0.8 m in millimetres, one pixel missing.
    test::TempDir dir;
    const int kW = 32, kH = 24;
    QImage colour(kW, kH, QImage::Format_RGB888);
    colour.fill(QColor(200, 60, 30));
    QImage depth(kW, kH, QImage::Format_Grayscale16);
    for (int v = 0; v < kH; ++v) {
      auto* row = reinterpret_cast<quint16*>(depth.scanLine(v));
      for (int u = 0; u < kW; ++u)
        row[u] = (u == 3 && v == 5) ? 0 : 800;
    }
    const QString c = QString::fromStdString(dir.file("c.png"));
    const QString d = QString::fromStdString(dir.file("d.png"));
    QVERIFY(colour.save(c) && depth.save(d));
    test::writeBytes(dir.file("k.json"),
                     R"({"fx": 30, "fy": 30, "cx": 15.5, "cy": 11.5, "width": 32, "height": 24})");
    const QString out = QString::fromStdString(dir.file("frame.pcd"));
    ui::MainWindow w;
    w.resize(900, 700);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QSignalSpy loaded(&w, &ui::MainWindow::cloudLoaded);
    bool sawProgress = false, filled = false;
    auto* poll = new QTimer(&w);
    connect(poll, &QTimer::timeout, &w, [&] {
      auto* dialog = QApplication::activeModalWidget();
      if (!dialog || dialog->objectName() != "rgbdFrameDialog")
        return;
      if (!filled) {
        dialog->findChild<QLineEdit*>("rgbdColour")->setText(c);
        dialog->findChild<QLineEdit*>("rgbdDepth")->setText(d);
        dialog->findChild<QLineEdit*>("rgbdIntrinsics")
            ->setText(QString::fromStdString(dir.file("k.json")));
        dialog->findChild<QLineEdit*>("rgbdOutput")->setText(out);
        filled = true;
        dialog->findChild<QDialogButtonBox*>()->button(QDialogButtonBox::Ok)->click();
        // The conversion runs on a worker: the dialog shows its progress meanwhile.
        sawProgress = dialog->findChild<QProgressBar*>("rgbdProgress")->isVisible();
      }
    });
    poll->start(20);
    w.findChild<QAction*>("actionOpenRgbd")->trigger();  // exec() returns once converted
    poll->stop();
    QVERIFY(filled);
    QVERIFY(sawProgress);
    QVERIFY(waitLoaded(w, loaded));
    QCOMPARE(w.currentPath(), QFileInfo(out).absoluteFilePath());
    QCOMPARE(w.current()->cloud.size(), std::size_t(kW * kH - 1));
    QVERIFY(w.current()->cloud.sensorPose().present);
  }
};

int main(int argc, char** argv) {
  QSurfaceFormat::setDefaultFormat(peduncle::ui::CloudView::defaultSurfaceFormat());
  QApplication app(argc, argv);
  QApplication::setOrganizationName("PeduncleStudioTests");
  MainWindowTest test;
  return QTest::qExec(&test, argc, argv);
}

#include "MainWindowTest.moc"
