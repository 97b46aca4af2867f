// Guards against a compiled-in schema that drifts from the paper's classes and a schema
// parser that accepts malformed entries.
#include <gtest/gtest.h>

#include "TestSupport.h"
#include "peduncle/core/cloud/LabelMap.h"
#include "peduncle/core/cloud/LabelSchema.h"

using namespace peduncle;

TEST(LabelSchema, CompiledInSchemaHasThePapersClasses) {
  const auto& s = core::LabelSchema::instance();
  ASSERT_EQ(s.classes().size(), 4u);
  EXPECT_EQ(s.nameOf(core::kUnlabelled), "unlabelled");
  EXPECT_EQ(s.nameOf(core::kPepper), "pepper");
  EXPECT_EQ(s.nameOf(core::kPeduncle), "peduncle");
  EXPECT_EQ(s.nameOf(core::kOtherPlant), "other");
  EXPECT_EQ(s.positiveId(), core::kPeduncle);
  EXPECT_EQ(s.find(2)->key, "2");
  EXPECT_FALSE(s.contains(4));
  EXPECT_EQ(s.nameOf(9), "9");
  EXPECT_EQ(*s.idForName("peduncle"), 2u);
}

TEST(LabelMap, ParsesIdsAndNames) {
  auto m = core::parseLabelMap("2=peduncle, 1=3,4=0");
  ASSERT_TRUE(m.ok()) << m.error().message();
  EXPECT_EQ(m.value().at(2), 2u);
  EXPECT_EQ(m.value().at(1), 3u);
  EXPECT_EQ(m.value().at(4), 0u);
  auto cloud = test::makeCloud(8, false);  // labels 0 1 2 3 0 1 2 3
  cloud.labels()[4] = 4;
  EXPECT_EQ(core::remapLabels(cloud, m.value()), 3u);  // two 1s and the 4
  EXPECT_EQ(cloud.labels(), (std::vector<uint32_t>{0, 3, 2, 3, 0, 3, 2, 3}));
}

TEST(LabelMap, RejectsMalformedEntries) {
  EXPECT_FALSE(core::parseLabelMap("2").ok());
  EXPECT_FALSE(core::parseLabelMap("").ok());
  EXPECT_FALSE(core::parseLabelMap("x=1").ok());
  EXPECT_FALSE(core::parseLabelMap("1=stalk").ok());
  EXPECT_NE(core::parseLabelMap("1=stalk").error().reason.find("stalk"), std::string::npos);
  EXPECT_FALSE(core::parseLabelMap("1=2,1=3").ok());
}

TEST(LabelMap, BadEntriesAreInvalidAndNameNoFlag) {
  for (const char* bad : {"2", "", "x=1", "1=stalk", "1=2,1=3"}) {
    auto r = core::parseLabelMap(bad);
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_EQ(r.error().kind, core::ErrorKind::Invalid) << bad;
    EXPECT_EQ(r.error().reason.find("--"), std::string::npos) << r.error().reason;
  }
}
