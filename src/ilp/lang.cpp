#include "lang.hpp"

#include <algorithm>
#include <numeric>
#include <unordered_set>

namespace strata::ilp::detail {

namespace {

bool holds(Compare op, int64_t a, int64_t b) {
  switch (op) {
    case Compare::eq: return a == b;
    case Compare::ne: return a != b;
    case Compare::lt: return a < b;
    case Compare::le: return a <= b;
    case Compare::gt: return a > b;
    case Compare::ge: return a >= b;
  }
  return false;
}

}  // namespace

bool CountRule::rejects(int64_t count) const { return holds(op, count, value); }

bool CountRule::dead(int64_t count) const {
  switch (op) {
    case Compare::ne: return count > value;
    case Compare::gt: return count > value;
    case Compare::ge: return count >= value;
    default: return false;
  }
}

Lang::Lang(const Bias& b) : bias_(&b) {
  auto type_id = [&](const std::string& t) -> int16_t {
    for (size_t i = 0; i < type_names.size(); ++i)
      if (type_names[i] == t) return int16_t(i);
    type_names.push_back(t);
    return int16_t(type_names.size() - 1);
  };
  auto compile = [&](const PredSpec& s, bool is_head) {
    if (s.arity > kMaxArity)
      throw BiasError("error: " + s.name + "/" + std::to_string(s.arity) + ": strata supports arities up to " +
                      std::to_string(kMaxArity));
    LPred p;
    p.name = s.name;
    p.arity = s.arity;
    p.is_head = is_head;
    p.type.fill(-1);
    for (int i = 0; i < s.arity && !s.types.empty(); ++i) p.type[i] = type_id(s.types[i]);
    p.has_dirs = !s.directions.empty();
    for (int i = 0; i < s.arity && p.has_dirs; ++i)
      if (s.directions[i] == Direction::in) p.in_mask |= 1u << i;
    return p;
  };
  head = compile(b.head, true);
  head_arity = b.head.arity;
  for (const PredSpec& s : b.body) preds.push_back(compile(s, false));
  if (preds.size() > 60000) throw BiasError("error: too many body predicates");
  if (b.recursion) {
    rec_pred = int(preds.size());
    preds.push_back(head);
  }
  max_vars = std::min(b.max_vars, kMaxVars);
  max_body = b.max_body;
  datalog = !b.non_datalog;
  singletons_ok = b.allow_singletons;
  for (const PredSpec& s : b.body) any_dirs |= !s.directions.empty();
  for (const CountConstraint& cc : b.count_constraints) {
    CountRule r;
    r.op = cc.op;
    r.value = cc.value;
    if (cc.of == CountConstraint::Of::vars_of_type) {
      r.id = type_id(cc.name);
      type_counts.push_back(r);
    } else {
      r.id = -1;
      for (size_t i = 0; i < preds.size(); ++i)
        if (preds[i].name == cc.name && !preds[i].is_head) r.id = int(i);
      if (r.id >= 0) pred_counts.push_back(r);
      else if (r.rejects(0)) pred_counts.push_back(r);  // a predicate that never occurs: count stays 0
    }
  }
}

VarInfo Lang::info(const Clause& c) const {
  VarInfo vi;
  vi.type.fill(-1);
  for (int i = 0; i < head_arity; ++i) {
    vi.type[i] = head.type[i];
    if (!head.has_dirs || ((head.in_mask >> i) & 1)) vi.bound |= 1u << i;
  }
  if (!any_dirs) vi.bound = ~0u;
  for (const Lit& l : c.body) {
    const LPred& p = preds[l.pred];
    if (p.is_head) ++vi.rec_lits;
    for (int i = 0; i < l.arity; ++i) {
      int x = l.v[i];
      ++vi.occ[x];
      vi.bound |= 1u << x;
      if (p.type[i] >= 0) vi.type[x] = p.type[i];
    }
  }
  return vi;
}

bool Lang::is_recursive(const Clause& c) const {
  for (const Lit& l : c.body)
    if (preds[l.pred].is_head) return true;
  return false;
}

bool Lang::rec_call_allowed(const Lit& l) const {
  // The call must differ from the head: some argument is not the head's own variable in place.
  bool differs = false;
  for (int i = 0; i < l.arity; ++i)
    if (l.v[i] >= head_arity) differs = true;
  if (!differs) return false;
  // No left recursion (as Popper, for heads with one or two inputs): the call's inputs may not
  // all be the head's inputs.
  if (head.has_dirs) {
    int nin = __builtin_popcount(head.in_mask);
    if (nin == 1 || nin == 2) {
      bool all_head_inputs = true;
      for (int i = 0; i < l.arity; ++i)
        if ((head.in_mask >> i) & 1) {
          int x = l.v[i];
          if (x >= head_arity || !((head.in_mask >> x) & 1)) all_head_inputs = false;
        }
      if (all_head_inputs) return false;
    }
  }
  return true;
}

bool Lang::literal_allowed(const Lit& l, int clause_index) const {
  const LPred& p = preds[l.pred];
  for (const LiteralBan& ban : bias_->literal_bans) {
    if (ban.clause >= 0 && ban.clause != clause_index) continue;
    if (!ban.pred.empty() && ban.pred != p.name) continue;
    if (ban.arity >= 0 && ban.arity != p.arity) continue;
    return false;
  }
  if (bias_->bad_literal) {
    std::vector<int> vars(l.v.begin(), l.v.begin() + l.arity);
    if (bias_->bad_literal(p.name, vars)) return false;
  }
  return true;
}

bool Lang::dead(const Clause& c, int /*clause_index*/) const {
  if (!type_counts.empty()) {
    VarInfo vi = info(c);
    for (const CountRule& r : type_counts) {
      int64_t n = 0;
      for (int x = 0; x < c.nvars; ++x) n += vi.type[x] == r.id;
      if (r.dead(n)) return true;
    }
  }
  for (const CountRule& r : pred_counts) {
    int64_t n = 0;
    for (const Lit& l : c.body) n += l.pred == r.id;
    if (r.dead(n)) return true;
  }
  return false;
}

bool Lang::valid(const Clause& c, int clause_index) const {
  if (c.body.empty()) return false;
  VarInfo vi = info(c);
  if (vi.rec_lits > 0 && c.body.size() < 2) return false;
  for (int x = 0; x < head_arity; ++x)
    if (datalog && vi.occ[x] == 0) return false;
  if (!singletons_ok)
    for (int x = head_arity; x < c.nvars; ++x)
      if (vi.occ[x] < 2) return false;
  for (int k : bias_->required_body_vars)
    if (k >= c.nvars || vi.occ[k] == 0) return false;
  // Head-connected: every body variable reaches a head variable through body literals.
  uint32_t conn = head_arity >= 32 ? ~0u : ((1u << head_arity) - 1);
  for (bool changed = true; changed;) {
    changed = false;
    for (const Lit& l : c.body) {
      uint32_t m = 0;
      for (int i = 0; i < l.arity; ++i) m |= 1u << l.v[i];
      if ((m & conn) && (m & ~conn)) {
        conn |= m;
        changed = true;
      }
    }
  }
  for (int x = head_arity; x < c.nvars; ++x)
    if (!((conn >> x) & 1)) return false;
  for (const CountRule& r : type_counts) {
    int64_t n = 0;
    for (int x = 0; x < c.nvars; ++x) n += vi.type[x] == r.id;
    if (r.rejects(n)) return false;
  }
  for (const CountRule& r : pred_counts) {
    int64_t n = 0;
    for (const Lit& l : c.body) n += l.pred == r.id;
    if (r.rejects(n)) return false;
  }
  for (const Lit& l : c.body)
    if (!literal_allowed(l, clause_index)) return false;
  return true;
}

void Lang::encode(const Clause& c, const std::array<uint8_t, kMaxVars>& map, std::string& out) const {
  std::array<Lit, 16> buf;  // (small: every Lit of it is initialised on each call)
  size_t n = c.body.size();
  std::vector<Lit> big;
  Lit* ls = buf.data();
  if (n > buf.size()) {
    big.resize(n);
    ls = big.data();
  }
  for (size_t i = 0; i < n; ++i) {
    ls[i] = c.body[i];
    for (int k = 0; k < ls[i].arity; ++k) ls[i].v[k] = map[ls[i].v[k]];
  }
  std::sort(ls, ls + n);
  out.clear();
  for (size_t i = 0; i < n; ++i) {
    out.push_back(char(ls[i].pred & 0xff));
    out.push_back(char(ls[i].pred >> 8));
    for (int k = 0; k < ls[i].arity; ++k) out.push_back(char(ls[i].v[k]));
  }
}

namespace {

inline uint64_t splitmix(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

}  // namespace

std::string Lang::canonical_key(const Clause& c) const {
  std::string k;
  canonical_key(c, k);
  return k;
}

void Lang::canonical_key(const Clause& c, std::string& best) const {
  const int h = head_arity, n = c.nvars;
  std::array<uint8_t, kMaxVars> map;
  for (int x = 0; x < kMaxVars; ++x) map[x] = uint8_t(x);
  if (n - h <= 1) {
    encode(c, map, best);
    return;
  }
  // Invariant signatures of the body-only variables: a multiset hash over their occurrences
  // (predicate, position, what the other arguments are), refined by the neighbours' signatures
  // while ties remain.
  std::array<uint64_t, kMaxVars> sig{}, next{};
  auto role = [&](int x, int self) -> uint64_t {
    if (x == self) return 0xfffffffeULL;
    if (x < h) return uint64_t(x) + 1;
    return sig[x] | 0x100000000ULL;
  };
  auto ties = [&]() {
    for (int a = h; a < n; ++a)
      for (int b = a + 1; b < n; ++b)
        if (sig[a] == sig[b]) return true;
    return false;
  };
  for (int round = 0; round < 3; ++round) {
    for (int x = h; x < n; ++x) next[x] = 0;
    for (const Lit& l : c.body) {
      for (int i = 0; i < l.arity; ++i) {
        int x = l.v[i];
        if (x < h) continue;
        uint64_t d = splitmix(uint64_t(l.pred) * 131 + uint64_t(i) + 1);
        for (int j = 0; j < l.arity; ++j) d = splitmix(d ^ role(l.v[j], x));
        next[x] += d;
      }
    }
    for (int x = h; x < n; ++x) sig[x] = next[x] ^ (round ? splitmix(sig[x]) : 0);
    if (!ties()) break;
  }
  std::array<int, kMaxVars> order;
  int nb = n - h;
  for (int i = 0; i < nb; ++i) order[i] = h + i;
  std::sort(order.begin(), order.begin() + nb, [&](int a, int b) { return sig[a] != sig[b] ? sig[a] < sig[b] : a < b; });
  // Groups of equal signature; try every order within groups (small in practice), keep the least.
  std::array<std::pair<int, int>, kMaxVars> groups;
  int ng = 0;
  size_t combos = 1;
  for (int i = 0; i < nb;) {
    int j = i;
    while (j < nb && sig[order[j]] == sig[order[i]]) ++j;
    groups[ng++] = {i, j};
    for (int k = 2; k <= j - i && combos <= 40320; ++k) combos *= size_t(k);
    i = j;
  }
  auto assign = [&](std::string& out) {
    for (int i = 0; i < nb; ++i) map[order[i]] = uint8_t(h + i);
    encode(c, map, out);
  };
  if (ng == nb || combos > 40320) {
    // No ties (or a pathologically symmetric clause: one fixed order, which may give variants
    // different keys — duplicate tests, never wrong results).
    assign(best);
    return;
  }
  best.clear();
  std::string cur;
  auto rec = [&](auto&& self, int g) -> void {
    if (g == ng) {
      assign(cur);
      if (best.empty() || cur < best) best = cur;
      return;
    }
    auto [b, e] = groups[g];
    std::sort(order.begin() + b, order.begin() + e);
    do {
      self(self, g + 1);
    } while (std::next_permutation(order.begin() + b, order.begin() + e));
  };
  rec(rec, 0);
}

Clause Lang::without(const Clause& c, size_t literal) const {
  Clause r;
  without(c, literal, r);
  return r;
}

void Lang::without(const Clause& c, size_t literal, Clause& r) const {
  r.body.clear();
  for (size_t i = 0; i < c.body.size(); ++i)
    if (i != literal) r.body.push_back(c.body[i]);
  std::array<int, kMaxVars> map;
  map.fill(-1);
  for (int x = 0; x < head_arity; ++x) map[x] = x;
  int next = head_arity;
  for (Lit& l : r.body)
    for (int i = 0; i < l.arity; ++i) {
      int& m = map[l.v[i]];
      if (m < 0) m = next++;
      l.v[i] = uint8_t(m);
    }
  r.nvars = uint8_t(next);
}

bool Lang::next_level(const std::vector<Clause>& level, int clause_index, bool allow_rec, std::vector<Clause>& next,
                      size_t max_clauses) const {
  next.clear();
  std::unordered_set<std::string> seen;
  std::string key;
  for (const Clause& c : level) {
    refine(c, clause_index, allow_rec, [&](const Lit& l) {
      Clause ch = c;
      ch.body.push_back(l);
      for (int i = 0; i < l.arity; ++i) ch.nvars = std::max<uint8_t>(ch.nvars, uint8_t(l.v[i] + 1));
      if (dead(ch, 0)) return;
      canonical_key(ch, key);
      if (!seen.insert(key).second) return;
      next.push_back(std::move(ch));
    });
    if (max_clauses && next.size() > max_clauses) return false;
  }
  return true;
}

std::vector<int> Lang::exec_order(const Clause& c, bool ground_head) const {
  std::vector<int> out;
  uint32_t bound = 0;
  for (int i = 0; i < head_arity; ++i)
    if (ground_head || !head.has_dirs || ((head.in_mask >> i) & 1)) bound |= 1u << i;
  std::vector<bool> done(c.body.size(), false);
  for (size_t step = 0; step < c.body.size(); ++step) {
    int best = -1, best_score = -1000;
    for (size_t i = 0; i < c.body.size(); ++i) {
      if (done[i]) continue;
      const Lit& l = c.body[i];
      const LPred& p = preds[l.pred];
      bool runnable = true;
      int nb = 0;
      for (int k = 0; k < l.arity; ++k) {
        bool b = (bound >> l.v[k]) & 1;
        nb += b;
        if (p.has_dirs && ((p.in_mask >> k) & 1) && !b) runnable = false;
      }
      if (!runnable) continue;
      int score = (p.is_head ? -500 : 0) + 10 * nb - (l.arity - nb);
      if (score > best_score) {
        best_score = score;
        best = int(i);
      }
    }
    if (best < 0)  // no literal has its inputs bound (cannot happen for generated clauses)
      for (size_t i = 0; i < c.body.size(); ++i)
        if (!done[i]) {
          best = int(i);
          break;
        }
    done[best] = true;
    out.push_back(best);
    const Lit& l = c.body[best];
    for (int k = 0; k < l.arity; ++k) bound |= 1u << l.v[k];
  }
  return out;
}

}  // namespace strata::ilp::detail
