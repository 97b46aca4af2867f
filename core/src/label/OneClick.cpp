#include "peduncle/core/label/OneClick.h"

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/ransac.h>
#include <pcl/sample_consensus/sac_model_parallel_line.h>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>

#include "features/FeatureBlocks.h"
#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/features/ContextFeatures.h"

namespace peduncle::core {

namespace {

float colourDistance(const Rgb& a, const Rgb& b) {
  const float dr = float(a[0]) - float(b[0]), dg = float(a[1]) - float(b[1]),
              db = float(a[2]) - float(b[2]);
  return std::sqrt(dr * dr + dg * dg + db * db);
}

float hueDistance(float a, float b) {
  const float d = std::fabs(a - b);
  return std::min(d, 360.0f - d);
}

/// The clicked colour: the mean hue of the click's neighbours within 1 cm whose hue is near its
/// own (one odd point does not set it), or RGB when the click is grey.
class ColourTest {
 public:
  ColourTest(const LabeledCloud& cloud, const pcl::KdTreeFLANN<pcl::PointXYZ>& tree, uint32_t seed,
             const ClickColour& params)
      : m_rgb(cloud.colours()),
        m_params(params),
        m_clicked(cloud.colours()[seed]),
        m_hsv(detail::pointHsv(cloud)) {
    const Eigen::Vector3f& own = m_hsv[seed];
    m_grey = own[1] < params.minSaturation;
    if (m_grey)
      return;
    pcl::Indices near;
    std::vector<float> dist2;
    tree.radiusSearch(pcl::index_t(seed), 0.01, near, dist2);
    double x = 0, y = 0;
    for (auto j : near) {
      const Eigen::Vector3f& c = m_hsv[std::size_t(j)];
      if (c[1] >= params.minSaturation && hueDistance(c[0], own[0]) <= 1.5f * params.hueTolerance) {
        x += std::cos(double(c[0]) * detail::kPi / 180.0);
        y += std::sin(double(c[0]) * detail::kPi / 180.0);
      }
    }
    m_hue = x == 0 && y == 0 ? own[0] : float(std::atan2(y, x) * 180.0 / detail::kPi);
    if (m_hue < 0)
      m_hue += 360.0f;
  }
  bool operator()(uint32_t k) const {
    if (m_grey)
      return colourDistance(m_rgb[k], m_clicked) <= m_params.rgbDistance;
    return m_hsv[k][1] >= m_params.minSaturation &&
           hueDistance(m_hsv[k][0], m_hue) <= m_params.hueTolerance;
  }

