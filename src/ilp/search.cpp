#include "search.hpp"

#include <algorithm>
#include <chrono>
#include <climits>
#include <cmath>
#include <unordered_map>
#include <cstring>
#include <unordered_set>
#include <cstdio>
#include <unistd.h>

#include "combine.hpp"
#include "exset.hpp"
#include "lang.hpp"
#include "tester.hpp"

namespace strata::ilp::detail {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

/// The process's resident memory in bytes (Linux: /proc/self/statm), 0 where it cannot be read.
/// About ten microseconds a call. (glibc's mallinfo2 would give the heap in use, but it walks
/// every free chunk: sampled as often, it made iggp-attrition-next-score's search 2.4x slower.)
size_t resident_bytes() {
  static const long page = sysconf(_SC_PAGESIZE);
  FILE* f = std::fopen("/proc/self/statm", "r");
  if (!f) return 0;
  unsigned long size = 0, rss = 0;
  int n = std::fscanf(f, "%lu %lu", &size, &rss);
  std::fclose(f);
  return n == 2 && page > 0 ? size_t(rss) * size_t(page) : 0;
}

/// A clause's canonical key (Lang::canonical_key), hashed to 128 bits: levels hold hundreds of
/// thousands of clauses, and string keys cost more than the search. Two different keys collide
/// with probability about 2^-128 per pair.
struct Key {
  uint64_t a = 0, b = 0;
  bool operator==(const Key& o) const { return a == o.a && b == o.b; }
};
struct KeyHash {
  size_t operator()(const Key& k) const { return size_t(k.a); }
};
inline uint64_t mix64(uint64_t x) {
  x ^= x >> 33;
  x *= 0xff51afd7ed558ccdULL;
  x ^= x >> 33;
  x *= 0xc4ceb9fe1a85ec53ULL;
  x ^= x >> 33;
  return x;
}
inline Key hash_key(const std::string& s) {
  uint64_t a = 0x243f6a8885a308d3ULL ^ s.size(), b = 0x13198a2e03707344ULL + s.size() * 0x9e3779b97f4a7c15ULL;
  size_t i = 0;
  for (; i + 8 <= s.size(); i += 8) {
    uint64_t w;
    std::memcpy(&w, s.data() + i, 8);
    a = mix64(a ^ w) + 0x9e3779b97f4a7c15ULL;
    b = (b ^ (w * 0x87c37b91114253d5ULL)) * 0x4cf5ad432745937fULL + (b >> 29);
  }
  uint64_t w = 0;
  std::memcpy(&w, s.data() + i, s.size() - i);
  a = mix64(a ^ w ^ (uint64_t(s.size() - i) << 56));
  b = mix64((b ^ (w * 0x87c37b91114253d5ULL)) + 0x52dce729ULL);
  return {a, b};
}

/// The outcome of running a hypothesis on a set of examples (see Search::probe).
/// A hash map from keys to uint32_t values, open addressing in one array: levels and pools hold
/// millions of entries, and a node-based map's allocations cost seconds to free (and slow the
/// allocator after) when a limit stops the search.
template <class K, class H>
class FlatMap {
 public:
  /// The value of `k`, inserting `v` when absent; second: whether it was inserted.
  std::pair<uint32_t*, bool> try_emplace(const K& k, uint32_t v) {
    if ((size_ + 1) * 4 > slots_.size() * 3) grow();
    size_t m = slots_.size() - 1, i = H()(k) & m;
    for (; slots_[i].used; i = (i + 1) & m)
      if (slots_[i].key == k) return {&slots_[i].val, false};
    slots_[i].key = k;
    slots_[i].val = v;
    slots_[i].used = true;
    ++size_;
    return {&slots_[i].val, true};
  }
  const uint32_t* find(const K& k) const {
    if (slots_.empty()) return nullptr;
    size_t m = slots_.size() - 1, i = H()(k) & m;
    for (; slots_[i].used; i = (i + 1) & m)
      if (slots_[i].key == k) return &slots_[i].val;
    return nullptr;
  }
  bool contains(const K& k) const { return find(k) != nullptr; }
  size_t bytes() const { return slots_.capacity() * sizeof(Slot); }
  size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  void clear() {
    slots_.clear();
    size_ = 0;
  }

 private:
  struct Slot {
    K key{};
    uint32_t val = 0;
    bool used = false;
  };
  std::vector<Slot> slots_;
  size_t size_ = 0;
  void grow() {
    std::vector<Slot> old = std::move(slots_);
    slots_.assign(std::max<size_t>(16, old.size() * 2), Slot());
    size_ = 0;
    for (const Slot& sl : old)
      if (sl.used) try_emplace(sl.key, sl.val);
  }
};
struct U64Hash {
  size_t operator()(uint64_t k) const { return size_t(mix64(k)); }
};
using KeyMap = FlatMap<Key, KeyHash>;

struct Probe {
  ExSet asked;  ///< the examples asked for
  IdSet cov;    ///< proved
  IdSet unk;    ///< cut off by a limit or raised an error (and those asked >= rest: not tested)
  IdSet no;     ///< not entailed
  uint32_t rest = UINT32_MAX;  ///< the examples asked from this one on were not tested (early stop)
  bool complete = true;  ///< every example asked for was tested
  /// What the hypothesis may entail: the examples asked for but those not entailed.
  ExSet upper() const { return asked.minus(no); }
};

/// Probe stop conditions: after the first example entailed (or possibly entailed).
inline bool first_covered(uint32_t, Outcome o) { return o == Outcome::yes; }

/// A candidate for combining: a consistent clause (exact mode), a clause worth its size (noisy
/// mode), or a recursive program tested whole.
struct Unit {
  std::vector<Clause> clauses;
  std::vector<std::string> keys;
  int size = 0;
  Bits pos, neg;  ///< examples proved covered
  bool recursive = false;
};

/// A clause of the breadth-first search.
struct Node {
  Clause c;
  ExSet pu, nu;  ///< upper bounds of the positives / negatives it covers (shared with a generalisation when equal)
  std::vector<uint32_t> gens;  ///< open generalisations in the previous level, until bounds() runs
  double limit = 1e300;  ///< noisy mode: specialisations of this size or more are dominated
  bool closed = false;   ///< its specialisations need not be generated
  bool pu_exact = false; ///< pu holds exactly the positives proved or cut off by a limit
  bool no_cover = false; ///< it or a generalisation could not be tested whole (Tester::cover)
};

/// A breadth-first level: nodes of one clause size, by canonical key.
struct Level {
  std::vector<Node> nodes;
  KeyMap index;
  int size = 1;  ///< clause size of the nodes (the root, with an empty body, has size 1)
};

/// A clause of a recursion pool (bases or recursive clauses).
struct PoolClause {
  Clause c;
  int size = 0;
  std::vector<int> gens;  ///< pool ids of its immediate generalisations
  ExSet pc;               ///< bases: positives proved covered alone
  ExSet reach;            ///< bases: positives possibly covered alone; recursive: by the clause without its call
  bool reach_known = false;  ///< recursive clauses: reach was computed (see Search::reach)
  bool gens_known = false;   ///< gens was computed (see Search::find_gens)
  bool valid1 = false, valid2 = false;  ///< recursive clauses: valid as clause 1 / clause 2 (bans)
};

struct Pool {
  std::vector<PoolClause> items;
  KeyMap ids;
  Level frontier;
  bool exhausted = false;
  int built = 1;     ///< every pool clause of size <= built is in items
  int complete = 1;  ///< the size of the frontier's clauses (built, or built - 1 after a partial level)
  Level partial;     ///< recursive pools: the clauses of size built, when complete < built
  std::vector<uint64_t> partial_order;  ///< their order keys (see grow_pool)
  std::vector<Key> partial_keys;        ///< and canonical keys
};

struct PairState {
  bool closed = false;
  ExSet pu, nu;
};

class Search {
 public:
  Search(const Task& task, const LearnOptions& opts, const SearchBounds& bounds)
      : task_(task), opts_(opts), bounds_(bounds), lang_(task.bias), t0_(Clock::now()),
        tester_(task, lang_, opts, res_.stats, bounds.shared) {
    res_.stats.t_load = seconds_since(t0_);
    if (bounds_.cache) tester_.set_cache(bounds_.cache, bounds_.invented);
    res_.warnings = task.warnings;
    for (const std::string& w : tester_.warnings()) res_.warnings.push_back(w);
    for (const std::string& n : task.bias.notes) res_.warnings.push_back(n);
    npos_ = tester_.num_pos();
    nneg_ = tester_.num_neg();
    for (uint32_t i = 0; i < npos_; ++i) pos_w_.push_back(tester_.pos_weight(i));
    for (uint32_t i = 0; i < nneg_; ++i) neg_w_.push_back(tester_.neg_weight(i));
    for (double w : pos_w_) total_pos_w_ += w;
    all_pos_ = ExSet::all(npos_, &meter_);
    all_neg_ = ExSet::all(nneg_, &meter_);
    best_score_ = std::min(opts_.noisy ? total_pos_w_ : 1e300, bounds_.max_score);
    for (const LPred& p : lang_.preds) max_arity_ = std::max(max_arity_, p.arity);
    for (size_t i = 0; i < lang_.preds.size(); ++i)
      if (!bounds_.invented.empty() && lang_.preds[i].name == bounds_.invented) must_call_ = int(i);
    rss0_ = resident_bytes();
  }

