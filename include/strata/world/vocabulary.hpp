// strata/world/vocabulary.hpp — the block-assembly world's one vocabulary: the catalogue of
// blocks, a task, and what a plan is (towers, pick/place actions, the atoms a plan's probability
// depends on). Perception, the planner and the domain all speak it.
//
// Layering: this is its own library, strata::world, depending on strata::logic alone (for
// strata::Error and the bounded file reader; nlohmann-json privately, to read catalogue.json).
// strata::perception and strata::domain link it; strata::plan uses only its plan types (Tower,
// Action, Influence, Plan), which are header-only, so the planner takes no new library. Nothing
// here knows Prolog programs, images or the search: those stay in their layers (the table's
// geometry and the camera: perception::Table; the world's Prolog texts and stages:
// domain::World).
//
// Example:
//   using namespace strata::world;
//   Catalogue cat = Catalogue::load(default_data_dir() + "/block_assembly/catalogue.json");
//   const Block& b = cat.at(17);        // b.constant == "b17", b.material == "brick"
//   Action a{Action::Kind::place, "b17", "s22", "z2"};
//   a.to_string();                      // "place(b17,s22,z2)"
//
// Errors: Catalogue::parse / load throw WorldError (the file and the reason); Catalogue::at
// throws WorldError for an id not in the catalogue.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "strata/logic/error.hpp"

namespace strata::world {

/// A world data file that cannot be used (the message reads "<path>: <reason>"; `path` names
/// the file, "" for in-memory input), or a request the world cannot meet (the message alone:
/// the domain layer's errors, domain::WorldError, are this class).
class WorldError : public Error {
 public:
  explicit WorldError(const std::string& message) : Error(message) {}
  WorldError(std::string path, const std::string& reason)
      : Error(path.empty() ? reason : path + ": " + reason), path(std::move(path)) {}
  std::string path;
};

/// One attribute of the catalogue's objects: its name (also the predicate of its task facts,
/// name(Object, Value)), its values, and whether a distractor's value is withheld from the
/// task's facts (the block world's material).
struct Attribute {
  std::string name;
  std::vector<std::string> values;
  bool withheld_for_distractors = false;
  /// How images show it, for rendering and perception: "colour" (the face's colour: world.json
  /// colors_rgb), "texture" (a pattern over the face: stone, brick, glass or wood), "outline" (the
  /// face's shape: cube, cylinder or prism), or "" (not drawn: perception reads it from the
  /// catalogue through the object's tag id). Default: color, material and shape by their names.
  std::string drawn_as;
  /// For texture and outline: the built-in pattern each value is drawn with (default: the value).
  std::vector<std::string> patterns;
};

/// One object of the catalogue.
struct Block {
  int id = 0;            ///< also the object's AprilTag id
  std::string constant;  ///< its Prolog constant, "b<id>"
  /// The values of the attributes drawn as colour, texture and outline (Attribute::drawn_as), for
  /// perception: the block world's color, material and shape ("" when no attribute is so drawn).
  std::string material, color, shape;
  std::vector<std::string> values;  ///< per Catalogue::attributes, in order
};

/// The objects of a task folder's catalogue (60 blocks in datasets/block_assembly), by id.
struct Catalogue {
  std::vector<Attribute> attributes;  ///< in the order a task's facts list them
  /// The values of the attributes drawn as texture, colour and outline (the block world's
  /// material, color and shape), for perception; empty when none is so drawn.
  std::vector<std::string> materials, colors, shapes;
  /// The names of the attributes drawn as colour, texture and outline (the block world's color,
  /// material, shape): perception's atoms are name(Object, Value). "" when none is so drawn.
  std::string colour_attribute, texture_attribute, outline_attribute;
  std::vector<Block> blocks;  ///< in id order: blocks[i].id == i

  /// Reads catalogue.json's text; `file` names it in errors. Valid: a JSON object with an array
  /// "attributes" of objects {"name", "values" (strings), "withheld_for_distractors" (optional
  /// boolean)} — or, the older form, the string arrays "colors", "shapes" and "materials"
  /// (attributes color, shape and material, the last withheld) — and an array "blocks" of
  /// objects with an integer "id", a string "constant" and a string value of every attribute,
  /// the ids 0, 1, 2, ... in the file's order, every value one of its attribute's. Throws
  /// WorldError(file, reason) otherwise.
  static Catalogue parse(std::string_view json, const std::string& file = "catalogue.json");
  /// Reads the file at `path` (at most 64 MB) and parses it; throws WorldError naming `path`.
  static Catalogue load(const std::string& path);