 private:
  const std::vector<Rgb>& m_rgb;
  ClickColour m_params;
  Rgb m_clicked;
  std::vector<Eigen::Vector3f> m_hsv;
  bool m_grey = false;
  float m_hue = 0;
};

/// Breadth-first from `seed` through neighbours within `radius` that `accept` takes.
template <typename Accept>
std::vector<uint32_t> connected(const pcl::KdTreeFLANN<pcl::PointXYZ>& tree, std::size_t size,
                                uint32_t seed, float radius, Accept&& accept) {
  std::vector<char> seen(size, 0);
  std::vector<uint32_t> out{seed}, queue{seed};
  seen[seed] = 1;
  pcl::Indices near;
  std::vector<float> dist2;
  while (!queue.empty()) {
    const uint32_t i = queue.back();
    queue.pop_back();
    tree.radiusSearch(pcl::index_t(i), radius, near, dist2);
    for (auto j : near) {
      const auto k = static_cast<uint32_t>(j);
      if (seen[k] || !accept(k))
        continue;
      seen[k] = 1;
      out.push_back(k);
      queue.push_back(k);
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

/// What a one-click tool may take: any point but those labelled `barrier`, the class the
/// other tool labels (the fruit stops the stalk, the stalk the fruit), unless the click itself
/// is on such a point: the user says that label is wrong. Other plant may be relabelled:
/// accepted proposals put it on fruit and stalk points.
bool free(const LabeledCloud& cloud, uint32_t seed, uint32_t k, uint32_t barrier) {
  return cloud.labels()[k] != barrier || cloud.labels()[seed] == barrier;
}

}  // namespace

FruitPick pickFruit(const LabeledCloud& cloud, uint32_t seed, const FruitPickParams& params) {
  FruitPick pick;
  if (seed >= cloud.size())
    return pick;
  const auto& pos = cloud.positions();
  auto xyz = detail::toPcl(cloud);
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(xyz);
  const ColourTest colour(cloud, tree, seed, params.colour);
  auto fruitColour = [&](uint32_t k) { return colour(k) && free(cloud, seed, k, kPeduncle); };
  // The surface near the click that has the clicked colour: what the sphere is fitted to.
  LabeledCloud near;
  for (uint32_t i = 0; i < cloud.size(); ++i)
    if ((pos[i] - pos[seed]).norm() <= params.searchRadius && fruitColour(i))
      near.addPoint(pos[i], cloud.colours()[i]);
  if (!fitFruitSphere(near, pick.centre, pick.radius))
    return pick;
  pick.found = true;
  const float reach = params.reach * pick.radius, top = params.topCut * pick.radius;
  pick.points = connected(tree, cloud.size(), seed, params.linkRadius, [&](uint32_t k) {
    const Eigen::Vector3f d = pos[k] - pick.centre;
    return d.norm() <= reach && d.dot(params.up) <= top && fruitColour(k);
  });
  return pick;
}

namespace {

/// stemSurface's marks: on the fitted surface (within the fit's noise), or near it (8 mm).
constexpr char kOnStem = 1, kNearStem = 2;
constexpr float kNearDistance = 0.008f;

/// A cylinder fitted to `points` by least squares: the axis along their principal direction,
/// its position and the radius by a circle fit (Kasa's) in the plane across it.
struct Cylinder {
  Eigen::Vector3f onAxis, axis;
  float radius = 0;
  /// Signed distance from the surface, and the position along the axis.
  float offset(const Eigen::Vector3f& p) const {
    const Eigen::Vector3f d = p - onAxis;
    return (d - d.dot(axis) * axis).norm() - radius;
  }
  float along(const Eigen::Vector3f& p) const { return (p - onAxis).dot(axis); }
};

bool fitCylinder(const std::vector<Eigen::Vector3f>& points, Cylinder& c) {
  if (points.size() < 10)
    return false;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : points)
    mean += p.cast<double>();
  mean /= double(points.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : points)
    cov += (p.cast<double>() - mean) * (p.cast<double>() - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  const Eigen::Vector3d axis = eig.eigenvectors().col(2), u = eig.eigenvectors().col(0),
                        v = eig.eigenvectors().col(1);
  // x^2 + y^2 = 2 a x + 2 b y + k in the plane across the axis; r^2 = k + a^2 + b^2.
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  for (const auto& p : points) {
    const Eigen::Vector3d d = p.cast<double>() - mean;
    const Eigen::Vector3d row(2 * d.dot(u), 2 * d.dot(v), 1);
    const double q = d.dot(u) * d.dot(u) + d.dot(v) * d.dot(v);
    A += row * row.transpose();
    rhs += row * q;
  }
  const Eigen::Vector3d sol = A.ldlt().solve(rhs);
  const double r2 = sol[2] + sol[0] * sol[0] + sol[1] * sol[1];
  if (!sol.allFinite() || !(r2 > 0))
    return false;
  c.onAxis = (mean + sol[0] * u + sol[1] * v).cast<float>();
  c.axis = axis.cast<float>();
  c.radius = float(std::sqrt(r2));
  return true;
}

/// The median distance of `points` from the cylinder's surface.
float medianDistance(const std::vector<Eigen::Vector3f>& points, const Cylinder& c) {
  std::vector<float> d;
  d.reserve(points.size());
  for (const auto& p : points)
    d.push_back(std::fabs(c.offset(p)));
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return d[d.size() / 2];
}

/// Which of `grown` lie on the surface of a main stem (StalkPickParams): a mask over the cloud,
/// empty when the grown points hold no such cylinder. The stem is found as the near-vertical
/// line with the most grown points within a stem's radius of it (RANSAC), long enough; its
/// cylinder is then fitted to those points by least squares, the farthest trimmed twice (the
/// depth noise of fused stems is too large for a fit from normals).
std::vector<char> stemSurface(const LabeledCloud& cloud, const std::vector<uint32_t>& grown,
                              const StalkPickParams& params) {
  if (!(params.stemLength > 0) || grown.size() < 40)
    return {};
  const auto& pos = cloud.positions();
  pcl::PointCloud<pcl::PointXYZ>::Ptr points(new pcl::PointCloud<pcl::PointXYZ>);
  points->reserve(grown.size());
  for (uint32_t i : grown)
    points->push_back(pcl::PointXYZ(pos[i].x(), pos[i].y(), pos[i].z()));
  // Deterministic: PCL seeds the model's sampler with a fixed value unless asked not to.
  auto model = pcl::make_shared<pcl::SampleConsensusModelParallelLine<pcl::PointXYZ>>(points);
  model->setAxis(params.up);
  model->setEpsAngle(params.stemTilt);
  pcl::RandomSampleConsensus<pcl::PointXYZ> ransac(model, params.stemRadius[1]);
  ransac.setMaxIterations(1000);
  if (!ransac.computeModel())
    return {};
  pcl::Indices inliers;
  ransac.getInliers(inliers);
  std::vector<Eigen::Vector3f> band;
  for (auto k : inliers)
    band.push_back(pos[grown[std::size_t(k)]]);
  Cylinder stem;
  for (int round = 0; round < 3; ++round) {
    if (!fitCylinder(band, stem))
      return {};
    if (round == 2)
      break;
    const float keep = std::max(0.002f, 2.5f * medianDistance(band, stem));
    std::vector<Eigen::Vector3f> kept;
    for (const auto& p : band)
      if (std::fabs(stem.offset(p)) <= keep)
        kept.push_back(p);
    band.swap(kept);
  }
  float lo = 1e9f, hi = -1e9f;
  for (const auto& p : band) {
    lo = std::min(lo, stem.along(p));
    hi = std::max(hi, stem.along(p));
  }
  const float tolerance = std::clamp(2.5f * medianDistance(band, stem), 0.0025f, 0.005f);
  const float tilt = std::acos(std::min(1.0f, std::fabs(stem.axis.dot(params.up.normalized()))));
  if (band.size() < 30 || hi - lo < params.stemLength || tilt > params.stemTilt ||
      stem.radius < params.stemRadius[0] || stem.radius > params.stemRadius[1])
    return {};  // no stem here: nothing longer than a stalk can be, or not shaped like one
  std::vector<char> surface(cloud.size(), 0);
  for (uint32_t i : grown) {
    const float t = stem.along(pos[i]), d = stem.offset(pos[i]);
    if (t >= lo - 0.01f && t <= hi + 0.01f && d >= -stem.radius)
      surface[i] = d <= tolerance ? kOnStem : d <= kNearDistance ? kNearStem : 0;
  }
  return surface;
}

}  // namespace

std::vector<uint32_t> pickStalk(const LabeledCloud& cloud, uint32_t seed,
                                const StalkPickParams& params) {
  if (seed >= cloud.size())
    return {};
  const auto& pos = cloud.positions();
  auto xyz = detail::toPcl(cloud);
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(xyz);
  // What the stalk may take: near the click, not the fruit, of the clicked colour.
  auto reachable = [&](const ColourTest& colour) {
    return [&](uint32_t k) {
      return (pos[k] - pos[seed]).norm() <= params.maxLength && free(cloud, seed, k, kPepper) &&
             colour(k);
    };
  };
  const ColourTest colour(cloud, tree, seed, params.colour);
  const auto stalkLike = reachable(colour);
  auto grown = connected(tree, cloud.size(), seed, params.neighbourRadius, stalkLike);
  // The stem is looked for among the points of twice the hue tolerance: the stalk's hue may
  // take only the stem's part next to it, too short to tell it from a stalk.
  ClickColour wider = params.colour;
  wider.hueTolerance *= 2;
  wider.rgbDistance *= 1.5f;
  const ColourTest widerColour(cloud, tree, seed, wider);
  const auto around =
      connected(tree, cloud.size(), seed, params.neighbourRadius, reachable(widerColour));
  const auto stem = stemSurface(cloud, around, params);
  if (stem.empty())
    return grown;
  // The stem's surface is a barrier. A click on it, where the stalk meets the stem, frees the
  // surface within 6 mm of the click; beyond that the points near the surface (8 mm), which the
  // stem's noise puts off it, are a barrier too, so the stalk does not leave through them.
  const bool onStem = stem[seed] != 0;
  auto barrier = [&](uint32_t k) {
    return onStem ? stem[k] != 0 && (pos[k] - pos[seed]).norm() > 0.006f : stem[k] == kOnStem;
  };
  auto stalk = connected(tree, cloud.size(), seed, params.neighbourRadius,
                         [&](uint32_t k) { return !barrier(k) && stalkLike(k); });
  // Where the stalk meets the stem, its end lies on the stem's surface: the barrier's points
  // next to the stalk (one step, not grown further) are taken with it.
  std::vector<char> taken(cloud.size(), 0);
  for (uint32_t i : stalk)
    taken[i] = 1;
  pcl::Indices near;
  std::vector<float> dist2;
  const std::size_t grownBefore = stalk.size();
  for (std::size_t s = 0; s < grownBefore; ++s) {
    tree.radiusSearch(pcl::index_t(stalk[s]), params.junctionStep, near, dist2);
    for (auto j : near) {
      const auto k = static_cast<uint32_t>(j);
      if (!taken[k] && barrier(k) && stalkLike(k)) {
        taken[k] = 1;
        stalk.push_back(k);
      }
    }
  }
  std::sort(stalk.begin(), stalk.end());
  return stalk;
}

namespace {

/// The points proposed one class, in a kd-tree, and the step that links a cluster of them.
class ClassClusters {
 public:
  ClassClusters(const std::vector<Eigen::Vector3f>& positions,
                const std::vector<uint32_t>& proposal, uint32_t cls, float tolerance)
      : m_cloud(new pcl::PointCloud<pcl::PointXYZ>) {
    const std::size_t n = std::min(positions.size(), proposal.size());
    for (std::size_t i = 0; i < n; ++i)
      if (proposal[i] == cls && positions[i].allFinite())
        m_same.push_back(static_cast<uint32_t>(i));
    m_cloud->reserve(m_same.size());
    for (uint32_t i : m_same)
      m_cloud->push_back(pcl::PointXYZ(positions[i].x(), positions[i].y(), positions[i].z()));
    m_taken.assign(m_same.size(), 0);
    if (m_same.empty())
      return;
    m_tree.setInputCloud(m_cloud);
    m_tolerance = tolerance > 0 ? tolerance : medianStep();
  }

  /// The cluster of proposal index `seed` (empty if it is not of the class or already taken).
  std::vector<uint32_t> clusterOf(uint32_t seed) {
    const auto it = std::lower_bound(m_same.begin(), m_same.end(), seed);
    if (it == m_same.end() || *it != seed)
      return {};
    return grow(static_cast<std::size_t>(it - m_same.begin()));
  }
  /// Every cluster of the class, each sorted.
  std::vector<std::vector<uint32_t>> all() {
    std::vector<std::vector<uint32_t>> out;
    for (std::size_t k = 0; k < m_same.size(); ++k)
      if (!m_taken[k])
        out.push_back(grow(k));
    return out;
  }

 private:
  /// Three times the median distance to the nearest other point of the class (on up to 2,000
  /// of them; coincident points, as fused views make, do not count): a gap of several spacings
  /// separates two clusters, the sampling does not. 0 when no point has a distinct neighbour.
  float medianStep() {
    std::vector<float> nearest;
    const std::size_t step = std::max<std::size_t>(1, m_same.size() / 2000);
    for (std::size_t s = 0; s < m_same.size(); s += step) {
      const int k = m_tree.nearestKSearch((*m_cloud)[s], 8, m_found, m_d2);
      for (int j = 1; j < k; ++j)
        if (m_d2[static_cast<std::size_t>(j)] > 1e-12f) {
          nearest.push_back(std::sqrt(m_d2[static_cast<std::size_t>(j)]));
          break;
        }
    }
    if (nearest.empty())
      return 0;
    std::nth_element(nearest.begin(), nearest.begin() + nearest.size() / 2, nearest.end());
    return std::max(1e-4f, 3.0f * nearest[nearest.size() / 2]);
  }
  /// Grows the cluster of m_same[start]: one radius search per point.
  std::vector<uint32_t> grow(std::size_t start) {
    std::vector<std::size_t> stack{start};
    m_taken[start] = 1;
    std::vector<uint32_t> out;
    while (!stack.empty()) {
      const std::size_t at = stack.back();
      stack.pop_back();
      out.push_back(m_same[at]);
      if (!(m_tolerance > 0))
        continue;
      m_tree.radiusSearch((*m_cloud)[at], m_tolerance, m_found, m_d2);
      for (int k : m_found)
        if (!m_taken[static_cast<std::size_t>(k)]) {
          m_taken[static_cast<std::size_t>(k)] = 1;
          stack.push_back(static_cast<std::size_t>(k));
        }
    }
    std::sort(out.begin(), out.end());
    return out;
  }

  std::vector<uint32_t> m_same;  ///< the class's points; the kd-tree's index k is m_same[k]
  pcl::PointCloud<pcl::PointXYZ>::Ptr m_cloud;
  pcl::KdTreeFLANN<pcl::PointXYZ> m_tree;
  std::vector<uint8_t> m_taken;
  float m_tolerance = 0;
  std::vector<int> m_found;
  std::vector<float> m_d2;
};

}  // namespace

std::vector<uint32_t> proposalCluster(const std::vector<Eigen::Vector3f>& positions,
                                      const std::vector<uint32_t>& proposal, uint32_t seed,
                                      float tolerance) {
  if (seed >= positions.size() || seed >= proposal.size() || proposal[seed] == 0 ||
      !positions[seed].allFinite())
    return {};
  return ClassClusters(positions, proposal, proposal[seed], tolerance).clusterOf(seed);
}

namespace {

/// The points of `cloud` within `radius` of `centre`, in the cloud's order, with `labels`. A
/// one-click tool whose reach lies inside takes the same points on it as on the whole cloud (its
/// growth and fits only see points within its reach, in the same order), at a fraction of the
/// cost on a large cloud.
struct Crop {
  LabeledCloud cloud;
  std::vector<uint32_t> index;  ///< crop point k is cloud point index[k]

  Crop(const LabeledCloud& whole, const std::vector<uint32_t>& labels,
       const Eigen::Vector3f& centre, float radius) {
    const auto& pos = whole.positions();
    for (std::size_t i = 0; i < whole.size(); ++i)
      if ((pos[i] - centre).squaredNorm() <= radius * radius) {
        cloud.addPoint(pos[i], whole.colours()[i], labels[i]);
        index.push_back(uint32_t(i));
      }
  }
  uint32_t local(uint32_t i) const {
    return uint32_t(std::lower_bound(index.begin(), index.end(), i) - index.begin());
  }
  std::vector<uint32_t> global(const std::vector<uint32_t>& points) const {
    std::vector<uint32_t> out;
    out.reserve(points.size());
    for (uint32_t k : points)
      out.push_back(index[k]);
    return out;
  }
};

/// The reach of a fruit click: the search radius, and the fitted centre's reach, which is
/// within the largest fitted radius (6 cm) of the searched points. A crop of this radius around
/// the click holds everything the click can take.
float fruitReachOf(const FruitPickParams& p) {
  return p.searchRadius + 0.06f * (1 + std::max(p.reach, p.topCut)) + p.linkRadius;
}

/// The stalk click above a fruit: the one-click stalk tool (default parameters) at the point
/// nearest `top` of those `eligible` accepts, nearer than `within`, on a crop of the stalk's
/// reach (its length and one step) with `labels`; the points it takes as indices of `cloud`.
/// Empty when no point is that near.
template <typename Eligible>
std::vector<uint32_t> stalkAtTop(const LabeledCloud& cloud, const std::vector<uint32_t>& labels,
                                 const Eigen::Vector3f& top, float within,
                                 const Eligible& eligible) {
  const auto& pos = cloud.positions();
  int64_t click = -1;
  float nearest = within;
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (eligible(i) && (pos[i] - top).norm() < nearest) {
      nearest = (pos[i] - top).norm();
      click = int64_t(i);
    }
  if (click < 0)
    return {};
  const StalkPickParams params;
  const Crop around(cloud, labels, pos[std::size_t(click)],
                    params.maxLength + params.neighbourRadius);
  return around.global(pickStalk(around.cloud, around.local(uint32_t(click)), params));
}

}  // namespace

int refineProposal(const LabeledCloud& cloud, std::vector<uint32_t>& proposal,
                   std::size_t minFruitPoints) {
  if (proposal.size() != cloud.size())
    return 0;  // not a proposal for this cloud
  const std::size_t n = cloud.size();
  const auto& pos = cloud.positions();
  const auto& labels = cloud.labels();
  std::vector<uint32_t> picked(n, 0);                     // what the clicks take
  std::vector<std::pair<Eigen::Vector3f, float>> bodies;  // the taken fruits' centres and reach
  // A click the model disagrees with (a neighbouring fruit of another colour, partly proposed)
  // is not taken: most of what it labels must have been proposed so.
  auto agrees = [&](const std::vector<uint32_t>& pick, uint32_t cls) {
    const auto same = std::count_if(pick.begin(), pick.end(), [&](uint32_t i) {
      return i < n && (proposal[i] == cls || labels[i] == cls);
    });
    return !pick.empty() && 2 * std::size_t(same) >= pick.size();
  };
  // Each click runs on a crop that holds its reach: the fruit's (fruitReachOf), the stalk's
  // (stalkAtTop).
  const FruitPickParams fruitParams;
  const float fruitReach = fruitReachOf(fruitParams);
  int refined = 0;
  for (const auto& cluster : ClassClusters(pos, proposal, kPepper, 0).all()) {
    if (cluster.size() < minFruitPoints)
      continue;
    // The click: the cluster's point nearest its centre.
    Eigen::Vector3f centre = Eigen::Vector3f::Zero();
    for (uint32_t i : cluster)
      centre += pos[i];
    centre /= float(cluster.size());
    const uint32_t click = *std::min_element(cluster.begin(), cluster.end(), [&](auto a, auto b) {
      return (pos[a] - centre).squaredNorm() < (pos[b] - centre).squaredNorm();
    });
    const Crop aroundFruit(cloud, labels, pos[click], fruitReach);
    FruitPick fruit = pickFruit(aroundFruit.cloud, aroundFruit.local(click), fruitParams);
    fruit.points = aroundFruit.global(fruit.points);
    if (!fruit.found || !agrees(fruit.points, kPepper))
      continue;
    ++refined;
    bodies.emplace_back(fruit.centre, fruitParams.reach * fruit.radius);
    std::vector<uint32_t> withFruit = labels;
    for (uint32_t i : fruit.points) {
      picked[i] = kPepper;
      if (withFruit[i] == kUnlabelled)
        withFruit[i] = kPepper;
    }
    // The stalk: the proposed peduncle point nearest the fruit's top, within two radii of it.
    const auto stalk =
        stalkAtTop(cloud, withFruit, fruit.centre + fruit.radius * fruitParams.up, 2 * fruit.radius,
                   [&](std::size_t i) { return proposal[i] == kPeduncle && !picked[i]; });
    if (agrees(stalk, kPeduncle))
      for (uint32_t i : stalk)
        if (i < n && !picked[i])
          picked[i] = kPeduncle;
  }
  if (refined == 0)
    return 0;
  // Pepper and peduncle where the clicks put them; what else was proposed either is other plant,
  // but for proposed pepper within a taken fruit's reach: the part of a fruit of two colours
  // that the click's hue left out.
  auto inBody = [&](std::size_t i) {
    return std::any_of(bodies.begin(), bodies.end(),
                       [&](const auto& b) { return (pos[i] - b.first).norm() <= b.second; });
  };
  for (std::size_t i = 0; i < n; ++i) {
    if (labels[i] != kUnlabelled)
      continue;
    if (picked[i])
      proposal[i] = picked[i];
    else if (proposal[i] == kPeduncle || (proposal[i] == kPepper && !inBody(i)))
      proposal[i] = kOtherPlant;
  }
  return refined;
}

namespace {

/// A cell of the centre votes: its grid coordinates relative to the cloud's lower corner and
/// the radius step, packed in one integer (20 bits an axis, further cells are not voted for;
/// the radius step in the 3 bits above them, so at most 8 steps).
constexpr int kCellBits = 20;
constexpr int kMaxRadiusSteps = 8;
/// Larger clouds are not searched: their normals alone would take most of a minute.
constexpr std::size_t kMaxFindPoints = 1000000;
int64_t cellKey(const Eigen::Vector3i& c, int radiusStep) {
  return (int64_t(radiusStep) << (3 * kCellBits)) | (int64_t(c.z()) << (2 * kCellBits)) |
         (int64_t(c.y()) << kCellBits) | int64_t(c.x());
}

}  // namespace

namespace {
/// Least-squares sphere through `points` (algebraic: |p|^2 = 2 c.p + d). False for a
/// degenerate set or a radius outside (0, 1 m); `centre` and `radius` are kept then.
bool refitSphere(const std::vector<Eigen::Vector3f>& pos, const std::vector<uint32_t>& points,
                 Eigen::Vector3f& centre, float& radius) {
  if (points.size() < 10)
    return false;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (uint32_t i : points)
    mean += pos[i].cast<double>();
  mean /= double(points.size());
  Eigen::Matrix4d ata = Eigen::Matrix4d::Zero();
  Eigen::Vector4d atb = Eigen::Vector4d::Zero();
  for (uint32_t i : points) {
    const Eigen::Vector3d p = pos[i].cast<double>() - mean;
    const Eigen::Vector4d row(2 * p.x(), 2 * p.y(), 2 * p.z(), 1);
    ata += row * row.transpose();
    atb += row * p.squaredNorm();
  }
  const Eigen::Vector4d x = ata.ldlt().solve(atb);
  const double r2 = x[3] + x.head<3>().squaredNorm();
  if (!x.allFinite() || !(r2 > 0) || r2 >= 1)
    return false;
  centre = (x.head<3>() + mean).cast<float>();
  radius = float(std::sqrt(r2));
  return true;
}

}  // namespace

std::vector<FruitPick> findFruits(const LabeledCloud& cloud, const FruitFindParams& params) {
  std::vector<FruitPick> fruits;
  const std::size_t n = cloud.size();
  const int steps =
      params.radiusStep > 0
          ? 1 + int(std::floor((params.radius[1] - params.radius[0]) / params.radiusStep + 1e-4f))
          : 0;
  if (n < params.minPoints || n > kMaxFindPoints || !(params.voteCell > 0) ||
      !(params.radius[0] > 0) || steps < 1 || steps > kMaxRadiusSteps)
    return fruits;
  const auto& pos = cloud.positions();
  std::size_t fallbacks = 0;
  const auto hood = detail::pclNeighbourhood(cloud, params.normalRadius, fallbacks, false);
  // Votes: every point (a stride through a large cloud) for the centre a sphere of each radius
  // step through it would have, on both sides of its surface (no sensor needed).
  Eigen::Vector3f lower = Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
  for (const auto& p : pos)
    if (p.allFinite())
      lower = lower.cwiseMin(p);
  lower -= Eigen::Vector3f::Constant(params.radius[1] + params.voteCell);
  const std::size_t stride = std::max<std::size_t>(1, n / 200000);  // a bounded vote count
  std::vector<std::pair<int64_t, uint32_t>> votes;                  // cell, voter
  votes.reserve(n / stride * std::size_t(steps) * 2);
  const float limit = float(1 << kCellBits) - 2;
  for (std::size_t i = 0; i < n; i += stride) {
    const auto& nm = (*hood.normals)[i];
    const Eigen::Vector3f normal(nm.normal_x, nm.normal_y, nm.normal_z);
    if (!pos[i].allFinite() || !normal.allFinite() || fallbacks == n)
      continue;
    for (int r = 0; r < steps; ++r)
      for (float side : {-1.0f, 1.0f}) {
        const Eigen::Vector3f c =
            (pos[i] + side * (params.radius[0] + float(r) * params.radiusStep) * normal - lower) /
            params.voteCell;
        if (!((c.array() >= 1).all() && (c.array() <= limit).all()))  // NaN too
          continue;
        votes.emplace_back(cellKey(c.cast<int>(), r), uint32_t(i));
      }
  }
  std::sort(votes.begin(), votes.end());
  // Each cell's votes, and the sum over it and its 26 neighbours for the cells worth it.
  struct Cell {
    int64_t key;
    int votes;
    uint32_t voter;
  };
  std::vector<Cell> cells;
  for (std::size_t k = 0; k < votes.size();) {
    std::size_t e = k;
    while (e < votes.size() && votes[e].first == votes[k].first)
      ++e;
    cells.push_back({votes[k].first, int(e - k), votes[k + (e - k) / 2].second});
    k = e;
  }
  auto votesAt = [&](int64_t key) {
    const auto it = std::lower_bound(cells.begin(), cells.end(), key,
                                     [](const Cell& c, int64_t v) { return c.key < v; });
    return it != cells.end() && it->key == key ? it->votes : 0;
  };
  const int64_t mask = (int64_t(1) << kCellBits) - 1;
  const int needed = std::max(1, params.minVotes / int(stride));
  struct Peak {
    int votes;
    Eigen::Vector3f centre;
    float radius;
    uint32_t voter;
  };
  std::vector<Peak> peaks;
  for (const Cell& cell : cells) {
    if (27 * cell.votes < needed)
      continue;
    const Eigen::Vector3i c(int(cell.key & mask), int((cell.key >> kCellBits) & mask),
                            int((cell.key >> (2 * kCellBits)) & mask));
    const int r = int(cell.key >> (3 * kCellBits));
    int sum = 0;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          sum += votesAt(cellKey(c + Eigen::Vector3i(dx, dy, dz), r));
    if (sum >= needed)
      peaks.push_back(
          {sum, lower + (c.cast<float>() + Eigen::Vector3f::Constant(0.5f)) * params.voteCell,
           params.radius[0] + float(r) * params.radiusStep, cell.voter});
  }
  std::stable_sort(peaks.begin(), peaks.end(),
                   [](const Peak& a, const Peak& b) { return a.votes > b.votes; });
  // Strongest first: a click at the voter, kept when it is the voted sphere.
  std::vector<uint8_t> taken(n, 0);
  std::vector<Eigen::Vector3f> tried;
  const float reach = fruitReachOf(params.pick);
  constexpr std::size_t kMaxTries = 40;  // bounds the time on a cloud of many sphere-like parts
  for (const Peak& peak : peaks) {
    if (tried.size() >= kMaxTries)
      break;
    if (taken[peak.voter] || std::any_of(tried.begin(), tried.end(), [&](const Eigen::Vector3f& t) {
          return (t - peak.centre).norm() < params.radius[0];
        }))
      continue;
    tried.push_back(peak.centre);
    // A sphere's points all vote for its centre; a plane or a stem at that distance has many
    // more points near the centre than votes for it. Cheap, before the click's fit.
    pcl::Indices near;
    std::vector<float> dist2;
    const pcl::PointXYZ at(peak.centre.x(), peak.centre.y(), peak.centre.z());
    const auto around = std::size_t(
        hood.tree->radiusSearch(at, double(peak.radius + params.voteCell), near, dist2));
    if (float(peak.votes) * float(stride) < params.minVoteDensity * float(around))
      continue;
    const Crop crop(cloud, cloud.labels(), pos[peak.voter], reach);
    FruitPick fruit = pickFruit(crop.cloud, crop.local(peak.voter), params.pick);
    if (!fruit.found || fruit.points.size() < params.minPoints ||
        (fruit.centre - peak.centre).norm() > params.centreShift)
      continue;
    fruit.points = crop.global(fruit.points);
    // The share of its points whose normal points at the centre, of the sphere fitted again to
    // those (the first fit saw any touching leaf of the fruit's colour too).
    auto pointingAtCentre = [&] {
      std::vector<uint32_t> out;
      for (uint32_t i : fruit.points) {
        const auto& nm = (*hood.normals)[i];
        const Eigen::Vector3f along =
            fruit.radius * Eigen::Vector3f(nm.normal_x, nm.normal_y, nm.normal_z);
        if (std::min((pos[i] + along - fruit.centre).norm(),
                     (pos[i] - along - fruit.centre).norm()) <=
            params.normalAgreement * fruit.radius)
          out.push_back(i);
      }
      return out;
    };
    const std::vector<uint32_t> pointing = pointingAtCentre();
    std::size_t consistent = pointing.size();
    if (refitSphere(pos, pointing, fruit.centre, fruit.radius))
      consistent = pointingAtCentre().size();
    const std::size_t before = std::count_if(fruit.points.begin(), fruit.points.end(),
                                             [&](uint32_t i) { return taken[i] != 0; });
    const float size = float(fruit.points.size());
    if (float(consistent) < params.minConsistent * size ||
        float(peak.votes) * float(stride) < params.minVoteShare * size ||
        fruit.radius < 0.9f * params.radius[0] || fruit.radius > 1.1f * params.radius[1] ||
        2 * before >= fruit.points.size())
      continue;
    for (uint32_t i : fruit.points)
      taken[i] = 1;
    fruits.push_back(std::move(fruit));
  }
  return fruits;
}

int proposeByShape(const LabeledCloud& cloud, std::vector<uint32_t>& proposal,
                   const FruitFindParams& params) {
  const std::size_t n = cloud.size();
  proposal.assign(n, 0);
  const auto fruits = findFruits(cloud, params);
  if (fruits.empty())
    return 0;
  const auto& labels = cloud.labels();
  std::vector<uint32_t> withFruits = labels;
  for (const auto& fruit : fruits)
    for (uint32_t i : fruit.points)
      if (withFruits[i] == kUnlabelled)
        withFruits[i] = kPepper;
  std::vector<uint32_t> picked(n, 0);
  for (std::size_t i = 0; i < n; ++i)
    if (withFruits[i] == kPepper && labels[i] == kUnlabelled)
      picked[i] = kPepper;
  // The stalk: a click on the unlabelled point nearest each fruit's top, within half a radius.
  for (const auto& fruit : fruits)
    for (uint32_t i : stalkAtTop(cloud, withFruits, fruit.centre + fruit.radius * params.pick.up,
                                 0.5f * fruit.radius,
                                 [&](std::size_t i) { return withFruits[i] == kUnlabelled; }))
      if (labels[i] == kUnlabelled && !picked[i])
        picked[i] = kPeduncle;
  for (std::size_t i = 0; i < n; ++i)
    if (labels[i] == kUnlabelled)
      proposal[i] = picked[i] ? picked[i] : kOtherPlant;
  return int(fruits.size());
}

}  // namespace peduncle::core