  LearnResult run() {
    if (npos_ == 0 && !opts_.noisy) {
      // Nothing to cover: the empty program is the smallest consistent one.
      finish(true);
      return std::move(res_);
    }
    Node root;
    root.c.nvars = uint8_t(lang_.head_arity);
    root.pu = all_pos_;
    root.nu = all_neg_;
    level_.nodes.push_back(std::move(root));
    level_.index.try_emplace(hash_key(std::string()), 0);
    ++nodes_in_memory_;
    bool nonrec_open = true;
    int max_rec_size = lang_.rec_pred >= 0 ? std::min(3, task_.bias.max_clauses) * (1 + lang_.max_body) : 0;
    int rec_done = 1;  // recursive programs of every size <= rec_done were tested
    try {
      for (int s = 2;; ++s) {
        if (!useful_size(s)) break;
        // Recursive programs of total size up to s + 1 first, and s + 2 when the pools' growth for
        // them promises to cost less than this level (see lookahead_cheap): when one of them is a
        // solution, the non-recursive clauses of size s need only be generated where they may
        // cover every positive alone (see expand's need_all), and the larger ones not at all.
        if (lang_.rec_pred >= 0) {
          auto t = phase(&res_.stats.t_recursion);
          for (int n = rec_done + 1; n <= std::min(s + 2, max_rec_size) && !stop_ && useful_size(n); ++n) {
            if (n == s + 2 && !lookahead_cheap()) break;
            recursive_programs(n);
            rec_done = n;
            if (!stop_) combine();
          }
          res_.stats.t_recursion += seconds_since(t);
          phase_ = nullptr;
          if (stop_) break;
        }
        if (nonrec_open && useful_size(s)) {
          auto t = phase(&res_.stats.t_generate);
          nonrec_open = expand(s);
          res_.stats.t_generate += seconds_since(t);
          phase_ = nullptr;
          if (stop_) break;
          combine();
          if (stop_) break;
        }
        res_.stats.max_clause_size = s;
        // Every program not seen yet has a clause (or is a recursive program) of size > s.
        if (best_score_ <= s + 1) break;
        if (!nonrec_open && (lang_.rec_pred < 0 || rec_done >= max_rec_size)) break;
      }
      if (!stop_ && combine_unfinished_) combine(true);
    } catch (const Stopped&) {
      // The timeout passed during a test (see probe): nothing it found is used.
      tester_.unload();
      if (phase_) *phase_ += seconds_since(phase_t_);
      phase_ = nullptr;
    }
    finish(!stop_ && !combine_unfinished_);
    return std::move(res_);
  }

 private:
  const Task& task_;
  LearnOptions opts_;
  SearchBounds bounds_;
  ExSet::Meter meter_;  ///< bytes of the example sets held (declared before every set)
  Lang lang_;
  Clock::time_point t0_;
  LearnResult res_;
  Tester tester_;
  uint32_t npos_ = 0, nneg_ = 0;
  int max_arity_ = 0;  ///< of the body predicates
  std::vector<double> pos_w_, neg_w_;
  double total_pos_w_ = 0;
  ExSet all_pos_, all_neg_;

  bool stop_ = false;
  std::string limit_;
  // The memory the search holds: beyond LearnOptions::max_memory_mb the search stops (limit
  // "memory") rather than exhaust the machine. Counted two ways, the larger taken: an estimate of
  // the clauses held by the breadth-first levels and pools and the example sets of their coverage
  // bounds (meter_, shared sets once), checked at every poll; and, where the system reports it,
  // the growth of the process's resident memory since the search began, which also counts what
  // the estimate leaves out (indexes, caches, pairs' states, the engine's growth, the allocator's
  // overhead), sampled every kRssSampleSeconds.
  size_t nodes_in_memory_ = 0;
  size_t memory_estimate() const {
    return nodes_in_memory_ * (sizeof(Node) + 8 * sizeof(Lit) + 64) + meter_.bytes + pairs_.bytes() +
           open_pairs_.capacity() * sizeof(PairState);
  }
  static constexpr double kRssSampleSeconds = 0.05;
  size_t rss0_ = 0;              ///< resident memory when the search began
  size_t rss_growth_ = 0;        ///< at the last sample
  double rss_sampled_at_ = -1;   ///< seconds since t0_
  size_t memory_used(double now) {
    if (now - rss_sampled_at_ >= kRssSampleSeconds) {
      rss_sampled_at_ = now;
      size_t r = resident_bytes();
      rss_growth_ = r > rss0_ ? r - rss0_ : 0;
    }
    return std::max(memory_estimate(), rss_growth_);
  }
  uint64_t gen_tick_ = 0;
  bool tick() { return (++gen_tick_ & 4095) == 0 && limited(); }

  Level level_;
  std::vector<Unit> units_;
  std::unordered_set<std::string> unit_keys_;
  bool units_changed_ = false;
  bool combine_unfinished_ = false;  ///< the last combination stopped at its work budget
  // The work budget of a combination during the search (candidate evaluations; about 20-50 ns
  // each): at least kCombineWork, and kCombineWorkPerTest per hypothesis tested so far.
  static constexpr uint64_t kCombineWork = 50'000'000, kCombineWorkPerTest = 500;
  std::vector<int> best_units_;
  double best_score_ = 1e300;  ///< size of the best program (exact), its MDL score (noisy)

  Pool bases_, recs_;
  /// Non-recursive clauses that entail no positive example (from expand): in the pool of
  /// recursive clauses, they and their specialisations are not generated.
  KeyMap no_pos_keys_;
  /// Pairs (base, recursive clause) seen, by pair_key: kClosedPair, or an index into open_pairs_
  /// (most are closed, and hold nothing else).
  FlatMap<uint64_t, U64Hash> pairs_;
  std::vector<PairState> open_pairs_;
  static constexpr uint32_t kClosedPair = UINT32_MAX;
  std::unordered_map<std::string, ExSet> reach_cache_;
  std::vector<std::vector<int>> cons_by_rec_, cons_by_base_;  // consistent 2-clause programs
  int must_call_ = -1;  ///< SearchBounds::invented's index in lang_.preds, or -1
  bool calls_required(const Clause& c) const {
    for (const Lit& l : c.body)
      if (int(l.pred) == must_call_) return true;
    return false;
  }
  /// The positives each consistent 2-clause program covers, by pair_key (exact search only).
  std::unordered_map<uint64_t, ExSet> pair_cov_;
  std::unordered_set<std::string> tried_programs_;
  std::unordered_map<std::string, bool> verified_;

  // ---- limits ----

  /// Thrown by probe() when the timeout passes during a test, caught by run(): a test's partial
  /// outcome must not be taken for its result.
  struct Stopped {};
  bool finishing_ = false;  ///< finish() runs: its tests go to the end
  uint32_t probe_tick_ = 0;
  double* phase_ = nullptr;  ///< the phase time (LearnStats) run() adds to, and since when
  Clock::time_point phase_t_;
  Clock::time_point phase(double* stat) {
    phase_ = stat;
    phase_t_ = Clock::now();
    return phase_t_;
  }
  /// Polled by the tests every few examples (each bounded by the step limit, but a test of
  /// thousands of examples can take seconds): past the timeout, the search stops at once.
  void poll_timeout() {
    if (finishing_ || (++probe_tick_ & 15) != 0 || opts_.timeout <= 0) return;
    if (seconds_since(t0_) <= opts_.timeout) return;
    stop_ = true;
    if (limit_.empty()) limit_ = "timeout";
    throw Stopped{};
  }

