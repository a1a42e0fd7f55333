// The probabilistic planner: candidates, grounding, BDD compilation, best-first search,
// explanations (see strata/plan/plan.hpp).
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <ctime>
#include <functional>
#include <map>
#include <queue>
#include <set>
#include <sstream>
#include <unordered_map>

#include "strata/logic/engine.hpp"
#include "strata/logic/parser.hpp"
#include "strata/logic/writer.hpp"
#include "strata/plan/plan.hpp"
#include "strata/prob/bdd.hpp"
#include "strata/prob/problog.hpp"
#include "strata/prob/wmc.hpp"

namespace strata::plan {

namespace {
// The option a logic::LimitExceeded corresponds to.
std::string limit_name(const logic::LimitExceeded& e) {
  if (e.limit() == "time") return "timeout";
  if (e.limit() == "memory") return "max_memory";
  if (e.limit() == "depth") return "max_depth";
  return "max_steps";
}
}  // namespace

using prob::Bdd;
using prob::BddManager;
using prob::GroundProgram;
using prob::Var;
using Clock = std::chrono::steady_clock;

namespace {

double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (size_t i = s.find(from); i != std::string::npos; i = s.find(from, i + to.size())) s.replace(i, from.size(), to);
  return s;
}

std::string list_text(const std::vector<std::string>& xs) {
  std::string s = "[";
  for (size_t i = 0; i < xs.size(); ++i) s += (i ? "," : "") + xs[i];
  return s + "]";
}

const logic::OpTable& default_ops() {
  static const logic::OpTable ops;
  return ops;
}

logic::Ast parse_ast(const std::string& text, const std::string& what) {
  logic::OpTable ops;
  try {
    return logic::parse_term(text, what, ops).term;
  } catch (const logic::ParseError& e) {
    throw PlanError(what + ": " + e.what());
  }
}

// The text the grounder gives an atom (print/1 style).
std::string normalise(const std::string& atom, const std::string& what) {
  return logic::format_term(parse_ast(atom, what), default_ops());
}

bool is_ground(const logic::Ast& a) {
  if (a.kind == logic::Ast::Kind::Var) return false;
  for (const auto& x : a.args)
    if (!is_ground(x)) return false;
  return !a.tail || is_ground(*a.tail);
}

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

// A program or goal the lineage interpreter does not take (then the ProbLog layer grounds).
struct Unsupported : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// '$li'(Goal, L0, L): a proof of Goal in the union world, L the probabilistic choices it uses
// (choice ids, and n(Proofs) for a negated ground goal: none of its proofs' choice lists).
const char* const kLineageInterpreter = R"PL(
'$plan_q'(G) :- call(G).
'$li'(G, _, _) :- var(G), !, throw('$plan_unsupported'('a variable goal')).
'$li'(true, L, L) :- !.
'$li'((A, B), L0, L) :- !, '$li'(A, L0, L1), '$li'(B, L1, L).
'$li'((_ -> _ ; _), _, _) :- !, throw('$plan_unsupported'('if-then-else')).
'$li'((_ -> _), _, _) :- !, throw('$plan_unsupported'('if-then-else')).
'$li'((A ; B), L0, L) :- !, ( '$li'(A, L0, L) ; '$li'(B, L0, L) ).
'$li'('$ch'(I), L, [I|L]) :- !.
'$li'(\+ G, L, [n(Fs)|L]) :- !, '$li_neg'(G, Fs).
'$li'(not(G), L, [n(Fs)|L]) :- !, '$li_neg'(G, Fs).
'$li'(G, L0, L) :- '$ucall'(G, L0, L, C), !, call(C).
'$li'(G, _, _) :- functor(G, N, A), '$li_ctl'(N, A), !, throw('$plan_unsupported'(N/A)).
'$li'(G, L, L) :- call(G).
'$li_mem'(X, [F|Fs]) :- '$li_mem_'(Fs, F, X).
'$li_mem_'([], X, X).
'$li_mem_'([G|Gs], F, X) :- ( X = F ; '$li_mem_'(Gs, G, X) ).
'$li_open'([], T, T).
'$li_open'([X|Xs], T, [X|O]) :- '$li_open'(Xs, T, O).
'$li_app'([], L, L).
'$li_app'([X|T], L, [X|R]) :- '$li_app'(T, L, R).
'$li_neg'(G, Fs) :- ground(G), !, findall(F, '$li'(G, [], F), Fs).
'$li_neg'(_, _) :- throw('$plan_unsupported'('negation of a non-ground goal')).
'$li_ground'(G) :- ground(G), !.
'$li_ground'(_) :- throw('$plan_unsupported'('negation of a non-ground goal')).
'$li_ctl'(call, _). '$li_ctl'(findall, 3). '$li_ctl'(findall, 4). '$li_ctl'(forall, 2).
'$li_ctl'(aggregate_all, 3). '$li_ctl'(aggregate_all, 4). '$li_ctl'(bagof, 3). '$li_ctl'(setof, 3).
'$li_ctl'(once, 1). '$li_ctl'(ignore, 1). '$li_ctl'(catch, 3). '$li_ctl'('*->', 2). '$li_ctl'(maplist, _).
'$li_ctl'(include, 3). '$li_ctl'(exclude, 3). '$li_ctl'(foldl, _). '$li_ctl'(not, 1).
)PL";

// The program compiled for lineage (the interpreter above, partially evaluated): each user
// predicate p/n becomes '$l:p'(X1..Xn, L0, L), whose clauses thread the list of probabilistic
// choices a proof uses through their bodies; builtins are called directly. '$lc:p'/n+2 is the
// call (memoised for predicates with rules, see wrappers()); '$ucall'(p(X..), L0, L, Call) lets
// the interpreter dispatch a goal it is given at run time.
struct LineageCompiler {
  const std::set<std::pair<std::string, size_t>>& user;
  const std::set<std::pair<std::string, size_t>>& tabled;     // user predicates with rules
  const std::set<std::pair<std::string, size_t>>& recursive;  // those on a cycle of calls
  // Whether a call from a clause of the first to the second is on a cycle (same component).
  std::function<bool(const std::pair<std::string, size_t>&, const std::pair<std::string, size_t>&)> cyclic;
  std::pair<std::string, size_t> head_pred;  // of the clause being compiled
  int fresh = 0;

  logic::Ast var() { return logic::Ast::var("L$" + std::to_string(fresh++)); }
  static logic::Ast eq(logic::Ast a, logic::Ast b) { return logic::Ast::compound("=", {std::move(a), std::move(b)}); }
  static logic::Ast conj(logic::Ast a, logic::Ast b) { return logic::Ast::compound(",", {std::move(a), std::move(b)}); }
  static logic::Ast unsupported(logic::Ast what) {
    return logic::Ast::compound("throw", {logic::Ast::compound("$plan_unsupported", {std::move(what)})});
  }
  static bool control(const std::string& n, size_t a) {
    static const std::set<std::pair<std::string, size_t>> fixed = {
        {"findall", 3}, {"findall", 4}, {"forall", 2}, {"aggregate_all", 3}, {"aggregate_all", 4}, {"bagof", 3},
        {"setof", 3},   {"once", 1},    {"ignore", 1}, {"catch", 3},         {"*->", 2},           {"include", 3},
        {"exclude", 3}};
    return n == "call" || n == "maplist" || n == "foldl" || fixed.count({n, a});
  }
  static logic::Ast with(const std::string& name, const logic::Ast& g, std::vector<logic::Ast> extra) {
    std::vector<logic::Ast> args = g.kind == logic::Ast::Kind::Compound ? g.args : std::vector<logic::Ast>{};
    for (auto& x : extra) args.push_back(std::move(x));
    return args.empty() ? logic::Ast::atom(name) : logic::Ast::compound(name, std::move(args));
  }

