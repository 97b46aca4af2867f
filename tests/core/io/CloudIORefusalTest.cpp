// Guards against a reader that accepts a damaged header or body, or refuses it with the wrong
// reason: each header field of a valid PCD and PLY file is mutated on its own (sizes, counts,
// types, widths, list types, encodings) and the specific refusal is asserted, so every refusal
// branch of the readers in core/src/io is reached by a test.

#include <gtest/gtest.h>

#include <sys/stat.h>

#include <cstring>
#include <string>
#include <vector>

#include "TestSupport.h"
#include "peduncle/core/detector/Model.h"
#include "peduncle/core/io/CloudIO.h"
#include "peduncle/core/io/Dataset.h"
#include "peduncle/core/io/LabelSidecar.h"

using namespace peduncle;
using peduncle::test::TempDir;

namespace {

struct Mutation {
  const char* what;
  std::string from, to;  ///< replaced once in the valid file ("" from: prepend `to`)
  std::string reason;    ///< expected in the refusal
};

/// Applies each mutation to `valid` (which must load), writes it as `name` and expects a Format
/// refusal that names the file and contains the mutation's reason.
void expectRefusals(const std::string& name, const std::string& valid,
                    const std::vector<Mutation>& mutations) {
  TempDir dir;
  const std::string path = dir.file(name);
  test::writeBytes(path, valid);
  auto ok = core::readCloud(path);
  ASSERT_TRUE(ok.ok()) << "the unmutated file must load: " << ok.error().message();
  ASSERT_EQ(ok.value().cloud.size(), 2u);
  for (const auto& m : mutations) {
    std::string bytes = valid;
    if (m.from.empty()) {
      bytes = m.to + bytes;
    } else {
      const auto at = bytes.find(m.from);
      ASSERT_NE(at, std::string::npos) << m.what << ": '" << m.from << "' not in the file";
      bytes.replace(at, m.from.size(), m.to);
    }
    test::writeBytes(path, bytes);
    auto r = core::readCloud(path);
    ASSERT_FALSE(r.ok()) << m.what << ": accepted";
    EXPECT_EQ(r.error().kind, core::ErrorKind::Format) << m.what << ": " << r.error().message();
    EXPECT_EQ(r.error().file, path) << m.what;
    EXPECT_NE(r.error().reason.find(m.reason), std::string::npos)
        << m.what << ": expected '" << m.reason << "' in: " << r.error().reason;
  }
}

std::string repeat(const std::string& s, int n) {
  std::string out;
  for (int i = 0; i < n; ++i)
    out += s;
  return out;
}

const std::string kPcdHeader =
    "VERSION 0.7\nFIELDS x y z rgb label\nSIZE 4 4 4 4 4\nTYPE F F F U U\nCOUNT 1 1 1 1 1\n"
    "WIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\n";
const std::string kPcdAscii = kPcdHeader + "DATA ascii\n0 0 0.4 16711680 1\n0.01 0 0.4 65280 2\n";

TEST(CloudIORefusals, PcdHeaderFieldByField) {
  expectRefusals(
      "m.pcd", kPcdAscii,
      {
          {"SIZE short", "SIZE 4 4 4 4 4", "SIZE 4 4 4 4",
           "FIELDS, SIZE and TYPE list different numbers of entries (5, 4, 5)"},
          {"TYPE short", "TYPE F F F U U", "TYPE F F F U",
           "FIELDS, SIZE and TYPE list different numbers of entries (5, 5, 4)"},
          {"COUNT short", "COUNT 1 1 1 1 1", "COUNT 1 1 1 1", "COUNT lists 4 entries for 5 fields"},
          {"COUNT zero", "COUNT 1 1 1 1 1", "COUNT 1 1 1 1 0", "field 'label' has a bad COUNT '0'"},
          {"COUNT word", "COUNT 1 1 1 1 1", "COUNT 1 one 1 1 1", "field 'y' has a bad COUNT 'one'"},
          {"SIZE 3 unsigned", "SIZE 4 4 4 4 4", "SIZE 4 4 4 4 3",
           "field 'label' has an unsupported type U3"},
          {"SIZE 2 float", "SIZE 4 4 4 4 4", "SIZE 2 4 4 4 4",
           "field 'x' has an unsupported type F2"},
          {"TYPE unknown", "TYPE F F F U U", "TYPE F F Q U U",
           "field 'z' has an unsupported type Q4"},
          {"TYPE two letters", "TYPE F F F U U", "TYPE F F F UU U",
           "field 'rgb' has an unsupported type UU4"},
          {"SIZE word", "SIZE 4 4 4 4 4", "SIZE 4 four 4 4 4",
           "field 'y' has an unsupported type Ffour"},
          {"packed colour 2 bytes", "SIZE 4 4 4 4 4", "SIZE 4 4 4 2 4",
           "packed colour field 'rgb' is not 4 bytes"},
          {"WIDTH word", "WIDTH 2", "WIDTH two", "malformed WIDTH (header line 6)"},
          {"WIDTH two values", "WIDTH 2", "WIDTH 2 1", "malformed WIDTH (header line 6)"},
          {"HEIGHT negative", "HEIGHT 1", "HEIGHT -1", "malformed HEIGHT (header line 7)"},
          {"POINTS word", "POINTS 2", "POINTS 2x", "malformed POINTS (header line 9)"},
          {"WIDTH x HEIGHT != POINTS", "HEIGHT 1", "HEIGHT 2",
           "WIDTH x HEIGHT (2 x 2) does not equal POINTS (2)"},
          {"WIDTH x HEIGHT overflows", "WIDTH 2\nHEIGHT 1", "WIDTH 4294967296\nHEIGHT 4294967296",
           "WIDTH x HEIGHT overflows"},
          {"more points than supported", "WIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2",
           "WIDTH 5000000000\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 5000000000",
           "declares 5000000000 points, more than supported"},
          {"VIEWPOINT six numbers", "VIEWPOINT 0 0 0 1 0 0 0", "VIEWPOINT 0 0 0 1 0 0",
           "VIEWPOINT needs 7 numbers (header line 8)"},
          {"VIEWPOINT word", "VIEWPOINT 0 0 0 1 0 0 0", "VIEWPOINT 0 0 0 one 0 0 0",
           "malformed VIEWPOINT (header line 8)"},
          {"DATA without encoding", "DATA ascii", "DATA", "malformed DATA line (header line 10)"},
          {"DATA unknown encoding", "DATA ascii", "DATA zip",
           "unknown PCD DATA encoding 'zip' (header line 10)"},
          {"no x field", "FIELDS x y z", "FIELDS u y z", "the PCD file has no x, y and z fields"},
          {"unknown keyword", "WIDTH 2", "SCALE 2\nWIDTH 2",
           "unknown PCD header keyword 'SCALE' (header line 6)"},
          {"keyword before FIELDS", "FIELDS x", "SCALE 1\nFIELDS x",
           "not a PCD file (unexpected first header line 'SCALE')"},
          {"no FIELDS", "FIELDS x y z rgb label\n", "", "PCD header has no FIELDS"},
          {"no DATA line", "DATA ascii\n0 0 0.4 16711680 1\n0.01 0 0.4 65280 2\n", "",
           "PCD header ends before its DATA line (file is truncated)"},
          {"header of 300 lines", "", repeat("VERSION 0.7\n", 300),
           "no DATA line in the first 256 lines; not a PCD file"},
          {"binary in the header", "HEIGHT 1", std::string("HEIGHT 1\0", 9),
           "PCD header line 7 holds binary data; not a PCD file"},
          {"body value", "0.01 0 0.4", "0.01 zero 0.4", "body line 2: 'zero' is not a number"},
          {"body packed colour", "16711680", "red", "body line 1: 'red' is not a number"},
          {"body too short", "WIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2",
           "WIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3",
           "the header declares 3 points but the ascii body ends after 2"},
          {"label not an integer", "65280 2", "65280 2.5",
           "label of point 2 is 2.5, not a non-negative integer class id"},
      });
}

TEST(CloudIORefusals, PcdCompressedBodyFieldByField) {
  TempDir dir;
  core::WriteOptions compressed;
  compressed.pcdEncoding = core::PcdEncoding::BinaryCompressed;
  ASSERT_TRUE(core::writeCloud(dir.file("c.pcd"), test::makeCloud(50, false), compressed).ok());
  const std::string bytes = test::readBytes(dir.file("c.pcd"));
  const std::size_t body = bytes.find("DATA binary_compressed\n") + 23;
  ASSERT_LT(body, bytes.size());
  uint32_t compressedSize = 0, rawSize = 0;
  std::memcpy(&compressedSize, bytes.data() + body, 4);
  std::memcpy(&rawSize, bytes.data() + body + 4, 4);
  ASSERT_EQ(rawSize, 50u * 20u);  // x y z rgb label, 4 bytes each
  auto refused = [&](const std::string& damaged, const std::string& reason) {
    test::writeBytes(dir.file("d.pcd"), damaged);
    auto r = core::readCloud(dir.file("d.pcd"));
    ASSERT_FALSE(r.ok()) << reason;
    EXPECT_EQ(r.error().kind, core::ErrorKind::Format);
    EXPECT_NE(r.error().reason.find(reason), std::string::npos) << r.error().reason;
  };
  refused(bytes.substr(0, body + 5), "truncated binary_compressed body: no size words");
  std::string words = bytes;
  const uint32_t tooMany = compressedSize + 1000;
  std::memcpy(&words[body], &tooMany, 4);
  refused(words, " compressed bytes declared but only ");
  words = bytes;
  const uint32_t wrongRaw = rawSize - 20;
  std::memcpy(&words[body + 4], &wrongRaw, 4);
  refused(words,
          "binary_compressed body holds 980 bytes uncompressed, but the header's 50 "
          "points need 1,000");
}

const std::string kPlyHeader =
    "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
    "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
    "property uint label\nend_header\n";
const std::string kPlyAscii = kPlyHeader + "0 0 0.4 255 0 0 1\n0.01 0 0.4 0 255 0 2\n";

TEST(CloudIORefusals, PlyHeaderFieldByField) {
  expectRefusals(
      "m.ply", kPlyAscii,
      {
          {"first line not ply", "ply\nformat ascii 1.0\n", "ply\rformat ascii 1.0\n",
           "not a PLY file (the first line is not 'ply')"},
          {"format without version", "format ascii 1.0", "format ascii",
           "malformed format line (header line 2)"},
          {"unknown format", "format ascii 1.0", "format utf8 1.0",
           "unknown PLY format 'utf8' (header line 2)"},
          {"no format line", "format ascii 1.0\n", "", "PLY header has no format line"},
          {"element without count", "element vertex 2", "element vertex",
           "malformed element line 'element vertex' (header line 3)"},
          {"element count word", "element vertex 2", "element vertex two",
           "malformed element line 'element vertex two' (header line 3)"},
          {"property before element", "element vertex 2\n", "property float w\nelement vertex 2\n",
           "property before any element (header line 3)"},
          {"unknown property type", "property float y", "property quad y",
           "unknown property type 'quad' (header line 5)"},
          {"property without name", "property float y", "property float",
           "malformed property line 'property float' (header line 5)"},
          {"list with a float count", "end_header", "property list float int idx\nend_header",
           "unknown list property types in 'property list float int idx' (header line 11)"},
          {"list with an unknown item type", "end_header",
           "property list uchar blob idx\nend_header",
           "unknown list property types in 'property list uchar blob idx'"},
          {"label is a list", "property uint label", "property list uchar uint label",
           "vertex property 'label' is a list"},
          {"unknown keyword", "end_header", "material shiny\nend_header",
           "unknown PLY header keyword 'material' (header line 11)"},
          {"binary in the header", "property float z", std::string("property float z\0", 17),
           "PLY header line 6 holds binary data"},
          {"no end_header", "end_header\n0 0 0.4 255 0 0 1\n0.01 0 0.4 0 255 0 2\n", "",
           "PLY header ends before end_header (file is truncated)"},
          {"header over 1 MiB", "end_header", repeat("comment padding\n", 70000) + "end_header",
           "PLY header has no end_header within the first 1 MiB"},
          {"no vertex element", "element vertex 2", "element point 2",
           "the PLY header declares no vertex element"},
          {"no z", "property float z", "property float w",
           "the vertex element has no x, y and z properties"},
          {"packed colour 2 bytes",
           "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uint label\n"
           "end_header\n0 0 0.4 255 0 0 1\n0.01 0 0.4 0 255 0 2",
           "property ushort rgb\nproperty uint label\nend_header\n0 0 0.4 255 1\n0.01 0 0.4 0 2",
           "packed colour property 'rgb' is not 4 bytes"},
          {"body value", "0.01 0 0.4", "0.01 zero 0.4", "body line 2: 'zero' is not a number"},
          {"body too short", "element vertex 2", "element vertex 3",
           "the header declares 3 vertex rows but the body ends after 2"},
          {"label not an integer", "0 255 0 2", "0 255 0 2.5",
           "label of point 2 is 2.5, not a non-negative integer class id"},
      });
}

// List properties in an element before the vertices (faces first, as some exporters write).
TEST(CloudIORefusals, PlyListRows) {
  TempDir dir;
  const std::string head =
      "ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int vertex_indices\n"
      "element vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  test::writeBytes(dir.file("ok.ply"), head + "3 0 0 0\n0 0 0.4\n");
  ASSERT_TRUE(core::readCloud(dir.file("ok.ply")).ok());
  for (const char* count : {"-1", "1.5"}) {
    test::writeBytes(dir.file("l.ply"), head + count + " 0 0 0\n0 0 0.4\n");
    auto r = core::readCloud(dir.file("l.ply"));
    ASSERT_FALSE(r.ok()) << count;
    EXPECT_NE(r.error().reason.find("body line 1: bad list length"), std::string::npos)
        << r.error().reason;
  }
  std::string binary =
      "ply\nformat binary_little_endian 1.0\nelement face 1\n"
      "property list uchar int vertex_indices\nelement vertex 1\nproperty float x\n"
      "property float y\nproperty float z\nend_header\n";
  binary += std::string("\x03", 1) + std::string(12, '\0') + std::string(12, '\0');
  test::writeBytes(dir.file("b.ply"), binary);
  ASSERT_TRUE(core::readCloud(dir.file("b.ply")).ok());
  test::writeBytes(dir.file("cut.ply"), binary.substr(0, binary.size() - 12 - 5));
  auto r = core::readCloud(dir.file("cut.ply"));
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().reason.find("truncated binary body: the data ends inside face row 0 of 1"),
            std::string::npos)
      << r.error().reason;
}

