// The lineage grounder (see strata/prob/lineage.hpp): a Prolog program compiled so that each
// proof carries the probabilistic choices it uses, run in the crisp engine's union world.
#include "strata/prob/lineage.hpp"

#include <functional>
#include <map>
#include <set>

#include "strata/logic/parser.hpp"
#include "strata/logic/writer.hpp"

namespace strata::prob {

namespace {

logic::Ast parse_ast(const std::string& text, const std::string& what) { return read_term(text, what); }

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


}  // namespace

struct LineageGrounder::Impl {
  std::unique_ptr<logic::Engine> engine;
  std::string unsupported;  // why the program cannot be ground by lineage ("" if it can)
  std::set<std::pair<std::string, size_t>> udefined;        // predicates of the program
  std::vector<std::pair<logic::Ast, logic::Ast>> lclauses;  // the program's clauses (head, body)
  size_t frame_mark = SIZE_MAX;  // the engine's layer holding the current frame (SIZE_MAX: none)
  uint64_t proofs = 0;
  // The current frame's compilation (add_choices).
  std::set<std::pair<std::string, size_t>> preds;      // user predicates, the choices' included
  std::set<std::pair<std::string, size_t>> rules;      // predicates with a clause that has a body
  std::set<std::pair<std::string, size_t>> recursive;  // those on a cycle of calls
  std::map<std::pair<std::string, size_t>, std::set<std::pair<std::string, size_t>>> reach;  // callees, transitively
  LineageCompiler lc{preds, rules, recursive, {}, {}};
  std::vector<int64_t> ids;
};

LineageGrounder::LineageGrounder(const std::string& program, const std::string& name, const logic::EngineOptions& eo)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.engine = std::make_unique<logic::Engine>(eo);
  try {
    m.engine->consult_string(program, name);
  } catch (const logic::ParseError& e) {
    throw ProbLogError(e.what(), e.location());
  } catch (const std::exception& e) {
    throw ProbLogError(e.what());
  }
  // The program once more as (Head, Body) pairs, for the lineage compilation.
  logic::OpTable ops;
  std::vector<logic::ReadClause> clauses;
  try {
    clauses = logic::parse_program(program, name, ops);
  } catch (const logic::ParseError& e) {
    throw ProbLogError(e.what(), e.location());
  }
  for (const auto& rc : clauses) {
    const logic::Ast& t = rc.term;
    if (t.is_compound(":-", 1) || t.is_compound("?-", 1)) continue;  // directives
    bool rule = t.is_compound(":-", 2) || t.is_compound("<-", 2);
    const logic::Ast& h = rule ? t.args[0] : t;
    if (h.is_compound("::", 2) || h.is_compound(";", 2)) {
      m.unsupported = "the program has probabilistic clauses";
      continue;
    }
    if (h.is_compound("query", 1) || h.is_compound("evidence", 1) || h.is_compound("evidence", 2)) {
      m.unsupported = "the program has query/evidence";
      continue;
    }
    if (h.kind != logic::Ast::Kind::Atom && h.kind != logic::Ast::Kind::Compound) continue;
    m.udefined.insert({h.name, h.arity()});
    m.lclauses.emplace_back(h, rule ? t.args[1] : logic::Ast::atom("true"));
  }
  m.engine->consult_string(kLineageInterpreter, "<lineage interpreter>");
}

LineageGrounder::LineageGrounder(LineageGrounder&&) noexcept = default;
LineageGrounder& LineageGrounder::operator=(LineageGrounder&&) noexcept = default;
LineageGrounder::~LineageGrounder() = default;

logic::Engine& LineageGrounder::engine() { return *impl_->engine; }
const std::string& LineageGrounder::unsupported() const { return impl_->unsupported; }
uint64_t LineageGrounder::proof_count() const { return impl_->proofs; }

void LineageGrounder::begin_frame() {
  Impl& m = *impl_;
  if (m.frame_mark != SIZE_MAX) {
    m.engine->pop_layer(m.frame_mark);
    m.frame_mark = SIZE_MAX;
  }
  m.engine->prove("abolish_all_tables");  // memoised lineages of the previous frame
  m.frame_mark = m.engine->push_layer();
  m.proofs = 0;
}

void LineageGrounder::add_fact(const logic::Ast& atom, const std::optional<logic::Ast>& condition) {
  if (!condition) {
    impl_->engine->add_clause(atom);
    return;
  }
  impl_->engine->add_clause(logic::Ast::compound(":-", {atom, *condition}));
}

