#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "peduncle/core/cloud/LabeledCloud.h"

namespace peduncle::test {

/// A fresh folder under the system temp dir, removed with its contents at scope exit.
class TempDir {
 public:
  TempDir() {
    static std::atomic<int> counter{0};
    m_path = std::filesystem::temp_directory_path() /
             ("peduncle-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    std::filesystem::remove_all(m_path);
    std::filesystem::create_directories(m_path);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(m_path, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  std::string file(const std::string& name) const { return (m_path / name).string(); }
  const std::filesystem::path& path() const { return m_path; }

 private:
  std::filesystem::path m_path;
};

inline std::string dataFile(const std::string& name) {
  return std::string(PEDUNCLE_TEST_DATA_DIR) + "/" + name;
}

inline void writeBytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

inline std::string readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// A deterministic cloud with every label of the schema, colours and optional scores.
inline core::LabeledCloud makeCloud(std::size_t n, bool withScores, uint32_t seed = 7) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> pos(-0.5f, 0.5f);
  std::uniform_int_distribution<int> byte(0, 255);
  core::LabeledCloud cloud;
  for (std::size_t i = 0; i < n; ++i) {
    cloud.addPoint(Eigen::Vector3f(pos(rng), pos(rng), 0.4f + pos(rng)),
                   core::Rgb{static_cast<uint8_t>(byte(rng)), static_cast<uint8_t>(byte(rng)),
                             static_cast<uint8_t>(byte(rng))},
                   static_cast<uint32_t>(i % 4));
  }
  if (withScores) {
    std::vector<float> s(n);
    std::normal_distribution<float> g(0.0f, 2.0f);
    for (auto& v : s)
      v = g(rng);
    cloud.setScores(std::move(s));
  }
  return cloud;
}

/// Same positions, colours, labels and scores, point by point.
inline ::testing::AssertionResult cloudsEqual(const core::LabeledCloud& a,
                                              const core::LabeledCloud& b) {
  if (a.size() != b.size())
    return ::testing::AssertionFailure() << "sizes differ: " << a.size() << " vs " << b.size();
  if (a.hasScores() != b.hasScores())
    return ::testing::AssertionFailure() << "one cloud has scores, the other not";
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a.positions()[i] != b.positions()[i])
      return ::testing::AssertionFailure() << "position " << i << " differs";
    if (a.colours()[i] != b.colours()[i])
      return ::testing::AssertionFailure() << "colour " << i << " differs";
    if (a.labels()[i] != b.labels()[i])
      return ::testing::AssertionFailure()
             << "label " << i << " differs: " << a.labels()[i] << " vs " << b.labels()[i];
    if (a.hasScores() && a.scores()[i] != b.scores()[i])
      return ::testing::AssertionFailure() << "score " << i << " differs";
  }
  return ::testing::AssertionSuccess();
}

}  // namespace peduncle::test
