// ProbLog programs: rewriting into plain Prolog, relevant grounding with a tabled
// meta-interpreter run by the engine, BDD compilation with least fixpoints over positive cycles,
// and weighted model counting.
#include "strata/prob/problog.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <functional>
#include <fstream>
#include <map>
#include <sstream>
#include <unordered_map>

#include "strata/logic/engine.hpp"
#include "strata/logic/io.hpp"
#include "strata/logic/parser.hpp"
#include "strata/logic/writer.hpp"
#include "strata/prob/weigh.hpp"
#include "strata/prob/wmc.hpp"

namespace strata::prob {

using logic::Ast;

namespace {

// The meta-interpreter. '$g'(G) proves a user atom G, recording for each ground instance the
// literals of the rule instance used: pos(A), neg(A) and ch(K, I, Vars, Ps) for the choice of
// head I of the probabilistic clause K under the grounding Vars. Builtins are run directly.
const char* const kGrounder = R"PL(
:- table '$g'/1.
'$g'(G) :- '$canon'(G, C), '$rule'(G, B), '$gb'(B, L), '$rec'(C, G, L).
'$rec'(C, G, L) :- '$canon'(G, G1), ( '$remember'(r(C, G1, L)) -> assertz('$gr'(C, G1, L)) ; true ).
'$canon'(A, A1) :- ( ground(A) -> A1 = A ; copy_term(A, A1), numbervars(A1, 0, _) ).
'$user'(A) :- callable(A), functor(A, N, Ar), '$udef'(N, Ar).
'$gb'(V, _) :- var(V), !, throw(error(instantiation_error, call(V))).
'$gb'(true, []) :- !.
'$gb'((A, B), L) :- !, '$gb'(A, LA), '$gb'(B, LB), append(LA, LB, L).
'$gb'((C -> T ; E), L) :- !, ( '$det'(C) -> ( call(C) -> '$gb'(T, L) ; '$gb'(E, L) )
                            ; throw(error(domain_error(deterministic_condition, C), if_then_else)) ).
'$gb'((A ; B), L) :- !, ( '$gb'(A, L) ; '$gb'(B, L) ).
'$gb'(\+ A, L) :- !, '$gneg'(A, L).
'$gb'(not(A), L) :- !, '$gneg'(A, L).
'$gb'(call(G), L) :- !, '$gb'(G, L).
'$gb'(findall(T, G, R), L) :- '$user'(G), !, '$canon'(G, C),
    findall(A, ('$g'(G), '$canon'(G, A)), As0), list_to_set(As0, As),
    length(As, N), ( N =< 16 -> true ; throw(error(representation_error(findall_answers(N, max(16))), findall(T, G, R))) ),
    '$fa'(As, G, T, C, R0, L), R = R0.
'$gb'(all(T, G, R), L) :- !, '$gb'(findall(T, G, R0), L), R0 \== [], R = R0.
'$gb'(C, L) :- compound(C), C =.. [call, G|As], !, G =.. L0, append(L0, As, L1), G2 =.. L1, '$gb'(G2, L).
'$gb'(is_list(X), []) :- !, '$pl_is_list'(X).  % ProbLog's is_list/1 accepts partial lists
'$gb'('$choice'(K, I, V, Ps), [ch(K, I, V, Qs)]) :- !,
    ( ground(V) -> true ; throw(error(instantiation_error, nonground_probabilistic_clause(K))) ),
    '$evals'(Ps, Qs).
'$gb'(A, L) :- '$user'(A), !, '$canon'(A, C), '$g'(A), '$canon'(A, A1), L = [pos(C, A1)].
'$gb'(A, []) :- '$is_defined'(A), !, call(A).
'$gb'(A, _) :- '$unknown_fail', !, fail.
'$gb'(A, _) :- functor(A, N, Ar), throw(error(existence_error(procedure, N/Ar), A)).
'$gneg'(A, L) :- ( ground(A) -> true ; throw(error(instantiation_error, nonground_negation(A))) ),
    ( '$user'(A) -> forall('$g'(A), true), L = [neg(A, A)]
    ; '$is_defined'(A) -> \+ call(A), L = []
    ; '$unknown_fail' -> L = []
    ; functor(A, N, Ar), throw(error(existence_error(procedure, N/Ar), A)) ).
% findall over probabilistic answers: in each world the list holds the answers true in it, so
% the grounding enumerates which answers hold (a literal for each, positive or negated).
'$fa'([], _, _, _, [], []).
'$fa'([A|As], G, T, C, [TA|R], [pos(C, A)|L]) :- copy_term(G-T, A-TA), '$fa'(As, G, T, C, R, L).
'$fa'([A|As], G, T, C, R, [neg(C, A)|L]) :- '$fa'(As, G, T, C, R, L).
'$pl_is_list'(X) :- var(X), !.
'$pl_is_list'([]) :- !.
'$pl_is_list'([_|T]) :- '$pl_is_list'(T).
'$det'(V) :- var(V), !, fail.
'$det'((A, B)) :- !, '$det'(A), '$det'(B).
'$det'(A) :- \+ '$user'(A).
'$evals'([], []).
'$evals'([E|Es], [P|Ps]) :- catch(P0 is E, _, throw(error(type_error(probability, E), choice))), P is float(P0), '$evals'(Es, Ps).
'$ground_goal'(\+ Q) :- !, '$ground_goal'(Q).
'$ground_goal'(Q) :- '$user'(Q), !, forall('$g'(Q), true).
'$ground_goal'(Q) :- '$is_defined'(Q), !.
'$ground_goal'(_) :- '$unknown_fail', !.
'$ground_goal'(Q) :- functor(Q, N, Ar), throw(error(existence_error(procedure, N/Ar), Q)).
'$ground_all' :- forall('$query'(Q), '$ground_goal'(Q)), forall('$evidence'(A, _), '$ground_goal'(A)).
'$query_answers'(Q, As) :- '$query'(Q), '$qa'(Q, As).
'$qa'(\+ A, [A-(\+ A)]) :- !, ( ground(A) -> true ; throw(error(instantiation_error, nonground_negative_query(A))) ).
'$qa'(Q, As) :- '$user'(Q), !, '$canon'(Q, C), findall(C-A, ('$g'(Q), '$canon'(Q, A)), As0), list_to_set(As0, As).
'$qa'(Q, As) :- '$is_defined'(Q), !, '$canon'(Q, C), findall(C-A, (call(Q), '$canon'(Q, A)), As0),
    list_to_set(As0, As), forall(member(C1-A1, As), assertz('$gr'(C1, A1, []))).
'$qa'(_, []).
)PL";

std::string text(const Ast& a, const logic::OpTable& ops) { return logic::format_term(a, ops); }

void collect_vars(const Ast& a, std::vector<std::string>& out) {
  if (a.kind == Ast::Kind::Var) {
    if (a.name != "_" && std::find(out.begin(), out.end(), a.name) == out.end()) out.push_back(a.name);
    return;
  }
  for (const Ast& x : a.args) collect_vars(x, out);
  if (a.tail) collect_vars(*a.tail, out);
}

// Answers come back with their variables numbered ('$VAR'(N)).
bool has_numbered_var(const Ast& a) {
  if (a.is_compound("$VAR", 1) || a.kind == Ast::Kind::Var) return true;
  for (const Ast& x : a.args)
    if (has_numbered_var(x)) return true;
  return a.tail && has_numbered_var(*a.tail);
}

// Annotated heads of `h`: (probability expression, atom) pairs, or empty for a plain head.
bool annotated_heads(const Ast& h, std::vector<std::pair<Ast, Ast>>& out) {
  if (h.is_compound("::", 2)) {
    out.emplace_back(h.args[0], h.args[1]);
    return true;
  }
  if (h.is_compound(";", 2)) {
    std::vector<std::pair<Ast, Ast>> l, r;
    if (annotated_heads(h.args[0], l) && annotated_heads(h.args[1], r)) {
      out.insert(out.end(), l.begin(), l.end());
      out.insert(out.end(), r.begin(), r.end());
      return true;
    }
  }
  return false;
}

std::string loc_prefix(const logic::Location& l) { return l.line ? l.str() + ": " : std::string(); }

}  // namespace

