// Shard folders of the robustness run and of the paper's experiment: writing them, recognising
// them, and merging them into the one-machine run's files (see merge_kinds.hpp).
#include "merge_kinds.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "cli.hpp"
#include "strata/domain/demos.hpp"
#include "output.hpp"
#include "strata/domain/experiment.hpp"
#include "strata/domain/world.hpp"
#if STRATA_CLI_PERCEPTION
#include "strata/domain/robustness.hpp"
#include "strata/perception/perception.hpp"
#endif

namespace strata::cli {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

constexpr int kFormat = 1;  // shard.json's format; a merge refuses any other

// A field of a digest: its length, then its bytes, so that no two different field lists hash
// the same concatenation.
void feed(std::string& key, std::string_view bytes) {
  key += std::to_string(bytes.size());
  key += ':';
  key.append(bytes.data(), bytes.size());
}

// --- reading shard folders ---

std::optional<json> try_manifest(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec) || !fs::is_regular_file(dir / "shard.json", ec)) return std::nullopt;
  try {
    json j = json::parse(read_text((dir / "shard.json").string()));
    if (j.is_object() && j.contains("kind") && j["kind"].is_string()) return j;
  } catch (const std::exception&) {
  }
  return std::nullopt;
}

struct Shard {
  std::string dir;
  json manifest;
  size_t index = 0, count = 0;
};

[[noreturn]] void refuse(const std::string& what) { throw std::runtime_error(what); }

size_t get_size(const json& j, const char* name, const std::string& where) {
  auto it = j.find(name);
  if (it == j.end() || !it->is_number_unsigned()) refuse(where + ": no non-negative integer \"" + name + "\"");
  return it->get<size_t>();
}

const json& get_field(const json& j, const char* name, const std::string& where) {
  auto it = j.find(name);
  if (it == j.end()) refuse(where + ": no field \"" + name + "\"");
  return *it;
}

// Every shard's manifest, checked as one set: the same kind and count, each shard once, none
// missing, and each part's digest equal to shard 0's. Sorted by shard number.
std::vector<Shard> load_shards(const std::string& kind, const std::vector<std::string>& dirs,
                               const std::vector<std::pair<std::string, std::string>>& parts) {
  if (dirs.empty()) refuse("no shard folders given");
  std::vector<Shard> shards;
  for (const std::string& d : dirs) {
    const fs::path dir(d);
    const std::string mpath = (dir / "shard.json").string();
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) refuse(d + ": not a folder (a shard is the folder a --shard run wrote)");
    json m;
    try {
      m = json::parse(read_text(mpath));
    } catch (const json::exception& e) {
      refuse(mpath + ": not JSON: " + e.what());
    }
    if (!m.is_object() || !m.contains("kind") || !m["kind"].is_string()) refuse(mpath + ": no \"kind\"");
    if (m["kind"] != kind)
      refuse(mpath + ": a shard of kind \"" + m["kind"].get<std::string>() + "\", not \"" + kind +
             "\" as the first shard (" + dirs[0] + ")");
    if (!m.contains("format") || m["format"] != kFormat)
      refuse(mpath + ": shard format " + (m.contains("format") ? m["format"].dump() : "none") +
             ", this strata reads format " + std::to_string(kFormat));
    Shard s;
    s.dir = d;
    s.index = get_size(m, "shard", mpath);
    s.count = get_size(m, "shards", mpath);
    if (s.count == 0 || s.index >= s.count) refuse(mpath + ": shard " + std::to_string(s.index) + " of " + std::to_string(s.count) + " does not exist");
    s.manifest = std::move(m);
    shards.push_back(std::move(s));
  }
  const size_t n = shards[0].count;
  for (const Shard& s : shards)
    if (s.count != n)
      refuse("the shards come from different splits: " + shards[0].dir + " is shard " + std::to_string(shards[0].index) +
             " of " + std::to_string(n) + ", " + s.dir + " is shard " + std::to_string(s.index) + " of " +
             std::to_string(s.count));
  std::vector<const Shard*> by_index(n, nullptr);
  for (const Shard& s : shards) {
    if (by_index[s.index])
      refuse("shard " + std::to_string(s.index) + " of " + std::to_string(n) + " is given twice: " + by_index[s.index]->dir +
             " and " + s.dir);
    by_index[s.index] = &s;
  }
  for (size_t i = 0; i < n; ++i)
    if (!by_index[i]) refuse("shard " + std::to_string(i) + " of " + std::to_string(n) + " is missing");
  std::sort(shards.begin(), shards.end(), [](const Shard& a, const Shard& b) { return a.index < b.index; });
  for (const Shard& s : shards) {
    const std::string mpath = (fs::path(s.dir) / "shard.json").string();
    const json& dg = get_field(s.manifest, "digest", mpath);
    // The options' digest is of the options written beside it: an edited manifest is refused.
    if (!dg.contains("options") || dg["options"] != fnv1a_hex(get_field(s.manifest, "options", mpath).dump()))
      refuse(mpath + ": the options do not match their digest (the manifest was edited or damaged)");
    for (const auto& [part, says] : parts) {
      const json& mine = get_field(dg, part.c_str(), mpath);
      if (&s == &shards[0] || mine == shards[0].manifest["digest"][part]) continue;
      refuse("shard " + std::to_string(s.index) + "'s " + part + " " + says + " from shard 0's (" + s.dir + " against " +
             shards[0].dir + ")");
    }
  }
  return shards;
}

