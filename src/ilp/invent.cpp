// Predicate invention (Popper's enable_pi): the program may define one invented predicate, inv1,
// by clauses over the body predicates, and call it from the target's clauses.
//
// The search is layered, not one generator over both: an invention D (a set of clauses defining
// inv1 with one signature: arity, types, directions) is fixed, and the ordinary search then finds
// the smallest program for the target whose bias also offers inv1, bounded so that only programs
// smaller than the best one with D's clauses counted are returned. Every invention small enough
// to take part in a program smaller than the best one (a call of inv1 is at least one literal) is
// searched with: the program is then the smallest of the space, invented clauses included, as
// Popper's is.
//
// What makes it cheap:
//   - the search needs only what inv1 entails, its extension: clauses and inventions are compared
//     by extension and only the smallest invention of each extension is searched with, and none
//     whose extension is empty or that of a body predicate (calling that one instead is smaller).
//     With types and directions the extension is taken over the values the search can call inv1
//     with (the examples' arguments closed under the body predicates' outputs: the lists an
//     example reaches, not every list), else over inv1's free answers;
//   - an invention with a known extension is given to the search as ground facts, which keeps the
//     tester's one-query coverage (Tester::cover) for it;
//   - inventions of more clauses go first: they leave the target fewer clauses, so their searches
//     are cheap, and a program they find bounds the searches of the one-clause inventions, which
//     leave the target the most (their cost about doubles with each unit of the bound);
//   - without a program of the plain space to beat, a first round bounds the total size at 8 (a
//     small program is found by small searches), a second one at the largest size the bias allows.
// A clause whose extension the engine cannot list (non-ground answers, a limit, an error) keeps
// its clauses as rules and is compared by its syntax alone.
//
// Limits: LearnOptions::max_inventions bounds the inventions searched with; the timeout and the
// other limits hold over the whole, and any limit hit is reported as the plain search reports it.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <set>
#include <unordered_map>

#include "lang.hpp"
#include "search.hpp"
#include "strata/logic/engine.hpp"
#include "strata/logic/writer.hpp"
#include "tester.hpp"