struct ProbLog::Impl {
  ProbLogOptions opts;
  std::string name;
  std::ostringstream program;  // the rewritten Prolog program
  std::vector<std::string> defined;
  size_t next_clause = 0;
  std::vector<std::pair<logic::Location, std::string>> clause_info;  ///< per probabilistic clause: where, its head
  std::vector<ChoiceOrigin> clause_origin;  ///< per probabilistic clause: the hand-over item it was made from
  ChoiceOrigin origin;                      ///< of the clauses being added (add_weighted)
  /// set_probability's changes, in order: applied again when the program is ground anew (a query
  /// added by explain() grounds again; the new probabilities must not fall back to the text's).
  std::vector<std::pair<std::string, double>> overrides;
  logic::OpTable ops;
  bool grounded = false;
  GroundProgram gp;
  std::vector<uint32_t> open_answers;  // query atoms that are answers of non-ground queries

  void define(const Ast& head) {
    std::string key;
    if (head.kind == Ast::Kind::Atom) key = "'$udef'(" + logic::format_atom(head.name) + ",0).";
    else if (head.kind == Ast::Kind::Compound)
      key = "'$udef'(" + logic::format_atom(head.name) + "," + std::to_string(head.args.size()) + ").";
    else if (head.kind == Ast::Kind::List) key = "'$udef'('[|]',2).";
    else return;
    if (std::find(defined.begin(), defined.end(), key) == defined.end()) defined.push_back(key);
  }