  bool limited() {
    if (stop_) return true;
    // One clock read serves both limits (limited() is polled hundreds of thousands of times a second).
    double now = opts_.max_memory_mb > 0 || opts_.timeout > 0 ? seconds_since(t0_) : 0;
    if (opts_.max_memory_mb > 0 && memory_used(now) > opts_.max_memory_mb * (size_t(1) << 20)) {
      stop_ = true;
      limit_ = "memory";
      return true;
    }
    if (opts_.timeout > 0 && now > opts_.timeout) {
      stop_ = true;
      limit_ = "timeout";
    } else if (opts_.max_tested > 0 && res_.stats.tested >= opts_.max_tested) {
      stop_ = true;
      limit_ = "max-tested";
    }
    return stop_;
  }

  // ---- testing ----

  double weight(const IdSet& s, const std::vector<double>& w) const {
    double x = 0;
    for (uint32_t i : s) x += w[i];
    return x;
  }
  double weight(const ExSet& s, const std::vector<double>& w) const {
    double x = 0;
    s.each([&](uint32_t i) { x += w[i]; });
    return x;
  }

  /// Runs the loaded hypothesis on examples `ids`; stops once `stop(i, outcome)` is true (the
  /// untested rest then counts as unknown and the probe is not complete).
  template <class Stop>
  Probe probe(bool pos, const ExSet& ids, Stop&& stop) {
    auto t = Clock::now();
    Probe p;
    p.asked = ids;
    bool stopped = false;
    ids.each_while([&](uint32_t i) {
      if (stopped) {
        p.rest = i;
        p.complete = false;
        return false;
      }
      poll_timeout();
      Outcome o = tester_.run(pos, i);
      if (o == Outcome::yes) p.cov.push_back(i);
      else if (o == Outcome::unknown) p.unk.push_back(i);
      else p.no.push_back(i);
      stopped = stop(i, o);
      return true;
    });
    res_.stats.t_test += seconds_since(t);
    return p;
  }
  Probe probe(bool pos, const ExSet& ids) {
    return probe(pos, ids, [](uint32_t, Outcome) { return false; });
  }

  /// Decides with the full step bound the examples of `p` that a quick run (see Tester::run)
  /// left unknown; with `first`, stops at the first one entailed.
  void settle(Probe& p, bool pos, bool first = false) {
    if (!tester_.quick() || (p.unk.empty() && p.rest == UINT32_MAX)) return;
    auto t = Clock::now();
    IdSet still, yes, no;
    bool stopped = false;
    auto one = [&](uint32_t i) {
      if (stopped) {
        still.push_back(i);
        return;
      }
      poll_timeout();
      Outcome o = tester_.run_full(pos, i);
      if (o == Outcome::yes) {
        yes.push_back(i);
        stopped = first;
      } else if (o == Outcome::unknown) {
        still.push_back(i);
      } else {
        no.push_back(i);
      }
    };
    for (uint32_t i : p.unk) one(i);
    if (p.rest != UINT32_MAX)
      p.asked.each([&](uint32_t i) {
        if (i >= p.rest) one(i);
      });
    if (stopped) p.complete = false;
    p.rest = UINT32_MAX;
    p.unk = std::move(still);
    if (!yes.empty()) {
      IdSet c;
      std::set_union(p.cov.begin(), p.cov.end(), yes.begin(), yes.end(), std::back_inserter(c));
      p.cov = std::move(c);
    }
    if (!no.empty()) {
      IdSet c;
      std::set_union(p.no.begin(), p.no.end(), no.begin(), no.end(), std::back_inserter(c));
      p.no = std::move(c);
    }
    res_.stats.t_test += seconds_since(t);
  }

  /// Examples tested one by one before a clause is tested whole (cover_exact), and the fewest
  /// examples in its bounds for which that is tried at all: a whole-clause test costs about as
  /// much per answer as an example test, so it pays where the bounds are large.
  static constexpr uint32_t kCoverTry = 32, kCoverMin = 1024;

  /// The exact coverage within the bounds pu, nu of the loaded hypothesis, in one engine query
  /// (Tester::cover): true when the tester could, with pp and np set as complete probes. The
  /// query gets about the steps testing the examples one by one would take at least.
  bool cover_exact(const ExSet& pu, const ExSet& nu, Probe& pp, Probe& np) {
    if (!tester_.can_cover()) return false;
    auto t = Clock::now();
    IdSet pc, nc;
    bool ok = tester_.cover(std::max<uint64_t>(1000, 4 * (uint64_t(pu.size()) + nu.size())), pc, nc);
    if (ok) {
      exact_probe(pp, pu, pc);
      exact_probe(np, nu, nc);
    }
    res_.stats.t_test += seconds_since(t);
    return ok;
  }
  static void exact_probe(Probe& p, const ExSet& asked, const IdSet& covered) {
    p = Probe();
    p.asked = asked;
    size_t k = 0;
    asked.each([&](uint32_t i) {
      while (k < covered.size() && covered[k] < i) ++k;
      if (k < covered.size() && covered[k] == i) p.cov.push_back(i);
      else p.no.push_back(i);
    });
  }

  /// Would a clause (or recursive program) of size s be part of a better program?
  bool useful_size(int s) const {
    if (opts_.noisy) return s < best_score_;
    return s <= best_score_ - 1;
  }

  bool covered_by_unit(const IdSet& s, int max_size) const {
    for (const Unit& u : units_) {
      if (u.recursive || u.size > max_size) continue;
      bool all = true;
      for (uint32_t i : s)
        if (!u.pos.test(i)) {
          all = false;
          break;
        }
      if (all) return true;
    }
    return false;
  }

  void add_unit(std::vector<Clause> clauses, const IdSet& pc, const IdSet& nc, bool recursive) {
    Unit u;
    u.recursive = recursive;
    for (const Clause& c : clauses) {
      u.size += c.size();
      u.keys.push_back(lang_.canonical_key(c) + (lang_.is_recursive(c) ? "r" : "n"));
    }
    std::vector<std::string> ks = u.keys;
    std::sort(ks.begin(), ks.end());
    std::string k;
    for (auto& x : ks) k += x + "|";
    if (!unit_keys_.insert(k).second) return;
    u.clauses = std::move(clauses);
    u.pos = Bits::of(pc, npos_);
    u.neg = Bits::of(nc, nneg_);
    if (!opts_.noisy && !recursive) {
      // Drop units this one makes useless (same size, fewer positives).
      std::vector<Unit> kept;
      for (Unit& o : units_)
        if (o.recursive || o.size < u.size || !o.pos.subset_of(u.pos)) kept.push_back(std::move(o));
      units_ = std::move(kept);
    }
    units_.push_back(std::move(u));
    units_changed_ = true;
    ++res_.stats.candidates;
  }

  // ---- non-recursive clauses, breadth-first ----

  Clause extend(const Clause& c, const Lit& l) const {
    Clause ch = c;
    ch.body.push_back(l);
    for (int i = 0; i < l.arity; ++i) ch.nvars = std::max<uint8_t>(ch.nvars, uint8_t(l.v[i] + 1));
    return ch;
  }

