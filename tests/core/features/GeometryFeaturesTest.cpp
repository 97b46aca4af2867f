// Guards against a wrong normal, FPFH-33, PFH-125 or multi-scale FPFH: a wrong radius, bin or
// block order, neighbour set or normal orientation. Every histogram is compared element-wise
// with PCL's own single-threaded estimators on the same points and normals, on a real capture
// (PCL's test data) and on synthetic shapes; plus the shape-level behaviour and the fallbacks.
#include "peduncle/core/features/GeometryFeatures.h"

#include <gtest/gtest.h>
#include <pcl/features/fpfh.h>
#include <pcl/features/fpfh_omp.h>
#include <pcl/features/normal_3d.h>
#include <pcl/features/pfh.h>
#include <pcl/search/kdtree.h>

#include <cmath>
#include <string>

#include "TestSupport.h"
#include "peduncle/core/features/Features.h"
#include "peduncle/core/features/Preprocess.h"
#include "peduncle/core/io/CloudIO.h"

using namespace peduncle;

namespace {

// Shapes sampled on a 2 mm grid, seen from a sensor at the origin (points at z ~ 0.4 m).
core::LabeledCloud plane(float half = 0.04f) {
  core::LabeledCloud c;
  for (float x = -half; x <= half; x += 0.002f)
    for (float y = -half; y <= half; y += 0.002f)
      c.addPoint({x, y, 0.4f}, {100, 100, 100});
  return c;
}

core::LabeledCloud sphere(float r, int n = 6000) {
  core::LabeledCloud c;
  const float golden = 3.14159265f * (3.0f - std::sqrt(5.0f));
  for (int i = 0; i < n; ++i) {
    const float y = 1.0f - 2.0f * (i + 0.5f) / n;
    const float rad = std::sqrt(1.0f - y * y);
    const float phi = golden * i;
    c.addPoint({r * rad * std::cos(phi), r * y, 0.4f + r * rad * std::sin(phi)}, {1, 2, 3});
  }
  return c;
}

core::LabeledCloud cylinder(float r, float halfLength = 0.04f) {
  core::LabeledCloud c;
  for (float y = -halfLength; y <= halfLength; y += 0.002f)
    for (float a = 0; a < 2 * 3.14159265f; a += 0.002f / r)
      c.addPoint({r * std::cos(a), y, 0.4f + r * std::sin(a)}, {1, 2, 3});
  return c;
}

/// Mean share of each FPFH block in its middle bin (where flat surfaces put everything),
/// over the points away from the shape's border.
double middleBinShare(const core::LabeledCloud& c, const core::FeatureMatrix& f) {
  double sum = 0;
  int n = 0;
  const Eigen::Vector3f centre = c.bounds().center();
  for (Eigen::Index i = 0; i < f.rows(); ++i) {
    if (std::abs(c.positions()[i].y() - centre.y()) > 0.02f)
      continue;
    if (std::abs(c.positions()[i].x() - centre.x()) > 0.02f && c.bounds().sizes().x() > 0.07f &&
        c.bounds().sizes().z() < 0.01f)
      continue;
    sum += (f.values(i, 3 + 5) + f.values(i, 3 + 16) + f.values(i, 3 + 27)) / 300.0;
    ++n;
  }
  return sum / n;
}

TEST(GeometryFeatures, FpfhSeparatesPlaneCylinderAndSphere) {
  core::FeatureConfig cfg;
  const auto p = plane(), cy = cylinder(0.02f), s = sphere(0.02f);
  auto fp = core::computeFeatures(p, cfg), fc = core::computeFeatures(cy, cfg),
       fs = core::computeFeatures(s, cfg);
  ASSERT_TRUE(fp.ok() && fc.ok() && fs.ok());
  const double planeShare = middleBinShare(p, fp.value());
  const double cylinderShare = middleBinShare(cy, fc.value());
  const double sphereShare = middleBinShare(s, fs.value());
  // Flat: everything in the middle bins. Curved in one direction: less. In two: least.
  EXPECT_GT(planeShare, 0.95) << planeShare;
  EXPECT_LT(cylinderShare, planeShare - 0.1) << cylinderShare;
  EXPECT_LT(sphereShare, cylinderShare) << sphereShare << " vs " << cylinderShare;
  // Each FPFH block sums to 100.
  for (Eigen::Index i = 0; i < fs.value().rows(); i += 101)
    for (int block = 0; block < 3; ++block)
      EXPECT_NEAR(fs.value().values.row(i).segment(3 + 11 * block, 11).sum(), 100.0f, 0.05f);
}

TEST(GeometryFeatures, NormalsPointTowardsTheSensor) {
  const auto s = sphere(0.03f);
  const auto normals = core::estimateNormals(s, 0.01);
  int towards = 0;
  for (std::size_t i = 0; i < s.size(); ++i)
    if (normals[i].dot(-s.positions()[i]) > 0)
      ++towards;
  EXPECT_EQ(towards, static_cast<int>(s.size()));
}

TEST(GeometryFeatures, SparsePointsGetDefinedFallbacksAndNoNaN) {
  auto c = plane();
  c.addPoint({0.5f, 0.5f, 0.9f}, {1, 2, 3});  // alone: no neighbours within 1 cm
  c.addPoint({-0.5f, 0.5f, 0.9f}, {1, 2, 3});
  c.addPoint({-0.5f, 0.505f, 0.9f}, {1, 2, 3});  // a pair: normal cannot be estimated
  for (const char* list : {"hsv,fpfh", "hsv,pfh"}) {
    auto cfg = core::FeatureConfig::fromList(list).value();
    auto f = core::computeFeatures(c, cfg);
    ASSERT_TRUE(f.ok()) << f.error().message();
    EXPECT_TRUE(f.value().values.allFinite());
    EXPECT_GE(f.value().fallbackNormals, 3u);
    EXPECT_GE(f.value().fallbackHistograms, 1u);
    const auto lone = f.value().values.row(static_cast<Eigen::Index>(c.size() - 3));
    EXPECT_EQ(lone.tail(cfg.dimension() - 3).sum(), 0.0f) << list;
  }
}

TEST(GeometryFeatures, MultiScaleFpfhHasThreeHistograms) {
  auto cfg = core::FeatureConfig::fromList("hsv,fpfh-ms").value();
  EXPECT_EQ(cfg.dimension(), 3 + 99);
  const auto s = sphere(0.03f, 2000);
  auto f = core::computeFeatures(s, cfg).value();
  for (Eigen::Index i = 0; i < f.rows(); i += 211)
    for (int block = 0; block < 9; ++block)
      EXPECT_NEAR(f.values.row(i).segment(3 + 11 * block, 11).sum(), 100.0f, 0.05f);
  // The scales see different neighbourhoods: the histograms are not copies.
  EXPECT_GT((f.values.block(0, 3, f.rows(), 33) - f.values.block(0, 69, f.rows(), 33)).norm(),
            1.0f);
}

// ---- References: PCL's own estimators on the same points and normals ----

/// A piece of a real capture (PCL's test data): voxel-gridded at 4 mm, then the points within
/// 8 cm of a point near the middle of the file, so the references stay quick.
core::LabeledCloud realPatch(const std::string& name) {
  auto loaded = core::readCloud(test::dataFile(name));
  EXPECT_TRUE(loaded.ok()) << loaded.error().message();
  auto grid = core::voxelGrid(loaded.value().cloud, 0.004);
  EXPECT_TRUE(grid.ok());
  const auto& all = grid.value().cloud;
  const Eigen::Vector3f centre = all.positions()[all.size() / 2];
  core::LabeledCloud patch;
  patch.setSensorPose(all.sensorPose());
  for (std::size_t i = 0; i < all.size(); ++i)
    if ((all.positions()[i] - centre).norm() < 0.08f)
      patch.addPoint(all.positions()[i], all.colours()[i]);
  return patch;
}

struct PclInput {
  pcl::PointCloud<pcl::PointXYZ>::Ptr xyz;
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree;
};

PclInput pclInput(const core::LabeledCloud& c) {
  PclInput in;
  in.xyz = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  for (const auto& p : c.positions())
    in.xyz->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  in.tree = pcl::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
  in.tree->setInputCloud(in.xyz);
  return in;
}

/// Our normals as a PCL cloud, for the histogram references ("the same normals").
pcl::PointCloud<pcl::Normal>::Ptr asPclNormals(const std::vector<Eigen::Vector3f>& normals) {
  auto out = pcl::make_shared<pcl::PointCloud<pcl::Normal>>();
  for (const auto& n : normals)
    out->push_back(pcl::Normal(n.x(), n.y(), n.z()));
  return out;
}

/// Compares fm's columns [col, col + bins) with PCL's histograms at `indices` (all points when
/// empty): element-wise within 1e-4; a histogram PCL cannot compute (NaN, or all zero) must be
/// our all-zero fallback. Returns how many rows were compared.
template <typename Histograms>
std::size_t expectHistogramsEqual(const Histograms& ref, const std::vector<int>& indices,
                                  const core::FeatureMatrix& fm, int col, int bins,
                                  const std::string& what) {
  std::size_t compared = 0, mismatches = 0;
  for (std::size_t k = 0; k < ref.size(); ++k) {
    const Eigen::Index row =
        indices.empty() ? static_cast<Eigen::Index>(k) : static_cast<Eigen::Index>(indices[k]);
    const float* h = ref[k].histogram;
    bool finite = true;
    float sum = 0;
    for (int b = 0; b < bins; ++b) {
      finite = finite && std::isfinite(h[b]);
      sum += h[b];
    }
    for (int b = 0; b < bins; ++b) {
      const float expected = finite && sum > 0 ? h[b] : 0.0f;
      if (std::abs(fm.values(row, col + b) - expected) > 1e-4f && ++mismatches <= 5)
        ADD_FAILURE() << what << ": point " << row << " bin " << b << ": ours "
                      << fm.values(row, col + b) << ", PCL " << expected;
    }
    ++compared;
  }
  EXPECT_EQ(mismatches, 0u) << what;
  return compared;
}

pcl::PointCloud<pcl::FPFHSignature33> pclFpfh(const PclInput& in,
                                              const pcl::PointCloud<pcl::Normal>::Ptr& normals,
                                              double radius) {
  pcl::FPFHEstimation<pcl::PointXYZ, pcl::Normal, pcl::FPFHSignature33> fpfh;
  fpfh.setInputCloud(in.xyz);
  fpfh.setInputNormals(normals);
  fpfh.setSearchMethod(in.tree);
  fpfh.setRadiusSearch(radius);
  pcl::PointCloud<pcl::FPFHSignature33> out;
  fpfh.compute(out);
  return out;
}

/// PCL's PFH-125 at `indices`.
pcl::PointCloud<pcl::PFHSignature125> pclPfh(const PclInput& in,
                                             const pcl::PointCloud<pcl::Normal>::Ptr& normals,
                                             const pcl::shared_ptr<std::vector<int>>& indices,
                                             double radius) {
  pcl::PFHEstimation<pcl::PointXYZ, pcl::Normal, pcl::PFHSignature125> pfh;
  pfh.setInputCloud(in.xyz);
  pfh.setInputNormals(normals);
  pfh.setIndices(indices);
  pfh.setSearchMethod(in.tree);
  pfh.setRadiusSearch(radius);
  pcl::PointCloud<pcl::PFHSignature125> out;
  pfh.compute(out);
  return out;
}

/// Normals: PCL's NormalEstimation at r_N with the cloud's sensor as view point, element-wise;
/// where PCL has none (too few neighbours) ours is the unit vector towards the sensor.
void expectNormalsMatchPcl(const core::LabeledCloud& c, double radius) {
  const auto in = pclInput(c);
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setInputCloud(in.xyz);
  ne.setSearchMethod(in.tree);
  ne.setRadiusSearch(radius);
  const Eigen::Vector3f sensor = c.sensorPose().origin;
  ne.setViewPoint(sensor.x(), sensor.y(), sensor.z());
  pcl::PointCloud<pcl::Normal> ref;
  ne.compute(ref);
  std::size_t fallbacks = 0;
  const auto ours = core::estimateNormals(c, radius, &fallbacks);
  ASSERT_EQ(ours.size(), ref.size());
  std::size_t undefined = 0, mismatches = 0;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    Eigen::Vector3f expected = ref[i].getNormalVector3fMap();
    if (!expected.allFinite()) {
      ++undefined;
      expected = (sensor - c.positions()[i]).normalized();
    }
    if (!((ours[i] - expected).cwiseAbs().maxCoeff() <= 1e-4f) && ++mismatches <= 5)
      ADD_FAILURE() << "normal " << i << ": ours " << ours[i].transpose() << ", PCL "
                    << expected.transpose();
  }
  EXPECT_EQ(mismatches, 0u);
  EXPECT_EQ(fallbacks, undefined);
}

