#include "peduncle/core/pose/CutEvaluation.h"

#include <algorithm>
#include <cmath>

namespace peduncle::core {

namespace {

constexpr double kRadToDeg = 57.29577951308232;

double median(std::vector<double> v) {
  if (v.empty())
    return -1;
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

}  // namespace

std::string occlusionClass(float peduncleVisible) {
  if (peduncleVisible < 0)
    return "unknown";
  if (peduncleVisible >= 0.5f)
    return "visible";
  return peduncleVisible > 0 ? "partly" : "hidden";
}

std::vector<PepperCutResult> evaluateCuts(const std::vector<PepperPose>& poses,
                                          const CloudTruth& truth, const CutSuccessRule& rule) {
  std::vector<PepperCutResult> results(truth.peppers.size());
  // Greedy matching by fruit-centre distance.
  struct Pair {
    double d;
    std::size_t t, p;
  };
  std::vector<Pair> pairs;
  for (std::size_t t = 0; t < truth.peppers.size(); ++t)
    for (std::size_t p = 0; p < poses.size(); ++p) {
      const double d = (truth.peppers[t].fruitCentre - poses[p].fruitCentre).norm();
      if (d < truth.peppers[t].fruitRadius + 0.03)
        pairs.push_back({d, t, p});
    }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.d < b.d; });
  std::vector<int> truthToPose(truth.peppers.size(), -1);
  std::vector<uint8_t> poseUsed(poses.size(), 0);
  for (const auto& pr : pairs)
    if (truthToPose[pr.t] < 0 && !poseUsed[pr.p]) {
      truthToPose[pr.t] = static_cast<int>(pr.p);
      poseUsed[pr.p] = 1;
    }
  for (std::size_t t = 0; t < truth.peppers.size(); ++t) {
    const PepperTruth& tp = truth.peppers[t];
    PepperCutResult& r = results[t];
    r.truthId = tp.id;
    r.colour = tp.colour;
    r.peduncleVisible = tp.peduncleVisible;
    r.occlusion = occlusionClass(tp.peduncleVisible);
    r.counted = tp.peduncleVisible < 0 || tp.peduncleVisible >= rule.minVisible;
    r.stalkLengthMm = polylineLength(tp.centreline) * 1000.0;
    if (truthToPose[t] < 0)
      continue;
    const PepperPose& pose = poses[static_cast<std::size_t>(truthToPose[t])];
    r.poseId = pose.id;
    r.status = pose.status;
    if (pose.status != CutStatus::Ok)
      continue;
    Eigen::Vector3f tangent = tp.cutAxis;
    if (tp.centreline.size() >= 2) {
      double distance, along;
      nearestOnLine(tp.centreline, pose.cutPoint, distance, along, tangent);
      r.distanceMm = distance * 1000.0;
      r.alongMm = along * 1000.0;
    } else {
      // Hand-annotated truth: the cut point and axis only.
      const Eigen::Vector3f d = pose.cutPoint - tp.cutPoint;
      r.distanceMm = (d - d.dot(tp.cutAxis) * tp.cutAxis).norm() * 1000.0;
      r.alongMm = -1;
    }
    const double cosine = std::min(1.0, std::abs(static_cast<double>(pose.axis.dot(tangent))));
    r.axisErrorDegrees = std::acos(cosine) * kRadToDeg;
    const bool between =
        tp.centreline.size() < 2 || (r.alongMm > 0.0 && r.alongMm < r.stalkLengthMm);
    r.success = r.distanceMm <= tp.stalkRadius * 1000.0 + rule.marginMm && between &&
                r.axisErrorDegrees <= rule.maxAxisDegrees;
  }
  return results;
}

CutSummary summariseCuts(const std::vector<PepperCutResult>& results) {
  CutSummary s;
  std::vector<double> distances, angles;
  for (const auto& r : results) {
    ++s.peppers;
    if (r.occlusion == "hidden") {
      ++s.hidden;
      if (r.poseId && r.status == CutStatus::Ok)
        ++s.hiddenGuessed;
    }
    if (!r.counted)
      continue;
    ++s.counted;
    s.found += r.poseId != 0;
    s.succeeded += r.success;
    if (r.distanceMm >= 0) {
      distances.push_back(r.distanceMm);
      angles.push_back(r.axisErrorDegrees);
    }
  }
  s.successRate = s.counted ? double(s.succeeded) / double(s.counted) : 0.0;
  s.medianDistanceMm = median(distances);
  s.medianAxisDegrees = median(angles);
  return s;
}

std::vector<std::pair<std::string, CutSummary>> summariseCutsBy(
    const std::vector<PepperCutResult>& results, const std::string& key) {
  std::vector<std::string> order;
  std::map<std::string, std::vector<PepperCutResult>> groups;
  for (const auto& r : results) {
    const std::string& g = key == "colour" ? r.colour : r.occlusion;
    if (!groups.count(g))
      order.push_back(g);
    groups[g].push_back(r);
  }
  std::vector<std::pair<std::string, CutSummary>> out;
  for (const auto& g : order)
    out.emplace_back(g, summariseCuts(groups[g]));
  return out;
}

}  // namespace peduncle::core
