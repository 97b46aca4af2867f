// Guards against a feature cache that returns something other than prepareCloud computes, or
// trusts a damaged entry.
#include "peduncle/core/features/FeatureCache.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "TestSupport.h"
#include "ToyPepper.h"
#include "peduncle/core/features/PreparedCloud.h"
#include "peduncle/core/io/CloudIO.h"

using namespace peduncle;
using peduncle::test::TempDir;

namespace {

std::size_t entries(const std::string& dir) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir))
    ++n;
  return n;
}

TEST(FeatureCache, FolderIsTheGivenOneOrOutDirCache) {
  EXPECT_EQ(core::featureCacheDir("run"), "run/cache");
  EXPECT_EQ(core::featureCacheDir("run", "shared"), "shared");
  TempDir dir;
  const std::string nested = dir.file("a/b/cache");
  ASSERT_TRUE(core::createFeatureCacheDir(nested).ok());
  EXPECT_TRUE(std::filesystem::is_directory(nested));
  ASSERT_TRUE(core::createFeatureCacheDir(nested).ok());  // already there: fine
  test::writeBytes(dir.file("file"), "x");
  auto st = core::createFeatureCacheDir(dir.file("file/cache"));
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().kind, core::ErrorKind::Io);
}

TEST(FeatureCache, SecondReadComesFromTheCacheAndMatchesPrepareCloud) {
  TempDir dir;
  const std::string cloud = dir.file("toy.ply"), cache = dir.file("cache");
  ASSERT_TRUE(core::writeCloud(cloud, test::toyPepper(3)).ok());
  ASSERT_TRUE(core::createFeatureCacheDir(cache).ok());
  const core::FeatureConfig features;
  const core::PreprocessConfig preprocess;
  auto first = core::cachedFeatures(cloud, features, preprocess, cache);
  ASSERT_TRUE(first.ok()) << first.error().message();
  EXPECT_EQ(entries(cache), 1u);
  auto direct = core::prepareCloud(cloud, preprocess, features).value();
  EXPECT_EQ(first.value().labels, direct.cloud.labels());
  EXPECT_TRUE(first.value().features.values.isApprox(direct.features.values));

  // Served from the cache: no new entry, the same values, and the column names.
  auto second = core::cachedFeatures(cloud, features, preprocess, cache);
  ASSERT_TRUE(second.ok()) << second.error().message();
  EXPECT_EQ(entries(cache), 1u);
  EXPECT_EQ(second.value().labels, first.value().labels);
  EXPECT_EQ(second.value().features.values, first.value().features.values);
  EXPECT_EQ(second.value().features.columns, features.columnNames());

  // Another configuration is another entry.
  core::FeatureConfig wider = features;
  wider.featureRadius = 0.015;
  ASSERT_TRUE(core::cachedFeatures(cloud, wider, preprocess, cache).ok());
  EXPECT_EQ(entries(cache), 2u);
}

TEST(FeatureCache, DamagedEntryIsRecomputed) {
  TempDir dir;
  const std::string cloud = dir.file("toy.ply"), cache = dir.file("cache");
  ASSERT_TRUE(core::writeCloud(cloud, test::toyPepper(4)).ok());
  ASSERT_TRUE(core::createFeatureCacheDir(cache).ok());
  auto good = core::cachedFeatures(cloud, {}, {}, cache);
  ASSERT_TRUE(good.ok());
  for (const auto& e : std::filesystem::directory_iterator(cache))
    test::writeBytes(e.path().string(), "PDFEAT1\nshort");
  auto again = core::cachedFeatures(cloud, {}, {}, cache);
  ASSERT_TRUE(again.ok()) << again.error().message();
  EXPECT_EQ(again.value().features.values, good.value().features.values);
}

TEST(FeatureCache, MissingCloudIsAnIoError) {
  TempDir dir;
  auto r = core::cachedFeatures(dir.file("nope.ply"), {}, {}, dir.path().string());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, core::ErrorKind::Io);
  EXPECT_EQ(r.error().file, dir.file("nope.ply"));
}

}  // namespace
