// strata/domain/world.hpp — a task folder loaded: its data files, catalogue, stages and tasks.
//
// A task folder (docs/tasks.md) holds task.json and the files it names. The block world's
// (datasets/block_assembly) is compiled into the library (embedded_world()), the default; any
// folder can be read instead (load_world()). A repetition of the task's protocol deals the
// catalogue's objects, disjointly, to training tasks and a test task (generate_repetition()).
//
// Example:
//   using namespace strata::domain;
//   World w = embedded_world();                                   // w.catalogue: world::Catalogue
//   Repetition r = generate_repetition(w, /*seed=*/1, /*rep=*/0);
//   std::string facts = task_facts(r.train[0], w);   // block/1, color/2, ... blocked/1
//   // program of the task under the ground truth: w.bk + facts + w.h_gt + w.objective
//
// Errors: load_world / parse_stages (and world::Catalogue::parse) throw WorldError (file and reason).
#pragma once

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "strata/world/task.hpp"
#include "strata/world/vocabulary.hpp"

namespace strata::domain {

// The catalogue, its blocks, a task and the world's error are the world vocabulary's
// (strata/world/vocabulary.hpp), shared with perception and the planner.
using world::Block;
using world::Catalogue;
using world::Task;
using world::WorldError;

/// One target of the staged learner: its name, its bias (Popper syntax) and the clauses injected
/// into the background knowledge after it is learned.
struct Stage {
  std::string target;
  std::string bias_file;  ///< as written in stages.txt (relative to the world's directory)
  std::string bias;       ///< the bias text
  std::vector<std::string> inject;
};

/// Parses stages.txt; `read_bias(path)` returns the text of a bias file named there.
std::vector<Stage> parse_stages(std::string_view text, const std::string& file,
                                const std::function<std::string(const std::string&)>& read_bias);

/// A task folder, loaded: its Prolog texts, catalogue, stages and manifest (world::TaskSpec,
/// task.json). Everything the domain layer does with a world it reads from here.
struct World {
  std::string bk, h_gt, objective;  ///< Prolog texts
  Catalogue catalogue;
  std::vector<Stage> stages;
  world::TaskSpec spec;             ///< task.json
  std::vector<std::string> levels;  ///< spec.layout.levels
  std::vector<std::string> sites;   ///< spec.layout.places
  std::string anchor;               ///< spec.layout.anchor
  std::string dir;                  ///< the folder ("" for the compiled-in block world)
};

/// The block world compiled into the library (the repository's datasets/block_assembly), the
/// default task.
const World& embedded_world();
/// Reads the task folder DIR: task.json and the files it names (the background knowledge, the
/// ground truth, the objective, the catalogue, the layout, stages.txt and the biases it names).
/// Throws WorldError naming the file.
World load_world(const std::string& dir);
/// `w` with the stage list of the stages file `file` instead of its own: a path, or the name of a
/// file of the task folder (of the compiled-in block world: stages.txt, the default, the paper's
/// three targets, tower_site/1 in one stage with an invented neighbour predicate, and
/// stages_neighbour.txt, which learns tower_site/1 over an auxiliary anchor_neighbour/1 stage). Bias files are
/// named relative to the stages file. Throws WorldError naming the file.
World with_stages(const World& w, const std::string& file);

struct Repetition {
  int index = 0;
  std::vector<Task> train;  ///< the training tasks (generator.train.tasks)
  Task test;
  std::vector<std::string> train_places;  ///< per generator.place_choices entry, the place training uses
};

/// The task generator of task.json (world::Generator; the paper's protocol for the block world),
/// deterministic in (seed, rep): each class's objects shuffled (in the order of
/// generator.classes), the training tasks and then the test task take their counts of each class
/// in order, the objects left over are shuffled together and dealt as distractors; of each set
/// of generator.place_choices one place is picked for training (the training tasks block the
/// others of the set, the test task blocks the picked one). For the block world: training tasks
/// of 3 stone, 3 brick, 2 glass and 4 distractors (heights 2,3,3), a test task of 3 stone,
/// 3 brick, 2 glass, 1 wood and 3 distractors (heights 2,3,4); training uses one horizontal and
/// one vertical neighbour of the anchor. Throws WorldError when the catalogue cannot supply the
/// deal.
///
/// `spares` > 0 makes the test task one where choosing objects and places is a decision under
/// uncertainty (the training tasks and the spares = 0 deal are unchanged): per needed class
/// `spares` extra objects of it (the first half, rounded up, look-alikes: the other attributes'
/// values that a needed object of another class in the task has), `spares` look-alike
/// distractors (plain objects drawn with a faint texture, strength 0.25-0.5, of a needed class),
/// and each blocked place's marker plain, faint (alpha 0.25-0.5) or partly hidden (40-75% under a
/// card), one in three each. Spares may be objects the same repetition's training tasks hold;
/// drawn from their own seed, so the same (seed, rep, spares) gives the same task.
Repetition generate_repetition(const World& world, uint64_t seed, int rep, int spares = 0);

/// Adds spares to a task as generate_repetition does (used by it; deterministic in its seed).
void add_spares(Task& task, const World& world, uint64_t seed, int spares);

/// The task's facts, one clause a line, in a fixed order: the object predicate for each object,
/// then each object's attributes in the catalogue's order (an attribute withheld for
/// distractors left out for them), the blocked places, the goal fact.
std::string task_facts(const Task& task, const World& world);

/// Deterministic pseudo-random numbers (splitmix64), the same on every platform.
class Rng {
 public:
  explicit Rng(uint64_t seed) : s_(seed) {}
  uint64_t next();
  /// Uniform in [0, n), n > 0.
  uint64_t below(uint64_t n);
  double uniform();  ///< in [0, 1)
  template <class T>
  void shuffle(std::vector<T>& v) {
    for (size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[below(i)]);
  }

 private:
  uint64_t s_;
};

/// A seed derived from a seed and a few integers (stable).
uint64_t derive_seed(uint64_t seed, uint64_t a, uint64_t b = 0, uint64_t c = 0);

}  // namespace strata::domain