TEST(CloudIORefusals, TextRefusals) {
  TempDir dir;
  test::writeBytes(dir.file("h.xyz"), "a b c\n0 0 1\n");
  auto header = core::readCloud(dir.file("h.xyz"));
  ASSERT_FALSE(header.ok());
  EXPECT_NE(header.error().reason.find("line 1: the header line names no x, y and z columns"),
            std::string::npos)
      << header.error().reason;
  test::writeBytes(dir.file("c.xyz"), "# only a comment\n\n");
  auto none = core::readCloud(dir.file("c.xyz"));
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.error().reason.find("the file holds no points"), std::string::npos)
      << none.error().reason;
  test::writeBytes(dir.file("l.xyz"), "x y z label\n0 0 1 1\n0 0 2 0.5\n");
  auto label = core::readCloud(dir.file("l.xyz"));
  ASSERT_FALSE(label.ok());
  EXPECT_NE(label.error().reason.find("label of point 2 is 0.5"), std::string::npos)
      << label.error().reason;
}

TEST(CloudIORefusals, FormatDetection) {
  TempDir dir;
  test::writeBytes(dir.file("t.ply"), "solid cube\n");
  auto ply = core::readCloud(dir.file("t.ply"));
  ASSERT_FALSE(ply.ok());
  EXPECT_NE(ply.error().reason.find("not a PLY file (no 'ply' magic line)"), std::string::npos);
  test::writeBytes(dir.file("t.pcd"), "# only\nPOINTS 3\n");
  auto pcd = core::readCloud(dir.file("t.pcd"));
  ASSERT_FALSE(pcd.ok());
  EXPECT_NE(pcd.error().reason.find("not a PCD file (no VERSION or FIELDS header)"),
            std::string::npos);
}

