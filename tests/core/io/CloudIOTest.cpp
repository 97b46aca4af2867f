// Round trips through every format and encoding, with labels, scores and the sensor pose.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>

#include "TestSupport.h"
#include "peduncle/core/io/CloudIO.h"

using namespace peduncle;
using peduncle::test::TempDir;

namespace {

struct Encoding {
  const char* name;
  const char* extension;
  bool ascii;
  core::PcdEncoding pcd;
  const char* expectedEncoding;
};

void PrintTo(const Encoding& e, std::ostream* os) {
  *os << e.name;
}

class RoundTrip : public ::testing::TestWithParam<Encoding> {};

TEST_P(RoundTrip, KeepsPositionsColoursLabelsAndScores) {
  const Encoding e = GetParam();
  TempDir dir;
  for (bool withScores : {false, true}) {
    auto cloud = test::makeCloud(1013, withScores);
    const std::string path = dir.file(std::string("cloud") + e.extension);
    core::WriteOptions options;
    options.ascii = e.ascii;
    options.pcdEncoding = e.pcd;
    ASSERT_TRUE(core::writeCloud(path, cloud, options).ok());
    auto loaded = core::readCloud(path);
    ASSERT_TRUE(loaded.ok()) << loaded.error().message();
    EXPECT_TRUE(test::cloudsEqual(cloud, loaded.value().cloud)) << e.name;
    EXPECT_EQ(loaded.value().info.encoding, e.expectedEncoding);
    EXPECT_EQ(loaded.value().info.labelField, "label");
    EXPECT_EQ(loaded.value().info.dropped, 0u);
    EXPECT_EQ(loaded.value().info.hasScores, withScores);
  }
}

TEST_P(RoundTrip, WritesExtraUnsignedFieldsThatPclAndWeCanRead) {
  const Encoding e = GetParam();
  TempDir dir;
  auto cloud = test::makeCloud(300, true);
  std::vector<uint32_t> predicted(cloud.size()), truth = cloud.labels();
  for (std::size_t i = 0; i < predicted.size(); ++i)
    predicted[i] = cloud.scores()[i] > 0 ? 2 : 0;
  core::WriteOptions options;
  options.ascii = e.ascii;
  options.pcdEncoding = e.pcd;
  options.extraFields = {{"guess", &predicted}, {"truth", &truth}};
  const std::string path = dir.file(std::string("extra") + e.extension);
  ASSERT_TRUE(core::writeCloud(path, cloud, options).ok());
  auto loaded = core::readCloud(path);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message();
  EXPECT_TRUE(test::cloudsEqual(cloud, loaded.value().cloud));
  const auto& fields = loaded.value().info.fields;
  EXPECT_NE(std::find(fields.begin(), fields.end(), "guess"), fields.end());
  EXPECT_NE(std::find(fields.begin(), fields.end(), "truth"), fields.end());
  // Read each extra field back as the label by renaming header words of the same length.
  for (const auto& [name, values] :
       {std::pair{std::string("guess"), &predicted}, std::pair{std::string("truth"), &truth}}) {
    std::string bytes = test::readBytes(path);
    bytes.replace(bytes.find("label"), 5, "xxxxx");
    bytes.replace(bytes.find(name), 5, "label");
    test::writeBytes(dir.file(std::string("renamed") + e.extension), bytes);
    auto renamed = core::readCloud(dir.file(std::string("renamed") + e.extension));
    ASSERT_TRUE(renamed.ok()) << renamed.error().message();
    EXPECT_EQ(renamed.value().cloud.labels(), *values) << name;
  }
}

TEST_P(RoundTrip, KeepsTheSensorPoseWhereTheFormatHasOne) {
  const Encoding e = GetParam();
  if (std::string(e.extension) == ".xyz")
    GTEST_SKIP() << "text clouds have no sensor pose";
  TempDir dir;
  auto cloud = test::makeCloud(50, false);
  core::SensorPose pose;
  pose.origin = Eigen::Vector3f(0.1f, -0.2f, 0.3f);
  pose.orientation =
      Eigen::Quaternionf(Eigen::AngleAxisf(0.4f, Eigen::Vector3f(1, 2, 3).normalized()));
  cloud.setSensorPose(pose);
  const std::string path = dir.file(std::string("pose") + e.extension);
  core::WriteOptions options;
  options.ascii = e.ascii;
  options.pcdEncoding = e.pcd;
  ASSERT_TRUE(core::writeCloud(path, cloud, options).ok());
  auto loaded = core::readCloud(path);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message();
  const auto& got = loaded.value().cloud.sensorPose();
  EXPECT_TRUE(got.origin.isApprox(pose.origin, 1e-6f));
  EXPECT_NEAR(std::abs(got.orientation.dot(pose.orientation)), 1.0f, 1e-5f);
  EXPECT_TRUE(loaded.value().info.hasSensorPose);
}

INSTANTIATE_TEST_SUITE_P(
    AllEncodings, RoundTrip,
    ::testing::Values(Encoding{"ply_binary", ".ply", false, core::PcdEncoding::Binary,
                               "binary_little_endian"},
                      Encoding{"ply_ascii", ".ply", true, core::PcdEncoding::Binary, "ascii"},
                      Encoding{"pcd_binary", ".pcd", false, core::PcdEncoding::Binary, "binary"},
                      Encoding{"pcd_compressed", ".pcd", false, core::PcdEncoding::BinaryCompressed,
                               "binary_compressed"},
                      Encoding{"pcd_ascii", ".pcd", false, core::PcdEncoding::Ascii, "ascii"},
                      Encoding{"text", ".xyz", true, core::PcdEncoding::Binary, "ascii"}),
    [](const auto& p) { return std::string(p.param.name); });

TEST(CloudIO, DropsNonFinitePointsAndCountsThem) {
  TempDir dir;
  auto cloud = test::makeCloud(100, false);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  cloud.positions()[3].x() = nan;
  cloud.positions()[10].z() = inf;
  cloud.positions()[99].y() = -inf;
  for (const char* ext : {".ply", ".pcd", ".xyz"}) {
    const std::string path = dir.file(std::string("nan") + ext);
    ASSERT_TRUE(core::writeCloud(path, cloud).ok());
    auto loaded = core::readCloud(path);
    ASSERT_TRUE(loaded.ok()) << loaded.error().message();
    EXPECT_EQ(loaded.value().cloud.size(), 97u) << ext;
    EXPECT_EQ(loaded.value().info.dropped, 3u) << ext;
    EXPECT_EQ(loaded.value().info.pointsInFile, 100u) << ext;
    // The point after the first dropped one keeps its own label and colour.
    EXPECT_EQ(loaded.value().cloud.labels()[3], cloud.labels()[4]) << ext;
    EXPECT_EQ(loaded.value().cloud.colours()[3], cloud.colours()[4]) << ext;
  }
}

TEST(CloudIO, ReadsBigEndianBinaryPly) {
  TempDir dir;
  // Three points: float xyz, uchar rgb, int label, all big endian, plus a face element after.
  std::string body;
  auto putBE = [&](const void* p, std::size_t n) {
    const char* c = static_cast<const char*>(p);
    for (std::size_t i = 0; i < n; ++i)
      body.push_back(c[n - 1 - i]);
  };
  for (int i = 0; i < 3; ++i) {
    const float xyz[3] = {0.5f * i, -1.25f * i, 2.0f + i};
    for (float v : xyz)
      putBE(&v, 4);
    body.push_back(static_cast<char>(10 * i));
    body.push_back(static_cast<char>(20 * i));
    body.push_back(static_cast<char>(30 * i));
    const int32_t label = i;
    putBE(&label, 4);
  }
  body.push_back(3);  // one face: uchar count 3, three big-endian ints
  for (int32_t v : {0, 1, 2})
    putBE(&v, 4);
  const std::string header =
      "ply\nformat binary_big_endian 1.0\ncomment big endian test\nelement vertex 3\n"
      "property float x\nproperty float y\nproperty float z\nproperty uchar red\n"
      "property uchar green\nproperty uchar blue\nproperty int label\nelement face 1\n"
      "property list uchar int vertex_indices\nend_header\n";
  test::writeBytes(dir.file("be.ply"), header + body);
  auto loaded = core::readCloud(dir.file("be.ply"));
  ASSERT_TRUE(loaded.ok()) << loaded.error().message();
  const auto& c = loaded.value().cloud;
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(loaded.value().info.encoding, "binary_big_endian");
  for (int i = 0; i < 3; ++i) {
    EXPECT_FLOAT_EQ(c.positions()[i].x(), 0.5f * i);
    EXPECT_FLOAT_EQ(c.positions()[i].y(), -1.25f * i);
    EXPECT_FLOAT_EQ(c.positions()[i].z(), 2.0f + i);
    EXPECT_EQ(c.colours()[i], (core::Rgb{uint8_t(10 * i), uint8_t(20 * i), uint8_t(30 * i)}));
    EXPECT_EQ(c.labels()[i], static_cast<uint32_t>(i));
  }
}

TEST(CloudIO, FlattensOrganizedPcd) {
  TempDir dir;
  // A 3x2 organized ascii PCD with one NaN point.
  const std::string pcd =
      "# organized\nVERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 1\n"
      "WIDTH 3\nHEIGHT 2\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 6\nDATA ascii\n"
      "0 0 1 16711680\n1 0 1 65280\nnan nan nan 0\n0 1 1 255\n1 1 1 0\n2 1 1 16777215\n";
  test::writeBytes(dir.file("org.pcd"), pcd);
  auto loaded = core::readCloud(dir.file("org.pcd"));
  ASSERT_TRUE(loaded.ok()) << loaded.error().message();
  EXPECT_EQ(loaded.value().cloud.size(), 5u);
  EXPECT_EQ(loaded.value().info.dropped, 1u);
  EXPECT_EQ(loaded.value().info.width, 3u);
  EXPECT_EQ(loaded.value().info.height, 2u);
  EXPECT_EQ(loaded.value().cloud.colours()[0], (core::Rgb{255, 0, 0}));
  EXPECT_EQ(loaded.value().cloud.colours()[1], (core::Rgb{0, 255, 0}));
  EXPECT_EQ(loaded.value().cloud.colours()[2], (core::Rgb{0, 0, 255}));
  EXPECT_EQ(loaded.value().cloud.colours()[4], (core::Rgb{255, 255, 255}));
  EXPECT_TRUE(loaded.value().info.labelField.empty());
}

TEST(CloudIO, WritesPlyColourAsUcharChannelsAndLabelAsUint) {
  TempDir dir;
  auto cloud = test::makeCloud(10, true);
  ASSERT_TRUE(core::writeCloud(dir.file("h.ply"), cloud).ok());
  const std::string bytes = test::readBytes(dir.file("h.ply"));
  const std::string header = bytes.substr(0, bytes.find("end_header"));
  for (const char* line : {"format binary_little_endian 1.0", "property float x",
                           "property uchar red", "property uchar green", "property uchar blue",
                           "property uint label", "property float score"})
    EXPECT_NE(header.find(line), std::string::npos) << line;
}

TEST(CloudIO, UnknownExtensionOnWriteIsAnError) {
  TempDir dir;
  auto status = core::writeCloud(dir.file("cloud.las"), test::makeCloud(5, false));
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.error().message().find("cloud.las"), std::string::npos);
  EXPECT_NE(status.error().reason.find("extension"), std::string::npos);
}

