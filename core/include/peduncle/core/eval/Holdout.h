#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/eval/Evaluate.h"
#include "peduncle/core/features/PreparedCloud.h"

namespace peduncle::core {

class Model;

/// How a validation set is held out of the labelled points a model is trained on.
enum class HoldoutKind {
  None,           ///< nothing could be held out (too few labelled points or blocks)
  RandomPoints,   ///< a stratified share of the points: optimistic, neighbours are near copies
  SpatialBlocks,  ///< whole cubes of space (and a margin around them left out of training)
  WholeClouds,    ///< whole labelled clouds (when more than one holds the target class)
};

struct HoldoutOptions {
  double share = 0.25;      ///< of the labelled points (or clouds) to hold out
  double blockSize = 0.03;  ///< edge of a block in cloud units (metres: 3 cm)
  /// Training leaves out the points within this distance of a held-out block, so that no
  /// training point shares a feature neighbourhood with a held-out one (the FPFH radius).
  double margin = 0.01;
  uint32_t seed = 1;
};

/// The held-out points of each cloud, with their true labels, and what was held out.
struct Holdout {
  HoldoutKind kind = HoldoutKind::None;
  std::vector<std::vector<std::pair<uint32_t, uint32_t>>> held;  ///< per cloud: (point, label)
  std::size_t units = 0;      ///< blocks (or clouds) holding labelled points
  std::size_t heldUnits = 0;  ///< of which held out
  double blockSize = 0;       ///< the block edge used (SpatialBlocks)
  std::size_t leftOut = 0;    ///< labelled points in the margin, in neither set
  /// For a result line: "spatial blocks: 6 of 23 blocks of 3 cm held out", "whole clouds: 1 of
  /// 3 held out", "random points: 25 % held out (optimistic)", or why nothing was.
  std::string describe() const;
};

/// Holds out validation points of `clouds`: their labels (and those of the margin) are set to
/// unlabelled in place, so a model trained on the clouds afterwards has not seen them.
/// `kind` SpatialBlocks picks whole clouds instead when two or more clouds hold both the
/// target and a negative class, and halves the blocks (down to 1/4 of the size asked) until
/// the target class lies in at least two of them; the held-out blocks hold both roles and
/// training keeps both. Deterministic for a seed.
Holdout holdOut(std::vector<LabeledCloud*> clouds, const ClassRoles& roles, HoldoutKind kind,
                const HoldoutOptions& options = {});

/// The model's decision values on the held-out points, with their labels (the model's roles).
LabelledScores scoreHeldOut(const Model& model, const std::vector<PreparedCloud>& clouds,
                            const Holdout& holdout);

}  // namespace peduncle::core
