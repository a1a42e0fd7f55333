// Popper's bias files, interpreted: facts and rules over facts are evaluated bottom-up; the
// constraints Popper tasks use are recognised by their shape; everything else is reported.
#include "strata/ilp/bias.hpp"

#include <algorithm>
#include <map>
#include <memory>
#include <set>

#include "asp_reader.hpp"

namespace strata::ilp {

using detail::AspLiteral;
using detail::AspProgram;
using detail::AspStatement;
using detail::AspTerm;

namespace {

using Bindings = std::map<std::string, AspTerm>;

std::string key_of(const AspTerm& atom) { return atom.name + "/" + std::to_string(atom.args.size()); }

bool is_ground(const AspTerm& t) {
  if (t.kind == AspTerm::Kind::Var) return false;
  for (const AspTerm& a : t.args)
    if (!is_ground(a)) return false;
  return true;
}

// Structural equality of ground terms.
bool same(const AspTerm& a, const AspTerm& b) {
  if (a.kind != b.kind || a.name != b.name || a.args.size() != b.args.size()) return false;
  if (a.kind == AspTerm::Kind::Int && a.ival != b.ival) return false;
  for (size_t i = 0; i < a.args.size(); ++i)
    if (!same(a.args[i], b.args[i])) return false;
  return true;
}

// clingo's order on ground terms: integers < constants/functions < strings < tuples (roughly);
// used only for comparisons in bias rules.
int order(const AspTerm& a, const AspTerm& b) {
  auto rank = [](const AspTerm& t) {
    switch (t.kind) {
      case AspTerm::Kind::Int: return 0;
      case AspTerm::Kind::Func: return 1;
      case AspTerm::Kind::Str: return 2;
      default: return 3;
    }
  };
  if (rank(a) != rank(b)) return rank(a) < rank(b) ? -1 : 1;
  if (a.kind == AspTerm::Kind::Int) return a.ival < b.ival ? -1 : a.ival > b.ival ? 1 : 0;
  if (a.name != b.name) return a.name < b.name ? -1 : 1;
  if (a.args.size() != b.args.size()) return a.args.size() < b.args.size() ? -1 : 1;
  for (size_t i = 0; i < a.args.size(); ++i)
    if (int c = order(a.args[i], b.args[i])) return c;
  return 0;
}

AspTerm substitute(const AspTerm& t, const Bindings& b) {
  if (t.kind == AspTerm::Kind::Var) {
    auto it = b.find(t.name);
    return it == b.end() ? t : it->second;
  }
  AspTerm r = t;
  for (AspTerm& a : r.args) a = substitute(a, b);
  return r;
}

// Evaluates integer arithmetic in a ground term; other terms are returned unchanged.
bool evaluate(const AspTerm& t, AspTerm& out) {
  if (t.kind == AspTerm::Kind::BinOp && t.name != "..") {
    AspTerm l, r;
    if (!evaluate(t.args[0], l) || !evaluate(t.args[1], r)) return false;
    if (l.kind != AspTerm::Kind::Int || r.kind != AspTerm::Kind::Int) return false;
    out = l;
    if (t.name == "+") out.ival = l.ival + r.ival;
    else if (t.name == "-") out.ival = l.ival - r.ival;
    else if (t.name == "*") out.ival = l.ival * r.ival;
    else if (t.name == "/" && r.ival != 0) out.ival = l.ival / r.ival;
    else if (t.name == "\\" && r.ival != 0) out.ival = l.ival % r.ival;
    else return false;
    return true;
  }
  if (t.kind == AspTerm::Kind::Neg) {
    AspTerm x;
    if (!evaluate(t.args[0], x) || x.kind != AspTerm::Kind::Int) return false;
    out = x;
    out.ival = -x.ival;
    return true;
  }
  out = t;
  return true;
}

bool unify(const AspTerm& pat, const AspTerm& g, Bindings& b) {
  if (pat.kind == AspTerm::Kind::Var) {
    if (pat.name == "_") return true;
    auto it = b.find(pat.name);
    if (it != b.end()) return unify(it->second, g, b);
    if (!is_ground(g)) return false;
    b.emplace(pat.name, g);
    return true;
  }
  if (g.kind == AspTerm::Kind::Var) return unify(g, pat, b);
  if (pat.kind != g.kind || pat.name != g.name || pat.args.size() != g.args.size()) return false;
  if (pat.kind == AspTerm::Kind::Int && pat.ival != g.ival) return false;
  for (size_t i = 0; i < pat.args.size(); ++i)
    if (!unify(pat.args[i], g.args[i], b)) return false;
  return true;
}

bool compare_holds(const std::string& op, const AspTerm& l, const AspTerm& r) {
  int c = order(l, r);
  if (op == "=") return c == 0;
  if (op == "!=") return c != 0;
  if (op == "<") return c < 0;
  if (op == "<=") return c <= 0;
  if (op == ">") return c > 0;
  if (op == ">=") return c >= 0;
  return false;
}

Compare to_compare(const std::string& op) {
  if (op == "=") return Compare::eq;
  if (op == "!=") return Compare::ne;
  if (op == "<") return Compare::lt;
  if (op == "<=") return Compare::le;
  if (op == ">") return Compare::gt;
  return Compare::ge;
}

Compare flip(Compare c) {
  switch (c) {
    case Compare::lt: return Compare::gt;
    case Compare::le: return Compare::ge;
    case Compare::gt: return Compare::lt;
    case Compare::ge: return Compare::le;
    default: return c;
  }
}

// Predicates of Popper's generator encoding: bias constraints may mention them; rules over
// plain facts may not.
const std::set<std::string> kGeneratorPreds = {
    "clause", "body_literal", "head_literal", "var_type", "clause_var", "body_var", "head_var", "var_member",
    "var_pos", "vars", "var", "num_in_args", "recursive", "recursive_clause", "base_clause", "body_size", "size",
    "var_in_literal", "literal", "safe_var", "safe_bvar", "head_connected", "pi", "invented", "lower"};

// Facts with a meaning for Popper that strata implements.
const std::set<std::string> kSettings = {"head_pred/2",    "body_pred/2",   "type/2",
                                         "direction/2",    "max_vars/1",    "max_body/1",
                                         "max_clauses/1",  "enable_recursion/0", "non_datalog/0",
                                         "allow_singletons/0", "enable_pi/0"};

class Interpreter {
 public:
  Interpreter(const AspProgram& prog, const BiasReadOptions& opts) : prog_(prog), opts_(opts) {}