  /// Generates and tests the clauses of size s. False when no clause of size s stays open.
  bool expand(int s) {
    if (s - 1 > lang_.max_body) return false;
    bool need_all = !opts_.noisy && s > best_score_ - 3;
    // On the last level worth generating, a clause is only useful as a clause of a program (its
    // specialisations will not be generated): invalid ones need neither storing nor testing.
    bool last = !useful_size(s + 1) || s - 1 >= lang_.max_body;
    Level next;
    next.size = s;
    std::string key, gkey;
    Clause g;
    for (uint32_t pi = 0; pi < level_.nodes.size(); ++pi) {
      Node& n = level_.nodes[pi];
      if (n.closed) continue;
      if (need_all && !covers_all(n)) continue;
      if (opts_.noisy && s >= n.limit) continue;
      // On the last level the new literal must use every variable that would otherwise leave
      // the clause invalid (an unused head variable, a body variable occurring once) and, without
      // allow_singletons, bring no new one.
      uint32_t need = last ? last_literal_needs(n.c) : 0;
      if (__builtin_popcount(need) > max_arity_) continue;
      lang_.refine(n.c, 0, false, [&](const Lit& l) {
        if (stop_ || tick()) return;
        if (last) {
          uint32_t m = 0;
          for (int i = 0; i < l.arity; ++i) m |= 1u << l.v[i];
          if ((m & need) != need || (!lang_.singletons_ok && (m >> n.c.nvars) != 0)) return;
        }
        Clause ch = extend(n.c, l);
        if (lang_.dead(ch, 0)) return;
        if (last && !lang_.valid(ch, 0)) return;
        lang_.canonical_key(ch, key);
        if (!next.index.try_emplace(hash_key(key), uint32_t(next.nodes.size())).second)
          return;  // met before, from another generalisation
        ++res_.stats.generated;
        Node m;
        m.c = std::move(ch);
        m.gens.push_back(pi);
        // Every generalisation one literal smaller that was generated: closed ones close this
        // clause, open ones bound its coverage (see bounds()).
        for (size_t i = 0; i + 1 < m.c.body.size() && !m.closed; ++i) {
          lang_.without(m.c, i, g);
          lang_.canonical_key(g, gkey);
          const uint32_t* it = level_.index.find(hash_key(gkey));
          if (!it) continue;
          if (level_.nodes[*it].closed) m.closed = true;
          else m.gens.push_back(*it);
        }
        if (m.closed) m.gens.clear();
        next.nodes.push_back(std::move(m));
        ++nodes_in_memory_;
      });
      if (limited()) return false;
    }
    nodes_in_memory_ -= level_.nodes.size();
    bool open = false;
    LearnStats::Level lv;
    lv.size = s;
    lv.generated = next.nodes.size();
    uint64_t cands0 = res_.stats.candidates;
    for (size_t k = 0; k < next.nodes.size(); ++k) {
      Node& m = next.nodes[k];
      if (!m.closed) bounds(m);
      if ((k & 1023) == 1023 && limited()) return false;
    }
    // Promising clauses first (those that may cover every positive and few negatives): a
    // solution of this size found early ends the level.
    std::vector<uint32_t> order(next.nodes.size());
    for (uint32_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
      const Node& x = next.nodes[a];
      const Node& y = next.nodes[b];
      if (x.pu.size() != y.pu.size()) return x.pu.size() > y.pu.size();
      return x.nu.size() < y.nu.size();
    });
    for (uint32_t oi : order) {
      Node& m = next.nodes[oi];
      if (!m.closed && !opts_.noisy && best_score_ <= s) m.closed = true;  // cannot beat the best any more
      if (!m.closed && need_all && m.pu.size() < npos_) m.closed = true;  // a generalisation misses a positive
      if (m.closed) {
        ++res_.stats.pruned_spec;
      } else {
        if (limited()) return false;
        test_clause(m, s, need_all);
        ++lv.tested;
      }
      if (m.closed) {
        ++res_.stats.constraints;
        m.c = Clause();
        m.pu = ExSet();
        m.nu = ExSet();
      } else {
        open = true;
        ++lv.open;
      }
    }
    lv.candidates = res_.stats.candidates - cands0;
    res_.stats.levels.push_back(lv);
    level_ = std::move(next);
    return open && s - 1 < lang_.max_body;
  }

  /// Whether the pools' next levels are likely cheaper to build than the next non-recursive
  /// level: their frontiers (which the growth extends) hold no more clauses than the open
  /// clauses of the current level (which expand extends).
  bool lookahead_cheap() const {
    size_t open = 0;
    for (const Node& n : level_.nodes) open += !n.closed;
    return bases_.frontier.nodes.size() + recs_.frontier.nodes.size() <= open;
  }

  /// The variables of `c` that a last literal must use for `c` with it to be valid (see expand).
  uint32_t last_literal_needs(const Clause& c) const {
    VarInfo vi = lang_.info(c);
    uint32_t need = 0;
    if (lang_.datalog)
      for (int x = 0; x < lang_.head_arity; ++x)
        if (vi.occ[x] == 0) need |= 1u << x;
    if (!lang_.singletons_ok)
      for (int x = lang_.head_arity; x < c.nvars; ++x)
        if (vi.occ[x] < 2) need |= 1u << x;
    return need;
  }

  /// Whether open clause `n` may entail every positive example. Its test may have stopped early
  /// (leaving its bound `pu` loose): the positives are then run until one is not entailed.
  bool covers_all(Node& n) {
    if (n.pu.size() < npos_) return false;
    if (n.pu_exact) return true;
    tester_.load({&n.c});
    Probe pp = probe(true, n.pu, [](uint32_t, Outcome o) { return o == Outcome::no; });
    tester_.unload();
    n.pu = pp.upper();
    n.pu_exact = true;
    return n.pu.size() == npos_;
  }

  /// A clause covers at most what each of its generalisations covers.
  void bounds(Node& m) const {
    const Node& first = level_.nodes[m.gens[0]];
    m.pu = first.pu;
    m.nu = first.nu;
    m.limit = first.limit;
    m.no_cover = first.no_cover;
    for (size_t k = 1; k < m.gens.size(); ++k) {
      const Node& gn = level_.nodes[m.gens[k]];
      m.pu = intersect(m.pu, gn.pu);
      m.nu = intersect(m.nu, gn.nu);
      m.limit = std::min(m.limit, gn.limit);
      m.no_cover = m.no_cover || gn.no_cover;
    }
    m.gens = std::vector<uint32_t>();
  }

