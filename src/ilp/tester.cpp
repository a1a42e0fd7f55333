#include "tester.hpp"

#include <algorithm>
#include <numeric>

#include "prolog_reader.hpp"
#include "strata/logic/parser.hpp"
#include "strata/logic/writer.hpp"

namespace strata::ilp::detail {

using logic::Ast;

namespace {

size_t term_size(const Ast& t) {
  size_t n = 1;
  for (const Ast& a : t.args) n += term_size(a);
  if (t.tail) n += term_size(*t.tail);
  return n;
}

std::string var_name(int i) {
  std::string s(1, char('A' + i % 26));
  if (i >= 26) s += std::to_string(i / 26);
  return s;
}

// True when `ball` is error(existence_error(procedure, Name/Arity), _) for this predicate.
bool existence_error_for(const Ast& ball, const std::string& name, int arity) {
  if (!ball.is_compound("error", 2)) return false;
  const Ast& e = ball.args[0];
  if (!e.is_compound("existence_error", 2) || !e.args[0].is_atom("procedure")) return false;
  const Ast& pi = e.args[1];
  return pi.is_compound("/", 2) && pi.args[0].kind == Ast::Kind::Atom && pi.args[0].name == name &&
         pi.args[1].kind == Ast::Kind::Int && pi.args[1].ival == arity;
}

}  // namespace

Tester::Tester(const Task& task, const Lang& lang, const LearnOptions& opts, LearnStats& stats)
    : lang_(lang), stats_(stats) {
  logic::EngineOptions eo;
  eo.unknown_fails = true;  // Popper's tasks call predicates that may have no clauses
  engine_ = std::make_unique<logic::Engine>(eo);
  load_background(task);
  check_body_preds(task.background_name);
  logic::Limits& lim = engine_->options().limits;
  lim.max_steps = opts.max_steps;
  lim.max_depth = opts.max_depth;
  full_steps_ = opts.max_steps;
  quick_steps_ = std::min<uint64_t>(full_steps_, std::max<uint64_t>(1000, full_steps_ / 10));
  for (const Example& e : task.examples) (e.positive ? pos_ : neg_).push_back({e.atom, {}, e.weight});
  // Small examples first: cheaper to test, and the first to refute a wrong hypothesis.
  auto by_size = [](const Ex& a, const Ex& b) { return term_size(a.goal) < term_size(b.goal); };
  std::stable_sort(pos_.begin(), pos_.end(), by_size);
  std::stable_sort(neg_.begin(), neg_.end(), by_size);
  // Each example becomes a clause of the background, '$strata_pos'(I) :- Goal, compiled once:
  // a test then calls it instead of building the example's terms (long lists) again.
  for (int sign = 0; sign < 2; ++sign) {
    std::vector<Ex>& xs = sign ? neg_ : pos_;
    const char* name = sign ? "$strata_neg" : "$strata_pos";
    for (size_t i = 0; i < xs.size(); ++i) {
      xs[i].call = Ast::compound(name, {Ast::integer(int64_t(i))});
      engine_->add_clause(Ast::compound(":-", {xs[i].call, xs[i].goal}));
    }
  }
}

void Tester::load_background(const Task& task) {
  logic::Engine& e = *engine_;
  read_clauses(task.background, task.background_name, e.ops(), e.options().parse,
               [&](logic::ReadClause& rc, const logic::Parser& parser) {
    const Ast& t = rc.term;
    try {
      if (t.is_compound(":-", 1) || t.is_compound("?-", 1) || t.is_compound("-->", 2)) {
        // Directives and grammar rules: the engine's own consult runs or translates them.
        logic::WriteOptions wo;
        wo.numbervars = false;
        e.consult_string(logic::format_term(t, e.ops(), wo) + " .", task.background_name);
      } else {
        e.add_clause(t);
      }
    } catch (const logic::ParseError& err) {
      // As SWI-Prolog: report the clause (e.g. one redefining a built-in predicate) and go on.
      warnings_.push_back(logic::format_diagnostic(rc.loc, "warning", "clause ignored: " + err.message(),
                                                   parser.line_text(rc.loc.line)));
    } catch (const logic::HaltRequest&) {
      throw TaskError(task.background_name + ": the background knowledge calls halt/0,1 while loading");
    }
  }, &warnings_);
  for (const Ast& c : task.background_clauses) {
    try {
      e.add_clause(c);
    } catch (const logic::ParseError& err) {
      throw TaskError(std::string("background clause: ") + err.what());
    }
  }
  for (const std::string& w : e.warnings()) warnings_.push_back(w);
}

void Tester::check_body_preds(const std::string& bk_name) {
  logic::Engine& e = *engine_;
  e.options().unknown_fails = false;
  e.options().limits.max_steps = 10000;
  for (const LPred& p : lang_.preds) {
    if (p.is_head) continue;
    std::vector<Ast> args;
    for (int i = 0; i < p.arity; ++i) args.push_back(Ast::var("_Arg" + std::to_string(i)));
    Ast goal = p.arity ? Ast::compound(p.name, std::move(args)) : Ast::atom(p.name);
    try {
      auto q = e.query(goal);
      q.next();
    } catch (const logic::PrologError& err) {
      if (existence_error_for(err.ball(), p.name, p.arity))
        throw TaskError(bk_name + ": body predicate " + p.name + "/" + std::to_string(p.arity) +
                        " of the bias is not defined by the background knowledge");
    } catch (const logic::LimitExceeded&) {
    } catch (const logic::HaltRequest&) {
      throw TaskError("body predicate " + p.name + "/" + std::to_string(p.arity) + " calls halt/0,1");
    }
  }
  e.options().unknown_fails = true;
}

void Tester::load(const std::vector<const Clause*>& prog) {
  if (loaded_) unload();
  mark_ = engine_->push_layer();
  loaded_ = true;
  quick_ = false;
  for (const Clause* c : prog) {
    engine_->add_clause(clause_ast(*c, true));
    quick_ |= lang_.is_recursive(*c);
  }
  quick_ = quick_ && quick_steps_ < full_steps_;
  engine_->options().limits.max_steps = quick_ ? quick_steps_ : full_steps_;
}

Outcome Tester::run_full(bool pos, uint32_t i) {
  if (!quick_) return run(pos, i);
  engine_->options().limits.max_steps = full_steps_;
  quick_ = false;
  Outcome o = run(pos, i);
  quick_ = true;
  engine_->options().limits.max_steps = quick_steps_;
  return o;
}

void Tester::unload() {
  if (!loaded_) return;
  engine_->pop_layer(mark_);
  loaded_ = false;
  quick_ = false;
  engine_->options().limits.max_steps = full_steps_;
}

Outcome Tester::run(bool pos, uint32_t i) {
  ++stats_.example_tests;
  const Ex& x = pos ? pos_[i] : neg_[i];
  try {
    auto q = engine_->query(x.call);
    return q.next() ? Outcome::yes : Outcome::no;
  } catch (const logic::LimitExceeded&) {
    if (!quick_) ++stats_.limit_hits;
    return Outcome::unknown;
  } catch (const logic::PrologError&) {
    ++stats_.errors;
    return Outcome::unknown;
  } catch (const logic::HaltRequest&) {
    throw TaskError("the background knowledge called halt/0,1 while testing a hypothesis");
  }
}

Ast Tester::clause_ast(const Clause& c, bool ground_head) const { return detail::clause_ast(lang_, c, ground_head); }

Ast clause_ast(const Lang& lang_, const Clause& c, bool ground_head) {
  std::vector<int> order = lang_.exec_order(c, ground_head);
  std::vector<int> name(c.nvars, -1);
  int next = 0;
  auto var = [&](int x) {
    if (name[x] < 0) name[x] = next++;
    return Ast::var(var_name(name[x]));
  };
  auto atom = [](const std::string& p, std::vector<Ast> args) {
    return args.empty() ? Ast::atom(p) : Ast::compound(p, std::move(args));
  };
  std::vector<Ast> hargs;
  for (int i = 0; i < lang_.head_arity; ++i) hargs.push_back(var(i));
  Ast head = atom(lang_.head.name, std::move(hargs));
  std::vector<Ast> lits;
  for (int k : order) {
    const Lit& l = c.body[k];
    std::vector<Ast> args;
    for (int i = 0; i < l.arity; ++i) args.push_back(var(l.v[i]));
    lits.push_back(atom(lang_.preds[l.pred].name, std::move(args)));
  }
  if (lits.empty()) return head;
  // Arguments are moved in (an initializer list would copy the whole body at every level).
  auto pair = [](const char* op, Ast a, Ast b) {
    std::vector<Ast> args;
    args.reserve(2);
    args.push_back(std::move(a));
    args.push_back(std::move(b));
    return Ast::compound(op, std::move(args));
  };
  Ast body = std::move(lits.back());
  for (size_t i = lits.size() - 1; i-- > 0;) body = pair(",", std::move(lits[i]), std::move(body));
  return pair(":-", std::move(head), std::move(body));
}

std::string Tester::clause_text(const Clause& c) const {
  return logic::format_term(clause_ast(c, false), engine_->ops()) + ".";
}

}  // namespace strata::ilp::detail
