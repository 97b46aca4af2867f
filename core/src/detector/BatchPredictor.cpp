#include "peduncle/core/detector/BatchPredictor.h"

#include <libsvm/svm.h>
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <numeric>

#include "RbfKernel.h"

namespace peduncle::core {

namespace {
constexpr int kPointBlock = 128;  // points per task (a multiple of kRbfTileRows)
constexpr int kSvChunk = 1024;    // support vectors per L2-sized chunk (multiple of kRbfTileCols)
constexpr int kGroupMax = 64;     // support vectors per float32 group at most

bool cpuHasAvx2Fma() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
}
/// libgcc's check covers the operating system too (it saves the ZMM registers: XCR0).
bool cpuHasAvx512f() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx512f");
}
}  // namespace

BatchPredictor::BatchPredictor(const Model& model) : m_model(model) {
  const svm_model* svm = model.svm();
  m_dim = model.dimension();
  m_orientation = model.orientation();
  if (!svm)
    return;
  m_rho = svm->rho[0];
  m_svCount = static_cast<std::size_t>(svm->l);
  const auto d = static_cast<std::size_t>(m_dim);
  auto dense = [&](std::size_t j, std::vector<double>& row) {
    std::fill(row.begin(), row.end(), 0.0);
    for (const svm_node* n = svm->SV[j]; n->index != -1; ++n)
      row[static_cast<std::size_t>(n->index - 1)] = n->value;
  };
  std::vector<double> row(d);
  if (svm->param.kernel_type == RBF) {
    std::vector<double> all(m_svCount * d);
    m_kind = Kind::Rbf;
    m_gamma = svm->param.gamma;
    constexpr std::size_t tile = detail::kRbfTileCols;
    m_svPadded = (m_svCount + tile - 1) / tile * tile;
    m_svT.assign(d * m_svPadded, 0.0);
    m_svNorm.assign(m_svPadded, 0.0);
    m_coef.assign(m_svPadded, 0.0);
    for (std::size_t j = 0; j < m_svCount; ++j) {
      dense(j, row);
      double norm = 0;
      for (std::size_t k = 0; k < d; ++k) {
        m_svT[k * m_svPadded + j] = row[k];
        all[j * d + k] = row[k];
        norm += row[k] * row[k];
      }
      m_svNorm[j] = norm;
      m_coef[j] = svm->sv_coef[0][j];
    }
    if (cpuHasAvx2Fma()) {
      m_rbf = cpuHasAvx512f() ? RbfKernel::Avx512F32 : RbfKernel::Avx2F32;
      buildGroups(all);
    }
  } else if (svm->param.kernel_type == LINEAR) {
    m_kind = Kind::Linear;
    m_weights.assign(d, 0.0);
    for (std::size_t j = 0; j < m_svCount; ++j) {
      dense(j, row);
      for (std::size_t k = 0; k < d; ++k)
        m_weights[k] += svm->sv_coef[0][j] * row[k];
    }
  }
}

