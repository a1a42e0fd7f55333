// The block-assembly world: data, stages, the task generator.
#include "strata/domain/world.hpp"

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include "embedded_data.hpp"

namespace strata::domain {

namespace {

std::string trim(std::string s) {
  size_t a = s.find_first_not_of(" \t\r\n");
  if (a == std::string::npos) return "";
  size_t b = s.find_last_not_of(" \t\r\n");
  return s.substr(a, b - a + 1);
}

}  // namespace

std::vector<Stage> parse_stages(std::string_view text, const std::string& file,
                                const std::function<std::string(const std::string&)>& read_bias) {
  std::vector<Stage> out;
  std::istringstream in{std::string(text)};
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    line = trim(line);
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string kw;
    ls >> kw;
    if (kw == "target") {
      Stage s;
      ls >> s.target >> s.bias_file;
      if (s.target.empty() || s.bias_file.empty())
        throw WorldError(file + ":" + std::to_string(n) + ": expected `target NAME BIAS`");
      s.bias = read_bias(s.bias_file);
      out.push_back(std::move(s));
    } else if (kw == "inject") {
      if (out.empty()) throw WorldError(file + ":" + std::to_string(n) + ": `inject` before any `target`");
      std::string rest;
      std::getline(ls, rest);
      rest = trim(rest);
      if (rest.empty()) throw WorldError(file + ":" + std::to_string(n) + ": `inject` needs a clause");
      out.back().inject.push_back(rest);
    } else {
      throw WorldError(file + ":" + std::to_string(n) + ": unknown keyword `" + kw + "`");
    }
  }
  if (out.empty()) throw WorldError(file + ": no targets");
  return out;
}

namespace {

using Reader = std::function<std::string(const std::string&)>;

// The text of a compiled-in file of the block world, or null.
const std::string_view* embedded_text(const std::string& name) {
  for (const auto& f : embedded_files())
    if (f.name == name) return &f.text;
  return nullptr;
}

std::string read_embedded(const std::string& name) {
  if (const std::string_view* t = embedded_text(name)) return std::string(*t);
  throw WorldError("embedded world: no file " + name);
}

// The stage list of the stages file `path` (a name `read` reads), its bias files named relative
// to its folder; `label` names it in errors.
std::vector<Stage> read_stages(const std::string& path, const std::string& label, const Reader& read) {
  const std::string dir = path.find('/') == std::string::npos ? std::string() : path.substr(0, path.rfind('/') + 1);
  return parse_stages(read(path), label, [&](const std::string& p) { return read(dir + p); });
}

// The World of a task folder whose files `read(name)` returns.
World make_world(const std::string& label, const std::function<std::string(const std::string&)>& read) {
  World x;
  x.spec = world::TaskSpec::parse(read("task.json"), label + "task.json", read);
  x.bk = read(x.spec.background);
  x.h_gt = read(x.spec.ground_truth);
  x.objective = read(x.spec.objective_file);
  x.catalogue = Catalogue::parse(read(x.spec.catalogue), label + x.spec.catalogue);
  x.stages = read_stages(x.spec.stages, label + x.spec.stages, read);
  x.levels = x.spec.layout.levels;
  x.sites = x.spec.layout.places;
  x.anchor = x.spec.layout.anchor;
  const world::Generator& g = x.spec.generator;
  if (x.catalogue.attribute(g.class_attribute) < 0)
    throw WorldError(label + "task.json", "generator.class_attribute: the catalogue has no attribute \"" +
                                             g.class_attribute + "\"");
  for (const std::string& c : g.classes) {
    const auto& vals = x.catalogue.attributes[size_t(x.catalogue.attribute(g.class_attribute))].values;
    if (std::find(vals.begin(), vals.end(), c) == vals.end())
      throw WorldError(label + "task.json", "generator.classes: `" + c + "` is not a value of " + g.class_attribute);
  }
  return x;
}

}  // namespace

const World& embedded_world() {
  static const World w = make_world("", read_embedded);
  return w;
}

World with_stages(const World& w, const std::string& file) {
  namespace fs = std::filesystem;
  std::error_code ec;
  World x = w;
  if (fs::is_regular_file(file, ec))
    x.stages = read_stages(file, file, world::read_task_file);
  else if (!w.dir.empty() && fs::is_regular_file(fs::path(w.dir) / file, ec))
    x.stages = read_stages((fs::path(w.dir) / file).string(), file, world::read_task_file);
  else if (w.dir.empty() && embedded_text(file))
    x.stages = read_stages(file, file, read_embedded);
  else
    throw WorldError(file, "no such stages file (a path, or a file of the task folder)");
  return x;
}

World load_world(const std::string& dir) {
  World x = make_world(dir + "/", [&](const std::string& name) { return world::read_task_file(dir + "/" + name); });
  x.spec.dir = dir;
  x.dir = dir;
  return x;
}

