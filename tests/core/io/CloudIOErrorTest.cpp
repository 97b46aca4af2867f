// Bad input: every failure is an error value that names the file and the reason; no crash,
// no exception, no hang.

#include <gtest/gtest.h>

#include <random>

#include "TestSupport.h"
#include "peduncle/core/io/CloudIO.h"

using namespace peduncle;
using peduncle::test::TempDir;

namespace {

/// Reads `path` and expects an error naming the file and containing `reason`.
void expectError(const std::string& path, const std::string& reason,
                 const core::ReadOptions& options = {}) {
  auto r = core::readCloud(path, options);
  ASSERT_FALSE(r.ok()) << path << " was accepted";
  EXPECT_EQ(r.error().file, path);
  EXPECT_NE(r.error().message().find(path), std::string::npos) << r.error().message();
  EXPECT_NE(r.error().reason.find(reason), std::string::npos)
      << "expected '" << reason << "' in: " << r.error().reason;
}

TEST(CloudIOErrors, MissingFile) {
  TempDir dir;
  expectError(dir.file("nope.ply"), "no such file");
}

TEST(CloudIOErrors, Directory) {
  TempDir dir;
  expectError(dir.path().string(), "directory");
}

TEST(CloudIOErrors, EmptyFile) {
  TempDir dir;
  for (const char* name : {"e.ply", "e.pcd", "e.xyz"}) {
    test::writeBytes(dir.file(name), "");
    expectError(dir.file(name), "empty");
  }
}

TEST(CloudIOErrors, UnknownFormat) {
  TempDir dir;
  test::writeBytes(dir.file("cloud.las"), "LASF\x01\x02 some binary");
  expectError(dir.file("cloud.las"), "unknown cloud format");
}

TEST(CloudIOErrors, RandomBytes) {
  TempDir dir;
  std::mt19937 rng(3);
  std::string junk(4096, '\0');
  for (auto& c : junk)
    c = static_cast<char>(rng());
  test::writeBytes(dir.file("junk.ply"), junk);
  expectError(dir.file("junk.ply"), "not a PLY file");
  test::writeBytes(dir.file("junk.pcd"), junk);
  expectError(dir.file("junk.pcd"), "not a PCD file");
  test::writeBytes(dir.file("junk.xyz"), junk);
  expectError(dir.file("junk.xyz"), "binary data");
  test::writeBytes(dir.file("junk.bin"), junk);
  expectError(dir.file("junk.bin"), "unknown cloud format");
}

TEST(CloudIOErrors, TruncatedBinaryPlyBody) {
  TempDir dir;
  ASSERT_TRUE(core::writeCloud(dir.file("full.ply"), test::makeCloud(1000, false)).ok());
  std::string bytes = test::readBytes(dir.file("full.ply"));
  test::writeBytes(dir.file("cut.ply"), bytes.substr(0, bytes.size() - 100));
  expectError(dir.file("cut.ply"), "truncated binary body");
}

TEST(CloudIOErrors, PlyHeaderClaimsMorePointsThanTheBodyHolds) {
  TempDir dir;
  ASSERT_TRUE(core::writeCloud(dir.file("full.ply"), test::makeCloud(100, false)).ok());
  std::string bytes = test::readBytes(dir.file("full.ply"));
  const auto at = bytes.find("element vertex 100");
  ASSERT_NE(at, std::string::npos);
  bytes.replace(at, 18, "element vertex 100000000000");
  test::writeBytes(dir.file("liar.ply"), bytes);
  expectError(dir.file("liar.ply"), "declares 100,000,000,000 vertex rows");

  core::WriteOptions ascii;
  ascii.ascii = true;
  ASSERT_TRUE(core::writeCloud(dir.file("a.ply"), test::makeCloud(100, false), ascii).ok());
  bytes = test::readBytes(dir.file("a.ply"));
  bytes.replace(bytes.find("element vertex 100"), 18, "element vertex 150");
  test::writeBytes(dir.file("liar_ascii.ply"), bytes);
  expectError(dir.file("liar_ascii.ply"), "body ends after 100");
}

TEST(CloudIOErrors, PcdHeaderClaimsMorePointsThanTheBodyHolds) {
  TempDir dir;
  ASSERT_TRUE(core::writeCloud(dir.file("full.pcd"), test::makeCloud(100, false)).ok());
  std::string bytes = test::readBytes(dir.file("full.pcd"));
  for (const char* key : {"WIDTH 100", "POINTS 100"}) {
    const auto at = bytes.find(key);
    ASSERT_NE(at, std::string::npos);
    bytes.insert(at + std::strlen(key), "0");
  }
  test::writeBytes(dir.file("liar.pcd"), bytes);
  expectError(dir.file("liar.pcd"), "truncated binary body");

  core::WriteOptions compressed;
  compressed.pcdEncoding = core::PcdEncoding::BinaryCompressed;
  ASSERT_TRUE(core::writeCloud(dir.file("c.pcd"), test::makeCloud(100, false), compressed).ok());
  bytes = test::readBytes(dir.file("c.pcd"));
  test::writeBytes(dir.file("cut.pcd"), bytes.substr(0, bytes.size() - 50));
  expectError(dir.file("cut.pcd"), "truncated binary_compressed body");
}

TEST(CloudIOErrors, PcdWidthHeightPointsDisagree) {
  TempDir dir;
  test::writeBytes(dir.file("bad.pcd"),
                   "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\n"
                   "HEIGHT 2\nPOINTS 5\nDATA ascii\n");
  expectError(dir.file("bad.pcd"), "does not equal POINTS");
}

TEST(CloudIOErrors, CorruptCompressedPcd) {
  TempDir dir;
  core::WriteOptions compressed;
  compressed.pcdEncoding = core::PcdEncoding::BinaryCompressed;
  ASSERT_TRUE(core::writeCloud(dir.file("c.pcd"), test::makeCloud(500, false), compressed).ok());
  std::string bytes = test::readBytes(dir.file("c.pcd"));
  const auto body = bytes.find("DATA binary_compressed\n") + 23 + 8;
  for (std::size_t i = body; i < body + 64 && i < bytes.size(); ++i)
    bytes[i] = '\xff';
  test::writeBytes(dir.file("corrupt.pcd"), bytes);
  expectError(dir.file("corrupt.pcd"), "corrupt");
}

TEST(CloudIOErrors, LabelsOutsideTheSchemaAreNamed) {
  TempDir dir;
  auto cloud = test::makeCloud(20, false);
  cloud.labels()[4] = 7;
  cloud.labels()[5] = 7;
  cloud.labels()[6] = 12;
  for (const char* ext : {".ply", ".pcd", ".xyz"}) {
    const std::string path = dir.file(std::string("foreign") + ext);
    ASSERT_TRUE(core::writeCloud(path, cloud).ok());
    expectError(path, "label values outside the label schema: 7 (2 points), 12 (1 point)");
    const auto refused = core::readCloud(path);
    ASSERT_FALSE(refused.ok());
    EXPECT_EQ(refused.error().kind, core::ErrorKind::Format);
    EXPECT_EQ(refused.error().remedy, core::ErrorRemedy::RemapLabels);
    EXPECT_EQ(refused.error().message().find("--"), std::string::npos) << refused.error().message();
    // Without validation (convert, info) the ids come through unchanged.
    core::ReadOptions lenient;
    lenient.validateLabels = false;
    auto r = core::readCloud(path, lenient);
    ASSERT_TRUE(r.ok()) << r.error().message();
    EXPECT_EQ(r.value().cloud.labels()[6], 12u);
  }
}

TEST(CloudIOErrors, NonIntegerLabel) {
  TempDir dir;
  test::writeBytes(dir.file("f.xyz"), "0 0 1 10 20 30 1\n0 1 1 10 20 30 2.5\n");
  expectError(dir.file("f.xyz"), "is 2.5, not a non-negative integer");
  test::writeBytes(dir.file("n.xyz"), "0 0 1 10 20 30 -1\n");
  expectError(dir.file("n.xyz"), "is -1, not a non-negative integer");
}

TEST(CloudIOErrors, MalformedTextLines) {
  TempDir dir;
  test::writeBytes(dir.file("cols.xyz"), "0 0 1 10 20 30\n0 0 1 10 20\n");
  expectError(dir.file("cols.xyz"), "line 2: 5 columns where earlier lines have 6");
  test::writeBytes(dir.file("word.xyz"), "0 0 1 10 20 30\n0 zero 1 10 20 30\n");
  expectError(dir.file("word.xyz"), "line 2: 'zero' is not a number");
  test::writeBytes(dir.file("two.txt"), "1 2\n");
  expectError(dir.file("two.txt"), "fewer than 3 columns");
}

TEST(CloudIOErrors, AllPointsNonFinite) {
  TempDir dir;
  test::writeBytes(dir.file("nan.xyz"), "nan nan nan 1 2 3\nnan 0 0 1 2 3\n");
  expectError(dir.file("nan.xyz"), "all 2 points have NaN or infinite coordinates");
}

TEST(CloudIOErrors, PlyWithoutCoordinatesOrVertices) {
  TempDir dir;
  test::writeBytes(dir.file("nov.ply"),
                   "ply\nformat ascii 1.0\nelement face 0\n"
                   "property list uchar int vertex_indices\nend_header\n");
  expectError(dir.file("nov.ply"), "no vertex element");
  test::writeBytes(dir.file("noxyz.ply"),
                   "ply\nformat ascii 1.0\nelement vertex 1\n"
                   "property float u\nend_header\n1\n");
  expectError(dir.file("noxyz.ply"), "no x, y and z");
  test::writeBytes(dir.file("nohdr.ply"), "ply\nformat ascii 1.0\nelement vertex 1\n");
  expectError(dir.file("nohdr.ply"), "before end_header");
}

// Cut every file type at many offsets and flip bytes: each read must return (an error or a
// cloud), never crash or throw. Run under the sanitizer build to catch out-of-bounds reads.
// A binary file cut anywhere short of its end must be refused (its header says how much
// follows); a text format cut inside its last number cannot tell, so only no crash is asked.
// The specific refusal of each damaged header field is in CloudIORefusalTest.
TEST(CloudIOErrors, TruncationAndCorruptionNeverCrash) {
  TempDir dir;
  const auto cloud = test::makeCloud(300, true);
  std::vector<std::pair<std::string, core::WriteOptions>> variants;
  core::WriteOptions o;
  variants.push_back({"v.ply", o});
  o.ascii = true;
  variants.push_back({"va.ply", o});
  variants.push_back({"va.pcd", o});
  variants.push_back({"v.xyz", o});
  o.ascii = false;
  variants.push_back({"v.pcd", o});
  o.pcdEncoding = core::PcdEncoding::BinaryCompressed;
  variants.push_back({"vc.pcd", o});
  std::mt19937 rng(11);
  for (const auto& [name, options] : variants) {
    ASSERT_TRUE(core::writeCloud(dir.file(name), cloud, options).ok());
    const std::string bytes = test::readBytes(dir.file(name));
    const std::string cut = dir.file("cut_" + name);
    const bool binary = !options.ascii;
    for (std::size_t len = 0; len < bytes.size(); len += 1 + bytes.size() / 97) {
      test::writeBytes(cut, bytes.substr(0, len));
      auto r = core::readCloud(cut);
      if (!r.ok()) {
        EXPECT_FALSE(r.error().reason.empty());
      } else {
        EXPECT_FALSE(binary) << name << " cut to " << len << " of " << bytes.size()
                             << " bytes was accepted";
        EXPECT_LE(r.value().cloud.size(), cloud.size()) << name;
      }
    }
    // Damage in the header (the first 400 bytes) and anywhere in the file.
    for (int trial = 0; trial < 60; ++trial) {
      std::string damaged = bytes;
      const std::size_t span =
          trial % 2 ? damaged.size() : std::min<std::size_t>(damaged.size(), 400);
      for (int k = 0; k < 4; ++k)
        damaged[rng() % span] = static_cast<char>(rng());
      test::writeBytes(cut, damaged);
      auto r = core::readCloud(cut);
      if (!r.ok()) {
        EXPECT_FALSE(r.error().reason.empty());
      }
    }
  }
}

TEST(CloudIOErrors, KindsSayWhatFailed) {
  TempDir dir;
  auto missing = core::readCloud(dir.file("nope.ply"));
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().kind, core::ErrorKind::Io) << missing.error().message();
  auto folder = core::readCloud(dir.path().string());
  ASSERT_FALSE(folder.ok());
  EXPECT_EQ(folder.error().kind, core::ErrorKind::Io) << folder.error().message();

