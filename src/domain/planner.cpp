// The crisp planner and the simulator.
#include "strata/domain/planner.hpp"

#include <algorithm>
#include <functional>
#include <memory>

#include "strata/domain/program.hpp"

namespace strata::domain {

namespace {

// The planner's own enumeration helper (generic: ordered tuples of distinct elements).
const char* kPlannerHelpers =
    "strata_plan_tuple(0, _, []) :- !.\n"
    "strata_plan_tuple(N, Pool, [X|Xs]) :- N > 0, select(X, Pool, Rest), N1 is N - 1, "
    "strata_plan_tuple(N1, Rest, Xs).\n";

std::vector<std::string> atoms_of(const logic::Ast& list) {
  std::vector<std::string> out;
  if (list.kind == logic::Ast::Kind::List)
    for (const logic::Ast& a : list.args) out.push_back(a.name);
  return out;
}

void tuples(const std::vector<std::string>& pool, size_t n, std::vector<std::string>& cur, std::vector<bool>& used,
            const std::function<void(const std::vector<std::string>&)>& f) {
  if (cur.size() == n) {
    f(cur);
    return;
  }
  for (size_t i = 0; i < pool.size(); ++i) {
    if (used[i]) continue;
    used[i] = true;
    cur.push_back(pool[i]);
    tuples(pool, n, cur, used, f);
    cur.pop_back();
    used[i] = false;
  }
}

}  // namespace

std::vector<Action> compile_plan(const std::vector<std::vector<std::string>>& towers,
                                 const std::vector<std::string>& sites, const std::vector<std::string>& levels) {
  std::vector<Action> out;
  for (size_t t = 0; t < towers.size() && t < sites.size(); ++t)
    for (size_t k = 0; k < towers[t].size() && k < levels.size(); ++k) {
      out.push_back({Action::Kind::pick, towers[t][k], "", ""});
      out.push_back({Action::Kind::place, towers[t][k], sites[t], levels[k]});
    }
  return out;
}

struct Planner::Impl {
  const World& world;
  const Task& task;
  PlannerOptions opts;
  TaskProgram prog;
  bool prepared = false;
  std::vector<std::vector<std::vector<std::string>>> cands;  // per tower index
  std::vector<std::vector<std::string>> site_lists;

  Impl(const World& w, const Task& t, std::string_view rules, PlannerOptions o)
      : world(w), task(t), opts(o), prog(w, t, std::string(rules) + "\n" + kPlannerHelpers, o.max_steps) {}

  std::vector<std::string> pool(const std::string& pred) {
    std::vector<std::string> out;
    for (const logic::Ast& a : prog.answer_terms(std::string(pred) + "(X)", "X")) out.push_back(a.name);
    return out;
  }

  // Candidates accepted by `test` (a goal with the candidate list written in place of @).
  std::vector<std::vector<std::string>> filter(const std::vector<std::string>& elems, size_t n,
                                               const std::string& pool_goal, const std::string& test,
                                               PlannerStats& st) {
    std::vector<std::vector<std::string>> out;
    bool ok = false;
    // `test` has one `@` where the candidate goes.
    size_t at = test.find('@');
    auto with = [&](const std::string& x) { return test.substr(0, at) + x + test.substr(at + 1); };
    std::string g = pool_goal + ", strata_plan_tuple(" + std::to_string(n) + ", P, T), " + with("T");
    for (const logic::Ast& a : prog.answer_terms(g, "T", &ok)) out.push_back(atoms_of(a));
    if (ok) return out;
    // A limit or an error: test the candidates one by one, rejecting those that fail so.
    out.clear();
    std::vector<std::string> cur;
    std::vector<bool> used(elems.size(), false);
    tuples(elems, n, cur, used, [&](const std::vector<std::string>& c) {
      std::string q = with(prolog_list(c));
      uint64_t before = prog.failures();
      if (prog.holds(q)) out.push_back(c);
      if (prog.failures() != before) ++st.limit_hits;
    });
    return out;
  }

  void prepare(PlannerStats& st) {
    if (prepared) return;
    prepared = true;
    std::vector<std::string> blocks = pool(world.spec.object_pred);
    const std::vector<std::string>& sites = world.sites;
    std::map<int, std::vector<std::vector<std::string>>> by_height;
    for (int h : task.heights) {
      if (by_height.count(h)) continue;
      by_height[h] = filter(blocks, size_t(h), "findall(B, " + world.spec.object_pred + "(B), P)",
                            world::fill_template(world.spec.objective.group_goal, {{"T", "@"}, {"H", std::to_string(h)}, {"P", "_"}}), st);
    }
    for (int h : task.heights) {
      cands.push_back(by_height[h]);
      st.candidate_towers.push_back(by_height[h].size());
    }
    site_lists = filter(sites, task.heights.size(), "P = " + prolog_list(sites),
                        world::fill_template(world.spec.objective.places_goal, {{"S", "@"}}), st);
    st.candidate_site_lists = site_lists.size();
  }