/// FPFH-33 (r_I), the three fpfh-ms radii (1, 1.5, 2 r_I) and PCL's PFH-125 (r_I, on every
/// `pfhStride`-th point), each against PCL on our normals. r_N and r_I differ on purpose, so a
/// radius taken from the wrong setting shows.
void expectGeometryMatchesPcl(const core::LabeledCloud& c, int pfhStride) {
  core::FeatureConfig cfg;
  cfg.colour = core::ColourFeature::None;
  cfg.normalRadius = 0.01;
  cfg.featureRadius = 0.012;
  const auto in = pclInput(c);
  const auto normals = asPclNormals(core::estimateNormals(c, cfg.normalRadius));

  cfg.geometry = core::GeometryFeature::Fpfh33;
  auto fpfh = core::computeFeatures(c, cfg);
  ASSERT_TRUE(fpfh.ok());
  ASSERT_EQ(fpfh.value().cols(), 33);
  expectHistogramsEqual(pclFpfh(in, normals, cfg.featureRadius), {}, fpfh.value(), 0, 33, "fpfh");

  cfg.geometry = core::GeometryFeature::FpfhMultiScale;
  auto ms = core::computeFeatures(c, cfg);
  ASSERT_TRUE(ms.ok());
  ASSERT_EQ(ms.value().cols(), 99);
  const double scales[] = {1.0, 1.5, 2.0};
  for (int s = 0; s < 3; ++s)
    expectHistogramsEqual(pclFpfh(in, normals, scales[s] * cfg.featureRadius), {}, ms.value(),
                          33 * s, 33, "fpfh-ms at " + std::to_string(scales[s]) + " r_I");

  cfg.geometry = core::GeometryFeature::Pfh125;
  auto pfh = core::computeFeatures(c, cfg);
  ASSERT_TRUE(pfh.ok());
  ASSERT_EQ(pfh.value().cols(), 125);
  auto indices = pcl::make_shared<std::vector<int>>();
  for (int i = 0; i < static_cast<int>(c.size()); i += pfhStride)
    indices->push_back(i);
  const auto pfhOut = pclPfh(in, normals, indices, cfg.featureRadius);
  ASSERT_EQ(pfhOut.size(), indices->size());
  EXPECT_EQ(expectHistogramsEqual(pfhOut, *indices, pfh.value(), 0, 125, "pfh"), indices->size());
}

