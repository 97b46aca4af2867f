// Guards against synthetic clouds that change with the platform or seed, miss a class, blur
// the peduncle junction's labels, or drift from the paper preset and the committed sample.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "TestSupport.h"
#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/io/CloudIO.h"
#include "peduncle/core/io/Dataset.h"
#include "peduncle/core/synth/SynthDataset.h"

using namespace peduncle;
using peduncle::test::TempDir;

namespace {

float distanceToPolyline(const Eigen::Vector3f& p, const std::vector<Eigen::Vector3f>& line) {
  float best = 1e9f;
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    const Eigen::Vector3f& a = line[i];
    const Eigen::Vector3f ab = line[i + 1] - line[i];
    const float t = std::clamp((p - a).dot(ab) / std::max(1e-12f, ab.squaredNorm()), 0.0f, 1.0f);
    best = std::min(best, (a + t * ab - p).norm());
  }
  return best;
}

TEST(Synth, SameSeedSameCloudOtherSeedOtherCloud) {
  core::SynthParams p;
  p.seed = 42;
  const auto a = core::generatePepperCloud(p), b = core::generatePepperCloud(p);
  EXPECT_TRUE(test::cloudsEqual(a, b));
  p.seed = 43;
  EXPECT_FALSE(test::cloudsEqual(a, core::generatePepperCloud(p)));
}

TEST(Synth, CloudsHaveEveryClassAndRealisticSizes) {
  for (uint64_t seed = 1; seed <= 8; ++seed) {
    core::SynthParams p;
    p.seed = seed;
    p.colour = seed % 3 == 0 ? core::PepperColour::Green : core::PepperColour::Red;
    p.clutter = seed % 2 ? core::Clutter::High : core::Clutter::Low;
    core::SynthTruth truth;
    const auto c = core::generatePepperCloud(p, &truth);
    EXPECT_GE(c.size(), 3000u) << seed;
    EXPECT_LE(c.size(), 20000u) << seed;
    const auto counts = c.labelCounts();
    EXPECT_GT(counts.count(core::kPepper) ? counts.at(core::kPepper) : 0, 300u) << seed;
    EXPECT_GT(counts.count(core::kPeduncle) ? counts.at(core::kPeduncle) : 0, 10u) << seed;
    EXPECT_GT(counts.count(core::kOtherPlant) ? counts.at(core::kOtherPlant) : 0, 300u) << seed;
    EXPECT_EQ(counts.count(core::kUnlabelled), 0u);
    // Camera coordinates: everything in front of the sensor at 0.2-0.8 m.
    const auto box = c.bounds();
    EXPECT_GT(box.min().z(), 0.15f);
    EXPECT_LT(box.max().z(), 0.9f);
    EXPECT_GE(truth.fruitHeight, 0.06f);
    EXPECT_LE(truth.fruitHeight, 0.10f);
    EXPECT_GE(truth.fruitWidth, 0.06f);
    EXPECT_LE(truth.fruitWidth, 0.09f * 1.01f);
  }
}

// At the junction the labels follow the geometry: peduncle points lie on the calyx or the
// stalk, pepper points never sit inside the calyx cap's footprint.
TEST(Synth, LabelsAreExactAtThePeduncleBodyJunction) {
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    core::SynthParams p;
    p.seed = seed * 7;
    core::SynthTruth t;
    const auto c = core::generatePepperCloud(p, &t);
    const float noise = 0.012f;  // depth noise + outliers margin
    std::size_t pedunclePoints = 0, off = 0, bodyUnderCap = 0;
    for (std::size_t i = 0; i < c.size(); ++i) {
      const Eigen::Vector3f q = c.positions()[i];
      const Eigen::Vector3f d = q - t.calyxCentre;
      const float along = d.dot(t.up);
      const float rho = (d - along * t.up).norm();
      if (c.labels()[i] == core::kPeduncle) {
        ++pedunclePoints;
        const bool onCap = rho <= t.calyxRadius + noise && std::abs(along) < 0.02f;
        const bool onStalk = distanceToPolyline(q, t.stalk) <= t.stalkRadius + noise;
        if (!onCap && !onStalk)
          ++off;
      } else if (c.labels()[i] == core::kPepper) {
        if (rho < 0.5f * t.calyxRadius && std::abs(along) < 0.004f)
          ++bodyUnderCap;
      }
    }
    ASSERT_GT(pedunclePoints, 0u);
    // Outliers (0.4 % of points) may land anywhere.
    EXPECT_LE(off, pedunclePoints / 50 + 1) << "seed " << p.seed;
    EXPECT_LE(bodyUnderCap, 1u) << "seed " << p.seed;
  }
}

