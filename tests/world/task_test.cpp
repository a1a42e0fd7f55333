// A task folder's manifest (task.json): the shipped tasks load, and every bad entry is named.
#include <gtest/gtest.h>

#include <map>
#include <string>

#include "world/error_of.hpp"
#include "strata/world/task.hpp"

using namespace strata::world;
using strata::world::test::error_of;

namespace {

const std::string kData = std::string(STRATA_SOURCE_DIR) + "/datasets";


// A valid manifest to break one entry at a time (its layout: two places, two levels).
const char* kGood = R"J({
  "name": "t",
  "facts": {"object": "obj", "blocked": "blocked", "goal": "goal"},
  "plan": {"group_goal": "g(%T,%H)", "places_goal": "p(%S)", "distinct_goal": "d(%S)", "check": "o(%G,%S)",
           "group_generator": "length(%T,%H)", "group_atom": "g(%T,%H)", "places_atom": "", "base_level": "l1",
           "level_successor": "next"},
  "examples": [{"each": "object", "atom": "at(%O,%L)"}],
  "rule_match": [{"atom": "at(%O,%L)", "for": ["O in objects", "L in levels"]},
                 {"atom": "row(%T)", "for": ["T in lists(places,2)"]}],
  "generator": {"class_attribute": "kind", "classes": ["a", "b"],
                "place_choices": [["x", "y"]],
                "train": {"tasks": 2, "take": [["a", 1]], "goal": [1]},
                "test": {"take": [["a", 1], ["b", 1]], "distractors": 1, "goal": [2]}},
  "experiment": {"negative_rate": {"at": 0.5}}
})J";

const std::string kLayout = R"J({"levels": ["l1", "l2"], "sites": [{"name": "x"}, {"name": "y"}]})J";

TaskSpec parse(const std::string& text) {
  return TaskSpec::parse(text, "t/task.json", [](const std::string& name) {
    if (name == "world.json") return kLayout;
    throw WorldError("t/" + name, "cannot read: no such file");
  });
}

std::string with(const std::string& from, const std::string& to) {
  std::string s = kGood;
  size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

}  // namespace

TEST(TaskSpec, TheShippedTasksLoad) {
  for (const char* name : {"block_assembly", "bin_sorting"}) {
    TaskSpec t = TaskSpec::load(kData + "/" + name);
    EXPECT_EQ(t.name, name);
    EXPECT_FALSE(t.objective.empty());
    EXPECT_FALSE(t.examples.empty());
    EXPECT_FALSE(t.rule_match.empty());
    EXPECT_FALSE(t.layout.places.empty());
    EXPECT_FALSE(t.layout.levels.empty());
    EXPECT_FALSE(t.generator.test.goal.empty());
  }
  TaskSpec b = TaskSpec::load(kData + "/block_assembly");
  EXPECT_EQ(b.layout.places.size(), 9u);
  EXPECT_EQ(b.layout.anchor, "s22");
  EXPECT_EQ(b.generator.train.tasks, 4u);
  EXPECT_EQ(b.reference.at("all"), 243);
  TaskSpec s = TaskSpec::load(kData + "/bin_sorting");
  EXPECT_EQ(s.layout.places.size(), 6u);
  EXPECT_NE(s.objective.group_goal.find("%P"), std::string::npos);
  EXPECT_EQ(s.generator.train.distinct, "size");
}

TEST(TaskSpec, ParsesEveryPart) {
  TaskSpec t = parse(kGood);
  EXPECT_EQ(t.object_pred, "obj");
  EXPECT_EQ(t.examples.at(0).target, "at");
  ASSERT_EQ(t.rule_match.size(), 2u);
  EXPECT_EQ(t.rule_match[0].vars.size(), 2u);
  EXPECT_EQ(t.rule_match[1].vars.at(0).domain, "places");
  EXPECT_EQ(t.rule_match[1].vars.at(0).max_length, 2u);
  EXPECT_EQ(t.generator.test.take.at(1).first, "b");
  EXPECT_EQ(t.generator.train.tasks, 2u);
  EXPECT_EQ(t.negative_rate.at("at"), 0.5);
  EXPECT_EQ(t.layout.levels.size(), 2u);
}

TEST(TaskSpec, BadEntriesAreNamed) {
  const std::map<std::string, std::pair<std::string, std::string>> cases = {
      {"generator.train.take[0]: `c` is not one of generator.classes", {R"J(["a", 1]], "goal": [1])J", R"J(["c", 1]], "goal": [1])J"}},
      {"examples[0]: \"each\" must be object, group or state", {R"J("each": "object")J", R"J("each": "block")J"}},
      {"rule_match[0].for: unknown domain `blocks`", {"O in objects", "O in blocks"}},
      {"rule_match[1].for: lists(DOMAIN,N) needs N between 1 and 999", {"lists(places,2)", "lists(places,0)"}},
      {"rule_match[0]: variable Q is not in the atom", {"L in levels", "Q in levels"}},
      {"generator.place_choices: `z` is not a site of t/world.json", {R"J([["x", "y"]])J", R"J([["x", "z"]])J"}},
      {"experiment.negative_rate.at: must be in [0, 1]", {R"J({"at": 0.5})J", R"J({"at": 1.5})J"}},
      {"facts: missing \"goal\"", {R"J(, "goal": "goal"})J", "}"}},
      {"generator.test.tasks: the test deal is one task", {R"J("test": {)J", R"J("test": {"tasks": 2, )J"}},
      {"plan: missing \"check\"", {R"J("check": "o(%G,%S)",)J", ""}},
      {"malformed JSON", {"\"name\": \"t\",", "\"name\": \"t\""}},
  };
  for (const auto& [want, edit] : cases) {
    std::string e = error_of([&] { parse(with(edit.first, edit.second)); });
    EXPECT_NE(e.find("t/task.json"), std::string::npos) << e;
    EXPECT_NE(e.find(want), std::string::npos) << "want: " << want << "\n got: " << e;
  }
  std::string e = error_of([] { TaskSpec::load("/nonexistent-task-folder"); });
  EXPECT_NE(e.find("/nonexistent-task-folder/task.json: cannot read"), std::string::npos) << e;
}

TEST(TaskSpec, FillTemplateTakesTheLongestName) {
  EXPECT_EQ(fill_template("f(%T,%TT,%X)", {{"T", "a"}, {"TT", "b"}}), "f(a,b,%X)");
  EXPECT_EQ(fill_template("%%T", {{"T", "[x]"}}), "%[x]");
}