  // Depth first over towers; for each complete tower choice, over the site lists.
  void search(size_t max, std::vector<Plan>& out, PlannerStats& st) {
    prepare(st);
    std::vector<std::vector<std::string>> chosen;
    std::vector<std::string> used;
    std::function<bool()> rec = [&]() -> bool {
      if (chosen.size() == cands.size()) {
        for (const auto& sl : site_lists) {
          if (st.checks >= opts.max_checks) return false;
          ++st.checks;
          uint64_t before = prog.failures();
          bool ok = prog.holds(world::fill_template(world.spec.objective.check,
                                                    {{"G", prolog_list_of_lists(chosen)}, {"S", prolog_list(sl)}}));
          if (prog.failures() != before) ++st.limit_hits;
          if (!ok) continue;
          Plan p;
          p.probability = 1;
          for (size_t t = 0; t < chosen.size() && t < sl.size(); ++t) p.towers.push_back({sl[t], chosen[t]});
          p.actions = compile_plan(chosen, sl, world.levels);
          out.push_back(std::move(p));
          if (out.size() >= max) return false;
        }
        return true;
      }
      for (const auto& t : cands[chosen.size()]) {
        bool clash = false;
        for (const auto& b : t)
          if (std::find(used.begin(), used.end(), b) != used.end()) clash = true;
        if (clash) continue;
        chosen.push_back(t);
        used.insert(used.end(), t.begin(), t.end());
        bool go = rec();
        used.resize(used.size() - t.size());
        chosen.pop_back();
        if (!go) return false;
      }
      return true;
    };
    rec();
  }
};

Planner::Planner(const World& world, const Task& task, std::string_view rules, PlannerOptions opts)
    : impl_(new Impl(world, task, rules, opts)) {}
Planner::~Planner() { delete impl_; }

std::optional<Plan> Planner::first() {
  std::vector<Plan> v;
  impl_->search(1, v, stats_);
  if (v.empty()) return std::nullopt;
  return std::move(v.front());
}

std::vector<Plan> Planner::all(size_t max) {
  std::vector<Plan> v;
  impl_->search(max, v, stats_);
  return v;
}

// ---------------------------------------------------------------------------------------------

struct Simulator::Impl {
  const World& world;
  const Task& task;
  std::unique_ptr<TaskProgram> gt;  // loaded on first use
  Impl(const World& w, const Task& t) : world(w), task(t) {}
};

Simulator::Simulator(const World& world, const Task& task) : impl_(new Impl(world, task)) {}
Simulator::~Simulator() { delete impl_; }

State Simulator::initial() const {
  State s;
  for (int id : impl_->task.blocks) s.at[impl_->world.catalogue.at(id).constant] = Position{};
  return s;
}

namespace {

int top_level(const State& s, const std::string& site) {
  int top = 0;
  for (const auto& [b, p] : s.at)
    if (p.site == site) top = std::max(top, p.level);
  return top;
}

}  // namespace

bool Simulator::apply(State& s, const Action& a, std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = a.to_string() + ": " + m;
    return false;
  };
  auto it = s.at.find(a.block);
  if (it == s.at.end()) return fail("no such block in the task");
  const auto& levels = impl_->world.levels;
  if (a.kind == Action::Kind::pick) {
    if (!s.held.empty()) return fail("the hand holds " + s.held);
    if (!it->second.site.empty() && top_level(s, it->second.site) != it->second.level)
      return fail("the block is not clear");
    it->second = Position{};
    s.held = a.block;
    return true;
  }
  if (s.held != a.block) return fail("the block is not held");
  const auto& sites = impl_->world.sites;
  if (std::find(sites.begin(), sites.end(), a.site) == sites.end()) return fail("no such site");
  auto lv = std::find(levels.begin(), levels.end(), a.level);
  if (lv == levels.end()) return fail("no such level");
  int z = int(lv - levels.begin()) + 1;
  int top = top_level(s, a.site);
  if (z != top + 1) return fail("the level above the site's top is " + (top < int(levels.size()) ? levels[size_t(top)] : std::string("none")));
  it->second = Position{a.site, z};
  s.held.clear();
  return true;
}

std::vector<std::vector<std::string>> Simulator::towers(const State& s, std::vector<std::string>* sites) const {
  std::vector<std::vector<std::string>> out;
  if (sites) sites->clear();
  for (const std::string& site : impl_->world.sites) {
    std::vector<std::pair<int, std::string>> stack;
    for (const auto& [b, p] : s.at)
      if (p.site == site) stack.push_back({p.level, b});
    if (stack.empty()) continue;
    std::sort(stack.begin(), stack.end());
    std::vector<std::string> t;
    for (auto& [z, b] : stack) t.push_back(b);
    out.push_back(std::move(t));
    if (sites) sites->push_back(site);
  }
  return out;
}

bool Simulator::goal_satisfied(const State& s) {
  if (!s.held.empty()) return false;
  std::vector<std::string> sites;
  auto ts = towers(s, &sites);
  if (ts.size() != impl_->task.heights.size()) return false;
  if (!impl_->gt) impl_->gt = std::make_unique<TaskProgram>(impl_->world, impl_->task, impl_->world.h_gt);
  std::vector<size_t> order(ts.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  do {
    std::vector<std::vector<std::string>> t;
    std::vector<std::string> sl;
    for (size_t i : order) {
      t.push_back(ts[i]);
      sl.push_back(sites[i]);
    }
    if (impl_->gt->holds(world::fill_template(impl_->world.spec.objective.check,
                                              {{"G", prolog_list_of_lists(t)}, {"S", prolog_list(sl)}})))
      return true;
  } while (std::next_permutation(order.begin(), order.end()));
  return false;
}

Execution Simulator::execute(const std::vector<Action>& plan, bool record_states) {
  Execution e;
  State s = initial();
  e.states.push_back(s);
  for (const Action& a : plan) {
    if (!apply(s, a, &e.error)) {
      e.valid = false;
      return e;
    }
    ++e.steps;
    if (record_states) e.states.push_back(s);
  }
  e.goal = goal_satisfied(s);
  return e;
}

}  // namespace strata::domain