  void add_clause(const logic::ReadClause& rc) {
    const Ast& t = rc.term;
    if (t.is_compound(":-", 1) || t.is_compound("?-", 1)) {
      const Ast& d = t.args[0];
      if (d.is_compound("unknown", 1) && d.args[0].kind == Ast::Kind::Atom) {
        // ProbLog's flag: undefined predicates fail (instead of raising an existence error)
        if (d.args[0].name == "fail") program << "'$unknown_fail'.\n";
        else if (d.args[0].name != "error")
          throw ProbLogError(loc_prefix(rc.loc) + "error: unknown/1 takes fail or error, not " + text(d.args[0], ops));
        return;
      }
      if (d.is_compound("consult", 1) || d.is_compound("ensure_loaded", 1) || d.kind == Ast::Kind::List) {
        std::vector<Ast> files;
        if (d.kind == Ast::Kind::List) files = d.args;
        else if (d.args[0].kind == Ast::Kind::List) files = d.args[0].args;
        else files.push_back(d.args[0]);
        for (const Ast& f : files) consult(f, rc.loc);
        return;
      }
      program << ":- " << text(d, ops) << ".\n";
      return;
    }
    Ast head = t, body = Ast::atom("true");
    if (t.is_compound(":-", 2) || t.is_compound("<-", 2)) {
      head = t.args[0];
      body = t.args[1];
    }
    std::string b = text(body, ops);
    if (head.is_compound("query", 1)) {
      if (head.args[0].kind == Ast::Kind::Var && body.kind == Ast::Kind::Atom && body.name == "true")
        throw ProbLogError(loc_prefix(rc.loc) + "error: query(" + text(head.args[0], ops) +
                           ") has a variable for its query: it would ask for every atom the program can prove");
      program << "'$query'(" << text(head.args[0], ops) << ") :- " << b << ".\n";
      return;
    }
    if (head.is_compound("evidence", 1) || head.is_compound("evidence", 2)) {
      std::string v = head.args.size() == 2 ? text(head.args[1], ops) : "true";
      program << "'$evidence'(" << text(head.args[0], ops) << "," << v << ") :- " << b << ".\n";
      return;
    }
    std::vector<std::pair<Ast, Ast>> heads;
    if (!annotated_heads(head, heads)) {
      define(head);
      std::string h = text(head, ops);
      program << "'$rule'(" << h << ",(" << b << ")).\n";
      program << h << " :- " << b << ".\n";  // for builtins that call it (findall, forall, ...)
      return;
    }
    size_t k = next_clause++;
    if (clause_info.size() <= k) clause_info.resize(k + 1);
    clause_info[k] = {rc.loc, text(head, ops)};
    if (clause_origin.size() <= k) clause_origin.resize(k + 1);
    clause_origin[k] = origin;
    std::vector<std::string> vars;
    collect_vars(t, vars);
    std::string v = "v(" + std::to_string(k);
    for (auto& x : vars) v += "," + x;
    v += ")";
    std::string ps = "[";
    for (size_t i = 0; i < heads.size(); ++i) ps += (i ? "," : "") + text(heads[i].first, ops);
    ps += "]";
    for (size_t i = 0; i < heads.size(); ++i) {
      const Ast& a = heads[i].second;
      if (a.kind != Ast::Kind::Atom && a.kind != Ast::Kind::Compound)
        throw ProbLogError(loc_prefix(rc.loc) + "error: the head of a probabilistic clause is not an atom: " +
                           text(a, ops));
      define(a);
      program << "'$rule'(" << text(a, ops) << ",((" << b << "),'$choice'(" << k << "," << i << "," << v << ","
              << ps << "))).\n";
      // possibly true, for plain Prolog calls (the bodies of query/1 and evidence clauses, as
      // in query(bidding(I,T,As)) :- appears(I,T).)
      program << text(a, ops) << " :- " << b << ".\n";
    }
  }

  // :- consult(F): F relative to the directory of the file that consults it, '.pl' added when F
  // has no such file; a file already loaded (or being loaded) is not loaded again.
  std::vector<std::string> loading, loaded;
  void consult(const Ast& f, const logic::Location& loc) {
    std::string rel;
    if (f.kind == Ast::Kind::Atom) rel = f.name;
    else if (f.kind == Ast::Kind::String) rel = f.name;
    else throw ProbLogError(loc_prefix(loc) + "error: consult/1 expects a file name, not " + text(f, ops));
    std::string base = loading.empty() ? std::string() : loading.back();
    std::string dir = base.find('/') == std::string::npos ? std::string() : base.substr(0, base.rfind('/') + 1);
    std::string path = (!rel.empty() && rel[0] == '/') ? rel : dir + rel;
    struct stat st;
    if (stat(path.c_str(), &st) != 0) {
      if (stat((path + ".pl").c_str(), &st) != 0)
        throw ProbLogError(loc_prefix(loc) + "error: consult: cannot open " + path + " (nor " + path + ".pl)");
      path += ".pl";
    }
    for (const auto& x : loaded)
      if (x == path) return;
    for (const auto& x : loading)
      if (x == path) return;
    std::string text;
    try {
      text = logic::read_file(path);
    } catch (const logic::IoError& e) {
      throw ProbLogError(loc_prefix(loc) + "error: consult: " + e.what());
    }
    load_text(text, path);
  }

  void load_text(const std::string& src, const std::string& file) {
    loading.push_back(file);
    logic::ParseOptions po;
    try {
      for (const auto& rc : logic::parse_program(src, file, ops, po)) add_clause(rc);
    } catch (const logic::ParseError& e) {
      loading.pop_back();
      throw ProbLogError(e.what(), e.location());
    } catch (...) {
      loading.pop_back();
      throw;
    }
    loading.pop_back();
    loaded.push_back(file);
  }

  void run_grounding();
  struct Compiled {
    std::unique_ptr<BddManager> mgr;  // declared first: destroyed after the handles below
    CompiledProgram program;          // prob::compile's: the choices' encoding, atoms, evidence
  };
  Compiled compile(bool one_hot, bool simplify = false);  // LimitExceeded when a limit stops it
  Compiled compile_unchecked(bool one_hot, bool simplify);
  void sequential_weights(std::vector<double>& pos, std::vector<double>& neg) const;
  std::vector<QueryResult> evaluate();
  std::vector<std::pair<std::string, WmcCircuit>> build_circuits(const Compiled& c) const;
  std::unique_ptr<Compiled> compiled;                      // probabilities: compiled once
  std::vector<std::pair<std::string, WmcCircuit>> circuits;  // evidence first, then the queries
};

ProbLog::ProbLog() : impl_(std::make_unique<Impl>()) {}
ProbLog::ProbLog(ProbLog&&) noexcept = default;
ProbLog& ProbLog::operator=(ProbLog&&) noexcept = default;
ProbLog::~ProbLog() = default;

ProbLog ProbLog::from_string(const std::string& text, const std::string& name, ProbLogOptions opts) {
  ProbLog pl;
  pl.impl_->opts = opts;
  pl.impl_->name = name;
  // ProbLog's own operators
  pl.impl_->ops.add(1200, logic::OpType::xfx, "<-");
  pl.impl_->ops.add(900, logic::OpType::fy, "not");
  pl.impl_->load_text(text, name);
  return pl;
}

ProbLog ProbLog::from_file(const std::string& path, ProbLogOptions opts) {
  std::string text;
  try {
    text = logic::read_file(path);
  } catch (const logic::IoError& e) {
    throw ProbLogError(e.what());
  }
  return from_string(text, path, opts);
}