  // The body goal b with the choices so far `in`: the goal to run, and the term the choices are
  // after it (`in` itself when b adds none, so that no unification goal is needed).
  struct Out {
    logic::Ast goal, out;
  };
  static Out plain(logic::Ast g, const logic::Ast& in) { return {std::move(g), in}; }
  Out body(const logic::Ast& b, const logic::Ast& in) {
    using K = logic::Ast::Kind;
    if (b.kind == K::Var) {
      logic::Ast o = var();
      return {logic::Ast::compound("$li", {b, in, o}), o};
    }
    if (b.is_atom("true") || b.is_atom("!")) return plain(logic::Ast::atom("true"), in);  // (a cut is not a choice: ignored, as ProbLog's grounding has none)
    if (b.is_compound(",", 2)) {
      Out x = body(b.args[0], in);
      Out y = body(b.args[1], x.out);
      if (x.goal.is_atom("true")) return y;
      if (y.goal.is_atom("true")) return {std::move(x.goal), std::move(y.out)};
      return {conj(std::move(x.goal), std::move(y.goal)), std::move(y.out)};
    }
    if ((b.is_compound(";", 2) && b.args[0].is_compound("->", 2)) || b.is_compound("->", 2))
      return plain(unsupported(logic::Ast::atom("if-then-else")), in);
    if (b.is_compound(";", 2)) {
      logic::Ast o = var();
      Out x = body(b.args[0], in), y = body(b.args[1], in);
      return {logic::Ast::compound(";", {conj(std::move(x.goal), eq(x.out, o)), conj(std::move(y.goal), eq(y.out, o))}), o};
    }
    if (b.is_compound("$ch", 1))
      return plain(logic::Ast::atom("true"), logic::Ast::list({b.args[0]}, std::make_unique<logic::Ast>(in)));
    if (b.is_compound("\\+", 1) || b.is_compound("not", 1)) {
      logic::Ast fs = var();
      Out g = body(b.args[0], logic::Ast::atom("[]"));
      logic::Ast all = logic::Ast::compound("findall", {g.out, std::move(g.goal), fs});
      logic::Ast n = logic::Ast::compound("n", {fs});
      return {conj(logic::Ast::compound("$li_ground", {b.args[0]}), std::move(all)),
              logic::Ast::list({n}, std::make_unique<logic::Ast>(in))};
    }
    if (b.kind != K::Atom && b.kind != K::Compound) return plain(b, in);  // (a type error when run, as before)
    if (user.count({b.name, b.arity()})) {
      logic::Ast o = var();
      // The call, specialised where the arguments show it: a predicate without rules, or a
      // call with a compound argument, goes straight to '$l:p'; a ground atomic call of a
      // predicate with rules to its table; the rest decides when it runs ('$lc:p').
      if (!tabled.count({b.name, b.arity()})) return {with("$l:" + b.name, b, {in, o}), o};
      // A recursive call (within its component) goes through the predicate's table whatever its
      // arguments (see wrappers()): that ends cycles, and the sub-structures it is called on recur
      // under many entry calls (tower_from([b2,b3],z2) under every tower ending so). An entry call
      // from outside goes through '$lc:p', tabled only when its arguments are atomic.
      if (cyclic && cyclic(head_pred, {b.name, b.arity()})) return {with("$lcr:" + b.name, b, {in, o}), o};
      bool atomic = true, compound = false;
      for (const auto& a : b.args) {
        atomic = atomic && (a.kind != K::Var && a.kind != K::Compound && a.kind != K::List);
        compound = compound || a.kind == K::Compound || (a.kind == K::List && !a.is_nil());
      }
      if (compound) return {with("$l:" + b.name, b, {in, o}), o};
      if (atomic) return {with((recursive.count({b.name, b.arity()}) ? "$lcr:" : "$lca:") + b.name, b, {in, o}), o};
      return {with("$lc:" + b.name, b, {in, o}), o};
    }
    if (control(b.name, b.arity()))
      return plain(unsupported(logic::Ast::compound("/", {logic::Ast::atom(b.name), logic::Ast::integer(int64_t(b.arity()))})), in);
    return plain(b, in);
  }
  logic::Ast clause(const logic::Ast& h, const logic::Ast& b) {
    fresh = 0;
    head_pred = {h.name, h.arity()};
    logic::Ast l0 = var();
    Out x = body(b, l0);
    logic::Ast head = with("$l:" + h.name, h, {l0, std::move(x.out)});
    if (x.goal.is_atom("true")) return head;
    return logic::Ast::compound(":-", {std::move(head), std::move(x.goal)});
  }
  // The directives and clauses that call p/n: '$lc:p' (the call), '$ucall' (the interpreter's
  // dispatch) and, for a predicate with rules, its memo:
  //  - recursive (a call may meet itself: the least fixpoint is needed): every call through the
  //    table '$lt:p' (below), whatever its arguments;
  //  - otherwise, for ground atomic calls (target_z(b4,z1): the subgoals that recur), facts
  //    asserted in the frame's layer the first time a call is made: a marker
  //    '$lmk:p'(X1..Xn) and one '$lmd:p'(X1..Xn, Open-Tail) per proof, the proof's choices as an
  //    open list, so that a later call is two indexed lookups. The memo is complete when made: no
  //    call under p reaches a table still being evaluated without passing through p again.
  struct Wrappers {
    std::vector<logic::Ast> directives, clauses;
  };
  static Wrappers wrappers(const std::string& name, size_t arity, bool memo, bool recursive) {
    std::vector<logic::Ast> xs;
    for (size_t i = 0; i < arity; ++i) xs.push_back(logic::Ast::var("X" + std::to_string(i)));
    logic::Ast g = arity ? logic::Ast::compound(name, xs) : logic::Ast::atom(name);
    logic::Ast l0 = logic::Ast::var("L0"), l = logic::Ast::var("L"), f = logic::Ast::var("F"), fs = logic::Ast::var("Fs");
    auto ind = [&](const std::string& p, size_t extra) {
      return logic::Ast::compound("/", {logic::Ast::atom(p + name), logic::Ast::integer(int64_t(arity + extra))});
    };
    Wrappers w;
    if (!memo) {  // facts and choices only: a call is one clause lookup, cheaper than a memo's
      w.clauses.push_back(logic::Ast::compound(":-", {with("$lc:" + name, g, {l0, l}), with("$l:" + name, g, {l0, l})}));
      w.clauses.push_back(logic::Ast::compound("$ucall", {g, l0, l, with("$l:" + name, g, {l0, l})}));
      return w;
    }
    logic::Ast atomics = logic::Ast::atom("true");
    for (size_t i = arity; i-- > 0;) {
      logic::Ast a = logic::Ast::compound("atomic", {xs[i]});
      atomics = atomics.is_atom("true") ? std::move(a) : conj(std::move(a), std::move(atomics));
    }
    logic::Ast all = logic::Ast::compound("findall", {f, with("$l:" + name, g, {logic::Ast::atom("[]"), f}), fs});
    if (recursive) {
      // '$lt:p'(X1..Xn, Answers): for the call's variant, its answers t(X1..Xn) with the set of
      // each proof's choices (sorted), as a sorted list of t(..)-Set. A proof around a cycle
      // repeats choices a shorter one has: the sets, unlike the proofs, are finitely many, so
      // the table reaches its fixpoint even when the call is not ground (reaches(s21,Y)).
      w.directives.push_back(logic::Ast::compound("table", {ind("$lt:", 1)}));
      logic::Ast tup = arity ? logic::Ast::compound("t", xs) : logic::Ast::atom("t");
      logic::Ast st = logic::Ast::var("S"), ps = logic::Ast::var("Ps"), as = logic::Ast::var("As");
      logic::Ast pairs = logic::Ast::compound(
          "findall", {logic::Ast::compound("-", {tup, st}),
                      conj(with("$l:" + name, g, {logic::Ast::atom("[]"), f}), logic::Ast::compound("sort", {f, st})), ps});
      w.clauses.push_back(logic::Ast::compound(
          ":-", {with("$lt:" + name, g, {as}), conj(std::move(pairs), logic::Ast::compound("sort", {ps, as}))}));
      w.clauses.push_back(logic::Ast::compound(
          ":-", {with("$lcr:" + name, g, {l0, l}),
                 conj(with("$lt:" + name, g, {as}),
                      conj(logic::Ast::compound("$li_mem", {logic::Ast::compound("-", {tup, st}), as}),
                           logic::Ast::compound("$li_app", {st, l0, l})))}));
      w.clauses.push_back(logic::Ast::compound(
          ":-", {with("$lc:" + name, g, {l0, l}),
                 logic::Ast::compound(";", {logic::Ast::compound("->", {atomics, with("$lcr:" + name, g, {l0, l})}),
                                            with("$l:" + name, g, {l0, l})})}));
      w.clauses.push_back(logic::Ast::compound("$ucall", {g, l0, l, with("$lc:" + name, g, {l0, l})}));
      return w;
    }
    {
      w.directives.push_back(logic::Ast::compound("dynamic", {ind("$lmk:", 0)}));
      w.directives.push_back(logic::Ast::compound("dynamic", {ind("$lmd:", 1)}));
      logic::Ast t = logic::Ast::var("T"), o = logic::Ast::var("O");
      logic::Ast open = conj(logic::Ast::compound("$li_open", {f, t, o}),
                             logic::Ast::compound("assertz", {with("$lmd:" + name, g, {logic::Ast::compound("-", {o, t})})}));
      logic::Ast make = conj(logic::Ast::compound("forall", {with("$l:" + name, g, {logic::Ast::atom("[]"), f}), std::move(open)}),
                             logic::Ast::compound("assertz", {with("$lmk:" + name, g, {})}));
      w.clauses.push_back(logic::Ast::compound(":-", {with("$lmm:" + name, g, {}), std::move(make)}));
      logic::Ast known = logic::Ast::compound(
          ";", {logic::Ast::compound("->", {with("$lmk:" + name, g, {}), logic::Ast::atom("true")}), with("$lmm:" + name, g, {})});
      w.clauses.push_back(logic::Ast::compound(
          ":-", {with("$lca:" + name, g, {l0, l}),
                 conj(std::move(known), with("$lmd:" + name, g, {logic::Ast::compound("-", {l, l0})}))}));
    }
    logic::Ast ite = logic::Ast::compound(
        ";", {logic::Ast::compound("->", {std::move(atomics), with("$lca:" + name, g, {l0, l})}), with("$l:" + name, g, {l0, l})});
    w.clauses.push_back(logic::Ast::compound(":-", {with("$lc:" + name, g, {l0, l}), std::move(ite)}));
    w.clauses.push_back(logic::Ast::compound("$ucall", {g, l0, l, with("$lc:" + name, g, {l0, l})}));
    return w;
  }
};

