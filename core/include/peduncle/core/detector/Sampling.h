#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace peduncle::core {

/// Stratified subsample indices (sorted), keeping each class's share; deterministic in `seed`.
std::vector<std::size_t> stratifiedSample(const std::vector<int8_t>& y, std::size_t maxSamples,
                                          uint32_t seed);

}  // namespace peduncle::core
