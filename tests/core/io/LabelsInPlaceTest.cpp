// Writing edited labels back into the file they came from: only the label field changes, every
// other field, element and byte stays. Read back with PCL (every field of a PCLPointCloud2) and
// with our reader.

#include <gtest/gtest.h>
#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <cmath>
#include <cstring>

#include "CloudCompareFile.h"
#include "TestSupport.h"
#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/io/CloudIO.h"
#include "peduncle/core/io/LabelsInPlace.h"

using namespace peduncle;
using peduncle::test::TempDir;

namespace {

/// Paints every fifth kept point peduncle and every seventh other plant; returns the labels
/// each row of the file should hold afterwards (rows the reader dropped keep `before`).
std::vector<float> paint(core::LabeledCloud& cloud, const std::vector<float>& before,
                         std::size_t nanRow) {
  std::vector<float> expected = before;
  for (std::size_t k = 0, row = 0; k < cloud.size(); ++k, ++row) {
    if (row == nanRow)
      ++row;
    uint32_t& l = cloud.labels()[k];
    if (k % 5 == 0)
      l = core::kPeduncle;
    else if (k % 7 == 0)
      l = core::kOtherPlant;
    expected[row] = float(l);
  }
  return expected;
}

const pcl::PCLPointField* fieldNamed(const pcl::PCLPointCloud2& c, const std::string& name) {
  for (const auto& f : c.fields)
    if (f.name == name)
      return &f;
  return nullptr;
}

double fieldValue(const pcl::PCLPointCloud2& c, const pcl::PCLPointField& f, std::size_t i) {
  const uint8_t* p = c.data.data() + i * c.point_step + f.offset;
  switch (f.datatype) {
    case pcl::PCLPointField::FLOAT32: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case pcl::PCLPointField::FLOAT64: {
      double v;
      std::memcpy(&v, p, 8);
      return v;
    }
    case pcl::PCLPointField::UINT32: {
      uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case pcl::PCLPointField::UINT8:
      return *p;
    default:
      ADD_FAILURE() << "unexpected type of " << f.name;
      return 0;
  }
}

/// Every field of every point of `after` equals `before` bit for bit, except `label`, which
/// holds `expected`.
void expectOnlyLabelsChanged(const pcl::PCLPointCloud2& before, const pcl::PCLPointCloud2& after,
                             const std::string& label, const std::vector<float>& expected) {
  ASSERT_EQ(before.fields.size(), after.fields.size());
  for (std::size_t k = 0; k < before.fields.size(); ++k) {
    EXPECT_EQ(before.fields[k].name, after.fields[k].name);
    EXPECT_EQ(before.fields[k].datatype, after.fields[k].datatype) << before.fields[k].name;
    EXPECT_EQ(before.fields[k].count, after.fields[k].count) << before.fields[k].name;
    EXPECT_EQ(before.fields[k].offset, after.fields[k].offset) << before.fields[k].name;
  }
  ASSERT_EQ(before.width, after.width);
  ASSERT_EQ(before.height, after.height);
  ASSERT_EQ(before.point_step, after.point_step);
  const std::size_t n = std::size_t(before.width) * before.height;
  ASSERT_EQ(n, expected.size());
  const pcl::PCLPointField* lf = fieldNamed(after, label);
  ASSERT_NE(lf, nullptr) << label;
  std::size_t changed = 0;
  for (std::size_t i = 0; i < n; ++i) {
    for (const auto& f : before.fields) {
      const std::size_t bytes = pcl::getFieldSize(f.datatype) * f.count;
      const uint8_t* a = before.data.data() + i * before.point_step + f.offset;
      const uint8_t* b = after.data.data() + i * after.point_step + f.offset;
      if (f.name == label) {
        EXPECT_EQ(fieldValue(after, f, i), expected[i]) << "point " << i;
        changed += fieldValue(before, f, i) != expected[i];
      } else {
        ASSERT_EQ(std::memcmp(a, b, bytes), 0) << f.name << " of point " << i << " changed";
      }
    }
  }
  EXPECT_GT(changed, n / 10);  // the paint did change labels
}

class CloudComparePly : public ::testing::TestWithParam<bool> {};

TEST_P(CloudComparePly, OnlyTheClassificationChanges) {
  TempDir dir;
  auto f = test::CloudCompareFile::make(600, GetParam());
  f.nanPoint = 40;
  const std::string path = dir.file("scan.ply");
  const std::string original = f.bytes(f.classification);
  test::writeBytes(path, original);

  auto loaded = core::readCloud(path);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message();
  EXPECT_EQ(loaded.value().info.labelField, "scalar_Classification");
  EXPECT_EQ(loaded.value().info.dropped, 1u);
  core::LabeledCloud cloud = loaded.value().cloud;
  const std::vector<float> expected = paint(cloud, f.classification, f.nanPoint);

  pcl::PCLPointCloud2 before, after;
  ASSERT_EQ(pcl::PLYReader().read(path, before), 0);
  ASSERT_TRUE(core::writeLabelsInPlace(path, cloud).ok());

  // Byte for byte what the same file with the new classification is (ascii: "3.000000" where
  // the file said "2.000000", untouched tokens as they were).
  const std::string now = test::readBytes(path);
  EXPECT_EQ(now.size(), GetParam() ? now.size() : original.size());
  EXPECT_TRUE(now == f.bytes(expected)) << "the file differs beyond its label column";

  ASSERT_EQ(pcl::PLYReader().read(path, after), 0);
  expectOnlyLabelsChanged(before, after, "scalar_Classification", expected);
  EXPECT_EQ(fieldNamed(after, "x")->datatype, pcl::PCLPointField::FLOAT64);
  EXPECT_EQ(fieldNamed(after, "scalar_Classification")->datatype, pcl::PCLPointField::FLOAT32);

  auto reread = core::readCloud(path);
  ASSERT_TRUE(reread.ok()) << reread.error().message();
  EXPECT_EQ(reread.value().cloud.labels(), cloud.labels());
  EXPECT_EQ(reread.value().cloud.positions(), cloud.positions());
  EXPECT_EQ(reread.value().info.fields, loaded.value().info.fields);
  EXPECT_EQ(reread.value().info.otherElements, std::vector<std::string>{"tag"});
}

INSTANTIATE_TEST_SUITE_P(Encodings, CloudComparePly, ::testing::Values(false, true),
                         [](const auto& p) { return p.param ? "ascii" : "binary"; });

/// An organized PCD with NaN holes and fields we do not read: double x y z, rgba, normal_x,
/// intensity, a float label, curvature.
pcl::PCLPointCloud2 organizedCloud(std::vector<float>& labels) {
  pcl::PCLPointCloud2 c;
  c.width = 20;
  c.height = 15;
  c.is_dense = false;
  auto add = [&](const char* name, uint8_t type, uint32_t& offset) {
    pcl::PCLPointField f;
    f.name = name;
    f.offset = offset;
    f.datatype = type;
    f.count = 1;
    offset += pcl::getFieldSize(type);
    c.fields.push_back(f);
  };
  uint32_t off = 0;
  add("x", pcl::PCLPointField::FLOAT64, off);
  add("y", pcl::PCLPointField::FLOAT64, off);
  add("z", pcl::PCLPointField::FLOAT64, off);
  add("rgba", pcl::PCLPointField::UINT32, off);
  add("normal_x", pcl::PCLPointField::FLOAT32, off);
  add("intensity", pcl::PCLPointField::FLOAT32, off);
  add("label", pcl::PCLPointField::FLOAT32, off);
  add("curvature", pcl::PCLPointField::FLOAT32, off);
  c.point_step = off;
  c.row_step = off * c.width;
  const std::size_t n = std::size_t(c.width) * c.height;
  c.data.resize(n * off);
  labels.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    uint8_t* p = c.data.data() + i * off;
    const bool hole = i % 23 == 4;
    const double xyz[3] = {hole ? std::nan("") : 0.001234567890123 * double(i % 20),
                           0.00198765432101 * double(i / 20), 0.7 + 1e-9 * double(i)};
    std::memcpy(p, xyz, 24);
    const uint32_t rgba = 0x80000000u | uint32_t(i * 2654435761u & 0xffffffu);
    std::memcpy(p + 24, &rgba, 4);
    const float extra[4] = {0.3f + float(i) * 1e-3f, float(i % 11) * 0.5f,
                            float(i < 30 ? 0 : 1 + i % 3), 1.0f / float(i + 3)};
    labels[i] = extra[2];
    std::memcpy(p + 28, extra, 16);
  }
  return c;
}

class OrganizedPcd : public ::testing::TestWithParam<int> {};

TEST_P(OrganizedPcd, OnlyTheLabelColumnChanges) {
  TempDir dir;
  std::vector<float> labels;
  const pcl::PCLPointCloud2 source = organizedCloud(labels);
  const std::string path = dir.file("frame.pcd");
  pcl::PCDWriter writer;
  const int mode = GetParam();
  const int rc = mode == 0   ? writer.writeASCII(path, source, Eigen::Vector4f::Zero(),
                                                 Eigen::Quaternionf::Identity(), 10)
                 : mode == 1 ? writer.writeBinary(path, source)
                             : writer.writeBinaryCompressed(path, source);
  ASSERT_EQ(rc, 0);
  const std::string original = test::readBytes(path);

  auto loaded = core::readCloud(path);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message();
  ASSERT_GT(loaded.value().info.dropped, 0u);
  core::LabeledCloud cloud = loaded.value().cloud;
  // Rows with NaN keep their labels: paint the kept points, mapping back to rows.
  std::vector<float> expected = labels;
  std::vector<std::size_t> rows;
  for (std::size_t i = 0; i < labels.size(); ++i)
    if (i % 23 != 4)
      rows.push_back(i);
  ASSERT_EQ(rows.size(), cloud.size());
  for (std::size_t k = 0; k < cloud.size(); ++k) {
    if (k % 4 == 0)
      cloud.labels()[k] = core::kPeduncle;
    expected[rows[k]] = float(cloud.labels()[k]);
  }

  pcl::PCLPointCloud2 before, after;
  ASSERT_EQ(pcl::PCDReader().read(path, before), 0);
  ASSERT_TRUE(core::writeLabelsInPlace(path, cloud).ok());
  ASSERT_EQ(pcl::PCDReader().read(path, after), 0);
  expectOnlyLabelsChanged(before, after, "label", expected);

  const std::string now = test::readBytes(path);
  if (mode == 1) {
    // Binary: the same size, and every byte that differs lies in a label.
    ASSERT_EQ(now.size(), original.size());
    const std::size_t body = original.find("DATA binary\n") + 12;
    for (std::size_t b = 0; b < now.size(); ++b)
      if (now[b] != original[b]) {
        ASSERT_GE(b, body);
        const std::size_t inRecord = (b - body) % source.point_step;
        ASSERT_GE(inRecord, 36u) << "byte " << b;
        ASSERT_LT(inRecord, 40u) << "byte " << b;  // the label: bytes 36..39
      }
  } else if (mode == 0) {
    // Ascii: the header and the lines of unchanged points as they were.
    EXPECT_EQ(now.substr(0, now.find("DATA")), original.substr(0, original.find("DATA")));
    EXPECT_EQ(std::count(now.begin(), now.end(), '\n'),
              std::count(original.begin(), original.end(), '\n'));
  }
  auto reread = core::readCloud(path);
  ASSERT_TRUE(reread.ok()) << reread.error().message();
  EXPECT_EQ(reread.value().cloud.labels(), cloud.labels());
  EXPECT_EQ(reread.value().info.height, 15u);
  EXPECT_EQ(reread.value().info.encoding, loaded.value().info.encoding);
}

INSTANTIATE_TEST_SUITE_P(Encodings, OrganizedPcd, ::testing::Values(0, 1, 2), [](const auto& p) {
  return std::string(p.param == 0 ? "ascii" : p.param == 1 ? "binary" : "binary_compressed");
});

TEST(LabelsInPlace, BigEndianPlyKeepsItsByteOrder) {
  TempDir dir;
  const std::string path = dir.file("be.ply");
  std::string bytes =
      "ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nproperty ushort label\nend_header\n";
  auto be = [](auto v) {
    char b[sizeof(v)];
    std::memcpy(b, &v, sizeof(v));
    std::reverse(b, b + sizeof(v));
    return std::string(b, sizeof(v));
  };
  for (int i = 0; i < 3; ++i)
    bytes += be(0.1f * float(i)) + be(0.2f) + be(0.3f) + be(uint16_t(1));
  test::writeBytes(path, bytes);
  auto loaded = core::readCloud(path);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message();
  core::LabeledCloud cloud = loaded.value().cloud;
  cloud.labels()[1] = core::kOtherPlant;
  ASSERT_TRUE(core::writeLabelsInPlace(path, cloud).ok());
  const std::string now = test::readBytes(path);
  std::string expected = bytes;
  expected.replace(bytes.size() - 14 - 14 + 12, 2, be(uint16_t(3)));
  EXPECT_EQ(now, expected);
  EXPECT_EQ(core::readCloud(path).value().cloud.labels(), (std::vector<uint32_t>{1, 3, 1}));
}

// An element without properties holds no bytes however many rows it claims: the writer steps
// over it at once (it counted through 2^64 - 1 of them, a hang found by the fuzzing campaign);
// in ascii, where a row is at least its line end, it refuses the claim as the reader does.
TEST(LabelsInPlace, AnElementWithoutPropertiesBeforeTheVerticesIsNoBytes) {
  for (const std::string encoding : {"binary_little_endian", "ascii"}) {
    SCOPED_TRACE(encoding);
    TempDir dir;
    const std::string path = dir.file("empty-element.ply");
    std::string bytes = "ply\nformat " + encoding +
                        " 1.0\nelement camera 18446744073709551615\nelement vertex 2\n"
                        "property float x\nproperty float y\nproperty float z\n"
                        "property uint label\nend_header\n";
    if (encoding == "ascii") {
      bytes += "0 0 0.4 1\n0.01 0 0.4 2\n";
    } else {
      for (int i = 0; i < 2; ++i) {
        const float xyz[3] = {0.01f * float(i), 0.0f, 0.4f};
        const uint32_t label = uint32_t(i + 1);
        bytes.append(reinterpret_cast<const char*>(xyz), sizeof(xyz));
        bytes.append(reinterpret_cast<const char*>(&label), sizeof(label));
      }
    }
    test::writeBytes(path, bytes);
    auto loaded = core::readCloud(path);
    if (encoding == "ascii") {
      // An ascii row is at least its line end: the reader refuses the claim, and so does the
      // writer (it used to count through the rows), leaving the file as it was.
      ASSERT_FALSE(loaded.ok());
      core::LabeledCloud two;
      two.addPoint({0, 0, 0.4f}, {1, 2, 3}, core::kOtherPlant);
      two.addPoint({0.01f, 0, 0.4f}, {1, 2, 3}, core::kPepper);
      const auto st = core::writeLabelsInPlace(path, two);
      ASSERT_FALSE(st.ok());
      EXPECT_EQ(st.error().message(), loaded.error().message());
      EXPECT_EQ(test::readBytes(path), bytes);
      continue;
    }
    ASSERT_TRUE(loaded.ok()) << loaded.error().message();
    core::LabeledCloud cloud = loaded.value().cloud;
    cloud.labels() = {core::kOtherPlant, core::kPepper};
    ASSERT_TRUE(core::writeLabelsInPlace(path, cloud).ok());
    EXPECT_EQ(core::readCloud(path).value().cloud.labels(),
              (std::vector<uint32_t>{core::kOtherPlant, core::kPepper}));
  }
}

TEST(LabelsInPlace, RefusesWhatTheFileCannotHoldAndChangesNothing) {
  TempDir dir;
  // A uchar label field cannot hold 300.
  const std::string small = dir.file("small.ply");
  test::writeBytes(small,
                   "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
                   "property float z\nproperty uchar label\nend_header\n0 0 0 1\n1 0 0 2\n");
  core::ReadOptions lax;
  lax.validateLabels = false;
  auto loaded = core::readCloud(small, lax);
  ASSERT_TRUE(loaded.ok());
  core::LabeledCloud cloud = loaded.value().cloud;
  cloud.labels()[0] = 300;
  const std::string before = test::readBytes(small);
  auto st = core::writeLabelsInPlace(small, cloud);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().kind, core::ErrorKind::Unsupported);
  EXPECT_NE(st.error().reason.find("uchar"), std::string::npos) << st.error().reason;
  EXPECT_NE(st.error().reason.find("300"), std::string::npos) << st.error().reason;
  EXPECT_EQ(test::readBytes(small), before);