struct Structure;
Bdd proof_bdd(Structure& s, const logic::Ast& l);

struct Candidate {
  std::vector<std::string> items;  // blocks (towers) or sites
  uint32_t atom = 0;               // ground atom of its query
  Bdd bdd;
  uint32_t root = 0;               // its root in the slot's circuit
  double p = 0;
  std::vector<uint64_t> mask;      // blocks used (towers)
};

// Where a choice's probability comes from in a frame.
struct ChoiceSource {
  enum Kind : uint8_t { fixed, weighted, group } kind = fixed;
  size_t index = 0;  // frame atom index, or group index
  size_t head = 0;
};

struct Structure {
  std::unique_ptr<BddManager> mgr;  // first: destroyed after the handles below
  GroundProgram gp;
  std::vector<Bdd> atom_bdd, choice_bdd;
  Bdd evidence;
  std::vector<std::vector<Candidate>> slots;  // 0: site lists; 1..n: towers per height
  std::vector<prob::WmcCircuit> slot_circuit;  // per slot: one root per candidate (bdd & evidence)
  std::vector<std::string> blocks;            // block table for masks
  std::vector<std::string> levels;
  std::vector<std::pair<std::string, Bdd>> stage_atoms, tower_atoms, site_atoms;
  std::vector<ChoiceSource> source;
  std::vector<uint32_t> choice_head;    // head index within its annotated disjunction
  std::vector<double> choice_fixed_p;   // the program's own probability (fixed choices)
  size_t ground_atoms = 0;
  std::string grounding;                // "lineage" or "problog"
  std::string fallback;                 // why the lineage interpreter was not used
  std::vector<std::string> choice_name;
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

// A proof's choice list (choice ids, and n(Proofs) for a negated goal) as a BDD.
Bdd proof_bdd(Structure& s, const logic::Ast& l) {
  BddManager& m = *s.mgr;
  Bdd c = m.bdd_true();
  for (const auto& x : l.args) {
    if (x.kind == logic::Ast::Kind::Int) {
      c &= s.choice_bdd.at(size_t(x.ival));
    } else if (x.is_compound("n", 1)) {
      Bdd d = m.bdd_false();
      for (const auto& f : x.args[0].args) d |= proof_bdd(s, f);
      c &= ~d;
    } else {
      throw PlanError("lineage: unexpected proof element " + logic::format_term(x, default_ops()));
    }
    if (c.is_false()) break;
  }
  return c;
}

// Compiles every ground atom into a BDD over the choices (bottom-up over strongly connected
// components; a positive cycle is iterated to its least fixpoint; negation inside a cycle is
// an error, as in strata::prob).
void compile_atoms(Structure& s) {
  const GroundProgram& g = s.gp;
  const size_t n = g.atoms.size();
  BddManager& m = *s.mgr;
  s.atom_bdd.assign(n, m.bdd_false());
  std::vector<int> idx(n, -1), low(n, 0), comp(n, -1);
  std::vector<char> on(n, 0);
  std::vector<uint32_t> stack;
  struct Frame {
    uint32_t a;
    size_t bi = 0, li = 0;
  };
  int counter = 0, ncomp = 0;
  auto eval = [&](uint32_t a) {
    Bdd v = m.bdd_false();
    for (const auto& body : g.rules[a]) {
      Bdd c = m.bdd_true();
      for (const auto& l : body) {
        if (l.kind == GroundProgram::Literal::Choice) c &= s.choice_bdd[l.index];
        else if (l.kind == GroundProgram::Literal::Atom) c &= s.atom_bdd[l.index];
        else c &= ~s.atom_bdd[l.index];
        if (c.is_false()) break;
      }
      v |= c;
    }
    return v;
  };
  for (uint32_t r = 0; r < n; ++r) {
    if (idx[r] >= 0) continue;
    std::vector<Frame> cs;
    auto visit = [&](uint32_t a) {
      idx[a] = low[a] = counter++;
      on[a] = 1;
      stack.push_back(a);
      cs.push_back({a});
    };
    visit(r);
    while (!cs.empty()) {
      bool pushed = false;
      {
        Frame& f = cs.back();
        const auto& rules = g.rules[f.a];
        while (f.bi < rules.size()) {
          const auto& body = rules[f.bi];
          if (f.li >= body.size()) {
            ++f.bi;
            f.li = 0;
            continue;
          }
          const auto& l = body[f.li++];
          if (l.kind == GroundProgram::Literal::Choice) continue;
          uint32_t c = l.index;
          if (idx[c] < 0) {
            visit(c);
            pushed = true;
            break;
          }
          if (on[c]) low[f.a] = std::min(low[f.a], idx[c]);
        }
      }
      if (pushed) continue;
      uint32_t a = cs.back().a;
      cs.pop_back();
      if (!cs.empty()) low[cs.back().a] = std::min(low[cs.back().a], low[a]);
      if (low[a] != idx[a]) continue;
      std::vector<uint32_t> scc;
      uint32_t x;
      do {
        x = stack.back();
        stack.pop_back();
        on[x] = 0;
        comp[x] = ncomp;
        scc.push_back(x);
      } while (x != a);
      bool cyclic = scc.size() > 1;
      for (uint32_t y : scc)
        for (const auto& body : g.rules[y])
          for (const auto& l : body) {
            if (l.kind == GroundProgram::Literal::Choice || comp[l.index] != ncomp) continue;
            cyclic = true;
            if (l.kind == GroundProgram::Literal::NegAtom)
              throw PlanError("the ground program has a cycle through negation at " + g.atoms[y]);
          }
      if (!cyclic) {
        s.atom_bdd[a] = eval(a);
      } else {
        for (bool changed = true; changed;) {
          changed = false;
          for (uint32_t y : scc) {
            Bdd v = eval(y);
            if (!(v == s.atom_bdd[y])) {
              s.atom_bdd[y] = v;
              changed = true;
            }
          }
        }
      }
      ++ncomp;
    }
  }
  s.evidence = m.bdd_true();
  for (auto [a, v] : g.evidence) s.evidence &= v ? s.atom_bdd[a] : ~s.atom_bdd[a];
}

}  // namespace