namespace {
// A term given on its own (a command-line query or evidence), checked callable, as program text.
logic::Ast read_callable(const std::string& text, const std::string& source, logic::OpTable& ops, const char* what) {
  logic::ReadClause rc;
  try {
    rc = logic::parse_term(text, source, ops);
  } catch (const logic::ParseError& e) {
    throw ProbLogError(e.what(), e.location());
  }
  using K = logic::Ast::Kind;
  if (rc.term.kind != K::Atom && rc.term.kind != K::Compound)
    throw ProbLogError(source + ":1:1: error: " + what + " must be an atom or a compound term, not " +
                       logic::format_term(rc.term, ops));
  return rc.term;
}
}  // namespace

void ProbLog::add_evidence(const std::string& atom, bool value, const std::string& source) {
  logic::Ast t = read_callable(atom, source, impl_->ops, "evidence");
  impl_->grounded = false;
  impl_->program << "'$evidence'((" << logic::format_term(t, impl_->ops, {true, true, false}) << ")," << (value ? "true" : "false")
                 << ").\n";
}

void ProbLog::add_evidence_text(const std::string& text, const std::string& source) {
  logic::Ast t = read_callable(text, source, impl_->ops, "evidence");
  std::vector<const logic::Ast*> items, todo{&t};
  while (!todo.empty()) {  // the items of a;b;c, left to right
    const logic::Ast* x = todo.back();
    todo.pop_back();
    if (x->is_compound(";", 2)) {
      todo.push_back(&x->args[1]);
      todo.push_back(&x->args[0]);
    } else {
      items.push_back(x);
    }
  }
  for (const logic::Ast* x : items) {
    const logic::Ast* atom = x;
    bool value = true;
    if (x->is_compound("=", 2) && x->args[1].kind == logic::Ast::Kind::Atom &&
        (x->args[1].name == "true" || x->args[1].name == "false")) {
      atom = &x->args[0];
      value = x->args[1].name == "true";
    }
    using K = logic::Ast::Kind;
    if (atom->kind != K::Atom && atom->kind != K::Compound)
      throw ProbLogError(source + ":1:1: error: evidence must be an atom or a compound term, not " +
                         logic::format_term(*atom, impl_->ops));
    impl_->grounded = false;
    impl_->program << "'$evidence'((" << logic::format_term(*atom, impl_->ops, {true, true, false}) << "),"
                   << (value ? "true" : "false") << ").\n";
  }
}

void ProbLog::add_weighted(const std::vector<logic::WeightedAtom>& atoms,
                           const std::vector<logic::CategoricalGroup>& groups) {
  add_weighted(WeightedTerms::read(atoms, groups));
}

void ProbLog::add_weighted(const WeightedTerms& w) {
  // Each item becomes a probabilistic clause of the program, built as a term (its atom was read
  // once, by WeightedTerms::read) and tagged with its origin, which its ground choices keep.
  Impl& m = *impl_;
  m.grounded = false;
  auto add = [&](Ast clause, ChoiceOrigin origin) {
    logic::ReadClause rc;
    rc.term = std::move(clause);
    m.origin = origin;
    try {
      m.add_clause(rc);
    } catch (...) {
      m.origin = {};
      throw;
    }
    m.origin = {};
  };
  for (size_t i = 0; i < w.atoms.size(); ++i)
    add(Ast::compound("::", {Ast::real(w.atoms[i].p), w.atoms[i].term}), {ChoiceOrigin::Kind::weighted, uint32_t(i)});
  for (size_t gi = 0; gi < w.groups.size(); ++gi) {
    const auto& g = w.groups[gi];
    if (g.heads.empty()) continue;
    Ast head;
    for (size_t i = g.heads.size(); i-- > 0;) {
      Ast h = Ast::compound("::", {Ast::real(g.heads[i].p), g.heads[i].term});
      head = i + 1 == g.heads.size() ? std::move(h) : Ast::compound(";", {std::move(h), std::move(head)});
    }
    if (g.condition) head = Ast::compound(":-", {std::move(head), *g.condition});
    add(std::move(head), {ChoiceOrigin::Kind::group, uint32_t(gi)});
  }
}

const GroundProgram& ProbLog::ground() {
  if (!impl_->grounded) {
    impl_->circuits.clear();
    impl_->compiled.reset();
    impl_->run_grounding();
  }
  return impl_->gp;
}

std::vector<QueryResult> ProbLog::evaluate() {
  ground();
  return impl_->evaluate();
}

// Grounding ------------------------------------------------------------------------------------

