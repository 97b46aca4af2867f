// A fused-scan-sized cloud in the app (issue 14's "big clouds"): 20M points of crop-row scenes
// side by side, opened in the real MainWindow under the display's renderer (Xvfb's software GL
// in CI). Measured: open to first frame (against PCL's PLY loader on the same file, same run),
// peak resident memory, a brush query per move, a stroke applied to the labels and the view, a
// frame while the camera moves (the level of detail) and the full frame when it stops.
//
//   xvfb-run -a -s "-screen 0 1600x1000x24" build/tests/bench/peduncle_bench_bigcloud
//       [--points N (20000000)] [--cloud PATH] [--repeats R (3)]
//
// The cloud is written once from the generator (12 crop-row scenes of the scenes preset, each
// copied many times with its own turn about the vertical and place in a wall of plants) to
// PATH, by default bigcloud-N.ply beside the executable, and reused while it is there.

#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>
#include <sys/resource.h>

#include <QApplication>
#include <QElapsedTimer>
#include <QSignalSpy>
#include <QStandardPaths>
#include <QSurfaceFormat>
#include <QtTest/QtTest>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "peduncle/core/io/CloudIO.h"
#include "peduncle/core/synth/Synth.h"
#include "peduncle/core/synth/SynthDataset.h"
#include "peduncle/ui/CloudView.h"
#include "peduncle/ui/LabelDocument.h"
#include "peduncle/ui/MainWindow.h"

using namespace peduncle;

namespace {

long peakResidentMiB() {
  struct rusage usage {};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024;
}

long residentMiB() {
  std::ifstream statm("/proc/self/statm");
  long size = 0, resident = 0;
  statm >> size >> resident;
  return resident * (sysconf(_SC_PAGESIZE) / 1024) / 1024;
}

/// `points` points of crop-row scenes in a wall, 0.35 m apart across and 0.6 m apart up, each
/// copy of one of 12 generated scenes turned about the vertical (y, gravity) by its own angle.
core::LabeledCloud makeWall(std::size_t points) {
  const auto spec = core::scenesPreset();
  const int kinds = 12;
  std::vector<core::LabeledCloud> scenes(kinds);
  std::vector<std::thread> workers;
  for (int t = 0; t < 2; ++t)
    workers.emplace_back([&, t] {
      for (int k = t; k < kinds; k += 2)
        scenes[k] = core::generateSceneCloud(spec.clouds[k].params);
    });
  for (auto& w : workers)
    w.join();
  core::LabeledCloud wall;
  wall.reserve(points);
  std::mt19937 rng(14);
  std::uniform_real_distribution<float> turn(-0.6f, 0.6f);
  const int columns = static_cast<int>(std::ceil(std::sqrt(double(points) / 11500.0)));
  for (int copy = 0; wall.size() < points; ++copy) {
    const auto& scene = scenes[copy % kinds];
    Eigen::Vector3f centre = Eigen::Vector3f::Zero();
    for (const auto& p : scene.positions())
      centre += p;
    centre /= float(scene.size());
    const Eigen::Matrix3f r = Eigen::AngleAxisf(turn(rng), Eigen::Vector3f::UnitY()).matrix();
    const Eigen::Vector3f at(0.35f * float(copy % columns), 0.6f * float(copy / columns), 0.55f);
    for (std::size_t i = 0; i < scene.size() && wall.size() < points; ++i)
      wall.addPoint(r * (scene.positions()[i] - centre) + at, scene.colours()[i],
                    scene.labels()[i]);
  }
  return wall;
}

struct Timing {
  std::vector<double> ms;
  void add(double v) { ms.push_back(v); }
  double median() const {
    auto s = ms;
    std::sort(s.begin(), s.end());
    return s.empty() ? 0 : s[s.size() / 2];
  }
  double max() const { return ms.empty() ? 0 : *std::max_element(ms.begin(), ms.end()); }
};

void report(const char* what, const Timing& t, const char* unit = "ms") {
  std::printf("  %-52s median %9.1f %s, max %9.1f %s (%zu runs)\n", what, t.median(), unit, t.max(),
              unit, t.ms.size());
}

}  // namespace

