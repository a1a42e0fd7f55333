// The block-assembly world: data, stages, the task generator.
#include "strata/domain/world.hpp"

#include <algorithm>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "embedded_data.hpp"

namespace strata::domain {

namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw WorldError(path + ": cannot open");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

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

const World& embedded_world() {
  static const World w = [] {
    World x;
    auto get = [](const std::string& name) {
      for (const auto& f : embedded_files())
        if (f.name == name) return std::string(f.text);
      throw WorldError("embedded world: no file " + name);
    };
    x.bk = get("bk.pl");
    x.h_gt = get("h_gt.pl");
    x.objective = get("objective.pl");
    x.catalogue = Catalogue::parse(get("catalogue.json"), "catalogue.json");
    x.stages = parse_stages(get("stages.txt"), "stages.txt", get);
    return x;
  }();
  return w;
}

World load_world(const std::string& dir) {
  World x;
  x.bk = read_text(dir + "/bk.pl");
  x.h_gt = read_text(dir + "/h_gt.pl");
  x.objective = read_text(dir + "/objective.pl");
  x.catalogue = Catalogue::parse(read_text(dir + "/catalogue.json"), dir + "/catalogue.json");
  x.stages = parse_stages(read_text(dir + "/stages.txt"), dir + "/stages.txt",
                          [&](const std::string& p) { return read_text(dir + "/" + p); });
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

void add_spares(Task& task, const Catalogue& cat, uint64_t seed, int spares) {
  if (spares <= 0) return;
  Rng rng(seed);
  std::set<int> in_task(task.blocks.begin(), task.blocks.end());
  std::vector<std::string> needed;  // the materials the task's (non-distractor) blocks have
  for (int id : task.blocks)
    if (!task.is_distractor(id) && std::find(needed.begin(), needed.end(), cat.at(id).material) == needed.end())
      needed.push_back(cat.at(id).material);
  std::sort(needed.begin(), needed.end());
  auto look = [&](const Block& b) { return b.color + "/" + b.shape; };
  std::vector<int> added;
  for (const std::string& m : needed) {
    // colour/shape pairs that needed blocks of the other materials show
    std::set<std::string> others;
    for (int id : task.blocks)
      if (!task.is_distractor(id) && cat.at(id).material != m) others.insert(look(cat.at(id)));
    std::vector<int> alike, rest;
    for (const Block& b : cat.blocks)
      if (b.material == m && !in_task.count(b.id)) (others.count(look(b)) ? alike : rest).push_back(b.id);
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

Repetition generate_repetition(const Catalogue& cat, uint64_t seed, int rep, int spares) {
  std::map<std::string, std::vector<int>> by;
  for (const Block& b : cat.blocks) by[b.material].push_back(b.id);
  for (const char* m : {"stone", "brick", "glass", "wood"})
    if (by[m].size() != 15)
      throw WorldError(std::string("generate_repetition: the catalogue needs 15 blocks of ") + m + ", has " +
                       std::to_string(by[m].size()));
  Rng rng(derive_seed(seed, uint64_t(rep), 1));
  for (const char* m : {"stone", "brick", "glass", "wood"}) rng.shuffle(by[m]);

  Repetition r;
  r.index = rep;
  r.train_h = rng.below(2) ? "s23" : "s21";
  r.train_v = rng.below(2) ? "s32" : "s12";
  std::string other_h = r.train_h == "s21" ? "s23" : "s21";
  std::string other_v = r.train_v == "s12" ? "s32" : "s12";

  auto take = [&](std::vector<int>& pool, size_t n, std::vector<int>& into) {
    for (size_t i = 0; i < n; ++i) {
      into.push_back(pool.back());
      pool.pop_back();
    }
  };
  std::vector<Task> tasks(5);
  for (int t = 0; t < 5; ++t) {
    Task& k = tasks[size_t(t)];
    k.test = t == 4;
    k.name = "rep" + std::to_string(rep) + (k.test ? "/test" : "/task" + std::to_string(t));
    take(by["stone"], 3, k.blocks);
    take(by["brick"], 3, k.blocks);
    take(by["glass"], 2, k.blocks);
    if (k.test) take(by["wood"], 1, k.blocks);
    k.heights = k.test ? std::vector<int>{2, 3, 4} : std::vector<int>{2, 3, 3};
    k.blocked = k.test ? std::vector<std::string>{r.train_h, r.train_v} : std::vector<std::string>{other_h, other_v};
    std::sort(k.blocked.begin(), k.blocked.end());
  }
  // The distractors: every block left over (5 glass, 14 wood), shuffled together.
  std::vector<int> rest = by["glass"];
  rest.insert(rest.end(), by["wood"].begin(), by["wood"].end());
  std::sort(rest.begin(), rest.end());
  rng.shuffle(rest);
  for (int t = 0; t < 5; ++t) {
    Task& k = tasks[size_t(t)];
    take(rest, k.test ? 3 : 4, k.distractors);
    k.blocks.insert(k.blocks.end(), k.distractors.begin(), k.distractors.end());
    std::sort(k.blocks.begin(), k.blocks.end());
    std::sort(k.distractors.begin(), k.distractors.end());
  }
  r.test = tasks[4];
  add_spares(r.test, cat, derive_seed(seed, uint64_t(rep), 2), spares);
  tasks.pop_back();
  r.train = std::move(tasks);
  return r;
}

std::string task_facts(const Task& task, const Catalogue& cat) {
  std::ostringstream o;
  o << "% task " << task.name << "\n";
  for (int id : task.blocks) o << "block(" << cat.at(id).constant << ").\n";
  for (int id : task.blocks) {
    const Block& b = cat.at(id);
    o << "color(" << b.constant << "," << b.color << ").\n";
    o << "shape(" << b.constant << "," << b.shape << ").\n";
    if (!task.is_distractor(id)) o << "material(" << b.constant << "," << b.material << ").\n";
  }
  for (const std::string& s : task.blocked) o << "blocked(" << s << ").\n";
  o << "goal_heights([";
  for (size_t i = 0; i < task.heights.size(); ++i) o << (i ? "," : "") << task.heights[i];
  o << "]).\n";
  return o.str();
}

}  // namespace strata::domain
