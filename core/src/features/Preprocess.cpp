#include "peduncle/core/features/Preprocess.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "features/NeighbourDistances.h"
#include "peduncle/core/cloud/LabelSchema.h"

namespace peduncle::core {

Status parseSorOption(const std::string& text, PreprocessConfig& config) {
  if (text == "off" || text == "none") {
    config.sorEnabled = false;
    return {};
  }
  const auto colon = text.find(':');
  if (colon == std::string::npos)
    return Error{"", "expected K:STD (for example 50:1.0) or off, got '" + text + "'",
                 ErrorKind::Invalid};
  try {
    std::size_t used = 0;
    const int k = std::stoi(text.substr(0, colon), &used);
    if (used != colon)
      throw std::invalid_argument("k");
    const std::string stdText = text.substr(colon + 1);
    const double s = std::stod(stdText, &used);
    if (used != stdText.size())
      throw std::invalid_argument("std");
    if (k < 2 || !(s > 0))
      return Error{"", "statistical outlier removal needs K >= 2 and STD > 0, got '" + text + "'",
                   ErrorKind::Invalid};
    config.sorEnabled = true;
    config.sorMeanK = k;
    config.sorStddevMul = s;
  } catch (const std::exception&) {
    return Error{"", "expected K:STD (for example 50:1.0) or off, got '" + text + "'",
                 ErrorKind::Invalid};
  }
  return {};
}

std::string describe(const PreprocessConfig& config) {
  char text[128];
  if (config.sorEnabled)
    std::snprintf(text, sizeof(text), "sor %d:%g, voxel %g m", config.sorMeanK, config.sorStddevMul,
                  config.voxelLeaf);
  else
    std::snprintf(text, sizeof(text), "sor off, voxel %g m", config.voxelLeaf);
  return text;
}

namespace {

/// Tie-break rank of a voxel's label vote: peduncle > pepper > other plant > any other id
/// (a dataset's own classes, lower ids first) > unlabelled.
uint64_t rankOf(uint32_t label) {
  switch (label) {
    case kPeduncle:
      return 0xffffffffull + 4;
    case kPepper:
      return 0xffffffffull + 3;
    case kOtherPlant:
      return 0xffffffffull + 2;
    case kUnlabelled:
      return 0;
    default:
      return 0xffffffffull + 1 - label;  // lower ids rank higher, all above unlabelled
  }
}

PreprocessResult subset(const LabeledCloud& cloud, const std::vector<int>& keep) {
  PreprocessResult r;
  r.cloud.reserve(keep.size());
  r.cloud.setSensorPose(cloud.sensorPose());
  r.sourceToOut.assign(cloud.size(), -1);
  for (std::size_t k = 0; k < keep.size(); ++k) {
    const auto i = static_cast<std::size_t>(keep[k]);
    r.cloud.addPoint(cloud.positions()[i], cloud.colours()[i], cloud.labels()[i]);
    r.sourceToOut[i] = static_cast<int32_t>(k);
  }
  r.outliersRemoved = cloud.size() - keep.size();
  return r;
}

/// The points pcl::StatisticalOutlierRemoval keeps (PCL 1.13's applyFilterIndices: the same
/// mean distances to the k nearest neighbours, to the bit, and the same arithmetic in the same
/// order after them, so the same points). The neighbour searches, nearly all of its time, run
/// on a k-d tree of our own (NeighbourDistances.h), spread over the cores.
std::vector<int> statisticalOutlierInliers(const LabeledCloud& cloud, int meanK, double stddevMul) {
  std::vector<uint8_t> valid;
  const std::vector<float> distances =
      detail::meanNeighbourDistances(cloud.positions(), meanK, valid);
  const int n = static_cast<int>(distances.size());
  int validCount = 0;
  double sum = 0, squaredSum = 0;
  for (std::size_t i = 0; i < distances.size(); ++i) {
    validCount += valid[i];
    sum += distances[i];
    squaredSum += distances[i] * distances[i];  // a float product, as PCL's
  }
  const double mean = sum / static_cast<double>(validCount);
  const double variance = (squaredSum - sum * sum / static_cast<double>(validCount)) /
                          (static_cast<double>(validCount) - 1);
  const double threshold = mean + stddevMul * std::sqrt(variance);
  std::vector<int> keep;
  keep.reserve(distances.size());
  for (int i = 0; i < n; ++i)
    if (!(distances[static_cast<std::size_t>(i)] > threshold))
      keep.push_back(i);
  return keep;
}

}  // namespace

Result<PreprocessResult> voxelGrid(const LabeledCloud& cloud, double leaf) {
  PreprocessResult r;
  r.cloud.setSensorPose(cloud.sensorPose());
  const std::size_t n = cloud.size();
  if (n == 0)
    return r;
  if (!(leaf > 0)) {
    std::vector<int> all(n);
    std::iota(all.begin(), all.end(), 0);
    PreprocessResult copy = subset(cloud, all);
    return copy;
  }
  const Eigen::AlignedBox3f box = cloud.bounds();
  const Eigen::Vector3d minimum = box.min().cast<double>();
  const Eigen::Vector3d extent = (box.max() - box.min()).cast<double>() / leaf;
  constexpr double kMaxCells = double(1u << 21);
  if (extent.maxCoeff() >= kMaxCells - 1)
    return Error{"",
                 "the cloud spans " + std::to_string(extent.maxCoeff() * leaf) +
                     " m, too large for a voxel grid of " + std::to_string(leaf) + " m",
                 ErrorKind::Invalid};
  std::vector<std::pair<uint64_t, uint32_t>> keyed(n);
  const double inv = 1.0 / leaf;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d p = (cloud.positions()[i].cast<double>() - minimum) * inv;
    const auto ix = static_cast<uint64_t>(std::floor(p.x()));
    const auto iy = static_cast<uint64_t>(std::floor(p.y()));
    const auto iz = static_cast<uint64_t>(std::floor(p.z()));
    keyed[i] = {(iz << 42) | (iy << 21) | ix, static_cast<uint32_t>(i)};
  }
  std::sort(keyed.begin(), keyed.end());
  r.sourceToOut.assign(n, -1);
  std::vector<std::pair<uint32_t, std::size_t>> votes;
  for (std::size_t start = 0; start < n;) {
    std::size_t end = start;
    while (end < n && keyed[end].first == keyed[start].first)
      ++end;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    std::array<double, 3> colour{0, 0, 0};
    votes.clear();  // (label, count): every id counted on its own, none merged
    const auto outIndex = static_cast<int32_t>(r.cloud.size());
    for (std::size_t k = start; k < end; ++k) {
      const uint32_t i = keyed[k].second;
      sum += cloud.positions()[i].cast<double>();
      for (int c = 0; c < 3; ++c)
        colour[c] += cloud.colours()[i][c];
      const uint32_t l = cloud.labels()[i];
      auto v =
          std::find_if(votes.begin(), votes.end(), [l](const auto& e) { return e.first == l; });
      if (v == votes.end())
        votes.emplace_back(l, 1);
      else
        ++v->second;
      r.sourceToOut[i] = outIndex;
    }
    const double count = double(end - start);
    // Majority label; among equal counts the higher rank wins.
    uint32_t label = votes.front().first;
    std::size_t most = votes.front().second;
    for (const auto& [l, c] : votes)
      if (c > most || (c == most && rankOf(l) > rankOf(label))) {
        label = l;
        most = c;
      }
    Rgb rgb;
    for (int c = 0; c < 3; ++c)
      rgb[c] = static_cast<uint8_t>(std::lround(colour[c] / count));
    r.cloud.addPoint((sum / count).cast<float>(), rgb, label);
    start = end;
  }
  return r;
}