TEST(CloudIO, ReportsProgressAndHonoursCancel) {
  TempDir dir;
  auto cloud = test::makeCloud(600000, false);
  ASSERT_TRUE(core::writeCloud(dir.file("big.ply"), cloud).ok());
  int calls = 0;
  double last = 0;
  core::Progress progress([&](double f, const std::string&) {
    ++calls;
    last = f;
  });
  ASSERT_TRUE(core::readCloud(dir.file("big.ply"), {}, &progress).ok());
  EXPECT_GE(calls, 3);
  EXPECT_DOUBLE_EQ(last, 1.0);

  core::Progress cancelled;
  cancelled.cancel();
  auto r = core::readCloud(dir.file("big.ply"), {}, &cancelled);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().reason.find("cancelled"), std::string::npos);
}

}  // namespace

TEST(CloudIO, ListsPlyElementsItDoesNotKeep) {
  test::TempDir dir;
  const std::string path = dir.file("mesh.ply");
  test::writeBytes(path,
                   "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                   "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                   "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  auto loaded = core::readCloud(path);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message();
  EXPECT_EQ(loaded.value().cloud.size(), 3u);
  ASSERT_EQ(loaded.value().info.otherElements.size(), 1u);
  EXPECT_EQ(loaded.value().info.otherElements[0], "face");
}