// The dataset manifest reader: each refusal, with its kind.
TEST(CloudIORefusals, ManifestFieldByField) {
  TempDir dir;
  const std::string path = dir.file("manifest.json");
  const std::string clouds =
      R"("clouds": [{"id": "a", "path": "a.ply", "colour": "red"}, {"id": "b", "path": "b.ply"}])";
  struct Case {
    std::string text, reason;
    core::ErrorKind kind;
  };
  const std::vector<Case> cases = {
      {"", "the manifest is empty", core::ErrorKind::Format},
      {"{\"version\": 1,", "the manifest is not valid JSON", core::ErrorKind::Format},
      {"{\"version\": 2, " + clouds + "}", "manifest version 2 is not supported (1)",
       core::ErrorKind::Unsupported},
      {"{\"version\": \"one\", " + clouds + "}", "manifest: missing or bad field in version",
       core::ErrorKind::Format},
      {"{\"version\": 1}", "manifest: missing or bad field in clouds", core::ErrorKind::Format},
      {R"({"version": 1, "clouds": [{"id": "a"}]})", "manifest: missing or bad field in cloud 'a'",
       core::ErrorKind::Format},
      {R"({"version": 1, "clouds": [{"id": "", "path": "x.ply"}]})", "a cloud has an empty id",
       core::ErrorKind::Invalid},
      {R"({"version": 1, "clouds": [{"id": "a", "path": "x.ply"}, {"id": "a", "path": "y.ply"}]})",
       "duplicate cloud id 'a'", core::ErrorKind::Invalid},
      {R"({"version": 1, "clouds": [{"id": "a", "path": "x.ply", "colour": "blue"}]})",
       "cloud 'a' has colour 'blue' (expected red, green or mixed)", core::ErrorKind::Invalid},
      {"{\"version\": 1, " + clouds + R"(, "splits": {"s": {"train": ["a"], "test": ["c"]}}})",
       "split 's' names unknown cloud 'c'", core::ErrorKind::Invalid},
      {"{\"version\": 1, " + clouds + R"(, "splits": {"s": {"train": ["a"], "test": ["a"]}}})",
       "split 's' has cloud 'a' in both train and test", core::ErrorKind::Invalid},
  };
  for (const auto& c : cases) {
    test::writeBytes(path, c.text);
    auto r = core::loadManifest(path, false);
    ASSERT_FALSE(r.ok()) << c.text;
    EXPECT_EQ(r.error().kind, c.kind) << r.error().message();
    EXPECT_EQ(r.error().file, path);
    EXPECT_NE(r.error().reason.find(c.reason), std::string::npos)
        << "expected '" << c.reason << "' in: " << r.error().reason;
  }
  // The valid one loads; with file checks it names the missing cloud file; then the subsets.
  const std::string good =
      "{\"version\": 1, " + clouds + R"(, "splits": {"s": {"train": ["a"], "test": ["b"]}}})";
  test::writeBytes(path, good);
  auto ok = core::loadManifest(path, false);
  ASSERT_TRUE(ok.ok()) << ok.error().message();
  auto missing = core::loadManifest(path, true);
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().kind, core::ErrorKind::Io);
  EXPECT_NE(missing.error().reason.find("cloud 'a': file 'a.ply' is missing"), std::string::npos)
      << missing.error().reason;
  auto noSplit = ok.value().subset("t", "train");
  ASSERT_FALSE(noSplit.ok());
  EXPECT_NE(noSplit.error().reason.find("unknown split 't' (the manifest has: s)"),
            std::string::npos)
      << noSplit.error().reason;
  auto noSubset = ok.value().subset("s", "validation");
  ASSERT_FALSE(noSubset.ok());
  EXPECT_NE(noSubset.error().reason.find("unknown subset 'validation' (train or test)"),
            std::string::npos);
  auto gone = core::loadManifest(dir.file("none.json"));
  ASSERT_FALSE(gone.ok());
  EXPECT_EQ(gone.error().kind, core::ErrorKind::Io);
}