int main(int argc, char** argv) {
  std::size_t points = 20'000'000;
  int repeats = 3;
  bool reference = true;
  std::string path;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string key = argv[i];
    if (key == "--points")
      points = std::stoull(argv[i + 1]);
    else if (key == "--cloud")
      path = argv[i + 1];
    else if (key == "--reference")
      reference = std::string(argv[i + 1]) != "no";
    else if (key == "--repeats")
      repeats = std::max(1, std::atoi(argv[i + 1]));
  }
  if (path.empty())
    path = (std::filesystem::path(argv[0]).parent_path() /
            ("bigcloud-" + std::to_string(points) + ".ply"))
               .string();
  if (!std::filesystem::exists(path)) {
    std::printf("writing %zu points to %s\n", points, path.c_str());
    QElapsedTimer t;
    t.start();
    const auto status = core::writeCloud(path, makeWall(points));
    if (!status.ok()) {
      std::fprintf(stderr, "%s\n", status.error().message().c_str());
      return 1;
    }
    std::printf("  written in %.1f s\n", t.elapsed() / 1000.0);
  }
  std::printf("cloud %s (%.0f MB)\n", path.c_str(), double(std::filesystem::file_size(path)) / 1e6);

  QSurfaceFormat::setDefaultFormat(ui::CloudView::defaultSurfaceFormat());
  QApplication app(argc, argv);
  QStandardPaths::setTestModeEnabled(true);
  QApplication::setOrganizationName("PeduncleStudioBigCloudBench");
  std::printf("resident before opening: %ld MiB\n", residentMiB());

  Timing open;
  ui::MainWindow w;
  w.resize(1600, 950);
  w.show();
  if (!QTest::qWaitForWindowExposed(&w))
    return 1;
  QSignalSpy loaded(&w, &ui::MainWindow::cloudLoaded);
  QElapsedTimer sinceOpen;
  for (int r = 0; r < repeats; ++r) {
    QElapsedTimer t;
    t.start();
    w.openFile(QString::fromStdString(path));
    if (!(loaded.count() > r || loaded.wait(600000))) {
      std::fprintf(stderr, "the cloud did not open\n");
      return 1;
    }
    open.add(double(t.nsecsElapsed()) / 1e6);
    sinceOpen.start();
    std::printf("  open %d: %.0f ms, resident %ld MiB, peak %ld MiB\n", r + 1, open.ms.back(),
                residentMiB(), peakResidentMiB());
  }
  const long peakOpen = peakResidentMiB();
  ui::CloudView* view = w.view();
  std::printf("  first frame draws %zu points\n", view->drawnPoints());

  // The camera stands: the visible points of the pose (and the brush's projection).
  Timing settle, spacingReady, settleSpaced, still, moving;
  auto settleAfterTurns = [&](Timing& out) {
    for (int r = 0; r < repeats; ++r) {
      view->orbit(3);
      view->renderNow();
      QElapsedTimer t;
      t.start();
      view->settleNow();
      out.add(double(t.nsecsElapsed()) / 1e6);
    }
  };
  settleAfterTurns(settle);
  // The surface spacing (once per cloud, on a worker from the first frame on; the tools splat
  // by the point size until it is there).
  view->waitForSurfaceSpacing();
  spacingReady.add(double(sinceOpen.nsecsElapsed()) / 1e6);
  settleAfterTurns(settleSpaced);
  const std::size_t stillPoints = view->drawnPoints();
  for (int r = 0; r < repeats; ++r) {
    QElapsedTimer t;
    t.start();
    view->renderNow();
    still.add(double(t.nsecsElapsed()) / 1e6);
  }
  // Brush moves over the middle of the view (60 px radius), and a stroke of the most points one
  // move took applied: labels with an undo step, the app's reaction, the colours in place.
  struct Strokes {
    Timing brush, stroke, frame, settle;
    std::size_t points = 0;
  };
  auto strokes = [&](Strokes& out) {
    view->setBrushRadius(60);
    std::vector<uint32_t> taken;
    for (int k = 0; k < 200; ++k) {
      const QPoint at(view->width() / 3 + (k * 7) % (view->width() / 3),
                      view->height() / 3 + (k * 13) % (view->height() / 3));
      QElapsedTimer t;
      t.start();
      auto sel = view->brushSelection(at);
      out.brush.add(double(t.nsecsElapsed()) / 1e6);
      if (sel.size() > taken.size())
        taken = std::move(sel);
    }
    out.points = taken.size();
    for (int r = 0; r < 2 * repeats; ++r) {
      QElapsedTimer t;
      t.start();
      w.document()->apply(taken, r % 2 ? 1 : 2);
      out.stroke.add(double(t.nsecsElapsed()) / 1e6);
      t.restart();
      view->renderNow();
      out.frame.add(double(t.nsecsElapsed()) / 1e6);
    }
  };
  Strokes wall, plant;
  strokes(wall);
  // Zoomed in on one plant of the wall, as one labels.
  {
    Eigen::AlignedBox3f box;
    const auto& positions = w.document()->cloud().positions();
    for (std::size_t i = 0; i < 11000; ++i)
      box.extend(positions[i]);
    view->flyTo(box);
    view->renderNow();
    QElapsedTimer t;
    t.start();
    view->settleNow();
    plant.settle.add(double(t.nsecsElapsed()) / 1e6);
  }
  const std::size_t plantPoints = view->drawnPoints();
  strokes(plant);
  // Frames while the camera moves.
  std::size_t movingPoints = 0;
  for (int r = 0; r < 3 * repeats; ++r) {
    view->orbit(2);
    QElapsedTimer t;
    t.start();
    view->renderNow();
    moving.add(double(t.nsecsElapsed()) / 1e6);
    movingPoints = view->drawnPoints();
  }
  const long peakAll = peakResidentMiB();
  Timing pcl;
  for (int r = 0; r < (reference ? repeats : 0); ++r) {
    QElapsedTimer t;
    t.start();
    pcl::PointCloud<pcl::PointXYZRGB> cloud;
    if (pcl::io::loadPLYFile(path, cloud) != 0 || cloud.size() != points)
      std::fprintf(stderr, "PCL could not read the file\n");
    pcl.add(double(t.nsecsElapsed()) / 1e6);
  }
  std::printf("\n%zu points:\n", points);
  report("open to first frame (MainWindow::openFile)", open);
  report("camera stops -> visible points drawn (settleNow)", settle);
  report("surface spacing ready, after the last open's frame", spacingReady);
  report("camera stops -> visible points, with the spacing", settleSpaced);
  std::printf("  %-52s %zu points\n", "still frame draws", stillPoints);
  report("still frame", still);
  std::printf("  %-52s %zu points\n", "moving frame draws", movingPoints);
  report("moving frame (orbit 2 degrees)", moving);
  for (const auto* v : {&wall, &plant}) {
    std::printf(" %s:\n", v == &wall ? "the whole wall in view" : "zoomed in on one plant");
    if (v == &plant) {
      report("camera stops -> visible points", v->settle);
      std::printf("  %-52s %zu points\n", "still frame draws", plantPoints);
    }
    report("brush query per move (60 px)", v->brush);
    std::printf("  %-52s %zu points\n", "stroke (the largest move)", v->points);
    report("stroke applied (labels, undo step, colours)", v->stroke);
    report("stroke's frame", v->frame);
  }
  report("reference: PCL's loadPLYFile (PointXYZRGB)", pcl);
  std::printf("  ratio open / PCL load: %.2f\n", open.median() / pcl.median());
  std::printf(
      "  peak resident after the opens %ld MiB, after everything %ld MiB (before the PCL "
      "reference)\n",
      peakOpen, peakAll);
  return 0;
}