namespace strata::ilp::detail {

namespace {

using Clock = std::chrono::steady_clock;
using logic::Ast;

constexpr const char* kInvented = "inv1";

/// One signature of the invented predicate and the clauses that may define it.
struct Signature {
  PredSpec spec;                  ///< inv1 as a body predicate of the target's bias
  struct Def {
    Clause c;
    Ast ast;
    std::string text;
    bool known = false;           ///< its extension was listed
    std::vector<uint32_t> ext;    ///< tuple ids, sorted
  };
  std::vector<Def> defs;          ///< by size, each extension once (the first, smallest)
  std::unordered_map<std::string, uint32_t> tuple_ids;
  std::vector<Ast> tuples;        ///< tuple id -> inv1(...) ground fact
  std::set<std::vector<uint32_t>> body_exts;  ///< extensions of the body predicates of this signature
};

/// An invention: clauses of one signature.
struct Invention {
  int sig = 0;
  std::vector<int> defs;   ///< indices into Signature::defs
  int size = 0;
  bool known = false;
  std::vector<uint32_t> ext;
};

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

/// The default operators (for writing terms; read only, so shared by every thread).
const logic::OpTable& default_ops() {
  static const logic::OpTable ops;
  return ops;
}

std::string fact_key(const Ast& a) { return logic::format_term(a, default_ops()); }

/// The answers of `body` for `vars` as inv1 tuples (ids into sig), or false when they are not a
/// finite set of ground tuples within the step bound (or more than kMaxTuples).
constexpr size_t kMaxTuples = 1u << 20;
bool list_extension(logic::Engine& e, const Ast& body, const std::vector<Ast>& vars, Signature& sig,
                    std::vector<uint32_t>& out, uint64_t steps, const std::vector<Ast>* inputs = nullptr) {
  std::vector<std::string> names;
  for (const Ast& v : vars) names.push_back(v.name);
  logic::Limits& lim = e.options().limits;
  uint64_t saved = lim.max_steps;
  // With `inputs`, the answers with the first argument bound to each of them in turn, in one
  // query (member/2 over them) of the steps of one per input.
  lim.max_steps = inputs ? steps * std::max<uint64_t>(1, inputs->size()) : steps;
  bool ok = true;
  out.clear();
  try {
    Ast goal = body;
    if (inputs) {
      goal = Ast::compound(",", {Ast::compound("member", {vars[0], Ast::list(*inputs)}), body});
    }
    auto query = e.query(goal, names);
    while (ok && query.next()) {
      std::vector<Ast> args;
      for (const std::string& n : names) {
        args.push_back(query.binding(n));
        if (!args.back().is_ground()) ok = false;
      }
      if (!ok || out.size() >= kMaxTuples) {
        ok = false;
        break;
      }
      Ast el = args.empty() ? Ast::atom(kInvented) : Ast::compound(kInvented, std::move(args));
      std::string k = fact_key(el);
      auto [it, fresh] = sig.tuple_ids.try_emplace(k, uint32_t(sig.tuples.size()));
      if (fresh) sig.tuples.push_back(std::move(el));
      out.push_back(it->second);
    }
  } catch (const logic::LimitExceeded&) {
    ok = false;
  } catch (const logic::PrologError&) {
    ok = false;
  } catch (const logic::HaltRequest&) {
    ok = false;
  }
  lim.max_steps = saved;
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return ok;
}

std::vector<uint32_t> unite(const std::vector<uint32_t>& a, const std::vector<uint32_t>& b) {
  std::vector<uint32_t> r;
  r.reserve(a.size() + b.size());
  std::set_union(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(r));
  return r;
}

/// True when a body literal of one of `clauses` (terms `Head :- Body`) calls inv1.
bool uses_invented(const std::vector<Ast>& clauses) {
  auto calls = [](auto&& self, const Ast& g) -> bool {
    if (g.is_compound(",", 2)) return self(self, g.args[0]) || self(self, g.args[1]);
    return (g.kind == Ast::Kind::Atom || g.kind == Ast::Kind::Compound) && g.name == kInvented;
  };
  for (const Ast& c : clauses)
    if (c.is_compound(":-", 2) && calls(calls, c.args[1])) return true;
  return false;
}

void add_stats(LearnStats& a, const LearnStats& b) {
  a.generated += b.generated;
  a.tested += b.tested;
  a.example_tests += b.example_tests;
  a.limit_hits += b.limit_hits;
  if (a.errors == 0 && b.errors > 0) a.first_error = b.first_error;
  a.errors += b.errors;
  a.pruned_spec += b.pruned_spec;
  a.pruned_subsumed += b.pruned_subsumed;
  a.constraints += b.constraints;
  a.candidates += b.candidates;
  a.combine_calls += b.combine_calls;
  a.combine_nodes += b.combine_nodes;
  a.combine_budget_hits += b.combine_budget_hits;
  a.max_clause_size = std::max(a.max_clause_size, b.max_clause_size);
  a.t_load += b.t_load;
  a.t_generate += b.t_generate;
  a.t_test += b.t_test;
  a.t_combine += b.t_combine;
  a.t_recursion += b.t_recursion;
}

class Inventor {
 public:
  Inventor(const Task& task, const LearnOptions& opts) : task_(task), opts_(opts), t0_(Clock::now()) {}