// A path that exists but is neither a file nor a folder (a FIFO): every reader refuses it at
// once instead of waiting for a writer.
TEST(CloudIORefusals, NotARegularFile) {
  TempDir dir;
  const std::string fifo = dir.file("pipe.ply");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  auto cloud = core::readCloud(fifo);
  ASSERT_FALSE(cloud.ok());
  EXPECT_EQ(cloud.error().kind, core::ErrorKind::Io);
  EXPECT_NE(cloud.error().reason.find("is not a regular file"), std::string::npos)
      << cloud.error().reason;
  auto sidecar = core::readSidecar(fifo);
  ASSERT_FALSE(sidecar.ok());
  EXPECT_EQ(sidecar.error().kind, core::ErrorKind::Io);
  EXPECT_NE(sidecar.error().reason.find("not a regular file"), std::string::npos)
      << sidecar.error().reason;
  auto manifest = core::loadManifest(fifo);
  ASSERT_FALSE(manifest.ok());
  EXPECT_EQ(manifest.error().kind, core::ErrorKind::Io);
  EXPECT_NE(manifest.error().reason.find("is not a regular file"), std::string::npos)
      << manifest.error().reason;
  auto model = core::Model::load(fifo);
  ASSERT_FALSE(model.ok());
  EXPECT_EQ(model.error().kind, core::ErrorKind::Io);
  EXPECT_NE(model.error().reason.find("is not a regular file"), std::string::npos)
      << model.error().reason;
}

