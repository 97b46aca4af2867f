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

/// Support vectors per register tile of the float32 kernel (two vectors of 8 floats).
constexpr int kRbfF32TileCols = 16;

/// The float32 variant: the points and support vectors are taken relative to a centre shared
/// by the block's support vectors (a compact group of them, see BatchPredictor), so the squared
/// norms, and with them the rounding of |x|^2 + |s|^2 - 2 x.s, stay small where the kernel
/// value matters. Each exp is accumulated into `out` in double.
struct RbfBlockF32 {
  const double* x = nullptr;       ///< rows x dim, row-major (as RbfBlock::x)
  const double* centre = nullptr;  ///< dim: the group's centre
  float* scratch = nullptr;        ///< rows x dim + rows floats: x - centre and its norms
  int rows = 0;                    ///< a multiple of kRbfTileRows
  int dim = 0;
  const float* svT = nullptr;  ///< dim x svCount, transposed, minus the centre
  const float* svNorm = nullptr;
  const double* coef = nullptr;  ///< 0 for padding
  int svCount = 0;               ///< a multiple of kRbfF32TileCols
  float gamma = 0;
  double* out = nullptr;
};

namespace generic {
void rbfAccumulate(const RbfBlock& block);
}
namespace avx2f32 {
/// Needs AVX2 and FMA (BatchPredictor checks the CPU).
void rbfAccumulate(const RbfBlockF32& block);
}  // namespace avx2f32
namespace avx512f32 {
/// Needs AVX-512F (BatchPredictor checks the CPU and the operating system).
void rbfAccumulate(const RbfBlockF32& block);
}  // namespace avx512f32
namespace avx2 {
void rbfAccumulate(const RbfBlock& block);
}

}  // namespace peduncle::core::detail