  LearnResult run() {
    check_names();
    const Bias& b = task_.bias;
    // The plain space first, its programs bounded by max_clauses as a whole (as Popper bounds
    // them when invention is on).
    Task plain = task_;
    plain.bias.invention = false;
    SearchBounds pb;
    pb.max_clauses = b.max_clauses;
    best_ = run_search(plain, remaining(), pb);
    add_stats(stats_, best_.stats);
    complete_ = best_.complete_search;
    limit_ = best_.limit;
    bool have = best_.found;
    double best_score = have || opts_.noisy ? best_.score : 1e300;  // noisy: the empty program's
    if (b.max_clauses < 2 || !complete_) return finish();
    compute_domains();
    // A program with inv1 has at least one clause calling it (size >= 2) besides inv1's clauses:
    // only inventions that leave it that are worth enumerating.
    int max_total = b.max_clauses * (1 + b.max_body);
    max_inv_size_ = best_score < 1e299 ? int(std::ceil(best_score)) - 3 : max_total - 2;
    if (max_inv_size_ < 2) return finish();
    build_signatures();
    if (stopped()) return finish();
    enumerate_inventions(b.max_clauses - 1);
    release_engine();
    if (stopped()) return finish();
    double cap = best_score < 1e299 ? best_score : std::min<double>(max_total, 8);
    for (;;) {
      for (size_t i = 0; i < inventions_.size(); ++i) {
        const Invention& inv = inventions_[i];
        double bound = std::min(best_score, cap + 1) - inv.size;  // the target's programs score < bound
        if (bound <= 2) continue;  // too large to take part in a smaller program
        if (opts_.max_inventions > 0 && searched_ >= opts_.max_inventions) {
          complete_ = false;
          limit_ = "max-inventions";
          return finish();
        }
        ++searched_;
        LearnResult r = search_with(inv, bound);
        add_stats(stats_, r.stats);
        if (!r.complete_search) {
          complete_ = false;
          limit_ = r.limit;
        }
        if (r.found && uses_invented(r.clauses) && r.score + inv.size < best_score) {
          best_score = r.score + inv.size;
          best_ = std::move(r);
          best_inv_ = int(i);
          have = true;
        }
        if (!complete_) return finish();
      }
      if (have || opts_.noisy || cap >= max_total) break;
      cap = max_total;
    }
    return finish();
  }

 private:
  const Task& task_;
  LearnOptions opts_;
  Clock::time_point t0_;
  LearnResult best_;
  int best_inv_ = -1;
  bool complete_ = true;
  std::string limit_;
  LearnStats stats_;
  std::vector<Signature> sigs_;
  std::vector<Invention> inventions_;
  uint64_t searched_ = 0;
  int max_inv_size_ = 0;  ///< the largest invention that may take part in a better program
  /// Outcomes of the hypotheses not calling inv1, the same in every search with an invention.
  TestCache cache_;
  /// The background text loaded once for all those searches.
  std::unique_ptr<SharedBackground> shared_;
  bool enumeration_cut_ = false;

  LearnOptions remaining() {
    LearnOptions o = opts_;
    if (opts_.timeout > 0) o.timeout = std::max(1e-3, opts_.timeout - since(t0_));
    if (opts_.max_tested > 0) o.max_tested = opts_.max_tested > stats_.tested ? opts_.max_tested - stats_.tested : 1;
    return o;
  }

  bool stopped() {
    if (opts_.timeout > 0 && since(t0_) > opts_.timeout) {
      complete_ = false;
      limit_ = "timeout";
      return true;
    }
    return false;
  }

  /// inv1 must not be a predicate of the bias or of the background knowledge.
  void check_names() {
    const Bias& b = task_.bias;
    auto clash = [](const PredSpec& p) { return p.name == kInvented; };
    if (clash(b.head) || std::any_of(b.body.begin(), b.body.end(), clash))
      throw BiasError(std::string("error: enable_pi: the bias declares a predicate ") + kInvented +
                      ", the name of the invented predicate (as Popper names it): rename it");
    logic::Engine& e = engine();
    e.options().unknown_fails = false;
    for (int a = 0; a <= 4; ++a) {
      std::vector<Ast> args;
      for (int i = 0; i < a; ++i) args.push_back(Ast::var("X" + std::to_string(i)));
      Ast g = a ? Ast::compound(kInvented, std::move(args)) : Ast::atom(kInvented);
      // Defined unless calling it raises an existence error.
      bool exists = true;
      try {
        auto query = e.query(Ast::compound("catch", {g, Ast::var("E"), Ast::atom("true")}), {"E"});
        if (query.next()) {
          Ast err = query.binding("E");
          if (err.is_compound("error", 2) && err.args[0].is_compound("existence_error", 2)) exists = false;
        }
      } catch (const strata::Error&) {
      }
      if (exists) {
        e.options().unknown_fails = true;
        throw TaskError(task_.background_name + ": error: enable_pi: the background knowledge defines " + kInvented +
                        "/" + std::to_string(a) + ", the name of the invented predicate (as Popper names it): rename it");
      }
    }
    e.options().unknown_fails = true;
  }

