#include "peduncle/core/features/ColourFeatures.h"

#include <algorithm>
#include <cmath>

#include "features/FeatureBlocks.h"

namespace peduncle::core {

Eigen::Vector3f rgbToHsv(const Rgb& rgb) {
  const float r = rgb[0], g = rgb[1], b = rgb[2];
  const float mx = std::max({r, g, b}), mn = std::min({r, g, b});
  const float v = mx / 255.0f;
  if (mx == 0.0f)
    return {0.0f, 0.0f, 0.0f};
  const float diff = mx - mn;
  const float s = diff / mx;
  if (diff == 0.0f)
    return {0.0f, s, v};
  float h;
  if (r == mx)
    h = 60.0f * (g - b) / diff;
  else if (g == mx)
    h = 60.0f * (2.0f + (b - r) / diff);
  else
    h = 60.0f * (4.0f + (r - g) / diff);
  if (h < 0.0f)
    h += 360.0f;
  if (h >= 360.0f)
    h -= 360.0f;
  return {h, s, v};
}

namespace detail {

std::vector<Eigen::Vector3f> pointHsv(const LabeledCloud& cloud) {
  std::vector<Eigen::Vector3f> hsv(cloud.size());
  const auto n = static_cast<std::ptrdiff_t>(cloud.size());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t i = 0; i < n; ++i)
    hsv[static_cast<std::size_t>(i)] = rgbToHsv(cloud.colours()[static_cast<std::size_t>(i)]);
  return hsv;
}

void writeColourColumns(ColourFeature colour, const std::vector<Eigen::Vector3f>& hsv,
                        FeatureMatrix& fm, int& col) {
  const auto n = static_cast<Eigen::Index>(hsv.size());
  // In parallel: these are the first columns written, so the matrix's pages are first touched
  // here.
  if (colour == ColourFeature::Hsv) {
#pragma omp parallel for schedule(static)
    for (Eigen::Index i = 0; i < n; ++i)
      fm.values.row(i).segment<3>(col) = hsv[static_cast<std::size_t>(i)];
    col += 3;
  } else if (colour == ColourFeature::CircularHue) {
    // Hue as a point on the circle, so red hues near 0 and 360 degrees are neighbours.
#pragma omp parallel for schedule(static)
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto& c = hsv[static_cast<std::size_t>(i)];
      const double h = c[0] * kPi / 180.0;
      fm.values(i, col + 0) = static_cast<float>(std::cos(h));
      fm.values(i, col + 1) = static_cast<float>(std::sin(h));
      fm.values(i, col + 2) = c[1];
      fm.values(i, col + 3) = c[2];
    }
    col += 4;
  }
}

}  // namespace detail

}  // namespace peduncle::core
