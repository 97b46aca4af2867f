// The labelling view on a 1M-point cloud (issue 6's goals): applying a stroke and updating the
// view, the frame time under the display's renderer (Xvfb's software renderer in CI), and Open
// to first frame of a 1M-point binary PLY. References from the same run: rebuilding the scene
// (what an update in place avoids) and PCL's PLY loader. Rebuilding draws a frame (setCloud
// renders), so it is compared only with the stroke timed with its frame; the stroke without a
// frame is reported on its own.
//
//   xvfb-run -a -s "-screen 0 1280x1024x24" ./build/tests/bench/peduncle_bench_view

#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <QApplication>
#include <QSurfaceFormat>

#include "RatioReporter.h"
#include "TestSupport.h"
#include "peduncle/core/io/CloudIO.h"
#include "peduncle/ui/CloudLoadJob.h"
#include "peduncle/ui/CloudView.h"
#include "peduncle/ui/LabelDocument.h"

using namespace peduncle;

namespace {

constexpr std::size_t kPoints = 1'000'000;

struct Scene {
  test::TempDir dir;
  std::string ply;
  std::shared_ptr<core::LoadedCloud> loaded;
  std::unique_ptr<ui::CloudView> view;
  std::unique_ptr<ui::LabelDocument> doc;
  Scene() {
    ply = dir.file("million.ply");
    auto cloud = test::makeCloud(kPoints, false);
    for (auto& l : cloud.labels())
      l = 0;
    if (!core::writeCloud(ply, cloud).ok())
      std::abort();
    loaded = std::make_shared<core::LoadedCloud>(core::readCloud(ply).value());
    view = std::make_unique<ui::CloudView>();
    view->resize(1280, 900);
    view->show();
    QApplication::processEvents();
    view->setCloud(std::shared_ptr<const core::LabeledCloud>(loaded, &loaded->cloud));
    view->setColourMode(ui::ColourMode::LabelsOverRgb);
    view->renderNow();
    doc = std::make_unique<ui::LabelDocument>(QString::fromStdString(ply), loaded);
  }
  /// A brush stroke: the points a 60-pixel brush takes along a short drag across the middle.
  std::vector<uint32_t> stroke(int shift) {
    view->setBrushRadius(60);
    std::vector<uint32_t> all;
    for (int x = 0; x < 120; x += 10) {
      auto s = view->brushSelection(QPoint(500 + x + shift, 450));
      all.insert(all.end(), s.begin(), s.end());
    }
    std::sort(all.begin(), all.end());
    all.erase(std::unique(all.begin(), all.end()), all.end());
    return all;
  }
};

Scene& scene() {
  static Scene s;
  return s;
}

void BM_StrokeApplyAndColourUpdate1M(benchmark::State& state) {
  Scene& s = scene();
  const auto a = s.stroke(0);
  uint32_t label = 1;
  for (auto _ : state) {
    s.doc->apply(a, label);     // labels + undo step
    s.view->refreshColours(a);  // colour array in place
    label = label == 1 ? 2 : 1;
  }
  state.counters["stroke_points"] = double(a.size());
}

void BM_StrokeApplyAndFrame1M(benchmark::State& state) {
  Scene& s = scene();
  const auto a = s.stroke(40);
  uint32_t label = 1;
  for (auto _ : state) {
    s.doc->apply(a, label);
    s.view->refreshColours(a);
    s.view->renderNow();
    label = label == 1 ? 2 : 1;
  }
}

void BM_Frame1M(benchmark::State& state) {
  Scene& s = scene();
  for (auto _ : state) {
    s.view->orbit(0.5);
    s.view->renderNow();
  }
}

void BM_BrushMove1M(benchmark::State& state) {
  Scene& s = scene();
  int x = 0;
  s.view->brushSelection(QPoint(500, 450));  // the projection once per camera pose
  for (auto _ : state) {
    benchmark::DoNotOptimize(s.view->brushSelection(QPoint(500 + x, 450)).size());
    x = (x + 3) % 200;
  }
}

void BM_RebuildScene1M(benchmark::State& state) {
  Scene& s = scene();
  for (auto _ : state) {
    s.view->setCloud(std::shared_ptr<const core::LabeledCloud>(s.loaded, &s.loaded->cloud));
  }  // setCloud draws the first frame itself
}

void BM_OpenToFirstFrame1M(benchmark::State& state) {
  Scene& s = scene();
  ui::CloudView view;
  view.resize(1280, 900);
  view.show();
  QApplication::processEvents();
  for (auto _ : state) {
    auto loaded = std::make_shared<core::LoadedCloud>(
        ui::readCloudAndSidecar(QString::fromStdString(s.ply), nullptr, nullptr).value());
    view.setCloud(std::shared_ptr<const core::LabeledCloud>(loaded, &loaded->cloud));
  }  // setCloud draws the first frame itself
}

void BM_PclLoadPly1M(benchmark::State& state) {
  Scene& s = scene();
  for (auto _ : state) {
    pcl::PointCloud<pcl::PointXYZRGB> cloud;
    if (pcl::io::loadPLYFile(s.ply, cloud) != 0 || cloud.size() != kPoints)
      state.SkipWithError("PCL could not read the file");
  }
}

BENCHMARK(BM_BrushMove1M)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_StrokeApplyAndColourUpdate1M)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_StrokeApplyAndFrame1M)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_Frame1M)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_RebuildScene1M)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_OpenToFirstFrame1M)->Unit(benchmark::kMillisecond)->MinTime(3.0);
BENCHMARK(BM_PclLoadPly1M)->Unit(benchmark::kMillisecond)->MinTime(3.0);

}  // namespace

int main(int argc, char** argv) {
  QSurfaceFormat::setDefaultFormat(peduncle::ui::CloudView::defaultSurfaceFormat());
  QApplication app(argc, argv);
  return bench::runWithRatios(argc, argv,
                              {// Both sides draw one frame.
                               {"BM_StrokeApplyAndFrame1M", "BM_RebuildScene1M"},
                               {"BM_StrokeApplyAndFrame1M", "BM_Frame1M"},
                               // Both end with the cloud in memory (ours also draws a frame).
                               {"BM_OpenToFirstFrame1M", "BM_PclLoadPly1M"}});
}