// records.jsonl of a shard: its lines, each passed to `take` with "PATH:LINE" for errors.
template <class F>
void read_records(const Shard& s, F take) {
  const std::string path = (fs::path(s.dir) / "records.jsonl").string();
  std::istringstream in(read_text(path));
  std::string line;
  for (size_t no = 1; std::getline(in, line); ++no) {
    if (line.empty()) continue;
    const std::string where = path + ":" + std::to_string(no);
    try {
      take(line, where);
    } catch (const world::WorldError& e) {
      refuse(where + ": " + e.what());
    } catch (const json::exception& e) {
      refuse(where + ": " + e.what());
    }
  }
}

void write_shard_files(const std::string& dir, const std::string& records, const json& manifest) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir + ": cannot create: " + ec.message());
  // shard.json last: a folder that holds it is whole
  write_file_atomic((fs::path(dir) / "records.jsonl").string(), records);
  write_file_atomic((fs::path(dir) / "shard.json").string(), manifest.dump(2) + "\n");
}

// --- the paper's experiment ---

json experiment_options_json(const domain::ExperimentOptions& given) {
  const domain::ExperimentOptions o = domain::normalized_experiment_options(given);
  return {{"reps", o.reps},          {"seed", o.seed},
          {"fractions", o.fractions}, {"select", o.select},
          {"timeout", o.learn.timeout}, {"negative_rate", o.negative_rate}};
}

domain::ExperimentOptions experiment_options_from(const json& j, const std::string& where) {
  domain::ExperimentOptions o;
  try {
    o.reps = j.at("reps").get<int>();
    o.seed = j.at("seed").get<uint64_t>();
    o.fractions = j.at("fractions").get<std::vector<double>>();
    o.select = j.at("select").get<std::string>();
    o.learn.timeout = j.at("timeout").get<double>();
    o.negative_rate = j.at("negative_rate").get<std::map<std::string, double>>();
  } catch (const json::exception& e) {
    refuse(where + ": unusable options: " + e.what());
  }
  return o;
}

}  // namespace

std::string world_digest(const domain::World& w) {
  std::string key;
  for (const std::string* t : {&w.bk, &w.h_gt, &w.objective}) feed(key, *t);
  for (const world::Attribute& a : w.catalogue.attributes) {
    feed(key, a.name + (a.withheld_for_distractors ? "/withheld" : ""));
    for (const std::string& x : a.values) feed(key, x);
  }
  for (const auto* v : {&w.levels, &w.sites})
    for (const std::string& x : *v) feed(key, x);
  for (const world::Block& b : w.catalogue.blocks) {
    for (const std::string& x : {std::to_string(b.id), b.constant}) feed(key, x);
    for (const std::string& x : b.values) feed(key, x);
  }
  // The manifest's parts the experiment reads: facts, example templates, rule match, generator.
  const world::TaskSpec& t = w.spec;
  for (const std::string& x : {t.name, t.object_pred, t.blocked_pred, t.goal_pred}) feed(key, x);
  for (const auto& e : t.examples) feed(key, e.each + " " + e.atom);
  for (const auto& q : t.rule_match) {
    feed(key, q.atom);
    for (const auto& v : q.vars) feed(key, v.name + " " + v.domain + " " + std::to_string(v.max_length));
  }
  for (const auto& [k, v] : t.negative_rate) feed(key, k + "=" + std::to_string(v));
  feed(key, json(t.generator.classes).dump() + json(t.generator.place_choices).dump() + t.generator.class_attribute);
  for (const auto* d : {&t.generator.train, &t.generator.test})
    feed(key, std::to_string(d->tasks) + json(d->take).dump() + std::to_string(d->distractors) + json(d->goal).dump() +
                  d->distinct);
  for (const domain::Stage& st : w.stages) {
    for (const std::string& x : {st.target, st.bias_file, st.bias}) feed(key, x);
    for (const std::string& x : st.inject) feed(key, x);
  }
  feed(key, w.anchor);
  return fnv1a_hex(key);
}

