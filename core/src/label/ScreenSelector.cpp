#include "peduncle/core/label/ScreenSelector.h"

#include <omp.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

#include "features/PointTree.h"

namespace peduncle::core {

namespace {

/// A square splat covers this share of a point's spacing on each side: 0.5 closes a regular
/// grid, the rest covers irregular sampling (gaps up to 1.2 times the 4th-neighbour distance).
constexpr float kSpacingShare = 0.6f;
/// No splat grows beyond this many pixels each side (a point right in front of the camera).
constexpr int kMaxSplat = 48;

}  // namespace

std::vector<float> ScreenSelector::surfaceSpacing(const std::vector<Eigen::Vector3f>& positions,
                                                  int neighbours, float capFactor,
                                                  Progress* progress) {
  const std::size_t n = positions.size();
  neighbours = std::max(1, neighbours);
  if (n < static_cast<std::size_t>(neighbours) + 1)
    return {};
  // The k-d tree the outlier filter uses: exact k nearest, FLANN's distances.
  std::vector<float> spacing(n, 0.0f);
  if (!detail::PointTree::nearestOfEach(
          positions, static_cast<uint32_t>(neighbours) + 1,  // the point itself comes first
          [&](uint32_t i, std::vector<float>& best, float largest) {
            spacing[i] = best.size() > 1 ? std::sqrt(largest) : 0.0f;
          },
          progress, "Surface spacing"))
    return {};
  std::vector<float> sorted = spacing;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(n / 2),
                   sorted.end());
  const float cap = capFactor * sorted[n / 2];
  for (float& s : spacing)
    s = std::min(s, cap);
  return spacing;
}

void ScreenSelector::setView(const std::vector<Eigen::Vector3f>& positions,
                             const Eigen::Matrix4f& viewProjection, int width, int height,
                             int splatRadius, float depthTolerance,
                             const std::vector<uint8_t>* shown, Progress* progress) {
  m_width = std::max(1, width);
  m_height = std::max(1, height);
  m_tolerance = depthTolerance;
  const std::size_t n = positions.size();
  const std::size_t pixels = static_cast<std::size_t>(m_width) * static_cast<std::size_t>(m_height);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float far = std::numeric_limits<float>::infinity();
  m_pointDepth.resize(n);
  m_pixel.resize(n);
  m_depth.assign(pixels, far);
  std::vector<uint32_t> pixelOf(n);
  const bool masked = shown && shown->size() == n;
  const bool spaced = m_spacing && m_spacing->size() == n;
  // Pixels per world unit at clip depth w = 1, along x and y of the screen.
  const float scaleX = 0.5f * static_cast<float>(m_width) * viewProjection.row(0).head<3>().norm();
  const float scaleY = 0.5f * static_cast<float>(m_height) * viewProjection.row(1).head<3>().norm();
  // Each thread projects a share of the points into its own z-buffer (the first thread's is
  // m_depth); the buffers are then merged by their minimum. Big clouds (tens of millions of
  // points) are why: the projection is most of a camera pose's cost.
  const int threads = n >= (std::size_t{1} << 18) ? std::max(1, omp_get_max_threads()) : 1;
  std::vector<std::vector<float>> others(static_cast<std::size_t>(threads - 1));
  std::atomic<bool> stop{false};
#pragma omp parallel num_threads(threads)
  {
    const int t = omp_get_thread_num();
    float* depth = m_depth.data();
    if (t > 0) {
      others[static_cast<std::size_t>(t - 1)].assign(pixels, far);
      depth = others[static_cast<std::size_t>(t - 1)].data();
    }
#pragma omp for schedule(static)
    for (std::ptrdiff_t s = 0; s < static_cast<std::ptrdiff_t>(n); ++s) {
      const auto i = static_cast<std::size_t>(s);
      pixelOf[i] = UINT32_MAX;
      m_pointDepth[i] = nan;
      if ((i & 0xFFFFF) == 0xFFFFF && progress && progress->cancelled())
        stop.store(true, std::memory_order_relaxed);
      if (stop.load(std::memory_order_relaxed) || (masked && !(*shown)[i]))
        continue;
      const Eigen::Vector4f c = viewProjection * positions[i].homogeneous();
      if (c.w() <= 1e-9f)
        continue;  // behind the camera
      const float x = (c.x() / c.w() * 0.5f + 0.5f) * static_cast<float>(m_width);
      const float y = (0.5f - c.y() / c.w() * 0.5f) * static_cast<float>(m_height);
      if (!(x >= 0.0f && y >= 0.0f && x < static_cast<float>(m_width) &&
            y < static_cast<float>(m_height)))
        continue;
      const int px = std::min(m_width - 1, static_cast<int>(x));
      const int py = std::min(m_height - 1, static_cast<int>(y));
      m_pixel[i] = Eigen::Vector2f(x, y);
      m_pointDepth[i] = c.w();  // view-space distance along the optical axis
      pixelOf[i] = static_cast<uint32_t>(py * m_width + px);
      int rx = splatRadius, ry = splatRadius;
      if (spaced) {
        // The point's share of its surface, in pixels at its depth.
        const float share = kSpacingShare * (*m_spacing)[i] / c.w();
        rx = std::max(rx, std::min(kMaxSplat, static_cast<int>(std::ceil(share * scaleX))));
        ry = std::max(ry, std::min(kMaxSplat, static_cast<int>(std::ceil(share * scaleY))));
      }
      const int sx0 = std::max(0, px - rx), sx1 = std::min(m_width - 1, px + rx);
      const int sy0 = std::max(0, py - ry), sy1 = std::min(m_height - 1, py + ry);
      for (int sy = sy0; sy <= sy1; ++sy) {
        float* row = depth + static_cast<std::size_t>(sy) * m_width;
        for (int sx = sx0; sx <= sx1; ++sx)
          row[sx] = std::min(row[sx], c.w());
      }
    }
  }
  if (stop.load()) {
    m_depth.clear();  // selects nothing
    m_pixelStart.assign(1, 0);
    m_pixelPoints.clear();
    m_pixelVisible.clear();
    return;
  }
  for (const auto& other : others)
    for (std::size_t p = 0; p < pixels; ++p)
      m_depth[p] = std::min(m_depth[p], other[p]);
  others.clear();
  // Points per pixel, the visible ones first: a query takes those of a pixel inside its shape
  // without looking at a point.
  std::vector<uint32_t> counts(pixels + 1, 0);
  m_pixelVisible.assign(pixels, 0);
  const auto visible = [&](std::size_t i) {
    return m_pointDepth[i] <= m_depth[pixelOf[i]] + m_tolerance;
  };
  for (std::size_t i = 0; i < n; ++i)
    if (pixelOf[i] != UINT32_MAX) {
      ++counts[pixelOf[i] + 1];
      m_pixelVisible[pixelOf[i]] += visible(i);
    }
  for (std::size_t p = 0; p < pixels; ++p)
    counts[p + 1] += counts[p];
  m_pixelStart = counts;
  m_pixelPoints.assign(counts[pixels], 0);
  std::vector<uint32_t> front(counts.begin(), counts.end() - 1), back(pixels);
  for (std::size_t p = 0; p < pixels; ++p)
    back[p] = front[p] + m_pixelVisible[p];
  for (std::size_t i = 0; i < n; ++i)
    if (pixelOf[i] != UINT32_MAX) {
      auto& slot = visible(i) ? front[pixelOf[i]] : back[pixelOf[i]];
      m_pixelPoints[slot++] = static_cast<uint32_t>(i);
    }
}

