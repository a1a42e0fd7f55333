// The probabilistic planner's frames (see strata/plan/plan.hpp): candidate generation in the
// crisp engine, and grounding through prob's stages (session_impl.hpp says which). The search is
// in search.cpp.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <ctime>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <unordered_map>

#include "session_impl.hpp"
#include "strata/logic/engine.hpp"
#include "strata/logic/parser.hpp"
#include "strata/logic/writer.hpp"
#include "strata/prob/problog.hpp"

namespace strata::plan {

using namespace detail;
using prob::Var;

namespace {
// The option a LimitExceeded corresponds to.
std::string limit_name(const LimitExceeded& e) {
  if (e.limit() == "time") return "timeout";
  if (e.limit() == "memory") return "max_memory";
  if (e.limit() == "depth") return "max_depth";
  return "max_steps";
}

// f(), with the probabilistic layer's errors as the planner's.
template <class F>
auto as_plan_error(F&& f) {
  try {
    return f();
  } catch (const prob::ProbLogError& e) {
    throw PlanError(e.what(), e.location());
  }
}

}  // namespace

namespace detail {
std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (size_t i = s.find(from); i != std::string::npos; i = s.find(from, i + to.size())) s.replace(i, from.size(), to);
  return s;
}

std::string list_text(const std::vector<std::string>& xs) {
  std::string s = "[";
  for (size_t i = 0; i < xs.size(); ++i) s += (i ? "," : "") + xs[i];
  return s + "]";
}
}  // namespace detail

namespace {

const logic::OpTable& default_ops() {
  static const logic::OpTable ops;
  return ops;
}

logic::Ast parse_ast(const std::string& text, const std::string& what) {
  return as_plan_error([&] { return prob::read_term(text, what); });
}

}  // namespace

std::string detail::normalise(const std::string& atom, const std::string& what) {
  return logic::format_term(parse_ast(atom, what), default_ops());
}

namespace {

std::vector<std::string> list_items(const logic::Ast& a) {
  std::vector<std::string> out;
  if (a.kind != logic::Ast::Kind::List || a.tail) return out;
  for (const auto& e : a.args) out.push_back(logic::format_term(e, default_ops()));
  return out;
}

// The items of a list answer (as list_items), through the engine's bulk path when every item
// is an atom that needs no quotes.
std::vector<std::string> list_items(const logic::Engine::Query& q, const std::string& var) {
  std::vector<std::string> out;
  auto plain = [](const std::string& a) {
    if (a.empty() || !(a[0] >= 'a' && a[0] <= 'z')) return false;
    for (char ch : a)
      if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_')) return false;
    return true;
  };
  if (q.atom_list(var, out) && std::all_of(out.begin(), out.end(), plain)) return out;
  return list_items(q.binding(var));
}

// Top-level queries are one goal: '$plan_q'((A, B, ...)) runs the conjunction from a clause.
std::string one_goal(const std::string& conj) { return "'$plan_q'((" + conj + "))"; }

// A group template with its list variable, size and place written in: %T -> t, %H -> h, %P -> p
// (the variable P unless given).
std::string group_text(const std::string& templ, const std::string& t, const std::string& h, const std::string& p = "P") {
  return replace_all(replace_all(replace_all(templ, "%T", t), "%H", h), "%P", p);
}

}  // namespace

std::string Session::Impl::options_key() const {
  std::ostringstream o;
  for (int h : opts.heights) o << h << ",";
  o << "|" << opts.objective.group_goal << "|" << opts.objective.places_goal << "|" << opts.objective.distinct_goal << "|" << opts.objective.group_generator
    << "|" << opts.objective.group_atom << "|" << opts.objective.places_atom << "|" << opts.objective.base_level << "|" << opts.objective.level_successor
    << "|" << opts.max_candidates << "|" << opts.max_steps << "|" << opts.lineage_steps << "|" << opts.grounding;
  for (const auto& q : opts.objective.stage_queries) o << "|" << q;
  return o.str();
}