void BatchPredictor::buildGroups(const std::vector<double>& dense) {
  // Compact groups by recursive median splits along the widest dimension (a k-d partition):
  // a point that is near any support vector of a group is near the group's centre, so the
  // centred values the float32 kernel multiplies are small exactly where the kernel matters.
  const auto d = static_cast<std::size_t>(m_dim);
  std::vector<std::size_t> order(m_svCount);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::vector<std::pair<std::size_t, std::size_t>> pending{{0, m_svCount}}, leaves;
  while (!pending.empty()) {
    const auto [begin, end] = pending.back();
    pending.pop_back();
    if (end - begin <= static_cast<std::size_t>(kGroupMax)) {
      if (end > begin)
        leaves.emplace_back(begin, end);
      continue;
    }
    std::size_t widest = 0;
    double widestRange = -1;
    for (std::size_t k = 0; k < d; ++k) {
      double lo = dense[order[begin] * d + k], hi = lo;
      for (std::size_t i = begin; i < end; ++i) {
        lo = std::min(lo, dense[order[i] * d + k]);
        hi = std::max(hi, dense[order[i] * d + k]);
      }
      if (hi - lo > widestRange) {
        widestRange = hi - lo;
        widest = k;
      }
    }
    // Split at a multiple of the kernel's tile, so that groups need little padding.
    constexpr std::size_t tile = detail::kRbfF32TileCols;
    const std::size_t mid = begin + ((end - begin) / 2 + tile - 1) / tile * tile;
    std::nth_element(order.begin() + static_cast<std::ptrdiff_t>(begin),
                     order.begin() + static_cast<std::ptrdiff_t>(mid),
                     order.begin() + static_cast<std::ptrdiff_t>(end),
                     [&](std::size_t a, std::size_t b) {
                       return dense[a * d + widest] < dense[b * d + widest];
                     });
    pending.emplace_back(mid, end);
    pending.emplace_back(begin, mid);
  }
  std::sort(leaves.begin(), leaves.end());
  constexpr std::size_t tile = detail::kRbfF32TileCols;
  for (const auto& [begin, end] : leaves) {
    SvGroup g;
    g.first = m_groupNorm.size();
    g.count = static_cast<int>((end - begin + tile - 1) / tile * tile);
    g.centre = m_groupCentre.size();
    std::vector<double> centre(d, 0.0);
    for (std::size_t i = begin; i < end; ++i)
      for (std::size_t k = 0; k < d; ++k)
        centre[k] += dense[order[i] * d + k];
    for (auto& c : centre)
      c /= double(end - begin);
    m_groupCentre.insert(m_groupCentre.end(), centre.begin(), centre.end());
    const auto count = static_cast<std::size_t>(g.count);
    const std::size_t base = m_groupSvT.size();
    m_groupSvT.resize(base + d * count, 0.0f);
    m_groupNorm.resize(g.first + count, 0.0f);
    m_groupCoef.resize(g.first + count, 0.0);
    for (std::size_t i = begin; i < end; ++i) {
      const std::size_t j = i - begin, sv = order[i];
      double norm = 0;
      for (std::size_t k = 0; k < d; ++k) {
        const float v = static_cast<float>(dense[sv * d + k] - centre[k]);
        m_groupSvT[base + k * count + j] = v;
        norm += double(v) * double(v);
      }
      m_groupNorm[g.first + j] = static_cast<float>(norm);
      m_groupCoef[g.first + j] = m_coef[sv];
    }
    m_groups.push_back(g);
  }
}

void BatchPredictor::useDoubleKernel() {
  if (m_rbf == RbfKernel::Avx2F32 || m_rbf == RbfKernel::Avx512F32)
    m_rbf = RbfKernel::Avx2;
}

void BatchPredictor::useAvx2Kernel() {
  if (m_rbf == RbfKernel::Avx512F32)
    m_rbf = RbfKernel::Avx2F32;
}

const char* BatchPredictor::path() const {
  switch (m_kind) {
    case Kind::Rbf:
      return m_rbf == RbfKernel::Avx512F32 ? "avx512-f32"
             : m_rbf == RbfKernel::Avx2F32 ? "avx2-f32"
             : m_rbf == RbfKernel::Avx2    ? "avx2"
                                           : "generic";
    case Kind::Linear:
      return "linear";
    case Kind::Libsvm:
      break;
  }
  return "libsvm";
}

std::vector<float> BatchPredictor::decision(const FeatureMatrix& features,
                                            Progress* progress) const {
  const auto d =
      decision(features.values.data(), static_cast<std::size_t>(features.rows()), progress);
  return std::vector<float>(d.begin(), d.end());
}

