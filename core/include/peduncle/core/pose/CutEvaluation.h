#pragma once

// How good the cuts are: each true pepper matched with an estimated one, the cut point's
// distance from the true centreline, where along the stalk it falls, the axis error and a
// success flag; rates and medians overall and per group.

#include <map>
#include <string>
#include <vector>

#include "peduncle/core/io/TruthFile.h"
#include "peduncle/core/pose/CutPose.h"

namespace peduncle::core {

/// A cut succeeds when its point is within the stalk's radius + `marginMm` of the centreline,
/// between the fruit and the main stem, and its axis within `maxAxisDegrees` of the stalk's.
struct CutSuccessRule {
  double marginMm = 4.0;
  double maxAxisDegrees = 20.0;
  /// Peppers whose peduncle is at least this visible count towards the success rate.
  double minVisible = 0.5;
};

/// Visibility classes of a true peduncle: visible (>= half), partly, hidden (no points).
std::string occlusionClass(float peduncleVisible);

struct PepperCutResult {
  int truthId = 0;
  std::string colour, occlusion;
  float peduncleVisible = -1;
  int poseId = 0;  ///< 0 when no estimated pepper matched
  CutStatus status = CutStatus::NoPeduncle;
  double distanceMm = -1;  ///< cut point to the true centreline (status ok only)
  double alongMm = -1;     ///< where its projection falls along the stalk from the fruit top
  double stalkLengthMm = 0;
  double axisErrorDegrees = -1;
  bool success = false;
  bool counted = false;  ///< peduncle visible enough for the success rate
};

/// Matches the estimated peppers to the true ones (nearest fruit centres first, within the
/// true radius + 3 cm) and scores each true pepper's cut.
std::vector<PepperCutResult> evaluateCuts(const std::vector<PepperPose>& poses,
                                          const CloudTruth& truth, const CutSuccessRule& rule = {});

struct CutSummary {
  std::size_t peppers = 0;        ///< true peppers
  std::size_t counted = 0;        ///< of them with a visible-enough peduncle
  std::size_t found = 0;          ///< counted ones matched to an estimated fruit
  std::size_t succeeded = 0;      ///< counted ones cut successfully
  std::size_t hidden = 0;         ///< true peppers with a fully hidden peduncle
  std::size_t hiddenGuessed = 0;  ///< of them given an "ok" cut anyway
  std::size_t falseFruit = 0;     ///< estimated peppers matching no true one (set by caller)
  double successRate = 0;         ///< succeeded / counted
  double medianDistanceMm = -1;   ///< over counted ones with an ok cut
  double medianAxisDegrees = -1;
};

CutSummary summariseCuts(const std::vector<PepperCutResult>& results);

/// Summaries per value of `key` (colour, occlusion) in first-seen order.
std::vector<std::pair<std::string, CutSummary>> summariseCutsBy(
    const std::vector<PepperCutResult>& results, const std::string& key);

}  // namespace peduncle::core