  Bias run() {
    collect();
    derive();
    Bias b = build();
    for (const AspStatement* st : constraints_) constraint(*st, b);
    check_bad_body(b);
    if (!bad_body_rules_.empty()) {
      auto rules = std::make_shared<std::vector<AspStatement>>();
      for (const AspStatement* st : bad_body_rules_) rules->push_back(*st);
      auto facts = std::make_shared<std::map<std::string, std::vector<AspTerm>>>(facts_);
      b.bad_literal = [rules, facts](const std::string& pred, const std::vector<int>& vars) {
        return bad_body(*rules, *facts, pred, vars);
      };
    }
    b.validate();
    return b;
  }

 private:
  const AspProgram& prog_;
  BiasReadOptions opts_;
  std::map<std::string, std::vector<AspTerm>> facts_;  // "name/arity" -> ground atoms, in order
  std::map<std::string, std::set<std::string>> seen_;  // dedupe of facts_ (by text)
  std::vector<const AspStatement*> rules_, constraints_, bad_body_rules_;
  std::set<std::string> referenced_;  // predicates mentioned in rule/constraint bodies
  std::map<std::string, const AspStatement*> first_fact_;

  std::string where(int line, int col = 0) const {
    std::string w = (prog_.file ? *prog_.file + ":" : std::string()) + std::to_string(line);
    return col > 0 ? w + ":" + std::to_string(col) : w;
  }

  [[noreturn]] void error(const AspStatement& st, const std::string& msg) const {
    throw BiasError(where(st.line, st.col) + ": error: " + msg + ": " + st.text);
  }

