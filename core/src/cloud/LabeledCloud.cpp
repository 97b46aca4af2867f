#include "peduncle/core/cloud/LabeledCloud.h"

#include <algorithm>
#include <array>
#include <stdexcept>

namespace peduncle::core {

void LabeledCloud::reserve(std::size_t n) {
  m_positions.reserve(n);
  m_colours.reserve(n);
  m_labels.reserve(n);
}

void LabeledCloud::resize(std::size_t n) {
  m_positions.resize(n, Eigen::Vector3f::Zero());
  m_colours.resize(n, Rgb{0, 0, 0});
  m_labels.resize(n, 0);
  if (!m_scores.empty())
    m_scores.resize(n, 0.0f);
}

void LabeledCloud::clear() {
  m_positions.clear();
  m_colours.clear();
  m_labels.clear();
  m_scores.clear();
}

void LabeledCloud::addPoint(const Eigen::Vector3f& position, const Rgb& colour, uint32_t label) {
  m_positions.push_back(position);
  m_colours.push_back(colour);
  m_labels.push_back(label);
  if (!m_scores.empty())
    m_scores.push_back(0.0f);
}

void LabeledCloud::setScores(std::vector<float> scores) {
  if (!scores.empty() && scores.size() != size())
    throw std::invalid_argument("LabeledCloud::setScores: " + std::to_string(scores.size()) +
                                " scores for " + std::to_string(size()) + " points");
  m_scores = std::move(scores);
}

Eigen::AlignedBox3f LabeledCloud::bounds() const {
  if (m_positions.empty())
    return Eigen::AlignedBox3f(Eigen::Vector3f::Zero(), Eigen::Vector3f::Zero());
  Eigen::AlignedBox3f box;
  for (const auto& p : m_positions)
    box.extend(p);
  return box;
}

std::map<uint32_t, std::size_t> LabeledCloud::labelCounts() const {
  // Dense counting for schema ids (the common case), a map for anything else.
  std::array<std::size_t, 16> dense{};
  std::map<uint32_t, std::size_t> counts;
  for (uint32_t l : m_labels) {
    if (l < dense.size())
      ++dense[l];
    else
      ++counts[l];
  }
  for (uint32_t id = 0; id < dense.size(); ++id)
    if (dense[id])
      counts[id] = dense[id];
  return counts;
}

}  // namespace peduncle::core
