#include "peduncle/core/detector/Sampling.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

namespace peduncle::core {

std::vector<std::size_t> stratifiedSample(const std::vector<int8_t>& y, std::size_t maxSamples,
                                          uint32_t seed) {
  std::vector<std::size_t> pos, neg;
  for (std::size_t i = 0; i < y.size(); ++i)
    (y[i] > 0 ? pos : neg).push_back(i);
  std::vector<std::size_t> out;
  if (maxSamples == 0 || maxSamples >= y.size()) {
    out.resize(y.size());
    std::iota(out.begin(), out.end(), 0);
    return out;
  }
  std::mt19937 rng(seed);
  const double f = double(maxSamples) / double(y.size());
  auto take = [&](std::vector<std::size_t>& v) {
    std::size_t k = static_cast<std::size_t>(std::llround(f * double(v.size())));
    k = std::max<std::size_t>(std::min<std::size_t>(1, v.size()), std::min(k, v.size()));
    // Partial Fisher-Yates with our own index draw: the same sample on every platform.
    for (std::size_t i = 0; i < k; ++i) {
      const std::size_t j = i + static_cast<std::size_t>(rng() % (v.size() - i));
      std::swap(v[i], v[j]);
    }
    out.insert(out.end(), v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k));
  };
  take(pos);
  take(neg);
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace peduncle::core
