// src/ilp/tester.hpp — testing hypotheses against examples with the logic engine (internal).
//
// One Tester per learning task: it owns an Engine with the background knowledge loaded once,
// the examples as prepared goals, and adds a hypothesis (one clause or a whole recursive
// program) in an engine layer that is dropped in O(1) after the test.
//
// run() tests one example per engine query. cover() finds every example a hypothesis entails in
// one query when that gives the same answers: its clauses are not recursive and each body
// predicate is defined by ground facts alone (checked once: only ground facts of it were read and
// a query of it with unbound arguments finds as many answers), so the head's answers with
// unbound arguments are ground where bound, and an example is entailed exactly when it matches
// one of them; within a step bound no larger than an example test's, no example test would
// have been cut off either (binding the head only prunes the facts-only proof tree).
//
// Example:
//   Tester t(task, lang, opts);
//   t.load({&clause});
//   Outcome o = t.run(true, 3);   // is positive example 3 entailed?
//   t.unload();
#pragma once

#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "exset.hpp"
#include "lang.hpp"
#include "strata/ilp/learner.hpp"
#include "strata/logic/engine.hpp"

namespace strata::ilp::detail {

/// The clause as a term (see Tester::clause_ast).
logic::Ast clause_ast(const Lang& lang, const Clause& c, bool ground_head);

enum class Outcome : uint8_t { no, yes, unknown };

/// Test outcomes shared by several searches of one task whose background knowledge differs only
/// in one predicate that some hypotheses call (predicate invention, invent.cpp: inv1's
/// definition): a hypothesis that does not call it has the same outcome in each, so it is run
/// once. Keyed by the hypothesis's clauses (their canonical keys: the searches' languages must
/// number the predicates alike). Unknown outcomes (limits, errors) are not kept. At most
/// `max_bytes` are held; past them nothing more is kept.
struct TestCache {
  struct Entry {
    std::vector<int8_t> run[2][2];  ///< [quick][positive]: per example, -1 not known, else Outcome
    bool cover_done = false, cover_ok = false;
    uint64_t cover_steps = 0;
    IdSet cover_pos, cover_neg;
  };
  std::unordered_map<std::string, Entry> map;
  size_t bytes = 0, max_bytes = size_t(256) << 20;
};

/// A task's background knowledge (its text, not background_clauses) loaded once into an engine
/// that several Testers of that task then use in turn (predicate invention's searches,
/// invent.cpp): each adds its own clauses in an engine layer and drops them when destroyed.
struct SharedBackground {
  std::unique_ptr<logic::Engine> engine;
  std::unordered_map<std::string, int64_t> facts;  ///< as Tester::facts_
  std::vector<std::string> warnings;
  bool in_use = false;                             ///< one Tester at a time
};

class Tester {
 public:
  /// Loads the background knowledge (throws TaskError when it does not load or a body
  /// predicate of the bias is not defined by it) and prepares the examples. With `shared`
  /// (made by share_background for the same task text), the text is not loaded again.
  Tester(const Task& task, const Lang& lang, const LearnOptions& opts, LearnStats& stats,
         SharedBackground* shared = nullptr);
  ~Tester();
  Tester(const Tester&) = delete;
  Tester& operator=(const Tester&) = delete;

  /// Loads `task.background` (the text) into an engine for Testers of tasks with that text.
  static std::unique_ptr<SharedBackground> share_background(const Task& task, const LearnOptions& opts);

  uint32_t num_pos() const { return uint32_t(pos_.size()); }
  uint32_t num_neg() const { return uint32_t(neg_.size()); }
  /// Weight of positive / negative example i (in the tester's order).
  double pos_weight(uint32_t i) const { return pos_[i].weight; }
  double neg_weight(uint32_t i) const { return neg_[i].weight; }