struct Session::Impl {
  std::string program, name;
  PlanOptions opts;
  std::string signature, opts_signature;
  std::unique_ptr<Structure> st;
  std::unique_ptr<logic::Engine> engine;  // the crisp engine with the program consulted

  std::string options_key() const {
    std::ostringstream o;
    for (int h : opts.heights) o << h << ",";
    o << "|" << opts.tower_goal << "|" << opts.sites_goal << "|" << opts.distinct_goal << "|" << opts.tower_generator
      << "|" << opts.tower_atom << "|" << opts.site_atom << "|" << opts.base_level << "|" << opts.level_successor
      << "|" << opts.max_candidates << "|" << opts.max_steps << "|" << opts.lineage_steps << "|" << opts.grounding;
    for (const auto& q : opts.stage_queries) o << "|" << q;
    return o.str();
  }

  std::string lineage_unsupported;  // why the program cannot be ground by lineage ("" if it can)
  std::set<std::pair<std::string, size_t>> udefined;  // predicates of the program
  std::vector<std::pair<logic::Ast, logic::Ast>> lclauses;  // the program's clauses (head, body), for lineage

  size_t frame_mark = SIZE_MAX;  // the engine's layer holding the current frame (SIZE_MAX: none)
  uint64_t engine_steps = 0;     // the max_steps the engine was made with

  void begin_frame() {
    if (!engine || engine_steps != opts.max_steps) {
      load_engine();
    } else if (frame_mark != SIZE_MAX) {
      engine->pop_layer(frame_mark);
      frame_mark = SIZE_MAX;
    }
    engine->prove("abolish_all_tables");  // memoised lineages of the previous frame
    frame_mark = engine->push_layer();
    plan_limits(engine->options().limits);
  }

  // The plan's deadline (timeout_s from now) and memory ceiling, for every engine query of it.
  void plan_limits(logic::Limits& l) const {
    l.deadline = {};
    if (opts.timeout_s > 0 && opts.timeout_s < logic::kNoTimeLimit)
      l.deadline = std::chrono::steady_clock::now() + std::chrono::microseconds(int64_t(opts.timeout_s * 1e6));
    l.max_resident_bytes = opts.max_memory_mb > 0 ? logic::resident_ceiling(size_t(opts.max_memory_mb) << 20) : 0;
  }

  void load_engine() {
    frame_mark = SIZE_MAX;
    engine_steps = opts.max_steps;
    logic::EngineOptions eo;
    eo.limits.max_steps = opts.max_steps;
    eo.limits.max_depth = 200'000;
    if (opts.max_memory_mb > 0)
      eo.limits.max_memory_bytes = std::min(eo.limits.max_memory_bytes, size_t(opts.max_memory_mb) << 20);
    eo.unknown_fails = true;
    engine = std::make_unique<logic::Engine>(eo);
    try {
      engine->consult_string(program, name);
    } catch (const std::exception& e) {
      throw PlanError(e.what());
    }
    // The program once more as '$cl'(Head, Body) facts for the lineage interpreter.
    lineage_unsupported.clear();
    lclauses.clear();
    logic::OpTable ops;
    std::vector<logic::ReadClause> clauses;
    try {
      clauses = logic::parse_program(program, name, ops);
    } catch (const logic::ParseError& e) {
      throw PlanError(e.what());
    }
    std::set<std::pair<std::string, size_t>> defined;
    for (const auto& rc : clauses) {
      const logic::Ast& t = rc.term;
      if (t.is_compound(":-", 1) || t.is_compound("?-", 1)) continue;  // directives
      bool rule = t.is_compound(":-", 2) || t.is_compound("<-", 2);
      const logic::Ast& h = rule ? t.args[0] : t;
      if (h.is_compound("::", 2) || h.is_compound(";", 2)) {
        lineage_unsupported = "the program has probabilistic clauses";
        continue;
      }
      if (h.is_compound("query", 1) || h.is_compound("evidence", 1) || h.is_compound("evidence", 2)) {
        lineage_unsupported = "the program has query/evidence";
        continue;
      }
      if (h.kind != logic::Ast::Kind::Atom && h.kind != logic::Ast::Kind::Compound) continue;
      defined.insert({h.name, h.arity()});
      lclauses.emplace_back(h, rule ? t.args[1] : logic::Ast::atom("true"));
    }
    udefined = defined;
    engine->consult_string(kLineageInterpreter, "<lineage interpreter>");
  }