namespace {

/// Sorts distinct indices. Many of them (a brush over millions of points) go through a bitmap
/// of their range, read back in order: a few milliseconds where std::sort took tens.
void sortDistinct(std::vector<uint32_t>& v) {
  if (v.size() < 4096) {
    std::sort(v.begin(), v.end());
    return;
  }
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  const uint32_t first = *lo;
  const std::size_t words = (std::size_t(*hi) - first) / 64 + 1;
  if (words > 16 * v.size()) {
    std::sort(v.begin(), v.end());
    return;
  }
  // Kept between calls: a fresh bitmap of megabytes costs its page faults on every brush move.
  thread_local std::vector<uint64_t> bits;
  bits.assign(words, 0);
  for (uint32_t i : v)
    bits[(i - first) >> 6] |= uint64_t{1} << ((i - first) & 63);
  std::size_t k = 0;
  for (std::size_t w = 0; w < words; ++w)
    for (uint64_t b = bits[w]; b != 0; b &= b - 1)
      v[k++] = first + static_cast<uint32_t>(w * 64) + static_cast<uint32_t>(__builtin_ctzll(b));
  v.resize(k);
}

}  // namespace

template <typename Inside, typename WholeInside>
std::vector<uint32_t> ScreenSelector::select(int x0, int y0, int x1, int y1, bool through,
                                             Inside&& inside, WholeInside&& wholeInside) const {
  std::vector<uint32_t> out;
  x0 = std::max(x0, 0);
  y0 = std::max(y0, 0);
  x1 = std::min(x1, m_width - 1);
  y1 = std::min(y1, m_height - 1);
  std::size_t most = 0;  // what the pixels hold: out never grows twice
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const std::size_t p = static_cast<std::size_t>(y) * m_width + x;
      most += through ? m_pixelStart[p + 1] - m_pixelStart[p] : m_pixelVisible[p];
    }
  out.reserve(most);
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const std::size_t p = static_cast<std::size_t>(y) * m_width + x;
      const uint32_t begin = m_pixelStart[p];
      const uint32_t end = through ? m_pixelStart[p + 1] : begin + m_pixelVisible[p];
      if (begin == end)
        continue;
      if (wholeInside(x, y)) {
        out.insert(out.end(), m_pixelPoints.begin() + begin, m_pixelPoints.begin() + end);
        continue;
      }
      for (uint32_t k = begin; k < end; ++k)
        if (inside(m_pixel[m_pixelPoints[k]]))
          out.push_back(m_pixelPoints[k]);
    }
  sortDistinct(out);
  return out;
}