  /// Adds the clauses of a hypothesis (in a new engine layer, when a test first needs them: a
  /// hypothesis whose outcomes the cache holds is never compiled). The clauses must stay alive
  /// and unchanged until unload() or the next load().
  void load(const std::vector<const Clause*>& prog);
  /// Removes the loaded hypothesis.
  void unload();
  /// Lifts the deadline (LearnOptions::timeout) that every engine query has otherwise: the
  /// final tests of the program found go to the end.
  void clear_deadline();
  /// Runs positive (pos) or negative example i against the background and the loaded hypothesis.
  /// A hypothesis with a recursive clause is first run with a smaller step bound (a tenth of
  /// LearnOptions::max_steps, at least 1000; most that exceed it never terminate): an example cut
  /// off by it is unknown, and run_full() decides it with the full bound where it matters.
  Outcome run(bool pos, uint32_t i);
  /// Like run(), with the full step bound.
  Outcome run_full(bool pos, uint32_t i);
  /// True when the loaded hypothesis is run with the smaller bound.
  bool quick() const { return quick_; }

  /// True when cover() applies to the loaded hypothesis (see the header comment).
  bool can_cover() const { return loaded_ && cover_ok_; }
  /// The positives and negatives (sorted indices) the loaded hypothesis entails, found in one
  /// engine query of at most `max_steps` inference steps (capped below the per-example bound).
  /// False, with nothing learned, when it does not apply or hits the bound. Counts as one
  /// example test.
  bool cover(uint64_t max_steps, IdSet& pos, IdSet& neg);

  /// The clause as a term `Head :- Body` with variables named A, B, ... in order of appearance,
  /// body literals in the order to run them (`ground_head`: every head argument is bound).
  logic::Ast clause_ast(const Clause& c, bool ground_head) const;
  std::string clause_text(const Clause& c) const;

  const std::vector<std::string>& warnings() const { return warnings_; }

  /// Shares outcomes through `cache` for every hypothesis that does not call predicate
  /// `exempt` (see TestCache).
  void set_cache(TestCache* cache, const std::string& exempt);

 private:
  struct Ex {
    logic::Ast goal;
    logic::Ast call;  ///< the goal calling the example's clause (see the constructor)
    double weight;
  };
  const Lang& lang_;
  LearnStats& stats_;
  std::unique_ptr<logic::Engine> own_;  ///< the engine, unless shared
  logic::Engine* engine_ = nullptr;
  SharedBackground* shared_ = nullptr;
  size_t shared_mark_ = 0;              ///< the layer this Tester's clauses are in (shared engine)
  std::vector<Ex> pos_, neg_;
  std::vector<std::string> warnings_;
  size_t mark_ = 0;
  bool loaded_ = false;
  bool compiled_ = false;          ///< the loaded hypothesis is in the engine (compile())
  std::vector<const Clause*> pending_;  ///< the loaded hypothesis's clauses (the caller's, see load())
  bool quick_ = false;
  uint64_t full_steps_ = 0, quick_steps_ = 0;
  TestCache* cache_ = nullptr;
  int exempt_ = -1;                      ///< the predicate whose callers are not cached
  TestCache::Entry* cur_ = nullptr;      ///< the loaded hypothesis's entry, if cached
  std::string key_;

  // cover(): ground facts read per predicate ("name/arity"; -1: it has a rule or a non-ground
  // fact), the body predicates defined by ground facts alone, and per head argument position an
  // index from the argument's key (ground_key) to the examples with it (positives 0..P-1,
  // negatives P + i).
  std::unordered_map<std::string, int64_t> facts_;
  std::vector<bool> fact_pred_;
  bool cover_ready_ = false;
  bool cover_ok_ = false;
  std::vector<std::vector<std::string>> ex_keys_;  ///< per example code, per position
  std::vector<std::unordered_map<std::string, std::vector<uint32_t>>> ex_index_;
  std::vector<uint8_t> hit_;  ///< cover(): the examples matched, by code

  bool cover_run(uint64_t max_steps, IdSet& pos, IdSet& neg);
  void compile();
  void load_background(const Task& task);
  void load_background_clauses(const Task& task);
  void check_body_preds(const std::string& bk_name);
  void prepare_cover();
  int64_t count_answers(const std::string& name, int arity, uint64_t max_steps);
};

}  // namespace strata::ilp::detail