std::vector<double> BatchPredictor::decision(const float* rows, std::size_t count,
                                             Progress* progress) const {
  std::vector<double> out(count, 0.0);
  if (count == 0)
    return out;
  const int d = m_dim;
  const Scaling& scaling = m_model.scaling;
  const int threads = m_threads > 0 ? m_threads : omp_get_max_threads();
  const std::size_t blocks = (count + kPointBlock - 1) / kPointBlock;
  std::atomic<std::size_t> done{0};
  std::atomic<bool> cancelled{false};

  if (m_kind == Kind::Libsvm) {
#pragma omp parallel for schedule(dynamic, 64) num_threads(threads)
    for (std::size_t i = 0; i < count; ++i)
      out[i] = m_model.decisionLibsvm(rows + i * static_cast<std::size_t>(d));
    return out;
  }

  const auto rbf =
      m_rbf == RbfKernel::Generic ? &detail::generic::rbfAccumulate : &detail::avx2::rbfAccumulate;
#pragma omp parallel num_threads(threads)
  {
    std::vector<double> x(static_cast<std::size_t>(kPointBlock) * static_cast<std::size_t>(d));
    std::vector<double> xNorm(kPointBlock), f(kPointBlock);
    std::vector<float> scratch(x.size() + kPointBlock);
#pragma omp for schedule(dynamic, 1)
    for (std::size_t b = 0; b < blocks; ++b) {
      if (cancelled.load(std::memory_order_relaxed))
        continue;
      const std::size_t first = b * kPointBlock;
      const int n = static_cast<int>(std::min<std::size_t>(kPointBlock, count - first));
      const int padded =
          (n + detail::kRbfTileRows - 1) / detail::kRbfTileRows * detail::kRbfTileRows;
      for (int p = 0; p < padded; ++p) {
        double norm = 0;
        for (int k = 0; k < d; ++k) {
          double v = 0;
          if (p < n) {
            v = rows[(first + static_cast<std::size_t>(p)) * static_cast<std::size_t>(d) +
                     static_cast<std::size_t>(k)];
            if (scaling.enabled())
              v = (v - scaling.mean[k]) / scaling.scale[k];
          }
          x[static_cast<std::size_t>(p) * d + k] = v;
          norm += v * v;
        }
        xNorm[p] = norm;
        f[p] = 0;
      }
      if (m_kind == Kind::Linear) {
        for (int p = 0; p < n; ++p) {
          double s = 0;
          for (int k = 0; k < d; ++k)
            s += x[static_cast<std::size_t>(p) * d + k] * m_weights[k];
          f[p] = s;
        }
      } else if (m_rbf == RbfKernel::Avx2F32 || m_rbf == RbfKernel::Avx512F32) {
        const auto f32 = m_rbf == RbfKernel::Avx512F32 ? &detail::avx512f32::rbfAccumulate
                                                       : &detail::avx2f32::rbfAccumulate;
        for (const SvGroup& g : m_groups) {
          detail::RbfBlockF32 blk;
          blk.x = x.data();
          blk.centre = m_groupCentre.data() + g.centre;
          blk.scratch = scratch.data();
          blk.rows = padded;
          blk.dim = d;
          blk.svT = m_groupSvT.data() + g.first * static_cast<std::size_t>(d);
          blk.svNorm = m_groupNorm.data() + g.first;
          blk.coef = m_groupCoef.data() + g.first;
          blk.svCount = g.count;
          blk.gamma = static_cast<float>(m_gamma);
          blk.out = f.data();
          f32(blk);
        }
      } else {
        for (std::size_t j0 = 0; j0 < m_svPadded; j0 += kSvChunk) {
          detail::RbfBlock blk;
          blk.x = x.data();
          blk.xNorm = xNorm.data();
          blk.rows = padded;
          blk.dim = d;
          blk.svT = m_svT.data() + j0;
          blk.svStride = m_svPadded;
          blk.svNorm = m_svNorm.data() + j0;
          blk.coef = m_coef.data() + j0;
          blk.svCount = static_cast<int>(std::min<std::size_t>(kSvChunk, m_svPadded - j0));
          blk.gamma = m_gamma;
          blk.out = f.data();
          rbf(blk);
        }
      }
      for (int p = 0; p < n; ++p)
        out[first + static_cast<std::size_t>(p)] = m_orientation * (f[p] - m_rho);
      const std::size_t finished = ++done;
      if (progress && omp_get_thread_num() == 0) {
        if (progress->cancelled())
          cancelled = true;
        progress->report(double(finished) / double(blocks), "Scoring");
      }
    }
  }
  return out;
}

}  // namespace peduncle::core