  // An unsupported construct: an error, or a note when ignoring.
  void unsupported(const AspStatement& st, const std::string& what, Bias* b = nullptr) {
    std::string construct = st.text.size() > 120 ? st.text.substr(0, 117) + "..." : st.text;
    if (!opts_.ignore_unsupported)
      throw BiasError(where(st.line, st.col) + ": error: unsupported " + what + ": " + construct, true, construct);
    std::string note = where(st.line, st.col) + ": warning: ignored unsupported " + what + ": " + construct;
    if (b) b->notes.push_back(note);
    else pending_notes_.push_back(note);
  }
  std::vector<std::string> pending_notes_;

  bool add_fact(const AspTerm& atom) {
    std::string k = key_of(atom);
    std::string text = detail::asp_to_string(atom);
    if (!seen_[k].insert(text).second) return false;
    facts_[k].push_back(atom);
    return true;
  }

  void note_refs(const std::vector<AspLiteral>& body) {
    for (const AspLiteral& l : body) {
      if (l.kind != AspLiteral::Kind::Compare) referenced_.insert(key_of(l.atom));
      for (const AspTerm* t : {&l.lhs, &l.rhs})
        if (t->kind == AspTerm::Kind::Aggregate)
          for (const AspLiteral& c : t->conds)
            if (c.kind != AspLiteral::Kind::Compare) referenced_.insert(key_of(c.atom));
    }
  }

  void collect() {
    for (const AspStatement& st : prog_.statements) {
      switch (st.kind) {
        case AspStatement::Kind::Fact:
          if (!is_ground(st.head)) error(st, "a fact must be ground");
          if (st.head.kind != AspTerm::Kind::Func) error(st, "a fact must be an atom");
          for (const AspTerm& a : st.head.args)
            if (a.kind == AspTerm::Kind::BinOp && a.name == "..") expand_range_fact(st);
          if (!has_range(st.head)) add_fact(st.head);
          first_fact_.emplace(key_of(st.head), &st);
          break;
        case AspStatement::Kind::Rule:
          note_refs(st.body);
          if (st.head.name == "bad_body" && (st.head.args.size() == 2 || st.head.args.size() == 3))
            bad_body_rules_.push_back(&st);
          else
            rules_.push_back(&st);
          break;
        case AspStatement::Kind::Constraint:
          note_refs(st.body);
          constraints_.push_back(&st);
          break;
        case AspStatement::Kind::Directive:
          if (st.directive != "show" && st.directive != "defined")
            unsupported(st, "clingo directive #" + st.directive);
          break;
        case AspStatement::Kind::Choice: unsupported(st, "choice rule"); break;
      }
    }
  }

  static bool has_range(const AspTerm& t) {
    for (const AspTerm& a : t.args)
      if (a.kind == AspTerm::Kind::BinOp && a.name == "..") return true;
    return false;
  }

  // `p(1..3).` stands for p(1). p(2). p(3). (one range argument).
  void expand_range_fact(const AspStatement& st) {
    for (size_t i = 0; i < st.head.args.size(); ++i) {
      const AspTerm& a = st.head.args[i];
      if (a.kind != AspTerm::Kind::BinOp || a.name != "..") continue;
      AspTerm lo, hi;
      if (!evaluate(a.args[0], lo) || !evaluate(a.args[1], hi) || lo.kind != AspTerm::Kind::Int ||
          hi.kind != AspTerm::Kind::Int)
        error(st, "a range needs integer bounds");
      if (hi.ival - lo.ival > 100000) error(st, "range too large");
      for (int64_t v = lo.ival; v <= hi.ival; ++v) {
        AspTerm f = st.head;
        f.args[i] = lo;
        f.args[i].ival = v;
        add_fact(f);
      }
      return;
    }
  }

  bool is_fact_pred(const std::string& key) const {
    if (facts_.count(key)) return true;
    for (const AspStatement* r : rules_)
      if (key_of(r->head) == key) return true;
    return false;
  }

