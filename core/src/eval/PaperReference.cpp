#include "peduncle/core/eval/PaperReference.h"

#include <limits>

namespace peduncle::core {

namespace {

constexpr double kNone = std::numeric_limits<double>::quiet_NaN();

PaperReference makeReference() {
  PaperReference r;
  r.selectionKernel = Kernel::Rbf;
  r.selectionGamma = 0.01;
  r.selectionC = 100;
  r.selectionAuc = {"0.971", 0.971, 0.971, "Sec. V-B.1"};
  r.featureFindingWhere = "Sec. V-B.1, Fig. 13";
  r.featureFinding = "RBF above linear, colour dominant for red peppers, PFH adding a little";
  r.groupAuc = {
      {"all", {"0.71", 0.71, 0.71, "abstract, Fig. 9, Sec. VII"}},
      {"trip1", {"0.73", 0.73, 0.73, "Sec. V-A, Fig. 9"}},
      {"trip2", {"0.54-0.67", 0.54, 0.67, "Sec. V-A, Fig. 9"}},
      {"green", {"0.52", 0.52, 0.52, "Sec. V-A, Fig. 10"}},
      {"red", {"high", kNone, kNone, "Sec. V-A, Fig. 10 (\"easily distinguished\")"}},
      {"mixed", {"between", kNone, kNone, "Sec. V-A, Fig. 10 (\"intermediate\")"}},
  };
  r.predictPoints = 6094;
  r.predictOneProcess = {"40 s (one process)", 40, 40, "Sec. V-B, Fig. 12"};
  r.predictFourProcesses = {"10 s (4 processes)", 10, 10,
                            "Sec. V-B, Fig. 12 (4x with 4 processes)"};
  r.trainLinear = {"about 10 h for a linear SVM on 50K points", 36000, 36000, "Sec. V-B.1"};
  // Tables I and II give the clouds per trip and subset, Table III their colours.
  r.splitCounts = {
      {"50-50", 1, "train", 14, 0, 0}, {"50-50", 1, "test", 14, 0, 0},
      {"50-50", 2, "train", 18, 4, 0}, {"50-50", 2, "test", 15, 5, 2},
      {"79-21", 1, "train", 21, 0, 0}, {"79-21", 1, "test", 7, 0, 0},
      {"79-21", 2, "train", 29, 5, 2}, {"79-21", 2, "test", 4, 4, 0},
  };
  return r;
}

}  // namespace

const PaperValue* PaperReference::aucOf(const std::string& group) const {
  const auto it = groupAuc.find(group);
  return it == groupAuc.end() ? nullptr : &it->second;
}

const PaperReference& paperReference() {
  static const PaperReference reference = makeReference();
  return reference;
}

}  // namespace peduncle::core
