// src/ilp/tester.hpp — testing hypotheses against examples with the logic engine (internal).
//
// One Tester per learning task: it owns an Engine with the background knowledge loaded once,
// the examples as prepared goals, and adds a hypothesis (one clause or a whole recursive
// program) in an engine layer that is dropped in O(1) after the test.
//
// Example:
//   Tester t(task, lang, opts);
//   t.load({&clause});
//   Outcome o = t.run(true, 3);   // is positive example 3 entailed?
//   t.unload();
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "exset.hpp"
#include "lang.hpp"
#include "strata/ilp/learner.hpp"
#include "strata/logic/engine.hpp"

namespace strata::ilp::detail {

/// The clause as a term (see Tester::clause_ast).
logic::Ast clause_ast(const Lang& lang, const Clause& c, bool ground_head);

enum class Outcome : uint8_t { no, yes, unknown };

class Tester {
 public:
  /// Loads the background knowledge (throws TaskError when it does not load or a body
  /// predicate of the bias is not defined by it) and prepares the examples.
  Tester(const Task& task, const Lang& lang, const LearnOptions& opts, LearnStats& stats);

  uint32_t num_pos() const { return uint32_t(pos_.size()); }
  uint32_t num_neg() const { return uint32_t(neg_.size()); }
  /// Weight of positive / negative example i (in the tester's order).
  double pos_weight(uint32_t i) const { return pos_[i].weight; }
  double neg_weight(uint32_t i) const { return neg_[i].weight; }

  /// Adds the clauses of a hypothesis (in a new engine layer).
  void load(const std::vector<const Clause*>& prog);
  /// Removes the loaded hypothesis.
  void unload();
  /// Runs positive (pos) or negative example i against the background and the loaded hypothesis.
  /// A hypothesis with a recursive clause is first run with a smaller step bound (a tenth of
  /// LearnOptions::max_steps, at least 1000; most that exceed it never terminate): an example cut
  /// off by it is unknown, and run_full() decides it with the full bound where it matters.
  Outcome run(bool pos, uint32_t i);
  /// Like run(), with the full step bound.
  Outcome run_full(bool pos, uint32_t i);
  /// True when the loaded hypothesis is run with the smaller bound.
  bool quick() const { return quick_; }

  /// The clause as a term `Head :- Body` with variables named A, B, ... in order of appearance,
  /// body literals in the order to run them (`ground_head`: every head argument is bound).
  logic::Ast clause_ast(const Clause& c, bool ground_head) const;
  std::string clause_text(const Clause& c) const;

  const std::vector<std::string>& warnings() const { return warnings_; }

 private:
  struct Ex {
    logic::Ast goal;
    logic::Ast call;  ///< the goal calling the example's clause (see the constructor)
    double weight;
  };
  const Lang& lang_;
  LearnStats& stats_;
  std::unique_ptr<logic::Engine> engine_;
  std::vector<Ex> pos_, neg_;
  std::vector<std::string> warnings_;
  size_t mark_ = 0;
  bool loaded_ = false;
  bool quick_ = false;
  uint64_t full_steps_ = 0, quick_steps_ = 0;

  void load_background(const Task& task);
  void check_body_preds(const std::string& bk_name);
};

}  // namespace strata::ilp::detail
