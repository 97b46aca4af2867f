#include "peduncle/core/pose/CutPose.h"

#include "PointClusters.h"

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <queue>

namespace peduncle::core {

const char* cutStatusName(CutStatus status) {
  switch (status) {
    case CutStatus::Ok:
      return "ok";
    case CutStatus::NoPeduncle:
      return "no_peduncle";
    case CutStatus::Occluded:
      return "occluded";
    case CutStatus::Ambiguous:
      return "ambiguous";
  }
  return "ambiguous";
}

Eigen::Vector3f sensorUp(const SensorPose& sensor) {
  return (sensor.orientation * Eigen::Vector3f(0, -1, 0)).normalized();
}

namespace {

using Vec3 = Eigen::Vector3f;

struct Fruit {
  Vec3 centre, top;
  float radius = 0;
  std::vector<uint32_t> points;
};

/// A sphere through the visible cap (algebraic least squares), checked against what a pepper
/// can be; else the centroid pushed half a radius away from the sensor.
Fruit fitFruit(const std::vector<Vec3>& all, std::vector<uint32_t> points, const Vec3& sensor,
               const Vec3& up) {
  Fruit f;
  const auto n = static_cast<Eigen::Index>(points.size());
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (uint32_t i : points)
    centroid += all[i].cast<double>();
  centroid /= static_cast<double>(n);
  // The least-squares solution of 2 p.c + d = |p|^2 over the points, through its normal
  // equations (4 x 4): the points are centred, so these are well conditioned, and they cost
  // one pass over the points where a QR of the n x 4 system cost several.
  Eigen::Matrix4d AtA = Eigen::Matrix4d::Zero();
  Eigen::Vector4d Atb = Eigen::Vector4d::Zero();
  double extent2 = 0;
  for (Eigen::Index k = 0; k < n; ++k) {
    const Eigen::Vector3d p = all[points[static_cast<std::size_t>(k)]].cast<double>() - centroid;
    const Eigen::Vector4d row(2 * p.x(), 2 * p.y(), 2 * p.z(), 1.0);
    AtA.noalias() += row * row.transpose();
    Atb += row * p.squaredNorm();
    extent2 = std::max(extent2, p.squaredNorm());
  }
  const double extent = std::sqrt(extent2);
  const Eigen::Vector4d s = AtA.ldlt().solve(Atb);
  const Eigen::Vector3d c = s.head<3>();
  const double r2 = s[3] + c.squaredNorm();
  const Eigen::Vector3d view = (centroid - sensor.cast<double>()).normalized();
  Eigen::Vector3d centre;
  double radius;
  if (r2 > 0 && std::sqrt(r2) > 0.012 && std::sqrt(r2) < 0.08 && c.dot(view) > 0 &&
      c.norm() < 0.08) {
    radius = std::sqrt(r2);
    centre = centroid + c;
  } else {
    radius = std::clamp(extent * 0.7, 0.015, 0.06);
    centre = centroid + 0.5 * radius * view;
  }
  f.centre = centre.cast<float>();
  f.radius = static_cast<float>(radius);
  // The top: where the fruit's points end along up (a high percentile, robust to a stray
  // point), on the fruit's axis.
  std::vector<float> heights;
  heights.reserve(points.size());
  for (uint32_t i : points)
    heights.push_back((all[i] - f.centre).dot(up));
  const std::size_t q = std::min(heights.size() - 1, heights.size() * 97 / 100);
  std::nth_element(heights.begin(), heights.begin() + static_cast<std::ptrdiff_t>(q),
                   heights.end());
  f.top = f.centre + std::max(0.0f, heights[q]) * up;
  f.points = std::move(points);
  return f;
}

/// Principal axis of `points` and how line-like they are (1 = a line, 0 = isotropic).
std::pair<Vec3, float> principalAxis(const std::vector<Vec3>& points) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : points)
    mean += p.cast<double>();
  mean /= static_cast<double>(points.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : points) {
    const Eigen::Vector3d d = p.cast<double>() - mean;
    cov += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  const Eigen::Vector3d ev = eig.eigenvalues();  // ascending
  const float linearity = ev[2] > 0 ? static_cast<float>(1.0 - ev[1] / ev[2]) : 0.0f;
  return {eig.eigenvectors().col(2).cast<float>().normalized(), linearity};
}

/// Geodesic distance from `origin` of each of `pts` (one connected group) through their
/// neighbour graph, starting from the points nearest `origin` (Dijkstra).
std::vector<float> geodesicFrom(const NeighbourGraph& graph, const std::vector<Vec3>& pts,
                                const Vec3& origin) {
  std::vector<float> dist(pts.size(), std::numeric_limits<float>::infinity());
  if (pts.empty())
    return dist;
  float nearest = std::numeric_limits<float>::infinity();
  for (const auto& p : pts)
    nearest = std::min(nearest, (p - origin).norm());
  using Item = std::pair<float, std::size_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  for (std::size_t d = 0; d < pts.size(); ++d)
    if ((pts[d] - origin).norm() <= nearest + 0.003f) {
      dist[d] = 0;
      queue.push({0.0f, d});
    }
  while (!queue.empty()) {
    const auto [at, d] = queue.top();
    queue.pop();
    if (at > dist[d])
      continue;
    for (uint32_t e = graph.start[d]; e < graph.start[d + 1]; ++e) {
      const uint32_t m = graph.next[e];
      const float nd = at + graph.length[e];
      if (nd < dist[m]) {
        dist[m] = nd;
        queue.push({nd, m});
      }
    }
  }
  return dist;
}

struct Band {
  float geo;    ///< mean geodesic distance of the band's points
  Vec3 centre;  ///< their centroid
};

/// The centroid of the points in each band of `width` of their geodesic distance, in order.
std::vector<Band> bandCentroids(const std::vector<Vec3>& pts, const std::vector<float>& geo,
                                float width) {
  float maxGeo = 0;
  for (float g : geo)
    if (std::isfinite(g))
      maxGeo = std::max(maxGeo, g);
  const auto bands = static_cast<std::size_t>(maxGeo / width) + 1;
  std::vector<Vec3> sum(bands, Vec3::Zero());
  std::vector<float> geoSum(bands, 0.0f);
  std::vector<int> count(bands, 0);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (!std::isfinite(geo[i]))
      continue;
    const auto b = std::min(bands - 1, static_cast<std::size_t>(geo[i] / width));
    sum[b] += pts[i];
    geoSum[b] += geo[i];
    ++count[b];
  }
  std::vector<Band> line;
  for (std::size_t b = 0; b < bands; ++b)
    if (count[b] >= 2)
      line.push_back(
          {geoSum[b] / static_cast<float>(count[b]), sum[b] / static_cast<float>(count[b])});
  return line;
}