std::vector<GroundProgram::Choice> LineageGrounder::add_choices(const WeightedTerms& w) {
  Impl& m = *impl_;
  if (!m.unsupported.empty()) throw LineageUnsupported(m.unsupported);
  std::vector<GroundProgram::Choice> choices;
  m.preds = m.udefined;
  m.rules.clear();
  m.recursive.clear();
  m.reach.clear();
  std::vector<std::pair<logic::Ast, logic::Ast>> choice_clauses;  // (head, body ending in '$ch'(Id))
  auto add_choice = [&](const WeightedTerms::Term& t, const std::optional<logic::Ast>& cond, std::string group,
                        uint32_t head, ChoiceOrigin origin) {
    const auto id = int64_t(choices.size());
    choices.push_back({std::move(group), head, t.p, t.text, origin});
    if (t.p > 0) {
      m.preds.insert({t.term.name, t.term.arity()});
      logic::Ast ch = logic::Ast::compound("$ch", {logic::Ast::integer(id)});
      logic::Ast body = cond ? logic::Ast::compound(",", {*cond, ch}) : ch;
      choice_clauses.emplace_back(t.term, std::move(body));
    }
  };
  for (size_t i = 0; i < w.atoms.size(); ++i)
    add_choice(w.atoms[i], std::nullopt, "w" + std::to_string(i), 0, {ChoiceOrigin::Kind::weighted, uint32_t(i)});
  for (size_t gi = 0; gi < w.groups.size(); ++gi)
    for (size_t h = 0; h < w.groups[gi].heads.size(); ++h)
      add_choice(w.groups[gi].heads[h], w.groups[gi].condition, "g" + std::to_string(gi), uint32_t(h),
                 {ChoiceOrigin::Kind::group, uint32_t(gi)});
  auto& preds = m.preds;
  auto& rules = m.rules;
  auto& recursive = m.recursive;
  auto& reach = m.reach;
  auto& lc = m.lc;
  auto& lclauses = m.lclauses;
  auto& engine = m.engine;
  // The program and the frame's choices, compiled for lineage (see LineageCompiler).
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
    lc.cyclic = [&m](const std::pair<std::string, size_t>& p, const std::pair<std::string, size_t>& q) {
      auto a = m.reach.find(p), b = m.reach.find(q);
      return m.recursive.count(q) && a != m.reach.end() && b != m.reach.end() && a->second.count(q) && b->second.count(p);
    };
    for (const auto& [nm, ar] : preds) {
      auto w = LineageCompiler::wrappers(nm, ar, rules.count({nm, ar}) > 0, recursive.count({nm, ar}) > 0);
      for (const auto& d : w.directives) engine->prove(d);  // before the clauses
      for (const auto& c : w.clauses) engine->add_clause(c);
    }
    for (const auto& [h, b] : lclauses) engine->add_clause(lc.clause(h, b));
    for (const auto& [h, b] : choice_clauses) engine->add_clause(lc.clause(h, b));
  } catch (const logic::PrologError& e) {
    throw LineageUnsupported(std::string("the program could not be compiled for lineage: ") + e.what());
  }
  return choices;
}

void LineageGrounder::proofs(const std::string& crisp, const std::string& goal, const std::string& var,
                             const std::function<void(const logic::Engine::Query&, const Proof&)>& each,
                             const std::vector<std::string>& also) {
  Impl& m = *impl_;
  // crisp, Q = Goal, Goal compiled for lineage with [] in and L out, as one clause body.
  logic::Ast g = parse_ast(goal, "goal " + goal);
  m.lc.head_pred = {};
  LineageCompiler::Out c = m.lc.body(g, logic::Ast::atom("[]"));
  logic::Ast run = LineageCompiler::conj(
      LineageCompiler::eq(logic::Ast::var("Q"), g),
      LineageCompiler::conj(std::move(c.goal), LineageCompiler::eq(logic::Ast::var("L"), std::move(c.out))));
  if (!crisp.empty()) run = LineageCompiler::conj(parse_ast(crisp, "generator " + crisp), std::move(run));
  try {
    std::vector<std::string> names = {var, "Q", "L"};
    names.insert(names.end(), also.begin(), also.end());
    auto q = m.engine->query(logic::Ast::compound("$plan_q", {std::move(run)}), names);
    while (q.next()) {
      ++m.proofs;
      if (q.int_list("L", m.ids)) {  // a plain list of choice ids, read without building its term
        each(q, Proof{&m.ids, nullptr});
      } else {
        const logic::Ast l = q.binding("L");
        each(q, Proof{nullptr, &l});
      }
    }
  } catch (const LimitExceeded& e) {
    // Only the step bound makes the goal unsupported (the tabled grounder may do better); past a
    // deadline or the memory ceiling, the tabled grounder would be stopped too.
    if (e.limit() != "steps") throw;
    throw LineageUnsupported(std::string("a limit of the lineage interpreter was hit (") + e.what() + ")");
  } catch (const logic::PrologError& e) {
    throw LineageUnsupported(std::string("the lineage interpreter stopped: ") + e.what());
  }
}

}  // namespace strata::prob
