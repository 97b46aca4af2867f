// Guards against a label sidecar that loses labels or assigns them to a cloud that changed
// (count, checksum), and every refusal of a damaged sidecar.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "TestSupport.h"
#include "ToyPepper.h"
#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/io/LabelSidecar.h"

using namespace peduncle;

namespace {

/// The toy pepper (pepper, peduncle, other plant) with every fifth point unlabelled.
core::LabeledCloud mixedCloud() {
  auto cloud = test::toyPepper(3);
  for (std::size_t i = 0; i < cloud.size(); i += 5)
    cloud.labels()[i] = core::kUnlabelled;
  return cloud;
}

/// Expects an error naming `path` whose message contains every one of `parts`.
void expectError(const core::Error& error, const std::string& path,
                 const std::vector<std::string>& parts) {
  EXPECT_EQ(error.file, path);
  const std::string message = error.message();
  EXPECT_EQ(message.rfind(path + ": ", 0), 0u) << message;
  for (const auto& part : parts)
    EXPECT_NE(message.find(part), std::string::npos) << "'" << part << "' not in: " << message;
}

/// A sidecar for `cloud` made by hand, with `body` as its label lines.
std::string handMade(const core::LabeledCloud& cloud, const std::string& body,
                     const std::string& source = "x.xyz") {
  char checksum[17];
  std::snprintf(checksum, sizeof(checksum), "%016llx",
                static_cast<unsigned long long>(core::positionsChecksum(cloud)));
  return "peduncle-labels 1\npoints " + std::to_string(cloud.size()) + "\nchecksum " + checksum +
         "\nsource " + source + "\nlabels\n" + body;
}

core::LabeledCloud threePoints() {
  core::LabeledCloud c;
  c.addPoint({0, 0, 1}, {1, 2, 3}, 0);
  c.addPoint({0, 1, 1}, {1, 2, 3}, 2);
  c.addPoint({1, 0, 1}, {1, 2, 3}, 3);
  return c;
}

TEST(LabelSidecar, PathAndChecksum) {
  EXPECT_EQ(core::sidecarPath("scan.xyz"), "scan.xyz.labels");
  EXPECT_EQ(core::sidecarPath("/a/b/scan.pcd"), "/a/b/scan.pcd.labels");
  // Standard FNV-1a 64: of nothing, the offset basis; of these six little-endian floats, the
  // value computed independently (Python, struct.pack('<6f', ...)).
  EXPECT_EQ(core::positionsChecksum(core::LabeledCloud()), 0xcbf29ce484222325ull);
  core::LabeledCloud two;
  two.addPoint({1.0f, 2.0f, 3.0f}, {0, 0, 0});
  two.addPoint({-0.5f, 0.25f, 1e-3f}, {0, 0, 0});
  EXPECT_EQ(core::positionsChecksum(two), 0x605949e494e02fe3ull);
  const auto a = threePoints();
  auto b = a;
  b.labels()[0] = 1;
  b.colours()[1] = {9, 9, 9};
  EXPECT_EQ(core::positionsChecksum(a), core::positionsChecksum(b));  // positions only
  b.positions()[2].x() = std::nextafter(1.0f, 2.0f);
  EXPECT_NE(core::positionsChecksum(a), core::positionsChecksum(b));
}

TEST(LabelSidecar, RoundTripKeepsEveryLabel) {
  test::TempDir dir;
  const auto cloud = mixedCloud();
  ASSERT_GT(cloud.size(), 2000u);
  const auto counts = cloud.labelCounts();
  ASSERT_EQ(counts.size(), 4u);  // all four classes present
  const std::string path = core::sidecarPath(dir.file("toy.xyz"));
  ASSERT_TRUE(core::writeSidecar(path, cloud, "/data/toy.xyz"));

  const auto text = test::readBytes(path);
  EXPECT_EQ(text.rfind("peduncle-labels 1\npoints " + std::to_string(cloud.size()) + "\n", 0), 0u);

  auto contents = core::readSidecar(path);
  ASSERT_TRUE(contents) << contents.error().message();
  EXPECT_EQ(contents.value().points, cloud.size());
  EXPECT_EQ(contents.value().checksum, core::positionsChecksum(cloud));
  EXPECT_EQ(contents.value().source, "/data/toy.xyz");
  EXPECT_EQ(contents.value().labels, cloud.labels());

  auto labels = core::readSidecarFor(path, cloud);
  ASSERT_TRUE(labels) << labels.error().message();
  EXPECT_EQ(labels.value(), cloud.labels());

  // Written again from what was read (the app's recovery of a big cloud, from a snapshot): the
  // same bytes. Contents that do not add up are refused.
  const std::string again = dir.file("again.labels");
  ASSERT_TRUE(core::writeSidecar(again, contents.value()));
  EXPECT_EQ(test::readBytes(again), text);
  auto wrong = contents.value();
  wrong.labels.pop_back();
  const auto refused = core::writeSidecar(dir.file("wrong.labels"), wrong);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message().find("labels for"), std::string::npos)
      << refused.error().message();
}