  void test_clause(Node& m, int s, bool need_all) {
    ++res_.stats.tested;
    tester_.load({&m.c});
    bool valid = lang_.valid(m.c, 0);
    Probe pp, np;
    // Testing the clause whole (Tester::cover) where it can; when that hits its step bound, its
    // specialisations (whose answers mostly take longer) are tested example by example.
    bool can_cover = tester_.can_cover() && !m.no_cover && m.pu.size() + m.nu.size() >= kCoverMin;
    auto cover = [&](Probe& p, Probe& n) {
      if (!can_cover) return false;
      if (cover_exact(m.pu, m.nu, p, n)) return true;
      m.no_cover = true;
      can_cover = false;
      return false;
    };
    if (opts_.noisy) {
      // Every example of the bounds is tested: in one query where the tester can.
      bool exact = cover(pp, np);
      if (!exact) pp = probe(true, m.pu);
      test_clause_noisy(m, s, pp, pp.upper(), valid, exact ? &np : nullptr);
      tester_.unload();
      return;
    }
    // Negatives first, up to the first one entailed: most clauses are refuted at once. One that
    // the first few do not refute is tested whole in one query where the tester can: the exact
    // coverage costs less than the rest of the examples one by one, and bounds its
    // specialisations tightly.
    bool exact = false;
    if (m.nu.size() > m.pu.size()) {
      // With more negatives to test than positives, the positives up to the first one the
      // clause may entail first: a clause entailing none is closed without its negatives (and
      // the positives before that one leave its bound).
      Probe p0 = probe(true, m.pu, [](uint32_t, Outcome o) { return o != Outcome::no; });
      m.pu = p0.upper();
      if (m.pu.empty()) {
        tester_.unload();
        m.closed = true;
        if (lang_.rec_pred >= 0) no_pos_keys_.try_emplace(hash_key(lang_.canonical_key(m.c)), 0);
        return;
      }
    }
    if (can_cover && m.nu.size() > kCoverTry) {
      uint32_t tried = 0;
      np = probe(false, m.nu, [&](uint32_t, Outcome o) { return o == Outcome::yes || ++tried >= kCoverTry; });
      if (np.cov.empty()) {
        exact = cover(pp, np);
        if (!exact) np = probe(false, m.nu, first_covered);
      }
    } else {
      np = probe(false, m.nu, first_covered);
    }
    bool consistent = np.cov.empty();
    if (valid && consistent) {
      // A candidate: its positives exactly.
      if (!exact && m.pu.size() > kCoverTry) exact = cover(pp, np);
      if (!exact) pp = probe(true, m.pu, [&](uint32_t, Outcome o) { return need_all && o != Outcome::yes; });
      tester_.unload();
      m.closed = true;
      if (pp.cov.empty() || (need_all && pp.cov.size() < npos_)) return;
      if (covered_by_unit(pp.cov, s)) {
        ++res_.stats.pruned_subsumed;
        return;
      }
      add_unit({m.c}, pp.cov, {}, false);
      if (pp.cov.size() == npos_ && s < best_score_) {
        // A single clause covering everything: the best program of this size.
        best_score_ = s;
        best_prog_ = {m.c};
      }
      return;
    }
    // Not a candidate. Its specialisations cover at most what it covers: they are not worth
    // generating when that is nothing, when a candidate no larger than them covers it all, or
    // (near the size bound) when it misses a positive. Testing stops once none of these can hold.
    std::vector<const Unit*> alive;
    for (const Unit& u : units_)
      if (!u.recursive && u.size <= s + 1) alive.push_back(&u);
    auto still_alive = [&](uint32_t i) {
      alive.erase(std::remove_if(alive.begin(), alive.end(), [&](const Unit* u) { return !u->pos.test(i); }),
                  alive.end());
    };
    auto stop_pos = [&](uint32_t i, Outcome o) {
      if (o == Outcome::no) return need_all;
      still_alive(i);
      return alive.empty() && !need_all;
    };
    if (!exact && can_cover && m.pu.size() > kCoverTry) {
      // As with the negatives: past the first few, the rest in one query.
      std::vector<const Unit*> alive0 = alive;
      uint32_t tried = 0;
      bool done = false;
      pp = probe(true, m.pu, [&](uint32_t i, Outcome o) {
        done = stop_pos(i, o);
        return done || ++tried >= kCoverTry;
      });
      if (!done) {
        Probe np2;
        exact = cover(pp, np2);
        alive = std::move(alive0);
        if (exact) np = std::move(np2);
        else pp = probe(true, m.pu, stop_pos);
      }
    } else if (!exact) {
      pp = probe(true, m.pu, stop_pos);
    }
    if (exact) {
      for (uint32_t i : pp.cov)
        if (!alive.empty()) still_alive(i);
    }
    tester_.unload();
    ExSet pup = pp.upper();
    if (pup.empty() || (need_all && pup.size() < npos_)) {
      m.closed = true;
      if (pup.empty() && lang_.rec_pred >= 0) no_pos_keys_.try_emplace(hash_key(lang_.canonical_key(m.c)), 0);
      return;
    }
    if (pp.complete && !alive.empty()) {
      ++res_.stats.pruned_subsumed;
      m.closed = true;
      return;
    }
    m.pu = std::move(pup);
    m.pu_exact = pp.complete;
    m.nu = np.upper();
  }

  void test_clause_noisy(Node& m, int s, const Probe& pp, const ExSet& pup, bool valid, const Probe* negs) {
    // Specialisations cover at most pup: they are useful only while smaller than its weight.
    double wup = weight(pup, pos_w_);
    if (wup <= s) {
      m.closed = true;
      return;
    }
    Probe np = negs ? *negs : probe(false, m.nu);
    double wp = weight(pp.cov, pos_w_);
    double wn = weight(np.cov, neg_w_);
    if (valid) {
      if (wp > s) add_unit({m.c}, pp.cov, np.cov, false);
      // A specialisation of size s + d is dominated by this clause when d >= wn.
      m.limit = std::min(m.limit, s + std::max(wn, 0.0));
    }
    if (s + 1 >= m.limit || wup <= s + 1) {
      m.closed = true;
      return;
    }
    m.pu = pup;
    m.nu = np.upper();
  }

  // ---- combining ----

  /// The clauses of the selected units, each once; with `count`, only their number.
  std::vector<Clause> program_of(const std::vector<int>& sel, int* size, int* count = nullptr) const {
    std::vector<Clause> prog;
    std::unordered_set<std::string> seen;
    int sz = 0;
    for (int k : sel)
      for (size_t i = 0; i < units_[k].clauses.size(); ++i)
        if (seen.insert(units_[k].keys[i]).second) {
          if (!count) prog.push_back(units_[k].clauses[i]);
          sz += units_[k].clauses[i].size();
        }
    if (size) *size = sz;
    if (count) *count = int(seen.size());
    return prog;
  }

  /// A selection mixing a recursive program with other units must be tested whole: the other
  /// clauses may give the recursion new base cases.
  bool accept(const std::vector<int>& sel) {
    if (bounds_.max_clauses > 0) {
      int n = 0;
      program_of(sel, nullptr, &n);
      if (n > bounds_.max_clauses) return false;
    }
    bool rec = false;
    for (int k : sel) rec |= units_[k].recursive;
    if (!rec || sel.size() < 2) return true;
    std::vector<int> s = sel;
    std::sort(s.begin(), s.end());
    std::string key;
    for (int k : s) key += std::to_string(k) + ",";
    auto it = verified_.find(key);
    if (it != verified_.end()) return it->second;
    std::vector<Clause> prog = program_of(s, nullptr);
    std::vector<const Clause*> ptrs;
    for (const Clause& c : prog) ptrs.push_back(&c);
    tester_.load(ptrs);
    bool ok = true;
    if (!opts_.noisy) {
      Probe np = probe(false, all_neg_, first_covered);
      if (np.cov.empty()) settle(np, false, true);
      ok = np.cov.empty();
    }
    tester_.unload();
    verified_.emplace(key, ok);
    return ok;
  }

  /// Combines the units into the best program so far. In noisy mode a call during the search
  /// gets a work budget (see kCombineWork), so that a hard combination does not starve the
  /// search: its best selection is kept, and the combination is redone without a budget
  /// (`final`) when the search ends. A budget in work, not seconds, keeps results deterministic.
  void combine(bool final = false) {
    if (!units_changed_ && !(final && combine_unfinished_)) return;
    units_changed_ = false;
    auto t = Clock::now();
    ++res_.stats.combine_calls;
    std::vector<CoverItem> items;
    for (const Unit& u : units_) items.push_back({u.pos, u.neg, u.size});
    AcceptFn acc = [this](const std::vector<int>& sel) { return accept(sel); };
    CombineResult r;
    if (opts_.noisy) {
      uint64_t budget = final ? 0 : std::max<uint64_t>(kCombineWork, kCombineWorkPerTest * res_.stats.tested);
      StopFn stop = [this]() { return limited(); };
      // Every selection is accepted in noisy mode (accept tests nothing there) unless the
      // program's clauses are bounded (SearchBounds::max_clauses): none is passed otherwise,
      // which lets min_mdl drop dominated items.
      r = min_mdl(items, pos_w_, neg_w_, best_score_, bounds_.max_clauses > 0 ? acc : nullptr, stop, budget);
      combine_unfinished_ = !r.complete;
      if (r.budget_hit) ++res_.stats.combine_budget_hits;
    } else {
      StopFn stop = [this]() { return limited(); };
      int bound = best_score_ > 1e9 ? INT_MAX / 2 : int(best_score_);
      r = min_cover(items, npos_, bound, acc, stop);
    }
    res_.stats.combine_nodes += r.nodes;
    if (r.found) {
      best_units_ = r.items;
      best_score_ = r.cost;
      best_prog_ = program_of(r.items, nullptr);
    }
    res_.stats.t_combine += seconds_since(t);
  }
  std::vector<Clause> best_prog_;

  // ---- recursion ----