/// The lines of sight from the sensor, for asking whether something lies in front of a point:
/// the points sorted into cells of their image-plane direction (x/z, y/z in the sensor's frame),
/// so that a sight line only checks the cells its 4 mm neighbourhood can reach; points nearer
/// than 15 cm to the sensor, or beside or behind it, are checked one by one.
class SightLines {
 public:
  SightLines(const std::vector<Vec3>& all, const std::vector<uint8_t>& isFruit,
             const SensorPose& sensor)
      : all_(all),
        isFruit_(isFruit),
        origin_(sensor.origin),
        toSensor_(sensor.orientation.conjugate()) {
    // Each point's image-plane direction (NaN for those checked one by one), then its cell by
    // counting: one division per point, the rest products.
    const Eigen::Matrix3f rotate = toSensor_.toRotationMatrix();
    std::vector<Eigen::Vector2f> uv(all.size());
    Eigen::Vector2f lo(1e30f, 1e30f), hi(-1e30f, -1e30f);
    for (std::size_t i = 0; i < all.size(); ++i) {
      const Vec3 d = rotate * (all[i] - origin_);
      if (!(d.z() >= kNear) || !d.allFinite()) {
        near_.push_back(static_cast<uint32_t>(i));
        uv[i].setConstant(std::numeric_limits<float>::quiet_NaN());
        continue;
      }
      uv[i] = d.head<2>() * (1.0f / d.z());
      lo = lo.cwiseMin(uv[i]);
      hi = hi.cwiseMax(uv[i]);
    }
    if (lo.x() > hi.x())
      return;
    lo_ = lo;
    const Eigen::Vector2f extent = hi - lo;
    cell_ = std::max({0.01f, extent.x() / 1024.0f, extent.y() / 1024.0f});  // <= 1025^2 cells
    inverseCell_ = 1.0f / cell_;
    nu_ = static_cast<int>(extent.x() * inverseCell_) + 1;
    nv_ = static_cast<int>(extent.y() * inverseCell_) + 1;
    start_.assign(static_cast<std::size_t>(nu_) * nv_ + 1, 0);
    std::vector<uint32_t> cellOf(all.size());
    for (std::size_t i = 0; i < all.size(); ++i)
      if (!std::isnan(uv[i].x())) {
        cellOf[i] = cellIndex(cellU(uv[i].x()), cellV(uv[i].y()));
        ++start_[cellOf[i] + 1];
      }
    for (std::size_t c = 1; c < start_.size(); ++c)
      start_[c] += start_[c - 1];
    members_.resize(start_.back());
    std::vector<uint32_t> fill(start_.begin(), start_.end() - 1);
    for (std::size_t i = 0; i < all.size(); ++i)
      if (!std::isnan(uv[i].x()))
        members_[fill[cellOf[i]]++] = static_cast<uint32_t>(i);
  }

