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

TEST(LabelSchema, AUsersSchemaFromJsonWithDefaultsFilledIn) {
  auto s = core::LabelSchema::fromJson(
      R"([{"id": 11, "name": "fruit", "colour": [200, 0, 0], "key": "f"},
          {"id": 12, "name": "peduncle"}, {"id": 13, "name": "leaf"}])",
      "m.json");
  ASSERT_TRUE(s.ok()) << s.error().message();
  const auto& schema = s.value();
  ASSERT_EQ(schema.classes().size(), 4u);  // unlabelled added as id 0
  EXPECT_EQ(schema.classes()[0].id, 0u);
  EXPECT_EQ(schema.classes()[0].key, "0");
  EXPECT_EQ(schema.find(11)->key, "f");
  EXPECT_EQ(schema.find(11)->colour, (std::array<uint8_t, 3>{200, 0, 0}));
  EXPECT_EQ(schema.find(12)->key, "1");  // the first free digit
  EXPECT_EQ(schema.find(13)->key, "2");
  EXPECT_NE(schema.find(12)->colour, schema.find(13)->colour);
  EXPECT_EQ(schema.find(13)->display, "Leaf");
  EXPECT_FALSE(schema.isPaper());
  EXPECT_TRUE(core::LabelSchema::instance().isPaper());
  EXPECT_EQ(schema.nameOf(9), "9");  // ids outside the schema by number

  auto roles = schema.roles("peduncle", {"leaf"});
  ASSERT_TRUE(roles.ok()) << roles.error().reason;
  EXPECT_EQ(roles.value().target, 12u);
  EXPECT_EQ(roles.value().negatives, std::vector<uint32_t>{11});
  EXPECT_EQ(roles.value().roleOf(12), 1);
  EXPECT_EQ(roles.value().roleOf(11), -1);
  EXPECT_EQ(roles.value().roleOf(13), 0);
  EXPECT_EQ(roles.value().roleOf(0), 0);
  EXPECT_EQ(roles.value().roleOf(9), 0);
  EXPECT_EQ(schema.roles("13", {}).value().target, 13u);  // by id too
}

TEST(LabelSchema, BadSchemasAndRolesNameTheProblem) {
  for (const char* bad :
       {"[]", "{", R"([{"id": 1}])", R"([{"id": -1, "name": "a"}])",
        R"([{"id": 1, "name": "a"}, {"id": 1, "name": "b"}])",
        R"([{"id": 1, "name": "a"}, {"id": 2, "name": "a"}])", R"([{"id": 1, "name": "a b"}])",
        R"([{"id": 1, "name": "a", "colour": [1, 2, 300]}])",
        R"([{"id": 1, "name": "a", "key": "ab"}])"}) {
    auto s = core::LabelSchema::fromJson(bad, "m.json");
    ASSERT_FALSE(s.ok()) << bad;
    EXPECT_EQ(s.error().file, "m.json");
  }
  const auto& paper = core::LabelSchema::instance();
  EXPECT_FALSE(paper.roles("stalk", {}).ok());
  EXPECT_NE(paper.roles("stalk", {}).error().reason.find("'stalk'"), std::string::npos);
  EXPECT_FALSE(paper.roles("peduncle", {"peduncle"}).ok());
  EXPECT_FALSE(paper.roles("peduncle", {"pepper", "other"}).ok());  // nothing negative left
  EXPECT_FALSE(paper.roles("unlabelled", {}).ok());
  // The paper's default: peduncle against pepper and other plant.
  const auto d = paper.roles("", {}).value();
  EXPECT_EQ(d.target, 2u);
  EXPECT_EQ(d.negatives, (std::vector<uint32_t>{1, 3}));
}

TEST(LabelSchema, TheFruitRoleForeignIdsAndTheSchemaBesideACloud) {
  // The paper's pepper is its fruit; a user's schema names its own with "role": "fruit".
  EXPECT_EQ(core::LabelSchema::instance().fruitId(), std::optional<uint32_t>(core::kPepper));
  auto own = core::LabelSchema::fromJson(
      R"([{"id": 5, "name": "capsicum", "role": "fruit"}, {"id": 6, "name": "stalk"}])", "a.json");
  ASSERT_TRUE(own.ok()) << own.error().message();
  EXPECT_EQ(own.value().fruitId(), std::optional<uint32_t>(5));
  auto none = core::LabelSchema::fromJson(R"([{"id": 5, "name": "leaf"}])", "b.json");
  ASSERT_TRUE(none.ok());
  EXPECT_FALSE(none.value().fruitId());
  auto bad = core::LabelSchema::fromJson(R"([{"id": 5, "name": "leaf", "role": "stalk"}])", "c");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().reason.find("role"), std::string::npos);
  auto twice = core::LabelSchema::fromJson(
      R"([{"id": 5, "name": "a", "role": "fruit"}, {"id": 6, "name": "b", "role": "fruit"}])", "d");
  EXPECT_FALSE(twice.ok());

  // Ids a cloud holds that the schema does not declare: a class each, by number.
  const auto shown = own.value().withIds({0, 5, 9, 300});
  ASSERT_TRUE(shown.find(9) && shown.find(300));
  EXPECT_FALSE(shown.find(9)->declared);
  EXPECT_TRUE(shown.find(5)->declared);
  EXPECT_EQ(shown.nameOf(300), "300");
  EXPECT_EQ(shown.find(300)->display, "300 (not in the schema)");
  EXPECT_NE(shown.find(9)->colour, shown.find(300)->colour);
  EXPECT_TRUE(shown.find(9)->key.empty());
  EXPECT_EQ(shown.classes().size(), own.value().classes().size() + 2);
  EXPECT_FALSE(shown.sameClasses(own.value()));
  EXPECT_TRUE(own.value().withIds({5, 6}).sameClasses(own.value()));

  // forCloud: the labels.json beside the cloud, else the paper's; a broken one names itself.
  test::TempDir dir;
  const std::string cloud = dir.file("scan.ply");
  auto paper = core::LabelSchema::forCloud(cloud);
  ASSERT_TRUE(paper.ok());
  EXPECT_EQ(paper.value().get(), &core::LabelSchema::instance());
  test::writeBytes(dir.file("labels.json"), R"({"classes": [{"id": 1, "name": "leaf"}]})");
  auto beside = core::LabelSchema::forCloud(cloud);
  ASSERT_TRUE(beside.ok());
  EXPECT_EQ(beside.value()->nameOf(1), "leaf");
  test::writeBytes(dir.file("labels.json"), "{not json");
  auto broken = core::LabelSchema::forCloud(cloud);
  ASSERT_FALSE(broken.ok());
  EXPECT_EQ(broken.error().file, dir.file("labels.json"));
}
