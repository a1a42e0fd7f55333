// Formula: hash-consed Boolean circuits (see strata/prob/formula.hpp).
#include "strata/prob/formula.hpp"

#include <algorithm>
#include <stdexcept>

namespace strata::prob {

namespace {

constexpr uint64_t kMul1 = 0x9E3779B97F4A7C15ull;
constexpr uint64_t kMul2 = 0xC2B2AE3D27D4EB4Full;

inline uint64_t mix(uint64_t h, uint64_t v) {
  h ^= v + kMul1 + (h << 6) + (h >> 2);
  return h * kMul2;
}

}  // namespace

Formula::Formula(uint32_t num_vars) : num_vars_(num_vars) {
  kind_ = {static_cast<uint8_t>(Kind::False), static_cast<uint8_t>(Kind::True)};
  arg_ = {0, 0};
  nkids_ = {0, 0};
  table_.assign(64, 0);
}

std::span<const Formula::Node> Formula::children(Node n) const {
  switch (kind(n)) {
    case Kind::Not: return std::span<const Node>(&arg_[n], 1);
    case Kind::And:
    case Kind::Or: return std::span<const Node>(kids_.data() + arg_[n], nkids_[n]);
    default: return {};
  }
}

size_t Formula::hash_of(Kind k, uint32_t arg, std::span<const Node> kids) const {
  uint64_t h = mix(static_cast<uint64_t>(k) + 1, arg);
  for (Node c : kids) h = mix(h, c);
  return static_cast<size_t>(h ^ (h >> 31));
}

bool Formula::same(Node n, Kind k, uint32_t arg, std::span<const Node> kids) const {
  if (kind(n) != k) return false;
  if (k == Kind::And || k == Kind::Or) {
    if (nkids_[n] != kids.size()) return false;
    return std::equal(kids.begin(), kids.end(), kids_.begin() + arg_[n]);
  }
  return arg_[n] == arg;
}

void Formula::grow_table() {
  std::vector<uint32_t> old;
  old.swap(table_);
  table_.assign(old.size() * 2, 0);
  const size_t mask = table_.size() - 1;
  for (uint32_t slot : old) {
    if (slot == 0) continue;
    const Node n = slot - 1;
    const Kind k = kind(n);
    const bool gate = k == Kind::And || k == Kind::Or;
    size_t i = hash_of(k, gate ? 0 : arg_[n], gate ? children(n) : std::span<const Node>()) & mask;
    while (table_[i] != 0) i = (i + 1) & mask;
    table_[i] = slot;
  }
}

// Returns the node (k, arg, kids), creating it if needed. For And/Or `arg` is ignored (0).
Formula::Node Formula::intern(Kind k, uint32_t arg, std::span<const Node> kids) {
  const bool gate = k == Kind::And || k == Kind::Or;
  if (gate) arg = 0;
  const std::span<const Node> key = gate ? kids : std::span<const Node>();
  const size_t mask = table_.size() - 1;
  size_t i = hash_of(k, arg, key) & mask;
  while (table_[i] != 0) {
    if (same(table_[i] - 1, k, arg, key)) return table_[i] - 1;
    i = (i + 1) & mask;
  }
  if (kind_.size() >= 0xFFFFFFF0u) throw std::length_error("strata::prob::Formula: too many nodes");
  const Node n = static_cast<Node>(kind_.size());
  kind_.push_back(static_cast<uint8_t>(k));
  if (gate) {
    arg_.push_back(static_cast<uint32_t>(kids_.size()));
    nkids_.push_back(static_cast<uint32_t>(kids.size()));
    kids_.insert(kids_.end(), kids.begin(), kids.end());
  } else {
    arg_.push_back(arg);
    nkids_.push_back(0);
  }
  table_[i] = n + 1;
  if (++table_used_ * 2 > table_.size()) grow_table();
  return n;
}

Formula::Node Formula::var(Var v) {
  if (v >= num_vars_) num_vars_ = v + 1;
  if (v >= var_node_.size()) var_node_.resize(static_cast<size_t>(v) + 1, 0);
  if (var_node_[v] == 0) var_node_[v] = intern(Kind::Var, v, {});
  return var_node_[v];
}

Formula::Node Formula::negate(Node a) {
  if (a >= size()) throw std::out_of_range("strata::prob::Formula::negate: no such node");
  switch (kind(a)) {
    case Kind::False: return kTrue;
    case Kind::True: return kFalse;
    case Kind::Not: return arg_[a];
    default: return intern(Kind::Not, a, {});
  }
}

Formula::Node Formula::make_gate(Kind k, std::span<const Node> xs) {
  const Node absorbing = k == Kind::And ? kFalse : kTrue;
  const Node neutral = k == Kind::And ? kTrue : kFalse;
  if (++stamp_gen_ == 0) {
    std::fill(stamp_.begin(), stamp_.end(), 0);
    stamp_gen_ = 1;
  }
  if (stamp_.size() < size()) stamp_.resize(size(), 0);
  scratch_.clear();
  for (Node c : xs) {
    if (c >= size()) throw std::out_of_range("strata::prob::Formula: no such node");
    if (c == absorbing) return absorbing;
    if (c == neutral || stamp_[c] == stamp_gen_) continue;
    stamp_[c] = stamp_gen_;
    scratch_.push_back(c);
  }
  // Complementary children (a and ~a): only the existing Not nodes need checking.
  for (Node c : scratch_)
    if (kind(c) == Kind::Not && stamp_[arg_[c]] == stamp_gen_) return absorbing;
  if (scratch_.empty()) return neutral;
  if (scratch_.size() == 1) return scratch_[0];
  return intern(k, 0, scratch_);
}

Formula::Node Formula::conj(std::span<const Node> xs) { return make_gate(Kind::And, xs); }
Formula::Node Formula::disj(std::span<const Node> xs) { return make_gate(Kind::Or, xs); }

Formula::Node Formula::iff(Node a, Node b) {
  const Node na = negate(a), nb = negate(b);
  return disj({conj({a, b}), conj({na, nb})});
}

Formula::Node Formula::exclusive_or(Node a, Node b) {
  const Node na = negate(a), nb = negate(b);
  return disj({conj({a, nb}), conj({na, b})});
}

Formula::Node Formula::ite(Node c, Node t, Node e) {
  const Node nc = negate(c);
  return disj({conj({c, t}), conj({nc, e})});
}

Formula::Node Formula::clause(std::span<const Lit> lits) {
  std::vector<Node> xs;
  xs.reserve(lits.size());
  for (Lit l : lits) xs.push_back(lit(l));
  return disj(xs);
}

Formula::Node Formula::cnf(const std::vector<std::vector<Lit>>& clauses) {
  std::vector<Node> cs;
  cs.reserve(clauses.size());
  for (const auto& c : clauses) cs.push_back(clause(c));
  return conj(cs);
}

namespace {
std::vector<Var> distinct(std::span<const Var> vars) {
  std::vector<Var> out;
  out.reserve(vars.size());
  std::vector<Var> sorted(vars.begin(), vars.end());
  std::sort(sorted.begin(), sorted.end());
  std::vector<bool> seen(sorted.size(), false);
  for (Var v : vars) {
    const size_t i = static_cast<size_t>(std::lower_bound(sorted.begin(), sorted.end(), v) - sorted.begin());
    if (!seen[i]) {
      seen[i] = true;
      out.push_back(v);
    }
  }
  return out;
}
}  // namespace

// none_i = "none of v_i..v_k-1", amo_i = "at most one of v_i..v_k-1":
//   amo_i = (v_i & none_i+1) | (~v_i & amo_i+1),  none_i = ~v_i & none_i+1.
Formula::Node Formula::at_most_one(std::span<const Var> vars_in) {
  const std::vector<Var> vars = distinct(vars_in);
  Node none = kTrue, amo = kTrue;
  for (size_t i = vars.size(); i-- > 0;) {
    const Node x = var(vars[i]), nx = negate(x);
    amo = disj({conj({x, none}), conj({nx, amo})});
    none = conj({nx, none});
  }
  return amo;
}

// eo_i = (v_i & none_i+1) | (~v_i & eo_i+1), eo_k = false.
Formula::Node Formula::exactly_one(std::span<const Var> vars_in) {
  const std::vector<Var> vars = distinct(vars_in);
  Node none = kTrue, eo = kFalse;
  for (size_t i = vars.size(); i-- > 0;) {
    const Node x = var(vars[i]), nx = negate(x);
    eo = disj({conj({x, none}), conj({nx, eo})});
    none = conj({nx, none});
  }
  return eo;
}

bool Formula::evaluate(Node root, const std::vector<bool>& assignment) const {
  if (root >= size()) throw std::out_of_range("strata::prob::Formula::evaluate: no such node");
  std::vector<uint8_t> val(static_cast<size_t>(root) + 1, 0);
  for (Node n = 0; n <= root; ++n) {
    switch (kind(n)) {
      case Kind::False: val[n] = 0; break;
      case Kind::True: val[n] = 1; break;
      case Kind::Var: val[n] = arg_[n] < assignment.size() && assignment[arg_[n]]; break;
      case Kind::Not: val[n] = !val[arg_[n]]; break;
      case Kind::And: {
        uint8_t v = 1;
        for (Node c : children(n)) v &= val[c];
        val[n] = v;
        break;
      }
      case Kind::Or: {
        uint8_t v = 0;
        for (Node c : children(n)) v |= val[c];
        val[n] = v;
        break;
      }
    }
  }
  return val[root] != 0;
}

// Writes the expression of `n`, printing named gates (other than `n` itself when `top`) by
// name. Iterative: an explicit stack of (node, next child).
void Formula::write_expr(std::string& out, Node n, const std::vector<uint8_t>& named, bool top) const {
  struct Item {
    Node node;
    uint32_t next;
    bool paren;
  };
  std::vector<Item> stack;
  auto atomic = [&](Node x, bool is_top) {
    const Kind k = kind(x);
    if (k == Kind::False) { out += "false"; return true; }
    if (k == Kind::True) { out += "true"; return true; }
    if (k == Kind::Var) { out += 'x'; out += std::to_string(arg_[x]); return true; }
    if (named[x] && !is_top) { out += 'n'; out += std::to_string(x); return true; }
    return false;
  };
  if (atomic(n, top)) return;
  stack.push_back({n, 0, false});
  while (!stack.empty()) {
    Item& it = stack.back();
    const Node x = it.node;
    const Kind k = kind(x);
    if (k == Kind::Not) {
      if (it.next == 0) {
        it.next = 1;
        out += '~';
        const Node c = arg_[x];
        if (!atomic(c, false)) stack.push_back({c, 0, true});
      } else {
        stack.pop_back();
      }
      continue;
    }
    // And / Or
    const uint32_t count = nkids_[x];
    if (it.next == 0 && it.paren) out += '(';
    if (it.next < count) {
      if (it.next > 0) out += k == Kind::And ? " & " : " | ";
      const Node c = kids_[arg_[x] + it.next];
      ++it.next;
      if (!atomic(c, false)) stack.push_back({c, 0, true});  // `it` may dangle after this
    } else {
      if (it.paren) out += ')';
      stack.pop_back();
    }
  }
}

std::string Formula::to_string(Node root) const { return to_string(std::span<const Node>(&root, 1)); }

std::string Formula::to_string(std::span<const Node> roots) const {
  Node top = 0;
  for (Node r : roots) {
    if (r >= size()) throw std::out_of_range("strata::prob::Formula::to_string: no such node");
    top = std::max(top, r);
  }
  // Count the uses of each gate in the reachable part (parents have larger ids than children).
  std::vector<uint32_t> uses(roots.empty() ? 0 : static_cast<size_t>(top) + 1, 0);
  std::vector<uint8_t> reach(uses.size(), 0);
  for (Node r : roots) reach[r] = 1;
  for (size_t i = uses.size(); i-- > 0;) {
    if (!reach[i]) continue;
    for (Node c : children(static_cast<Node>(i))) {
      reach[c] = 1;
      ++uses[c];
    }
  }
  std::vector<uint8_t> named(uses.size(), 0);
  for (size_t i = 0; i < uses.size(); ++i) {
    const Kind k = kind(static_cast<Node>(i));
    named[i] = reach[i] && uses[i] > 1 && (k == Kind::And || k == Kind::Or || k == Kind::Not);
  }
  std::string out;
  for (size_t i = 0; i < uses.size(); ++i) {
    if (!named[i]) continue;
    out += 'n';
    out += std::to_string(i);
    out += " = ";
    write_expr(out, static_cast<Node>(i), named, true);
    out += '\n';
  }
  if (roots.size() == 1) {
    write_expr(out, roots[0], named, false);
    out += '\n';
  } else {
    for (size_t i = 0; i < roots.size(); ++i) {
      out += "root";
      out += std::to_string(i);
      out += " = ";
      write_expr(out, roots[i], named, false);
      out += '\n';
    }
  }
  return out;
}

}  // namespace strata::prob
