// strata/prob/lineage.hpp — stage 1 of the probabilistic layer, second grounder: lineage.
//
// The tabled grounder (ProbLog::ground) grounds a ProbLog program from its queries. The lineage
// grounder answers goals of a plain Prolog program over a frame of weighted atoms directly: it
// runs the program, compiled so that each proof carries the list of probabilistic choices it
// uses, in the union world (every weighted atom with p > 0 taken as possible), and hands each
// proof over (Proof, ground.hpp) to the caller, with the goal's answer bindings. compile.hpp's
// proof_bdd() makes a proof a BDD; the disjunction of a goal's proofs is its lineage. It is the
// planner's grounder: candidate generation and grounding are one query per tower height.
//
// Supported: definite clauses, conjunction, disjunction, negation of ground goals (a negated
// goal's proofs are recorded, n(Proofs)), builtins, recursion (recursive predicates are tabled
// over the sets of choices their proofs use, so cyclic programs reach a fixpoint). Not supported
// (LineageUnsupported, then the caller uses the tabled grounder): probabilistic clauses and
// query/evidence in the program text, if-then-else, call/N, findall and the other meta-calls, a
// variable goal, negation of a non-ground goal, a step limit hit while finding proofs.
//
// Example:
//   LineageGrounder lg(program_text, "rules.pl", engine_options);
//   lg.begin_frame();
//   WeightedTerms w = WeightedTerms::read(atoms, groups);
//   for (const auto& a : w.atoms) if (a.p > 0) lg.add_fact(a.term);
//   std::vector<GroundProgram::Choice> choices = lg.add_choices(w);
//   BddManager m(0);
//   ChoiceEncoding enc = encode_choices(choices, m);
//   Bdd f = m.bdd_false();
//   lg.proofs("", "tower_site(S)", "S", [&](const auto&, const Proof& p) { f |= proof_bdd(p, enc.choice, m); });
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "strata/logic/engine.hpp"
#include "strata/prob/ground.hpp"

namespace strata::prob {

/// The program or a goal is outside what the lineage grounder takes (see the file comment).
class LineageUnsupported : public ProbLogError {
 public:
  using ProbLogError::ProbLogError;
};

class LineageGrounder {
 public:
  /// Consults `program` (plain Prolog) into a crisp engine made with `eo`, and the lineage
  /// interpreter beside it. Throws ProbLogError when the engine refuses the program.
  LineageGrounder(const std::string& program, const std::string& name, const logic::EngineOptions& eo);
  LineageGrounder(LineageGrounder&&) noexcept;
  LineageGrounder& operator=(LineageGrounder&&) noexcept;
  ~LineageGrounder();

  /// The crisp engine with the program and the current frame's facts: the caller's own queries
  /// (candidate generation) run there, in the union world. Its limits bound every proof search.
  logic::Engine& engine();
  /// Why the program cannot be ground by lineage ("" when it can).
  const std::string& unsupported() const;

  /// Starts a frame: the previous frame's facts, choices and tables are removed.
  void begin_frame();
  /// A fact of the frame (with a condition: `atom :- condition`), for crisp queries and proofs.
  void add_fact(const logic::Ast& atom, const std::optional<logic::Ast>& condition = std::nullopt);
  /// The frame's choices: one per weighted atom (group "w<i>"), one per head of each group
  /// (group "g<i>", heads in order), each with its ChoiceOrigin; those with p > 0 become
  /// clauses that record the choice in a proof. Compiles the program for lineage (once per
  /// frame). Throws LineageUnsupported for a program outside the supported subset.
  std::vector<GroundProgram::Choice> add_choices(const WeightedTerms& w);

  /// Runs `crisp` (Prolog text, may be empty: a generator run natively first) and then every
  /// proof of `goal` (Prolog text), calling `each` with the query (whose bindings include `var`
  /// and "Q", the instantiated goal, and those of `also`) and the proof. Throws
  /// LineageUnsupported for a construct outside the subset or a step limit hit; other limits
  /// throw strata::LimitExceeded; a bad goal text throws ProbLogError.
  void proofs(const std::string& crisp, const std::string& goal, const std::string& var,
              const std::function<void(const logic::Engine::Query&, const Proof&)>& each,
              const std::vector<std::string>& also = {});
  /// Proofs found so far in this frame.
  uint64_t proof_count() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace strata::prob