TEST(LabelSidecar, EmptySourceAndEmptyCloudRoundTrip) {
  test::TempDir dir;
  const std::string path = dir.file("empty.labels");
  ASSERT_TRUE(core::writeSidecar(path, core::LabeledCloud(), ""));
  auto contents = core::readSidecar(path);
  ASSERT_TRUE(contents) << contents.error().message();
  EXPECT_EQ(contents.value().points, 0u);
  EXPECT_EQ(contents.value().source, "");
  EXPECT_TRUE(contents.value().labels.empty());
  EXPECT_TRUE(core::readSidecarFor(path, core::LabeledCloud()));
}

TEST(LabelSidecar, CrlfLineEndingsAreRead) {
  test::TempDir dir;
  const auto cloud = threePoints();
  std::string text = handMade(cloud, "0\n2\n3\n");
  std::string crlf;
  for (char c : text)
    crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  const std::string path = dir.file("crlf.labels");
  test::writeBytes(path, crlf);
  auto labels = core::readSidecarFor(path, cloud);
  ASSERT_TRUE(labels) << labels.error().message();
  EXPECT_EQ(labels.value(), cloud.labels());
  EXPECT_EQ(core::readSidecar(path).value().source, "x.xyz");
}

TEST(LabelSidecar, PointCountMismatchIsRefused) {
  test::TempDir dir;
  auto cloud = mixedCloud();
  const std::string path = dir.file("labels.xyz.labels");
  ASSERT_TRUE(core::writeSidecar(path, cloud, "labels.xyz"));
  const std::size_t n = cloud.size();
  cloud.positions().pop_back();
  cloud.colours().pop_back();
  cloud.labels().pop_back();
  auto labels = core::readSidecarFor(path, cloud);
  ASSERT_FALSE(labels);
  expectError(labels.error(), path,
              {"made for " + std::to_string(n) + " points",
               "the cloud has " + std::to_string(n - 1), "refusing to assign labels"});
}

TEST(LabelSidecar, MovedPointIsRefusedByChecksum) {
  test::TempDir dir;
  auto cloud = mixedCloud();
  const std::string path = dir.file("moved.labels");
  ASSERT_TRUE(core::writeSidecar(path, cloud, ""));
  ASSERT_TRUE(core::readSidecarFor(path, cloud));
  cloud.positions()[cloud.size() / 2].y() += 1e-4f;
  auto labels = core::readSidecarFor(path, cloud);
  ASSERT_FALSE(labels);
  expectError(labels.error(), path,
              {"positions checksum differs", "changed after the labels were saved",
               "refusing to assign labels"});
}