  /// Does a point lie within 4 mm of the sight line to `probe`, more than 12 mm short of it
  /// (fruit points within 3 cm of it do not count: the probe's own fruit)?
  bool blocked(const Vec3& probe) const {
    const Vec3 ray = probe - origin_;
    const float length = ray.norm();
    if (length < 1e-6f)
      return false;
    const Vec3 dir = ray / length;
    const Vec3 ps = toSensor_ * ray;
    for (uint32_t i : near_)
      if (blocks(i, dir, length))
        return true;
    if (nu_ == 0)
      return false;
    if (!(ps.z() >= kNear)) {  // a sight line beside or behind the sensor: every point
      for (uint32_t i = 0; i < all_.size(); ++i)
        if (blocks(i, dir, length))
          return true;
      return false;
    }
    // A point at depth z >= kNear within r of the line projects within r / (z cos(theta)) of
    // the line's own image-plane point, theta being the line's angle from the optical axis.
    const float cosTheta = ps.z() / length;
    const int reach = static_cast<int>(std::ceil(kRadius / (cosTheta * kNear * cell_)));
    const int cu = cellU(ps.x() / ps.z()), cv = cellV(ps.y() / ps.z());
    for (int u = std::max(0, cu - reach); u <= std::min(nu_ - 1, cu + reach); ++u)
      for (int v = std::max(0, cv - reach); v <= std::min(nv_ - 1, cv + reach); ++v) {
        const uint32_t c = cellIndex(u, v);
        for (uint32_t k = start_[c]; k < start_[c + 1]; ++k)
          if (blocks(members_[k], dir, length))
            return true;
      }
    return false;
  }

 private:
  static constexpr float kNear = 0.15f, kRadius = 0.004f;
  bool blocks(uint32_t i, const Vec3& dir, float length) const {
    const Vec3 d = all_[i] - origin_;
    const float t = d.dot(dir);
    if (t <= 0 || t > length - 0.012f)
      return false;
    return (d - t * dir).squaredNorm() < kRadius * kRadius && !(isFruit_[i] && t > length - 0.03f);
  }
  int cellU(float u) const {
    return std::clamp(static_cast<int>((u - lo_.x()) * inverseCell_), 0, std::max(0, nu_ - 1));
  }
  int cellV(float v) const {
    return std::clamp(static_cast<int>((v - lo_.y()) * inverseCell_), 0, std::max(0, nv_ - 1));
  }
  uint32_t cellIndex(int u, int v) const { return static_cast<uint32_t>(u * nv_ + v); }