  // Damaged PLY and PCD files: their contents are not what the format says.
  for (const std::string name : {"full.ply", "full.pcd"}) {
    ASSERT_TRUE(core::writeCloud(dir.file(name), test::makeCloud(1000, false)).ok());
    const std::string bytes = test::readBytes(dir.file(name));
    const std::string cut = dir.file("cut-" + name);
    test::writeBytes(cut, bytes.substr(0, bytes.size() - 100));
    auto r = core::readCloud(cut);
    ASSERT_FALSE(r.ok()) << name;
    EXPECT_EQ(r.error().kind, core::ErrorKind::Format) << r.error().message();
  }
  test::writeBytes(dir.file("junk.ply"), "ply\nformat nonsense 1.0\nend_header\n");
  auto junk = core::readCloud(dir.file("junk.ply"));
  ASSERT_FALSE(junk.ok());
  EXPECT_EQ(junk.error().kind, core::ErrorKind::Format) << junk.error().message();

  auto unwritable =
      core::writeCloud(dir.file("no/such/folder/out.ply"), test::makeCloud(10, false));
  ASSERT_FALSE(unwritable.ok());
  EXPECT_EQ(unwritable.error().kind, core::ErrorKind::Io) << unwritable.error().message();
  auto noFormat = core::writeCloud(dir.file("out.las"), test::makeCloud(10, false));
  ASSERT_FALSE(noFormat.ok());
  EXPECT_EQ(noFormat.error().kind, core::ErrorKind::Invalid) << noFormat.error().message();
}

TEST(CloudIOErrors, CancelledReadIsCancelled) {
  TempDir dir;
  for (const std::string name : {"big.ply", "big.pcd"}) {
    ASSERT_TRUE(core::writeCloud(dir.file(name), test::makeCloud(600000, false)).ok());
    core::Progress cancelled;
    cancelled.cancel();
    auto r = core::readCloud(dir.file(name), {}, &cancelled);
    ASSERT_FALSE(r.ok()) << name;
    EXPECT_TRUE(r.error().isCancelled()) << r.error().message();
    EXPECT_EQ(r.error().file, dir.file(name));
  }
}

}  // namespace