  static std::string frame_signature(const std::vector<logic::WeightedAtom>& atoms,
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

  void build(const std::vector<logic::WeightedAtom>& atoms, const std::vector<logic::CategoricalGroup>& groups,
             Result& res);
  void ground_problog(Structure& s, const std::vector<logic::WeightedAtom>& atoms,
                      const std::vector<logic::CategoricalGroup>& groups,
                      const std::vector<std::vector<std::vector<std::string>>>& towers);
  void ground_lineage(Structure& s, const std::vector<logic::WeightedAtom>& atoms,
                      const std::vector<logic::CategoricalGroup>& groups,
                      const std::vector<std::vector<std::vector<std::string>>>& towers);
  /// Lineage mode: the BDD of a ground goal in the current frame (all its proofs).
  Bdd lineage_of(Structure& s, const std::string& goal) {
    Bdd f = s.mgr->bdd_false();
    try {
      auto q = engine->query("'$li'((" + goal + "), [], L)");
      while (q.next()) f |= proof_bdd(s, q.binding("L"));
    } catch (const std::exception& e) {
      throw PlanError("lineage of " + goal + ": " + e.what());
    }
    return f;
  }
  void set_weights(Structure& s, const std::vector<logic::WeightedAtom>& atoms,
                   const std::vector<logic::CategoricalGroup>& groups);
  double prob(const Structure& s, const Bdd& f) const {
    prob::WmcCircuit c(f & s.evidence);
    return c.evaluate(s.w)[0] / s.p_evidence;
  }
  std::vector<Influence> explain(const Structure& s, const Bdd& f, double pf, size_t max) const;
  void search(Structure& s, Result& res);
};

void Session::Impl::set_weights(Structure& s, const std::vector<logic::WeightedAtom>& atoms,
                                const std::vector<logic::CategoricalGroup>& groups) {
  const size_t nch = s.choice_head.size();
  s.choice_p.resize(nch);
  for (size_t i = 0; i < nch; ++i) {
    const ChoiceSource& src = s.source[i];
    double p = s.choice_fixed_p[i];
    if (src.kind == ChoiceSource::weighted) p = atoms.at(src.index).p;
    else if (src.kind == ChoiceSource::group) p = groups.at(src.index).atoms.at(src.head).p;
    if (!(p >= 0 && p <= 1)) throw PlanError("probability " + std::to_string(p) + " outside [0,1] for " + s.choice_name[i]);
    s.choice_p[i] = p;
  }
  std::vector<double> q(nch);
  double before = 0;
  for (size_t i = 0; i < nch; ++i) {
    if (s.choice_head[i] == 0) before = 0;
    double rest = 1 - before;
    q[i] = rest <= 1e-15 ? 0.0 : std::min(1.0, s.choice_p[i] / rest);
    before += s.choice_p[i];
  }
  s.w = prob::probability_weights(q);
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
                          const std::vector<logic::CategoricalGroup>& groups, Result& res) {
  auto st_new = std::make_unique<Structure>();
  Structure& s = *st_new;
  const size_t n = opts.heights.size();
  if (n == 0) throw PlanError("no tower heights");
  for (int h : opts.heights)
    if (h <= 0) throw PlanError("tower height " + std::to_string(h) + " is not positive");

  // 1. Candidate towers in the union world (crisp engine).
  auto t0 = Clock::now();
  // The frame's facts, and the program compiled for lineage, go in a layer of the engine
  // above the program; the previous frame's layer is removed first.
  begin_frame();
  auto add_fact = [&](const std::string& atom, const std::string& cond) {
    std::string text = cond.empty() ? atom : "(" + atom + ") :- (" + cond + ")";
    engine->add_clause(parse_ast(text, "weighted atom " + atom));
  };
  for (const auto& a : atoms)
    if (a.p > 0) add_fact(a.atom, "");
  for (const auto& g : groups)
    for (const auto& a : g.atoms)
      if (a.p > 0) add_fact(a.atom, g.condition);
  std::vector<std::vector<std::vector<std::string>>> towers(n);
  auto generate = [&] {
   try {
    for (size_t i = 0; i < n; ++i) {
      std::string h = std::to_string(opts.heights[i]);
      std::string goal = replace_all(replace_all(opts.tower_generator, "%T", "T"), "%H", h) + ", " +
                         replace_all(replace_all(opts.tower_goal, "%T", "T"), "%H", h);
      std::set<std::string> seen;
      auto q = engine->query(one_goal(goal));
      while (q.next()) {
        std::vector<std::string> items = list_items(q.binding("T"));
        if (items.size() != size_t(opts.heights[i])) continue;
        if (!seen.insert(list_text(items)).second) continue;
        if (seen.size() > opts.max_candidates)
          throw PlanError("limit max_candidates (" + std::to_string(opts.max_candidates) +
                          ") hit: too many candidate towers of height " + h);
        towers[i].push_back(std::move(items));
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
    s.levels.push_back(opts.base_level);
    int maxh = *std::max_element(opts.heights.begin(), opts.heights.end());
    while (int(s.levels.size()) < maxh) {
      auto q = engine->query(opts.level_successor + "(" + s.levels.back() + ", Next)");
      if (!q.next()) throw PlanError("no level after " + s.levels.back() + " (" + opts.level_successor + "/2)");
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
    auto& limits = engine->options().limits;
    const uint64_t steps = limits.max_steps;
    if (opts.grounding == "auto" && opts.lineage_steps && (!steps || opts.lineage_steps < steps))
      limits.max_steps = opts.lineage_steps;
    try {
      Structure tmp;
      tmp.levels = s.levels;
      ground_lineage(tmp, atoms, groups, towers);
      s = std::move(tmp);  // s holds no BDDs yet
      grounded = true;
      limits.max_steps = steps;
    } catch (const Unsupported& u) {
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
    ground_problog(s, atoms, groups, towers);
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
  (void)res;
}

void Session::Impl::ground_lineage(Structure& s, const std::vector<logic::WeightedAtom>& atoms,
                                   const std::vector<logic::CategoricalGroup>& groups,
                                   const std::vector<std::vector<std::vector<std::string>>>& towers) {
  if (!lineage_unsupported.empty()) throw Unsupported(lineage_unsupported);
  const size_t n = opts.heights.size();
  auto t0 = Clock::now();
  // Choices: one per weighted atom, one per head of each group (sequential encoding).
  s.mgr = std::make_unique<BddManager>(0);
  BddManager& m = *s.mgr;
  s.evidence = m.bdd_true();
  std::set<std::pair<std::string, size_t>> preds = udefined;
  std::vector<std::pair<logic::Ast, logic::Ast>> choice_clauses;  // (head, body ending in '$ch'(Id))
  auto add_choice = [&](const std::string& atom, const std::string& cond, double p, ChoiceSource src, uint32_t head) {
    uint32_t id = uint32_t(s.choice_head.size());
    s.choice_head.push_back(head);
    s.choice_fixed_p.push_back(p);
    s.source.push_back(src);
    s.choice_name.push_back(normalise(atom, "weighted atom"));
    if (p > 0) {
      logic::Ast h = parse_ast(atom, "weighted atom " + atom);
      if (h.kind != logic::Ast::Kind::Atom && h.kind != logic::Ast::Kind::Compound)
        throw PlanError("weighted atom " + atom + " is not an atom");
      preds.insert({h.name, h.arity()});
      logic::Ast ch = logic::Ast::compound("$ch", {logic::Ast::integer(id)});
      logic::Ast body = cond.empty() ? ch : logic::Ast::compound(",", {parse_ast(cond, "condition " + cond), ch});
      choice_clauses.emplace_back(std::move(h), std::move(body));
    }
  };
  for (size_t i = 0; i < atoms.size(); ++i) add_choice(atoms[i].atom, "", atoms[i].p, {ChoiceSource::weighted, i, 0}, 0);
  for (size_t gi = 0; gi < groups.size(); ++gi)
    for (size_t h = 0; h < groups[gi].atoms.size(); ++h)
      add_choice(groups[gi].atoms[h].atom, groups[gi].condition, groups[gi].atoms[h].p, {ChoiceSource::group, gi, h},
                 uint32_t(h));
  // The program and the frame's choices, compiled for lineage (see LineageCompiler).
  std::set<std::pair<std::string, size_t>> rules;  // predicates with a clause that has a body
  std::set<std::pair<std::string, size_t>> recursive;
  std::map<std::pair<std::string, size_t>, std::set<std::pair<std::string, size_t>>> reach;  // callees, transitively
  LineageCompiler lc{preds, rules, recursive, {}, {}};
  try {
    for (const auto& [h, b] : lclauses)
      if (!b.is_atom("true")) rules.insert({h.name, h.arity()});
    // Predicates on a cycle of calls (all of them when a body calls a variable goal).
    {
      std::map<std::pair<std::string, size_t>, std::set<std::pair<std::string, size_t>>> calls;
      bool dynamic_goal = false;
      std::function<void(const logic::Ast&, std::set<std::pair<std::string, size_t>>&)> goals =
          [&](const logic::Ast& b, std::set<std::pair<std::string, size_t>>& out) {
            if (b.kind == logic::Ast::Kind::Var) dynamic_goal = true;
            if (b.kind != logic::Ast::Kind::Atom && b.kind != logic::Ast::Kind::Compound) return;
            if (b.is_compound(",", 2) || b.is_compound(";", 2) || b.is_compound("->", 2) ||
                b.is_compound("\\+", 1) || b.is_compound("not", 1)) {
              for (const auto& a : b.args) goals(a, out);
              return;
            }
            if (preds.count({b.name, b.arity()})) out.insert({b.name, b.arity()});
          };
      for (const auto& [h, b] : lclauses) goals(b, calls[{h.name, h.arity()}]);
      for (const auto& [p, direct] : calls) {
        std::set<std::pair<std::string, size_t>>& seen = reach[p];
        std::vector<std::pair<std::string, size_t>> todo(direct.begin(), direct.end());
        while (!todo.empty()) {
          auto q = todo.back();
          todo.pop_back();
          if (!seen.insert(q).second) continue;
          auto it = calls.find(q);
          if (it != calls.end()) todo.insert(todo.end(), it->second.begin(), it->second.end());
        }
        if (dynamic_goal || seen.count(p)) recursive.insert(p);
      }
    }
    lc.cyclic = [&](const std::pair<std::string, size_t>& p, const std::pair<std::string, size_t>& q) {
      auto a = reach.find(p), b = reach.find(q);
      return recursive.count(q) && a != reach.end() && b != reach.end() && a->second.count(q) && b->second.count(p);
    };
    for (const auto& [nm, ar] : preds) {
      auto w = LineageCompiler::wrappers(nm, ar, rules.count({nm, ar}) > 0, recursive.count({nm, ar}) > 0);
      for (const auto& d : w.directives) engine->prove(d);  // before the clauses
      for (const auto& c : w.clauses) engine->add_clause(c);
    }
    for (const auto& [h, b] : lclauses) engine->add_clause(lc.clause(h, b));
    for (const auto& [h, b] : choice_clauses) engine->add_clause(lc.clause(h, b));
  } catch (const logic::PrologError& e) {
    throw Unsupported(std::string("the program could not be compiled for lineage: ") + e.what());
  }
  s.choice_bdd.resize(s.choice_head.size());
  {
    Bdd prefix = m.bdd_true();
    for (size_t i = 0; i < s.choice_head.size(); ++i) {
      if (s.choice_head[i] == 0) prefix = m.bdd_true();
      Var v = m.new_var();
      s.choice_bdd[i] = prefix & m.var(v);
      prefix &= ~m.var(v);
    }
  }
  std::vector<int64_t> ids;
  // A proof's choices as a BDD: a plain list of choice ids without building its AST.
  auto proof_of = [&](const logic::Engine::Query& q) {
    if (!q.int_list("L", ids)) return proof_bdd(s, q.binding("L"));
    Bdd c = m.bdd_true();
    for (int64_t i : ids) {
      c &= s.choice_bdd.at(size_t(i));
      if (c.is_false()) break;
    }
    return c;
  };
  size_t proofs = 0;
  // Every answer of '$li'(Goal, [], L) for the goal text (Q names the instantiated goal).
  // `crisp` (may be empty) runs first, natively in the union world (a generator).
  auto lineage = [&](const std::string& crisp, const std::string& goal, const std::string& var,
                     const std::function<void(const logic::Engine::Query&, Bdd)>& each) {
    try {
      // crisp, Q = Goal, Goal compiled for lineage with [] in and L out, as one clause body.
      logic::Ast g = parse_ast(goal, "goal " + goal);
      lc.head_pred = {};
      LineageCompiler::Out c = lc.body(g, logic::Ast::atom("[]"));
      logic::Ast run = LineageCompiler::conj(
          LineageCompiler::eq(logic::Ast::var("Q"), g),
          LineageCompiler::conj(std::move(c.goal), LineageCompiler::eq(logic::Ast::var("L"), std::move(c.out))));
      if (!crisp.empty()) run = LineageCompiler::conj(parse_ast(crisp, "generator " + crisp), std::move(run));
      auto q = engine->query(logic::Ast::compound("$plan_q", {std::move(run)}), {var, "Q", "L"});
      while (q.next()) {
        ++proofs;
        each(q, proof_of(q));
      }
    } catch (const logic::LimitExceeded& e) {
      // Only the step bound sends a plan to the ProbLog grounder; past the plan's deadline or its
      // memory, the grounder would be stopped too.
      if (e.limit() != "steps") throw PlanError("limit " + limit_name(e) + " hit while grounding: " + e.what());
      throw Unsupported(std::string("a limit of the lineage interpreter was hit (") + e.what() + ")");
    } catch (const logic::PrologError& e) {
      throw Unsupported(std::string("the lineage interpreter stopped: ") + e.what());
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
    std::string goal = "length(S, " + std::to_string(n) + "), " + replace_all(opts.sites_goal, "%S", "S") + ", " +
                       replace_all(opts.distinct_goal, "%S", "S");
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
  (void)towers;
  auto per_tower = [&](int height, const std::string& templ, std::vector<std::string>& order,
                       std::map<std::string, std::pair<std::vector<std::string>, Bdd>>& by) {
    std::string h = std::to_string(height);
    lineage(replace_all(replace_all(opts.tower_generator, "%T", "T"), "%H", h),
            replace_all(replace_all(templ, "%T", "T"), "%H", h), "T", [&](const logic::Engine::Query& q, Bdd c) {
      std::vector<std::string> items = list_items(q, "T");
      if (items.size() != size_t(height)) return;
      std::string key = list_text(items);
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
    });
  };
  std::map<int, std::pair<std::vector<std::string>, std::map<std::string, std::pair<std::vector<std::string>, Bdd>>>> made;
  for (size_t i = 0; i < n; ++i) {
    auto it = made.find(opts.heights[i]);
    if (it == made.end()) {
      it = made.emplace(opts.heights[i], std::make_pair(std::vector<std::string>{},
                                                        std::map<std::string, std::pair<std::vector<std::string>, Bdd>>{}))
               .first;
      per_tower(opts.heights[i], opts.tower_goal, it->second.first, it->second.second);
    }
    for (const auto& key : it->second.first) {
      const auto& [items, f] = it->second.second.at(key);
      if (f.is_false()) continue;
      Candidate c;
      c.items = items;
      c.bdd = f;
      s.slots[i + 1].push_back(std::move(c));
    }
  }
  // Stage atoms.
  for (const auto& sq : opts.stage_queries) {
    std::vector<std::string> order;
    std::map<std::string, Bdd> by;
    lineage("", sq, "Q", [&](const logic::Engine::Query& q, Bdd c) {
      const logic::Ast a = q.binding("Q");
      if (!is_ground(a)) return;  // (a non-ground answer is deterministic or an error in ProbLog)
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
    std::vector<std::string> r(c.items.rbegin(), c.items.rend());
    std::string t = normalise(replace_all(replace_all(opts.site_atom, "%S", list_text(c.items)), "%R", list_text(r)),
                              "site atom");
    s.site_atoms.push_back({t, ground_goal(t)});
  }
  s.ground_atoms = proofs;
  s.grounding = "lineage";
  s.ground_ms = ms_since(t0);
}

void Session::Impl::ground_problog(Structure& s, const std::vector<logic::WeightedAtom>& atoms,
                                   const std::vector<logic::CategoricalGroup>& groups,
                                   const std::vector<std::vector<std::vector<std::string>>>& towers) {
  const size_t n = opts.heights.size();
  auto t0 = Clock::now();
  // 2. Ground the candidates' queries with the ProbLog layer.
  t0 = Clock::now();
  std::ostringstream extra;
  extra << "\n'$plan_tower'(T, H) :- " << replace_all(replace_all(opts.tower_goal, "%T", "T"), "%H", "H") << ".\n";
  extra << "'$plan_sites'(S) :- length(S, " << n << "), " << replace_all(opts.sites_goal, "%S", "S") << ", "
        << replace_all(opts.distinct_goal, "%S", "S") << ".\n";
  extra << "query('$plan_sites'(_S)).\n";
  for (size_t i = 0; i < n; ++i)
    for (const auto& t : towers[i]) extra << "query('$plan_tower'(" << list_text(t) << "," << opts.heights[i] << ")).\n";
  for (const auto& q : opts.stage_queries) extra << "query(" << q << ").\n";
  prob::ProbLogOptions po;
  po.limits.max_steps = opts.max_steps;
  po.limits.deadline = engine->options().limits.deadline;  // the plan's
  po.limits.max_resident_bytes = engine->options().limits.max_resident_bytes;
  try {
    prob::ProbLog pl = prob::ProbLog::from_string(program + extra.str(), name, po);
    pl.add_weighted(atoms, groups);
    s.gp = pl.ground();
  } catch (const prob::ProbLogError& e) {
    throw PlanError(e.what());
  } catch (const logic::LimitExceeded& e) {
    throw PlanError("limit " + limit_name(e) + " hit while grounding: " + std::string(e.what()));
  }
  s.ground_ms = ms_since(t0);

  // 3. Compile.
  t0 = Clock::now();
  const GroundProgram& g = s.gp;
  s.mgr = std::make_unique<BddManager>(0);
  BddManager& m = *s.mgr;
  s.choice_bdd.resize(g.choices.size());
  for (size_t i = 0; i < g.choices.size();) {
    size_t k = 1;
    while (i + k < g.choices.size() && g.choices[i + k].group == g.choices[i].group) ++k;
    Bdd prefix = m.bdd_true();
    for (size_t h = 0; h < k; ++h) {
      Var v = m.new_var();  // == i + h
      s.choice_bdd[i + h] = prefix & m.var(v);
      prefix &= ~m.var(v);
    }
    i += k;
  }
  compile_atoms(s);
  std::unordered_map<std::string, uint32_t> atom_id;
  for (uint32_t a = 0; a < g.atoms.size(); ++a) atom_id.emplace(g.atoms[a], a);

  // Choice sources: which frame atom gives each choice its probability.
  std::unordered_map<std::string, std::vector<size_t>> weighted_by_name;
  for (size_t i = 0; i < atoms.size(); ++i) weighted_by_name[normalise(atoms[i].atom, "weighted atom")].push_back(i);
  std::unordered_map<std::string, std::vector<std::pair<size_t, size_t>>> group_by_head;  // head atom -> (group, head)
  for (size_t gi = 0; gi < groups.size(); ++gi)
    for (size_t h = 0; h < groups[gi].atoms.size(); ++h)
      group_by_head[normalise(groups[gi].atoms[h].atom, "group atom")].push_back({gi, h});
  s.source.assign(g.choices.size(), {});
  s.choice_name.assign(g.choices.size(), "");
  std::unordered_map<std::string, size_t> used_weighted, used_group;
  for (size_t i = 0; i < g.choices.size();) {
    size_t k = 1;
    while (i + k < g.choices.size() && g.choices[i + k].group == g.choices[i].group) ++k;
    // A group of the frame: a head whose atom and index match.
    bool mapped = false;
    for (size_t h = 0; h < k && !mapped; ++h) {
      const auto& c = g.choices[i + h];
      if (c.atom.empty()) continue;
      if (k == 1) {
        auto it = weighted_by_name.find(c.atom);
        if (it != weighted_by_name.end()) {
          size_t& u = used_weighted[c.atom];
          if (u < it->second.size()) {
            s.source[i] = {ChoiceSource::weighted, it->second[u++], 0};
            mapped = true;
            break;
          }
        }
      }
      auto it = group_by_head.find(c.atom);
      if (it == group_by_head.end()) continue;
      size_t& u = used_group[c.atom];
      while (u < it->second.size() && (it->second[u].second != c.head || groups[it->second[u].first].atoms.size() != k)) ++u;
      if (u < it->second.size()) {
        size_t gi = it->second[u++].first;
        for (size_t j = 0; j < k; ++j) s.source[i + j] = {ChoiceSource::group, gi, j};
        mapped = true;
      }
    }
    for (size_t h = 0; h < k; ++h) {
      const auto& c = g.choices[i + h];
      const ChoiceSource& src = s.source[i + h];
      if (!c.atom.empty()) s.choice_name[i + h] = c.atom;
      else if (src.kind == ChoiceSource::group) s.choice_name[i + h] = normalise(groups[src.index].atoms[src.head].atom, "group atom");
      else s.choice_name[i + h] = c.group + "#" + std::to_string(c.head);
    }
    i += k;
  }

  // Candidates per slot, from the queries.
  s.slots.assign(n + 1, {});
  for (uint32_t qa : g.queries) {
    logic::Ast a = parse_ast(g.atoms[qa], "query answer");
    if (a.is_compound("$plan_sites", 1)) {
      Candidate c;
      c.items = list_items(a.args[0]);
      c.atom = qa;
      c.bdd = s.atom_bdd[qa];
      if (c.items.size() == n && !c.bdd.is_false()) s.slots[0].push_back(std::move(c));
    } else if (a.is_compound("$plan_tower", 2)) {
      Candidate c;
      c.items = list_items(a.args[0]);
      c.atom = qa;
      c.bdd = s.atom_bdd[qa];
      if (c.bdd.is_false()) continue;
      int h = int(a.args[1].ival);
      for (size_t i = 0; i < n; ++i)
        if (opts.heights[i] == h) s.slots[i + 1].push_back(c);
    } else {
      s.stage_atoms.push_back({g.atoms[qa], s.atom_bdd[qa]});
    }
  }
  // Stage atoms of towers and site lists (when the rules have them).
  std::set<std::string> seen_tower;
  for (size_t i = 1; i <= n; ++i)
    for (const auto& c : s.slots[i]) {
      std::string t = normalise(replace_all(replace_all(opts.tower_atom, "%T", list_text(c.items)), "%H",
                                            std::to_string(c.items.size())), "tower atom");
      auto it = atom_id.find(t);
      if (it != atom_id.end() && seen_tower.insert(t).second) s.tower_atoms.push_back({t, s.atom_bdd[it->second]});
    }
  for (const auto& c : s.slots[0]) {
    std::vector<std::string> r(c.items.rbegin(), c.items.rend());
    std::string t = normalise(replace_all(replace_all(opts.site_atom, "%S", list_text(c.items)), "%R", list_text(r)),
                              "site atom");
    auto it = atom_id.find(t);
    if (it != atom_id.end()) s.site_atoms.push_back({t, s.atom_bdd[it->second]});
  }
  const size_t nch = g.choices.size();
  s.choice_head.resize(nch);
  s.choice_fixed_p.resize(nch);
  for (size_t i = 0; i < nch; ++i) s.choice_head[i] = g.choices[i].head, s.choice_fixed_p[i] = g.choices[i].p;
  s.ground_atoms = g.atoms.size();
  s.grounding = "problog";
  s.compile_ms = ms_since(t0);
}

std::vector<Influence> Session::Impl::explain(const Structure& s, const Bdd& f, double pf, size_t max) const {
  std::vector<Influence> out;
  if (max == 0) return out;
  for (Var v : f.support()) {
    size_t c = v;
    double p = s.choice_p[c];
    if (p <= 0) continue;
    Bdd fc = f & s.choice_bdd[c];
    double pc = prob(s, s.choice_bdd[c]);
    if (pc <= 0) continue;
    Influence in;
    in.atom = s.choice_name[c];
    in.p = p;
    double pfc = prob(s, fc);
    in.p_goal_if_true = pfc / pc;
    in.p_goal_if_false = pc < 1 ? std::max(0.0, pf - pfc) / (1 - pc) : pf;
    double up = in.p_goal_if_true - pf, down = in.p_goal_if_false - pf;
    in.if_true = up >= down;
    in.gain = std::max(up, down);
    if (in.gain > 1e-12) out.push_back(in);
  }
  std::stable_sort(out.begin(), out.end(), [](const Influence& a, const Influence& b) { return a.gain > b.gain; });
  if (out.size() > max) out.resize(max);
  return out;
}

void Session::Impl::search(Structure& s, Result& res) {
  auto t0 = Clock::now();
  const size_t n = opts.heights.size();
  const size_t nslots = n + 1;
  const double floor = std::max(0.0, opts.min_prob);
  for (auto& slot : s.slots) {
    std::stable_sort(slot.begin(), slot.end(), [](const Candidate& a, const Candidate& b) { return a.p > b.p; });
    while (!slot.empty() && slot.back().p <= 0) slot.pop_back();
  }
  for (size_t i = 0; i < nslots; ++i)
    if (s.slots[i].empty()) {
      res.reason = i == 0 ? "no site list satisfies the objective with non-zero probability"
                          : "no tower of height " + std::to_string(opts.heights[i - 1]) +
                                " satisfies the objective with non-zero probability";
      res.stats.search_ms = ms_since(t0);
      return;
    }
  // rest[i]: an upper bound on the probability of slots i.. together (their best candidates:
  // the product when the parts are independent, else the minimum).
  std::vector<double> rest(nslots + 1, 1.0);
  for (size_t i = nslots; i-- > 0;)
    rest[i] = s.independent ? rest[i + 1] * s.slots[i][0].p : std::min(rest[i + 1], s.slots[i][0].p);
  auto bound = [&](double a, double b) { return s.independent ? a * b : std::min(a, b); };

  struct Node {
    int parent, slot, j;
    Bdd conj;
    double p;
    std::vector<uint64_t> used;
  };
  std::vector<Node> nodes;
  const size_t words = (s.blocks.size() + 63) / 64;
  nodes.push_back({-1, -1, -1, s.mgr->bdd_true(), 1.0, std::vector<uint64_t>(words, 0)});
  struct Entry {
    double key;
    uint64_t seq;
    bool evaluated;
    int node;  // evaluated: the node; else the parent
    int slot, j;
    bool operator<(const Entry& o) const { return key != o.key ? key < o.key : seq > o.seq; }
  };
  std::priority_queue<Entry> q;
  uint64_t seq = 0;
  double best_pruned = 0;  // the largest bound cut off by the floor
  auto disjoint = [&](const std::vector<uint64_t>& a, const std::vector<uint64_t>& b) {
    for (size_t i = 0; i < a.size(); ++i)
      if (a[i] & b[i]) return false;
    return true;
  };
  auto push_candidate = [&](int parent, int slot, int j) {
    const auto& cands = s.slots[slot];
    const Node& pn = nodes[parent];
    for (; j < int(cands.size()); ++j) {
      const Candidate& c = cands[j];
      double key = bound(bound(pn.p, c.p), rest[slot + 1]);
      if (key <= 0 || key < floor) {  // sorted: no later candidate does better
        best_pruned = std::max(best_pruned, key);
        return;
      }
      if (slot > 0 && !disjoint(pn.used, c.mask)) continue;
      q.push({key, seq++, false, parent, slot, j});
      return;
    }
  };
  push_candidate(0, 0, 0);
  std::vector<int> found;
  const size_t want = opts.k + 1;
  // Beyond about 31 years (logic::kNoTimeLimit) a timeout is none; clamped, it cannot overflow.
  const auto deadline =
      t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(std::min(opts.timeout_s, 1e9)));
  auto past_deadline = [&] { return opts.timeout_s > 0 && Clock::now() > deadline; };
  double best_rejected = -1;  // the best exact probability found below the floor
  while (!q.empty() && found.size() < want) {
    if (res.stats.expansions >= opts.max_expansions) {
      res.stats.limit_hit = "max_expansions";
      break;
    }
    if ((res.stats.expansions & 255) == 0 && opts.timeout_s > 0 && Clock::now() > deadline) {
      res.stats.limit_hit = "timeout";
      break;
    }
    Entry e = q.top();
    q.pop();
    ++res.stats.expansions;
    if (!e.evaluated) {
      push_candidate(e.node, e.slot, e.j + 1);
      const Candidate& c = s.slots[e.slot][e.j];
      Bdd conj;
      double p;
      if (s.independent) {
        p = nodes[e.node].p * c.p;  // exact: the parts depend on disjoint choices
      } else {
        conj = nodes[e.node].conj & c.bdd;
        p = conj.is_false() ? 0.0 : prob(s, conj);
      }
      ++res.stats.evaluations;
      if (p <= 0) continue;
      if (p < floor) {
        best_rejected = std::max(best_rejected, p);
        continue;
      }
      Node nd{e.node, e.slot, e.j, std::move(conj), p, nodes[e.node].used};
      if (e.slot > 0)
        for (size_t i = 0; i < words; ++i) nd.used[i] |= c.mask[i];
      nodes.push_back(std::move(nd));
      q.push({bound(p, rest[e.slot + 1]), seq++, true, int(nodes.size() - 1), e.slot, e.j});
    } else if (e.slot + 1 == int(nslots)) {
      found.push_back(e.node);
    } else {
      push_candidate(e.node, e.slot + 1, 0);
    }
  }
  if (!res.stats.limit_hit.empty()) res.exact = false;
  res.stats.search_ms = ms_since(t0);

  t0 = Clock::now();
  for (size_t f = 0; f < found.size(); ++f) {
    // The timeout holds here too (--k 1000000 explains many plans): the best plan is always
    // built, the alternatives until the deadline.
    if (f > 0 && past_deadline()) {
      res.stats.limit_hit = "timeout";
      res.exact = false;
      break;
    }
    const Node& leaf = nodes[found[f]];
    std::vector<int> chain;  // slots 0..n
    for (int x = found[f]; x > 0; x = nodes[x].parent) chain.push_back(x);
    std::reverse(chain.begin(), chain.end());
    Plan plan;
    Bdd conj = s.mgr->bdd_true();
    for (int x : chain) conj &= s.slots[nodes[x].slot][nodes[x].j].bdd;
    plan.probability = prob(s, conj);  // exact on the plan's BDD (equal to the search's value)
    (void)leaf;
    const Candidate& sites = s.slots[0][nodes[chain[0]].j];
    for (size_t i = 1; i < chain.size(); ++i) {
      const Candidate& c = s.slots[i][nodes[chain[i]].j];
      Tower t{sites.items[i - 1], c.items};
      for (size_t l = 0; l < c.items.size(); ++l) {
        plan.actions.push_back({Action::Kind::pick, c.items[l], "", ""});
        plan.actions.push_back({Action::Kind::place, c.items[l], t.site, s.levels.at(l)});
      }
      plan.towers.push_back(std::move(t));
    }
    plan.explanation = explain(s, conj, plan.probability, opts.explain_atoms);
    if (f == 0) res.best = std::move(plan);
    else res.alternatives.push_back(std::move(plan));
  }
  if (!res.best) {
    std::ostringstream o;
    if (!res.stats.limit_hit.empty()) {
      o << "the search stopped at limit " << res.stats.limit_hit << " before finding a plan";
    } else if (floor > 0) {
      o << "no plan reaches the minimum probability " << floor;
      if (best_rejected > 0) o << " (the best plan checked has probability " << best_rejected << ")";
      else if (best_pruned > 0) o << " (no plan can have a probability above " << best_pruned << ")";
    } else {
      o << "no plan satisfies the objective with non-zero probability (no disjoint choice of towers)";
    }
    res.reason = o.str();
  } else {
    // Why blocks were left out: the most probable candidate tower using each.
    std::set<std::string> in_plan;
    for (const auto& t : res.best->towers) in_plan.insert(t.blocks.begin(), t.blocks.end());
    std::map<std::string, std::pair<double, std::pair<size_t, size_t>>> best_use;
    for (size_t i = 1; i <= n; ++i)
      for (size_t j = 0; j < s.slots[i].size(); ++j)
        for (const auto& b : s.slots[i][j].items) {
          if (in_plan.count(b)) continue;
          auto it = best_use.find(b);
          if (it == best_use.end() || s.slots[i][j].p > it->second.first) best_use[b] = {s.slots[i][j].p, {i, j}};
        }
    for (const auto& [b, u] : best_use) {
      if (past_deadline()) {
        res.stats.limit_hit = "timeout";
        res.exact = false;
        break;
      }
      const Candidate& c = s.slots[u.second.first][u.second.second];
      Avoided a;
      a.block = b;
      a.best_tower = c.items;
      a.height = opts.heights[u.second.first - 1];
      a.tower_probability = c.p;
      auto inf = explain(s, c.bdd, c.p, 1);
      std::ostringstream o;
      o.precision(3);
      o << b << " is not used: the most probable tower with it, " << list_text(c.items) << ", has P=" << c.p;
      if (!inf.empty()) {
        a.limiting = inf[0];
        o << ", limited most by " << inf[0].atom << " (p=" << inf[0].p << ", "
          << (inf[0].if_true ? "certain it would give " : "ruled out it would give ")
          << (inf[0].if_true ? inf[0].p_goal_if_true : inf[0].p_goal_if_false) << ")";
      }
      a.text = o.str();
      res.avoided.push_back(std::move(a));
    }
    std::stable_sort(res.avoided.begin(), res.avoided.end(),
                     [](const Avoided& x, const Avoided& y) { return x.tower_probability > y.tower_probability; });
  }
  // Stage probabilities.
  for (const auto& [a, f] : s.stage_atoms) res.stages.atoms.push_back({a, prob(s, f)});
  if (s.grounding == "lineage") {
    // The towers of the plans returned and of the avoided blocks' best towers.
    std::vector<std::vector<std::string>> ts;
    if (res.best)
      for (const auto& t : res.best->towers) ts.push_back(t.blocks);
    for (const auto& p : res.alternatives)
      for (const auto& t : p.towers) ts.push_back(t.blocks);
    for (const auto& a : res.avoided) ts.push_back(a.best_tower);
    std::set<std::string> seen;
    for (const auto& t : ts) {
      std::string atom = normalise(replace_all(replace_all(opts.tower_atom, "%T", list_text(t)), "%H",
                                               std::to_string(t.size())), "tower atom");
      if (!seen.insert(atom).second) continue;
      auto it = s.lazy_towers.find(atom);
      if (it == s.lazy_towers.end()) it = s.lazy_towers.emplace(atom, lineage_of(s, atom)).first;
      res.stages.towers.push_back({atom, prob(s, it->second)});
    }
  }
  for (const auto& [a, f] : s.tower_atoms) res.stages.towers.push_back({a, prob(s, f)});
  for (const auto& [a, f] : s.site_atoms) res.stages.sites.push_back({a, prob(s, f)});
  res.stats.explain_ms = ms_since(t0);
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
  if (m.engine) m.plan_limits(m.engine->options().limits);  // this plan's deadline and memory, not a past one's
  Result res;
  std::string sig = Impl::frame_signature(atoms, groups);
  std::string osig = m.options_key();
  if (m.st && sig == m.signature && osig == m.opts_signature) {
    res.stats.reused = true;
  } else {
    m.st.reset();
    m.signature.clear();
    m.build(atoms, groups, res);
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
  res.stats.choices = s.choice_head.size();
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