  const std::vector<Vec3>& all_;
  const std::vector<uint8_t>& isFruit_;
  Vec3 origin_;
  Eigen::Quaternionf toSensor_;
  std::vector<uint32_t> near_, start_, members_;
  Eigen::Vector2f lo_ = Eigen::Vector2f::Zero();
  float cell_ = 0.01f, inverseCell_ = 100.0f;
  int nu_ = 0, nv_ = 0;
};

/// Is the space just above the fruit's top hidden from the sensor by something in front of it
/// (two of three probes, 8-26 mm above the top, blocked)?
bool aboveTopHidden(const SightLines& sight, const Fruit& f, const Vec3& up) {
  int hidden = 0;
  for (float h : {0.008f, 0.016f, 0.026f})
    hidden += sight.blocked(f.top + h * up);
  return hidden >= 2;
}

}  // namespace

std::vector<PepperPose> estimateCutPoses(const CutPoseInput& input, const CutPoseParams& params,
                                         Progress* progress) {
  std::vector<PepperPose> poses;
  if (!input.positions || input.positions->empty())
    return poses;
  const auto& all = *input.positions;
  const std::size_t n = all.size();
  const Vec3 sensor = input.sensor.origin;
  const Vec3 up = params.up.norm() > 1e-6f ? Vec3(params.up.normalized()) : sensorUp(input.sensor);

  std::vector<uint8_t> isFruit(n, 0);
  std::vector<uint32_t> fruitIdx, detections;
  fruitIdx.reserve(n);
  detections.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (i < input.isPepper.size() && input.isPepper[i]) {
      isFruit[i] = 1;
      fruitIdx.push_back(static_cast<uint32_t>(i));
    } else if (i < input.peduncleScores.size() && std::isfinite(input.peduncleScores[i]) &&
               input.peduncleScores[i] > params.threshold) {
      detections.push_back(static_cast<uint32_t>(i));
    }
  }
  reportProgress(progress, 0.1, "grouping peppers");
  // At once: the fruit points' clusters; the detections on a grid, for what lies within reach
  // of each fruit's top; the sight lines, for whether the space above a fruit is hidden.
  const float reach = static_cast<float>(params.maxStalkLength);
  const float tolerance = static_cast<float>(params.clusterTolerance);
  std::vector<std::vector<uint32_t>> clusters;
  std::optional<PointsNear> nearTops;
  std::optional<SightLines> sight;
#pragma omp parallel sections
  {
#pragma omp section
    clusters = euclideanClusters(all, fruitIdx, tolerance, params.minPepperPoints);
#pragma omp section
    {
      nearTops.emplace(all, detections, reach);
      if (!fruitIdx.empty())
        sight.emplace(all, isFruit, input.sensor);
    }
  }
  std::vector<Fruit> fruits(clusters.size());
