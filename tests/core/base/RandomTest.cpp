// Guards against random numbers that differ between platforms or runs with the same seed,
// integers outside their range, and uniform or normal draws with the wrong moments.
#include "peduncle/core/base/Random.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

using peduncle::core::Random;

TEST(Random, SameSeedSameSequenceOtherSeedOther) {
  Random a(42), b(42), c(43);
  int differ = 0;
  for (int i = 0; i < 100; ++i) {
    const uint64_t x = a.next();
    EXPECT_EQ(x, b.next());
    differ += x != c.next();
  }
  EXPECT_GT(differ, 95);
}

TEST(Random, IntegersCoverTheInclusiveRangeAndNothingElse) {
  Random rng(7);
  std::vector<int> seen(5, 0);
  for (int i = 0; i < 5000; ++i) {
    const int v = rng.integer(-2, 2);
    ASSERT_GE(v, -2);
    ASSERT_LE(v, 2);
    ++seen[static_cast<std::size_t>(v + 2)];
  }
  for (int count : seen)
    EXPECT_NEAR(count, 1000, 150);
}

TEST(Random, UniformAndNormalHaveTheirMoments) {
  Random rng(2017);
  const int n = 20000;
  double sumU = 0, sumN = 0, sumN2 = 0;
  for (int i = 0; i < n; ++i) {
    const double u = rng.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sumU += u;
    const double g = rng.normal(3.0, 2.0);
    sumN += g;
    sumN2 += g * g;
  }
  EXPECT_NEAR(sumU / n, 0.5, 0.01);
  const double mean = sumN / n;
  EXPECT_NEAR(mean, 3.0, 0.05);
  EXPECT_NEAR(std::sqrt(sumN2 / n - mean * mean), 2.0, 0.05);
}