std::string Session::Impl::frame_signature(const std::vector<logic::WeightedAtom>& atoms,
                                           const std::vector<logic::CategoricalGroup>& groups) {
  auto cls = [](double p) { return p <= 0 ? '0' : p >= 1 ? '1' : 'p'; };
  std::string s;
  for (const auto& a : atoms) s += a.atom + cls(a.p) + "\n";
  s += "--\n";
  for (const auto& g : groups) {
    s += g.condition + ":";
    for (const auto& a : g.atoms) s += a.atom + cls(a.p) + ";";
    s += "\n";
  }
  return s;
}

void Session::Impl::load_engine() {
  engine_steps = opts.max_steps;
  logic::EngineOptions eo;
  eo.limits.max_steps = opts.max_steps;
  eo.limits.max_depth = 200'000;
  if (opts.max_memory_mb > 0)
    eo.limits.max_memory_mb = std::min(eo.limits.max_memory_mb, opts.max_memory_mb);
  eo.unknown_fails = true;
  grounder.reset();
  grounder = as_plan_error([&] { return std::make_unique<prob::LineageGrounder>(program, name, eo); });
}

// The frame's facts, and the program compiled for lineage, go in a layer of the engine above the
// program; the previous frame's layer is removed first.
void Session::Impl::begin_frame() {
  if (!grounder || engine_steps != opts.max_steps) load_engine();
  grounder->begin_frame();
  plan_limits(grounder->engine().options().limits);
}

void Session::Impl::plan_limits(logic::Limits& l) const {
  l.deadline = {};
  if (opts.timeout > 0 && opts.timeout < logic::kNoTimeLimit)
    l.deadline = std::chrono::steady_clock::now() + std::chrono::microseconds(int64_t(opts.timeout * 1e6));
  l.max_resident_bytes = opts.max_memory_mb > 0 ? logic::resident_ceiling(size_t(opts.max_memory_mb) << 20) : 0;
}

// Weigh: the choices' probabilities in this frame, their literal weights, and every candidate's
// probability (one pass over each slot's circuit).
void Session::Impl::set_weights(Structure& s, const std::vector<logic::WeightedAtom>& atoms,
                                const std::vector<logic::CategoricalGroup>& groups) {
  s.choice_p = as_plan_error([&] { return prob::choice_probabilities(s.choices, atoms, groups); });
  s.w = prob::sequential_weights(s.choices, s.choice_p);
  prob::WmcCircuit ce(s.evidence);
  s.p_evidence = ce.evaluate(s.w)[0];
  if (s.p_evidence <= 0) throw PlanError("the evidence has probability 0");
  for (size_t i = 0; i < s.slots.size(); ++i) {
    if (s.slots[i].empty()) continue;
    const auto v = s.slot_circuit[i].evaluate(s.w);
    for (auto& c : s.slots[i]) c.p = v[c.root] / s.p_evidence;
  }
}

