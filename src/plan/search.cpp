// The planner's search (see strata/plan/plan.hpp): best-first over site lists and candidate
// towers with an exact probability for every partial plan, then the plans' actions,
// explanations and the stage probabilities.
#include <algorithm>
#include <queue>
#include <set>
#include <sstream>

#include "session_impl.hpp"

namespace strata::plan {

using namespace detail;
using prob::Var;

double Session::Impl::probability(const Structure& s, const Bdd& f) const {
  prob::WmcCircuit c(f & s.evidence);
  return c.evaluate(s.w)[0] / s.p_evidence;
}

std::vector<Influence> Session::Impl::explain(const Structure& s, const Bdd& f, double pf, size_t max) const {
  std::vector<Influence> out;
  if (max == 0) return out;
  for (Var v : f.support()) {
    size_t c = v;
    double p = s.choice_p[c];
    if (p <= 0) continue;
    Bdd fc = f & s.choice_bdd[c];
    double pc = probability(s, s.choice_bdd[c]);
    if (pc <= 0) continue;
    Influence in;
    in.atom = s.choice_name[c];
    in.p = p;
    double pfc = probability(s, fc);
    in.p_goal_if_true = pfc / pc;
    in.p_goal_if_false = pc < 1 ? std::max(0.0, pf - pfc) / (1 - pc) : pf;
    double up = in.p_goal_if_true - pf, down = in.p_goal_if_false - pf;
    in.if_true = up >= down;
    in.gain = std::max(up, down);
    if (in.gain > 1e-12) out.push_back(in);
  }
  std::stable_sort(out.begin(), out.end(), [](const Influence& a, const Influence& b) { return a.gain > b.gain; });
  if (out.size() > max) out.resize(max);
  return out;
}

void Session::Impl::search(Structure& s, Result& res) {
  auto t0 = Clock::now();
  const size_t n = opts.heights.size();
  const size_t nslots = n + 1;
  const double floor = std::max(0.0, opts.min_prob);
  for (auto& slot : s.slots) {
    std::stable_sort(slot.begin(), slot.end(), [](const Candidate& a, const Candidate& b) { return a.p > b.p; });
    while (!slot.empty() && slot.back().p <= 0) slot.pop_back();
  }
  for (size_t i = 0; i < nslots; ++i)
    if (s.slots[i].empty()) {
      res.reason = i == 0 ? "no site list satisfies the objective with non-zero probability"
                          : "no tower of height " + std::to_string(opts.heights[i - 1]) +
                                " satisfies the objective with non-zero probability";
      res.stats.search_ms = ms_since(t0);
      return;
    }
  // rest[i]: an upper bound on the probability of slots i.. together (their best candidates:
  // the product when the parts are independent, else the minimum).
  std::vector<double> rest(nslots + 1, 1.0);
  for (size_t i = nslots; i-- > 0;)
    rest[i] = s.independent ? rest[i + 1] * s.slots[i][0].p : std::min(rest[i + 1], s.slots[i][0].p);
  auto bound = [&](double a, double b) { return s.independent ? a * b : std::min(a, b); };

  struct Node {
    int parent, slot, j;
    Bdd conj;
    double p;
    std::vector<uint64_t> used;
    int sites = -1;  // the chosen site list (slot 0's candidate), below the root
  };
  std::vector<Node> nodes;
  const size_t words = (s.blocks.size() + 63) / 64;
  nodes.push_back({-1, -1, -1, s.mgr->bdd_true(), 1.0, std::vector<uint64_t>(words, 0), -1});
  struct Entry {
    double key;
    uint64_t seq;
    bool evaluated;
    int node;  // evaluated: the node; else the parent
    int slot, j;
    bool operator<(const Entry& o) const { return key != o.key ? key < o.key : seq > o.seq; }
  };
  std::priority_queue<Entry> q;
  uint64_t seq = 0;
  double best_pruned = 0;  // the largest bound cut off by the floor
  auto disjoint = [&](const std::vector<uint64_t>& a, const std::vector<uint64_t>& b) {
    for (size_t i = 0; i < a.size(); ++i)
      if (a[i] & b[i]) return false;
    return true;
  };
  auto push_candidate = [&](int parent, int slot, int j) {
    const auto& cands = s.slots[slot];
    const Node& pn = nodes[parent];
    for (; j < int(cands.size()); ++j) {
      const Candidate& c = cands[j];
      double key = bound(bound(pn.p, c.p), rest[slot + 1]);
      if (key <= 0 || key < floor) {  // sorted: no later candidate does better
        best_pruned = std::max(best_pruned, key);
        return;
      }
      if (slot > 0 && !disjoint(pn.used, c.mask)) continue;
      // A group tied to a place goes only where the site list puts its slot.
      if (slot > 0 && !c.place.empty() && c.place != s.slots[0][size_t(pn.sites)].items[size_t(slot - 1)]) continue;
      q.push({key, seq++, false, parent, slot, j});
      return;
    }
  };
  push_candidate(0, 0, 0);
  std::vector<int> found;
  const size_t want = opts.k + 1;
  // Beyond about 31 years (logic::kNoTimeLimit) a timeout is none; clamped, it cannot overflow.
  const auto deadline =
      t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(std::min(opts.timeout, 1e9)));
  auto past_deadline = [&] { return opts.timeout > 0 && Clock::now() > deadline; };
  double best_rejected = -1;  // the best exact probability found below the floor
  while (!q.empty() && found.size() < want) {
    if (res.stats.expansions >= opts.max_expansions) {
      res.stats.limit_hit = "max_expansions";
      break;
    }
    if ((res.stats.expansions & 255) == 0 && opts.timeout > 0 && Clock::now() > deadline) {
      res.stats.limit_hit = "timeout";
      break;
    }
    Entry e = q.top();
    q.pop();
    ++res.stats.expansions;
    if (!e.evaluated) {
      push_candidate(e.node, e.slot, e.j + 1);
      const Candidate& c = s.slots[e.slot][e.j];
      Bdd conj;
      double p;
      if (s.independent) {
        p = nodes[e.node].p * c.p;  // exact: the parts depend on disjoint choices
      } else {
        conj = nodes[e.node].conj & c.bdd;
        p = conj.is_false() ? 0.0 : probability(s, conj);
      }
      ++res.stats.evaluations;
      if (p <= 0) continue;
      if (p < floor) {
        best_rejected = std::max(best_rejected, p);
        continue;
      }
      Node nd{e.node, e.slot, e.j, std::move(conj), p, nodes[e.node].used, e.slot == 0 ? e.j : nodes[e.node].sites};
      if (e.slot > 0)
        for (size_t i = 0; i < words; ++i) nd.used[i] |= c.mask[i];
      nodes.push_back(std::move(nd));
      q.push({bound(p, rest[e.slot + 1]), seq++, true, int(nodes.size() - 1), e.slot, e.j});
    } else if (e.slot + 1 == int(nslots)) {
      found.push_back(e.node);
    } else {
      push_candidate(e.node, e.slot + 1, 0);
    }
  }
  if (!res.stats.limit_hit.empty()) res.exact = false;
  res.stats.search_ms = ms_since(t0);

