#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "peduncle/core/base/Progress.h"

namespace peduncle::core {

/// Screen-space selection of cloud points for the labelling tools: the points under a brush
/// circle or inside a lasso polygon, by default only those on the visible surface.
///
/// setView() projects every point once per camera pose and builds a point z-buffer (each point
/// splatted over a small square) and a per-pixel index of points; a query then looks only at
/// the pixels it covers, so a brush move costs little even on millions of points. A point is
/// visible when its depth is within `depthTolerance` of the nearest depth at its pixel.
///
/// With setSpacing() each point's square also covers its share of the surface it samples (its
/// local spacing, projected at its depth), so a sampled surface is opaque at any zoom: what lies
/// behind it does not show through the gaps between its points.
class ScreenSelector {
 public:
  /// Per-point spacing of the surface a point samples: the distance to its `neighbours`-th
  /// nearest neighbour (world units), capped at `capFactor` times the cloud's median so that an
  /// isolated point does not hide a wide area. Empty for fewer than neighbours + 1 points, or
  /// when `progress` is cancelled (it reports and is checked as the search goes).
  static std::vector<float> surfaceSpacing(const std::vector<Eigen::Vector3f>& positions,
                                           int neighbours = 4, float capFactor = 8.0f,
                                           Progress* progress = nullptr);

  /// Spacing per point (world units, as surfaceSpacing() gives) used by the next setView()
  /// calls; empty (or a size that is not the cloud's) splats by `splatRadius` only.
  void setSpacing(std::vector<float> spacing) {
    m_spacing = std::make_shared<const std::vector<float>>(std::move(spacing));
  }
  /// The same, shared (a copy of the selector then costs no copy of the spacing).
  void setSpacing(std::shared_ptr<const std::vector<float>> spacing) {
    m_spacing = std::move(spacing);
  }
  const std::shared_ptr<const std::vector<float>>& sharedSpacing() const { return m_spacing; }

  /// `viewProjection` maps world points to clip space (OpenGL convention); pixel (0, 0) is the
  /// top-left corner of a `width` x `height` viewport. With `shown`, points whose entry is 0
  /// (hidden classes in the view) are neither selected nor occlude others. A cancelled
  /// `progress` (checked as the projection goes) leaves an empty view that selects nothing.
  void setView(const std::vector<Eigen::Vector3f>& positions, const Eigen::Matrix4f& viewProjection,
               int width, int height, int splatRadius = 1, float depthTolerance = 0.01f,
               const std::vector<uint8_t>* shown = nullptr, Progress* progress = nullptr);

  /// Points within `radius` pixels of (cx, cy); with `throughSurface` hidden points too.
  std::vector<uint32_t> selectCircle(float cx, float cy, float radius,
                                     bool throughSurface = false) const;
  /// Points inside the polygon (pixel coordinates, closed implicitly).
  std::vector<uint32_t> selectPolygon(const std::vector<Eigen::Vector2f>& polygon,
                                      bool throughSurface = false) const;
  /// The visible point nearest to (cx, cy) within `radius` pixels, or -1.
  int64_t pick(float cx, float cy, float radius = 4.0f) const;
  /// What a frame of this view shows when every point is drawn as a square of `cell` pixels:
  /// per cell of `cell` x `cell` pixels, the visible point nearest the camera among those whose
  /// centre falls in it. At most one point per cell, ascending; drawing them alone gives the
  /// picture of the whole cloud at a cost bound by the viewport's size, not the cloud's.
  std::vector<uint32_t> visiblePoints(int cell) const;

  int width() const { return m_width; }
  int height() const { return m_height; }

 private:
  /// The points of the pixels in [x0, x1] x [y0, y1] for which inside(position) holds (those of
  /// a pixel for which wholeInside(x, y) holds, all of it inside, untested), ascending.
  template <typename Inside, typename WholeInside>
  std::vector<uint32_t> select(int x0, int y0, int x1, int y1, bool through, Inside&& inside,
                               WholeInside&& wholeInside) const;

  int m_width = 0, m_height = 0;
  float m_tolerance = 0.01f;
  std::shared_ptr<const std::vector<float>> m_spacing;  ///< per point, world units (or none)
  std::vector<float> m_depth;          ///< z-buffer, view depth per pixel (splatted)
  std::vector<uint32_t> m_pixelStart;  ///< CSR over pixels: points whose centre falls in it
  /// Each pixel's points in ascending order, those on the visible surface (within the depth
  /// tolerance of the pixel's nearest) first, m_pixelVisible[p] of them.
  std::vector<uint32_t> m_pixelPoints;
  std::vector<uint32_t> m_pixelVisible;
  std::vector<float> m_pointDepth;       ///< per point (NaN when behind the camera or off screen)
  std::vector<Eigen::Vector2f> m_pixel;  ///< per point, sub-pixel position
};

}  // namespace peduncle::core