void ProbLog::Impl::run_grounding() {
  logic::EngineOptions eo;
  eo.limits = opts.limits;
  if (eo.limits.max_resident_bytes == 0 && eo.limits.max_memory_mb > 0)  // see ProbLogOptions::limits
    eo.limits.max_resident_bytes = logic::resident_ceiling(logic::mb_bytes(eo.limits.max_memory_mb));
  logic::Engine e(eo);
  std::string src = program.str();
  std::string decls = ":- op(900, fy, not).\n:- op(1200, xfx, <-).\n"
                      ":- dynamic('$gr'/3).\n:- dynamic('$query'/1).\n:- dynamic('$evidence'/2).\n"
                      ":- dynamic('$rule'/2).\n:- dynamic('$udef'/2).\n:- dynamic('$unknown_fail'/0).\n";
  for (auto& d : defined) decls += d + "\n";
  try {
    e.consult_string(decls, "<declarations>");
    e.consult_string(kGrounder, "<grounder>");
    e.consult_string(src, name);
  } catch (const logic::ParseError& err) {
    throw ProbLogError(err.what(), err.location());
  }
  try {
    if (!e.prove("'$ground_all'")) throw ProbLogError(name + ": error: grounding failed");
  } catch (const logic::PrologError& err) {
    throw ProbLogError(name + ": error: " + err.what());
  } catch (const LimitExceeded& err) {  // the same limit, its message saying where and what to try
    throw LimitExceeded(err.limit(),
                        name + ": error: grounding stopped: " + err.what() +
                            "; the relevant ground program may be infinite (a non-ground query or a recursion "
                            "over an unbounded domain, such as nat(s(X)) :- nat(X)), or it needs a larger limit",
                        err.value());
  }
  GroundProgram g;
  open_answers.clear();
  std::unordered_map<std::string, uint32_t> atom_id;
  // A node is an answer of a call (the call pattern matters when non-logical builtins such as
  // ==/2 or var/1 make answers depend on it, as in ProbLog's grounder).
  auto node = [&](const Ast& call, const Ast& ans) {
    std::string t = logic::format_term(ans, ops);
    std::string key = logic::format_term(call, ops) + "\x1f" + t;
    auto it = atom_id.find(key);
    if (it != atom_id.end()) return it->second;
    uint32_t id = uint32_t(g.atoms.size());
    g.atoms.push_back(t);
    g.rules.emplace_back();
    atom_id.emplace(key, id);
    return id;
  };
  auto atom = [&](const Ast& a) { return node(a, a); };
  auto qa = e.query("'$query_answers'(Q, As)");
  while (qa.next()) {
    Ast qq = qa.binding("Q"), as = qa.binding("As");
    std::vector<std::string> vs;
    collect_vars(qq, vs);
    auto add_query = [&](uint32_t id) {
      if (std::find(g.queries.begin(), g.queries.end(), id) == g.queries.end()) g.queries.push_back(id);
    };
    if (vs.empty() && qq.is_compound("\\+", 1)) {
      g.negated_queries.push_back(atom(qq.args[0]));
    } else if (vs.empty() && as.args.empty()) {
      add_query(atom(qq));  // a ground query without derivations: probability 0
    } else {
      for (const Ast& pr : as.args) {
        const Ast& c = pr.args[0];
        const Ast& a = pr.args[1];
        uint32_t id = node(c, a);
        if (has_numbered_var(a)) g.nonground_answers.push_back(id);
        if (!vs.empty()) open_answers.push_back(id);
        add_query(id);
      }
    }
  }
  qa.close();
  std::map<std::string, std::vector<uint32_t>> group_choices;  // group -> choice ids per head
  std::unordered_map<std::string, bool> seen_rule;
  auto q = e.query("'$gr'(C, G, L)");
  while (q.next()) {
    Ast ca = q.binding("C"), ga = q.binding("G"), la = q.binding("L");
    std::string key = logic::format_term(ca, ops) + "|" + logic::format_term(ga, ops) + "|" + logic::format_term(la, ops);
    if (!seen_rule.emplace(key, true).second) continue;
    uint32_t head = node(ca, ga);
    std::vector<GroundProgram::Literal> body;
    for (const Ast& lit : la.args) {
      if (lit.is_compound("pos", 2)) {
        body.push_back({GroundProgram::Literal::Atom, node(lit.args[0], lit.args[1])});
      } else if (lit.is_compound("neg", 2)) {
        body.push_back({GroundProgram::Literal::NegAtom, node(lit.args[0], lit.args[1])});
      } else if (lit.is_compound("ch", 4)) {
        std::string grp = logic::format_term(lit.args[2], ops);
        uint32_t i = uint32_t(lit.args[1].ival);
        auto& ids = group_choices[grp];
        if (ids.empty()) {
          const Ast& ps = lit.args[3];
          double sum = 0;
          for (size_t h = 0; h < ps.args.size(); ++h) {
            double p = ps.args[h].kind == Ast::Kind::Float ? ps.args[h].fval : double(ps.args[h].ival);
            if (!(p >= 0 && p <= 1)) {
              // Located at the probabilistic clause, named by its head (not the internal v(K,...)).
              const Ast& v = lit.args[2];
              size_t k = v.args.empty() ? SIZE_MAX : size_t(v.args[0].ival);
              std::string where = name + ": ", what = grp;
              if (k < clause_info.size()) {
                where = loc_prefix(clause_info[k].first);
                what = clause_info[k].second;
              }
              throw ProbLogError(where + "error: probability " + logic::format_term(ps.args[h], ops) +
                                 " is outside [0,1] in " + what);
            }
            sum += p;
            ids.push_back(uint32_t(g.choices.size()));
            ChoiceOrigin origin;
            {
              const Ast& v = lit.args[2];
              size_t k = v.args.empty() ? SIZE_MAX : size_t(v.args[0].ival);
              if (k < clause_origin.size()) origin = clause_origin[k];
            }
            g.choices.push_back({grp, uint32_t(h), p, {}, origin});
          }
          if (sum > 1 + 1e-9)
            throw ProbLogError(name + ": error: the probabilities of an annotated disjunction sum to " +
                               std::to_string(sum) + " > 1 in " + grp);
        }
        body.push_back({GroundProgram::Literal::Choice, ids.at(i)});
        if (g.choices[ids.at(i)].atom.empty()) g.choices[ids.at(i)].atom = g.atoms[head];
      }
    }
    g.rules[head].push_back(std::move(body));
  }
  q.close();
  auto ev = e.query("'$evidence'(A, V)");
  while (ev.next()) {
    Ast a = ev.binding("A"), v = ev.binding("V");
    std::vector<std::string> vs;
    collect_vars(a, vs);
    if (!vs.empty()) throw ProbLogError(name + ": error: non-ground evidence " + logic::format_term(a, ops));
    bool val = v.is_atom("true");
    if (!val && !v.is_atom("false"))
      throw ProbLogError(name + ": error: evidence value must be true or false: " + logic::format_term(v, ops));
    if (a.is_compound("\\+", 1)) {  // evidence(\+ A): A is false
      g.evidence.emplace_back(atom(a.args[0]), !val);
      continue;
    }
    g.evidence.emplace_back(atom(a), val);
  }
  for (const auto& [atom, p] : overrides)
    for (auto& c : g.choices)
      if (c.atom == atom) c.p = p;
  gp = std::move(g);
  grounded = true;
}