void Session::Impl::build(const std::vector<logic::WeightedAtom>& atoms,
                          const std::vector<logic::CategoricalGroup>& groups) {
  auto st_new = std::make_unique<Structure>();
  Structure& s = *st_new;
  const size_t n = opts.heights.size();
  if (opts.objective.empty() || opts.objective.places_goal.empty() || opts.objective.group_generator.empty() ||
      opts.objective.base_level.empty() || opts.objective.level_successor.empty() ||
      opts.objective.distinct_goal.empty())
    throw PlanError("no objective: PlanOptions::objective names what a plan is (a task folder's task.json \"plan\", "
                    "read by world::TaskSpec::load; see docs/tasks.md)");
  if (n == 0) throw PlanError("no group sizes (PlanOptions::heights: the task's goal)");
  for (int h : opts.heights)
    if (h <= 0) throw PlanError("tower height " + std::to_string(h) + " is not positive");

  // 1. Candidate towers in the union world (crisp engine).
  auto t0 = Clock::now();
  // The frame's facts, and the program compiled for lineage, go in a layer of the engine
  // above the program; the previous frame's layer is removed first.
  begin_frame();
  const prob::WeightedTerms w = as_plan_error([&] { return prob::WeightedTerms::read(atoms, groups); });
  for (const auto& a : w.atoms)
    if (a.p > 0) grounder->add_fact(a.term);
  for (const auto& g : w.groups)
    for (const auto& a : g.heads)
      if (a.p > 0) grounder->add_fact(a.term, g.condition);
  logic::Engine& engine = grounder->engine();
  std::vector<std::vector<std::pair<std::vector<std::string>, std::string>>> towers(n);  // (group, place)
  const bool placed = groups_placed(opts);
  auto generate = [&] {
   try {
    for (size_t i = 0; i < n; ++i) {
      std::string h = std::to_string(opts.heights[i]);
      std::string goal = group_text(opts.objective.group_generator, "T", h) + ", " + group_text(opts.objective.group_goal, "T", h);
      std::set<std::string> seen;
      auto q = engine.query(one_goal(goal));
      while (q.next()) {
        std::vector<std::string> items = list_items(q.binding("T"));
        if (items.size() != size_t(opts.heights[i])) continue;
        std::string place = placed ? logic::format_term(q.binding("P"), default_ops()) : std::string();
        if (!seen.insert(list_text(items) + "@" + place).second) continue;
        if (seen.size() > opts.max_candidates)
          throw PlanError("limit max_candidates (" + std::to_string(opts.max_candidates) +
                          ") hit: too many candidate towers of height " + h);
        towers[i].push_back({std::move(items), std::move(place)});
      }
    }
   } catch (const logic::LimitExceeded& e) {
    throw PlanError("limit " + limit_name(e) + " hit while generating candidate towers: " + std::string(e.what()));
   } catch (const logic::PrologError& e) {
    throw PlanError(std::string("candidate generation: ") + e.what());
   }
  };
  try {
    // Levels for the actions.
    s.levels.push_back(opts.objective.base_level);
    int maxh = *std::max_element(opts.heights.begin(), opts.heights.end());
    while (int(s.levels.size()) < maxh) {
      auto q = engine.query(opts.objective.level_successor + "(" + s.levels.back() + ", Next)");
      if (!q.next()) throw PlanError("no level after " + s.levels.back() + " (" + opts.objective.level_successor + "/2)");
      s.levels.push_back(logic::format_term(q.binding("Next"), default_ops()));
    }
  } catch (const logic::LimitExceeded& e) {
    throw PlanError("limit " + limit_name(e) + " hit while finding the levels: " + std::string(e.what()));
  } catch (const logic::PrologError& e) {
    throw PlanError(std::string("levels: ") + e.what());
  }

  // 2. Ground and compile: the lineage of each candidate from the crisp engine, or (for programs
  // the lineage interpreter does not take) the ProbLog layer's grounding.
  bool grounded = false;
  if (opts.grounding != "problog") {
    // In auto mode each lineage query gets at most lineage_steps (a program whose lineage
    // recursion does not end, a cycle through non-ground calls, goes to the ProbLog grounder
    // soon rather than after max_steps).
    auto& limits = engine.options().limits;
    const uint64_t steps = limits.max_steps;
    if (opts.grounding == "auto" && opts.lineage_steps && (!steps || opts.lineage_steps < steps))
      limits.max_steps = opts.lineage_steps;
    try {
      Structure tmp;
      tmp.levels = s.levels;
      lineage_candidates(tmp, w);
      s = std::move(tmp);  // s holds no BDDs yet
      grounded = true;
      limits.max_steps = steps;
    } catch (const prob::LineageUnsupported& u) {
      limits.max_steps = steps;
      if (opts.grounding == "lineage") throw PlanError(std::string("lineage grounding: ") + u.what());
      s.fallback = u.what();
    } catch (...) {
      limits.max_steps = steps;
      throw;
    }
  }
  if (!grounded) {
    t0 = Clock::now();
    generate();
    s.generate_ms = ms_since(t0);
    tabled_candidates(s, w, towers);
  }
  t0 = Clock::now();
  std::map<std::string, size_t> block_index;
  for (size_t i = 1; i <= n; ++i)
    for (auto& c : s.slots[i])
      for (const auto& b : c.items) block_index.emplace(b, 0);
  for (auto& [b, i] : block_index) {
    i = s.blocks.size();
    s.blocks.push_back(b);
  }
  const size_t words = (s.blocks.size() + 63) / 64;
  for (size_t i = 1; i <= n; ++i)
    for (auto& c : s.slots[i]) {
      c.mask.assign(words, 0);
      for (const auto& b : c.items) {
        size_t bi = block_index.at(b);
        c.mask[bi / 64] |= uint64_t(1) << (bi % 64);
      }
    }
  for (auto& slot : s.slots) {
    std::vector<Bdd> roots;
    for (auto& c : slot) {
      c.root = uint32_t(roots.size());
      roots.push_back(c.bdd & s.evidence);
    }
    if (roots.empty()) roots.push_back(s.mgr->bdd_false());
    s.slot_circuit.emplace_back(std::span<const Bdd>(roots));
  }
  // Independence of the parts of any plan (see Structure::independent).
  s.independent = s.evidence.is_true();
  {
    std::unordered_map<Var, std::vector<std::pair<size_t, size_t>>> occ;
    for (size_t i = 0; i <= n && s.independent; ++i)
      for (size_t j = 0; j < s.slots[i].size(); ++j)
        for (Var v : s.slots[i][j].bdd.support()) occ[v].push_back({i, j});
    for (const auto& [v, list] : occ) {
      if (!s.independent) break;
      bool several = false;
      for (const auto& x : list) several |= x.first != list[0].first;
      if (!several) continue;
      std::vector<uint64_t> common(words, ~uint64_t(0));
      for (const auto& [i, j] : list)
        for (size_t w = 0; w < words; ++w) common[w] &= i == 0 ? 0 : s.slots[i][j].mask[w];
      bool shared_block = false;
      for (uint64_t w : common) shared_block |= w != 0;
      if (!shared_block) s.independent = false;  // (conservative: pairs might still all overlap)
    }
  }
  s.compile_ms += ms_since(t0);
  st = std::move(st_new);
}

