#pragma once

// The scripted annotator (issue 12): drives the real MainWindow with QTest mouse and key
// events on a cloud whose exact labels it knows and the window does not, and counts the user
// actions a greedy policy needs to reach the IoU targets. Shared by peduncle_bench_annotate
// and the ui.Annotate CTest.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace peduncle::ui {
class MainWindow;
}

namespace peduncle::bench {

/// What the annotator may do. Brush: brush, lasso, eraser and class keys (what point_labeler
/// and CloudCompare's segmentation offer). Tools: + region grow (click + Enter) and fill
/// unlabelled. Assist: + the assist dock's proposals (accept all, accept one cluster, reject),
/// one-click fruit and one-click peduncle.
enum class Policy { Brush, Tools, Assist };
const char* policyName(Policy policy);
std::optional<Policy> parsePolicy(const std::string& name);

/// Simulated seconds per action, stated so the table's time can be checked: a key 0.5 s, a
/// click (aim + press) 1.5 s, a brush drag 3 s, a lasso 6 s, a camera drag 2 s.
struct ActionCosts {
  double key = 0.5, click = 1.5, drag = 3.0, lasso = 6.0, camera = 2.0;
};

/// The stopping rule, the issue's: IoU against the exact labels of pepper and peduncle. The
/// rest (other plant) is reported, not a target (0: its progress does not count in a gain).
struct Targets {
  double pepper = 0.95, peduncle = 0.90, other = 0.0;
};

struct CloudOutcome {
  std::string id;
  int peppers = 1;
  int actions = 0;
  double seconds = 0;  ///< simulated, with ActionCosts
  double iouPepper = 0, iouPeduncle = 0, iouOther = 0;
  bool reached = false;
  std::map<std::string, int> byKind;  ///< actions per kind (key, click, drag, lasso, camera)
};

/// One annotation session in one window: clouds are annotated in the order of the window's
/// session list (PageDown between them, not counted: every policy pays it alike).
class Annotator {
 public:
  Annotator(ui::MainWindow& window, Policy policy, int capPerPepper, bool verbose = false);
  /// Annotates the open cloud against `truth` (one label per point of the open cloud).
  CloudOutcome annotate(const std::string& id, const std::vector<uint32_t>& truth, int peppers);
  /// PageDown: saves this cloud and opens the next of the session (not counted).
  void nextCloud();

 private:
  struct Impl;
  ui::MainWindow& m_window;
  Policy m_policy;
  int m_cap;
  bool m_verbose;
  bool m_assistOn = false;
  ActionCosts m_costs;
  Targets m_targets;
};

/// A cloud to annotate: written without labels at `path`; `truth` holds its exact labels.
struct AnnotationCloud {
  std::string id, path;
  std::vector<uint32_t> truth;
  int peppers = 1;
};
/// The first `paperClouds` test clouds of the paper preset's 50-50 split and the first
/// `sceneClouds` test clouds of the scenes preset, generated and written unlabelled (binary
/// PLY) into `folder`.
std::vector<AnnotationCloud> writeAnnotationClouds(const std::string& folder, int paperClouds,
                                                   int sceneClouds);

/// Median and 90th percentile (nearest rank) of `values`; 0 when empty.
double median(std::vector<double> values);
double percentile90(std::vector<double> values);

}  // namespace peduncle::bench