  void grow_pool(Pool& pool, bool recursive, int upto) {
    if (pool.frontier.nodes.empty() && pool.complete == 1) {
      Node root;
      root.c.nvars = uint8_t(lang_.head_arity);
      root.pu = all_pos_;
      root.nu = all_neg_;
      pool.frontier.nodes.push_back(std::move(root));
      pool.frontier.index.try_emplace(hash_key(std::string()), 0);
      ++nodes_in_memory_;
    }
    while (pool.built < upto && !pool.exhausted && !limited()) {
      int s = pool.complete + 1;
      if (s - 1 > lang_.max_body) {
        pool.exhausted = true;
        break;
      }
      // The last level asked for is generated only as far as the pool needs it: its recursive
      // clauses. Its non-recursive clauses, the prefixes of larger recursive clauses, are added
      // when a larger level is asked for (most searches end before).
      bool partial = recursive && s == upto;
      bool completing = recursive && s <= pool.built;  // pool.partial holds the rest of level s
      Level next;
      size_t reused = 0;
      // With the two passes over a level, (parent, pass, emission) orders its clauses as one
      // pass would have (the recursive call is the last predicate), so that the next level and
      // the pairs come in the same order.
      std::vector<uint64_t> order;
      std::vector<Key> keys;
      if (completing) {
        next = std::move(pool.partial);
        order = std::move(pool.partial_order);
        keys = std::move(pool.partial_keys);
        pool.partial = Level();
        reused = next.nodes.size();
      }
      next.size = s;
      for (uint32_t pi = 0; pi < pool.frontier.nodes.size(); ++pi) {
        Node& n = pool.frontier.nodes[pi];
        if (n.closed) continue;
        bool rec_parent = lang_.is_recursive(n.c);
        if (completing && rec_parent) continue;  // its extensions are all in the partial level
        // Recursive clauses are checked against the bans of their clause index when complete.
        lang_.refine(n.c, recursive ? -1 : 0, recursive, [&](const Lit& l) {
          if (stop_ || tick()) return;
          Clause ch = extend(n.c, l);
          if (lang_.dead(ch, 0)) return;
          std::string key = lang_.canonical_key(ch);
          Key hk = hash_key(key);
          if (recursive && !no_pos_keys_.empty() && !lang_.is_recursive(ch) && no_pos_keys_.contains(hk)) return;
          auto [it, fresh] = next.index.try_emplace(hk, uint32_t(next.nodes.size()));
          // Bases: the negatives a clause may entail are among those each generalisation does.
          if (!fresh) {
            if (!recursive) next.nodes[*it].nu = intersect(next.nodes[*it].nu, n.nu);
            return;
          }
          Node m;
          m.c = std::move(ch);
          if (!recursive) m.nu = n.nu;
          next.nodes.push_back(std::move(m));
          if (partial || completing) {
            order.push_back((uint64_t(pi) << 32) | (partial ? 1u << 31 : 0) | uint32_t(order.size()));
            keys.push_back(hk);
          }
          ++nodes_in_memory_;
        }, rec_parent ? 0 : partial ? -1 : completing ? 1 : 0);
        if (limited()) return;
      }
      size_t first = pool.items.size();
      for (size_t k = 0; k < next.nodes.size(); ++k) {
        if (limited()) return;
        if (!recursive) add_base(pool, next.nodes[k]);
        else add_rec(pool, next.nodes[k], partial, k < reused);
      }
      // Immediate generalisations within the pool (of recursive clauses: when a pair needs them).
      if (!recursive)
        for (size_t id = first; id < pool.items.size(); ++id) find_gens(pool, pool.items[id]);
      pool.built = std::max(pool.built, s);
      if (partial) {
        pool.partial = std::move(next);
        pool.partial_order = std::move(order);
        pool.partial_keys = std::move(keys);
        break;
      }
      if (completing) {
        std::vector<uint32_t> perm(next.nodes.size());
        for (uint32_t k = 0; k < perm.size(); ++k) perm[k] = k;
        std::sort(perm.begin(), perm.end(), [&](uint32_t a, uint32_t b) { return order[a] < order[b]; });
        std::vector<Node> sorted;
        sorted.reserve(perm.size());
        for (uint32_t k : perm) sorted.push_back(std::move(next.nodes[k]));
        next.nodes = std::move(sorted);
        next.index.clear();
        for (uint32_t k = 0; k < perm.size(); ++k) next.index.try_emplace(keys[perm[k]], k);
      }
      if (next.nodes.empty()) pool.exhausted = true;
      nodes_in_memory_ -= pool.frontier.nodes.size();
      pool.frontier = std::move(next);
      pool.complete = s;
    }
  }

  // Base clauses: valid non-recursive clauses entailing no negative example. Their
  // specialisations stay in the frontier (a more specific base can make a recursion consistent).
  void add_base(Pool& pool, Node& m) {
    if (!lang_.valid(m.c, 0)) return;
    ++res_.stats.tested;
    tester_.load({&m.c});
    if (opts_.noisy) {
      // With noise a base clause may entail some negatives: it is kept while it entails more
      // positive weight than negative.
      Probe np = probe(false, m.nu);
      Probe pp = probe(true, all_pos_);
      tester_.unload();
      m.nu = np.upper();
      if (weight(pp.cov, pos_w_) <= weight(np.cov, neg_w_)) return;
      add_to_pool(pool, m.c, pp);
      return;
    }
    Probe np = probe(false, m.nu, first_covered);
    if (!np.cov.empty()) {
      tester_.unload();
      m.nu = np.upper();
      return;
    }
    Probe pp = probe(true, all_pos_);
    tester_.unload();
    m.nu = np.upper();
    add_to_pool(pool, m.c, pp);
  }

  // A base clause with its positive coverage (proved, and possible) joins the pool.
  void add_to_pool(Pool& pool, const Clause& c, const Probe& pp) {
    PoolClause pc;
    pc.c = c;
    pc.size = c.size();
    pc.pc = ExSet::of(pp.cov, npos_, &meter_);
    pc.reach = pp.upper();
    pool.ids.try_emplace(hash_key(lang_.canonical_key(pc.c)), uint32_t(pool.items.size()));
    pool.items.push_back(std::move(pc));
  }

  // Recursive clauses valid as clause 1 or 2 join the pool. Positives a clause can add to any
  // program are among those its body without the recursive call covers (its reach). When that
  // is none, no specialisation of the clause adds any either: it is not extended (m.closed).
  // `lazy` (a partial level, whose clauses are not extended): the reach is found when a program
  // needs it (most are never tried). `maybe_known`: the level was built partially before.
  void add_rec(Pool& pool, Node& m, bool lazy, bool maybe_known) {
    if (!lang_.is_recursive(m.c)) return;
    const uint32_t* known = maybe_known ? pool.ids.find(hash_key(lang_.canonical_key(m.c))) : nullptr;
    if (known) {
      // Added by a partial level, now generated whole.
      if (!lazy && reach(pool.items[size_t(*known)]).empty()) m.closed = true;
      return;
    }
    PoolClause pc;
    pc.valid1 = lang_.valid(m.c, 1);
    pc.valid2 = lang_.valid(m.c, 2);
    pc.c = m.c;
    pc.size = m.c.size();
    if (!pc.valid1 && !pc.valid2) {
      // An invalid clause is not tested for this (its body may leave inputs unbound and run
      // long); it stays open unless a test already showed its reach empty.
      if (!lazy) {
        auto it = reach_cache_.find(lang_.canonical_key(rest_of(m.c)));
        if (it != reach_cache_.end() && it->second.empty()) m.closed = true;
      }
      return;
    }
    if (!lazy && reach(pc).empty()) {
      m.closed = true;
      return;
    }
    pool.ids.try_emplace(hash_key(lang_.canonical_key(pc.c)), uint32_t(pool.items.size()));
    pool.items.push_back(std::move(pc));
  }

  /// Sets pc.gens: the pool ids of pc's immediate generalisations (one body literal fewer, the
  /// recursive call kept).
  void find_gens(Pool& pool, PoolClause& pc) {
    pc.gens_known = true;
    if (pc.c.body.size() < 2) return;
    for (size_t i = 0; i < pc.c.body.size(); ++i) {
      if (lang_.preds[pc.c.body[i].pred].is_head) continue;
      const uint32_t* g = pool.ids.find(hash_key(lang_.canonical_key(lang_.without(pc.c, i))));
      if (g) pc.gens.push_back(int(*g));
    }
  }

  /// A recursive clause without its recursive call.
  Clause rest_of(const Clause& c) const {
    size_t ri = 0;
    for (size_t i = 0; i < c.body.size(); ++i)
      if (lang_.preds[c.body[i].pred].is_head) ri = i;
    return lang_.without(c, ri);
  }

  /// The reach of a pool's recursive clause (see add_rec), tested once per body.
  const ExSet& reach(PoolClause& pc) {
    if (pc.reach_known) return pc.reach;
    Clause rest = rest_of(pc.c);
    std::string rk = lang_.canonical_key(rest);
    auto it = reach_cache_.find(rk);
    if (it == reach_cache_.end()) {
      ++res_.stats.tested;
      tester_.load({&rest});
      Probe pp = probe(true, all_pos_);
      tester_.unload();
      it = reach_cache_.emplace(rk, pp.upper()).first;
    }
    pc.reach = it->second;
    pc.reach_known = true;
    return pc.reach;
  }