ShardSpec parse_shard(const std::string& value) {
  const auto slash = value.find('/');
  auto number = [&](const std::string& t, size_t& out) {
    if (t.empty() || t.size() > 9 || t.find_first_not_of("0123456789") != std::string::npos) return false;
    out = std::strtoul(t.c_str(), nullptr, 10);
    return true;
  };
  ShardSpec s;
  if (slash == std::string::npos || !number(value.substr(0, slash), s.index) ||
      !number(value.substr(slash + 1), s.count) || s.count == 0 || s.index >= s.count)
    throw UsageError("--shard takes I/N with 0 <= I < N, e.g. 0/4; got '" + value + "'");
  return s;
}

std::string fnv1a_hex(std::string_view bytes) {
  char b[17];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(domain::stable_hash(std::string(bytes))));
  return b;
}

std::string perception_data_digest(const std::string& task_dir) {
  std::string files;
  for (const char* f : {"world.json", "catalogue.json"}) {
    feed(files, f);
    feed(files, read_text(task_dir + "/" + f));
  }
  return fnv1a_hex(files);
}

bool is_robustness_shard(const fs::path& input) {
  auto m = try_manifest(input);
  return m && (*m)["kind"] == "robustness";
}

bool is_experiment_shard(const fs::path& input) {
  auto m = try_manifest(input);
  return m && (*m)["kind"] == "experiment";
}

void write_experiment_shard(const std::string& dir, const ShardSpec& spec, const domain::World& world,
                            const domain::ExperimentOptions& opts, const std::vector<domain::ExperimentTaskRecord>& records) {
  const json options = experiment_options_json(opts);
  const domain::ExperimentShape shape = domain::experiment_shape(world, opts);
  std::vector<int> reps;
  for (int r = 0; r < opts.reps; ++r)
    if (size_t(r) % spec.count == spec.index) reps.push_back(r);
  std::string lines;
  for (const auto& r : records) lines += domain::experiment_record_json(r) + "\n";
  json manifest = {{"kind", "experiment"},
                   {"format", kFormat},
                   {"shard", spec.index},
                   {"shards", spec.count},
                   {"reps", opts.reps},
                   {"reps_run", reps},
                   {"options", options},
                   {"shape", {{"targets", shape.targets}, {"tasks_per_rep", shape.tasks_per_rep},
                              {"reference_name", shape.reference_name}, {"reference", shape.reference}}},
                   {"digest", {{"options", fnv1a_hex(options.dump())}, {"world", world_digest(world)}}}};
  write_shard_files(dir, lines, manifest);
}

