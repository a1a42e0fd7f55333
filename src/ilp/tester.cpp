#include "tester.hpp"

#include <algorithm>
#include <cstring>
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

std::string pred_key(const Ast& head) {
  if (head.kind == Ast::Kind::Atom) return head.name + "/0";
  if (head.kind == Ast::Kind::Compound) return head.name + "/" + std::to_string(head.args.size());
  return std::string();
}

void put_text(const std::string& s, std::string& out) {
  out += std::to_string(s.size());
  out += ':';
  out += s;
}

// A ground term's key: equal exactly for equal terms (lists as List nodes or '[|]'/2 cells alike).
void ground_key(const Ast& t, std::string& out) {
  switch (t.kind) {
    case Ast::Kind::Var:
      out += '?';
      return;
    case Ast::Kind::Atom:
      if (t.name == "[]") {
        out += ']';
      } else {
        out += 'a';
        put_text(t.name, out);
      }
      return;
    case Ast::Kind::Int:
      out += 'i';
      out += std::to_string(t.ival);
      out += ';';
      return;
    case Ast::Kind::Float: {
      uint64_t bits;
      std::memcpy(&bits, &t.fval, 8);
      out += 'f';
      out += std::to_string(bits);
      out += ';';
      return;
    }
    case Ast::Kind::String:
      out += 's';
      put_text(t.name, out);
      return;
    case Ast::Kind::List:
      for (const Ast& e : t.args) {
        out += 'l';
        ground_key(e, out);
      }
      if (t.tail) ground_key(*t.tail, out);
      else out += ']';
      return;
    case Ast::Kind::Compound:
      if (t.name == "[|]" && t.args.size() == 2) {
        out += 'l';
        ground_key(t.args[0], out);
        ground_key(t.args[1], out);
        return;
      }
      out += 'c';
      put_text(t.name, out);
      out += std::to_string(t.args.size());
      out += '(';
      for (const Ast& a : t.args) ground_key(a, out);
      return;
  }
}

// An argument of an answer tuple is bound when it has a key (ground keys are never empty).
bool x_bound(const std::vector<std::string>& keys, int a) { return !keys[size_t(a)].empty(); }

}  // namespace

namespace {

logic::EngineOptions tester_engine_options(const Task& task, const LearnOptions& opts) {
  logic::EngineOptions eo;
  eo.unknown_fails = true;  // Popper's tasks call predicates that may have no clauses
  // The search's timeout and memory limit hold inside every engine query too (loading the
  // background, a test that backtracks for ever, a builtin that allocates gigabytes).
  if (opts.timeout > 0 && opts.timeout < logic::kNoTimeLimit)
    eo.limits.deadline = std::chrono::steady_clock::now() + std::chrono::microseconds(int64_t(opts.timeout * 1e6));
  // While the background loads, its clauses take memory of their own (about 32 bytes a byte of
  // text at most); the search's memory limit counts from the end of loading (see below).
  const size_t max_memory = size_t(opts.max_memory_mb) << 20;
  if (opts.max_memory_mb > 0)
    eo.limits.max_resident_bytes = logic::resident_ceiling(max_memory + 32 * task.background.size());
  // Example tests are short and many: resident memory is sampled every 5 ms, not per query (the
  // search samples its own growth too).
  eo.limits.sample_resident_per_query = false;
  return eo;
}

// Counts clause `c` in `facts`: per predicate, the ground facts read, or -1 once it has a rule or
// a non-ground fact (cover() needs the predicates defined by ground facts alone).
void count_fact(std::unordered_map<std::string, int64_t>& facts, const Ast& c) {
  bool rule = c.is_compound(":-", 2);
  int64_t& n = facts[pred_key(rule ? c.args[0] : c)];
  if (rule || !c.is_ground() || n < 0) n = -1;
  else ++n;
}

// Loads `task.background` (the text) into `e`: directives run, a clause the engine refuses is a
// warning, as in SWI-Prolog; `facts` counts the ground facts read per predicate (-1: it has a
// rule or a non-ground fact), what Tester::cover needs to know.
void load_background_text(logic::Engine& e, const Task& task, std::unordered_map<std::string, int64_t>& facts,
                          std::vector<std::string>& warnings) {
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
        count_fact(facts, t);
      }
    } catch (const logic::ParseError& err) {
      // As SWI-Prolog: report the clause (e.g. one redefining a built-in predicate) and go on.
      warnings.push_back(logic::format_diagnostic(rc.loc, "warning", "clause ignored: " + err.message(),
                                                   parser.line_text(rc.loc.line)));
    } catch (const logic::HaltRequest&) {
      throw TaskError(task.background_name + ": the background knowledge calls halt/0,1 while loading");
    }
  }, &warnings);
  for (const std::string& w : e.warnings()) warnings.push_back(w);
}

}  // namespace