  // All bindings extending `b` that satisfy `lits` over the fact base (positive and negated
  // atoms over facts, comparisons).
  void solve(const std::vector<const AspLiteral*>& lits, size_t i, Bindings& b,
             const std::function<void(Bindings&)>& yield) const {
    if (i == lits.size()) {
      yield(b);
      return;
    }
    const AspLiteral& l = *lits[i];
    if (l.kind == AspLiteral::Kind::Compare) {
      AspTerm lhs, rhs;
      AspTerm ls = substitute(l.lhs, b), rs = substitute(l.rhs, b);
      if (l.op == "=" && (!is_ground(ls) || !is_ground(rs))) {
        Bindings b2 = b;
        if (evaluate(is_ground(ls) ? ls : rs, is_ground(ls) ? lhs : rhs) &&
            unify(is_ground(ls) ? rs : ls, is_ground(ls) ? lhs : rhs, b2))
          solve(lits, i + 1, b2, yield);
        return;
      }
      if (!is_ground(ls) || !is_ground(rs)) return;
      if (evaluate(ls, lhs) && evaluate(rs, rhs) && compare_holds(l.op, lhs, rhs)) solve(lits, i + 1, b, yield);
      return;
    }
    auto it = facts_.find(key_of(l.atom));
    if (l.kind == AspLiteral::Kind::NotAtom) {
      AspTerm g = substitute(l.atom, b);
      bool found = false;
      if (it != facts_.end())
        for (const AspTerm& f : it->second) {
          Bindings b2 = b;
          if (unify(g, f, b2)) {
            found = true;
            break;
          }
        }
      if (!found) solve(lits, i + 1, b, yield);
      return;
    }
    if (it == facts_.end()) return;
    std::vector<AspTerm> snapshot = it->second;  // rules may add facts while we iterate
    for (const AspTerm& f : snapshot) {
      Bindings b2 = b;
      if (unify(l.atom, f, b2)) solve(lits, i + 1, b2, yield);
    }
  }

  void derive() {
    for (const AspStatement* r : rules_) {
      for (const AspLiteral& l : r->body) {
        if (l.kind == AspLiteral::Kind::Compare) {
          if (l.lhs.kind == AspTerm::Kind::Aggregate || l.rhs.kind == AspTerm::Kind::Aggregate)
            unsupported(*r, "rule with an aggregate");
          continue;
        }
        std::string k = key_of(l.atom);
        if (kGeneratorPreds.count(l.atom.name) || !is_fact_pred(k))
          unsupported(*r, "rule over Popper's generator (" + k + ")");
      }
    }
    // Naive bottom-up evaluation to a fixpoint (bias programs are tiny).
    for (bool changed = true; changed;) {
      changed = false;
      for (const AspStatement* r : rules_) {
        bool ok = true;
        for (const AspLiteral& l : r->body)
          if (l.kind != AspLiteral::Kind::Compare && (kGeneratorPreds.count(l.atom.name) || !is_fact_pred(key_of(l.atom))))
            ok = false;
        if (!ok) continue;
        std::vector<const AspLiteral*> lits;
        for (const AspLiteral& l : r->body) lits.push_back(&l);
        Bindings b;
        std::vector<AspTerm> out;
        solve(lits, 0, b, [&](Bindings& bb) {
          AspTerm h = substitute(r->head, bb);
          if (is_ground(h)) out.push_back(h);
        });
        for (const AspTerm& h : out) changed |= add_fact(h);
      }
    }
  }

  std::vector<std::string> tuple_names(const AspStatement& st, const AspTerm& t, const std::string& what) {
    std::vector<std::string> v;
    if (t.kind != AspTerm::Kind::Tuple) error(st, what + " must be a tuple such as (a,b) or (a,)");
    for (const AspTerm& a : t.args) {
      if (a.kind != AspTerm::Kind::Func || !a.args.empty()) error(st, what + " must list constants");
      v.push_back(a.name);
    }
    return v;
  }

  const AspStatement& origin(const std::string& key) const {
    auto it = first_fact_.find(key);
    if (it != first_fact_.end()) return *it->second;
    for (const AspStatement* r : rules_)
      if (key_of(r->head) == key) return *r;
    return prog_.statements.front();
  }

  int64_t int_setting(const std::string& key) {
    const auto& fs = facts_[key];
    const AspStatement& st = origin(key);
    const AspTerm& v = fs.back().args[0];
    if (v.kind != AspTerm::Kind::Int || v.ival < 0) error(st, key + " needs a non-negative integer");
    return v.ival;
  }