int merge_experiment_shards(const std::string& out_dir, const std::vector<std::string>& shard_dirs) {
  std::vector<Shard> shards = load_shards("experiment", shard_dirs, {{"options", "differ"}, {"world", "differs"}});
  const std::string m0 = (fs::path(shards[0].dir) / "shard.json").string();
  const domain::ExperimentOptions o = experiment_options_from(shards[0].manifest["options"], m0);
  domain::ExperimentShape shape;
  try {
    shape.targets = shards[0].manifest.at("shape").at("targets").get<std::vector<std::string>>();
    shape.tasks_per_rep = shards[0].manifest.at("shape").at("tasks_per_rep").get<size_t>();
    shape.reference_name = shards[0].manifest.at("shape").at("reference_name").get<std::string>();
    shape.reference = shards[0].manifest.at("shape").at("reference").get<std::map<std::string, double>>();
  } catch (const json::exception& e) {
    refuse(m0 + ": unusable \"shape\": " + e.what());
  }
  std::vector<domain::ExperimentTaskRecord> all;
  for (const Shard& s : shards) {
    const std::string mpath = (fs::path(s.dir) / "shard.json").string();
    std::vector<int> expect;
    for (int r = 0; r < o.reps; ++r)
      if (size_t(r) % s.count == s.index) expect.push_back(r);
    if (s.manifest.value("reps_run", json()) != json(expect))
      refuse(mpath + ": shard " + std::to_string(s.index) + " of " + std::to_string(s.count) +
             " ran other repetitions than that shard runs");
    std::map<int, std::set<int>> tasks;  // rep -> its training tasks recorded
    read_records(s, [&](const std::string& line, const std::string& where) {
      domain::ExperimentTaskRecord r = domain::experiment_record_from_json(line);
      if (!std::binary_search(expect.begin(), expect.end(), r.rep))
        refuse(where + ": repetition " + std::to_string(r.rep) + " is not one of shard " + std::to_string(s.index) + "'s");
      if (!tasks[r.rep].insert(r.task).second)
        refuse(where + ": rep " + std::to_string(r.rep) + " task " + std::to_string(r.task) + " is recorded twice");
      all.push_back(std::move(r));
    });
    for (int r : expect) {
      size_t have = 0;
      for (int t : tasks[r]) have += t >= 0 && size_t(t) < shape.tasks_per_rep;
      if (have != shape.tasks_per_rep)
        refuse("shard " + std::to_string(s.index) + " (" + s.dir + ") is incomplete: repetition " + std::to_string(r) +
               " has " + std::to_string(have) + " of its " + std::to_string(shape.tasks_per_rep) + " training tasks");
    }
  }
  domain::ExperimentResult res;
  try {
    res = domain::summarize_experiment(o, shape, std::move(all));
  } catch (const world::WorldError& e) {
    refuse(std::string("the shards do not make a whole run: ") + e.what());
  }
  return finish_experiment(out_dir, o, res);
}

// --- the robustness run ---

#if STRATA_CLI_PERCEPTION

namespace {

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

json robustness_options_json(const domain::RobustnessOptions& o) {
  return {{"knobs", o.knobs}, {"levels", o.levels}, {"scenes", o.scenes}, {"spares", o.spares},
          {"seed", o.seed},   {"mode", o.mode},     {"heights", o.heights}, {"rules_name", o.rules_name},
          {"summary", o.summary}};
}

domain::RobustnessOptions robustness_options_from(const json& j, const std::string& where) {
  domain::RobustnessOptions o;
  try {
    o.knobs = j.at("knobs").get<std::vector<std::string>>();
    o.levels = j.at("levels").get<std::vector<double>>();
    o.scenes = j.at("scenes").get<int>();
    o.spares = j.at("spares").get<int>();
    o.seed = j.at("seed").get<uint64_t>();
    o.mode = j.at("mode").get<std::string>();
    o.heights = j.at("heights").get<std::vector<int>>();
    o.rules_name = j.at("rules_name").get<std::string>();
    o.summary = j.at("summary").get<bool>();
    domain::check_robustness_options(o);
  } catch (const json::exception& e) {
    refuse(where + ": unusable options: " + e.what());
  } catch (const world::WorldError& e) {
    refuse(where + ": unusable options: " + e.what());
  }
  return o;
}

// The digests of what determines a robustness run's records, part by part.
json robustness_digest(const domain::RobustnessOptions& o) {
  const std::string data = perception::task_folder(o.data_dir.empty() ? world::default_data_dir() : o.data_dir);
  std::error_code ec;
  const bool own = fs::exists(fs::path(data) / "task.json", ec) && data != world::default_data_dir() + "/block_assembly";
  const domain::World loaded = own ? domain::load_world(data) : domain::World{};
  const domain::World& w = own ? loaded : domain::embedded_world();
  // the program every scene is planned under (bk, the rules, the objective)
  const std::string rules = w.bk + "\n" + (o.rules.empty() ? w.h_gt : o.rules) + "\n" + w.objective + "\n";
  const std::string cal = o.calibration.empty() ? data + "/calibration.json" : o.calibration;
  return {{"options", fnv1a_hex(robustness_options_json(o).dump())},
          {"rules", fnv1a_hex(rules)},
          {"calibration", fnv1a_hex(read_text(cal))},
          {"data", perception_data_digest(data)},
          {"world", world_digest(w)}};
}

}  // namespace