std::string GroundProgram::to_string() const {
  std::ostringstream o;
  o.precision(10);
  for (size_t c = 0; c < choices.size(); ++c) {
    const ChoiceOrigin& from = choices[c].origin;
    o << "% choice c" << c << ": " << choices[c].p << "::head " << choices[c].head << " of " << choices[c].group;
    if (from.kind == ChoiceOrigin::Kind::weighted) o << " (weighted atom " << from.index << ")";
    else if (from.kind == ChoiceOrigin::Kind::group) o << " (group " << from.index << ")";
    o << "\n";
  }
  for (size_t a = 0; a < atoms.size(); ++a) {
    for (const auto& body : rules[a]) {
      o << atoms[a];
      for (size_t i = 0; i < body.size(); ++i) {
        o << (i ? ", " : " :- ");
        const Literal& l = body[i];
        if (l.kind == Literal::Atom) o << atoms[l.index];
        else if (l.kind == Literal::NegAtom) o << "\\+ " << atoms[l.index];
        else o << "c" << l.index;
      }
      o << ".\n";
    }
  }
  for (uint32_t q : queries) o << "query(" << atoms[q] << ").\n";
  for (uint32_t q : negated_queries) o << "query(\\+" << atoms[q] << ").\n";
  for (auto [a, v] : evidence) o << "evidence(" << atoms[a] << "," << (v ? "true" : "false") << ").\n";
  return o.str();
}

// Compilation and evaluation ---------------------------------------------------------------

// Compiles every ground atom into a BDD over the probabilistic choices (prob::compile; see
// weigh.hpp for the encodings of annotated disjunctions): components bottom-up, a positive cycle iterated from
// false to its least fixpoint.
ProbLog::Impl::Compiled ProbLog::Impl::compile(bool one_hot, bool simplify) {
  try {
    return compile_unchecked(one_hot, simplify);
  } catch (const LimitExceeded& e) {
    throw LimitExceeded(e.limit(),
                        name + ": error: BDD compilation stopped: " + e.what() +
                            (e.limit() == "time" ? " (the time limit)" : "") +
                            "; approximate inference (sample, bounds) does not need the whole circuit",
                        e.value());
  }
}

ProbLog::Impl::Compiled ProbLog::Impl::compile_unchecked(bool one_hot, bool simplify) {
  const GroundProgram& g = gp;
  Compiled c;
  BddOptions bo;
  bo.node_limit = opts.bdd_node_limit;
  c.mgr = std::make_unique<BddManager>(0, bo);
  BddManager& mgr = *c.mgr;
  {
    // Compilation gets the same time budget as grounding, and never runs past Limits::deadline
    // (a command's overall timeout).
    auto d = std::chrono::steady_clock::time_point::max();
    if (opts.limits.timeout > 0 && opts.limits.timeout < logic::kNoTimeLimit)
      d = std::chrono::steady_clock::now() + std::chrono::microseconds(int64_t(opts.limits.timeout * 1e6));
    if (opts.limits.deadline != std::chrono::steady_clock::time_point{} && opts.limits.deadline < d) d = opts.limits.deadline;
    if (d != std::chrono::steady_clock::time_point::max()) mgr.set_deadline(d);
  }
  c.program = prob::compile(g, mgr, {one_hot, simplify}, name);
  return c;
}

// Weights of the sequential encoding from the choices' current probabilities (one variable
// per choice, in choice order).
void ProbLog::Impl::sequential_weights(std::vector<double>& pos, std::vector<double>& neg) const {
  pos = sequential_q(gp.choices, choice_probabilities(gp.choices));
  neg.resize(pos.size());
  for (size_t i = 0; i < pos.size(); ++i) neg[i] = 1 - pos[i];
}

// The evidence's circuit, then one per query answer, in evaluate()'s order.
std::vector<std::pair<std::string, WmcCircuit>> ProbLog::Impl::build_circuits(const Compiled& c) const {
  const GroundProgram& g = gp;
  std::vector<std::pair<std::string, WmcCircuit>> out;
  out.emplace_back("", WmcCircuit(c.program.evidence));
  for (uint32_t qa : g.queries) {
    // an answer of a non-ground query that holds in no world is not an answer (as in ProbLog,
    // whose grounding drops it): findall/3 over probabilistic goals enumerates such lists
    bool open = std::find(open_answers.begin(), open_answers.end(), qa) != open_answers.end();
    if (open && c.program.atom[qa].is_false()) continue;
    out.emplace_back(g.atoms[qa], WmcCircuit(c.program.atom[qa] & c.program.evidence));
  }
  for (uint32_t qa : g.negated_queries) out.emplace_back("\\+" + g.atoms[qa], WmcCircuit(~c.program.atom[qa] & c.program.evidence));
  return out;
}