TEST(LabelSidecar, TruncatedFileIsRefused) {
  test::TempDir dir;
  const auto cloud = mixedCloud();
  const std::string path = dir.file("cut.labels");
  ASSERT_TRUE(core::writeSidecar(path, cloud, ""));
  const auto text = test::readBytes(path);
  // Cut after the 10th label line: the count no longer matches the header.
  std::size_t cut = text.find("labels\n") + 7;
  for (int i = 0; i < 10; ++i)
    cut = text.find('\n', cut) + 1;
  test::writeBytes(path, text.substr(0, cut));
  auto r = core::readSidecar(path);
  ASSERT_FALSE(r);
  expectError(r.error(), path,
              {"truncated", "10 label lines", std::to_string(cloud.size()) + " points"});
  // Cut inside the header.
  test::writeBytes(path, text.substr(0, text.find("source")));
  r = core::readSidecar(path);
  ASSERT_FALSE(r);
  expectError(r.error(), path, {"truncated", "header"});
  // Empty.
  test::writeBytes(path, "");
  r = core::readSidecar(path);
  ASSERT_FALSE(r);
  expectError(r.error(), path, {"empty"});
}

TEST(LabelSidecar, ExtraLabelLinesAreRefused) {
  test::TempDir dir;
  const auto cloud = threePoints();
  const std::string path = dir.file("extra.labels");
  test::writeBytes(path, handMade(cloud, "0\n2\n3\n\n"));  // a trailing blank line is fine
  ASSERT_TRUE(core::readSidecarFor(path, cloud));
  test::writeBytes(path, handMade(cloud, "0\n2\n3\n1\n"));
  auto r = core::readSidecar(path);
  ASSERT_FALSE(r);
  expectError(r.error(), path, {"line 9", "more label lines than the 3 points"});
}

TEST(LabelSidecar, BadMagicAndVersionAreRefused) {
  test::TempDir dir;
  const auto cloud = threePoints();
  const std::string path = dir.file("magic.labels");
  std::string text = handMade(cloud, "0\n2\n3\n");
  test::writeBytes(path, "peduncle-label 1" + text.substr(text.find('\n')));
  auto r = core::readSidecar(path);
  ASSERT_FALSE(r);
  expectError(r.error(), path, {"not a label sidecar", "'peduncle-label 1'"});

  test::writeBytes(path, "0\n2\n3\n");  // labels without a header
  r = core::readSidecar(path);
  ASSERT_FALSE(r);
  expectError(r.error(), path, {"not a label sidecar"});

  test::writeBytes(path, "peduncle-labels 2" + text.substr(text.find('\n')));
  r = core::readSidecar(path);
  ASSERT_FALSE(r);
  expectError(r.error(), path, {"version 2 is not supported"});
}

TEST(LabelSidecar, BadHeaderLinesAreRefused) {
  test::TempDir dir;
  const auto cloud = threePoints();
  const std::string path = dir.file("header.labels");
  const std::string good = handMade(cloud, "0\n2\n3\n");
  struct Case {
    std::string from, to, reason;
  };
  const std::vector<Case> cases = {
      {"points 3", "points three", "line 2: the point count 'three' is not a number"},
      {"points 3\n", "", "no 'points' line"},
      {"checksum ", "checksum 12", "line 3: the checksum"},
      {"checksum ", "", "no 'checksum' line"},
      {"source x.xyz", "colour red", "line 4: unknown header line 'colour red'"},
      {"source x.xyz", "points 3", "line 4: 'points' is given twice"},
  };
  for (const auto& c : cases) {
    std::string text = good;
    const auto at = text.find(c.from);
    ASSERT_NE(at, std::string::npos);
    if (c.to.empty() && c.from == "checksum ")
      text.erase(at, text.find('\n', at) + 1 - at);
    else
      text.replace(at, c.from.size(), c.to);
    test::writeBytes(path, text);
    auto r = core::readSidecar(path);
    ASSERT_FALSE(r) << c.reason;
    expectError(r.error(), path, {c.reason});
  }
}