#pragma omp parallel for schedule(dynamic, 1)
  for (std::ptrdiff_t c = 0; c < static_cast<std::ptrdiff_t>(clusters.size()); ++c)
    fruits[static_cast<std::size_t>(c)] =
        fitFruit(all, std::move(clusters[static_cast<std::size_t>(c)]), sensor, up);
  // One fruit seen in pieces (a leaf or a stalk across it): clusters whose fitted bodies nearly
  // coincide are one pepper.
  const double mergeFactor = params.fruitMerge;
  for (bool merged = mergeFactor > 0; merged;) {
    merged = false;
    for (std::size_t a = 0; a < fruits.size() && !merged; ++a)
      for (std::size_t b = a + 1; b < fruits.size() && !merged; ++b)
        if ((fruits[a].centre - fruits[b].centre).norm() <
            mergeFactor * (fruits[a].radius + fruits[b].radius)) {
          std::vector<uint32_t> points = fruits[a].points;
          points.insert(points.end(), fruits[b].points.begin(), fruits[b].points.end());
          std::sort(points.begin(), points.end());
          fruits[a] = fitFruit(all, std::move(points), sensor, up);
          fruits.erase(fruits.begin() + static_cast<std::ptrdiff_t>(b));
          merged = true;
        }
  }
  if (isCancelled(progress))
    return poses;
  std::sort(fruits.begin(), fruits.end(),
            [&](const Fruit& a, const Fruit& b) { return a.centre.dot(up) > b.centre.dot(up); });

  // For each fruit, the others whose top could be nearer to one of its detections (within two
  // stalk lengths of its own top).
  std::vector<std::vector<std::size_t>> rivals(fruits.size());
  for (std::size_t k = 0; k < fruits.size(); ++k)
    for (std::size_t j = 0; j < fruits.size(); ++j)
      if (j != k && (fruits[j].top - fruits[k].top).norm() < 2 * reach)
        rivals[k].push_back(j);
  reportProgress(progress, 0.3, "fitting peduncles");

  // Each fruit on its own (in parallel), its pose in its place.
  std::vector<PepperPose> fitted(fruits.size());
  std::atomic<bool> stop{false};
