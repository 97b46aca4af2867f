#include "peduncle/core/features/UnitsCheck.h"

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

namespace peduncle::core {

namespace {

constexpr std::size_t kMaxTreePoints = 300000;
constexpr std::size_t kQueries = 2000;
constexpr double kTypicalSpacing = 0.002;  // metres between points of a close-range scan
constexpr double kSmallestObject = 0.05;   // metres: a bounding box smaller is no plant scan
constexpr float kFarFromOrigin = 1000.0f;  // metres: beyond, float steps reach 0.06 mm and more

std::string number(double v) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

}  // namespace

UnitsCheck checkUnits(const LabeledCloud& cloud, double radius) {
  UnitsCheck out;
  out.radius = radius;
  if (cloud.size() < 3)
    return out;
  const auto box = cloud.bounds();
  out.diagonal = double(box.diagonal().norm());
  // How far the coordinates reach from the origin, and the float step there.
  const float reach = std::max(box.min().cwiseAbs().maxCoeff(), box.max().cwiseAbs().maxCoeff());
  if (std::isfinite(reach) && reach > kFarFromOrigin) {
    const double step = double(std::nextafter(reach, INFINITY) - reach);
    out.precision =
        "the points lie up to " + number(reach / 1000.0) +
        " km from the origin, where 32-bit coordinates step by " + number(step * 1000.0) +
        " mm: shift the cloud near the origin (as CloudCompare's global shift does) for full "
        "precision";
  }

  const std::size_t n = cloud.size();
  const std::size_t stride = (n + kMaxTreePoints - 1) / kMaxTreePoints;
  auto xyz = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  xyz->reserve(n / stride + 1);
  for (std::size_t i = 0; i < n; i += stride) {
    const auto& p = cloud.positions()[i];
    xyz->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  }
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(xyz);
  std::vector<double> spacing;
  const std::size_t m = xyz->size();
  const std::size_t step = std::max<std::size_t>(1, m / kQueries);
  std::vector<int> index(2);
  std::vector<float> squared(2);
  for (std::size_t i = 0; i < m; i += step) {
    if (tree.nearestKSearch((*xyz)[i], 2, index, squared) == 2 && squared[1] > 0.0f)
      spacing.push_back(std::sqrt(double(squared[1])));
  }
  if (spacing.empty())
    return out;
  std::nth_element(spacing.begin(), spacing.begin() + spacing.size() / 2, spacing.end());
  // A sample of a surface every `stride` points has sqrt(stride) times the spacing.
  out.medianSpacing = spacing[spacing.size() / 2] / std::sqrt(double(stride));
  if (out.medianSpacing <= radius)
    return out;

  // The spacing says the radius holds no neighbours: guess the units that give a close-range
  // scan's few millimetres between points.
  double best = 1e9;
  for (const auto& [scale, name] : {std::pair<double, const char*>{0.001, "millimetres"},
                                    std::pair<double, const char*>{0.01, "centimetres"}}) {
    const double metres = out.medianSpacing * scale;
    const double off = std::abs(std::log10(metres / kTypicalSpacing));
    if (metres <= radius && out.diagonal * scale >= kSmallestObject && off < best) {
      best = off;
      out.suggestedScale = scale;
      out.units = name;
    }
  }
  const std::string numbers = "median point spacing " + number(out.medianSpacing) +
                              " and bounding-box diagonal " + number(out.diagonal) +
                              " (in the file's units)";
  if (out.suggestedScale > 0) {
    const std::string s = number(out.suggestedScale);
    out.warning = numbers + " look like " + out.units + ", while the radii are metres (" +
                  number(radius) + " holds no neighbours at this spacing); read it with scale " +
                  s + " (`--scale " + s + "`, or \"scale\": " + s +
                  " for the cloud in the manifest, or a copy in metres from `peduncle convert "
                  "IN OUT --scale " +
                  s + "`)";
  }
  // A sparse cloud in metres (a spacing above the radius, no units that make it a close-range
  // scan) is no units problem: no warning.
  return out;
}

}  // namespace peduncle::core
