// The app with hostile files: every cloud of the fuzzing regression corpus (tests/fuzz/
// regression/{ply,pcd,text}), opened over a cloud with labels, gives the load-error dialog
// naming the file, and the open cloud, its labels and (after the save prompt) its strokes stay.

#include <QAbstractButton>
#include <QElapsedTimer>
#include <QMessageBox>
#include <QSignalSpy>
#include <QStandardPaths>
#include <QSurfaceFormat>
#include <QtTest/QtTest>
#include <filesystem>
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

/// Clicks `button` of the application's modal dialog as soon as it appears.
void answerModal(QMessageBox::StandardButton button) {
  QTimer::singleShot(100, [button] {
    if (auto* box = qobject_cast<QMessageBox*>(QApplication::activeModalWidget()))
      box->button(button)->click();
  });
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
    w.resize(900, 700);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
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
    const std::string good = dir.file("good.pcd");
    QVERIFY(core::writeCloud(good, test::makeCloud(2000, false)).ok());
    ui::MainWindow w;
    w.resize(900, 700);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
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
    const fs::path hostile =
        fs::path(PEDUNCLE_SOURCE_DIR) / "tests/fuzz/regression/pcd/count_a_billion_ascii.pcd";
    const std::string copy = dir.file(hostile.filename().string());
    fs::copy_file(hostile, copy);
    // Opening another cloud asks about the unsaved labels first: keep them (Save).
    answerModal(QMessageBox::Save);
    QVERIFY(w.openFile(QString::fromStdString(copy)));
    QVERIFY(failed.count() > 0 || failed.wait(30000));
    auto* box = w.findChild<QMessageBox*>("loadErrorDialog");
    QVERIFY(box && box->isVisible());
    QVERIFY2(box->text().contains("values per point"), qPrintable(box->text()));
    box->accept();
    QCOMPARE(w.currentPath(), QFileInfo(QString::fromStdString(good)).absoluteFilePath());
    QVERIFY(w.document()->cloud().labels() == painted);
    // ... and the strokes are in the file too.
    auto reread = core::readCloud(good);
    QVERIFY(reread.ok());
    QVERIFY(reread.value().cloud.labels() == painted);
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
