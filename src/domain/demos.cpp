// Demonstrations, examples, subsampling, Popper export.
#include "strata/domain/demos.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <unordered_set>

#include "strata/domain/program.hpp"

namespace strata::domain {

uint64_t stable_hash(const std::string& s) {
  uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

namespace {

std::string key_of(const std::vector<std::vector<std::string>>& towers, const std::vector<std::string>& sites) {
  return prolog_list_of_lists(towers) + prolog_list(sites);
}

// A plan's towers as compile_plan takes them: the blocks of each tower, and the sites.
struct Layout {
  std::vector<std::vector<std::string>> towers;
  std::vector<std::string> sites;
  explicit Layout(const Plan& p) {
    for (const Tower& t : p.towers) towers.push_back(t.blocks), sites.push_back(t.site);
  }
};

}  // namespace

std::vector<Demonstration> make_demonstrations(const World& world, const Task& task) {
  std::vector<Demonstration> out;
  Planner planner(world, task, world.h_gt);
  std::vector<Plan> plans = planner.all();
  std::set<std::string> seen;
  for (const Plan& p : plans) {
    out.push_back({p.actions, true, "plan"});
    const Layout l(p);
    seen.insert(key_of(l.towers, l.sites));
  }
  const Catalogue& cat = world.catalogue;
  // The class (generator.class_attribute) of an object; a distractor's is withheld.
  std::map<std::string, std::string> class_of;
  for (int id : task.blocks)
    class_of[cat.at(id).constant] = task.is_distractor(id) ? std::string() : cat.value(cat.at(id), world.spec.generator.class_attribute);
  std::vector<std::string> distractors;
  for (int id : task.distractors) distractors.push_back(cat.at(id).constant);
  Simulator sim(world, task);
  auto add = [&](std::vector<std::vector<std::string>> t, std::vector<std::string> s, const char* kind) {
    std::string k = key_of(t, s);
    if (!seen.insert(k).second) return;
    Demonstration d{compile_plan(t, s, world.levels), false, kind};
    Execution e = sim.execute(d.actions, false);
    if (!e.valid || e.goal) return;
    out.push_back(std::move(d));
  };
  for (const Plan& plan : plans) {
    const Layout p(plan);
    // Cells of the plan: (tower, position).
    std::vector<std::pair<size_t, size_t>> cells;
    for (size_t t = 0; t < p.towers.size(); ++t)
      for (size_t k = 0; k < p.towers[t].size(); ++k) cells.push_back({t, k});
    for (size_t i = 0; i < cells.size(); ++i)
      for (size_t j = i + 1; j < cells.size(); ++j) {
        auto t = p.towers;
        std::string& a = t[cells[i].first][cells[i].second];
        std::string& b = t[cells[j].first][cells[j].second];
        // Objects of one class swap only within a group (an order the objective may care about).
        if (class_of.at(a) == class_of.at(b) && cells[i].first != cells[j].first) continue;
        std::swap(a, b);
        add(t, p.sites, "swap");
      }
    for (const auto& c : cells)
      for (const std::string& d : distractors) {
        auto t = p.towers;
        t[c.first][c.second] = d;
        add(t, p.sites, "distractor");
      }
    for (size_t t = 0; t < p.sites.size(); ++t) {
      for (const std::string& s : world.sites) {
        if (std::find(p.sites.begin(), p.sites.end(), s) != p.sites.end()) continue;
        auto sl = p.sites;
        sl[t] = s;
        add(p.towers, sl, "site");
      }
      if (t > 0) {
        auto sl = p.sites;
        std::swap(sl[0], sl[t]);
        add(p.towers, sl, "site");
      }
    }
  }
  return out;
}

std::vector<std::string> extractable_targets(const World& world) {
  std::vector<std::string> t;
  for (const world::ExampleTemplate& e : world.spec.examples)
    if (std::find(t.begin(), t.end(), e.target) == t.end()) t.push_back(e.target);
  return t;
}

std::map<std::string, std::vector<LabelledExample>> extract_examples(const World& world, const Task& task,
                                                                     const std::vector<Demonstration>& demos,
                                                                     const std::vector<std::string>& targets) {
  const auto known = extractable_targets(world);
  for (const std::string& t : targets)
    if (std::find(known.begin(), known.end(), t) == known.end())
      throw WorldError("extract_examples: task.json's \"examples\" read no examples of target `" + t + "` off a state");
  auto wanted = [&](const std::string& t) { return std::find(targets.begin(), targets.end(), t) != targets.end(); };
  // The templates in use, by what they range over.
  std::vector<const world::ExampleTemplate*> per_object, per_group, per_state;
  for (const world::ExampleTemplate& e : world.spec.examples) {
    if (!wanted(e.target)) continue;
    (e.each == "object" ? per_object : e.each == "group" ? per_group : per_state).push_back(&e);
  }
  std::map<std::string, std::vector<std::string>> atoms;
  std::unordered_set<std::string> seen;
  auto add = [&](const world::ExampleTemplate& e, std::string atom) {
    if (seen.insert(atom).second) atoms[e.target].push_back(std::move(atom));
  };
  for (const Demonstration& d : demos) {
    std::vector<std::string> order;                      // places in the order they were first used
    std::map<std::string, std::vector<std::string>> on;  // place -> objects bottom first
    for (const Action& a : d.actions) {
      if (a.kind != Action::Kind::place) continue;
      if (!on.count(a.site)) order.push_back(a.site);
      on[a.site].push_back(a.block);
      // Examples of the state after this place action: place by place, then the whole state.
      for (const std::string& s : order) {
        const auto& t = on[s];
        for (size_t k = 0; k < t.size() && k < world.levels.size(); ++k)
          for (const auto* e : per_object)
            add(*e, world::fill_template(e->atom, {{"O", t[k]}, {"P", s}, {"L", world.levels[k]}}));
        if (!per_group.empty()) {
          const std::string list = prolog_list(t);
          for (const auto* e : per_group) add(*e, world::fill_template(e->atom, {{"T", list}, {"P", s}}));
        }
      }
      if (!per_state.empty()) {
        const std::string fwd = prolog_list(order), back = prolog_list(std::vector<std::string>(order.rbegin(), order.rend()));
        for (const auto* e : per_state) add(*e, world::fill_template(e->atom, {{"S", fwd}, {"R", back}}));
      }
    }
  }
  TaskProgram gt(world, task, world.h_gt);
  std::map<std::string, std::vector<LabelledExample>> out;
  for (const std::string& t : targets) {
    auto& v = out[t];
    for (const std::string& a : atoms[t]) v.push_back({a, gt.holds(a)});
  }
  return out;
}

std::vector<LabelledExample> subsample(const std::vector<LabelledExample>& pool, double negative_rate, uint64_t seed,
                                       const std::string& target, uint64_t task_key) {
  Rng rng(derive_seed(seed, stable_hash(target), task_key, 2));
  std::vector<LabelledExample> out;
  for (const LabelledExample& e : pool) {
    double u = rng.uniform();  // drawn for every example: the decision of one does not shift the others
    if (e.positive || u < negative_rate) out.push_back(e);
  }
  return out;
}

std::vector<LabelledExample> budget(const std::vector<LabelledExample>& examples, size_t n, uint64_t seed) {
  std::vector<LabelledExample> pos, neg;
  for (const auto& e : examples) (e.positive ? pos : neg).push_back(e);
  if (n >= examples.size()) return examples;
  Rng rng(derive_seed(seed, 3));
  rng.shuffle(pos);
  rng.shuffle(neg);
  size_t np = size_t(double(n) * double(pos.size()) / double(examples.size()) + 0.5);
  if (np == 0 && !pos.empty()) np = 1;
  if (np >= n && !neg.empty() && n >= 2) np = n - 1;
  np = std::min(np, pos.size());
  size_t nn = std::min(n - np, neg.size());
  np = std::min(pos.size(), n - nn);
  std::vector<LabelledExample> out(pos.begin(), pos.begin() + long(np));
  out.insert(out.end(), neg.begin(), neg.begin() + long(nn));
  return out;
}

std::string exs_text(const std::vector<LabelledExample>& examples) {
  std::string s;
  for (const auto& e : examples) s += (e.positive ? "pos(" : "neg(") + e.atom + ").\n";
  return s;
}

void write_popper_task(const std::string& dir, const std::string& bk, const std::string& exs, const std::string& bias) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw WorldError(dir + ": cannot create: " + ec.message());
  for (auto [name, text] : {std::pair<const char*, const std::string*>{"bk.pl", &bk}, {"exs.pl", &exs}, {"bias.pl", &bias}}) {
    std::string p = dir + "/" + name;
    std::ofstream o(p, std::ios::binary);
    o << *text;
    if (!o) throw WorldError(p + ": cannot write");
  }
}

}  // namespace strata::domain