  /// The values each type takes in the calls a search makes (typed, directed biases): the
  /// examples' arguments, closed under the outputs of the body predicates called with inputs
  /// among them. An invented predicate whose first argument is an input is only ever called with
  /// these, so its extension over them is all the search can tell apart (a list type is
  /// infinite; the lists the examples reach are not). Empty `ok` when they are unbounded.
  struct Domains {
    bool ok = false;
    std::map<std::string, std::vector<Ast>> values;
    std::map<std::string, std::set<std::string>> keys;
  } dom_;
  static constexpr size_t kMaxDomain = 20000, kMaxCalls = 200000;

  void compute_domains() {
    const Bias& b = task_.bias;
    bool dirs = false;
    for (const PredSpec& p : b.body) dirs |= !p.directions.empty();
    if (b.head.types.empty() || !dirs) return;
    logic::Engine& e = engine();
    size_t total = 0;
    bool ok = true;
    auto add = [&](const std::string& type, const Ast& v) {
      if (!v.is_ground()) {
        ok = false;
        return false;
      }
      if (!dom_.keys[type].insert(fact_key(v)).second) return false;
      dom_.values[type].push_back(v);
      if (++total > kMaxDomain) ok = false;
      return true;
    };
    for (const Example& ex : task_.examples)
      for (size_t i = 0; i < ex.atom.args.size() && i < b.head.types.size(); ++i) add(b.head.types[i], ex.atom.args[i]);
    std::set<std::string> done;  // calls made: pred and input values
    size_t calls = 0;
    uint64_t steps = std::max<uint64_t>(opts_.max_steps, 100000);
    for (bool changed = true; changed && ok;) {
      changed = false;
      for (const PredSpec& p : b.body) {
        if (p.name == b.head.name || !ok) continue;
        std::vector<size_t> in;
        for (size_t i = 0; i < p.directions.size(); ++i)
          if (p.directions[i] == Direction::in) in.push_back(i);
        // Every combination of input values (odometer over their domains).
        std::vector<size_t> at(in.size(), 0);
        bool empty = false;
        for (size_t i : in) empty |= dom_.values[p.types[i]].empty();
        if (empty) continue;
        for (;;) {
          std::vector<Ast> args;
          std::vector<std::string> outs;  // the output arguments' variables
          std::vector<size_t> out_at;     // and their positions
          std::string key = p.name;
          for (int i = 0, k = 0; i < p.arity; ++i) {
            if (k < int(in.size()) && in[size_t(k)] == size_t(i)) {
              const Ast& v = dom_.values[p.types[size_t(i)]][at[size_t(k)]];
              args.push_back(v);
              key += "|" + fact_key(v);
              ++k;
            } else {
              outs.push_back("O" + std::to_string(i));
              out_at.push_back(size_t(i));
              args.push_back(Ast::var(outs.back()));
            }
          }
          if (done.insert(key).second) {
            if (++calls > kMaxCalls) {
              ok = false;
              break;
            }
            logic::Limits& lim = e.options().limits;
            uint64_t saved = lim.max_steps;
            lim.max_steps = steps;
            try {
              auto q = e.query(p.arity ? Ast::compound(p.name, args) : Ast::atom(p.name), outs);
              while (ok && q.next())
                for (size_t o = 0; o < outs.size(); ++o) changed |= add(p.types[out_at[o]], q.binding(outs[o]));
            } catch (const logic::LimitExceeded&) {
              ok = false;
            } catch (const logic::PrologError&) {
            } catch (const logic::HaltRequest&) {
              ok = false;
            }
            lim.max_steps = saved;
          }
          // Next combination.
          size_t k = 0;
          for (; k < in.size(); ++k) {
            if (++at[k] < dom_.values[p.types[in[k]]].size()) break;
            at[k] = 0;
          }
          if (k == in.size()) break;
        }
      }
    }
    dom_.ok = ok;
    if (!ok) dom_ = Domains();
  }