std::vector<QueryResult> ProbLog::Impl::evaluate() {
  const GroundProgram& g = gp;
  if (!compiled) {
    auto c = std::make_unique<Compiled>();
    *c = compile(false, /*simplify=*/true);
    for (uint32_t qa : g.nonground_answers)
      if (!c->program.atom[qa].is_constant())
        throw ProbLogError(name + ": error: the query answer " + g.atoms[qa] +
                           " is not ground and its probability depends on probabilistic choices");
    circuits = build_circuits(*c);
    compiled = std::move(c);
  }
  // Evaluation only: the circuits stay; new probabilities are new weights.
  std::vector<double> pos, neg;
  sequential_weights(pos, neg);
  LiteralWeights<ProbabilitySemiring> w(pos, neg);
  std::vector<QueryResult> out;
  std::vector<double> lpos(pos.size()), lneg(pos.size());
  for (size_t i = 0; i < pos.size(); ++i) {
    lpos[i] = std::log(pos[i]);
    lneg[i] = std::log1p(-pos[i]);
  }
  LiteralWeights<LogProbabilitySemiring> lw(lpos, lneg);
  double pe = circuits[0].second.evaluate(w)[0];
  double lpe = circuits[0].second.evaluate(lw)[0];
  if (!g.evidence.empty() && pe <= 0 && lpe == LogProbabilitySemiring::kNegInf)
    throw ProbLogError(name + ": error: the evidence is inconsistent (its probability is 0)");
  for (size_t i = 1; i < circuits.size(); ++i) {
    double pq = circuits[i].second.evaluate(w)[0];
    double lpq = circuits[i].second.evaluate(lw)[0];
    if (g.evidence.empty()) out.push_back({circuits[i].first, pq, lpq});
    else out.push_back({circuits[i].first, pe > 0 ? pq / pe : std::exp(lpq - lpe), lpq - lpe});
  }
  return out;
}

void ProbLog::set_probability(const std::string& atom, double p) {
  ground();
  if (!(p >= 0 && p <= 1)) throw ProbLogError("set_probability: " + std::to_string(p) + " is outside [0,1]");
  auto& ch = impl_->gp.choices;
  bool found = false;
  for (size_t i = 0; i < ch.size(); ++i) {
    if (ch[i].atom != atom) continue;
    found = true;
    double sum = 0;
    for (size_t j = i - ch[i].head; j < ch.size() && ch[j].group == ch[i].group; ++j) sum += j == i ? p : ch[j].p;
    if (sum > 1 + 1e-9) throw ProbLogError("set_probability: the annotated disjunction of " + atom + " would sum to " +
                                           std::to_string(sum) + " > 1");
    ch[i].p = p;
    impl_->overrides.emplace_back(atom, p);
    // a variable of this disjunction compiled as a constant: the circuits must be rebuilt
    if (impl_->compiled)
      for (size_t j = i - ch[i].head; j < ch.size() && ch[j].group == ch[i].group; ++j)
        if (impl_->compiled->program.encoding.eliminated[j]) {
          impl_->compiled.reset();
          impl_->circuits.clear();
          break;
        }
  }
  if (!found) throw ProbLogError("set_probability: " + atom + " is not a probabilistic atom the queries depend on");
}

std::vector<Explanation> ProbLog::explain(const std::string& query, size_t k) {
  if (k == 0) throw ProbLogError("explain: the number of explanations (k) must be at least 1");
  logic::Ast qt = read_callable(query, "<query>", impl_->ops, "the query");
  impl_->program << "'$query'((" << logic::format_term(qt, impl_->ops, {true, true, false}) << ")).\n";
  impl_->grounded = false;
  ground();
  Impl& m = *impl_;
  const GroundProgram& g = m.gp;
  std::vector<double> pos, neg;
  m.sequential_weights(pos, neg);
  Impl::Compiled c = m.compile(false);
  // The query's atoms: ground answers of the query text.
  logic::OpTable ops = m.ops;
  std::vector<Explanation> out;
  std::string qtext;
  try {
    qtext = logic::format_term(logic::parse_term(query, "<query>", ops).term, ops);
  } catch (const logic::ParseError& e) {
    throw ProbLogError(e.what(), e.location());
  }
  std::vector<std::string> qvars;
  collect_vars(logic::parse_term(query, "<query>", ops).term, qvars);
  std::string functor = qtext.substr(0, qtext.find('('));
  for (uint32_t qa : g.queries) {
    const std::string& at = g.atoms[qa];
    bool match = qvars.empty() ? at == qtext : at.substr(0, at.find('(')) == functor;
    if (!match) continue;
    Bdd f = c.program.atom[qa];  // proofs of the query itself
    // k best paths to true: each node keeps its best k (probability, literals) by dynamic programming.
    struct Path {
      double p;
      std::vector<std::pair<Var, bool>> lits;
    };
    std::unordered_map<uint32_t, std::vector<Path>> memo;
    std::function<const std::vector<Path>&(const Bdd&)> best = [&](const Bdd& b) -> const std::vector<Path>& {
      auto it = memo.find(b.id());
      if (it != memo.end()) return it->second;
      std::vector<Path> r;
      if (b.is_true()) {
        r.push_back({1.0, {}});
      } else if (!b.is_false()) {
        Var v = b.var();
        for (int side = 0; side < 2; ++side) {
          Bdd child = side == 0 ? b.high() : b.low();
          const auto& sub = best(child);
          double w = side == 0 ? pos[v] : neg[v];
          for (const Path& s2 : sub) {
            Path np{s2.p * w, {}};
            np.lits.reserve(s2.lits.size() + 1);
            np.lits.emplace_back(v, side == 0);
            np.lits.insert(np.lits.end(), s2.lits.begin(), s2.lits.end());
            r.push_back(std::move(np));
          }
        }
        std::sort(r.begin(), r.end(), [](const Path& a, const Path& b2) { return a.p > b2.p; });
        if (r.size() > k) r.resize(k);
      }
      return memo.emplace(b.id(), std::move(r)).first->second;
    };
    for (const Path& path : best(f)) {
      Explanation e;
      e.query = g.atoms[qa];
      e.p = path.p;
      for (auto [v, on] : path.lits) {
        const auto& ch = g.choices[v];
        std::string a = ch.atom.empty() ? "c" + std::to_string(v) : ch.atom;
        e.literals.push_back(on ? a : "\\+" + a);
      }
      out.push_back(std::move(e));
    }
  }
  return out;
}