  t0 = Clock::now();
  for (size_t f = 0; f < found.size(); ++f) {
    // The timeout holds here too (--k 1000000 explains many plans): the best plan is always
    // built, the alternatives until the deadline.
    if (f > 0 && past_deadline()) {
      res.stats.limit_hit = "timeout";
      res.exact = false;
      break;
    }
    const Node& leaf = nodes[found[f]];
    std::vector<int> chain;  // slots 0..n
    for (int x = found[f]; x > 0; x = nodes[x].parent) chain.push_back(x);
    std::reverse(chain.begin(), chain.end());
    Plan plan;
    Bdd conj = s.mgr->bdd_true();
    for (int x : chain) conj &= s.slots[nodes[x].slot][nodes[x].j].bdd;
    plan.probability = probability(s, conj);  // exact on the plan's BDD (equal to the search's value)
    (void)leaf;
    const Candidate& sites = s.slots[0][nodes[chain[0]].j];
    for (size_t i = 1; i < chain.size(); ++i) {
      const Candidate& c = s.slots[i][nodes[chain[i]].j];
      Tower t{sites.items[i - 1], c.items};
      for (size_t l = 0; l < c.items.size(); ++l) {
        plan.actions.push_back({Action::Kind::pick, c.items[l], "", ""});
        plan.actions.push_back({Action::Kind::place, c.items[l], t.site, s.levels.at(l)});
      }
      plan.towers.push_back(std::move(t));
    }
    plan.explanation = explain(s, conj, plan.probability, opts.explain_atoms);
    if (f == 0) res.best = std::move(plan);
    else res.alternatives.push_back(std::move(plan));
  }
  if (!res.best) {
    std::ostringstream o;
    if (!res.stats.limit_hit.empty()) {
      o << "the search stopped at limit " << res.stats.limit_hit << " before finding a plan";
    } else if (floor > 0) {
      o << "no plan reaches the minimum probability " << floor;
      if (best_rejected > 0) o << " (the best plan checked has probability " << best_rejected << ")";
      else if (best_pruned > 0) o << " (no plan can have a probability above " << best_pruned << ")";
    } else {
      o << "no plan satisfies the objective with non-zero probability (no disjoint choice of towers)";
    }
    res.reason = o.str();
  } else {
    // Why blocks were left out: the most probable candidate tower using each.
    std::set<std::string> in_plan;
    for (const auto& t : res.best->towers) in_plan.insert(t.blocks.begin(), t.blocks.end());
    std::map<std::string, std::pair<double, std::pair<size_t, size_t>>> best_use;
    for (size_t i = 1; i <= n; ++i)
      for (size_t j = 0; j < s.slots[i].size(); ++j)
        for (const auto& b : s.slots[i][j].items) {
          if (in_plan.count(b)) continue;
          auto it = best_use.find(b);
          if (it == best_use.end() || s.slots[i][j].p > it->second.first) best_use[b] = {s.slots[i][j].p, {i, j}};
        }
    for (const auto& [b, u] : best_use) {
      if (past_deadline()) {
        res.stats.limit_hit = "timeout";
        res.exact = false;
        break;
      }
      const Candidate& c = s.slots[u.second.first][u.second.second];
      Avoided a;
      a.block = b;
      a.best_tower = c.items;
      a.place = c.place;
      a.height = opts.heights[u.second.first - 1];
      a.tower_probability = c.p;
      auto inf = explain(s, c.bdd, c.p, 1);
      std::ostringstream o;
      o.precision(3);
      o << b << " is not used: the most probable tower with it, " << list_text(c.items) << ", has P=" << c.p;
      if (!inf.empty()) {
        a.limiting = inf[0];
        o << ", limited most by " << inf[0].atom << " (p=" << inf[0].p << ", "
          << (inf[0].if_true ? "certain it would give " : "ruled out it would give ")
          << (inf[0].if_true ? inf[0].p_goal_if_true : inf[0].p_goal_if_false) << ")";
      }
      a.text = o.str();
      res.avoided.push_back(std::move(a));
    }
    std::stable_sort(res.avoided.begin(), res.avoided.end(),
                     [](const Avoided& x, const Avoided& y) { return x.tower_probability > y.tower_probability; });
  }
  // Stage probabilities.
  for (const auto& [a, f] : s.stage_atoms) res.stages.atoms.push_back({a, probability(s, f)});
  if (s.grounding == "lineage") {
    // The towers of the plans returned and of the avoided blocks' best towers.
    std::vector<std::pair<std::vector<std::string>, std::string>> ts;  // (group, its place)
    if (res.best)
      for (const auto& t : res.best->towers) ts.push_back({t.blocks, t.site});
    for (const auto& p : res.alternatives)
      for (const auto& t : p.towers) ts.push_back({t.blocks, t.site});
    for (const auto& a : res.avoided) ts.push_back({a.best_tower, a.place});
    const bool placed_atom = opts.objective.group_atom.find("%P") != std::string::npos;
    std::set<std::string> seen;
    for (const auto& [t, place] : ts) {
      if (placed_atom && place.empty()) continue;
      std::string atom = normalise(replace_all(replace_all(replace_all(opts.objective.group_atom, "%T", list_text(t)), "%H",
                                                           std::to_string(t.size())), "%P", place), "tower atom");
      if (!seen.insert(atom).second) continue;
      auto it = s.lazy_towers.find(atom);
      if (it == s.lazy_towers.end()) it = s.lazy_towers.emplace(atom, lineage_of(s, atom)).first;
      res.stages.towers.push_back({atom, probability(s, it->second)});
    }
  }
  for (const auto& [a, f] : s.tower_atoms) res.stages.towers.push_back({a, probability(s, f)});
  for (const auto& [a, f] : s.site_atoms) res.stages.sites.push_back({a, probability(s, f)});
  res.stats.explain_ms = ms_since(t0);
}

}  // namespace strata::plan