  /// The input values of argument 0 of signature `s` when its extension is taken over the
  /// domains, else null (free queries).
  const std::vector<Ast>* inputs_of(const Signature& s) {
    if (!dom_.ok || s.spec.directions.empty() || s.spec.types.empty()) return nullptr;
    return &dom_.values[s.spec.types[0]];
  }

  /// The engine the inventor lists extensions with: the shared background (loaded as a Tester
  /// loads it) and, in a layer of its own, the task's background clauses; the layer is dropped
  /// before the searches, which add those clauses themselves.
  size_t ext_mark_ = 0;
  bool ext_open_ = false;
  logic::Engine& engine() {
    if (!shared_) shared_ = Tester::share_background(task_, opts_);
    logic::Engine& e = *shared_->engine;
    if (!ext_open_) {
      ext_mark_ = e.push_layer();
      ext_open_ = true;
      e.options().limits.max_steps = opts_.max_steps;
      e.options().limits.max_depth = opts_.max_depth;
      try {
        for (const Ast& c : task_.background_clauses) e.add_clause(c);
      } catch (const logic::ParseError& err) {
        throw TaskError(std::string("background clause: ") + err.what(), err.location());
      }
    }
    return e;
  }
  void release_engine() {
    if (ext_open_) shared_->engine->pop_layer(ext_mark_);
    ext_open_ = false;
  }

  /// The signatures inv1 may have: arity 1 to the head's (at most 3); with types, each argument
  /// one of the bias's types; with directions, the first argument an input and the rest outputs.
  void build_signatures() {
    const Bias& b = task_.bias;
    std::vector<std::string> types;
    bool typed = !b.head.types.empty();
    bool dirs = false;
    for (const PredSpec& p : b.body) dirs |= !p.directions.empty();
    if (typed) {
      std::set<std::string> seen;
      auto add = [&](const PredSpec& p) {
        for (const std::string& t : p.types)
          if (seen.insert(t).second) types.push_back(t);
      };
      add(b.head);
      for (const PredSpec& p : b.body) add(p);
    }
    int max_arity = std::clamp(b.head.arity, 1, 3);
    for (int a = 1; a <= max_arity; ++a) {
      std::vector<std::vector<std::string>> tuples{{}};
      if (typed)
        for (int i = 0; i < a; ++i) {
          std::vector<std::vector<std::string>> next;
          for (const auto& t : tuples)
            for (const std::string& ty : types) {
              auto u = t;
              u.push_back(ty);
              next.push_back(std::move(u));
            }
          tuples = std::move(next);
        }
      for (const auto& tys : tuples) {
        Signature s;
        s.spec.name = kInvented;
        s.spec.arity = a;
        s.spec.types = tys;
        if (dirs) {
          s.spec.directions.assign(size_t(a), Direction::out);
          s.spec.directions[0] = Direction::in;
        }
        // The language of inv1's clauses: head inv1/a over the task's body predicates.
        Bias ib;
        ib.head = s.spec;
        for (const PredSpec& p : b.body)
          if (p.name != b.head.name) ib.body.push_back(p);
        ib.max_vars = b.max_vars;
        ib.max_body = b.max_body;
        ib.allow_singletons = b.allow_singletons;
        try {
          ib.validate();
        } catch (const BiasError&) {
          continue;
        }
        fill_defs(s, Lang(ib));
        if (!s.defs.empty()) sigs_.push_back(std::move(s));
        if (stopped()) return;
      }
    }
  }