std::vector<uint32_t> ScreenSelector::selectCircle(float cx, float cy, float radius,
                                                   bool throughSurface) const {
  if (m_depth.empty())
    return {};
  const float r2 = radius * radius;
  // A pixel is inside when its four corners are, with a margin for the rounding of the points'
  // own test (the circle is convex): its points are then taken untested.
  const double whole = double(radius) * (1.0 - 1e-4) - 1e-3;
  const double whole2 = whole > 0 ? whole * whole : -1.0;
  return select(
      static_cast<int>(std::floor(cx - radius)), static_cast<int>(std::floor(cy - radius)),
      static_cast<int>(std::ceil(cx + radius)), static_cast<int>(std::ceil(cy + radius)),
      throughSurface,
      [&](const Eigen::Vector2f& q) { return (q - Eigen::Vector2f(cx, cy)).squaredNorm() <= r2; },
      [&](int x, int y) {
        const double dx = std::max(std::abs(x - double(cx)), std::abs(x + 1 - double(cx)));
        const double dy = std::max(std::abs(y - double(cy)), std::abs(y + 1 - double(cy)));
        return dx * dx + dy * dy <= whole2;
      });
}

std::vector<uint32_t> ScreenSelector::selectPolygon(const std::vector<Eigen::Vector2f>& polygon,
                                                    bool throughSurface) const {
  if (m_depth.empty() || polygon.size() < 3)
    return {};
  Eigen::Vector2f lo = polygon.front(), hi = polygon.front();
  for (const auto& v : polygon) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const auto inside = [&](const Eigen::Vector2f& q) {
    // Even-odd rule.
    bool in = false;
    for (std::size_t a = 0, b = polygon.size() - 1; a < polygon.size(); b = a++) {
      const auto& pa = polygon[a];
      const auto& pb = polygon[b];
      if ((pa.y() > q.y()) != (pb.y() > q.y()) &&
          q.x() < (pb.x() - pa.x()) * (q.y() - pa.y()) / (pb.y() - pa.y()) + pa.x())
        in = !in;
    }
    return in;
  };
  return select(static_cast<int>(std::floor(lo.x())), static_cast<int>(std::floor(lo.y())),
                static_cast<int>(std::ceil(hi.x())), static_cast<int>(std::ceil(hi.y())),
                throughSurface, inside, [](int, int) { return false; });  // every point tested
}

std::vector<uint32_t> ScreenSelector::visiblePoints(int cell) const {
  std::vector<uint32_t> out;
  if (m_depth.empty())
    return out;
  cell = std::max(1, cell);
  for (int y0 = 0; y0 < m_height; y0 += cell)
    for (int x0 = 0; x0 < m_width; x0 += cell) {
      uint32_t best = UINT32_MAX;
      float bestDepth = std::numeric_limits<float>::infinity();
      for (int y = y0; y < std::min(m_height, y0 + cell); ++y)
        for (int x = x0; x < std::min(m_width, x0 + cell); ++x) {
          const std::size_t p = static_cast<std::size_t>(y) * m_width + x;
          for (uint32_t k = m_pixelStart[p]; k < m_pixelStart[p] + m_pixelVisible[p]; ++k) {
            const uint32_t i = m_pixelPoints[k];
            const float d = m_pointDepth[i];
            if (d < bestDepth) {
              bestDepth = d;
              best = i;
            }
          }
        }
      if (best != UINT32_MAX)
        out.push_back(best);
    }
  std::sort(out.begin(), out.end());
  return out;
}

int64_t ScreenSelector::pick(float cx, float cy, float radius) const {
  int64_t best = -1;
  float bestDistance = std::numeric_limits<float>::infinity();
  for (uint32_t i : selectCircle(cx, cy, radius, false)) {
    const float d = (m_pixel[i] - Eigen::Vector2f(cx, cy)).squaredNorm();
    if (d < bestDistance) {
      bestDistance = d;
      best = i;
    }
  }
  return best;
}

}  // namespace peduncle::core
