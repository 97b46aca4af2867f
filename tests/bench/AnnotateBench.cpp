// The scripted annotator (issue 12): how many user actions a pepper cloud takes to label to
// IoU 0.95 (pepper) and 0.90 (peduncle), with what the anchors offer (brush),
// with region grow and fill (tools), and with the assist dock (assist). Drives the real
// MainWindow with mouse and key events on clouds it knows the exact labels of; the window
// opens unlabelled copies. See Annotator.h for the policy and the per-action costs.
//
//   xvfb-run -a -s "-screen 0 1600x1000x24" ./build/tests/bench/peduncle_bench_annotate
//       --policy brush [--paper N] [--scenes N] [--cap N] [--json] [--verbose]

#include <QApplication>
#include <QSettings>
#include <QSignalSpy>
#include <QStandardPaths>
#include <QSurfaceFormat>
#include <QtTest/QtTest>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "Annotator.h"
#include "TestSupport.h"
#include "peduncle/ui/CloudView.h"
#include "peduncle/ui/LabelDocument.h"
#include "peduncle/ui/MainWindow.h"

using namespace peduncle;

namespace {

int usage() {
  std::fprintf(stderr,
               "usage: peduncle_bench_annotate --policy brush|tools|assist [--paper N] "
               "[--scenes N] [--cap ACTIONS_PER_PEPPER] [--json] [--verbose]\n");
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  std::optional<bench::Policy> policy;
  int paper = 6, scenes = 2, cap = 150;
  bool json = false, verbose = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> const char* { return i + 1 < argc ? argv[++i] : nullptr; };
    if (a == "--policy") {
      const char* v = next();
      policy = v ? bench::parsePolicy(v) : std::nullopt;
      if (!policy)
        return usage();
    } else if (a == "--paper" || a == "--scenes" || a == "--cap") {
      const char* v = next();
      if (!v)
        return usage();
      (a == "--paper" ? paper : a == "--scenes" ? scenes : cap) = std::atoi(v);
    } else if (a == "--json") {
      json = true;
    } else if (a == "--verbose") {
      verbose = true;
    } else {
      return usage();
    }
  }
  if (!policy)
    return usage();

  QSurfaceFormat::setDefaultFormat(ui::CloudView::defaultSurfaceFormat());
  QStandardPaths::setTestModeEnabled(true);
  QApplication app(argc, argv);
  app.setOrganizationName("PeduncleStudioBench");
  app.setApplicationName("annotate");
  QSettings().clear();

  test::TempDir dir;
  const auto clouds = bench::writeAnnotationClouds(dir.path().string(), paper, scenes);
  if (clouds.empty()) {
    std::fprintf(stderr, "could not write the clouds\n");
    return 2;
  }
  std::vector<bench::CloudOutcome> outcomes;
  {
    ui::MainWindow window;
    window.resize(1280, 860);
    window.show();
    if (!QTest::qWaitForWindowExposed(&window))
      return 2;
    QSignalSpy loaded(&window, &ui::MainWindow::cloudLoaded);
    QStringList paths;
    for (const auto& c : clouds)
      paths << QString::fromStdString(c.path);
    window.openFiles(paths);
    bench::Annotator annotator(window, *policy, cap, verbose);
    for (std::size_t k = 0; k < clouds.size(); ++k) {
      if (loaded.count() <= int(k) && !loaded.wait(120000)) {
        std::fprintf(stderr, "%s did not load\n", clouds[k].path.c_str());
        return 2;
      }
      window.view()->renderNow();
      if (window.document()->cloud().size() != clouds[k].truth.size()) {
        std::fprintf(stderr, "%s: the window holds another number of points\n",
                     clouds[k].path.c_str());
        return 2;
      }
      outcomes.push_back(annotator.annotate(clouds[k].id, clouds[k].truth, clouds[k].peppers));
      const auto& o = outcomes.back();
      std::fprintf(stderr, "%-22s peppers %d actions %4d  IoU %.3f %.3f %.3f %s\n", o.id.c_str(),
                   o.peppers, o.actions, o.iouPepper, o.iouPeduncle, o.iouOther,
                   o.reached ? "reached" : "NOT reached");
      if (k + 1 < clouds.size())
        annotator.nextCloud();
    }
  }

  std::vector<double> perPepper, secondsPerPepper;
  double iouPepper = 0, iouPeduncle = 0, iouOther = 0;
  int reached = 0;
  nlohmann::json perCloud = nlohmann::json::array();
  for (const auto& o : outcomes) {
    perPepper.push_back(double(o.actions) / o.peppers);
    secondsPerPepper.push_back(o.seconds / o.peppers);
    iouPepper += o.iouPepper / double(outcomes.size());
    iouPeduncle += o.iouPeduncle / double(outcomes.size());
    iouOther += o.iouOther / double(outcomes.size());
    reached += o.reached;
    perCloud.push_back({{"id", o.id},
                        {"peppers", o.peppers},
                        {"actions", o.actions},
                        {"seconds", o.seconds},
                        {"iou_pepper", o.iouPepper},
                        {"iou_peduncle", o.iouPeduncle},
                        {"iou_other", o.iouOther},
                        {"reached", o.reached},
                        {"by_kind", o.byKind}});
  }
  if (json) {
    nlohmann::json j = {{"policy", bench::policyName(*policy)},
                        {"clouds", outcomes.size()},
                        {"actions_per_pepper_median", bench::median(perPepper)},
                        {"actions_per_pepper_p90", bench::percentile90(perPepper)},
                        {"seconds_per_pepper_median", bench::median(secondsPerPepper)},
                        {"iou_pepper", iouPepper},
                        {"iou_peduncle", iouPeduncle},
                        {"iou_other", iouOther},
                        {"reached", reached},
                        {"per_cloud", perCloud}};
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("policy %s, %zu clouds (cap %d actions per pepper)\n", bench::policyName(*policy),
                outcomes.size(), cap);
    std::printf(
        "| cloud | peppers | actions | actions/pepper | sim. s/pepper | IoU pepper | "
        "IoU peduncle | IoU other | reached |\n|---|---|---|---|---|---|---|---|---|\n");
    for (const auto& o : outcomes)
      std::printf("| %s | %d | %d | %.1f | %.0f | %.3f | %.3f | %.3f | %s |\n", o.id.c_str(),
                  o.peppers, o.actions, double(o.actions) / o.peppers, o.seconds / o.peppers,
                  o.iouPepper, o.iouPeduncle, o.iouOther, o.reached ? "yes" : "no");
    std::printf(
        "actions per pepper: median %.1f, p90 %.1f; simulated seconds per pepper: median "
        "%.0f; mean IoU pepper %.3f, peduncle %.3f, other %.3f; %d of %zu reached\n",
        bench::median(perPepper), bench::percentile90(perPepper), bench::median(secondsPerPepper),
        iouPepper, iouPeduncle, iouOther, reached, outcomes.size());
  }
  return 0;
}