void Session::Impl::lineage_candidates(Structure& s, const prob::WeightedTerms& w) {
  const size_t n = opts.heights.size();
  auto t0 = Clock::now();
  // Choices: one per weighted atom, one per head of each group (prob's sequential encoding).
  s.mgr = std::make_unique<prob::BddManager>(0);
  prob::BddManager& m = *s.mgr;
  s.evidence = m.bdd_true();
  s.choices = grounder->add_choices(w);
  s.choice_bdd = prob::encode_choices(s.choices, m).choice;
  for (const auto& c : s.choices) s.choice_name.push_back(c.atom);
  // Every proof of a goal (after the crisp generator `crisp`), as a BDD.
  auto lineage = [&](const std::string& crisp, const std::string& goal, const std::string& var,
                     const std::function<void(const logic::Engine::Query&, Bdd)>& each,
                     const std::vector<std::string>& also = {}) {
    try {
      grounder->proofs(crisp, goal, var, [&](const logic::Engine::Query& q, const prob::Proof& proof) {
        each(q, prob::proof_bdd(proof, s.choice_bdd, m));
      }, also);
    } catch (const prob::LineageUnsupported&) {
      throw;
    } catch (const LimitExceeded& e) {
      throw PlanError("limit " + limit_name(e) + " hit while grounding: " + e.what());
    } catch (const prob::ProbLogError& e) {
      throw PlanError(e.what(), e.location());
    }
  };
  auto ground_goal = [&](const std::string& goal) {
    Bdd f = m.bdd_false();
    lineage("", goal, "Q", [&](const logic::Engine::Query&, Bdd c) { f |= c; });
    return f;
  };
  // Site lists.
  s.slots.assign(n + 1, {});
  {
    std::vector<std::string> order;
    std::map<std::string, std::pair<std::vector<std::string>, Bdd>> by;
    std::string goal = "length(S, " + std::to_string(n) + "), " + replace_all(opts.objective.places_goal, "%S", "S") + ", " +
                       replace_all(opts.objective.distinct_goal, "%S", "S");
    lineage("", goal, "S", [&](const logic::Engine::Query& q, Bdd c) {
      std::vector<std::string> items = list_items(q, "S");
      std::string key = list_text(items);
      auto it = by.find(key);
      if (it == by.end()) {
        order.push_back(key);
        by.emplace(key, std::make_pair(items, c));
      } else {
        it->second.second |= c;
      }
    });
    for (const auto& key : order) {
      auto& [items, f] = by.at(key);
      if (f.is_false() || items.size() != n) continue;
      Candidate c;
      c.items = items;
      c.bdd = f;
      s.slots[0].push_back(std::move(c));
    }
  }
  // Towers: one query per height generates them (crisp, union world) and collects each one's
  // lineage; likewise for the towers' stage atom.
  // A group whose goal names its place (%P) is a candidate per place: its key is "T@P".
  const bool placed = groups_placed(opts);
  auto per_tower = [&](int height, const std::string& templ, std::vector<std::string>& order,
                       std::map<std::string, std::pair<std::vector<std::string>, Bdd>>& by) {
    std::string h = std::to_string(height);
    lineage(group_text(opts.objective.group_generator, "T", h), group_text(templ, "T", h), "T",
            [&](const logic::Engine::Query& q, Bdd c) {
      std::vector<std::string> items = list_items(q, "T");
      if (items.size() != size_t(height)) return;
      std::string key = list_text(items);
      if (placed) key += "@" + logic::format_term(q.binding("P"), default_ops());
      auto it = by.find(key);
      if (it == by.end()) {
        if (by.size() >= opts.max_candidates)
          throw PlanError("limit max_candidates (" + std::to_string(opts.max_candidates) +
                          ") hit: too many candidate towers of height " + h);
        order.push_back(key);
        by.emplace(key, std::make_pair(std::move(items), c));
      } else {
        it->second.second |= c;
      }
    }, placed ? std::vector<std::string>{"P"} : std::vector<std::string>{});
  };
  std::map<int, std::pair<std::vector<std::string>, std::map<std::string, std::pair<std::vector<std::string>, Bdd>>>> made;
  for (size_t i = 0; i < n; ++i) {
    auto it = made.find(opts.heights[i]);
    if (it == made.end()) {
      it = made.emplace(opts.heights[i], std::make_pair(std::vector<std::string>{},
                                                        std::map<std::string, std::pair<std::vector<std::string>, Bdd>>{}))
               .first;
      per_tower(opts.heights[i], opts.objective.group_goal, it->second.first, it->second.second);
    }
    for (const auto& key : it->second.first) {
      const auto& [items, f] = it->second.second.at(key);
      if (f.is_false()) continue;
      Candidate c;
      c.items = items;
      c.bdd = f;
      if (placed) c.place = key.substr(key.rfind('@') + 1);
      s.slots[i + 1].push_back(std::move(c));
    }
  }
  // Stage atoms.
  for (const auto& sq : opts.objective.stage_queries) {
    std::vector<std::string> order;
    std::map<std::string, Bdd> by;
    lineage("", sq, "Q", [&](const logic::Engine::Query& q, Bdd c) {
      const logic::Ast a = q.binding("Q");
      if (!a.is_ground()) return;  // (a non-ground answer is deterministic or an error in ProbLog)
      std::string key = logic::format_term(a, default_ops());
      auto it = by.find(key);
      if (it == by.end()) {
        order.push_back(key);
        by.emplace(key, c);
      } else {
        it->second |= c;
      }
    });
    for (const auto& key : order) s.stage_atoms.push_back({key, by.at(key)});
  }
  // (The towers' stage atoms are ground on demand: those of the plans returned, see search().)
  for (const auto& c : s.slots[0]) {
    if (opts.objective.places_atom.empty()) break;  // (no stage atom of place lists)
    std::vector<std::string> r(c.items.rbegin(), c.items.rend());
    std::string t = normalise(replace_all(replace_all(opts.objective.places_atom, "%S", list_text(c.items)), "%R", list_text(r)),
                              "site atom");
    s.site_atoms.push_back({t, ground_goal(t)});
  }
  s.ground_atoms = grounder->proof_count();
  s.grounding = "lineage";
  s.ground_ms = ms_since(t0);
}

