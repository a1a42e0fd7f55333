// Approximate ProbLog inference over the relevant ground program, for programs whose exact
// compilation is too large: Monte Carlo sampling with a stated error, and anytime bounds.
#include <chrono>
#include <cmath>
#include <map>
#include <random>
#include <utility>

#include "strata/prob/compile.hpp"
#include "strata/prob/problog.hpp"
#include "strata/prob/wmc.hpp"

namespace strata::prob {

namespace {

using Clock = std::chrono::steady_clock;
using GLit = GroundProgram::Literal;

// The groups of choices: [begin, end) ranges of consecutive choices of one clause instance.
std::vector<std::pair<size_t, size_t>> choice_groups(const GroundProgram& g) {
  std::vector<std::pair<size_t, size_t>> out;
  for (size_t i = 0; i < g.choices.size();) {
    size_t k = 1;
    while (i + k < g.choices.size() && g.choices[i + k].group == g.choices[i].group) ++k;
    out.emplace_back(i, i + k);
    i += k;
  }
  return out;
}

std::vector<std::string> query_names(const GroundProgram& g) {
  std::vector<std::string> out;
  for (uint32_t q : g.queries) out.push_back(g.atoms[q]);
  for (uint32_t q : g.negated_queries) out.push_back("\\+" + g.atoms[q]);
  return out;
}

}  // namespace

std::pair<double, double> wilson_interval(double k, double n) {
  if (n <= 0) return {0, 1};
  const double z = 1.959963984540054, z2 = z * z;
  double ph = k / n;
  double den = 1 + z2 / n;
  double mid = (ph + z2 / (2 * n)) / den;
  double half = z * std::sqrt(ph * (1 - ph) / n + z2 / (4 * n * n)) / den;
  return {std::max(0.0, std::min(ph, mid - half)), std::min(1.0, std::max(ph, mid + half))};
}

ApproxReport sample(const GroundProgram& g, const SampleOptions& opts, const std::string& name) {
  if (opts.samples == 0) throw ProbLogError(name + ": error: sampling needs at least one sample");
  Components cs = atom_components(g, name);
  auto groups = choice_groups(g);
  std::mt19937_64 rng(opts.seed);
  auto uniform = [&] { return double(rng() >> 11) * 0x1.0p-53; };  // the same on every platform
  std::vector<char> taken(g.choices.size()), value(g.atoms.size());
  size_t nq = g.queries.size() + g.negated_queries.size();
  std::vector<uint64_t> hits(nq, 0);
  ApproxReport r;
  r.method = "sample";
  r.stopped_by = "samples";
  auto start = Clock::now();
  auto holds = [&](const std::vector<GLit>& body) {
    for (const GLit& l : body) {
      bool v = l.kind == GLit::Choice ? taken[l.index] : l.kind == GLit::Atom ? value[l.index] : !value[l.index];
      if (!v) return false;
    }
    return true;
  };
  for (uint64_t s = 0; s < opts.samples; ++s) {
    if (opts.timeout > 0 && (s & 255) == 0 && s > 0 &&
        std::chrono::duration<double>(Clock::now() - start).count() > opts.timeout) {
      r.stopped_by = "time";
      break;
    }
    for (auto [b, e] : groups) {
      double u = uniform(), acc = 0;
      for (size_t i = b; i < e; ++i) taken[i] = 0;
      for (size_t i = b; i < e; ++i) {
        acc += g.choices[i].p;
        if (u < acc) {
          taken[i] = 1;
          break;
        }
      }
    }
    for (size_t ci = 0; ci < cs.comps.size(); ++ci) {
      const auto& cc = cs.comps[ci];
      for (uint32_t a : cc) value[a] = 0;
      for (bool changed = true; changed;) {  // least fixpoint of the component in this world
        changed = false;
        for (uint32_t a : cc) {
          if (value[a]) continue;
          for (const auto& body : g.rules[a])
            if (holds(body)) {
              value[a] = 1;
              changed = true;
              break;
            }
        }
        if (!cs.cyclic[ci]) break;
      }
    }
    ++r.samples;
    bool ok = true;
    for (auto [a, v] : g.evidence) ok = ok && bool(value[a]) == v;
    if (!ok) continue;
    ++r.accepted;
    size_t k = 0;
    for (uint32_t q : g.queries) hits[k++] += value[q] ? 1 : 0;
    for (uint32_t q : g.negated_queries) hits[k++] += value[q] ? 0 : 1;
  }
  if (r.accepted == 0)
    throw ProbLogError(name + ": error: the evidence held in none of " + std::to_string(r.samples) +
                       " samples (it is impossible or too improbable to sample)");
  auto names = query_names(g);
  for (size_t k = 0; k < nq; ++k) {
    auto [lo, hi] = wilson_interval(double(hits[k]), double(r.accepted));
    r.results.push_back({names[k], double(hits[k]) / double(r.accepted), lo, hi});
  }
  return r;
}

namespace {

struct Timeout {};

// Depth-bounded unfolding of the ground program. Inside a recursive component derivations are
// unfolded for at most `depth` steps; a goal at the bound is false in the lower and true in the
// upper bound. Two modes:
//  - memoised (loop_check = false): the value of (atom, steps left) is shared, so a depth costs
//    a few BDD operations per atom; the lower bound is the depth-th fixpoint iterate from false,
//    the upper bound the iterate from true (sound, but it tends to the greatest fixpoint, which
//    may exceed the least on cycles);
//  - loop-checked: a goal that repeats an ancestor fails (every derivable atom has a loop-free
//    derivation, so no world is lost), which makes the upper bound tend to the least fixpoint,
//    at the price of an unfolding tree exponential in the depth.
// Atoms entered from another component are unfolded afresh (memoised by atom).
struct Unfolder {
  const GroundProgram& g;
  const Components& cs;
  BddManager& mgr;
  const std::vector<Bdd>& choice;
  uint32_t depth;
  bool loop_check;
  Clock::time_point deadline;
  bool cut = false;  // a goal was cut off by the depth bound
  uint64_t calls = 0;
  std::map<std::pair<uint32_t, uint32_t>, std::pair<Bdd, Bdd>> memo;
  std::vector<uint32_t> anc;