TEST(Synth, PaperPresetHasThePapersComposition) {
  const auto spec = core::paperPreset();
  ASSERT_EQ(spec.clouds.size(), 72u);
  std::map<std::pair<int, std::string>, int> byTripColour;
  for (const auto& c : spec.clouds)
    ++byTripColour[{c.params.trip, core::colourName(c.params.colour)}];
  EXPECT_EQ((byTripColour[{1, "red"}]), 28);
  EXPECT_EQ((byTripColour[{2, "red"}]), 33);
  EXPECT_EQ((byTripColour[{2, "green"}]), 9);
  EXPECT_EQ((byTripColour[{2, "mixed"}]), 2);
  auto count = [&](const std::vector<std::string>& ids, int trip, const char* colour) {
    int n = 0;
    for (const auto& id : ids)
      for (const auto& c : spec.clouds)
        if (c.id == id && c.params.trip == trip &&
            std::string(core::colourName(c.params.colour)) == colour)
          ++n;
    return n;
  };
  const auto& half = spec.splits.at("50-50");
  EXPECT_EQ(count(half.train, 1, "red"), 14);
  EXPECT_EQ(count(half.train, 2, "red"), 18);
  EXPECT_EQ(count(half.train, 2, "green"), 4);
  EXPECT_EQ(count(half.train, 2, "mixed"), 0);
  EXPECT_EQ(count(half.test, 1, "red"), 14);
  EXPECT_EQ(count(half.test, 2, "red"), 15);
  EXPECT_EQ(count(half.test, 2, "green"), 5);
  EXPECT_EQ(count(half.test, 2, "mixed"), 2);
  const auto& most = spec.splits.at("79-21");
  EXPECT_EQ(count(most.train, 1, "red"), 21);
  EXPECT_EQ(count(most.train, 2, "red"), 29);
  EXPECT_EQ(count(most.train, 2, "green"), 5);
  EXPECT_EQ(count(most.train, 2, "mixed"), 2);
  EXPECT_EQ(count(most.test, 1, "red"), 7);
  EXPECT_EQ(count(most.test, 2, "red"), 4);
  EXPECT_EQ(count(most.test, 2, "green"), 4);
  EXPECT_EQ(count(most.test, 2, "mixed"), 0);
  for (const auto& [name, s] : spec.splits) {
    std::set<std::string> train(s.train.begin(), s.train.end());
    for (const auto& id : s.test)
      EXPECT_FALSE(train.count(id)) << name << " " << id;
  }
  std::set<double> fractions;
  for (const auto& c : spec.clouds)
    if (c.params.colour == core::PepperColour::Mixed)
      fractions.insert(c.params.redFraction);
  EXPECT_EQ(fractions, (std::set<double>{0.325, 0.75}));
}

TEST(Synth, CommittedSampleEqualsAFreshGeneration) {
  // datasets/sample is `peduncle generate --preset sample --out datasets/sample`.
  TempDir dir;
  auto d = core::writeSynthDataset(core::samplePreset(), dir.path().string());
  ASSERT_TRUE(d.ok()) << d.error().message();
  const std::string committed = std::string(PEDUNCLE_SOURCE_DIR) + "/datasets/sample";
  std::size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
    const auto name = entry.path().filename().string();
    ASSERT_TRUE(std::filesystem::exists(committed + "/" + name)) << name << " is not committed";
    EXPECT_TRUE(test::readBytes(entry.path().string()) == test::readBytes(committed + "/" + name))
        << name << " differs from a fresh generation";
    ++files;
  }
  EXPECT_EQ(files, 13u);  // 6 clouds, their truth files and the manifest
}

class ManifestErrors : public ::testing::Test {
 protected:
  void SetUp() override {
    test::writeBytes(dir.file("a.ply"), "");
    test::writeBytes(dir.file("b.ply"), "");
  }
  void expectError(const std::string& json, const std::string& reason) {
    test::writeBytes(dir.file("manifest.json"), json);
    auto r = core::loadManifest(dir.file("manifest.json"));
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message().find("manifest.json"), std::string::npos);
    EXPECT_NE(r.error().reason.find(reason), std::string::npos) << r.error().reason;
  }
  TempDir dir;
};

TEST_F(ManifestErrors, EachProblemIsNamed) {
  const std::string a = R"({"id": "a", "path": "a.ply", "trip": 1, "colour": "red"})";
  const std::string b = R"({"id": "b", "path": "b.ply", "trip": 2, "colour": "green"})";
  expectError(R"({"version": 1, "clouds": [)" + a + "," + R"({"id": "c", "path": "missing.ply"}]})",
              "file 'missing.ply' is missing");
  expectError(R"({"version": 1, "clouds": [)" + a + "," + a + "]}", "duplicate cloud id 'a'");
  expectError(R"({"version": 1, "clouds": [)" + a + "," + b +
                  R"(], "splits": {"s": {"train": ["a"], "test": ["a", "b"]}}})",
              "has cloud 'a' in both train and test");
  expectError(R"({"version": 1, "clouds": [)" + a +
                  R"(], "splits": {"s": {"train": ["a"], "test": ["zz"]}}})",
              "unknown cloud 'zz'");
  expectError(R"({"version": 2, "clouds": []})", "version 2");
  expectError(R"({"version": 1, "clouds": [{"id": "a", "path": "a.ply", "colour": "blue"}]})",
              "colour 'blue'");
  expectError("{not json", "not valid JSON");
  test::writeBytes(dir.file("manifest.json"),
                   R"({"version": 1, "clouds": [)" + a + "," + b +
                       R"(], "splits": {"s": {"train": ["a"], "test": ["b"]}}, "extra": 1})");
  auto ok = core::loadManifest(dir.file("manifest.json"));
  ASSERT_TRUE(ok.ok()) << ok.error().message();
  auto unknown = ok.value().subset("79-21", "train");
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error().reason.find("unknown split '79-21' (the manifest has: s)"),
            std::string::npos);
  EXPECT_EQ(ok.value().subset("s", "test").value().front()->id, "b");
}

