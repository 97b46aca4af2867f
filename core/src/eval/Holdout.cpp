#include "peduncle/core/eval/Holdout.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <set>

#include "peduncle/core/detector/BatchPredictor.h"
#include "peduncle/core/detector/Model.h"

namespace peduncle::core {

namespace {

using Held = std::vector<std::vector<std::pair<uint32_t, uint32_t>>>;

std::size_t heldCount(std::size_t units, double share) {
  // At least one held out, at least one kept.
  const auto n = static_cast<std::size_t>(std::lround(share * double(units)));
  return std::clamp<std::size_t>(n, 1, units - 1);
}

/// Moves every labelled point of `cloud` that `take(i)` accepts into `held` (label set to 0).
template <typename Take>
void takeOut(LabeledCloud& cloud, const ClassRoles& roles,
             std::vector<std::pair<uint32_t, uint32_t>>& held, Take&& take) {
  auto& labels = cloud.labels();
  for (std::size_t i = 0; i < labels.size(); ++i)
    if (roles.roleOf(labels[i]) != 0 && take(i)) {
      held.emplace_back(static_cast<uint32_t>(i), labels[i]);
      labels[i] = kUnlabelled;
    }
}

Holdout randomPoints(std::vector<LabeledCloud*>& clouds, const ClassRoles& roles,
                     const HoldoutOptions& options) {
  Holdout out;
  out.kind = HoldoutKind::RandomPoints;
  out.held.resize(clouds.size());
  std::mt19937 rng(options.seed);
  for (std::size_t c = 0; c < clouds.size(); ++c) {
    auto& labels = clouds[c]->labels();
    for (const int role : {1, -1}) {
      std::vector<uint32_t> idx;
      for (std::size_t i = 0; i < labels.size(); ++i)
        if (roles.roleOf(labels[i]) == role)
          idx.push_back(static_cast<uint32_t>(i));
      std::shuffle(idx.begin(), idx.end(), rng);
      const auto n = static_cast<std::size_t>(options.share * double(idx.size()));
      for (std::size_t k = 0; k < n; ++k) {
        out.held[c].emplace_back(idx[k], labels[idx[k]]);
        labels[idx[k]] = kUnlabelled;
      }
    }
  }
  return out;
}

Holdout wholeClouds(std::vector<LabeledCloud*>& clouds, const ClassRoles& roles,
                    const std::vector<std::size_t>& candidates, const HoldoutOptions& options) {
  Holdout out;
  out.kind = HoldoutKind::WholeClouds;
  out.held.resize(clouds.size());
  for (const LabeledCloud* c : clouds)
    out.units += std::any_of(c->labels().begin(), c->labels().end(),
                             [&](uint32_t l) { return roles.roleOf(l) != 0; });
  std::vector<std::size_t> order = candidates;
  std::mt19937 rng(options.seed);
  std::shuffle(order.begin(), order.end(), rng);
  out.heldUnits = heldCount(order.size(), options.share);
  for (std::size_t k = 0; k < out.heldUnits; ++k)
    takeOut(*clouds[order[k]], roles, out.held[order[k]], [](std::size_t) { return true; });
  return out;
}

using BlockKey = std::array<int64_t, 4>;  // cloud, x, y, z

struct Block {
  std::size_t positives = 0, negatives = 0;
};

BlockKey blockOf(std::size_t cloud, const Eigen::Vector3f& p, double size) {
  return {int64_t(cloud), int64_t(std::floor(p.x() / size)), int64_t(std::floor(p.y() / size)),
          int64_t(std::floor(p.z() / size))};
}

/// Distance from `p` to the box of block `k` (0 inside).
double distanceToBlock(const Eigen::Vector3f& p, const BlockKey& k, double size) {
  double squared = 0;
  for (int a = 0; a < 3; ++a) {
    const double lo = double(k[std::size_t(a) + 1]) * size, hi = lo + size, v = p[a];
    const double d = v < lo ? lo - v : (v > hi ? v - hi : 0.0);
    squared += d * d;
  }
  return std::sqrt(squared);
}

/// Blocks of edge `size`; empty `held` when the target class does not lie in two blocks or a
/// set would lose a role.
Holdout spatialBlocks(std::vector<LabeledCloud*>& clouds, const ClassRoles& roles, double size,
                      const HoldoutOptions& options) {
  Holdout out;
  out.kind = HoldoutKind::SpatialBlocks;
  out.blockSize = size;
  std::map<BlockKey, Block> blocks;
  std::size_t negatives = 0;
  for (std::size_t c = 0; c < clouds.size(); ++c) {
    const auto& labels = clouds[c]->labels();
    const auto& positions = clouds[c]->positions();
    for (std::size_t i = 0; i < labels.size(); ++i) {
      const int role = roles.roleOf(labels[i]);
      if (role == 0)
        continue;
      Block& b = blocks[blockOf(c, positions[i], size)];
      (role > 0 ? b.positives : b.negatives)++;
      negatives += role < 0;
    }
  }
  out.units = blocks.size();
  std::vector<BlockKey> withTarget, without;
  for (const auto& [key, b] : blocks)
    (b.positives > 0 ? withTarget : without).push_back(key);
  if (withTarget.size() < 2)
    return out;
  std::mt19937 rng(options.seed);
  std::shuffle(withTarget.begin(), withTarget.end(), rng);
  std::shuffle(without.begin(), without.end(), rng);
  std::set<BlockKey> held(withTarget.begin(),
                          withTarget.begin() + static_cast<std::ptrdiff_t>(
                                                   heldCount(withTarget.size(), options.share)));
  std::size_t heldNegatives = 0;
  for (const auto& k : held)
    heldNegatives += blocks[k].negatives;
  for (const auto& k : without) {
    if (double(heldNegatives) >= options.share * double(negatives) && heldNegatives > 0)
      break;
    held.insert(k);
    heldNegatives += blocks[k].negatives;
  }
  // Take the held blocks out, and leave the margin around them out of training.
  const int reach = std::max(1, static_cast<int>(std::ceil(options.margin / size)));
  std::vector<std::vector<uint32_t>> labelsBefore;
  for (const LabeledCloud* c : clouds)
    labelsBefore.push_back(c->labels());
  out.held.resize(clouds.size());
  std::size_t trainPositives = 0, trainNegatives = 0, heldPositives = 0;
  for (std::size_t c = 0; c < clouds.size(); ++c) {
    const auto& positions = clouds[c]->positions();
    auto& labels = clouds[c]->labels();
    for (std::size_t i = 0; i < labels.size(); ++i) {
      const int role = roles.roleOf(labels[i]);
      if (role == 0)
        continue;
      const BlockKey k = blockOf(c, positions[i], size);
      if (held.count(k)) {
        out.held[c].emplace_back(static_cast<uint32_t>(i), labels[i]);
        heldPositives += role > 0;
        labels[i] = kUnlabelled;
        continue;
      }
      bool nearHeld = false;
      for (int dx = -reach; dx <= reach && !nearHeld; ++dx)
        for (int dy = -reach; dy <= reach && !nearHeld; ++dy)
          for (int dz = -reach; dz <= reach && !nearHeld; ++dz) {
            const BlockKey n{k[0], k[1] + dx, k[2] + dy, k[3] + dz};
            nearHeld = held.count(n) && distanceToBlock(positions[i], n, size) < options.margin;
          }
      if (nearHeld) {
        labels[i] = kUnlabelled;
        ++out.leftOut;
        continue;
      }
      (role > 0 ? trainPositives : trainNegatives)++;
    }
  }
  out.heldUnits = held.size();
  if (trainPositives == 0 || trainNegatives == 0 || heldPositives == 0 || heldNegatives == 0) {
    for (std::size_t c = 0; c < clouds.size(); ++c)
      clouds[c]->labels() = labelsBefore[c];
    out.held.assign(clouds.size(), {});
  }
  return out;
}

std::string centimetres(double metres) {
  const double cm = metres * 100.0;
  char text[32];
  std::snprintf(text, sizeof text, std::abs(cm - std::round(cm)) < 1e-6 ? "%.0f cm" : "%.1f cm",
                cm);
  return text;
}

}  // namespace

Holdout holdOut(std::vector<LabeledCloud*> clouds, const ClassRoles& roles, HoldoutKind kind,
                const HoldoutOptions& options) {
  if (kind == HoldoutKind::RandomPoints)
    return randomPoints(clouds, roles, options);
  if (kind == HoldoutKind::None)
    return Holdout{HoldoutKind::None, Held(clouds.size()), 0, 0, 0, 0};
  std::vector<std::size_t> bothRoles;
  for (std::size_t c = 0; c < clouds.size(); ++c) {
    bool positive = false, negative = false;
    for (uint32_t l : clouds[c]->labels()) {
      positive = positive || roles.roleOf(l) > 0;
      negative = negative || roles.roleOf(l) < 0;
    }
    if (positive && negative)
      bothRoles.push_back(c);
  }
  if (bothRoles.size() >= 2)
    return wholeClouds(clouds, roles, bothRoles, options);
  Holdout none{HoldoutKind::None, Held(clouds.size()), 0, 0, 0, 0};
  for (double size = options.blockSize; size >= options.blockSize / 4 - 1e-12; size /= 2) {
    Holdout blocks = spatialBlocks(clouds, roles, size, options);
    const bool any = std::any_of(blocks.held.begin(), blocks.held.end(),
                                 [](const auto& h) { return !h.empty(); });
    if (any)
      return blocks;
    none.units = blocks.units;
  }
  return none;
}

std::string Holdout::describe() const {
  switch (kind) {
    case HoldoutKind::RandomPoints:
      return "random points held out (optimistic: neighbours are near copies)";
    case HoldoutKind::WholeClouds:
      return "whole clouds: " + std::to_string(heldUnits) + " of " + std::to_string(units) +
             " held out";
    case HoldoutKind::SpatialBlocks:
      return "spatial blocks: " + std::to_string(heldUnits) + " of " + std::to_string(units) +
             " blocks of " + centimetres(blockSize) + " held out, " + std::to_string(leftOut) +
             " points beside them left out";
    case HoldoutKind::None:
      break;
  }
  return "the labels do not split into blocks that each hold both classes";
}

LabelledScores scoreHeldOut(const Model& model, const std::vector<PreparedCloud>& clouds,
                            const Holdout& holdout) {
  LabelledScores scores;
  const BatchPredictor predictor(model);
  for (std::size_t c = 0; c < clouds.size() && c < holdout.held.size(); ++c) {
    if (holdout.held[c].empty())
      continue;
    const auto all = predictor.decision(clouds[c].features);
    std::vector<float> s;
    std::vector<uint32_t> l;
    for (const auto& [i, label] : holdout.held[c]) {
      s.push_back(all[i]);
      l.push_back(label);
    }
    scores.append(s, l, model.roles());
  }
  return scores;
}

}  // namespace peduncle::core