  /// The clauses that may define inv1 with signature `s`, by size, with their extensions; of
  /// clauses with one extension only the first (smallest) is kept, and none with an empty one.
  void fill_defs(Signature& s, const Lang& lang) {
    logic::Engine& e = engine();
    std::vector<Clause> level(1);
    level[0].nvars = uint8_t(lang.head_arity);
    std::set<std::vector<uint32_t>> seen_ext;
    uint64_t steps = std::max<uint64_t>(opts_.max_steps, 100000);
    // The extensions of the body predicates with this signature's types (calling one of them is
    // smaller than any invention with its extension).
    const std::vector<Ast>* inputs = inputs_of(s);
    for (const PredSpec& p : lang.bias().body) {
      if (p.arity != s.spec.arity || (!s.spec.types.empty() && p.types != s.spec.types)) continue;
      // It may stand where inv1 stands only if it needs no more inputs.
      bool fits = true;
      for (size_t i = 1; i < p.directions.size(); ++i) fits &= p.directions[i] == Direction::out;
      if (!fits) continue;
      std::vector<Ast> vars;
      for (int i = 0; i < p.arity; ++i) vars.push_back(Ast::var("V" + std::to_string(i)));
      std::vector<uint32_t> ext;
      if (list_extension(e, Ast::compound(p.name, vars), vars, s, ext, steps, inputs)) s.body_exts.insert(ext);
    }
    for (int size = 2; size <= std::min(1 + lang.max_body, max_inv_size_) && !level.empty(); ++size) {
      std::vector<Clause> next;
      if (!lang.next_level(level, 0, false, next, opts_.max_inventions > 0 ? 50 * opts_.max_inventions : 0))
        enumeration_cut_ = true;
      size_t polled = 0;
      for (const Clause& c : next) {
        if ((++polled & 255) == 0 && stopped()) return;
        if (!lang.valid(c, 0)) continue;
        Signature::Def d;
        d.c = c;
        d.ast = clause_ast(lang, c, false);
        d.text = logic::format_term(d.ast, default_ops()) + ".";
        std::vector<Ast> vars;
        for (int i = 0; i < lang.head_arity; ++i) vars.push_back(d.ast.args[0].args[size_t(i)]);
        d.known = list_extension(e, d.ast.args[1], vars, s, d.ext, steps, inputs);
        if (d.known) {
          if (d.ext.empty() || !seen_ext.insert(d.ext).second) continue;
        }
        s.defs.push_back(std::move(d));
      }
      level = std::move(next);
      if (stopped()) return;
    }
  }