class RealCaptureGeometry : public ::testing::TestWithParam<const char*> {};

TEST_P(RealCaptureGeometry, NormalsMatchPclNormalEstimation) {
  const auto c = realPatch(GetParam());
  ASSERT_GT(c.size(), 500u);
  expectNormalsMatchPcl(c, 0.01);
}

TEST_P(RealCaptureGeometry, FpfhPfhAndMultiScaleMatchPcl) {
  const auto c = realPatch(GetParam());
  ASSERT_GT(c.size(), 500u);
  expectGeometryMatchesPcl(c, 5);
}

/// The paper's radii (r_N = r_I = 1 cm): computeFeatures runs one radius search per point and
/// answers the normals and both FPFH passes from it. The histograms must be bit for bit those
/// of PCL's FPFHEstimationOMP searching on its own (on the normals estimateNormals gives, which
/// searches on its own too), and PFH-125 likewise on every `pfhStride`-th point (0: no PFH).
void expectSharedSearchIsExact(const core::LabeledCloud& c, int pfhStride) {
  core::FeatureConfig cfg;
  cfg.colour = core::ColourFeature::None;
  cfg.normalRadius = cfg.featureRadius = 0.01;
  const auto in = pclInput(c);
  const auto normals = asPclNormals(core::estimateNormals(c, cfg.normalRadius));
  cfg.geometry = core::GeometryFeature::Fpfh33;
  auto fpfh = core::computeFeatures(c, cfg);
  ASSERT_TRUE(fpfh.ok());
  pcl::FPFHEstimationOMP<pcl::PointXYZ, pcl::Normal, pcl::FPFHSignature33> ref;
  ref.setInputCloud(in.xyz);
  ref.setInputNormals(normals);
  ref.setSearchMethod(in.tree);
  ref.setRadiusSearch(cfg.featureRadius);
  pcl::PointCloud<pcl::FPFHSignature33> expected;
  ref.compute(expected);
  ASSERT_EQ(expected.size(), c.size());
  std::size_t different = 0, zero = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    bool finite = true;
    float sum = 0;
    for (float v : expected[i].histogram) {
      finite = finite && std::isfinite(v);
      sum += v;
    }
    zero += !(finite && sum > 0);
    for (int b = 0; b < 33; ++b) {
      const float want = finite && sum > 0 ? expected[i].histogram[b] : 0.0f;
      if (fpfh.value().values(static_cast<Eigen::Index>(i), b) != want && ++different <= 5)
        ADD_FAILURE() << "point " << i << " bin " << b << ": shared search "
                      << fpfh.value().values(static_cast<Eigen::Index>(i), b) << ", PCL " << want;
    }
  }
  EXPECT_EQ(different, 0u);
  EXPECT_LT(zero, c.size() / 10);
  if (pfhStride == 0)
    return;
  cfg.geometry = core::GeometryFeature::Pfh125;
  auto pfh = core::computeFeatures(c, cfg);
  ASSERT_TRUE(pfh.ok());
  auto indices = pcl::make_shared<std::vector<int>>();
  for (int i = 0; i < static_cast<int>(c.size()); i += pfhStride)
    indices->push_back(i);
  const auto pfhOut = pclPfh(in, normals, indices, cfg.featureRadius);
  different = 0;
  for (std::size_t k = 0; k < pfhOut.size(); ++k) {
    const auto row = static_cast<Eigen::Index>((*indices)[k]);
    bool finite = true;
    float sum = 0;
    for (float v : pfhOut[k].histogram) {
      finite = finite && std::isfinite(v);
      sum += v;
    }
    for (int b = 0; b < 125; ++b)
      different +=
          pfh.value().values(row, b) != (finite && sum > 0 ? pfhOut[k].histogram[b] : 0.0f);
  }
  EXPECT_EQ(different, 0u) << "pfh";
}

