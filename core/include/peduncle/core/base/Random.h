#pragma once

#include <cstdint>

namespace peduncle::core {

/// A deterministic random generator (SplitMix64-seeded xoshiro256**), the same on every
/// platform, unlike the standard library's distributions.
class Random {
 public:
  explicit Random(uint64_t seed);
  uint64_t next();
  double uniform();  ///< [0, 1)
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  double normal(double mean = 0.0, double sigma = 1.0);
  int integer(int lo, int hi);  ///< inclusive

 private:
  uint64_t m_s[4];
  bool m_haveSpare = false;
  double m_spare = 0;
};

}  // namespace peduncle::core
