// strata/world/task.hpp — a task folder's manifest (task.json): what a world is, as data.
//
// A task folder (docs/tasks.md; datasets/block_assembly is one) holds the background knowledge,
// the ground-truth rules, the objective, the staged targets and their biases, the catalogue and
// the layout, and a task.json that says how they fit together:
//
//   - "files": the names of the other files (background, ground_truth, objective, stages,
//     catalogue, layout);
//   - "facts": the predicates a generated task's facts use (the objects, the blocked places,
//     the goal);
//   - "plan": the objective's vocabulary, the structure the planner searches (Objective below);
//   - "examples": how a demonstration's states are read as examples of each target;
//   - "rule_match": the ground queries on which learned rules must agree with the ground truth;
//   - "generator": how training and test tasks are dealt from the catalogue;
//   - "experiment": the targets' negative rates and published figures to print beside ours.
//
// Nothing in C++ names a predicate, an attribute or a place of a particular world: they are
// all read from here.
//
// Example:
//   using namespace strata::world;
//   TaskSpec spec = TaskSpec::load(default_data_dir() + "/block_assembly");
//   spec.objective.group_goal;   // "objective_tower(%T,%H)"
//   spec.layout.levels;          // z1..z4
//
// Errors: TaskSpec::parse / load throw WorldError naming the file and, for a bad entry, the
// entry ("task.json: generator.train.take[1]: ...").
#pragma once

#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "strata/world/vocabulary.hpp"

namespace strata::world {

/// What a plan is, in the objective's own words. A plan is a list of groups (each an ordered
/// list of objects: a tower, a container's contents), one per entry of the task's goal fact
/// (the group's size), and a list of places, one per group. In the templates %T is a group (a
/// Prolog list), %H its size, %S the place list and %R the place list reversed. A group goal
/// may also name %P, the group's place, when whether a group is right depends on where it goes
/// (a container's contents): the planner then makes each group a candidate per place and puts it
/// only where the place list puts its slot; the crisp planner checks it with the whole objective.
struct Objective {
  std::string group_goal;       ///< a group of a size is acceptable: objective_tower(%T,%H)
  std::string places_goal;      ///< a place list is acceptable: objective_sites(%S)
  std::string distinct_goal;    ///< the places are distinct: objective_distinct(%S)
  std::string check;            ///< the whole objective on a ground plan: objective(%G,%S) (%G the groups)
  /// Crisp generator of candidate groups (binds %T; run in the union world, then checked by
  /// group_goal): length(%T,%H), tower_from(%T,z1).
  std::string group_generator;
  std::string group_atom;       ///< the stage atom reported per candidate group: tower_from(%T,z1)
  std::string places_atom;      ///< the stage atom reported per candidate place list: tower_site(%R) ("": none)
  std::vector<std::string> stage_queries;  ///< further stage atoms reported: target_z(_B,_Z)
  /// The levels of place actions: the first, and the successor relation (name/2) for the next.
  std::string base_level, level_successor;
  bool empty() const { return group_goal.empty(); }
};

/// One way a state yields examples of a target. A state is the places occupied so far, in the
/// order they were first used, each with its objects bottom (first) to top (last). `each`:
///   "object" — once per object standing: %O the object, %P its place, %L its level;
///   "group"  — once per occupied place: %T its objects (list), %P the place;
///   "state"  — once: %S the places in the order they were first used, %R reversed.
struct ExampleTemplate {
  std::string target;  ///< the atom's predicate (from `atom`)
  std::string each;
  std::string atom;
};

/// A family of ground queries of the rule match: `atom` with its variables (%NAME) ranging over
/// domains, the first variable outermost. A domain is "objects" (the task's objects), "places",
/// "levels", or "lists(D,N)": every list of 1..N distinct elements of domain D.
struct QueryTemplate {
  std::string target;  ///< the atom's predicate (from `atom`)
  std::string atom;
  struct Var {
    std::string name;    ///< as written after % in atom
    std::string domain;  ///< objects | places | levels
    size_t max_length = 0;  ///< > 0: lists of 1..max_length distinct elements of the domain
  };
  std::vector<Var> vars;
};

/// How tasks are dealt from the catalogue (the paper's protocol, as data). Objects are grouped
/// by the value of `class_attribute`; each class is shuffled, then training tasks and the test
/// task take, in order, the counts of `take`; what is left over, of every class, is shuffled
/// together and dealt as distractors (objects whose class attribute is withheld). Each entry of
/// `place_choices` is a set of places from which a repetition picks one for training: training
/// tasks block the others of the set, the test task blocks the one picked. A deal's `distinct`
/// names an attribute in which the objects it takes of one class all differ.
struct Generator {
  std::string class_attribute;              ///< "material"
  std::vector<std::string> classes;         ///< shuffled in this order
  size_t class_size = 0;                    ///< > 0: every class must have exactly this many objects
  std::vector<std::vector<std::string>> place_choices;
  struct Deal {
    size_t tasks = 1;
    std::vector<std::pair<std::string, size_t>> take;  ///< (class, count), in order
    size_t distractors = 0;
    std::vector<int> goal;                  ///< the group sizes (the goal fact)
    /// When set, an attribute whose values the objects a task takes of one class all differ in
    /// (so that every training task shows what the attribute decides); "" for none.
    std::string distinct;
  };
  Deal train, test;
};

/// The places, levels and anchor of the layout (the "layout" file: sites[].name, levels, anchor).
struct Layout {
  std::vector<std::string> places, levels;
  std::string anchor;
};

/// A task folder's manifest and what it refers to that is not Prolog text.
struct TaskSpec {
  std::string dir;          ///< the folder ("" for the compiled-in copy)
  std::string name, description;
  /// File names, relative to the folder.
  std::string background = "bk.pl", ground_truth = "h_gt.pl", objective_file = "objective.pl",
              stages = "stages.txt", catalogue = "catalogue.json", layout_file = "world.json";
  /// Predicates of a task's facts: object(O), blocked(P), goal([sizes...]).
  std::string object_pred, blocked_pred, goal_pred;
  Objective objective;
  std::vector<ExampleTemplate> examples;
  std::vector<QueryTemplate> rule_match;
  Generator generator;
  Layout layout;
  std::map<std::string, double> negative_rate;  ///< per target; absent: 1
  /// Published figures of this task (for example the paper's demonstrations needed), printed
  /// beside strata's; may be empty.
  std::map<std::string, double> reference;
  std::string reference_name;  ///< what `reference` is ("paper")
  /// robustness.level_values: the attribute whose k-th value an object at level k needs (the
  /// block world's material), for the robustness report's plan events; "" for none.
  std::string level_values;

  /// Parses task.json's text; `read(name)` returns the text of a file of the folder (the
  /// layout is read through it). Throws WorldError(file, reason).
  static TaskSpec parse(std::string_view json, const std::string& file,
                        const std::function<std::string(const std::string&)>& read);
  /// Reads DIR/task.json (and DIR's layout file). Throws WorldError naming the file.
  static TaskSpec load(const std::string& dir);
};

/// Reads a file of at most 64 MB; throws WorldError(path, reason).
std::string read_task_file(const std::string& path);

/// Substitutes %NAME in a template: the longest NAME of `values` that matches wins.
std::string fill_template(const std::string& text, const std::vector<std::pair<std::string, std::string>>& values);

}  // namespace strata::world
