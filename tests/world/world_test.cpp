// The world vocabulary: catalogue.json's one reader and its validity rules, tasks, actions.
#include <gtest/gtest.h>

#include <string>

#include "world/error_of.hpp"
#include "strata/world/vocabulary.hpp"

using namespace strata::world;
using strata::world::test::error_of;

namespace {

const std::string kCatalogue = std::string(STRATA_SOURCE_DIR) + "/datasets/block_assembly/catalogue.json";


}  // namespace

TEST(Catalogue, TheDatasetsCatalogue) {
  Catalogue c = Catalogue::load(kCatalogue);
  ASSERT_EQ(c.blocks.size(), 60u);
  for (size_t i = 0; i < c.blocks.size(); ++i) {
    EXPECT_EQ(c.blocks[i].id, int(i));
    EXPECT_EQ(c.blocks[i].constant, "b" + std::to_string(i));
  }
  EXPECT_EQ(c.at(17).material, "brick");
  EXPECT_EQ(c.find(17), &c.at(17));
  EXPECT_EQ(c.find(60), nullptr);
  EXPECT_EQ(c.find(-1), nullptr);
  EXPECT_NE(error_of([&] { (void)c.at(60); }).find("no block with id 60"), std::string::npos);
  EXPECT_EQ(c.index_of(1, "brick"), 1);
  EXPECT_EQ(c.index_of(0, "no such colour"), -1);
}

TEST(Catalogue, ValidityRulesNameThePathAndTheReason) {
  const std::string ok_block = R"({"id": 0, "constant": "b0", "material": "stone", "color": "red", "shape": "square"})";
  auto doc = [](const std::string& blocks) {
    return R"({"materials": ["stone"], "colors": ["red"], "shapes": ["square"], "blocks": [)" + blocks + "]}";
  };
  EXPECT_EQ(Catalogue::parse(doc(ok_block), "c.json").blocks.size(), 1u);
  std::string e = error_of([&] { Catalogue::parse("{", "c.json"); });
  EXPECT_EQ(e.rfind("c.json: malformed JSON", 0), 0u) << e;
  e = error_of([&] { Catalogue::parse(R"({"materials": []})", "c.json"); });
  EXPECT_EQ(e.rfind("c.json: bad catalogue", 0), 0u) << e;
  // ids 0, 1, 2, ... in the file's order: a gap, a duplicate, or the right ids out of order
  const std::string b1 = R"({"id": 1, "constant": "b1", "material": "stone", "color": "red", "shape": "square"})";
  for (const std::string& blocks : {b1, ok_block + "," + ok_block, b1 + "," + ok_block}) {
    e = error_of([&] { Catalogue::parse(doc(blocks), "c.json"); });
    EXPECT_EQ(e, "c.json: block ids must be 0, 1, 2, ... in order") << blocks;
  }
  e = error_of([&] { Catalogue::parse(doc(R"({"id": "0", "constant": "b0", "material": "stone", "color": "red", "shape": "square"})"), "c.json"); });
  EXPECT_EQ(e.rfind("c.json: bad catalogue", 0), 0u) << e;
  e = error_of([&] { Catalogue::load("/nonexistent/catalogue.json"); });
  EXPECT_EQ(e.rfind("/nonexistent/catalogue.json: cannot read", 0), 0u) << e;
}

TEST(Catalogue, AttributesAreData) {
  const std::string doc = R"({"attributes": [{"name": "size", "values": ["small", "large"]},
                                             {"name": "kind", "values": ["a", "b"], "withheld_for_distractors": true}],
                             "blocks": [{"id": 0, "constant": "o0", "size": "large", "kind": "b"}]})";
  Catalogue c = Catalogue::parse(doc, "c.json");
  ASSERT_EQ(c.attributes.size(), 2u);
  EXPECT_EQ(c.attribute("kind"), 1);
  EXPECT_TRUE(c.attributes[1].withheld_for_distractors);
  EXPECT_EQ(c.value(c.at(0), "size"), "large");
  EXPECT_TRUE(c.materials.empty());  // no attribute of that name
  EXPECT_NE(error_of([&] { (void)c.value(c.at(0), "weight"); }).find("no attribute \"weight\""), std::string::npos);
  std::string e = error_of([&] {
    Catalogue::parse(R"({"attributes": [{"name": "size", "values": ["small"]}], "blocks": [{"id": 0, "constant": "o0", "size": "huge"}]})", "c.json");
  });
  EXPECT_NE(e.find("block 0: size \"huge\" is not one of the attribute's values"), std::string::npos) << e;
  e = error_of([&] { Catalogue::parse(R"({"attributes": [{"name": "size", "values": []}, {"name": "size", "values": []}], "blocks": []})", "c.json"); });
  EXPECT_NE(e.find("attribute \"size\" twice"), std::string::npos) << e;
  // The block world's file: color, shape, material (withheld), in that order.
  Catalogue b = Catalogue::load(kCatalogue);
  ASSERT_EQ(b.attributes.size(), 3u);
  EXPECT_EQ(b.attributes[2].name, "material");
  EXPECT_TRUE(b.attributes[2].withheld_for_distractors);
  EXPECT_EQ(b.value(b.at(17), "material"), "brick");
}

TEST(Task, LookupsAndActions) {
  Task t;
  t.blocks = {1, 2, 3};
  t.distractors = {3};
  t.lookalikes.push_back({3, "glass", 0.3});
  t.markers.push_back({"s21", 0.4, 0, 0});
  EXPECT_TRUE(t.is_distractor(3));
  EXPECT_FALSE(t.is_distractor(1));
  ASSERT_NE(t.lookalike(3), nullptr);
  EXPECT_EQ(t.lookalike(3)->material, "glass");
  EXPECT_EQ(t.lookalike(2), nullptr);
  ASSERT_NE(t.marker("s21"), nullptr);
  EXPECT_EQ(t.marker("s12"), nullptr);
  EXPECT_EQ((Action{Action::Kind::pick, "b4", "", ""}).to_string(), "pick(b4)");
  EXPECT_EQ((Action{Action::Kind::place, "b4", "s22", "z1"}).to_string(), "place(b4,s22,z1)");
}

TEST(DataDir, NeverEmpty) { EXPECT_FALSE(default_data_dir().empty()); }