  // The file changed on disk since it was read: a point moved.
  cloud.labels()[0] = 2;
  test::writeBytes(small,
                   "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\n"
                   "property float y\nproperty float z\nproperty uchar label\n"
                   "end_header\n0 0 0 1\n1 0.5 0 2\n");
  const std::string moved = test::readBytes(small);
  st = core::writeLabelsInPlace(small, cloud);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().kind, core::ErrorKind::Invalid);
  EXPECT_NE(st.error().reason.find("changed"), std::string::npos) << st.error().reason;
  EXPECT_EQ(test::readBytes(small), moved);

  // No label field, and normals our writer would drop.
  const std::string normals = dir.file("normals.ply");
  test::writeBytes(normals,
                   "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                   "property float z\nproperty float nx\nend_header\n0 0 0 1\n");
  auto n = core::readCloud(normals);
  ASSERT_TRUE(n.ok());
  st = core::writeLabelsInPlace(normals, n.value().cloud);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().kind, core::ErrorKind::Unsupported);
  EXPECT_NE(st.error().reason.find("'nx'"), std::string::npos) << st.error().reason;

  // A text cloud without a class column goes to a sidecar.
  const std::string text = dir.file("c.xyz");
  test::writeBytes(text, "0 0 0 1 2 3\n");
  st = core::writeLabelsInPlace(text, core::readCloud(text).value().cloud);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().kind, core::ErrorKind::Unsupported);
  EXPECT_NE(st.error().reason.find("class column"), std::string::npos) << st.error().reason;
}