Bdd Session::Impl::lineage_of(Structure& s, const std::string& goal) {
  Bdd f = s.mgr->bdd_false();
  try {
    grounder->proofs("", goal, "Q", [&](const logic::Engine::Query&, const prob::Proof& proof) {
      f |= prob::proof_bdd(proof, s.choice_bdd, *s.mgr);
    });
  } catch (const std::exception& e) {
    throw PlanError("lineage of " + goal + ": " + e.what());
  }
  return f;
}

void Session::Impl::tabled_candidates(Structure& s, const prob::WeightedTerms& w,
                                   const std::vector<std::vector<std::pair<std::vector<std::string>, std::string>>>& towers) {
  const size_t n = opts.heights.size();
  auto t0 = Clock::now();
  // 2. Ground the candidates' queries with the ProbLog layer.
  t0 = Clock::now();
  std::ostringstream extra;
  const bool placed = groups_placed(opts);
  extra << "\n'$plan_tower'(T, H, P) :- " << group_text(opts.objective.group_goal, "T", "H") << ".\n";
  extra << "'$plan_sites'(S) :- length(S, " << n << "), " << replace_all(opts.objective.places_goal, "%S", "S") << ", "
        << replace_all(opts.objective.distinct_goal, "%S", "S") << ".\n";
  extra << "query('$plan_sites'(_S)).\n";
  for (size_t i = 0; i < n; ++i)
    for (const auto& [t, p] : towers[i])
      extra << "query('$plan_tower'(" << list_text(t) << "," << opts.heights[i] << "," << (placed ? p : std::string("none"))
            << ")).\n";
  for (const auto& q : opts.objective.stage_queries) extra << "query(" << q << ").\n";
  prob::ProbLogOptions po;
  po.limits.max_steps = opts.max_steps;
  po.limits.deadline = grounder->engine().options().limits.deadline;  // the plan's
  po.limits.max_resident_bytes = grounder->engine().options().limits.max_resident_bytes;
  prob::GroundProgram g;
  try {
    prob::ProbLog pl = prob::ProbLog::from_string(program + extra.str(), name, po);
    pl.add_weighted(w);
    g = pl.ground();
  } catch (const prob::ProbLogError& e) {
    throw PlanError(e.what(), e.location());
  } catch (const logic::LimitExceeded& e) {
    throw PlanError("limit " + limit_name(e) + " hit while grounding: " + std::string(e.what()));
  }
  s.ground_ms = ms_since(t0);

  // 3. Compile (prob::compile: the choices' encoding, every ground atom's BDD, the evidence).
  t0 = Clock::now();
  s.mgr = std::make_unique<prob::BddManager>(0);
  prob::CompiledProgram compiled = as_plan_error([&] { return prob::compile(g, *s.mgr, {}, name); });
  s.choice_bdd = std::move(compiled.encoding.choice);
  const std::vector<Bdd>& atom_bdd = compiled.atom;
  s.evidence = compiled.evidence;
  std::unordered_map<std::string, uint32_t> atom_id;
  for (uint32_t a = 0; a < g.atoms.size(); ++a) atom_id.emplace(g.atoms[a], a);
  // Choices keep their origin (a weighted atom or group of the frame, or the program's own).
  s.choices = g.choices;
  for (const auto& c : s.choices) {
    if (!c.atom.empty()) s.choice_name.push_back(c.atom);
    else if (c.origin.kind == prob::ChoiceOrigin::Kind::group)
      s.choice_name.push_back(w.groups.at(c.origin.index).heads.at(c.head).text);
    else s.choice_name.push_back(c.group + "#" + std::to_string(c.head));
  }

  // Candidates per slot, from the queries.
  s.slots.assign(n + 1, {});
  for (uint32_t qa : g.queries) {
    logic::Ast a = parse_ast(g.atoms[qa], "query answer");
    if (a.is_compound("$plan_sites", 1)) {
      Candidate c;
      c.items = list_items(a.args[0]);
      c.bdd = atom_bdd[qa];
      if (c.items.size() == n && !c.bdd.is_false()) s.slots[0].push_back(std::move(c));
    } else if (a.is_compound("$plan_tower", 3)) {
      Candidate c;
      c.items = list_items(a.args[0]);
      c.bdd = atom_bdd[qa];
      if (placed) c.place = logic::format_term(a.args[2], default_ops());
      if (c.bdd.is_false()) continue;
      int h = int(a.args[1].ival);
      for (size_t i = 0; i < n; ++i)
        if (opts.heights[i] == h) s.slots[i + 1].push_back(c);
    } else {
      s.stage_atoms.push_back({g.atoms[qa], atom_bdd[qa]});
    }
  }
  // Stage atoms of towers and site lists (when the rules have them).
  std::set<std::string> seen_tower;
  for (size_t i = 1; i <= n; ++i)
    for (const auto& c : s.slots[i]) {
      std::string t = normalise(group_text(opts.objective.group_atom, list_text(c.items), std::to_string(c.items.size()),
                                           c.place), "tower atom");
      auto it = atom_id.find(t);
      if (it != atom_id.end() && seen_tower.insert(t).second) s.tower_atoms.push_back({t, atom_bdd[it->second]});
    }
  for (const auto& c : s.slots[0]) {
    if (opts.objective.places_atom.empty()) break;  // (no stage atom of place lists)
    std::vector<std::string> r(c.items.rbegin(), c.items.rend());
    std::string t = normalise(replace_all(replace_all(opts.objective.places_atom, "%S", list_text(c.items)), "%R", list_text(r)),
                              "site atom");
    auto it = atom_id.find(t);
    if (it != atom_id.end()) s.site_atoms.push_back({t, atom_bdd[it->second]});
  }
  s.ground_atoms = g.atoms.size();
  s.grounding = "problog";
  s.compile_ms = ms_since(t0);
}