uint64_t Rng::next() {
  uint64_t z = (s_ += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

uint64_t Rng::below(uint64_t n) {
  // Rejection sampling: exactly uniform, deterministic.
  uint64_t limit = UINT64_MAX - UINT64_MAX % n;
  for (;;) {
    uint64_t x = next();
    if (x < limit) return x % n;
  }
}

double Rng::uniform() { return double(next() >> 11) * (1.0 / 9007199254740992.0); }

uint64_t derive_seed(uint64_t seed, uint64_t a, uint64_t b, uint64_t c) {
  Rng r(seed ^ 0x5EEDF00DULL);
  uint64_t x = r.next();
  for (uint64_t v : {a, b, c}) {
    Rng q(x ^ (v * 0xD6E8FEB86659FD93ULL));
    x = q.next();
  }
  return x;
}

void add_spares(Task& task, const World& world, uint64_t seed, int spares) {
  if (spares <= 0) return;
  const Catalogue& cat = world.catalogue;
  const std::string& cls_attr = world.spec.generator.class_attribute;
  auto cls = [&](const Block& b) -> const std::string& { return cat.value(b, cls_attr); };
  // What a block looks like besides its class: its other attributes' values.
  auto look = [&](const Block& b) {
    std::string l;
    for (size_t i = 0; i < cat.attributes.size(); ++i)
      if (cat.attributes[i].name != cls_attr) l += (l.empty() ? "" : "/") + b.values[i];
    return l;
  };
  Rng rng(seed);
  std::set<int> in_task(task.blocks.begin(), task.blocks.end());
  std::vector<std::string> needed;  // the materials the task's (non-distractor) blocks have
  for (int id : task.blocks)
    if (!task.is_distractor(id) && std::find(needed.begin(), needed.end(), cls(cat.at(id))) == needed.end())
      needed.push_back(cls(cat.at(id)));
  std::sort(needed.begin(), needed.end());
  std::vector<int> added;
  for (const std::string& m : needed) {
    // colour/shape pairs that needed blocks of the other materials show
    std::set<std::string> others;
    for (int id : task.blocks)
      if (!task.is_distractor(id) && cls(cat.at(id)) != m) others.insert(look(cat.at(id)));
    std::vector<int> alike, rest;
    for (const Block& b : cat.blocks)
      if (cls(b) == m && !in_task.count(b.id)) (others.count(look(b)) ? alike : rest).push_back(b.id);
    rng.shuffle(alike);
    rng.shuffle(rest);
    for (int k = 0; k < spares; ++k) {
      std::vector<int>& pool = (k < (spares + 1) / 2 && !alike.empty()) || rest.empty() ? alike : rest;
      if (pool.empty()) break;
      int id = pool.back();
      pool.pop_back();
      in_task.insert(id);
      added.push_back(id);
    }
  }
  // Look-alike distractors: blocks of any material, drawn plain with a faint texture.
  std::vector<int> free_ids;
  for (const Block& b : cat.blocks)
    if (!in_task.count(b.id)) free_ids.push_back(b.id);
  rng.shuffle(free_ids);
  for (int k = 0; k < spares && !free_ids.empty() && !needed.empty(); ++k) {
    int id = free_ids.back();
    free_ids.pop_back();
    Task::LookAlike la;
    la.id = id;
    la.material = needed[rng.below(needed.size())];
    la.strength = 0.25 + 0.25 * rng.uniform();
    task.lookalikes.push_back(la);
    task.distractors.push_back(id);
    added.push_back(id);
  }
  task.blocks.insert(task.blocks.end(), added.begin(), added.end());
  std::sort(task.blocks.begin(), task.blocks.end());
  std::sort(task.distractors.begin(), task.distractors.end());
  std::sort(task.lookalikes.begin(), task.lookalikes.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  for (const std::string& site : task.blocked) {
    Task::Marker mk;
    mk.site = site;
    switch (rng.below(3)) {
      case 0: break;
      case 1: mk.alpha = 0.25 + 0.25 * rng.uniform(); break;
      default:
        mk.hidden = 0.4 + 0.35 * rng.uniform();
        mk.angle = 2 * 3.14159265358979323846 * rng.uniform();
    }
    task.markers.push_back(mk);
  }
  task.spares = spares;
}

Repetition generate_repetition(const World& world, uint64_t seed, int rep, int spares) {
  const Catalogue& cat = world.catalogue;
  const world::Generator& g = world.spec.generator;
  std::map<std::string, std::vector<int>> by;
  for (const Block& b : cat.blocks) by[cat.value(b, g.class_attribute)].push_back(b.id);
  if (g.class_size > 0)
    for (const std::string& m : g.classes)
      if (by[m].size() != g.class_size)
        throw WorldError("generate_repetition: the catalogue needs " + std::to_string(g.class_size) + " objects of " +
                         m + ", has " + std::to_string(by[m].size()));
  // Enough of each class for every task's take.
  for (const std::string& m : g.classes) {
    size_t need = 0;
    for (const auto& [c, n] : g.train.take)
      if (c == m) need += n * g.train.tasks;
    for (const auto& [c, n] : g.test.take)
      if (c == m) need += n;
    if (need > by[m].size())
      throw WorldError("generate_repetition: the deal takes " + std::to_string(need) + " objects of " + m +
                       ", the catalogue has " + std::to_string(by[m].size()));
  }
  Rng rng(derive_seed(seed, uint64_t(rep), 1));
  for (const std::string& m : g.classes) rng.shuffle(by[m]);

  Repetition r;
  r.index = rep;
  std::vector<std::string> train_blocked, test_blocked;
  for (const auto& choice : g.place_choices) {
    const std::string& pick = choice[rng.below(choice.size())];
    r.train_places.push_back(pick);
    test_blocked.push_back(pick);
    for (const std::string& p : choice)
      if (p != pick) train_blocked.push_back(p);
  }
  std::sort(train_blocked.begin(), train_blocked.end());
  std::sort(test_blocked.begin(), test_blocked.end());

  auto take = [&](std::vector<int>& pool, size_t n, std::vector<int>& into) {
    for (size_t i = 0; i < n; ++i) {
      into.push_back(pool.back());
      pool.pop_back();
    }
  };
  const size_t n_tasks = g.train.tasks + 1;
  std::vector<Task> tasks(n_tasks);
  for (size_t t = 0; t < n_tasks; ++t) {
    Task& k = tasks[t];
    k.test = t + 1 == n_tasks;
    const world::Generator::Deal& d = k.test ? g.test : g.train;
    k.name = "rep" + std::to_string(rep) + (k.test ? "/test" : "/task" + std::to_string(t));
    for (const auto& [c, n] : d.take) {
      if (d.distinct.empty()) {
        take(by[c], n, k.blocks);
        continue;
      }
      // n objects of class c that all differ in attribute d.distinct: the last ones of the
      // shuffled pool that do, the rest of the pool kept in its order.
      if (cat.attribute(d.distinct) < 0)
        throw WorldError("generate_repetition: generator " + std::string(k.test ? "test" : "train") +
                         ".distinct: the catalogue has no attribute \"" + d.distinct + "\"");
      std::set<std::string> seen_values;
      std::vector<int>& pool = by[c];
      size_t got = 0;
      for (size_t i = pool.size(); i-- > 0 && got < n;) {
        if (!seen_values.insert(cat.value(cat.at(pool[i]), d.distinct)).second) continue;
        k.blocks.push_back(pool[i]);
        pool.erase(pool.begin() + long(i));
        ++got;
      }
      if (got < n)
        throw WorldError("generate_repetition: " + k.name + " needs " + std::to_string(n) + " objects of " + c +
                         " that differ in " + d.distinct + ", the catalogue has " + std::to_string(got) + " left");
    }
    k.heights = d.goal;
    k.blocked = k.test ? test_blocked : train_blocked;
  }
  // The distractors: every object left over, of every class, shuffled together.
  std::vector<int> rest;
  for (const std::string& m : g.classes) rest.insert(rest.end(), by[m].begin(), by[m].end());
  std::sort(rest.begin(), rest.end());
  size_t need = g.train.distractors * g.train.tasks + g.test.distractors;
  if (need > rest.size())
    throw WorldError("generate_repetition: the deal needs " + std::to_string(need) + " distractors, " +
                     std::to_string(rest.size()) + " objects are left");
  rng.shuffle(rest);
  for (size_t t = 0; t < n_tasks; ++t) {
    Task& k = tasks[t];
    take(rest, k.test ? g.test.distractors : g.train.distractors, k.distractors);
    k.blocks.insert(k.blocks.end(), k.distractors.begin(), k.distractors.end());
    std::sort(k.blocks.begin(), k.blocks.end());
    std::sort(k.distractors.begin(), k.distractors.end());
  }
  r.test = tasks.back();
  add_spares(r.test, world, derive_seed(seed, uint64_t(rep), 2), spares);
  tasks.pop_back();
  r.train = std::move(tasks);
  return r;
}

std::string task_facts(const Task& task, const World& world) {
  const Catalogue& cat = world.catalogue;
  const world::TaskSpec& spec = world.spec;
  std::ostringstream o;
  o << "% task " << task.name << "\n";
  for (int id : task.blocks) o << spec.object_pred << "(" << cat.at(id).constant << ").\n";
  for (int id : task.blocks) {
    const Block& b = cat.at(id);
    for (size_t i = 0; i < cat.attributes.size(); ++i)
      if (!cat.attributes[i].withheld_for_distractors || !task.is_distractor(id))
        o << cat.attributes[i].name << "(" << b.constant << "," << b.values[i] << ").\n";
  }
  for (const std::string& s : task.blocked) o << spec.blocked_pred << "(" << s << ").\n";
  o << spec.goal_pred << "([";
  for (size_t i = 0; i < task.heights.size(); ++i) o << (i ? "," : "") << task.heights[i];
  o << "]).\n";
  return o.str();
}

}  // namespace strata::domain
