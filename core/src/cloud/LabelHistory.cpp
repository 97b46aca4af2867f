#include "peduncle/core/cloud/LabelHistory.h"

#include <algorithm>

namespace peduncle::core {

std::size_t LabelHistory::apply(std::vector<uint32_t>& labels, const std::vector<uint32_t>& indices,
                                uint32_t label, const std::vector<uint32_t>& locked) {
  Step step;
  step.indices.reserve(indices.size());
  step.before.reserve(indices.size());
  for (uint32_t i : indices) {
    if (i >= labels.size())
      continue;
    const uint32_t old = labels[i];
    if (old == label || std::find(locked.begin(), locked.end(), old) != locked.end())
      continue;
    step.indices.push_back(i);
    step.before.push_back(old);
    labels[i] = label;
  }
  if (step.indices.empty())
    return 0;
  step.after.assign(1, label);  // one label for the whole stroke
  const std::size_t n = step.indices.size();
  push(std::move(step));
  return n;
}

std::size_t LabelHistory::applyEach(std::vector<uint32_t>& labels,
                                    const std::vector<uint32_t>& indices,
                                    const std::vector<uint32_t>& newLabels) {
  Step step;
  for (std::size_t k = 0; k < indices.size() && k < newLabels.size(); ++k) {
    const uint32_t i = indices[k];
    if (i >= labels.size() || labels[i] == newLabels[k])
      continue;
    step.indices.push_back(i);
    step.before.push_back(labels[i]);
    step.after.push_back(newLabels[k]);
    labels[i] = newLabels[k];
  }
  if (step.indices.empty())
    return 0;
  const std::size_t n = step.indices.size();
  push(std::move(step));
  return n;
}

void LabelHistory::push(Step step) {
  for (const auto& s : m_redo)
    m_bytes -= s.bytes();
  m_redo.clear();
  m_bytes += step.bytes();
  m_undo.push_back(std::move(step));
  // Keep at least the newest step, whatever its size.
  while (m_bytes > m_maxBytes && m_undo.size() > 1) {
    m_bytes -= m_undo.front().bytes();
    m_undo.pop_front();
  }
}

std::vector<uint32_t> LabelHistory::undo(std::vector<uint32_t>& labels) {
  if (m_undo.empty())
    return {};
  Step step = std::move(m_undo.back());
  m_undo.pop_back();
  for (std::size_t k = step.indices.size(); k-- > 0;)
    labels[step.indices[k]] = step.before[k];
  std::vector<uint32_t> touched = step.indices;
  m_redo.push_back(std::move(step));
  return touched;
}

std::vector<uint32_t> LabelHistory::redo(std::vector<uint32_t>& labels) {
  if (m_redo.empty())
    return {};
  Step step = std::move(m_redo.back());
  m_redo.pop_back();
  for (std::size_t k = 0; k < step.indices.size(); ++k)
    labels[step.indices[k]] = step.after.size() == 1 ? step.after[0] : step.after[k];
  std::vector<uint32_t> touched = step.indices;
  m_undo.push_back(std::move(step));
  return touched;
}

void LabelHistory::clear() {
  m_undo.clear();
  m_redo.clear();
  m_bytes = 0;
}

}  // namespace peduncle::core