#pragma omp parallel for schedule(dynamic, 1)
  for (std::ptrdiff_t kk = 0; kk < static_cast<std::ptrdiff_t>(fruits.size()); ++kk) {
    if (stop)
      continue;
    const auto k = static_cast<std::size_t>(kk);
    const Fruit& f = fruits[k];
    PepperPose& pose = fitted[k];
    pose.id = static_cast<int>(k) + 1;
    pose.fruitCentre = f.centre;
    pose.fruitTop = f.top;
    pose.fruitRadius = f.radius;
    pose.fruitPoints = f.points;
    // Detections above this fruit's centre, within reach of its top, that no other fruit's top
    // is clearly (5 mm) nearer to.
    std::vector<uint32_t> candidates;
    for (uint32_t d : nearTops->within(f.top)) {
      const Vec3& p = all[detections[d]];
      if ((p - f.centre).dot(up) <= 0.3f * f.radius)
        continue;
      const float own = (p - f.top).norm() - 0.005f;
      bool nearer = false;
      for (std::size_t j : rivals[k])
        if ((p - fruits[j].top).squaredNorm() < own * own && own > 0) {
          nearer = true;
          break;
        }
      if (!nearer)
        candidates.push_back(detections[d]);
    }
    // Connected groups of candidates at the cluster tolerance (in the order of their first
    // point), each with its distance from the fruit's top.
    const auto groups =
        euclideanClusters(all, candidates, tolerance, 1, ClusterOrder::ByFirstPoint);
    std::vector<float> groupGap;
    for (const auto& g : groups) {
      float gap = 1e9f;
      for (uint32_t i : g)
        gap = std::min(gap, (all[i] - f.top).norm());
      groupGap.push_back(gap);
    }
    // Groups that begin near the fruit's top.
    const float startGap = 0.7f * f.radius + 0.015f;
    std::vector<std::size_t> starting;
    for (std::size_t g = 0; g < groups.size(); ++g)
      if (groupGap[g] < startGap)
        starting.push_back(g);
    // The stalk starts at the fruit's top: of the groups that begin near it with enough
    // support (a share of the largest's), the one that begins nearest; a bigger group farther
    // up is the stalk's far end or the stem seen past a gap in the detections.
    std::sort(starting.begin(), starting.end(),
              [&](std::size_t a, std::size_t b) { return groups[a].size() > groups[b].size(); });
    if (!starting.empty()) {
      const auto need = std::max(
          params.minSupport,
          static_cast<std::size_t>(
              std::ceil(params.nearestShare * static_cast<double>(groups[starting[0]].size()))));
      std::stable_sort(starting.begin(), starting.end(), [&](std::size_t a, std::size_t b) {
        const bool sa = groups[a].size() >= need, sb = groups[b].size() >= need;
        if (sa != sb)
          return sa;
        return sa && groupGap[a] < groupGap[b];
      });
    }
    const std::size_t support = starting.empty() ? 0 : groups[starting[0]].size();
    pose.support = support;
    // No cut: occluded when the space above the fruit's top is hidden from the sensor, else
    // for `reason`.
    const auto noCut = [&](std::string reason) {
      const bool hidden = aboveTopHidden(*sight, f, up);
      pose.status = hidden ? CutStatus::Occluded : CutStatus::NoPeduncle;
      pose.reason =
          hidden ? "the space above the fruit is hidden from the sensor" : std::move(reason);
    };
    if (support < params.minSupport) {
      noCut(support == 0
                ? "no peduncle detections above the fruit"
                : "only " + std::to_string(support) + " peduncle detections above the fruit");
      continue;
    }
    std::vector<Vec3> stalk;
    for (uint32_t i : groups[starting[0]])
      stalk.push_back(all[i]);
    pose.peduncleIndices = groups[starting[0]];
    // A second group as big that starts as near the fruit's top: which one is the stalk is
    // not clear. One that starts clearly farther away is a neighbour's stalk or the stem.
    if (starting.size() > 1 && groups[starting[1]].size() >= params.minSupport &&
        groups[starting[1]].size() * 2 >= support &&
        groupGap[starting[1]] < groupGap[starting[0]] + static_cast<float>(params.ambiguityGap)) {
      pose.status = CutStatus::Ambiguous;
      pose.reason = "two stalk-like groups of detections above the fruit (" +
                    std::to_string(support) + " and " + std::to_string(groups[starting[1]].size()) +
                    " points)";
      continue;
    }

    // The centreline from the fruit's end: geodesic distance from the detections nearest the
    // fruit's top through the stalk's own points (so bends and the calyx do not mislead it),
    // then the centroid of each 3 mm band of that distance.
    const auto geo =
        geodesicFrom(neighbourGraph(all, groups[starting[0]], tolerance), stalk, f.top);
    if (params.sideStart > 0) {
      // Where the group starts: its points at the start of the geodesic (within 3 mm).
      Vec3 start = Vec3::Zero();
      int count = 0;
      for (std::size_t i = 0; i < stalk.size(); ++i)
        if (geo[i] < 0.003f) {
          start += stalk[i];
          ++count;
        }
      const Vec3 offset = start / static_cast<float>(std::max(1, count)) - f.top;
      const float side = (offset - offset.dot(up) * up).norm();
      if (side > static_cast<float>(params.sideStart) * f.radius) {
        pose.peduncleIndices.clear();
        noCut("the nearest detections start " + std::to_string(std::lround(side * 1000)) +
              " mm to the side of the fruit's top: the stem or a neighbour's stalk");
        continue;
      }
    }
    const std::vector<Band> bands = bandCentroids(stalk, geo, 0.002f);
    std::vector<Vec3> line;
    for (const auto& band : bands)
      line.push_back(band.centre);
    Vec3 dir = line.size() >= 2 ? Vec3((line.back() - line.front()).normalized()) : up;
    pose.centreline = line;
    // The cut: the centreline's bands within the axis window (geodesically) of the cut
    // distance: a line through their centroids (the points themselves spread as wide across a
    // thick stalk as along it) gives the axis, oriented away from the fruit, and the cut point
    // at the cut distance along it; where the visible stalk ends sooner, the line is
    // extrapolated.
    float maxGeo = 0;
    for (float g : geo)
      if (std::isfinite(g))
        maxGeo = std::max(maxGeo, g);
    const double traced = maxGeo;
    const float gc = static_cast<float>(params.cutDistance);
    const float w = static_cast<float>(params.axisWindow);
    const float lo = std::max(0.0f, std::min(gc, maxGeo) - w), hi = std::min(gc, maxGeo) + w;
    std::vector<Vec3> window;
    std::vector<float> windowGeo;
    for (const auto& band : bands)
      if (band.geo >= lo && band.geo <= hi) {
        window.push_back(band.centre);
        windowGeo.push_back(band.geo);
      }
    std::vector<Vec3> near;
    for (std::size_t i = 0; i < stalk.size(); ++i)
      if (geo[i] >= lo && geo[i] <= hi)
        near.push_back(stalk[i]);
    if (window.size() < 3) {  // too short for a line of bands: the points themselves
      window.clear();
      windowGeo.clear();
      for (std::size_t i = 0; i < stalk.size(); ++i)
        if (geo[i] >= lo && geo[i] <= hi) {
          window.push_back(stalk[i]);
          windowGeo.push_back(geo[i]);
        }
    }
    Vec3 axis = dir, cut = line.empty() ? f.top : line.back();
    float linearity = 0;
    if (window.size() >= 2) {
      auto [a, lin] = principalAxis(window);
      Vec3 centroid = Vec3::Zero();
      float gMean = 0;
      for (std::size_t i = 0; i < window.size(); ++i) {
        centroid += window[i];
        gMean += windowGeo[i];
      }
      centroid /= static_cast<float>(window.size());
      gMean /= static_cast<float>(window.size());
      float orient = 0;
      for (std::size_t i = 0; i < window.size(); ++i)
        orient += (window[i] - centroid).dot(a) * (windowGeo[i] - gMean);
      axis = orient < 0 ? Vec3(-a) : a;
      linearity = lin;
      cut = centroid + (gc - gMean) * axis;
    }
    if (params.surfaceBias > 0 && near.size() >= 4) {
      // The points lie on the stalk's side facing the sensor: move the cut inwards by the
      // centroid's offset of a half circle seen from the front (2r/pi, scaled), with the radius
      // from the spread across the view (a half circle's sideways std is r / sqrt 2).
      Vec3 depth = cut - sensor;
      depth -= depth.dot(axis) * axis;
      if (depth.norm() > 1e-6f) {
        depth.normalize();
        const Vec3 side = axis.cross(depth).normalized();
        double m = 0, m2 = 0;
        for (const auto& p : near) {
          const double x = (p - cut).dot(side);
          m += x;
          m2 += x * x;
        }
        m /= static_cast<double>(near.size());
        const double var = std::max(0.0, m2 / static_cast<double>(near.size()) - m * m);
        const float r = std::clamp(static_cast<float>(std::sqrt(2.0 * var)), 0.0015f, 0.012f);
        cut += static_cast<float>(params.surfaceBias) * r * depth;
      }
    }
    double sq = 0;
    for (const auto& p : near) {
      const Vec3 d = p - cut;
      sq += (d - d.dot(axis) * axis).squaredNorm();
    }
    pose.residual = near.empty() ? 0.0f : static_cast<float>(std::sqrt(sq / near.size()));
    pose.cutPoint = cut;
    pose.axis = axis;
    Vec3 v = cut - sensor;
    v -= v.dot(axis) * axis;
    pose.approach = v.norm() > 1e-6f ? Vec3(v.normalized()) : Vec3(axis.unitOrthogonal());
    const float supportTerm = std::min(1.0f, static_cast<float>(support) / 30.0f);
    const float fitTerm = std::exp(-std::max(0.0f, pose.residual - 0.004f) / 0.004f);
    const float lengthTerm = std::min(1.0f, static_cast<float>(traced / params.cutDistance));
    pose.confidence =
        supportTerm * fitTerm * (0.5f + 0.5f * linearity) * (0.5f + 0.5f * lengthTerm);
    pose.status = CutStatus::Ok;
    pose.reason = "cut " +
                  std::to_string(static_cast<int>(std::lround(params.cutDistance * 1000))) +
                  " mm along a stalk traced for " +
                  std::to_string(static_cast<int>(std::lround(traced * 1000))) + " mm";
    if (isCancelled(progress))
      stop = true;
  }
  if (stop)
    return poses;
  poses = std::move(fitted);
  reportProgress(progress, 1.0, "poses");
  return poses;
}

}  // namespace peduncle::core