  /// The block with id `id`; throws WorldError when there is none.
  const Block& at(int id) const;
  /// The block with id `id`, or nullptr when `id` is not in the catalogue.
  const Block* find(int id) const;
  /// Index of `value` in colors/materials/shapes (attr 0/1/2); -1 when absent.
  int index_of(int attr, const std::string& value) const;
  /// Index of the attribute named `name` in `attributes`; -1 when absent.
  int attribute(const std::string& name) const;
  /// The value of attribute `name` of block `b`; throws WorldError when there is no such attribute.
  const std::string& value(const Block& b, const std::string& name) const;
  /// The built-in pattern a texture or outline value is drawn with (the value itself by default).
  const std::string& texture_pattern(const std::string& value) const;
  const std::string& outline_pattern(const std::string& value) const;
};

/// One task: its blocks (ids, ascending), which of them are distractors (no material/2 fact,
/// drawn plain), its blocked sites, its goal heights, and for state scenes the towers standing.
struct Task {
  std::string name;  ///< "rep<R>/task<T>" or "rep<R>/test" (generated tasks)
  bool test = false;
  std::vector<int> blocks, distractors;
  std::vector<std::string> blocked;
  std::vector<int> heights;  ///< goal heights, in the objective's order
  /// Blocks standing on a site (state scenes): tag ids, bottom first. (A plan's towers, of
  /// block constants, are Tower.)
  struct Stack {
    std::string site;
    std::vector<int> blocks;
  };
  std::vector<Stack> state;
  /// Scenes with spares: a distractor drawn with a faint texture of `material` (`strength` in
  /// (0, 1]: the texture's share over the plain face), so that its face resembles a material it
  /// does not have. It changes what a camera sees, not the task's facts.
  struct LookAlike {
    int id = 0;
    std::string material;
    double strength = 0.5;
  };
  std::vector<LookAlike> lookalikes;
  /// How a blocked site's obstacle marker looks (scenes with spares; a site without an entry has
  /// the plain marker): `alpha` < 1 blends it with the table (faint), `hidden` > 0 covers that
  /// share of its disc's diameter with a pale card lying on the table, from direction `angle`.
  struct Marker {
    std::string site;
    double alpha = 1, hidden = 0, angle = 0;
  };
  std::vector<Marker> markers;
  int spares = 0;  ///< extra candidate blocks per needed material (domain::generate_repetition)

  bool is_distractor(int id) const;
  const LookAlike* lookalike(int id) const;
  const Marker* marker(const std::string& site) const;
};

/// A tower of a plan: its site and its blocks' constants, bottom first.
struct Tower {
  std::string site;
  std::vector<std::string> blocks;  ///< bottom first
};

/// One step of a plan: pick a block up, or place the held block on a site at a level.
struct Action {
  enum class Kind : uint8_t { pick, place } kind = Kind::pick;
  std::string block, site, level;  ///< site and level only for place
  /// "pick(b4)" or "place(b4,s22,z1)".
  std::string to_string() const {
    if (kind == Kind::pick) return "pick(" + block + ")";
    return "place(" + block + "," + site + "," + level + ")";
  }
};

/// One probabilistic atom's influence on a plan's probability.
struct Influence {
  std::string atom;     ///< e.g. "block(b7)" or "material(b7,stone)"
  double p = 0;         ///< its probability (for a head of an annotated disjunction: the head's)
  double p_goal_if_true = 0;   ///< P(goal | atom)
  double p_goal_if_false = 0;  ///< P(goal | not atom)
  /// How much the plan's probability would rise if the atom's uncertainty were resolved the
  /// better way: P(goal | atom) - P(goal) = (1 - p) dP/dp when it helps to know the atom true,
  /// P(goal | not atom) - P(goal) = -p dP/dp when it helps to know it false (an obstacle that
  /// may be there, a block that may be another); `if_true` says which.
  double gain = 0;
  bool if_true = true;
};

/// A plan: towers in the order of the goal heights, the pick/place actions that build them, and
/// (from the probabilistic planner) its probability and the atoms that matter most. The crisp
/// planner (domain::Planner) leaves probability 1 and no explanation.
struct Plan {
  double probability = 0;
  std::vector<Tower> towers;   ///< in the order of the heights
  std::vector<Action> actions; ///< pick/place, tower by tower, bottom up
  std::vector<Influence> explanation;  ///< largest gain first (at most PlanOptions::explain_atoms)
};

/// The data directory: $STRATA_DATA when set, else the installed datasets folder, else the
/// source tree's (both compiled in), whichever holds block_assembly/ (bk.pl and world.json).
/// Never empty.
std::string default_data_dir();

}  // namespace strata::world