  Bias build() {
    Bias b;
    b.notes = pending_notes_;
    for (auto& [key, atoms] : facts_) {
      if (kSettings.count(key)) continue;
      std::string name = key.substr(0, key.find('/'));
      if (referenced_.count(key)) continue;
      unsupported(origin(key), "bias fact " + key + " (not a Popper setting strata knows, and not used by a rule)",
                  &b);
    }
    auto heads = facts_.find("head_pred/2");
    if (heads == facts_.end() || heads->second.empty()) throw BiasError(where(1) + ": error: the bias has no head_pred/2");
    if (heads->second.size() > 1) {
      // Popper learns one predicate at a time.
      unsupported(origin("head_pred/2"), "several head_pred/2 facts", &b);
    }
    auto pred_of = [&](const AspTerm& fact, const std::string& what) {
      const AspTerm& p = fact.args[0];
      const AspTerm& a = fact.args[1];
      if (p.kind != AspTerm::Kind::Func || !p.args.empty() || a.kind != AspTerm::Kind::Int || a.ival < 0 || a.ival > 16)
        error(origin(what), what + " needs a predicate name and an arity");
      PredSpec s;
      s.name = p.name;
      s.arity = int(a.ival);
      return s;
    };
    b.head = pred_of(heads->second.front(), "head_pred/2");
    std::set<std::pair<std::string, int>> seen;
    for (const AspTerm& f : facts_["body_pred/2"]) {
      PredSpec s = pred_of(f, "body_pred/2");
      if (s.name == b.head.name && s.arity == b.head.arity) continue;  // recursion is enable_recursion's job
      if (seen.insert({s.name, s.arity}).second) b.body.push_back(s);
    }
    auto find = [&](const std::string& name) -> std::vector<PredSpec*> {
      std::vector<PredSpec*> r;
      if (b.head.name == name) r.push_back(&b.head);
      for (PredSpec& s : b.body)
        if (s.name == name) r.push_back(&s);
      return r;
    };
    for (const AspTerm& f : facts_["type/2"]) {
      const AspStatement& st = origin("type/2");
      if (f.args[0].kind != AspTerm::Kind::Func) error(st, "type/2 needs a predicate name");
      std::vector<std::string> types = tuple_names(st, f.args[1], "the types of " + f.args[0].name);
      std::vector<PredSpec*> named = find(f.args[0].name);
      bool matched = false;
      for (PredSpec* s : named)
        if (int(types.size()) == s->arity) s->types = types, matched = true;
      if (!matched && named.size() == 1 && named[0] == &b.head)  // the head's arity mismatch, not a missing type/2
        error(st, "type/2 gives " + f.args[0].name + " " + std::to_string(types.size()) + " types, but head_pred/2 gives it arity " +
                      std::to_string(b.head.arity));
    }
    for (const AspTerm& f : facts_["direction/2"]) {
      const AspStatement& st = origin("direction/2");
      if (f.args[0].kind != AspTerm::Kind::Func) error(st, "direction/2 needs a predicate name");
      std::vector<std::string> names = tuple_names(st, f.args[1], "the directions of " + f.args[0].name);
      std::vector<Direction> dirs;
      for (const std::string& n : names) {
        if (n == "in") dirs.push_back(Direction::in);
        else if (n == "out") dirs.push_back(Direction::out);
        else error(st, "a direction is 'in' or 'out', not '" + n + "'");
      }
      std::vector<PredSpec*> named = find(f.args[0].name);
      bool matched = false;
      for (PredSpec* s : named)
        if (int(dirs.size()) == s->arity) s->directions = dirs, matched = true;
      if (!matched && named.size() == 1 && named[0] == &b.head)
        error(st, "direction/2 gives " + f.args[0].name + " " + std::to_string(dirs.size()) +
                      " directions, but head_pred/2 gives it arity " + std::to_string(b.head.arity));
    }
    if (facts_.count("max_vars/1")) b.max_vars = int(int_setting("max_vars/1"));
    if (facts_.count("max_body/1")) b.max_body = int(int_setting("max_body/1"));
    if (facts_.count("max_clauses/1")) b.max_clauses = int(int_setting("max_clauses/1"));
    b.recursion = facts_.count("enable_recursion/0") > 0;
    b.non_datalog = facts_.count("non_datalog/0") > 0;
    b.allow_singletons = facts_.count("allow_singletons/0") > 0;
    b.invention = facts_.count("enable_pi/0") > 0;
    return b;
  }