  /// Inventions of up to `max_defs` clauses, by size; of those with one known extension only
  /// the smallest (then fewest clauses), and none with an empty extension or a body predicate's.
  void enumerate_inventions(int max_defs) {
    // (sig, extension) -> the (clauses, size) already taken.
    std::map<std::pair<int, std::vector<uint32_t>>, std::vector<std::pair<int, int>>> taken;
    auto dominated = [&](const Invention& v) {
      if (!v.known) return false;
      auto it = taken.find({v.sig, v.ext});
      if (it == taken.end()) return false;
      for (auto [n, sz] : it->second)
        if (n <= int(v.defs.size()) && sz <= v.size) return true;
      return false;
    };
    for (int si = 0; si < int(sigs_.size()); ++si) {
      Signature& s = sigs_[si];
      std::vector<Invention> level;
      for (int d = 0; d < int(s.defs.size()); ++d) {
        Invention v;
        v.sig = si;
        v.defs = {d};
        v.size = s.defs[size_t(d)].c.size();
        v.known = s.defs[size_t(d)].known;
        v.ext = s.defs[size_t(d)].ext;
        level.push_back(v);
      }
      for (int n = 1; n <= max_defs && !level.empty(); ++n) {
        std::vector<Invention> next;
        std::stable_sort(level.begin(), level.end(), [](const Invention& a, const Invention& b) { return a.size < b.size; });
        for (Invention& v : level) {
          // Every combination is extended (a dominated one's extensions need not be dominated
          // by those generated); only the undominated are searched with.
          bool dom = dominated(v);
          if (!dom && v.known) taken[{v.sig, v.ext}].push_back({int(v.defs.size()), v.size});
          if (n < max_defs)
            for (int d = v.defs.back() + 1; d < int(s.defs.size()); ++d) {
              if (v.size + s.defs[size_t(d)].c.size() > max_inv_size_) continue;
              Invention w = v;
              w.defs.push_back(d);
              w.size += s.defs[size_t(d)].c.size();
              w.known = v.known && s.defs[size_t(d)].known;
              if (w.known) {
                w.ext = unite(v.ext, s.defs[size_t(d)].ext);
                // A clause adding nothing: the invention without it is smaller.
                if (w.ext.size() == v.ext.size()) continue;
              }
              next.push_back(std::move(w));
            }
          bool body_pred = v.known && s.body_exts.count(v.ext);
          if (!dom && !body_pred) inventions_.push_back(v);
          if (opts_.max_inventions > 0 && next.size() > 50 * opts_.max_inventions) {
            enumeration_cut_ = true;
            break;
          }
        }
        level = std::move(next);
        if (stopped()) return;
      }
    }
    // Most clauses first, then the smallest: an invention of many clauses leaves the target few
    // (its searches are the cheap ones), and a program found by them bounds the searches of the
    // inventions of one clause, which leave the target the most (their cost grows about twofold
    // with each unit of the bound).
    std::stable_sort(inventions_.begin(), inventions_.end(), [](const Invention& a, const Invention& b) {
      if (a.defs.size() != b.defs.size()) return a.defs.size() > b.defs.size();
      return a.size < b.size;
    });
    if (enumeration_cut_) {
      complete_ = false;
      limit_ = "max-inventions";
    }
  }

  /// The plain search with inv1 defined by `inv` and offered in the target's bias; programs
  /// scoring below `bound` only, of at most max_clauses - |inv| clauses.
  LearnResult search_with(const Invention& inv, double bound) {
    const Signature& s = sigs_[size_t(inv.sig)];
    Task t = task_;
    t.bias.invention = false;
    t.bias.body.push_back(s.spec);
    t.bias.max_clauses = task_.bias.max_clauses - int(inv.defs.size());
    if (inv.known) {
      for (uint32_t id : inv.ext) t.background_clauses.push_back(s.tuples[id]);
    } else {
      for (int d : inv.defs) t.background_clauses.push_back(s.defs[size_t(d)].ast);
    }
    SearchBounds sb;
    sb.max_score = bound;
    sb.max_clauses = t.bias.max_clauses;
    sb.cache = &cache_;
    sb.invented = kInvented;
    sb.shared = shared_.get();
    return run_search(t, remaining(), sb);
  }

  LearnResult finish() {
    release_engine();
    LearnResult r = std::move(best_);
    if (best_inv_ >= 0) {
      const Invention& inv = inventions_[size_t(best_inv_)];
      const Signature& s = sigs_[size_t(inv.sig)];
      for (int d : inv.defs) {
        r.clauses.push_back(s.defs[size_t(d)].ast);
        r.program.push_back(s.defs[size_t(d)].text);
      }
      r.size += inv.size;
      r.score += inv.size;
    }
    r.complete_search = complete_;
    r.limit = complete_ ? "" : limit_;
    stats_.t_total = since(t0_);
    r.stats = stats_;
    return r;
  }
};

}  // namespace

LearnResult learn_with_invention(const Task& task, const LearnOptions& opts) { return Inventor(task, opts).run(); }

}  // namespace strata::ilp::detail
