// Guards against a write that leaves a half-written file or a stray temporary when it fails,
// or that reports a missing folder without naming it.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>

#include "TestSupport.h"
#include "peduncle/core/base/AtomicFile.h"
#include "peduncle/core/io/CloudIO.h"

using namespace peduncle;
using peduncle::test::TempDir;

namespace {

std::size_t filesIn(const std::filesystem::path& dir) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir))
    ++n;
  return n;
}

TEST(AtomicFile, WritesAndReplaces) {
  TempDir dir;
  ASSERT_TRUE(core::writeFileAtomically(dir.file("a.txt"), "first").ok());
  ASSERT_TRUE(core::writeFileAtomically(dir.file("a.txt"), "second").ok());
  EXPECT_EQ(test::readBytes(dir.file("a.txt")), "second");
  EXPECT_EQ(filesIn(dir.path()), 1u);
}

TEST(AtomicFile, AFailedWriteLeavesTheOldFileAndNoTemporary) {
  TempDir dir;
  ASSERT_TRUE(core::writeFileAtomically(dir.file("keep.txt"), "precious").ok());
  auto st = core::writeFileAtomically(dir.file("keep.txt"), [](std::ostream& out) {
    out << "half written";
    return std::string("disk on fire");
  });
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().reason, "disk on fire");
  EXPECT_EQ(test::readBytes(dir.file("keep.txt")), "precious");
  EXPECT_EQ(filesIn(dir.path()), 1u);

  auto thrown = core::writeFileAtomically(dir.file("keep.txt"), [](std::ostream&) -> std::string {
    throw std::runtime_error("writer threw");
  });
  ASSERT_FALSE(thrown.ok());
  EXPECT_EQ(test::readBytes(dir.file("keep.txt")), "precious");
  EXPECT_EQ(filesIn(dir.path()), 1u);
}

// What a kill -9 mid-write leaves behind: the next write of the same target removes its stale
// temporaries and nothing else (a fresh one may be another writer's, still at work).
TEST(AtomicFile, TheNextWriteRemovesStaleTemporariesOfItsTarget) {
  namespace fs = std::filesystem;
  TempDir dir;
  auto touch = [&](const std::string& name, int minutesAgo) {
    ASSERT_TRUE(core::writeFileAtomically(dir.file(name), "left behind").ok());
    fs::last_write_time(dir.file(name),
                        fs::file_time_type::clock::now() - std::chrono::minutes(minutesAgo));
  };
  const int stale = core::kStaleTemporaryMinutes + 1;
  touch(".cloud.ply.0badf00d.tmp", stale);    // ours, stale: removed
  touch(".cloud.ply.1234abcd.tmp", 1);        // ours, fresh: kept
  touch(".cloud.ply.notahex0.tmp", stale);    // not our pattern: kept
  touch(".cloud.ply.0badf00d.tmp.x", stale);  // not our pattern: kept
  touch(".other.ply.0badf00d.tmp", stale);    // another target's: kept
  ASSERT_TRUE(core::writeFileAtomically(dir.file("cloud.ply"), "new").ok());
  EXPECT_FALSE(fs::exists(dir.file(".cloud.ply.0badf00d.tmp")));
  for (const char* kept : {".cloud.ply.1234abcd.tmp", ".cloud.ply.notahex0.tmp",
                           ".cloud.ply.0badf00d.tmp.x", ".other.ply.0badf00d.tmp"})
    EXPECT_TRUE(fs::exists(dir.file(kept))) << kept;
  EXPECT_EQ(test::readBytes(dir.file("cloud.ply")), "new");
  EXPECT_EQ(filesIn(dir.path()), 5u);
}

TEST(AtomicFile, MissingFolderIsNamed) {
  TempDir dir;
  auto st = core::writeCloud(dir.file("no/such/folder/x.ply"), test::makeCloud(3, false));
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message().find("x.ply"), std::string::npos);
  EXPECT_NE(st.error().reason.find("does not exist"), std::string::npos);
}

}  // namespace
