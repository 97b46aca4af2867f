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

}  // namespace