TEST(LabelsInPlace, ATextCloudWithAClassColumnKeepsEveryOtherByte) {
  TempDir dir;
  // CloudCompare's ascii export: a //X header, commas, many decimals, a scalar field after the
  // class, a comment line and a NaN point (dropped on reading, kept as it is).
  const std::string path = dir.file("scan.txt");
  const std::string before =
      "//X,Y,Z,R,G,B,Classification,Intensity\n"
      "352104.123456789,6012345.987654321,12.5,10,20,30,2.000000,0.25\n"
      "# a comment\n"
      "nan,nan,nan,0,0,0,3.000000,0\n"
      "352104.2,6012346.0,12.75,40,50,60,3.000000,0.5\n"
      "352104.3,6012346.5,13.0,70,80,90,0.000000,0.75\n";
  test::writeBytes(path, before);
  auto loaded = core::readCloud(path);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message();
  core::LabeledCloud cloud = loaded.value().cloud;
  ASSERT_EQ(cloud.size(), 3u);
  cloud.labels() = {2, 1, 3};
  ASSERT_TRUE(core::writeLabelsInPlace(path, cloud).ok());
  const std::string expected =
      "//X,Y,Z,R,G,B,Classification,Intensity\n"
      "352104.123456789,6012345.987654321,12.5,10,20,30,2.000000,0.25\n"
      "# a comment\n"
      "nan,nan,nan,0,0,0,3.000000,0\n"
      "352104.2,6012346.0,12.75,40,50,60,1.000000,0.5\n"
      "352104.3,6012346.5,13.0,70,80,90,3.000000,0.75\n";
  EXPECT_EQ(test::readBytes(path), expected);
  auto reread = core::readCloud(path);
  ASSERT_TRUE(reread.ok());
  EXPECT_EQ(reread.value().cloud.labels(), cloud.labels());

  // A cloud read in millimetres as metres (scale 0.001): told the scale, it still saves in
  // place; not told, the coordinates do not match and nothing is written.
  core::ReadOptions scaled;
  scaled.scale = 0.001;
  auto mm = core::readCloud(path, scaled);
  ASSERT_TRUE(mm.ok());
  core::LabeledCloud metres = mm.value().cloud;
  metres.labels() = {3, 3, 3};
  auto refused = core::writeLabelsInPlace(path, metres);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().kind, core::ErrorKind::Invalid);
  EXPECT_EQ(test::readBytes(path), expected);
  ASSERT_TRUE(core::writeLabelsInPlace(path, metres, 0.001).ok());
  EXPECT_EQ(core::readCloud(path).value().cloud.labels(), metres.labels());
}

TEST(LabelsInPlace, AFileWithoutLabelsGetsALabelFieldWhenNothingElseIsLost) {
  TempDir dir;
  const std::string path = dir.file("plain.ply");
  test::writeBytes(path,
                   "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                   "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar "
                   "blue\nend_header\n0 0 0 1 2 3\n1 0 0 4 5 6\n0 1 0 7 8 9\n");
  auto loaded = core::readCloud(path);
  ASSERT_TRUE(loaded.ok());
  core::LabeledCloud cloud = loaded.value().cloud;
  cloud.labels() = {1, 2, 3};
  ASSERT_TRUE(core::writeLabelsInPlace(path, cloud).ok());
  auto reread = core::readCloud(path);
  ASSERT_TRUE(reread.ok());
  EXPECT_TRUE(test::cloudsEqual(reread.value().cloud, cloud));
  EXPECT_EQ(reread.value().info.labelField, "label");
  EXPECT_EQ(reread.value().info.encoding, "ascii");
}

}  // namespace