  // ---- constraints ----

  // Splits a constraint body into literals over facts (to ground) and the rest.
  void split(const AspStatement& st, std::vector<const AspLiteral*>& fact_lits, std::vector<const AspLiteral*>& rest) {
    for (const AspLiteral& l : st.body) {
      bool fact = l.kind != AspLiteral::Kind::Compare && !kGeneratorPreds.count(l.atom.name) &&
                  is_fact_pred(key_of(l.atom));
      (fact ? fact_lits : rest).push_back(&l);
    }
  }

  static bool is_const(const AspTerm& t) { return t.kind == AspTerm::Kind::Func && t.args.empty(); }

  void constraint(const AspStatement& st, Bias& b) {
    std::vector<const AspLiteral*> fact_lits, rest;
    split(st, fact_lits, rest);
    // Drop `clause(C)`: every clause is meant.
    std::string clause_var;
    std::vector<const AspLiteral*> gen;
    for (const AspLiteral* l : rest) {
      if (l->kind == AspLiteral::Kind::Atom && l->atom.is_func("clause", 1) && l->atom.args[0].kind == AspTerm::Kind::Var) {
        clause_var = l->atom.args[0].name;
        continue;
      }
      gen.push_back(l);
    }
    bool ok = true;
    Bias part;  // what this constraint adds, committed only when every grounding is understood
    Bindings b0;
    solve(fact_lits, 0, b0, [&](Bindings& bb) {
      if (ok) ok = instantiate(gen, clause_var, bb, part);
    });
    if (!ok) {
      unsupported(st, "ASP constraint", &b);
      return;
    }
    b.count_constraints.insert(b.count_constraints.end(), part.count_constraints.begin(), part.count_constraints.end());
    b.literal_bans.insert(b.literal_bans.end(), part.literal_bans.begin(), part.literal_bans.end());
    b.required_body_vars.insert(b.required_body_vars.end(), part.required_body_vars.begin(),
                                part.required_body_vars.end());
  }

  // One grounding of a constraint's fact literals: recognise the remaining shape.
  bool instantiate(const std::vector<const AspLiteral*>& gen, const std::string& cvar, const Bindings& bb, Bias& b) {
    if (gen.size() != 1) return false;
    const AspLiteral& l = *gen[0];
    // :- not body_var(_,K).
    if (l.kind == AspLiteral::Kind::NotAtom && l.atom.is_func("body_var", 2)) {
      const AspTerm& c = l.atom.args[0];
      AspTerm k = substitute(l.atom.args[1], bb);
      if (c.kind != AspTerm::Kind::Var || k.kind != AspTerm::Kind::Int) return false;
      b.required_body_vars.push_back(int(k.ival));
      return true;
    }
    // :- body_literal(I,P,A,Vars).
    if (l.kind == AspLiteral::Kind::Atom && l.atom.is_func("body_literal", 4)) {
      AspTerm a = substitute(l.atom, bb);
      LiteralBan ban;
      const AspTerm& ci = a.args[0];
      if (ci.kind == AspTerm::Kind::Int) ban.clause = int(ci.ival);
      else if (ci.kind != AspTerm::Kind::Var) return false;
      if (is_const(a.args[1])) ban.pred = a.args[1].name;
      else if (!a.args[1].is_anon() && a.args[1].kind != AspTerm::Kind::Var) return false;
      if (a.args[2].kind == AspTerm::Kind::Int) ban.arity = int(a.args[2].ival);
      else if (a.args[2].kind != AspTerm::Kind::Var) return false;
      if (a.args[3].kind != AspTerm::Kind::Var) return false;
      // Variables must be anonymous or used once (no join between arguments).
      std::set<std::string> names;
      for (const AspTerm& x : a.args)
        if (x.kind == AspTerm::Kind::Var && !x.is_anon() && !names.insert(x.name).second) return false;
      b.literal_bans.push_back(ban);
      return true;
    }
    // :- clause(C), #count{X : conds} OP K.
    if (l.kind == AspLiteral::Kind::Compare &&
        (l.lhs.kind == AspTerm::Kind::Aggregate) != (l.rhs.kind == AspTerm::Kind::Aggregate)) {
      bool agg_left = l.lhs.kind == AspTerm::Kind::Aggregate;
      const AspTerm& agg = agg_left ? l.lhs : l.rhs;
      AspTerm kt;
      if (!evaluate(substitute(agg_left ? l.rhs : l.lhs, bb), kt) || kt.kind != AspTerm::Kind::Int) return false;
      if (agg.name != "count" || agg.args.size() != 1 || agg.args[0].kind != AspTerm::Kind::Var) return false;
      const std::string& elem = agg.args[0].name;
      Compare op = to_compare(l.op);
      if (!agg_left) op = flip(op);
      CountConstraint cc;
      cc.op = op;
      cc.value = kt.ival;
      int shapes = 0;
      for (const AspLiteral& c : agg.conds) {
        if (c.kind != AspLiteral::Kind::Atom) return false;
        AspTerm a = substitute(c.atom, bb);
        if (a.args.empty() || a.args[0].kind != AspTerm::Kind::Var || (!cvar.empty() && a.args[0].name != cvar))
          return false;
        if (a.is_func("clause_var", 2) && a.args[1].kind == AspTerm::Kind::Var && a.args[1].name == elem) continue;
        if (a.is_func("var_type", 3) && a.args[1].kind == AspTerm::Kind::Var && a.args[1].name == elem &&
            is_const(a.args[2])) {
          cc.of = CountConstraint::Of::vars_of_type;
          cc.name = a.args[2].name;
          ++shapes;
          continue;
        }
        if (a.is_func("body_literal", 4) && is_const(a.args[1]) && a.args[3].kind == AspTerm::Kind::Var &&
            a.args[3].name == elem && a.args[2].kind == AspTerm::Kind::Var) {
          cc.of = CountConstraint::Of::literals_of_pred;
          cc.name = a.args[1].name;
          ++shapes;
          continue;
        }
        return false;
      }
      if (shapes != 1) return false;
      b.count_constraints.push_back(cc);
      return true;
    }
    return false;
  }

