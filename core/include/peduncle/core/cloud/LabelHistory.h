#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <vector>

#include "peduncle/core/cloud/LabeledCloud.h"

namespace peduncle::core {

/// Undo/redo for label edits, one entry per stroke. An entry stores only the points the stroke
/// changed (index and previous label) and the label it set, never a copy of the label array;
/// the oldest entries are dropped once the history exceeds its memory budget.
class LabelHistory {
 public:
  explicit LabelHistory(std::size_t maxBytes = 64u << 20) : m_maxBytes(maxBytes) {}

  /// Sets `label` on `indices` of `labels` (skipping points whose label is in `locked`, and
  /// points that already have it) and records the change as one undoable step. Returns the
  /// number of points changed; nothing is recorded when it is 0. Clears the redo list.
  std::size_t apply(std::vector<uint32_t>& labels, const std::vector<uint32_t>& indices,
                    uint32_t label, const std::vector<uint32_t>& locked = {});

  /// Per-point labels (for example a relabelled cluster): each index gets its own new label.
  std::size_t applyEach(std::vector<uint32_t>& labels, const std::vector<uint32_t>& indices,
                        const std::vector<uint32_t>& newLabels);

  bool canUndo() const { return !m_undo.empty(); }
  bool canRedo() const { return !m_redo.empty(); }
  /// Reverts the last step; returns the indices it touched (for a view update), empty if none.
  std::vector<uint32_t> undo(std::vector<uint32_t>& labels);
  std::vector<uint32_t> redo(std::vector<uint32_t>& labels);
  void clear();

  std::size_t undoSteps() const { return m_undo.size(); }
  std::size_t redoSteps() const { return m_redo.size(); }
  std::size_t bytes() const { return m_bytes; }

 private:
  struct Step {
    std::vector<uint32_t> indices, before, after;
    std::size_t bytes() const { return (indices.size() + before.size() + after.size()) * 4 + 64; }
  };
  void push(Step step);

  std::deque<Step> m_undo, m_redo;
  std::size_t m_bytes = 0;
  std::size_t m_maxBytes;
};

}  // namespace peduncle::core
