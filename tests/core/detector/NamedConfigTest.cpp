// Guards against `paper` drifting from the paper's defaults and `best` losing its
// standardisation.
#include "peduncle/core/detector/NamedConfig.h"

#include <gtest/gtest.h>

using namespace peduncle;

namespace {

TEST(NamedConfig, PaperIsTheDefaultsAndBestIsStandardised) {
  auto paper = core::namedConfig("paper");
  ASSERT_TRUE(paper.ok());
  EXPECT_TRUE(paper.value().features == core::FeatureConfig{});
  EXPECT_FALSE(paper.value().train.standardise);
  EXPECT_DOUBLE_EQ(paper.value().train.svm.gamma, 0.01);
  EXPECT_DOUBLE_EQ(paper.value().train.svm.C, 100);
  auto best = core::namedConfig("best");
  ASSERT_TRUE(best.ok());
  EXPECT_TRUE(best.value().train.standardise);
  EXPECT_TRUE(best.value().features.context);
}

TEST(NamedConfig, UnknownNameIsInvalidAndNamesNoFlag) {
  auto r = core::namedConfig("fastest");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, core::ErrorKind::Invalid);
  EXPECT_NE(r.error().reason.find("'fastest'"), std::string::npos) << r.error().reason;
  EXPECT_EQ(r.error().reason.find("--"), std::string::npos) << r.error().reason;
}

}  // namespace