MpeResult ProbLog::mpe() {
  ground();
  Impl& m = *impl_;
  const GroundProgram& g = m.gp;
  Impl::Compiled c = m.compile(true);
  LiteralWeights<MaxProductSemiring> w(c.program.encoding.pos, c.program.encoding.neg);
  WmcCircuit circuit(c.program.evidence & c.program.encoding.constraint);
  auto best = circuit.mpe(w, 0);
  if (!best.satisfiable) throw ProbLogError(m.name + ": error: the evidence is inconsistent (no world satisfies it)");
  MpeResult r;
  r.p = best.value;
  for (size_t i = 0; i < g.choices.size(); ++i) {
    const auto& ch = g.choices[i];
    if (ch.atom.empty()) continue;
    bool on = best.assignment[c.program.encoding.choice_var[i]];
    r.facts.push_back({ch.atom, on});
  }
  return r;
}

}  // namespace strata::prob

namespace strata::prob {

ApproxReport ProbLog::sample(const SampleOptions& opts) { return prob::sample(ground(), opts, impl_->name); }

ApproxReport ProbLog::bounds(const BoundsOptions& opts) { return prob::bounds(ground(), opts, impl_->name); }

std::string ProbLog::circuit_dot() {
  evaluate();  // compiles once
  const Impl::Compiled& c = *impl_->compiled;
  const GroundProgram& g = impl_->gp;
  std::vector<std::string> var_name(c.program.encoding.pos.size());
  for (size_t i = 0; i < g.choices.size(); ++i) {
    const auto& ch = g.choices[i];
    bool ad = ch.head > 0 || (i + 1 < g.choices.size() && g.choices[i + 1].group == ch.group);
    std::string label = ch.atom.empty() ? ch.group : ch.atom;
    // sequential encoding: head h of an annotated disjunction holds when its variable does and
    // no earlier head's does
    var_name[c.program.encoding.choice_var[i]] = ad ? label + " [AD head " + std::to_string(ch.head + 1) + "]" : label;
  }
  std::vector<Bdd> roots;
  for (uint32_t q : g.queries) roots.push_back(c.program.atom[q] & c.program.evidence);
  for (uint32_t q : g.negated_queries) roots.push_back(~c.program.atom[q] & c.program.evidence);
  return c.mgr->to_dot(roots, [&](Var v) { return v < var_name.size() ? var_name[v] : "x" + std::to_string(v); });
}

}  // namespace strata::prob

namespace strata::prob {

std::vector<AtomGradient> ProbLog::gradient(size_t index) {
  evaluate();  // compiles once
  Impl& m = *impl_;
  const GroundProgram& g = m.gp;
  if (index + 1 >= m.circuits.size())
    throw ProbLogError("gradient: there is no query number " + std::to_string(index));
  // Derivatives need every choice's variable: when evaluate()'s compilation replaced some by
  // constants, compile again without that simplification.
  const Impl::Compiled* cp = m.compiled.get();
  Impl::Compiled full;
  const std::vector<std::pair<std::string, WmcCircuit>>* circuits = &m.circuits;
  std::vector<std::pair<std::string, WmcCircuit>> full_circuits;
  if (std::find(cp->program.encoding.eliminated.begin(), cp->program.encoding.eliminated.end(), true) != cp->program.encoding.eliminated.end()) {
    full = m.compile(false, false);
    full_circuits = m.build_circuits(full);
    cp = &full;
    circuits = &full_circuits;
  }
  const Impl::Compiled& c = *cp;
  std::vector<double> pos, neg;
  m.sequential_weights(pos, neg);
  // The circuits' variables are the choices' (sequential encoding, one variable per choice).
  std::vector<double> vpos(c.program.encoding.pos.size(), 0), vneg(c.program.encoding.pos.size(), 1);
  for (size_t i = 0; i < g.choices.size(); ++i) {
    vpos[c.program.encoding.choice_var[i]] = pos[i];
    vneg[c.program.encoding.choice_var[i]] = neg[i];
  }
  LiteralWeights<ProbabilitySemiring> w(vpos, vneg);
  WmcGradient gq = (*circuits)[index + 1].second.gradient(w);
  WmcGradient ge = (*circuits)[0].second.gradient(w);
  // dP/dq_j per choice (the circuit's derivative in its variable), then dP/dp_i through the
  // sequential encoding (weigh.hpp: sequential_chain_rule).
  auto d_p = [&](const WmcGradient& gr) {
    std::vector<double> d_q(g.choices.size(), 0.0);
    for (size_t j = 0; j < g.choices.size(); ++j) {
      const Var v = c.program.encoding.choice_var[j];
      d_q[j] = v < gr.d_pos.size() ? gr.d_pos[v] - gr.d_neg[v] : 0.0;
    }
    return sequential_chain_rule(g.choices, choice_probabilities(g.choices), d_q);
  };
  std::vector<AtomGradient> out;
  const bool cond = !g.evidence.empty();
  const double pe = ge.value;
  const std::vector<double> dq_all = d_p(gq);
  const std::vector<double> de_all = cond ? d_p(ge) : std::vector<double>();
  for (size_t i = 0; i < g.choices.size(); ++i) {
    const auto& ch = g.choices[i];
    double dq = dq_all[i];
    double d = dq;
    if (cond) {
      double de = de_all[i];
      d = pe > 0 ? (dq * pe - gq.value * de) / (pe * pe) : 0.0;
    }
    out.push_back({ch.atom.empty() ? ch.group : ch.atom, ch.p, d});
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const AtomGradient& a, const AtomGradient& b) { return std::fabs(a.d) > std::fabs(b.d); });
  return out;
}

}  // namespace strata::prob
