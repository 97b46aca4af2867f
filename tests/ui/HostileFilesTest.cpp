// The app with hostile files: every cloud of the fuzzing regression corpus (tests/fuzz/
// regression/{ply,pcd,text}), opened over a cloud with labels, gives the load-error dialog
// naming the file, and the open cloud, its labels and its unsaved strokes stay, unasked (the
// question about unsaved labels comes once a cloud has loaded).

#include <QAbstractButton>
#include <QElapsedTimer>
#include <QMessageBox>
#include <QSignalSpy>
#include <QStandardPaths>
#include <QSurfaceFormat>
#include <QtTest/QtTest>
#include <filesystem>
#include <memory>
#include <numeric>

#include "TestSupport.h"
#include "UiTestSupport.h"
#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/io/CloudIO.h"
#include "peduncle/ui/CloudView.h"
#include "peduncle/ui/LabelDocument.h"
#include "peduncle/ui/MainWindow.h"

using namespace peduncle;
namespace fs = std::filesystem;

namespace {

std::vector<fs::path> hostileClouds() {
  std::vector<fs::path> files;
  for (const char* reader : {"ply", "pcd", "text"}) {
    const fs::path dir = fs::path(PEDUNCLE_SOURCE_DIR) / "tests/fuzz/regression" / reader;
    for (const auto& e : fs::directory_iterator(dir))
      if (e.is_regular_file())
        files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

/// Clicks `button` of the next modal dialog, whenever it appears (polled); the flag says when.
std::shared_ptr<bool> answerModal(QMessageBox::StandardButton button) {
  auto answered = std::make_shared<bool>(false);
  auto* poll = new QTimer(qApp);
  QObject::connect(poll, &QTimer::timeout, [poll, button, answered] {
    if (auto* box = qobject_cast<QMessageBox*>(QApplication::activeModalWidget())) {
      poll->stop();
      poll->deleteLater();
      *answered = true;
      box->button(button)->click();
    }
  });
  poll->start(20);
  return answered;
}

}  // namespace

class HostileFilesTest : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase() { QStandardPaths::setTestModeEnabled(true); }
  void init() { test::resetAppState(); }

  void everyHostileCloudGivesTheErrorDialogAndKeepsTheOpenCloud() {
    test::TempDir dir;
    const std::string good = dir.file("good.pcd");
    QVERIFY(core::writeCloud(good, test::makeCloud(2000, false)).ok());
    ui::MainWindow w;
    QVERIFY(test::showWindow(w, {900, 700}));
    QSignalSpy loaded(&w, &ui::MainWindow::cloudLoaded);
    QSignalSpy failed(&w, &ui::MainWindow::loadFailed);
    w.openFile(QString::fromStdString(good));
    QVERIFY(loaded.count() > 0 || loaded.wait(60000));
    const auto labelsBefore = w.document()->cloud().labels();
    const auto files = hostileClouds();
    QVERIFY(files.size() >= 10);
    qint64 slowest = 0;
    for (const auto& f : files) {
      // A copy under the file's own name (the text reader goes by the extension).
      const std::string copy = dir.file(f.filename().string());
      fs::copy_file(f, copy, fs::copy_options::overwrite_existing);
      const int failures = failed.count();
      QElapsedTimer clock;
      clock.start();
      QVERIFY(w.openFile(QString::fromStdString(copy)));
      QVERIFY2(failed.count() > failures || failed.wait(30000), copy.c_str());
      slowest = std::max(slowest, clock.elapsed());
      auto* box = w.findChild<QMessageBox*>("loadErrorDialog");
      QVERIFY(box);
      QVERIFY(box->isVisible());
      QVERIFY2(box->text().contains(QString::fromStdString(f.filename().string())),
               qPrintable(box->text()));
      box->accept();
      QCOMPARE(w.currentPath(), QFileInfo(QString::fromStdString(good)).absoluteFilePath());
      QVERIFY(w.current() && w.current()->cloud.size() == 2000);
      QVERIFY(w.document()->cloud().labels() == labelsBefore);
    }
    qInfo("%zu hostile clouds refused; the slowest dialog came after %lld ms", files.size(),
          static_cast<long long>(slowest));
  }

  void unsavedStrokesStayWhenTheNextFileIsHostile() {
    test::TempDir dir;
    const std::string good = dir.file("good.pcd"), other = dir.file("other.pcd");
    QVERIFY(core::writeCloud(good, test::makeCloud(2000, false)).ok());
    QVERIFY(core::writeCloud(other, test::makeCloud(500, false, 9)).ok());
    const auto onDisk = core::readCloud(good).value().cloud.labels();
    ui::MainWindow w;
    QVERIFY(test::showWindow(w, {900, 700}));
    QSignalSpy loaded(&w, &ui::MainWindow::cloudLoaded);
    QSignalSpy failed(&w, &ui::MainWindow::loadFailed);
    w.openFile(QString::fromStdString(good));
    QVERIFY(loaded.count() > 0 || loaded.wait(60000));
    // Strokes: points 0..99 become peduncle.
    std::vector<uint32_t> indices(100), labels(100, core::kPeduncle);
    std::iota(indices.begin(), indices.end(), 0u);
    w.document()->applyEach(indices, labels);
    QVERIFY(w.document()->isDirty());
    const auto painted = w.document()->cloud().labels();
    QVERIFY(painted != onDisk);
    const fs::path hostile =
        fs::path(PEDUNCLE_SOURCE_DIR) / "tests/fuzz/regression/pcd/count_a_billion_ascii.pcd";
    const std::string copy = dir.file(hostile.filename().string());
    fs::copy_file(hostile, copy);
    // Opening a hostile file asks nothing (a question would have a modal dialog up when the
    // refusal comes: the test fails on it below) and keeps the cloud with its unsaved strokes.
    bool asked = false;
    QTimer watch;
    connect(&watch, &QTimer::timeout, [&] {
      auto* box = qobject_cast<QMessageBox*>(QApplication::activeModalWidget());
      if (box && box->objectName() == "unsavedDialog") {
        asked = true;
        box->button(QMessageBox::Discard)->click();  // the choice that lost the strokes before
      }
    });
    watch.start(20);
    QVERIFY(w.openFile(QString::fromStdString(copy)));
    QVERIFY(failed.count() > 0 || failed.wait(30000));
    watch.stop();
    QVERIFY(!asked);
    auto* box = w.findChild<QMessageBox*>("loadErrorDialog");
    QVERIFY(box && box->isVisible());
    QVERIFY2(box->text().contains("values per point"), qPrintable(box->text()));
    box->accept();
    QCOMPARE(w.currentPath(), QFileInfo(QString::fromStdString(good)).absoluteFilePath());
    QVERIFY(w.document()->isDirty());
    QVERIFY(w.document()->cloud().labels() == painted);
    QVERIFY(core::readCloud(good).value().cloud.labels() == onDisk);  // nothing saved unasked

    // A readable cloud asks once it has loaded: Cancel keeps the open one and its strokes ...
    const auto cancelled = answerModal(QMessageBox::Cancel);
    const int before = loaded.count();
    QVERIFY(w.openFile(QString::fromStdString(other)));
    QTRY_VERIFY_WITH_TIMEOUT(*cancelled, 60000);
    QTRY_VERIFY(!QApplication::activeModalWidget());
    QCOMPARE(loaded.count(), before);
    QCOMPARE(w.currentPath(), QFileInfo(QString::fromStdString(good)).absoluteFilePath());
    QVERIFY(w.document()->cloud().labels() == painted);
    // ... and Discard opens it, leaving the first cloud's file as it was.
    answerModal(QMessageBox::Discard);
    QVERIFY(w.openFile(QString::fromStdString(other)));
    QVERIFY(loaded.count() > before || loaded.wait(60000));
    QCOMPARE(w.currentPath(), QFileInfo(QString::fromStdString(other)).absoluteFilePath());
    QCOMPARE(w.current()->cloud.size(), std::size_t(500));
    QVERIFY(core::readCloud(good).value().cloud.labels() == onDisk);
  }
};

int main(int argc, char** argv) {
  QSurfaceFormat::setDefaultFormat(peduncle::ui::CloudView::defaultSurfaceFormat());
  QApplication app(argc, argv);
  QApplication::setOrganizationName("PeduncleStudioTests");
  HostileFilesTest test;
  return QTest::qExec(&test, argc, argv);
}

#include "HostileFilesTest.moc"