// Refusals of the builder on the binary paths, a cloud of no points, an empty sidecar.
TEST(CloudIORefusals, BinaryLabelsEmptyCloudsAndEmptySidecars) {
  TempDir dir;
  float labelValue = 2.5f;
  std::string pcd =
      "VERSION 0.7\nFIELDS x y z label\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\nWIDTH 1\n"
      "HEIGHT 1\nPOINTS 1\nDATA binary\n";
  const float row[4] = {0.0f, 0.0f, 0.4f, labelValue};
  pcd.append(reinterpret_cast<const char*>(row), sizeof(row));
  test::writeBytes(dir.file("b.pcd"), pcd);
  auto r = core::readCloud(dir.file("b.pcd"));
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().reason.find("label of point 1 is 2.5, not a non-negative integer"),
            std::string::npos)
      << r.error().reason;

  std::string ply =
      "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\n"
      "property float y\nproperty float z\nproperty float label\nend_header\n";
  ply.append(reinterpret_cast<const char*>(row), sizeof(row));
  test::writeBytes(dir.file("b.ply"), ply);
  r = core::readCloud(dir.file("b.ply"));
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().reason.find("label of point 1 is 2.5"), std::string::npos)
      << r.error().reason;

  test::writeBytes(dir.file("p.ply"),
                   "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                   "property float z\nproperty uint rgb\nproperty float label\nend_header\n"
                   "0 0 0.4 16711680 -3\n");
  r = core::readCloud(dir.file("p.ply"));
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().reason.find("label of point 1 is -3"), std::string::npos) << r.error().reason;

  test::writeBytes(dir.file("none.pcd"),
                   "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 0\n"
                   "HEIGHT 1\nPOINTS 0\nDATA ascii\n");
  r = core::readCloud(dir.file("none.pcd"));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, core::ErrorKind::Format);
  EXPECT_NE(r.error().reason.find("the cloud has no points"), std::string::npos)
      << r.error().reason;

  test::writeBytes(dir.file("empty.labels"), "");
  auto sidecar = core::readSidecar(dir.file("empty.labels"));
  ASSERT_FALSE(sidecar.ok());
  EXPECT_EQ(sidecar.error().kind, core::ErrorKind::Format);
  EXPECT_NE(sidecar.error().reason.find("not a label sidecar: the file is empty"),
            std::string::npos);
  auto badSource = core::writeSidecar(dir.file("s.labels"), test::makeCloud(3, false), "a\nb.ply");
  ASSERT_FALSE(badSource.ok());
  EXPECT_EQ(badSource.error().kind, core::ErrorKind::Invalid);
  EXPECT_NE(badSource.error().reason.find("the source path contains a line break"),
            std::string::npos);
}

}  // namespace