std::unique_ptr<SharedBackground> Tester::share_background(const Task& task, const LearnOptions& opts) {
  auto sb = std::make_unique<SharedBackground>();
  sb->engine = std::make_unique<logic::Engine>(tester_engine_options(task, opts));
  load_background_text(*sb->engine, task, sb->facts, sb->warnings);
  return sb;
}

Tester::~Tester() {
  if (shared_ && engine_) {
    if (loaded_ && compiled_) engine_->pop_layer(mark_);
    engine_->pop_layer(shared_mark_);
    shared_->in_use = false;
  }
}

Tester::Tester(const Task& task, const Lang& lang, const LearnOptions& opts, LearnStats& stats,
               SharedBackground* shared)
    : lang_(lang), stats_(stats) {
  logic::EngineOptions eo = tester_engine_options(task, opts);
  const size_t max_memory = size_t(opts.max_memory_mb) << 20;
  if (shared && !shared->in_use) {
    shared_ = shared;
    shared_->in_use = true;
    engine_ = shared->engine.get();
    engine_->options().limits = eo.limits;
    engine_->options().unknown_fails = eo.unknown_fails;
    shared_mark_ = engine_->push_layer();
    facts_ = shared->facts;
    warnings_ = shared->warnings;
    load_background_clauses(task);
  } else {
    own_ = std::make_unique<logic::Engine>(eo);
    engine_ = own_.get();
    load_background(task);
  }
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
  prepare_cover();
  if (opts.max_memory_mb > 0) engine_->options().limits.max_resident_bytes = logic::resident_ceiling(max_memory);
}

int64_t Tester::count_answers(const std::string& name, int arity, uint64_t max_steps) {
  std::vector<Ast> args;
  for (int i = 0; i < arity; ++i) args.push_back(Ast::var("_V" + std::to_string(i)));
  Ast goal = arity ? Ast::compound(name, std::move(args)) : Ast::atom(name);
  Ast q = Ast::compound("findall", {Ast::integer(1), goal, Ast::var("L")});
  logic::Limits& lim = engine_->options().limits;
  uint64_t saved = lim.max_steps;
  lim.max_steps = max_steps;
  int64_t n = -1;
  try {
    auto query = engine_->query(q, {"L"});
    std::vector<int64_t> ones;
    if (query.next() && query.int_list("L", ones)) n = int64_t(ones.size());
  } catch (const logic::LimitExceeded&) {
  } catch (const logic::PrologError&) {
  } catch (const logic::HaltRequest&) {
  }
  lim.max_steps = saved;
  return n;
}

void Tester::prepare_cover() {
  fact_pred_.assign(lang_.preds.size(), false);
  int arity = lang_.head_arity;
  if (arity == 0 || full_steps_ <= 16 || facts_.count(lang_.head.name + "/" + std::to_string(arity)))
    return;  // the background defines the head predicate: its clauses would join the answers
  // No answers of the head before a hypothesis is added (no library or built-in definition).
  if (count_answers(lang_.head.name, arity, 1000) != 0) return;
  bool any = false;
  for (size_t pi = 0; pi < lang_.preds.size(); ++pi) {
    const LPred& p = lang_.preds[pi];
    if (p.is_head) continue;
    auto it = facts_.find(p.name + "/" + std::to_string(p.arity));
    if (it == facts_.end() || it->second <= 0) continue;
    // Exactly the facts read (no clauses from elsewhere: a library, a directive).
    if (count_answers(p.name, p.arity, uint64_t(it->second) * 2 + 1000) != it->second) continue;
    fact_pred_[pi] = true;
    any = true;
  }
  if (!any) return;
  // Per head argument position, an index from the argument's key (ground_key) to the examples
  // with it (positives 0..P-1, negatives P + i).
  uint32_t P = uint32_t(pos_.size()), N = uint32_t(neg_.size());
  for (uint32_t code = 0; code < P + N; ++code) {
    const Ast& g = code < P ? pos_[code].goal : neg_[code - P].goal;
    if (g.kind != Ast::Kind::Compound || int(g.args.size()) != arity) return;
  }
  ex_keys_.assign(P + N, {});
  ex_index_.assign(size_t(arity), {});
  for (uint32_t code = 0; code < P + N; ++code) {
    const Ast& g = code < P ? pos_[code].goal : neg_[code - P].goal;
    std::vector<std::string>& ks = ex_keys_[code];
    ks.resize(size_t(arity));
    for (int a = 0; a < arity; ++a) {
      ground_key(g.args[size_t(a)], ks[size_t(a)]);
      ex_index_[size_t(a)][ks[size_t(a)]].push_back(code);
    }
  }
  cover_ready_ = true;
}