Session::Session(std::string program, PlanOptions opts, std::string name) : impl_(std::make_unique<Impl>()) {
  impl_->program = std::move(program);
  impl_->name = std::move(name);
  impl_->opts = std::move(opts);
  impl_->load_engine();
}
Session::Session(Session&&) noexcept = default;
Session& Session::operator=(Session&&) noexcept = default;
Session::~Session() = default;
PlanOptions& Session::options() { return impl_->opts; }

namespace {
double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
}
}  // namespace

Result Session::plan(const std::vector<logic::WeightedAtom>& atoms, const std::vector<logic::CategoricalGroup>& groups) {
  auto t0 = Clock::now();
  const double c0 = thread_cpu_ms();
  Impl& m = *impl_;
  if (m.grounder) m.plan_limits(m.grounder->engine().options().limits);  // this plan's deadline and memory, not a past one's
  Result res;
  std::string sig = Impl::frame_signature(atoms, groups);
  std::string osig = m.options_key();
  if (m.st && sig == m.signature && osig == m.opts_signature) {
    res.stats.reused = true;
  } else {
    m.st.reset();
    m.signature.clear();
    m.build(atoms, groups);
    m.signature = sig;
    m.opts_signature = osig;
    res.stats.generate_ms = m.st->generate_ms;
    res.stats.ground_ms = m.st->ground_ms;
    res.stats.compile_ms = m.st->compile_ms;
  }
  Structure& s = *m.st;
  auto tw = Clock::now();
  m.set_weights(s, atoms, groups);
  double weights_ms = ms_since(tw);
  res.stats.ground_atoms = s.ground_atoms;
  res.stats.choices = s.choices.size();
  res.stats.grounding = s.grounding;
  res.stats.fallback = s.fallback;
  res.stats.independent = s.independent;
  for (size_t i = 1; i < s.slots.size(); ++i) {
    size_t c = 0;
    for (const auto& x : s.slots[i]) c += x.p > 0;
    res.stats.candidates.push_back(c);
  }
  for (const auto& x : s.slots[0]) res.stats.site_lists += x.p > 0;
  m.search(s, res);
  res.stats.search_ms += weights_ms;
  res.stats.total_ms = ms_since(t0);
  res.stats.cpu_ms = thread_cpu_ms() - c0;
  return res;
}

Result plan(const std::string& program, const std::vector<logic::WeightedAtom>& atoms,
            const std::vector<logic::CategoricalGroup>& groups, const PlanOptions& opts) {
  Session s(program, opts);
  return s.plan(atoms, groups);
}

}  // namespace strata::plan