  /// The ids of the pool clauses of one size (pools grow by size).
  static std::pair<int, int> range(const Pool& p, int size) {
    auto lo = std::partition_point(p.items.begin(), p.items.end(), [&](const PoolClause& c) { return c.size < size; });
    auto hi = std::partition_point(lo, p.items.end(), [&](const PoolClause& c) { return c.size <= size; });
    return {int(lo - p.items.begin()), int(hi - p.items.begin())};
  }

  static uint64_t pair_key(int b, int r) { return (uint64_t(uint32_t(b)) << 32) | uint32_t(r); }

  /// Tests every recursive program of total size s not pruned.
  void recursive_programs(int s) {
    if (!useful_size(s)) return;
    grow_pool(bases_, false, s - 3);
    grow_pool(recs_, true, s - 2);
    if (stop_) return;
    if (cons_by_rec_.size() < recs_.items.size()) cons_by_rec_.resize(recs_.items.size());
    if (cons_by_base_.size() < bases_.items.size()) cons_by_base_.resize(bases_.items.size());
    // Small base clauses first: base cases are usually the simple ones, and a program found ends
    // the sweep of its size.
    for (int rs = s - 2; rs >= 3; --rs) {
      int bs = s - rs;
      auto [b0, b1] = range(bases_, bs);
      auto [r0, r1] = range(recs_, rs);
      for (int b = b0; b < b1; ++b)
        for (int r = r0; r < r1; ++r) {
          if (limited() || !useful_size(s)) return;
          if (recs_.items[r].valid1) check_pair(b, r);
        }
    }
    if (task_.bias.max_clauses >= 3) triples(s);
  }

  void check_pair(int b, int r) {
    uint64_t key = pair_key(b, r);
    if (pairs_.contains(key)) return;
    reach(recs_.items[size_t(r)]);
    if (!recs_.items[size_t(r)].gens_known) find_gens(recs_, recs_.items[size_t(r)]);
    const PoolClause& B = bases_.items[b];
    const PoolClause& R = recs_.items[r];
    PairState st;
    // What the recursive clause may add lies among the positives its body reaches.
    bool useful = !R.reach.each_while([&](uint32_t i) { return B.pc.contains(i); });
    if (!useful) {
      pairs_.try_emplace(key, kClosedPair);
      ++res_.stats.pruned_spec;
      return;
    }
    st.pu = unite(B.reach, R.reach);
    st.nu = all_neg_;
    // With no room for a third clause (SearchBounds::max_clauses), a pair is of use only as a
    // whole program: one that may cover every positive (nor may its specialisations, which
    // cover less) and calls SearchBounds::invented (a specialisation may call it).
    const bool complete_only = !opts_.noisy && bounds_.max_clauses == 2;
    if (complete_only) {
      if (st.pu.size() < npos_) {
        pairs_.try_emplace(key, kClosedPair);
        ++res_.stats.pruned_spec;
        return;
      }
      if (must_call_ >= 0 && !calls_required(B.c) && !calls_required(R.c)) return;
    }
    auto merge = [&](uint64_t k) {
      const uint32_t* it = pairs_.find(k);
      if (!it) return;
      if (*it == kClosedPair) {
        st.closed = true;
      } else {
        const PairState& o = open_pairs_[*it];
        st.pu = intersect(st.pu, o.pu);
        st.nu = intersect(st.nu, o.nu);
      }
    };
    for (int g : B.gens) merge(pair_key(g, r));
    for (int g : R.gens) merge(pair_key(b, g));
    if (st.closed) {
      ++res_.stats.pruned_spec;
      pairs_.try_emplace(key, kClosedPair);
      return;
    }
    ++res_.stats.tested;
    ++res_.stats.generated;
    tester_.load({&B.c, &R.c});
    // A pair of use only whole: the positives first, up to the first not entailed (then no
    // specialisation entails it either); when none fails, this complete probe is the positives'.
    Probe p0;
    if (complete_only) {
      p0 = probe(true, st.pu, [](uint32_t, Outcome o) { return o == Outcome::no; });
      if (!p0.no.empty()) {
        tester_.unload();
        pairs_.try_emplace(key, kClosedPair);
        ++res_.stats.constraints;
        return;
      }
    }
    // Negatives up to the first entailed, or the first cut off by the quick bound: a recursive
    // program that runs that long on one negative mostly does on all (increment(B,D),f(A,D,C)
    // with no base case reached), and the rest counts as cut off too (not covered unless the
    // program proves a positive its base does not; then settle() decides them with the full bound).
    Probe np = opts_.noisy ? probe(false, st.nu)
                           : probe(false, st.nu, [](uint32_t, Outcome o) { return o != Outcome::no; });
    bool consistent = np.cov.empty();
    const ExSet& bpc = B.pc;
    auto beyond = [&](uint32_t i) { return !bpc.contains(i); };
    // Positives (smallest first): all of them for a consistent program, unless one is cut off by
    // the quick bound before the program proved any its base does not (as with the negatives:
    // it then runs as long on the rest).
    bool added = false;
    Probe pp = complete_only ? std::move(p0)
               : opts_.noisy ? probe(true, st.pu)
               : consistent ? probe(true, st.pu, [&](uint32_t i, Outcome o) {
                   added |= o == Outcome::yes && beyond(i);
                   return o == Outcome::unknown && !added;
                 })
                            : probe(true, st.pu, [&](uint32_t i, Outcome o) { return o != Outcome::no && beyond(i); });
    // Examples cut off by the quick step bound are decided with the full one only for a program
    // that may be a candidate: one that proves, within the quick bound, a positive its base
    // clause does not (a program that loops on every example is not retested).
    bool quick_adds = std::any_of(pp.cov.begin(), pp.cov.end(), beyond);
    if (opts_.noisy ? quick_adds && weight(pp.cov, pos_w_) > B.size + R.size : consistent && quick_adds) {
      settle(np, false, !opts_.noisy);
      consistent = np.cov.empty();
      if (consistent || opts_.noisy) settle(pp, true);
    }
    tester_.unload();
    ExSet pup = pp.upper();
    bool adds = std::any_of(pp.cov.begin(), pp.cov.end(), beyond);
    bool may_add = !pup.each_while([&](uint32_t i) { return !beyond(i); });
    int size = B.size + R.size;
    if (consistent) {
      cons_by_rec_[size_t(r)].push_back(b);
      cons_by_base_[size_t(b)].push_back(r);
      if (!opts_.noisy) pair_cov_.emplace(key, ExSet::of(pp.cov, npos_, &meter_));
    }
    if (opts_.noisy) {
      if (may_add && weight(pp.cov, pos_w_) > size) add_unit({B.c, R.c}, pp.cov, np.cov, true);
      st.closed = consistent || !may_add || weight(pup, pos_w_) <= size + 1;
    } else if (consistent) {
      if (adds) add_unit({B.c, R.c}, pp.cov, {}, true);
      if (pp.cov.size() == npos_ && size < best_score_) {
        // A program on its own: the best of this size, and no other program of this size need
        // be tested.
        best_score_ = size;
        best_prog_ = {B.c, R.c};
      }
      st.closed = true;
    } else {
      st.closed = !may_add;
    }
    ++res_.stats.constraints;
    if (st.closed) {
      pairs_.try_emplace(key, kClosedPair);
      return;
    }
    st.pu = std::move(pup);
    st.nu = np.upper();
    pairs_.try_emplace(key, uint32_t(open_pairs_.size()));
    open_pairs_.push_back(std::move(st));
  }

  /// A three-clause program adds nothing to the consistent pair `pair` when every positive it
  /// may cover, `poss`, is among the pair's: a positive is proved by one of its clauses, whose
  /// body without the recursive call must hold for it (bases: their coverage; recursive clauses:
  /// their reach), and the pair is smaller and entails no more negatives.
  bool adds_nothing_to(const ExSet& poss, uint64_t pair) const {
    auto it = pair_cov_.find(pair);
    return it != pair_cov_.end() && poss.each_while([&](uint32_t i) { return it->second.contains(i); });
  }