TEST(Manifest, ExtraKeysAreKeptOnRewrite) {
  TempDir dir;
  test::writeBytes(dir.file("a.ply"), "");
  test::writeBytes(
      dir.file("m.json"),
      R"({"version": 1, "name": "x", "clouds": [{"id": "a", "path": "a.ply", "operator": "kim"}]})");
  auto d = core::loadManifest(dir.file("m.json")).value();
  ASSERT_TRUE(core::writeManifest(dir.file("m2.json"), d).ok());
  EXPECT_NE(test::readBytes(dir.file("m2.json")).find("\"operator\": \"kim\""), std::string::npos);
}

}  // namespace

TEST(SynthScene, SeveralPeppersWithTruthThatMatchesTheirPoints) {
  core::SynthParams p;
  p.seed = 77;
  p.colour = core::PepperColour::Mixed;
  p.clutter = core::Clutter::Low;
  p.minPeppers = 3;
  p.maxPeppers = 5;
  core::CloudTruth truth, again;
  const auto cloud = core::generateSceneCloud(p, &truth);
  EXPECT_TRUE(test::cloudsEqual(cloud, core::generateSceneCloud(p, &again)));
  ASSERT_GE(truth.peppers.size(), 3u);
  ASSERT_LE(truth.peppers.size(), 5u);
  EXPECT_EQ(truth.peppers.size(), again.peppers.size());
  std::size_t seenStalks = 0;
  for (const auto& t : truth.peppers) {
    ASSERT_EQ(t.centreline.size(), 51u);
    const double length = core::polylineLength(t.centreline);
    EXPECT_GT(length, 0.025);
    EXPECT_LT(length, 0.08);
    // The cut: 15 mm along, on the centreline, axis a unit tangent pointing away from the fruit.
    Eigen::Vector3f at, tangent;
    core::pointAlong(t.centreline, 0.015, at, tangent);
    EXPECT_TRUE(at.isApprox(t.cutPoint, 1e-6f));
    EXPECT_NEAR(t.cutAxis.norm(), 1.0f, 1e-5f);
    EXPECT_GT((t.centreline.front() - t.fruitCentre).dot(t.fruitUp), 0.0f);
    EXPECT_GE(t.peduncleVisible, 0.0f);
    EXPECT_LE(t.peduncleVisible, 1.0f);
    seenStalks += t.peduncleVisible > 0.5f;
  }
  EXPECT_GE(seenStalks, 1u);
  // Every peduncle point of the cloud lies on some pepper's calyx or stalk: within its radius
  // (plus depth noise) of a true centreline, or on the calyx around the fruit's top.
  std::size_t peduncle = 0, explained = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (cloud.labels()[i] != core::kPeduncle)
      continue;
    ++peduncle;
    for (const auto& t : truth.peppers) {
      float best = 1e9f;
      for (const auto& q : t.centreline)
        best = std::min(best, (cloud.positions()[i] - q).norm());
      if (best < t.stalkRadius + 0.006f ||
          (cloud.positions()[i] - t.centreline.front()).norm() < 0.02f) {
        ++explained;
        break;
      }
    }
  }
  ASSERT_GT(peduncle, 50u);
  EXPECT_GT(double(explained) / double(peduncle), 0.97);
}

TEST(SynthScene, OnePepperCloudsGetATruthOfTheirStalk) {
  core::SynthParams p;
  p.seed = 5;
  core::SynthTruth geometry;
  core::CloudTruth truth;
  core::generatePepperCloud(p, &geometry, &truth);
  ASSERT_EQ(truth.peppers.size(), 1u);
  EXPECT_EQ(truth.peppers[0].centreline.size(), geometry.stalk.size());
  EXPECT_TRUE(truth.peppers[0].fruitCentre.isApprox(geometry.fruitCentre));
  EXPECT_FLOAT_EQ(truth.peppers[0].stalkRadius, geometry.stalkRadius);
  EXPECT_GT(truth.peppers[0].peduncleVisible, 0.0f);
}