  // ---- bad_body/2,3 rules, evaluated per literal ----

  static bool bad_body(const std::vector<AspStatement>& rules, const std::map<std::string, std::vector<AspTerm>>& facts,
                       const std::string& pred, const std::vector<int>& vars) {
    AspTerm p;
    p.kind = AspTerm::Kind::Func;
    p.name = pred;
    AspTerm tup;
    tup.kind = AspTerm::Kind::Tuple;
    for (int v : vars) {
      AspTerm x;
      x.kind = AspTerm::Kind::Int;
      x.ival = v;
      tup.args.push_back(x);
    }
    AspTerm arity;
    arity.kind = AspTerm::Kind::Int;
    arity.ival = int64_t(vars.size());
    for (const AspStatement& r : rules) {
      Bindings b;
      const auto& h = r.head.args;
      if (!unify(h[0], p, b)) continue;
      if (h.size() == 3 && !unify(h[1], arity, b)) continue;
      if (!unify(h.back(), tup, b)) continue;
      if (holds(r.body, 0, b, facts)) return true;
    }
    return false;
  }

  static bool holds(const std::vector<AspLiteral>& body, size_t i, Bindings& b,
                    const std::map<std::string, std::vector<AspTerm>>& facts) {
    if (i == body.size()) return true;
    const AspLiteral& l = body[i];
    if (l.kind == AspLiteral::Kind::Compare) {
      AspTerm ls = substitute(l.lhs, b), rs = substitute(l.rhs, b);
      if (l.op == "=") {
        Bindings b2 = b;
        AspTerm lv, rv;
        if (is_ground(ls) && !evaluate(ls, lv)) return false;
        if (is_ground(rs) && !evaluate(rs, rv)) return false;
        if (!unify(is_ground(ls) ? lv : ls, is_ground(rs) ? rv : rs, b2)) return false;
        return holds(body, i + 1, b2, facts);
      }
      AspTerm lv, rv;
      if (!is_ground(ls) || !is_ground(rs) || !evaluate(ls, lv) || !evaluate(rs, rv)) return false;
      return compare_holds(l.op, lv, rv) && holds(body, i + 1, b, facts);
    }
    AspTerm a = substitute(l.atom, b);
    bool positive = l.kind == AspLiteral::Kind::Atom;
    if (a.is_func("vars", 2)) {
      bool ok = a.args[1].kind == AspTerm::Kind::Tuple;
      if (ok && positive) {
        Bindings b2 = b;
        AspTerm n;
        n.kind = AspTerm::Kind::Int;
        n.ival = int64_t(a.args[1].args.size());
        return unify(a.args[0], n, b2) && holds(body, i + 1, b2, facts);
      }
      return ok == positive && holds(body, i + 1, b, facts);
    }
    auto it = facts.find(key_of(a));
    bool any = false;
    if (it != facts.end()) {
      for (const AspTerm& f : it->second) {
        Bindings b2 = b;
        if (!unify(a, f, b2)) continue;
        any = true;
        if (positive && holds(body, i + 1, b2, facts)) return true;
      }
    }
    return !positive && !any && holds(body, i + 1, b, facts);
  }