Result<PreprocessResult> preprocess(const LabeledCloud& cloud, const PreprocessConfig& config,
                                    Progress* progress) {
  if (cloud.empty())
    return Error{"", "the cloud has no points", ErrorKind::Invalid};
  reportProgress(progress, 0.0, "Removing outliers");
  PreprocessResult cleaned;
  if (config.sorEnabled && cloud.size() > static_cast<std::size_t>(config.sorMeanK)) {
    cleaned = subset(cloud, statisticalOutlierInliers(cloud, config.sorMeanK, config.sorStddevMul));
  } else {
    std::vector<int> all(cloud.size());
    std::iota(all.begin(), all.end(), 0);
    cleaned = subset(cloud, all);
  }
  if (isCancelled(progress))
    return Error::cancelled();
  reportProgress(progress, 0.5, "Voxel grid");
  auto voxels = voxelGrid(cleaned.cloud, config.voxelLeaf);
  if (!voxels.ok())
    return voxels.error();
  PreprocessResult out = std::move(voxels).value();
  // Compose the two maps: input -> SOR survivor -> voxel.
  std::vector<int32_t> composed(cloud.size(), -1);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const int32_t kept = cleaned.sourceToOut[i];
    if (kept >= 0)
      composed[i] = out.sourceToOut[static_cast<std::size_t>(kept)];
  }
  out.sourceToOut = std::move(composed);
  out.outliersRemoved = cleaned.outliersRemoved;
  if (out.cloud.empty())
    return Error{"", "no points left after preprocessing", ErrorKind::Invalid};
  reportProgress(progress, 1.0, "Preprocessed");
  return out;
}

}  // namespace peduncle::core
