// The planner's internals shared by session.cpp (frames, candidates, grounding through prob's
// stages) and search.cpp (best-first search, explanations). See strata/plan/plan.hpp.
//
// Where a plan gets its probability: prob's stages do the work. A frame's weighted atoms are read
// once as terms (prob::WeightedTerms); candidates come from the crisp engine of a
// prob::LineageGrounder; each candidate's BDD comes from the lineage grounder's proofs
// (prob::proof_bdd) or from the tabled grounder's ground program (prob::compile); the choices'
// weights from prob::choice_probabilities + prob::sequential_weights (weigh.hpp); a plan's
// probability is a weighted model count (prob::WmcCircuit) of the conjunction of its
// candidates' BDDs and the evidence, divided by the evidence's.
#pragma once

#include <chrono>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "strata/plan/plan.hpp"
#include "strata/prob/compile.hpp"
#include "strata/prob/lineage.hpp"
#include "strata/prob/weigh.hpp"
#include "strata/prob/wmc.hpp"

namespace strata::plan::detail {

using prob::Bdd;
using Clock = std::chrono::steady_clock;

inline double ms_since(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}
std::string replace_all(std::string s, const std::string& from, const std::string& to);
/// Whether the objective's groups depend on their place (its group goal names %P).
inline bool groups_placed(const PlanOptions& o) { return o.objective.group_goal.find("%P") != std::string::npos; }
std::string list_text(const std::vector<std::string>& xs);
/// The text the grounder gives an atom (print/1 style); PlanError naming `what` when unreadable.
std::string normalise(const std::string& atom, const std::string& what);

struct Candidate {
  std::vector<std::string> items;  // blocks (towers) or sites
  Bdd bdd;
  uint32_t root = 0;               // its root in the slot's circuit
  double p = 0;
  std::vector<uint64_t> mask;      // blocks used (towers)
  std::string place;               // groups whose goal names their place (%P): that place; else ""
};

/// A frame's compiled structure: reused while the next frame has the same atoms (then only the
/// weights change).
struct Structure {
  std::unique_ptr<prob::BddManager> mgr;  // first: destroyed after the handles below
  std::vector<prob::GroundProgram::Choice> choices;
  std::vector<std::string> choice_name;   // for explanations
  std::vector<Bdd> choice_bdd;            // per choice (compile.hpp's encoding)
  Bdd evidence;
  std::vector<std::vector<Candidate>> slots;   // 0: site lists; 1..n: towers per height
  std::vector<prob::WmcCircuit> slot_circuit;  // per slot: one root per candidate (bdd & evidence)
  std::vector<std::string> blocks;             // block table for masks
  std::vector<std::string> levels;
  std::vector<std::pair<std::string, Bdd>> stage_atoms, tower_atoms, site_atoms;
  size_t ground_atoms = 0;
  std::string grounding;                // "lineage" or "problog"
  std::string fallback;                 // why the lineage grounder was not used
  std::vector<double> choice_p;
  prob::LiteralWeights<prob::ProbabilitySemiring> w;
  double p_evidence = 1;
  // True when any two candidates that can be in one plan (different slots, no common block)
  // depend on disjoint sets of choices: a plan's parts are then independent, its probability
  // is the product of theirs, and products of the remaining slots' best candidates bound it.
  bool independent = false;
  double generate_ms = 0, ground_ms = 0, compile_ms = 0;
  std::map<std::string, Bdd> lazy_towers;  // lineage mode: tower stage atoms ground so far
};

}  // namespace strata::plan::detail

namespace strata::plan {

struct Session::Impl {
  using Structure = detail::Structure;
  using Bdd = prob::Bdd;
  std::string program, name;
  PlanOptions opts;
  std::string signature, opts_signature;
  std::unique_ptr<Structure> st;
  std::unique_ptr<prob::LineageGrounder> grounder;  // the crisp engine with the program consulted
  uint64_t engine_steps = 0;                        // the max_steps the engine was made with

  std::string options_key() const;
  static std::string frame_signature(const std::vector<logic::WeightedAtom>& atoms,
                                     const std::vector<logic::CategoricalGroup>& groups);
  void load_engine();
  void begin_frame();
  /// The plan's deadline (timeout from now) and memory ceiling, for every engine query of it.
  void plan_limits(logic::Limits& l) const;

  void build(const std::vector<logic::WeightedAtom>& atoms, const std::vector<logic::CategoricalGroup>& groups);
  void tabled_candidates(Structure& s, const prob::WeightedTerms& w,
                      const std::vector<std::vector<std::pair<std::vector<std::string>, std::string>>>& towers);
  void lineage_candidates(Structure& s, const prob::WeightedTerms& w);
  /// Lineage mode: the BDD of a ground goal in the current frame (all its proofs).
  Bdd lineage_of(Structure& s, const std::string& goal);
  void set_weights(Structure& s, const std::vector<logic::WeightedAtom>& atoms,
                   const std::vector<logic::CategoricalGroup>& groups);
  double probability(const Structure& s, const Bdd& f) const;
  std::vector<Influence> explain(const Structure& s, const Bdd& f, double pf, size_t max) const;
  void search(Structure& s, Result& res);
};

}  // namespace strata::plan