  // Keeps the bad_body rules that use only what holds() evaluates; reports the others.
  void check_bad_body(Bias& b) {
    std::vector<const AspStatement*> kept;
    for (const AspStatement* r : bad_body_rules_) {
      std::string bad;
      for (const AspLiteral& l : r->body) {
        if (l.kind == AspLiteral::Kind::Compare) {
          if (l.lhs.kind == AspTerm::Kind::Aggregate || l.rhs.kind == AspTerm::Kind::Aggregate) bad = "an aggregate";
          continue;
        }
        if (!l.atom.is_func("vars", 2) && !facts_.count(key_of(l.atom))) bad = key_of(l.atom);
      }
      if (bad.empty()) kept.push_back(r);
      else unsupported(*r, "bad_body rule over " + bad, &b);
    }
    bad_body_rules_ = kept;
  }
};

}  // namespace

void Bias::validate() const {
  auto check = [&](const PredSpec& p, const char* role) {
    if (p.name.empty()) throw BiasError(std::string("error: a ") + role + " predicate has no name");
    if (p.arity < 0 || p.arity > 16)
      throw BiasError("error: " + p.name + ": arity " + std::to_string(p.arity) + " out of range (0..16)");
    if (!p.types.empty() && int(p.types.size()) != p.arity)
      throw BiasError("error: " + p.name + "/" + std::to_string(p.arity) + ": " + std::to_string(p.types.size()) +
                      " types given");
    if (!p.directions.empty() && int(p.directions.size()) != p.arity)
      throw BiasError("error: " + p.name + "/" + std::to_string(p.arity) + ": " + std::to_string(p.directions.size()) +
                      " directions given");
  };
  check(head, "head");
  for (const PredSpec& p : body) check(p, "body");
  if (body.empty()) throw BiasError("error: the bias has no body_pred/2");
  bool any_types = !head.types.empty();
  bool any_dirs = false;
  for (const PredSpec& p : body) {
    any_types |= !p.types.empty();
    any_dirs |= !p.directions.empty();
  }
  if (any_types) {
    // As Popper: types for one predicate means types for all.
    if (head.types.empty()) throw BiasError("error: " + head.name + ": the head predicate has no type/2");
    for (const PredSpec& p : body)
      if (p.types.empty()) throw BiasError("error: " + p.name + "/" + std::to_string(p.arity) + ": no type/2");
  }
  if (any_dirs)
    for (const PredSpec& p : body)
      if (p.directions.empty() && p.arity > 0)
        throw BiasError("error: " + p.name + "/" + std::to_string(p.arity) + ": no direction/2 (directions are given for "
                        "other predicates)");
  if (max_vars < head.arity || max_vars > 32)
    throw BiasError("error: max_vars " + std::to_string(max_vars) + " must be between the head's arity and 32");
  if (max_body < 1 || max_body > 64) throw BiasError("error: max_body " + std::to_string(max_body) + " out of range (1..64)");
  if (max_clauses < 1) throw BiasError("error: max_clauses must be at least 1");
}

Bias parse_bias(std::string_view text, const std::string& file, const BiasReadOptions& opts) {
  AspProgram prog = detail::read_asp(text, file);
  return Interpreter(prog, opts).run();
}

}  // namespace strata::ilp