bool Tester::cover(uint64_t max_steps, IdSet& pos, IdSet& neg) {
  pos.clear();
  neg.clear();
  if (!can_cover()) return false;
  if (cur_ && cur_->cover_done && cur_->cover_steps == max_steps) {
    pos = cur_->cover_pos;
    neg = cur_->cover_neg;
    return cur_->cover_ok;
  }
  bool ok = cover_run(max_steps, pos, neg);
  if (cur_) {
    cur_->cover_done = true;
    cur_->cover_steps = max_steps;
    cur_->cover_ok = ok;
    cur_->cover_pos = pos;
    cur_->cover_neg = neg;
    cache_->bytes += (pos.size() + neg.size()) * sizeof(uint32_t);
  }
  return ok;
}

bool Tester::cover_run(uint64_t max_steps, IdSet& pos, IdSet& neg) {
  ++stats_.example_tests;
  int arity = lang_.head_arity;
  std::vector<Ast> vars;
  for (int i = 0; i < arity; ++i) {
    std::string name(1, 'V');
    name += std::to_string(i);
    vars.push_back(Ast::var(std::move(name)));
  }
  // findall('$t'(V..), head(V..), L0), sort(L0, L): the head's answers, each once.
  Ast tuple = Ast::compound("$t", vars);
  Ast head = Ast::compound(lang_.head.name, std::move(vars));
  std::vector<Ast> two;
  two.push_back(Ast::compound("findall", {std::move(tuple), std::move(head), Ast::var("L0")}));
  two.push_back(Ast::compound("sort", {Ast::var("L0"), Ast::var("L")}));
  Ast goal = Ast::compound(",", std::move(two));
  logic::Limits& lim = engine_->options().limits;
  // An example test takes a few steps more than its clause's proof (the example's clause, the
  // head), and this query more than the clause's answers: within this bound none of the example
  // tests would have been cut off.
  lim.max_steps = std::max<uint64_t>(1, std::min(max_steps, full_steps_ - 8));
  Ast list;
  bool ok = false;
  try {
    compile();
    auto q = engine_->query(goal, {"L"});
    if (q.next()) {
      list = q.binding("L");
      ok = true;
    }
  } catch (const logic::LimitExceeded&) {
  } catch (const logic::PrologError&) {
  } catch (const logic::HaltRequest&) {
    lim.max_steps = full_steps_;
    throw TaskError("the background knowledge called halt/0,1 while testing a hypothesis");
  }
  lim.max_steps = full_steps_;
  if (!ok) return false;
  if (list.is_nil()) return true;
  if (list.kind != Ast::Kind::List || list.tail) return false;
  uint32_t P = uint32_t(pos_.size()), N = uint32_t(neg_.size());
  hit_.assign(P + N, 0);
  std::vector<std::string> keys(static_cast<size_t>(arity));
  std::vector<const std::string*> vnames;
  for (const Ast& t : list.args) {
    if (t.kind != Ast::Kind::Compound || int(t.args.size()) != arity) return false;
    int best = -1;
    size_t best_n = SIZE_MAX;
    vnames.clear();
    for (int a = 0; a < arity; ++a) {
      const Ast& x = t.args[size_t(a)];
      keys[size_t(a)].clear();
      if (x.kind == Ast::Kind::Var) {
        // A head argument the body leaves unbound matches anything (each a variable of its own).
        for (const std::string* v : vnames)
          if (*v == x.name) return false;
        vnames.push_back(&x.name);
        continue;
      }
      if (!x.is_ground()) return false;
      ground_key(x, keys[size_t(a)]);
      auto it = ex_index_[size_t(a)].find(keys[size_t(a)]);
      size_t n = it == ex_index_[size_t(a)].end() ? 0 : it->second.size();
      if (n < best_n) {
        best_n = n;
        best = a;
      }
    }
    if (best < 0) {
      std::fill(hit_.begin(), hit_.end(), uint8_t(1));
      break;
    }
    if (best_n == 0) continue;
    for (uint32_t code : ex_index_[size_t(best)].at(keys[size_t(best)])) {
      if (hit_[code]) continue;
      bool m = true;
      for (int a = 0; a < arity && m; ++a)
        if (a != best && x_bound(keys, a)) m = ex_keys_[code][size_t(a)] == keys[size_t(a)];
      if (m) hit_[code] = 1;
    }
  }
  for (uint32_t code = 0; code < P + N; ++code)
    if (hit_[code]) (code < P ? pos : neg).push_back(code < P ? code : code - P);
  return true;
}

