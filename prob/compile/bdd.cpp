// BddManager: node store, unique tables, computed table, the iterative apply engine and
// garbage collection (see strata/prob/bdd.hpp).
#include <algorithm>
#include <bit>
#include <cassert>

#include "bdd_internal.hpp"
#include "node_map.hpp"
#include "strata/prob/bdd.hpp"

namespace strata::prob {

using namespace detail;

// --- construction ---------------------------------------------------------------------------

BddManager::BddManager(uint32_t num_vars, BddOptions options) {
  if (!options.order.empty()) {
    if (options.order.size() != num_vars)
      throw std::invalid_argument("strata::prob::BddManager: order must list every variable once");
    std::vector<uint8_t> seen(num_vars, 0);
    for (Var v : options.order) {
      if (v >= num_vars || seen[v])
        throw std::invalid_argument("strata::prob::BddManager: order is not a permutation of the variables");
      seen[v] = 1;
    }
    var_at_ = std::move(options.order);
  } else {
    var_at_.resize(num_vars);
    for (uint32_t i = 0; i < num_vars; ++i) var_at_[i] = i;
  }
  level_of_.resize(num_vars);
  for (uint32_t l = 0; l < num_vars; ++l) level_of_[var_at_[l]] = l;
  subtables_.resize(num_vars);
  for (Subtable& st : subtables_) {
    st.buckets.assign(kInitialBuckets, kNil);
    st.shift = 64 - std::countr_zero(kInitialBuckets);
  }

  nodes_.push_back(Node{kTermLevel, kTrue, kTrue, kNil});
  refs_.push_back(0);
  free_head_ = kNil;
  node_limit_ = std::clamp<size_t>(options.node_limit, 1, kMaxNodes);
  gc_min_ = std::max<size_t>(options.gc_threshold, 1);
  gc_threshold_ = std::min(gc_min_, node_limit_);
  max_cache_log2_ = std::clamp<unsigned>(options.max_cache_log2, kInitialCacheLog2, 30);
  auto_reorder_ = options.auto_reorder;
  reorder_min_ = std::max<size_t>(options.reorder_threshold, 1);
  reorder_threshold_ = reorder_min_;
  max_growth_ = std::max(1.0, options.max_growth);
  resize_cache(kInitialCacheLog2);
}

BddManager::~BddManager() = default;

Var BddManager::new_var() {
  const Var v = num_vars();
  level_of_.push_back(v);
  var_at_.push_back(v);
  subtables_.emplace_back();
  subtables_.back().buckets.assign(kInitialBuckets, kNil);
  subtables_.back().shift = 64 - std::countr_zero(kInitialBuckets);
  return v;
}

void BddManager::set_deadline(std::chrono::steady_clock::time_point t) {
  has_deadline_ = true;
  deadline_ = t;
  const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(t - std::chrono::steady_clock::now());
  deadline_ms_ = left.count() > 0 ? static_cast<uint64_t>(left.count()) : 0;
}

void BddManager::clear_deadline() { has_deadline_ = false; }

void BddManager::check_deadline() {
  if (has_deadline_ && std::chrono::steady_clock::now() > deadline_) throw LimitExceeded("time", "strata::prob: time limit exceeded (the deadline of " + std::to_string(deadline_ms_) + " ms passed)", deadline_ms_);
}

BddManager::Stats BddManager::stats() const {
  Stats s;
  s.num_vars = num_vars();
  s.live_nodes = live_;
  s.peak_live_nodes = peak_;
  s.node_capacity = nodes_.size();
  s.gc_runs = gc_runs_;
  s.gc_freed = gc_freed_;
  s.cache_entries = cache_.size();
  s.cache_lookups = lookups_;
  s.cache_hits = hits_;
  s.steps = steps_;
  s.reorderings = reorderings_;
  s.swaps = swaps_;
  return s;
}

// --- nodes and unique tables ----------------------------------------------------------------

uint32_t BddManager::alloc() {
  if (live_ >= gc_threshold_ && !reordering_) {
    collect();
    const size_t slack = std::max<size_t>(1, node_limit_ / 16);
    if (live_ + slack > node_limit_) throw LimitExceeded("nodes", "strata::prob: node limit exceeded (" + std::to_string(node_limit_) + " live BDD nodes)", node_limit_);
    gc_threshold_ = std::min(node_limit_, std::max(gc_min_, 2 * live_));
  }
  uint32_t i;
  if (free_head_ != kNil) {
    i = free_head_;
    free_head_ = nodes_[i].next;
  } else {
    i = static_cast<uint32_t>(nodes_.size());
    nodes_.push_back(Node{kFreeLevel, 0, 0, kNil});
    refs_.push_back(0);
  }
  ++live_;
  peak_ = std::max(peak_, live_);
  if (live_ > cache_.size() && cache_log2_ < max_cache_log2_) resize_cache(cache_log2_ + 1);
  return i;
}

void BddManager::grow_subtable(Subtable& st) {
  const size_t n = st.buckets.size() * 2;
  std::vector<uint32_t> b(n, kNil);
  const uint32_t shift = st.shift - 1;
  for (uint32_t head : st.buckets) {
    for (uint32_t i = head; i != kNil;) {
      const uint32_t next = nodes_[i].next;
      const size_t k = hash_pair(nodes_[i].hi, nodes_[i].lo) >> shift;
      nodes_[i].next = b[k];
      b[k] = i;
      i = next;
    }
  }
  st.buckets.swap(b);
  st.shift = shift;
}

uint32_t BddManager::make(uint32_t lvl, uint32_t hi, uint32_t lo) {
  if (hi == lo) return hi;
  const uint32_t comp = hi & 1;
  hi ^= comp;
  lo ^= comp;
  {
    const Subtable& st = subtables_[lvl];
    const size_t k = hash_pair(hi, lo) >> st.shift;
    for (uint32_t i = st.buckets[k]; i != kNil; i = nodes_[i].next)
      if (nodes_[i].hi == hi && nodes_[i].lo == lo) return (i << 1) | comp;
  }
  const uint32_t i = alloc();  // may collect garbage: chains change, recompute the bucket
  Subtable& st = subtables_[lvl];
  const size_t k = hash_pair(hi, lo) >> st.shift;
  nodes_[i] = Node{lvl, hi, lo, st.buckets[k]};
  st.buckets[k] = i;
  if (++st.count > st.buckets.size()) grow_subtable(st);
  return (i << 1) | comp;
}

// --- computed table -------------------------------------------------------------------------

void BddManager::resize_cache(unsigned log2) {
  std::vector<CacheEntry> old;
  old.swap(cache_);
  cache_.assign(size_t{1} << log2, CacheEntry{kNil, kNil, kNil, kNil});
  cache_log2_ = log2;
  for (const CacheEntry& e : old)
    if (e.f != kNil) cache_[hash_triple(e.f, e.g, e.h) >> (64 - cache_log2_)] = e;
}

void BddManager::clear_cache() {
  std::fill(cache_.begin(), cache_.end(), CacheEntry{kNil, kNil, kNil, kNil});
}

inline bool BddManager::cache_lookup(uint32_t f, uint32_t g, uint32_t h, uint32_t& r) {
  ++lookups_;
  const CacheEntry& e = cache_[hash_triple(f, g, h) >> (64 - cache_log2_)];
  if (e.f == f && e.g == g && e.h == h) {
    ++hits_;
    r = e.r;
    return true;
  }
  return false;
}

inline void BddManager::cache_insert(uint32_t f, uint32_t g, uint32_t h, uint32_t r) {
  cache_[hash_triple(f, g, h) >> (64 - cache_log2_)] = CacheEntry{f, g, h, r};
}

// --- the apply engine -----------------------------------------------------------------------
//
// Every pending operation is a Frame on frames_ (an explicit stack: no recursion). A frame in
// state 0 normalises its operands and either has its result at once (terminal case or cache
// hit) or records the splitting level and pushes the frames of its cofactors, which write
// their results into the frame's rhi / rlo slots; state 2 then makes the node. Children whose
// result is immediate (quick()) get no frame at all. Existential quantification computes the
// then-cofactor first (state 1) to stop early on true, and combines the cofactors with one
// more AND frame (state 3). Operands and partial results live in the frames, which the
// garbage collector treats as roots, so a collection inside make() is safe.

namespace {

// Results that need neither a frame nor the cache.
inline bool quick(uint8_t op, uint32_t f, uint32_t g, uint32_t h, uint32_t& r) {
  switch (op) {
    case kAnd:
      if (f == g) { r = f; return true; }
      if (f == (g ^ 1) || f == kFalse || g == kFalse) { r = kFalse; return true; }
      if (f == kTrue) { r = g; return true; }
      if (g == kTrue) { r = f; return true; }
      return false;
    case kXor:
      if (f == g) { r = kFalse; return true; }
      if (f == (g ^ 1)) { r = kTrue; return true; }
      if (f <= 1) { r = g ^ f ^ 1; return true; }  // xor(true, g) = ~g, xor(false, g) = g
      if (g <= 1) { r = f ^ g ^ 1; return true; }
      return false;
    case kIte:
      if (f == kTrue || g == h) { r = g; return true; }
      if (f == kFalse) { r = h; return true; }
      return false;
    default:  // kExists, kRestrict: g is a cube
      if (f <= 1 || g == kTrue) { r = f; return true; }
      return false;
  }
}

}  // namespace

// Recursive fast paths for the two most frequent operations. Same normalisation and cache
// keys as the engine; partial results are kept on pending_ so that a collection inside make()
// sees them; at depth kMaxRecursion the rest of the subproblem is handed to run().
uint32_t BddManager::and_rec(uint32_t f, uint32_t g, unsigned depth) {
  if (f == g) return f;
  if (f == (g ^ 1)) return kFalse;
  if (f > g) std::swap(f, g);
  if (f == kTrue) return g;
  if (f == kFalse) return kFalse;
  uint32_t r;
  if (cache_lookup(f, g, tag(kAnd), r)) return r;
  if (depth >= kMaxRecursion) return run(kAnd, f, g, 0);
  if ((++steps_ & kDeadlineMask) == 0) check_deadline();
  const Node nf = nodes_[f >> 1], ng = nodes_[g >> 1];  // copies: make() may reallocate nodes_
  const uint32_t lvl = std::min(nf.level, ng.level);
  const uint32_t cf = f & 1, cg = g & 1;
  const uint32_t f1 = nf.level == lvl ? nf.hi ^ cf : f, f0 = nf.level == lvl ? nf.lo ^ cf : f;
  const uint32_t g1 = ng.level == lvl ? ng.hi ^ cg : g, g0 = ng.level == lvl ? ng.lo ^ cg : g;
  // Immediate cofactor results are resolved here, without a call.
  uint32_t t, e;
  if (!quick(kAnd, f1, g1, 0, t)) t = and_rec(f1, g1, depth + 1);
  pending_.push_back(t);
  if (!quick(kAnd, f0, g0, 0, e)) e = and_rec(f0, g0, depth + 1);
  pending_.push_back(e);
  r = make(lvl, t, e);
  pending_.resize(pending_.size() - 2);
  cache_insert(f, g, tag(kAnd), r);
  return r;
}

uint32_t BddManager::xor_rec(uint32_t f, uint32_t g, unsigned depth) {
  const uint32_t neg = (f ^ g) & 1;
  f &= ~1u;
  g &= ~1u;
  if (f == g) return kFalse ^ neg;
  if (f > g) std::swap(f, g);
  if (f == kTrue) return g ^ 1 ^ neg;
  uint32_t r;
  if (cache_lookup(f, g, tag(kXor), r)) return r ^ neg;
  if (depth >= kMaxRecursion) return run(kXor, f, g, 0) ^ neg;
  if ((++steps_ & kDeadlineMask) == 0) check_deadline();
  const Node nf = nodes_[f >> 1], ng = nodes_[g >> 1];
  const uint32_t lvl = std::min(nf.level, ng.level);
  const uint32_t f1 = nf.level == lvl ? nf.hi : f, f0 = nf.level == lvl ? nf.lo : f;
  const uint32_t g1 = ng.level == lvl ? ng.hi : g, g0 = ng.level == lvl ? ng.lo : g;
  uint32_t t, e;
  if (!quick(kXor, f1, g1, 0, t)) t = xor_rec(f1, g1, depth + 1);
  pending_.push_back(t);
  if (!quick(kXor, f0, g0, 0, e)) e = xor_rec(f0, g0, depth + 1);
  pending_.push_back(e);
  r = make(lvl, t, e);
  pending_.resize(pending_.size() - 2);
  cache_insert(f, g, tag(kXor), r);
  return r ^ neg;
}

uint32_t BddManager::run(uint8_t op, uint32_t f, uint32_t g, uint32_t h) {
  uint32_t r;
  if (quick(op, f, g, h, r)) return r;
  const size_t base = frames_.size();
  frames_.push_back(Frame{f, g, h, 0, kNil, kNil, kNil, op, 0, 0, 0});
  try {
    while (frames_.size() > base) {
      if ((++steps_ & kDeadlineMask) == 0) check_deadline();
      const auto top = static_cast<uint32_t>(frames_.size() - 1);
      Frame& fr = frames_[top];
      switch (fr.state) {
        case 0:
          if (begin(fr, r)) break;  // terminal case or cache hit: nothing to insert
          if (fr.op == kExists) {
            fr.state = 1;
            push_child(top, true);
          } else {
            fr.state = 2;
            push_child(top, false);
            push_child(top, true);  // on top: the then-cofactor is computed first
          }
          continue;
        case 1:  // kExists, then-cofactor known
          if (fr.rhi == kTrue && level(fr.g) == fr.level) {
            r = kTrue;
            cache_insert(fr.f, fr.g, fr.h, r);
            break;
          }
          fr.state = 2;
          push_child(top, false);
          continue;
        case 2:
          if (fr.op == kExists && level(fr.g) == fr.level) {
            // Quantified level: rhi | rlo = ~(~rhi & ~rlo), by one more frame writing to rhi.
            fr.state = 3;
            const uint32_t a = fr.rhi ^ 1, b = fr.rlo ^ 1;
            if (quick(kAnd, a, b, 0, r)) {
              fr.rhi = r ^ 1;
            } else {
              frames_.push_back(Frame{a, b, 0, 0, kNil, kNil, top, kAnd, 0, 1, 0});
            }
            continue;
          }
          r = make(fr.level, fr.rhi, fr.rlo);  // may collect garbage; frames_ is not resized
          cache_insert(fr.f, fr.g, fr.h, r);
          break;
        case 3:
          r = fr.rhi;
          cache_insert(fr.f, fr.g, fr.h, r);
          break;
        default:
          assert(false);
          break;
      }
      // Deliver r to the parent (or as the result) and retire the frame.
      const Frame& done = frames_[top];
      r ^= done.neg;
      const uint32_t parent = done.parent;
      const bool lo_slot = done.slot != 0;
      frames_.pop_back();
      if (parent == kNil) root_result_ = r;
      else (lo_slot ? frames_[parent].rlo : frames_[parent].rhi) = r;
    }
  } catch (...) {
    frames_.resize(base);
    throw;
  }
  return root_result_;
}

bool BddManager::begin(Frame& fr, uint32_t& r) {
  for (;;) {
    switch (fr.op) {
      case kAnd: {
        uint32_t f = fr.f, g = fr.g;
        if (f == g) { r = f; return true; }
        if (f == (g ^ 1)) { r = kFalse; return true; }
        if (f > g) std::swap(f, g);
        if (f == kTrue) { r = g; return true; }
        if (f == kFalse) { r = kFalse; return true; }
        fr.f = f;
        fr.g = g;
        fr.h = tag(kAnd);
        if (cache_lookup(f, g, fr.h, r)) return true;
        fr.level = std::min(level(f), level(g));
        return false;
      }
      case kXor: {
        uint32_t f = fr.f, g = fr.g;
        fr.neg ^= static_cast<uint8_t>((f ^ g) & 1);
        f &= ~1u;
        g &= ~1u;
        if (f == g) { r = kFalse; return true; }
        if (f > g) std::swap(f, g);
        if (f == kTrue) { r = g ^ 1; return true; }
        fr.f = f;
        fr.g = g;
        fr.h = tag(kXor);
        if (cache_lookup(f, g, fr.h, r)) return true;
        fr.level = std::min(level(f), level(g));
        return false;
      }
      case kIte: {
        uint32_t f = fr.f, g = fr.g, h = fr.h;
        if (f == kTrue) { r = g; return true; }
        if (f == kFalse) { r = h; return true; }
        if (g == f) g = kTrue;
        else if (g == (f ^ 1)) g = kFalse;
        if (h == f) h = kFalse;
        else if (h == (f ^ 1)) h = kTrue;
        if (g == h) { r = g; return true; }
        if (g == kTrue && h == kFalse) { r = f; return true; }
        if (g == kFalse && h == kTrue) { r = f ^ 1; return true; }
        // Two constant-free cases reduce to AND (OR through De Morgan), one to XOR.
        // (fields are updated one by one: parent and slot must survive the dispatch)
        auto to = [&fr](uint8_t op, uint32_t a, uint32_t b, uint8_t flip) {
          fr.op = op;
          fr.f = a;
          fr.g = b;
          fr.neg ^= flip;
        };
        if (g == kTrue) { to(kAnd, f ^ 1, h ^ 1, 1); continue; }
        if (g == kFalse) { to(kAnd, f ^ 1, h, 0); continue; }
        if (h == kFalse) { to(kAnd, f, g, 0); continue; }
        if (h == kTrue) { to(kAnd, f, g ^ 1, 1); continue; }
        if (g == (h ^ 1)) { to(kXor, f, h, 0); continue; }
        if (f & 1) {  // ite(~f, g, h) = ite(f, h, g)
          f ^= 1;
          std::swap(g, h);
        }
        if (g & 1) {  // ite(f, ~g, ~h) = ~ite(f, g, h)
          g ^= 1;
          h ^= 1;
          fr.neg ^= 1;
        }
        fr.f = f;
        fr.g = g;
        fr.h = h;
        if (cache_lookup(f, g, h, r)) return true;
        fr.level = std::min({level(f), level(g), level(h)});
        return false;
      }
      case kExists: {
        const uint32_t f = fr.f;
        uint32_t cube = fr.g;  // a positive cube: a regular chain of then-edges
        if (f <= 1) { r = f; return true; }
        const uint32_t lf = level(f);
        while (level(cube) < lf) cube = nodes_[cube >> 1].hi;
        if (cube == kTrue) { r = f; return true; }
        fr.g = cube;
        fr.h = tag(kExists);
        if (cache_lookup(f, cube, fr.h, r)) return true;
        fr.level = lf;
        return false;
      }
      case kRestrict: {
        uint32_t f = fr.f, c = fr.g;  // c: a cube of literals
        uint32_t lf;
        for (;;) {
          fr.neg ^= static_cast<uint8_t>(f & 1);
          f &= ~1u;
          if (f == kTrue || c == kTrue) { r = f; return true; }
          lf = level(f);
          // Skip the cube's variables above f, then fix f's top variable if the cube has it.
          uint32_t lc = level(c);
          while (lc < lf) {
            const Node& n = nodes_[c >> 1];
            const uint32_t hi = n.hi ^ (c & 1), lo = n.lo ^ (c & 1);
            c = hi == kFalse ? lo : hi;
            lc = level(c);
          }
          if (c == kTrue) { r = f; return true; }
          if (lc != lf) break;
          const Node& n = nodes_[c >> 1];
          const uint32_t chi = n.hi ^ (c & 1), clo = n.lo ^ (c & 1);
          const Node& fn = nodes_[f >> 1];
          if (chi == kFalse) {
            f = fn.lo;
            c = clo;
          } else {
            f = fn.hi;
            c = chi;
          }
        }
        fr.f = f;
        fr.g = c;
        fr.h = tag(kRestrict);
        if (cache_lookup(f, c, fr.h, r)) return true;
        fr.level = lf;
        return false;
      }
      default:
        assert(false);
        r = kFalse;
        return true;
    }
  }
}

// Pushes the frame computing the then- (high) or else-cofactor of frames_[parent] at its
// level, or stores the result right away when it is immediate.
void BddManager::push_child(uint32_t parent, bool high) {
  const Frame& fr = frames_[parent];
  const uint32_t lvl = fr.level;
  auto cof = [&](uint32_t e) -> uint32_t {
    const Node& n = nodes_[e >> 1];
    if (n.level != lvl) return e;
    return (high ? n.hi : n.lo) ^ (e & 1);
  };
  const uint8_t op = fr.op;
  uint32_t f = cof(fr.f), g = fr.g, h = fr.h;
  switch (op) {
    case kAnd:
    case kXor: g = cof(g); break;
    case kIte:
      g = cof(g);
      h = cof(h);
      break;
    case kExists:
      if (level(g) == lvl) g = nodes_[g >> 1].hi;  // the cube's rest (a regular chain)
      break;
    default:  // kRestrict: the cube is unchanged below the levels it fixes
      break;
  }
  uint32_t r;
  if (quick(op, f, g, h, r)) {
    (high ? frames_[parent].rhi : frames_[parent].rlo) = r;
    return;
  }
  frames_.push_back(Frame{f, g, h, 0, kNil, kNil, parent, op, 0, 0, static_cast<uint8_t>(high ? 0 : 1)});
}

// --- garbage collection ---------------------------------------------------------------------

void BddManager::collect() {
  std::vector<uint8_t> mark(nodes_.size(), 0);
  std::vector<uint32_t> stack;
  mark[0] = 1;
  auto push = [&](uint32_t e) {
    if (e < kTagBase && !mark[e >> 1]) stack.push_back(e >> 1);
  };
  for (size_t i = 1; i < nodes_.size(); ++i)
    if (refs_[i] > 0 && nodes_[i].level != kFreeLevel) push(static_cast<uint32_t>(i) << 1);
  for (const Frame& fr : frames_)
    for (uint32_t e : {fr.f, fr.g, fr.h, fr.rhi, fr.rlo}) push(e);
  for (uint32_t e : pending_) push(e);
  while (!stack.empty()) {
    const uint32_t i = stack.back();
    stack.pop_back();
    if (mark[i]) continue;
    mark[i] = 1;
    push(nodes_[i].hi);
    push(nodes_[i].lo);
  }
  size_t freed = 0;
  for (Subtable& st : subtables_) {
    for (uint32_t& head : st.buckets) {
      uint32_t* link = &head;
      while (*link != kNil) {
        const uint32_t i = *link;
        if (mark[i]) {
          link = &nodes_[i].next;
          continue;
        }
        *link = nodes_[i].next;
        nodes_[i].level = kFreeLevel;
        nodes_[i].next = free_head_;
        free_head_ = i;
        --st.count;
        ++freed;
      }
    }
  }
  live_ -= freed;
  gc_freed_ += freed;
  ++gc_runs_;
  if (freed > 0) {
    for (CacheEntry& e : cache_) {
      if (e.f == kNil) continue;
      if (!mark[e.f >> 1] || !mark[e.g >> 1] || (e.h < kTagBase && !mark[e.h >> 1]) || !mark[e.r >> 1]) e.f = kNil;
    }
  }
}

void BddManager::collect_garbage() {
  collect();
  gc_threshold_ = std::min(node_limit_, std::max(gc_min_, 2 * live_));
}

// --- public operations ----------------------------------------------------------------------

Bdd Bdd::operator~() const {
  mgr();
  return Bdd(m_, e_ ^ 1);
}
Bdd Bdd::operator&(const Bdd& o) const { return mgr().apply_and(*this, o); }
Bdd Bdd::operator|(const Bdd& o) const { return ~mgr().apply_and(~*this, ~o); }
Bdd Bdd::operator^(const Bdd& o) const { return mgr().apply_xor(*this, o); }

BddManager& Bdd::mgr() const {
  if (!m_) throw std::invalid_argument("strata::prob::Bdd: null handle");
  return *m_;
}

Var Bdd::var() const {
  const BddManager& m = mgr();
  if (e_ <= 1) throw std::logic_error("strata::prob::Bdd::var: constant function");
  return m.var_at_[m.level(e_)];
}

Bdd Bdd::high() const {
  const BddManager& m = mgr();
  if (e_ <= 1) throw std::logic_error("strata::prob::Bdd::high: constant function");
  return Bdd(m_, m.nodes_[e_ >> 1].hi ^ (e_ & 1));
}

Bdd Bdd::low() const {
  const BddManager& m = mgr();
  if (e_ <= 1) throw std::logic_error("strata::prob::Bdd::low: constant function");
  return Bdd(m_, m.nodes_[e_ >> 1].lo ^ (e_ & 1));
}

Bdd Bdd::restrict(Var v, bool value) const {
  const Lit l{v, value};
  return mgr().restrict(*this, std::span<const Lit>(&l, 1));
}

bool Bdd::eval(const std::vector<bool>& assignment) const {
  const BddManager& m = mgr();
  uint32_t e = e_;
  while (e > 1) {
    const auto& n = m.nodes_[e >> 1];
    const Var v = m.var_at_[n.level];
    const bool x = v < assignment.size() && assignment[v];
    e = (x ? n.hi : n.lo) ^ (e & 1);
  }
  return e == kTrue;
}

size_t Bdd::node_count() const { return mgr().node_count(std::span<const Bdd>(this, 1)); }

std::vector<Var> Bdd::support() const {
  const BddManager& m = mgr();
  std::vector<uint32_t> nodes;
  const uint32_t root = e_;
  m.reachable(std::span<const uint32_t>(&root, 1), nodes);
  std::vector<uint8_t> seen(m.num_vars(), 0);
  for (uint32_t i : nodes)
    if (i != 0) seen[m.nodes_[i].level] = 1;
  std::vector<Var> out;
  for (uint32_t l = 0; l < seen.size(); ++l)
    if (seen[l]) out.push_back(m.var_at_[l]);
  return out;
}

std::string Bdd::to_dot() const { return mgr().to_dot(std::span<const Bdd>(this, 1)); }

void BddManager::check(const Bdd& f) const {
  if (f.m_ != this) throw std::invalid_argument(f.m_ ? "strata::prob::BddManager: handle of another manager"
                                                     : "strata::prob::BddManager: null handle");
}

void BddManager::check(const Bdd& f, const Bdd& g) const {
  check(f);
  check(g);
}

Bdd BddManager::apply_and(const Bdd& f, const Bdd& g) {
  check(f, g);
  try {
    return wrap(and_rec(f.e_, g.e_, 0));
  } catch (...) {
    pending_.clear();
    throw;
  }
}

Bdd BddManager::apply_xor(const Bdd& f, const Bdd& g) {
  check(f, g);
  try {
    return wrap(xor_rec(f.e_, g.e_, 0));
  } catch (...) {
    pending_.clear();
    throw;
  }
}

Bdd BddManager::ite(const Bdd& f, const Bdd& g, const Bdd& h) {
  check(f, g);
  check(h);
  return wrap(run(kIte, f.e_, g.e_, h.e_));
}

Bdd BddManager::var(Var v) {
  if (v >= num_vars()) throw std::out_of_range("strata::prob::BddManager::var: no such variable");
  return wrap(make(level_of_[v], kTrue, kFalse));
}

Bdd BddManager::literal(Lit l) {
  Bdd x = var(l.var);
  return l.positive ? x : ~x;
}

Bdd BddManager::cube(std::span<const Lit> lits) {
  std::vector<Lit> sorted(lits.begin(), lits.end());
  for (const Lit& l : sorted)
    if (l.var >= num_vars()) throw std::out_of_range("strata::prob::BddManager::cube: no such variable");
  // Bottom-up in level order: each conjunction adds one node on top.
  std::sort(sorted.begin(), sorted.end(), [&](Lit a, Lit b) { return level_of_[a.var] > level_of_[b.var]; });
  Bdd r = bdd_true();
  for (const Lit& l : sorted) r = literal(l) & r;
  return r;
}

Bdd BddManager::clause(std::span<const Lit> lits) {
  std::vector<Lit> neg;
  neg.reserve(lits.size());
  for (const Lit& l : lits) neg.push_back(~l);
  return ~cube(neg);
}

namespace {
std::vector<Var> distinct_by_level_desc(std::span<const Var> vars, const std::vector<uint32_t>& level_of) {
  std::vector<Var> v(vars.begin(), vars.end());
  for (Var x : v)
    if (x >= level_of.size()) throw std::out_of_range("strata::prob::BddManager: no such variable");
  std::sort(v.begin(), v.end(), [&](Var a, Var b) { return level_of[a] > level_of[b]; });
  v.erase(std::unique(v.begin(), v.end()), v.end());
  return v;
}
}  // namespace

Bdd BddManager::at_most_one(std::span<const Var> vars) {
  Bdd none = bdd_true(), amo = bdd_true();
  for (Var v : distinct_by_level_desc(vars, level_of_)) {
    const Bdd x = var(v);
    amo = ite(x, none, amo);
    none = ~x & none;
  }
  return amo;
}

Bdd BddManager::exactly_one(std::span<const Var> vars) {
  Bdd none = bdd_true(), eo = bdd_false();
  for (Var v : distinct_by_level_desc(vars, level_of_)) {
    const Bdd x = var(v);
    eo = ite(x, none, eo);
    none = ~x & none;
  }
  return eo;
}

Bdd BddManager::conj(std::span<const Bdd> fs) {
  for (const Bdd& f : fs) check(f);
  if (fs.empty()) return bdd_true();
  std::vector<Bdd> cur(fs.begin(), fs.end()), next;
  while (cur.size() > 1) {
    next.clear();
    for (size_t i = 0; i < cur.size(); i += 2) {
      next.push_back(i + 1 < cur.size() ? cur[i] & cur[i + 1] : cur[i]);
      if (next.back().is_false()) return bdd_false();
    }
    cur.swap(next);
  }
  return cur[0];
}

Bdd BddManager::disj(std::span<const Bdd> fs) {
  std::vector<Bdd> neg;
  neg.reserve(fs.size());
  for (const Bdd& f : fs) neg.push_back(~f);
  return ~conj(neg);
}

Bdd BddManager::exists(const Bdd& f, std::span<const Var> vars) {
  check(f);
  std::vector<Lit> lits;
  lits.reserve(vars.size());
  for (Var v : vars) lits.push_back(Lit::pos(v));
  const Bdd c = cube(lits);  // a regular chain of then-edges
  return wrap(run(kExists, f.e_, c.e_, 0));
}

Bdd BddManager::forall(const Bdd& f, std::span<const Var> vars) { return ~exists(~f, vars); }

Bdd BddManager::restrict(const Bdd& f, std::span<const Lit> assignment) {
  check(f);
  std::vector<Lit> sorted(assignment.begin(), assignment.end());
  std::sort(sorted.begin(), sorted.end(), [](Lit a, Lit b) { return a.var < b.var; });
  for (size_t i = 1; i < sorted.size(); ++i)
    if (sorted[i].var == sorted[i - 1].var && sorted[i].positive != sorted[i - 1].positive)
      throw std::invalid_argument("strata::prob::BddManager::restrict: contradictory literals");
  const Bdd c = cube(assignment);
  return wrap(run(kRestrict, f.e_, c.e_, 0));
}

// --- traversal ------------------------------------------------------------------------------

// Node indices reachable from the root edges (terminal included), each once.
void BddManager::reachable(std::span<const uint32_t> roots, std::vector<uint32_t>& out) const {
  out.clear();
  detail::NodeMap seen;  // sized to the reach, not to the manager
  std::vector<uint32_t> stack;
  for (uint32_t e : roots) stack.push_back(e >> 1);
  while (!stack.empty()) {
    const uint32_t i = stack.back();
    stack.pop_back();
    if (!seen.insert(i)) continue;
    out.push_back(i);
    if (i != 0) {
      stack.push_back(nodes_[i].lo >> 1);
      stack.push_back(nodes_[i].hi >> 1);
    }
  }
}

size_t BddManager::node_count(std::span<const Bdd> roots) const {
  std::vector<uint32_t> edges;
  for (const Bdd& r : roots) {
    check(r);
    edges.push_back(r.e_);
  }
  std::vector<uint32_t> nodes;
  reachable(edges, nodes);
  return nodes.size();
}

std::string BddManager::to_dot(std::span<const Bdd> roots, const std::function<std::string(Var)>& name) const {
  std::vector<uint32_t> edges;
  for (const Bdd& r : roots) {
    check(r);
    edges.push_back(r.e_);
  }
  std::vector<uint32_t> nodes;
  reachable(edges, nodes);
  std::sort(nodes.begin(), nodes.end(), [&](uint32_t a, uint32_t b) {
    return nodes_[a].level != nodes_[b].level ? nodes_[a].level < nodes_[b].level : a < b;
  });
  auto escape = [](const std::string& s) {
    std::string o;
    for (char c : s) {
      if (c == '"' || c == '\\') o += '\\';
      o += c;
    }
    return o;
  };
  auto label = [&](Var v) { return name ? name(v) : "x" + std::to_string(v); };
  auto edge_attrs = [](bool dashed, bool comp) {
    std::string a;
    if (dashed) a += "style=dashed";
    if (comp) a += std::string(a.empty() ? "" : ",") + "arrowhead=odot";
    return a.empty() ? std::string() : " [" + a + "]";
  };
  std::string out = "digraph bdd {\n  node [shape=circle];\n";
  for (size_t i = 0; i < edges.size(); ++i) {
    out += "  r" + std::to_string(i) + " [shape=plaintext,label=\"f" + std::to_string(i) + "\"];\n";
    out += "  r" + std::to_string(i) + " -> n" + std::to_string(edges[i] >> 1) + edge_attrs(false, edges[i] & 1) + ";\n";
  }
  uint32_t prev_level = kNil;
  bool open_rank = false;
  for (uint32_t i : nodes) {
    const Node& n = nodes_[i];
    if (n.level != prev_level) {
      if (open_rank) out += "  }\n";
      out += "  { rank=same;\n";
      open_rank = true;
      prev_level = n.level;
    }
    if (i == 0) {
      out += "    n0 [shape=box,label=\"1\"];\n";
    } else {
      out += "    n" + std::to_string(i) + " [label=\"" + escape(label(var_at_[n.level])) + "\"];\n";
    }
  }
  if (open_rank) out += "  }\n";
  for (uint32_t i : nodes) {
    if (i == 0) continue;
    const Node& n = nodes_[i];
    out += "  n" + std::to_string(i) + " -> n" + std::to_string(n.hi >> 1) + ";\n";
    out += "  n" + std::to_string(i) + " -> n" + std::to_string(n.lo >> 1) + edge_attrs(true, n.lo & 1) + ";\n";
  }
  out += "}\n";
  return out;
}

std::string BddManager::verify() const {
  auto fail = [](const std::string& what, size_t i) { return what + " (node " + std::to_string(i) + ")"; };
  if (nodes_.empty() || nodes_[0].level != kTermLevel) return "terminal missing";
  if (refs_.size() != nodes_.size()) return "reference-count vector out of sync";
  size_t in_tables = 0;
  std::vector<uint8_t> listed(nodes_.size(), 0);
  for (uint32_t l = 0; l < subtables_.size(); ++l) {
    const Subtable& st = subtables_[l];
    if ((size_t{1} << (64 - st.shift)) != st.buckets.size()) return "subtable shift/size mismatch at level " + std::to_string(l);
    size_t count = 0;
    for (size_t b = 0; b < st.buckets.size(); ++b) {
      for (uint32_t i = st.buckets[b]; i != kNil; i = nodes_[i].next) {
        if (i == 0 || i >= nodes_.size()) return "bad chain link at level " + std::to_string(l);
        if (listed[i]) return fail("node listed twice", i);
        listed[i] = 1;
        const Node& n = nodes_[i];
        if (n.level != l) return fail("node in the subtable of another level", i);
        if (n.hi & 1) return fail("complemented then-edge", i);
        if (n.hi == n.lo) return fail("redundant node", i);
        if ((hash_pair(n.hi, n.lo) >> st.shift) != b) return fail("node in the wrong bucket", i);
        for (uint32_t c : {n.hi, n.lo}) {
          const uint32_t ci = c >> 1;
          if (ci >= nodes_.size() || nodes_[ci].level == kFreeLevel) return fail("child is a free slot", i);
          if (ci != 0 && nodes_[ci].level <= l) return fail("child not below its parent", i);
        }
        for (uint32_t j = nodes_[i].next; j != kNil; j = nodes_[j].next)
          if (nodes_[j].hi == n.hi && nodes_[j].lo == n.lo) return fail("duplicate node", i);
        ++count;
      }
    }
    if (count != st.count) return "subtable count mismatch at level " + std::to_string(l);
    in_tables += count;
  }
  if (in_tables != live_) return "live-node count mismatch";
  size_t free_count = 0;
  for (uint32_t i = free_head_; i != kNil; i = nodes_[i].next) {
    if (nodes_[i].level != kFreeLevel) return fail("free-list slot in use", i);
    if (++free_count > nodes_.size()) return "free list has a cycle";
  }
  if (free_count + live_ + 1 != nodes_.size()) return "slots lost (neither free nor live)";
  for (size_t i = 1; i < nodes_.size(); ++i)
    if (nodes_[i].level == kFreeLevel && refs_[i] != 0) return fail("handle on a free slot", i);
  if (!frames_.empty() || !pending_.empty()) return "engine stacks not empty";
  return "";
}

}  // namespace strata::prob