TEST(LabelSidecar, NonNumericLabelIsRefused) {
  test::TempDir dir;
  const auto cloud = threePoints();
  const std::string path = dir.file("word.labels");
  test::writeBytes(path, handMade(cloud, "0\npeduncle\n3\n"));
  auto r = core::readSidecar(path);
  ASSERT_FALSE(r);
  expectError(r.error(), path, {"line 7", "'peduncle' is not a number"});
  test::writeBytes(path, handMade(cloud, "0\n2x\n3\n"));
  r = core::readSidecar(path);
  ASSERT_FALSE(r);
  expectError(r.error(), path, {"line 7", "'2x' is not a number"});
  test::writeBytes(path, handMade(cloud, "0\n-1\n3\n"));
  r = core::readSidecar(path);
  ASSERT_FALSE(r);
  expectError(r.error(), path, {"line 7", "'-1' is not a number"});
  test::writeBytes(path, handMade(cloud, "0\n\n3\n"));
  r = core::readSidecar(path);
  ASSERT_FALSE(r);
  expectError(r.error(), path, {"line 7", "empty line"});
}

TEST(LabelSidecar, LabelOutsideTheSchemaIsRefused) {
  test::TempDir dir;
  const auto cloud = threePoints();
  ASSERT_FALSE(core::LabelSchema::instance().contains(7));
  const std::string path = dir.file("foreign.labels");
  test::writeBytes(path, handMade(cloud, "0\n2\n7\n"));
  auto r = core::readSidecar(path);
  ASSERT_FALSE(r);
  expectError(r.error(), path, {"line 8", "label 7 is not in the label schema"});
  test::writeBytes(path, handMade(cloud, "0\n2\n99999999999\n"));
  r = core::readSidecar(path);
  ASSERT_FALSE(r);
  expectError(r.error(), path, {"line 8", "'99999999999' is too large"});

  // The writer refuses them too, and writes nothing.
  auto foreign = cloud;
  foreign.labels()[1] = 7;
  const std::string out = dir.file("never.labels");
  auto s = core::writeSidecar(out, foreign, "");
  ASSERT_FALSE(s);
  expectError(s.error(), out, {"point 1 has label 7", "not in the label schema"});
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(LabelSidecar, MissingFileAndFolderAreRefused) {
  test::TempDir dir;
  const std::string path = dir.file("nothing.labels");
  auto r = core::readSidecar(path);
  ASSERT_FALSE(r);
  expectError(r.error(), path, {"does not exist"});
  r = core::readSidecar(dir.path().string());
  ASSERT_FALSE(r);
  expectError(r.error(), dir.path().string(), {"is a directory"});
  auto labels = core::readSidecarFor(path, threePoints());
  ASSERT_FALSE(labels);
  expectError(labels.error(), path, {"does not exist"});
}

TEST(LabelSidecar, WriteIsAtomicAndReplacesTheOldFileWhole) {
  test::TempDir dir;
  const std::string path = dir.file("scan.xyz.labels");
  const auto big = mixedCloud();
  ASSERT_TRUE(core::writeSidecar(path, big, "scan.xyz"));
  const auto small = threePoints();
  ASSERT_TRUE(core::writeSidecar(path, small, "scan.xyz"));
  // Nothing of the longer first file is left: exactly the new contents.
  EXPECT_EQ(test::readBytes(path), handMade(small, "0\n2\n3\n", "scan.xyz"));
  EXPECT_EQ(core::readSidecarFor(path, small).value(), small.labels());
  // No temporary file left behind: the folder holds the sidecar only.
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(dir.path()))
    names.push_back(entry.path().filename().string());
  EXPECT_EQ(names, std::vector<std::string>{"scan.xyz.labels"});

  // A failed write (bad source) leaves the existing file untouched.
  const auto before = test::readBytes(path);
  EXPECT_FALSE(core::writeSidecar(path, big, "two\nlines"));
  EXPECT_EQ(test::readBytes(path), before);
  // And a folder that does not exist is an error naming the file.
  const std::string nowhere = dir.file("no/such/folder.labels");
  auto s = core::writeSidecar(nowhere, small, "");
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().file, nowhere);
}

}  // namespace