TEST_P(RealCaptureGeometry, PaperRadiiShareOneSearchAndGiveExactlyPclsHistograms) {
  auto loaded = core::readCloud(test::dataFile(GetParam()));
  ASSERT_TRUE(loaded.ok()) << loaded.error().message();
  const auto c = core::voxelGrid(loaded.value().cloud, 0.003).value().cloud;
  ASSERT_GT(c.size(), 50000u);
  expectSharedSearchIsExact(c, 0);  // the whole capture at the paper's 3 mm grid
}

INSTANTIATE_TEST_SUITE_P(Captures, RealCaptureGeometry,
                         ::testing::Values("milk_cartoon_all_small_clorox.pcd",
                                           "table_scene_mug_stereo_textured.pcd"));

core::LabeledCloud syntheticShape(const std::string& name) {
  if (name == "cylinder")
    return cylinder(0.02f, 0.015f);
  if (name == "sphere")
    return sphere(0.03f, 700);
  auto c = plane(0.02f);
  c.addPoint({0.5f, 0.5f, 0.9f}, {1, 2, 3});   // alone: the fallbacks are compared too
  c.addPoint({-0.5f, 0.5f, 0.9f}, {1, 2, 3});  // a pair
  c.addPoint({-0.5f, 0.505f, 0.9f}, {1, 2, 3});
  return c;
}

class SyntheticShapeGeometry : public ::testing::TestWithParam<const char*> {};

TEST_P(SyntheticShapeGeometry, NormalsFpfhPfhAndMultiScaleMatchPcl) {
  const auto c = syntheticShape(GetParam());
  expectNormalsMatchPcl(c, 0.01);
  expectGeometryMatchesPcl(c, 11);
  expectSharedSearchIsExact(c, 11);
}

INSTANTIATE_TEST_SUITE_P(Shapes, SyntheticShapeGeometry,
                         ::testing::Values("plane", "cylinder", "sphere"));

}  // namespace
