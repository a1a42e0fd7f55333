// strata/domain/world.hpp — the block-assembly world: its data files, catalogue and tasks.
//
// The world's data (datasets/block_assembly: bk.pl, h_gt.pl, objective.pl, catalogue.json,
// stages.txt and the biases) is compiled into the library (embedded_world()), and can be read from
// a directory instead (load_world()). A repetition of the paper's protocol deals the catalogue's
// 60 blocks, disjointly, to 4 training tasks and 1 test task (generate_repetition()).
//
// Example:
//   using namespace strata::domain;
//   World w = embedded_world();                                   // w.catalogue: world::Catalogue
//   Repetition r = generate_repetition(w.catalogue, /*seed=*/1, /*rep=*/0);
//   std::string facts = task_facts(r.train[0], w.catalogue);   // block/1, material/2, ... blocked/1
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

struct World {
  std::string bk, h_gt, objective;  ///< Prolog texts
  Catalogue catalogue;
  std::vector<Stage> stages;
  std::vector<std::string> levels = {"z1", "z2", "z3", "z4"};
  std::vector<std::string> sites = {"s11", "s12", "s13", "s21", "s22", "s23", "s31", "s32", "s33"};
  std::string anchor = "s22";
};

/// The world compiled into the library (the repository's datasets/block_assembly).
const World& embedded_world();
/// Reads DIR/bk.pl, h_gt.pl, objective.pl, catalogue.json, stages.txt and the biases it names.
World load_world(const std::string& dir);

struct Repetition {
  int index = 0;
  std::vector<Task> train;  ///< 4 training tasks
  Task test;
  std::string train_h, train_v;  ///< the horizontal and vertical anchor neighbours training uses
};

/// The paper's protocol, deterministic in (seed, rep): each material's blocks shuffled, training
/// tasks of 3 stone, 3 brick, 2 glass and 4 distractors (heights 2,3,3), a test task of 3 stone,
/// 3 brick, 2 glass, 1 wood and 3 distractors (heights 2,3,4), the distractors the blocks left
/// over; training uses one horizontal and one vertical neighbour of the anchor and blocks the
/// other two, the test task the reverse. Needs a catalogue of 15 blocks per material.
///
/// `spares` > 0 makes the test task one where choosing blocks and sites is a decision under
/// uncertainty (the training tasks and the spares = 0 deal are unchanged): per needed material
/// `spares` extra blocks of it (the first half, rounded up, look-alikes: a colour and shape that
/// a needed block of another material in the task has), `spares` look-alike distractors (plain
/// blocks drawn with a faint texture, strength 0.25-0.5, of a needed material), and each blocked
/// site's marker plain, faint (alpha 0.25-0.5) or partly hidden (40-75% under a card), one in
/// three each. Spares may be blocks the same repetition's training tasks hold (the catalogue has
/// 15 of each material); drawn from their own seed, so the same (seed, rep, spares) gives the same
/// task.
Repetition generate_repetition(const Catalogue& cat, uint64_t seed, int rep, int spares = 0);

/// Adds spares to a task as generate_repetition does (used by it; deterministic in its seed).
void add_spares(Task& task, const Catalogue& cat, uint64_t seed, int spares);

/// The task's facts: block/1, color/2, shape/2, material/2 (not for distractors), blocked/1,
/// goal_heights/1, one clause a line, in a fixed order.
std::string task_facts(const Task& task, const Catalogue& cat);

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
