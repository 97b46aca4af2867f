#pragma once

#include <cstddef>

namespace peduncle::core::detail {

constexpr int kRbfTileRows = 4;  ///< points per register tile
constexpr int kRbfTileCols = 8;  ///< support vectors per register tile

/// One block of work: out[p] += sum_j coef[j] * exp(-gamma * |x_p - s_j|^2), with the squared
/// distance computed as |x|^2 + |s|^2 - 2 x.s in double precision.
struct RbfBlock {
  const double* x = nullptr;      ///< rows x dim, row-major; rows a multiple of kRbfTileRows
  const double* xNorm = nullptr;  ///< |x_p|^2
  int rows = 0;
  int dim = 0;
  const double* svT = nullptr;  ///< dim x svStride, support vectors transposed (column j = SV j)
  std::size_t svStride = 0;
  const double* svNorm = nullptr;  ///< |s_j|^2 (offset to this block's first SV)
  const double* coef = nullptr;    ///< dual coefficients (0 for padding)
  int svCount = 0;                 ///< a multiple of kRbfTileCols
  double gamma = 0;
  double* out = nullptr;
};

namespace generic {
void rbfAccumulate(const RbfBlock& block);
}
namespace avx2 {
void rbfAccumulate(const RbfBlock& block);
}

}  // namespace peduncle::core::detail