  std::pair<Bdd, Bdd> entry(uint32_t a) {
    auto key = std::make_pair(a, depth + 1);  // distinct from the keys of steps left
    auto it = memo.find(key);
    if (it != memo.end()) return it->second;
    std::vector<uint32_t> saved;
    saved.swap(anc);
    auto r = unfold(a, depth);
    anc.swap(saved);
    memo.emplace(key, r);
    return r;
  }

  std::pair<Bdd, Bdd> unfold(uint32_t a, uint32_t left) {
    if ((++calls & 1023) == 0 && Clock::now() > deadline) throw Timeout{};
    bool cyclic = cs.cyclic[size_t(cs.comp[a])];
    if (cyclic) {
      if (left == 0) {
        cut = true;
        return {mgr.bdd_false(), mgr.bdd_true()};
      }
      if (loop_check) {
        for (uint32_t x : anc)
          if (x == a) return {mgr.bdd_false(), mgr.bdd_false()};
        anc.push_back(a);
      } else {
        auto it = memo.find({a, left});
        if (it != memo.end()) return it->second;
      }
    }
    Bdd lo = mgr.bdd_false(), hi = mgr.bdd_false();
    for (const auto& body : g.rules[a]) {
      Bdd cl = mgr.bdd_true(), ch = mgr.bdd_true();
      for (const GLit& l : body) {
        if (l.kind == GLit::Choice) {
          cl &= choice[l.index];
          ch &= choice[l.index];
        } else {
          bool same = cs.comp[l.index] == cs.comp[a];
          auto [bl, bh] = same ? unfold(l.index, left - 1) : entry(l.index);
          if (l.kind == GLit::Atom) {
            cl &= bl;
            ch &= bh;
          } else {
            cl &= ~bh;
            ch &= ~bl;
          }
        }
        if (ch.is_false()) break;
      }
      lo |= cl;
      hi |= ch;
    }
    if (cyclic) {
      if (loop_check) anc.pop_back();
      else memo.emplace(std::make_pair(a, left), std::make_pair(lo, hi));
    }
    return {lo, hi};
  }
};

}  // namespace

ApproxReport bounds(const GroundProgram& g, const BoundsOptions& opts, const std::string& name) {
  Components cs = atom_components(g, name);
  BddOptions bo;
  bo.node_limit = opts.bdd_node_limit;
  BddManager mgr(0, bo);
  ChoiceEncoding enc = encode_choices(g.choices, mgr);
  LiteralWeights<ProbabilitySemiring> w(enc.pos, enc.neg);
  auto prob = [&](const Bdd& f) { return WmcCircuit(f).evaluate(w)[0]; };
  auto start = Clock::now();
  auto deadline = opts.timeout > 0 ? start + std::chrono::microseconds(int64_t(opts.timeout * 1e6))
                                       : Clock::time_point::max();
  if (opts.timeout > 0) mgr.set_deadline(deadline);
  auto names = query_names(g);
  ApproxReport r;
  r.method = "bounds";
  r.stopped_by = "depth";
  for (const auto& n : names) r.results.push_back({n, 0.5, 0.0, 1.0});  // nothing known yet
  // One unfolding: its bounds for every query, or false when a limit stopped it.
  auto run = [&](uint32_t d, bool loop_check, Clock::time_point until, bool& cut) -> bool {
    Unfolder u{g, cs, mgr, enc.choice, d, loop_check, std::min(until, deadline), false, 0, {}, {}};
    std::vector<ApproxResult> res;
    try {
      Bdd el = mgr.bdd_true(), eh = mgr.bdd_true();
      for (auto [a, v] : g.evidence) {
        auto [l, h] = u.entry(a);
        el &= v ? l : ~h;
        eh &= v ? h : ~l;
      }
      double pel = prob(el), peh = prob(eh);
      if (peh <= 0) throw ProbLogError(name + ": error: the evidence is inconsistent (its probability is 0)");
      auto add = [&](const std::string& n, const Bdd& ql, const Bdd& qh) {
        double lo = prob(ql & el) / peh;
        double hi = pel > 0 ? std::min(1.0, prob(qh & eh) / pel) : 1.0;
        res.push_back({n, 0, std::min(lo, hi), hi});
      };
      size_t k = 0;
      for (uint32_t q : g.queries) {
        auto [l, h] = u.entry(q);
        add(names[k++], l, h);
      }
      for (uint32_t q : g.negated_queries) {
        auto [l, h] = u.entry(q);
        add(names[k++], ~h, ~l);
      }
    } catch (const Timeout&) {
      return false;
    } catch (const LimitExceeded& e) {
      if (e.limit() != "time") r.stopped_by = "node_limit";
      return false;
    }
    for (size_t i = 0; i < res.size(); ++i) {  // every unfolding's bounds hold: keep the tightest
      r.results[i].lower = std::max(r.results[i].lower, res[i].lower);
      r.results[i].upper = std::min(r.results[i].upper, res[i].upper);
    }
    cut = u.cut;
    return true;
  };
  bool loop_check = true;  // while the exponential loop-checked unfolding stays affordable
  for (uint32_t d = 1; d <= opts.max_depth; ++d) {
    bool cut = true;
    if (!run(d, false, deadline, cut)) break;
    r.depth = d;
    if (!cut) {  // nothing was cut off: the unfolding is complete and the bounds meet
      r.exact = true;
      r.stopped_by = "converged";
      break;
    }
    if (loop_check) {
      // at most half the time left, so that the memoised unfoldings keep going deeper
      auto now = Clock::now();
      auto until = deadline == Clock::time_point::max() ? now + std::chrono::seconds(5) : now + (deadline - now) / 2;
      bool cut2 = true;
      if (!run(d, true, until, cut2)) loop_check = false;
      else if (!cut2) {
        r.exact = true;
        r.stopped_by = "converged";
        break;
      }
    }
    bool met = true;
    for (const auto& x : r.results) met = met && x.upper - x.lower <= 1e-12;
    if (met) {
      r.exact = true;
      r.stopped_by = "converged";
      break;
    }
    if (Clock::now() > deadline) {
      r.stopped_by = "time";
      break;
    }
  }
  if (r.stopped_by == "depth" && r.depth < opts.max_depth) r.stopped_by = "time";
  for (auto& x : r.results) x.p = (x.lower + x.upper) / 2;
  return r;
}

}  // namespace strata::prob