void Tester::load_background(const Task& task) {
  load_background_text(*engine_, task, facts_, warnings_);
  load_background_clauses(task);
}

void Tester::load_background_clauses(const Task& task) {
  logic::Engine& e = *engine_;
  for (const Ast& c : task.background_clauses) {
    count_fact(facts_, c);  // ground facts count as bk.pl's do (an invented predicate's extension is given so)
    try {
      e.add_clause(c);
    } catch (const logic::ParseError& err) {
      throw TaskError(std::string("background clause: ") + err.what(), err.location());
    }
  }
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
  loaded_ = true;
  compiled_ = false;
  quick_ = false;
  cover_ok_ = cover_ready_;
  pending_.assign(prog.begin(), prog.end());
  for (const Clause* c : prog) {
    quick_ |= lang_.is_recursive(*c);
    for (const Lit& l : c->body) cover_ok_ = cover_ok_ && fact_pred_[l.pred];
  }
  quick_ = quick_ && quick_steps_ < full_steps_;
  engine_->options().limits.max_steps = quick_ ? quick_steps_ : full_steps_;
  cur_ = nullptr;
  if (cache_) {
    bool exempt = false;
    for (const Clause* c : prog)
      for (const Lit& l : c->body) exempt |= int(l.pred) == exempt_;
    if (!exempt) {
      key_.clear();
      for (const Clause* c : prog) {
        key_ += lang_.canonical_key(*c);
        key_ += '|';
      }
      auto it = cache_->map.find(key_);
      if (it != cache_->map.end()) {
        cur_ = &it->second;
      } else if (cache_->bytes < cache_->max_bytes) {
        cache_->bytes += key_.size() + sizeof(TestCache::Entry) + 64;
        cur_ = &cache_->map[key_];
      }
    }
  }
}

void Tester::set_cache(TestCache* cache, const std::string& exempt) {
  cache_ = cache;
  exempt_ = -1;
  for (size_t i = 0; i < lang_.preds.size(); ++i)
    if (lang_.preds[i].name == exempt) exempt_ = int(i);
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

void Tester::clear_deadline() { engine_->options().limits.deadline = {}; }

// The loaded hypothesis's clauses go into the engine when a test first needs it: a hypothesis
// whose outcomes the cache (TestCache) holds is never compiled.
void Tester::compile() {
  if (compiled_) return;
  mark_ = engine_->push_layer();
  compiled_ = true;
  for (const Clause* c : pending_) engine_->add_clause(clause_ast(*c, true));
}

void Tester::unload() {
  if (!loaded_) return;
  if (compiled_) engine_->pop_layer(mark_);
  compiled_ = false;
  loaded_ = false;
  quick_ = false;
  cover_ok_ = false;
  engine_->options().limits.max_steps = full_steps_;
}

Outcome Tester::run(bool pos, uint32_t i) {
  std::vector<int8_t>* known = nullptr;
  if (cur_) {
    known = &cur_->run[quick_][pos];
    if (known->empty()) {
      known->assign(pos ? pos_.size() : neg_.size(), int8_t(-1));
      cache_->bytes += known->size();
    }
    if ((*known)[i] >= 0) return Outcome((*known)[i]);
  }
  ++stats_.example_tests;
  const Ex& x = pos ? pos_[i] : neg_[i];
  try {
    compile();
    auto q = engine_->query(x.call);
    Outcome o = q.next() ? Outcome::yes : Outcome::no;
    if (known) (*known)[i] = int8_t(o);
    return o;
  } catch (const logic::LimitExceeded&) {
    if (!quick_) ++stats_.limit_hits;
    return Outcome::unknown;
  } catch (const logic::PrologError& err) {
    if (stats_.errors++ == 0) stats_.first_error = std::string(err.what()) + " (testing " + logic::format_term(x.goal, logic::OpTable()) + ")";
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