  // Three-clause programs built from consistent two-clause ones sharing a clause: two bases and a
  // recursive clause, or a base and two recursive clauses.
  void triples(int s) {
    // With no room for a fourth clause (SearchBounds::max_clauses; the combination counts
    // distinct clauses), a three-clause program joins no other unit that adds a positive: it is
    // of use only if it may cover every positive.
    const bool must_cover_all = !opts_.noisy && bounds_.max_clauses > 0 && bounds_.max_clauses <= 3;
    auto useless = [&](const ExSet& poss, uint64_t p1, uint64_t p2, std::initializer_list<const Clause*> prog) {
      bool calls = must_call_ < 0;
      for (const Clause* c : prog) calls = calls || calls_required(*c);
      if ((must_cover_all && (poss.size() < npos_ || !calls)) || adds_nothing_to(poss, p1) || adds_nothing_to(poss, p2)) {
        ++res_.stats.pruned_spec;
        return true;
      }
      return false;
    };
    for (size_t r = 0; r < cons_by_rec_.size(); ++r) {
      const auto& bs = cons_by_rec_[r];
      for (size_t i = 0; i < bs.size(); ++i)
        for (size_t j = i + 1; j < bs.size(); ++j) {
          const PoolClause& B1 = bases_.items[size_t(bs[i])];
          const PoolClause& B2 = bases_.items[size_t(bs[j])];
          const PoolClause& R = recs_.items[r];
          if (B1.size + B2.size + R.size != s) continue;
          if (limited()) return;
          if (!opts_.noisy && useless(unite(unite(B1.reach, B2.reach), R.reach), pair_key(bs[i], int(r)), pair_key(bs[j], int(r)),
                                        {&B1.c, &B2.c, &R.c}))
            continue;
          test_program({&B1.c, &B2.c, &R.c}, must_cover_all);
        }
    }
    for (size_t b = 0; b < cons_by_base_.size(); ++b) {
      const auto& rs = cons_by_base_[b];
      for (size_t i = 0; i < rs.size(); ++i)
        for (size_t j = i + 1; j < rs.size(); ++j) {
          const PoolClause& B = bases_.items[b];
          const PoolClause* R1 = &recs_.items[size_t(rs[i])];
          const PoolClause* R2 = &recs_.items[size_t(rs[j])];
          if (B.size + R1->size + R2->size != s) continue;
          if (R1->size > R2->size) std::swap(R1, R2);
          // Clause indices follow size order; equal sizes may take either order.
          bool ok = (R1->valid1 && R2->valid2) || (R1->size == R2->size && R2->valid1 && R1->valid2);
          if (!ok) continue;
          if (limited()) return;
          if (!opts_.noisy && useless(unite(B.reach, unite(R1->reach, R2->reach)), pair_key(int(b), rs[i]), pair_key(int(b), rs[j]),
                                        {&B.c, &R1->c, &R2->c}))
            continue;
          test_program({&B.c, &R1->c, &R2->c}, must_cover_all);
        }
    }
  }

  /// Tests a program of three clauses whole and keeps it as a unit. `complete_only`: it is of use
  /// only if it covers every positive (see triples()), so the positives go first, up to the first
  /// one not entailed.
  void test_program(const std::vector<const Clause*>& prog, bool complete_only = false) {
    std::vector<std::string> ks;
    for (const Clause* c : prog) ks.push_back(lang_.canonical_key(*c) + (lang_.is_recursive(*c) ? "r" : "n"));
    std::sort(ks.begin(), ks.end());
    std::string key;
    for (auto& k : ks) key += k + "|";
    if (!tried_programs_.insert(key).second) return;
    ++res_.stats.tested;
    ++res_.stats.generated;
    tester_.load(prog);
    Probe pp;
    complete_only = complete_only && !opts_.noisy;
    if (complete_only) {
      pp = probe(true, all_pos_, [](uint32_t, Outcome o) { return o == Outcome::no; });
      if (!pp.no.empty()) {
        tester_.unload();
        return;
      }
    }
    Probe np = opts_.noisy ? probe(false, all_neg_) : probe(false, all_neg_, first_covered);
    if (!opts_.noisy && !np.cov.empty()) {
      tester_.unload();
      return;
    }
    if (!complete_only) pp = probe(true, all_pos_);
    if (!pp.cov.empty()) {  // as in check_pair: only a possible candidate is retested
      settle(np, false, !opts_.noisy);
      if (!opts_.noisy && !np.cov.empty()) {
        tester_.unload();
        return;
      }
      settle(pp, true);
    }
    tester_.unload();
    int size = 0;
    std::vector<Clause> cl;
    for (const Clause* c : prog) {
      size += c->size();
      cl.push_back(*c);
    }
    if (pp.cov.empty()) return;
    if (opts_.noisy && weight(pp.cov, pos_w_) <= size) return;
    add_unit(std::move(cl), pp.cov, np.cov, true);
  }

  // ---- the result ----

  /// No program covers every positive: the consistent units that together cover the most
  /// positives, and among those the smallest (as Popper reports its best program at a limit).
  /// Each positive weighs more than every unit together, so that min_mdl maximises coverage
  /// first; the units are consistent, so a selection covers a negative only by a recursive
  /// program's new base cases, which accept() rejects. Its work is bounded (kCombineWork), so the
  /// result is deterministic and the time the limit left is not exceeded by much.
  std::vector<Clause> best_partial(bool* covers_all) {
    std::vector<CoverItem> items;
    double total = 1;
    for (const Unit& u : units_) {
      items.push_back({u.pos, u.neg, u.size});
      total += u.size;
    }
    std::vector<double> pw(npos_, total), nw(nneg_, total * (npos_ + 1));
    AcceptFn acc = [this](const std::vector<int>& sel) { return accept(sel); };
    CombineResult r = min_mdl(items, pw, nw, total * (npos_ + 1), acc, nullptr, kCombineWork);
    if (!r.found) return {};
    *covers_all = r.cost < total;  // each uncovered positive costs `total`, the units' sizes less
    return program_of(r.items, nullptr);
  }

  void finish(bool complete) {
    finishing_ = true;
    tester_.clear_deadline();
    res_.complete_search = complete;
    res_.limit = limit_;
    std::vector<Clause> prog = best_prog_;
    if (!opts_.noisy && prog.empty() && npos_ > 0 && !units_.empty()) {
      bool covers_all = false;
      prog = best_partial(&covers_all);
      // Units found after the last combination (the limit came first) may cover every positive
      // together: that is a program, not proved the smallest.
      res_.partial = !prog.empty() && !covers_all;
    }
    std::stable_sort(prog.begin(), prog.end(), [&](const Clause& a, const Clause& b) {
      bool ra = lang_.is_recursive(a), rb = lang_.is_recursive(b);
      if (ra != rb) return !ra;
      return a.size() < b.size();
    });
    res_.found = (!prog.empty() && !res_.partial) || (npos_ == 0 && !opts_.noisy);
    int size = 0;
    for (const Clause& c : prog) {
      size += c.size();
      res_.clauses.push_back(tester_.clause_ast(c, false));
      res_.program.push_back(tester_.clause_text(c));
    }
    res_.size = size;
    // The final confusion matrix, from the program tested whole.
    std::vector<const Clause*> ptrs;
    for (const Clause& c : prog) ptrs.push_back(&c);
    tester_.load(ptrs);
    Probe pp = probe(true, all_pos_);
    Probe np = probe(false, all_neg_);
    settle(pp, true);
    settle(np, false);
    tester_.unload();
    res_.train.tp = pp.cov.size();
    res_.train.fn = npos_ - pp.cov.size();
    res_.train.fp = np.cov.size();
    res_.train.tn = nneg_ - np.cov.size();
    res_.weighted_fn = total_pos_w_ - weight(pp.cov, pos_w_);
    res_.weighted_fp = weight(np.cov, neg_w_);
    res_.score = opts_.noisy ? res_.weighted_fn + res_.weighted_fp + size : size;
    res_.stats.t_total = seconds_since(t0_);
  }
};

}  // namespace

LearnResult run_search(const Task& task, const LearnOptions& opts, const SearchBounds& bounds) {
  return Search(task, opts, bounds).run();
}

}  // namespace strata::ilp::detail