void write_robustness_shard(const std::string& dir, const ShardSpec& spec, const domain::RobustnessOptions& opts,
                            const std::vector<domain::RobustnessCell>& cells) {
  json list = json::array();
  std::string lines;
  for (const domain::RobustnessCell& c : cells) {
    list.push_back({{"cell", c.index}, {"knob", opts.knobs[c.knob]}, {"level", opts.levels[c.level]}});
    for (const domain::SceneRecord& r : c.records)
      lines += json({{"cell", c.index}, {"record", json::parse(domain::scene_record_json(r))}}).dump() + "\n";
  }
  json manifest = {{"kind", "robustness"},
                   {"format", kFormat},
                   {"shard", spec.index},
                   {"shards", spec.count},
                   {"cells", list},
                   {"options", robustness_options_json(opts)},
                   {"digest", robustness_digest(opts)}};
  write_shard_files(dir, lines, manifest);
}

int merge_robustness_shards(const std::string& out_dir, const std::vector<std::string>& shard_dirs) {
  std::vector<Shard> shards = load_shards(
      "robustness", shard_dirs,
      {{"options", "differ"}, {"rules", "differ"}, {"calibration", "differs"}, {"data", "differs"}, {"world", "differs"}});
  const std::string m0 = (fs::path(shards[0].dir) / "shard.json").string();
  const domain::RobustnessOptions o = robustness_options_from(shards[0].manifest["options"], m0);
  const size_t levels = o.levels.size(), ncells = domain::robustness_cell_count(o), scenes = size_t(o.scenes);
  auto cell_name = [&](size_t c) {
    return "cell " + std::to_string(c) + " (knob " + o.knobs[c / levels] + ", level " + num(o.levels[c % levels]) + ")";
  };
  std::vector<std::vector<domain::SceneRecord>> by_knob(o.knobs.size());
  for (const Shard& s : shards) {
    const std::string mpath = (fs::path(s.dir) / "shard.json").string();
    std::vector<size_t> expect, listed;
    for (size_t c = 0; c < ncells; ++c)
      if (c % s.count == s.index) expect.push_back(c);
    try {
      for (const json& c : get_field(s.manifest, "cells", mpath)) listed.push_back(c.at("cell").get<size_t>());
    } catch (const json::exception& e) {
      refuse(mpath + ": unusable \"cells\": " + e.what());
    }
    if (listed != expect)
      refuse(mpath + ": shard " + std::to_string(s.index) + " of " + std::to_string(s.count) +
             " ran other cells than that shard runs");
    std::map<size_t, std::set<int>> seen;  // cell -> its scenes recorded
    read_records(s, [&](const std::string& line, const std::string& where) {
      const json j = json::parse(line);
      const size_t c = j.at("cell").get<size_t>();
      if (!std::binary_search(expect.begin(), expect.end(), c))
        refuse(where + ": cell " + std::to_string(c) + " is not one of shard " + std::to_string(s.index) + "'s cells");
      domain::SceneRecord r = domain::scene_record_from_json(j.at("record").dump());
      if (r.level_index != int(c % levels))
        refuse(where + ": a record of " + cell_name(c) + " is at level #" + std::to_string(r.level_index));
      if (r.scene < 0 || size_t(r.scene) >= scenes)
        refuse(where + ": " + cell_name(c) + " has no scene " + std::to_string(r.scene) + " (" + std::to_string(scenes) +
               " scenes per level)");
      if (!seen[c].insert(r.scene).second)
        refuse(where + ": " + cell_name(c) + ": scene " + std::to_string(r.scene) + " is recorded twice");
      by_knob[c / levels].push_back(std::move(r));
    });
    for (size_t c : expect)
      if (seen[c].size() != scenes)
        refuse("shard " + std::to_string(s.index) + " (" + s.dir + ") is incomplete: " + cell_name(c) + " has " +
               std::to_string(seen[c].size()) + " of its " + std::to_string(scenes) + " scenes");
  }
  domain::RobustnessResult res;
  try {
    for (size_t k = 0; k < o.knobs.size(); ++k)
      res.sweeps.push_back(domain::summarize_sweep(o.knobs[k], std::move(by_knob[k]), o));
  } catch (const world::WorldError& e) {
    refuse(std::string("the shards do not make a whole run: ") + e.what());
  }
  return finish_robustness(out_dir, o, res, true);
}

#else  // strata without perception: strata-perception merges robustness shards

int merge_robustness_shards(const std::string& out_dir, const std::vector<std::string>& shard_dirs) {
  std::vector<std::string> args{"--out", out_dir};
  args.insert(args.end(), shard_dirs.begin(), shard_dirs.end());
  return run_in_perception("merge", args);
}

#endif

}  // namespace strata::cli
