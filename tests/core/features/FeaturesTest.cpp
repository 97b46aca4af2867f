// Guards against the paper configuration changing its columns and feature lists that accept
// unknown or conflicting names.
#include <gtest/gtest.h>

#include "TestSupport.h"
#include "peduncle/core/features/Features.h"

using namespace peduncle;

namespace {

TEST(Features, PaperConfigIs36Columns) {
  core::FeatureConfig cfg;
  EXPECT_EQ(cfg.dimension(), 36);
  EXPECT_EQ(cfg.columnNames().front(), "h");
  EXPECT_EQ(cfg.columnNames().back(), "fpfh_32");
  auto pfh = core::FeatureConfig::fromList("hsv,pfh");
  ASSERT_TRUE(pfh.ok());
  EXPECT_EQ(pfh.value().dimension(), 128);
  EXPECT_FALSE(core::FeatureConfig::fromList("hsv,sift").ok());
  EXPECT_FALSE(core::FeatureConfig::fromList("fpfh,pfh").ok());
  auto back = core::FeatureConfig::fromJson(cfg.toJson());
  ASSERT_TRUE(back.ok());
  EXPECT_TRUE(back.value() == cfg);
}

TEST(Features, BadFeatureListsAreInvalidAndNameNoFlag) {
  for (const char* bad : {"hsv,sift", "fpfh,pfh", "hsv,hue2", "", " , "}) {
    auto r = core::FeatureConfig::fromList(bad);
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_EQ(r.error().kind, core::ErrorKind::Invalid) << bad;
    EXPECT_EQ(r.error().reason.find("--"), std::string::npos) << r.error().reason;
  }
  const auto unknown = core::FeatureConfig::fromList("hsv,sift").error().reason;
  EXPECT_NE(unknown.find("unknown feature 'sift' (known: "), std::string::npos) << unknown;
  auto damaged = core::FeatureConfig::fromJson("{\"colour\": \"rainbow\"}");
  ASSERT_FALSE(damaged.ok());
  EXPECT_EQ(damaged.error().kind, core::ErrorKind::Format);
}

TEST(Features, CancelIsCancelled) {
  core::Progress cancelled;
  cancelled.cancel();
  auto r = core::computeFeatures(test::makeCloud(2000, false), core::FeatureConfig{}, &cancelled);
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(r.error().isCancelled()) << r.error().message();
}

}  // namespace
