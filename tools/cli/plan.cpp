// strata plan: the most probable goal-satisfying plan from weighted atoms (or an image).
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "cli.hpp"
#include "strata/domain/demos.hpp"
#include "strata/plan/plan.hpp"
#include "strata/domain/experiment.hpp"
#include "strata/domain/world.hpp"
#include "strata/world/vocabulary.hpp"
// The image paths (plan --atoms IMAGE, batch) are compiled into strata-perception alone; strata
// hands them to it (tools/CMakeLists.txt).
#if STRATA_CLI_PERCEPTION

#include "image.hpp"
#include "strata/perception/perception.hpp"
#endif
#include "batch_shard.hpp"
#include "merge_kinds.hpp"
#include "output.hpp"
#include "task.hpp"
#include "strata/logic/io.hpp"

namespace strata::cli {

namespace fs = std::filesystem;

namespace {

#if STRATA_CLI_PERCEPTION
// --population: the scenes the attribute probabilities are calibrated for (PerceiveOptions).
perception::PerceiveOptions perceive_options(const Args& a) {
  perception::PerceiveOptions po;
  po.population = population_option(a.get_or("population", "spares"));
  return po;
}
#endif

std::vector<int> parse_heights(const std::string& s) {
  std::vector<int> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    long v = std::strtol(item.c_str(), &end, 10);
    if (item.empty() || *end != 0 || v <= 0 || v > 64) throw UsageError("--heights takes positive integers, e.g. 2,3,4");
    out.push_back(int(v));
  }
  if (out.empty()) throw UsageError("--heights takes positive integers, e.g. 2,3,4");
  return out;
}

// The options strata plan and strata batch share: goal, alternatives, floor, limits, grounding.
plan::PlanOptions plan_options(const Args& a, size_t default_k) {
  plan::PlanOptions o;
  const domain::World& w = task_world(a);
  o.objective = w.spec.objective;
  o.heights = w.spec.generator.test.goal;  // the task's test goal, unless --heights
  if (auto h = a.get("heights")) o.heights = parse_heights(*h);
  o.k = a.get_u64("k", default_k);
  o.min_prob = a.get_double("min-prob", 0);
  if (o.min_prob < 0 || o.min_prob > 1) throw UsageError("--min-prob takes a probability in [0,1]");
  o.timeout = a.get_seconds("timeout", kPlan.timeout);
  o.max_expansions = a.get_u64("max-expansions", o.max_expansions);
  o.max_candidates = a.get_u64("max-candidates", o.max_candidates);
  o.max_steps = a.get_u64("max-steps", o.max_steps);
  o.max_memory_mb = a.get_u64("max-memory", o.max_memory_mb);
  if (o.max_memory_mb > (uint64_t(1) << 40)) throw UsageError("--max-memory is above 2^40 MB");
  o.lineage_steps = a.get_u64("lineage-steps", o.lineage_steps);
  o.grounding = a.get_or("grounding", "auto");
  if (o.grounding != "auto" && o.grounding != "lineage" && o.grounding != "problog")
    throw UsageError("--grounding takes auto, lineage or problog");
  return o;
}

// The background knowledge / the objective (the task's files: bk.pl, objective.pl): the option,
// else the file of that name next to the rules, else the task folder's.
std::string companion(const Args& a, const std::string& opt, const std::string& rules) {
  if (auto v = a.get(opt)) return *v == "none" ? "" : *v;
  const domain::World& w = task_world(a);
  const std::string file = opt == "bk" ? w.spec.background : w.spec.objective_file;
  std::error_code ec;
  fs::path next = fs::path(rules).parent_path() / fs::path(file).filename();
  if (!a.has("task") && !a.has("world") && fs::exists(next, ec)) return next.string();
  fs::path p = fs::path(task_folder(a)) / file;
  if (fs::exists(p, ec)) return p.string();
  throw UsageError("cannot find " + file + " (give --" + opt + " FILE, or --" + opt + " none)");
}

}  // namespace

#if STRATA_CLI_PERCEPTION
// The rules `strata train` learns from the task's generated demonstrations, learned on first use
// and cached in $XDG_CACHE_HOME/strata (or ~/.cache/strata) under the task's world_digest, so
// that a different task, or a changed one, is never served stale rules.
std::string learned_rules_cached(const domain::World& w, bool quiet) {  // (strata batch and submit)
  const std::string digest = world_digest(w);  // every part of the task the learned rules depend on
  fs::path dir;
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) dir = fs::path(x) / "strata";
  else if (const char* home = std::getenv("HOME"); home && *home) dir = fs::path(home) / ".cache" / "strata";
  else dir = fs::temp_directory_path() / "strata-cache";
  const std::string name = "rules-seed1-" + digest + ".pl";
  fs::path path = dir / name;
  std::error_code ec;
  // An entry is whole when it ends with kEnd (written last, and atomically renamed into place);
  // anything else -- truncated, emptied, edited -- is rebuilt, never fatal.
  static const std::string kEnd = "% end of strata's rules cache\n";
  bool whole = false;
  if (fs::exists(path, ec)) {
    try {
      std::string text = read_text(path.string());
      whole = text.size() > kEnd.size() && text.compare(text.size() - kEnd.size(), kEnd.size(), kEnd) == 0;
    } catch (const std::exception&) {
    }
    if (!whole && !quiet) std::fprintf(stderr, "strata batch: the cached rules %s are damaged: learning them again\n", path.c_str());
  }
  if (whole) {
    if (!quiet) std::fprintf(stderr, "strata batch: rules learned from the task's generated demonstrations (cached: %s)\n",
                             path.c_str());
    return path.string();
  }
  if (!quiet) std::fprintf(stderr, "strata batch: no --rules: learning them from the task's generated demonstrations...\n");
  domain::TrainResult tr = domain::train_rules(w);
  if (!tr.complete) throw std::runtime_error("learning the default rules failed: a target was not learned");
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir.string() + ": cannot create the cache folder: " + ec.message());
  // atomic (a temporary file renamed into place, removed on failure): concurrent runs each write a whole file
  write_file_atomic(path.string(), tr.text + (tr.text.empty() || tr.text.back() == '\n' ? "" : "\n") + kEnd);
  if (!quiet) std::fprintf(stderr, "strata batch: learned and cached in %s\n", path.c_str());
  return path.string();
}
#endif

namespace {


void print_towers(const plan::Plan& p) {
  for (size_t i = 0; i < p.towers.size(); ++i) {
    std::printf("  tower %zu at %s:", i + 1, p.towers[i].site.c_str());
    for (const auto& b : p.towers[i].blocks) std::printf(" %s", b.c_str());
    std::printf("\n");
  }
}

}  // namespace

int cmd_plan(const std::vector<std::string>& argv) {
  Args a(argv, {"json", "stages"});
  a.check_known({"rules", "atoms", "bk", "objective", "heights", "k", "min-prob", "json", "stages", "timeout",
                 "max-expansions", "max-candidates", "max-steps", "lineage-steps", "data", "task", "calibration", "explain",
                 "grounding", "max-pixels", "max-memory", "population"});
  if (!a.positional().empty()) throw UsageError("unexpected argument " + a.positional()[0]);
  if (!a.has("rules")) throw UsageError("--rules H.pl is required");
  if (!a.has("atoms")) throw UsageError("--atoms ATOMS.pl|IMAGE is required");
  std::string rules_path = *a.get("rules");
  plan::PlanOptions o = plan_options(a, 3);
  o.explain_atoms = a.get_u64("explain", o.explain_atoms);

  std::string program;
  for (const std::string& f : {companion(a, "bk", rules_path), rules_path,
                               companion(a, "objective", rules_path)})
    if (!f.empty()) program += read_text(f) + "\n";

  std::string atoms_path = *a.get("atoms");
  plan::AtomsText at;
  std::string perceived_json;
  if (is_image_path(atoms_path)) {
#if STRATA_CLI_PERCEPTION
    perception::Perceiver perc(perceivable_task_folder(a), a.get_or("calibration", ""),
                               perceive_options(a));
    cv::Mat img = read_image(atoms_path, a.get_u64("max-pixels", kDefaultMaxPixels));
    perception::SceneResult sr = perc.perceive(img);
    at.atoms = sr.grounding.atoms;
    at.groups = sr.grounding.groups;
    perceived_json = perception::to_json(sr.grounding);
#else
    return forward_perception(argv);
#endif
  } else {
    at = plan::parse_atoms(read_text(atoms_path), atoms_path);
  }
  program += at.rest;

  plan::Session session(program, o, rules_path);
  plan::Result r = session.plan(at.atoms, at.groups);

  if (a.has("json")) {
    std::string j = plan::to_json(r);
    if (!perceived_json.empty()) j = "{\"atoms\":" + perceived_json + "," + j.substr(1);
    std::printf("%s\n", j.c_str());
    return r.best ? 0 : 1;
  }
  if (!r.best) {
    std::printf("no plan: %s\n", r.reason.c_str());
  } else {
    const plan::Plan& p = *r.best;
    std::printf("plan: P = %.6f%s\n", p.probability, r.exact ? "" : " (search stopped early: may not be the best)");
    print_towers(p);
    std::printf("actions:");
    for (const auto& x : p.actions) std::printf(" %s", x.to_string().c_str());
    std::printf("\n");
    if (!p.explanation.empty()) {
      std::printf("uncertainty that matters most:\n");
      for (const auto& in : p.explanation)
        std::printf("  %s: p = %.4f; if %s, P = %.6f (+%.6f)\n", in.atom.c_str(), in.p,
                    in.if_true ? "certain" : "ruled out", in.if_true ? in.p_goal_if_true : in.p_goal_if_false, in.gain);
    }
    for (size_t i = 0; i < r.alternatives.size(); ++i) {
      std::printf("alternative %zu: P = %.6f\n", i + 1, r.alternatives[i].probability);
      print_towers(r.alternatives[i]);
    }
    if (!r.avoided.empty()) {
      std::printf("blocks not used:\n");
      for (const auto& x : r.avoided) std::printf("  %s\n", x.text.c_str());
    }
  }
  if (a.has("stages")) {
    std::printf("stages:\n");
    for (const auto* v : {&r.stages.atoms, &r.stages.towers, &r.stages.sites})
      for (const auto& x : *v) std::printf("  %s: %.10g\n", x.atom.c_str(), x.p);
  }
  std::fprintf(stderr, "strata plan: %s grounding, %zu site lists, candidate towers", r.stats.grounding.c_str(),
               r.stats.site_lists);
  for (size_t c : r.stats.candidates) std::fprintf(stderr, " %zu", c);
  std::fprintf(stderr, "; %zu expansions; %.2f ms CPU, %.2f ms wall (generate %.2f, ground %.2f, compile %.2f, search %.2f, explain %.2f)\n",
               r.stats.expansions, r.stats.cpu_ms, r.stats.total_ms, r.stats.generate_ms, r.stats.ground_ms, r.stats.compile_ms,
               r.stats.search_ms, r.stats.explain_ms);
  if (!r.stats.limit_hit.empty()) std::fprintf(stderr, "strata plan: limit %s hit\n", r.stats.limit_hit.c_str());
  return r.best ? 0 : 1;
}

}  // namespace strata::cli

// strata batch: every image of a folder through perception and the planner, one JSON line each.
#if STRATA_CLI_PERCEPTION
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include <nlohmann/json.hpp>

namespace strata::cli {

namespace {

using json = nlohmann::ordered_json;

json plan_json(const plan::Plan& p) { return json::parse(plan::to_json(p)); }

// One image, start to end; never throws (a failure is an error line).
std::string process(const std::string& path, const perception::Perceiver& perc, plan::Session& session,
                    uint64_t max_pixels) {
  using Clock = std::chrono::steady_clock;
  auto ms = [](Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
  json line;
  line["image"] = path;
  try {
    auto t0 = Clock::now();
    cv::Mat img = read_image(path, max_pixels);
    auto t1 = Clock::now();
    perception::SceneResult sr = perc.perceive(img, perc.world().camera.scaled_to(img.cols, img.rows));
    auto t2 = Clock::now();
    plan::Result r = session.plan(sr.grounding.atoms, sr.grounding.groups);
    auto t3 = Clock::now();
    json dets = json::array();
    for (const auto& b : sr.blocks)
      dets.push_back({{"id", b.det.id}, {"p_correct", b.p_correct},
                      {"site", b.det.site.empty() ? json(nullptr) : json(b.det.site)},
                      {"level", b.det.level ? json("z" + std::to_string(b.det.level)) : json(nullptr)}});
    line["detections"] = dets;
    line["atoms"] = json::parse(perception::to_json(sr.grounding));
    if (r.best) {
      line["plan"] = plan_json(*r.best);
    } else {
      line["plan"] = nullptr;
      line["reason"] = r.reason;
    }
    json alts = json::array();
    for (const auto& a : r.alternatives) alts.push_back(plan_json(a));
    line["alternatives"] = alts;
    line["timings"] = {{"read_ms", ms(t0, t1)}, {"perceive_ms", ms(t1, t2)}, {"plan_ms", ms(t2, t3)},
                       {"plan_cpu_ms", r.stats.cpu_ms}};
  } catch (const std::exception& e) {
    line = {{"image", path}, {"error", e.what()}};
  }
  return line.dump() + "\n";
}

bool batch_image(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return e == ".png" || e == ".jpg" || e == ".jpeg" || e == ".pgm";
}

// Images already in `out` (complete lines), which the caller holds locked; a partial last line
// (a killed run) is cut off. Error lines count as done (the same file fails the same way) unless
// `retry_errors`: they are then removed from the file, and their images are done again.
std::set<std::string> resume_done(const std::string& path, LockedOutput& out, bool retry_errors) {
  std::set<std::string> done;
  std::string text = logic::read_file(path, size_t(64) << 30);  // a results file may be large
  std::string kept;  // with retry_errors: the lines kept
  size_t keep = 0, start = 0;
  bool dropped = false;
  while (start < text.size()) {
    size_t nl = text.find('\n', start);
    if (nl == std::string::npos) break;
    try {
      json j = json::parse(text.substr(start, nl - start));
      bool error = j.contains("error");
      if (retry_errors && error) {
        dropped = true;
      } else {
        if (j.contains("image")) done.insert(j["image"].get<std::string>());
        kept.append(text, start, nl + 1 - start);
      }
      keep = nl + 1;
    } catch (const std::exception&) {
      break;  // a damaged line: it and what follows are redone
    }
    start = nl + 1;
  }
  if (dropped) {
    // Rewritten in place, under the lock; a run killed meanwhile loses only lines that the next
    // --resume redoes.
    out.truncate(0);
    out.write(kept);
  } else if (keep < text.size()) {
    out.truncate(keep);
  }
  return done;
}

}  // namespace

int cmd_batch(const std::vector<std::string>& argv0) {
  std::vector<std::string> argv;  // -j N and -jN as --j N
  for (const auto& x : argv0) {
    if (x == "-j") argv.push_back("--j");
    else if (x.rfind("-j", 0) == 0 && x.size() > 2 && x[2] != '-') argv.push_back("--j"), argv.push_back(x.substr(2));
    else argv.push_back(x);
  }
  Args a(argv, {"resume", "strict", "quiet", "retry-errors"});
  a.check_known({"rules", "bk", "objective", "calibration", "out", "j", "resume", "strict", "shard", "heights", "k",
                 "min-prob", "data", "task", "quiet", "timeout", "max-candidates", "max-expansions", "max-steps", "lineage-steps",
                 "grounding", "max-pixels", "retry-errors", "max-memory", "population"});
  if (a.has("retry-errors") && !a.has("resume")) throw UsageError("--retry-errors goes with --resume");
  const uint64_t max_pixels = a.get_u64("max-pixels", kDefaultMaxPixels);
  if (a.positional().size() != 1) throw UsageError("expected one DIR");
  if (!a.has("out")) throw UsageError("--out results.jsonl is required");
  std::string rules_path, out_path = *a.get("out");
  if (auto r = a.get("rules")) {
    rules_path = *r;
  } else {
    rules_path = learned_rules_cached(task_world(a), a.has("quiet"));
  }
  plan::PlanOptions o = plan_options(a, 1);
  (void)perceivable_task_folder(a);  // refused before anything is written
  size_t jobs = a.get_u64("j", std::max(1u, std::thread::hardware_concurrency()));
  if (jobs == 0) throw UsageError("-j takes a positive number");
  const ShardSpec part = a.has("shard") ? parse_shard(*a.get("shard")) : ShardSpec{};
  const size_t shard = part.index, shards = part.count;
  std::string program;
  std::vector<std::string> inputs{a.get_or("calibration", "")};
  for (const std::string& f : {companion(a, "bk", rules_path), rules_path,
                               companion(a, "objective", rules_path)})
    if (!f.empty()) {
      program += read_text(f) + "\n";
      inputs.push_back(f);
    }
  plan::Session check(program, o, rules_path);  // the rules load (errors now, not per image)

  fs::path dir = a.positional()[0];
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw std::runtime_error(dir.string() + ": not a directory");
  std::vector<std::string> all;
  std::map<std::string, std::string> unreadable;  // entries that cannot be read: an error line each
  for (auto it = fs::recursive_directory_iterator(dir, fs::directory_options::skip_permission_denied, ec);
       it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (ec) break;
    std::error_code fe;
    bool regular = it->is_regular_file(fe);
    if (fe && batch_image(it->path())) {
      // a symlink loop, a dangling link: its own error line, and the run goes on
      all.push_back(it->path().string());
      unreadable[it->path().string()] = it->path().string() + ": " + fe.message();
    } else if (regular && batch_image(it->path())) {
      all.push_back(it->path().string());
    }
  }
  if (ec) throw std::runtime_error(dir.string() + ": cannot list the folder: " + ec.message());
  std::sort(all.begin(), all.end());
  inputs.insert(inputs.end(), all.begin(), all.end());
  refuse_output_over_input(out_path, inputs);
  refuse_output_over_input(manifest_path(out_path), inputs);
  std::vector<std::string> files;
  for (size_t i = 0; i < all.size(); ++i)
    if (i % shards == shard) files.push_back(all[i]);
  // What this run is (batch_shard.hpp): --resume and `strata merge` check it.
  BatchManifest manifest;
  manifest.shard = shard;
  manifest.shards = shards;
  manifest.images = files.size();
  manifest.folder = dir.string();
  manifest.folder_images = all.size();
  {
    const std::string task_dir = task_folder(a);
    const std::string calibration = a.get_or("calibration", task_dir + "/calibration.json");
    std::string task = perception_data_digest(task_dir) + '\x1f';
    for (int h : o.heights) task += std::to_string(h) + ",";
    task += '\x1f' + a.get_or("population", "spares");
    char opts[512];
    std::snprintf(opts, sizeof opts, "k=%zu min_prob=%.17g explain=%zu expansions=%zu timeout=%.17g candidates=%zu "
                  "steps=%llu memory=%llu grounding=%s lineage_steps=%llu max_pixels=%llu",
                  o.k, o.min_prob, o.explain_atoms, o.max_expansions, o.timeout, o.max_candidates,
                  (unsigned long long)o.max_steps, (unsigned long long)o.max_memory_mb, o.grounding.c_str(),
                  (unsigned long long)o.lineage_steps, (unsigned long long)max_pixels);
    std::string folder;
    for (const auto& f : all) folder += f + '\n';
    manifest.digest = {{"rules", fnv1a_hex(program)},
                       {"calibration", fnv1a_hex(read_text(calibration))},
                       {"task", fnv1a_hex(task)},
                       {"options", fnv1a_hex(opts)},
                       {"folder", fnv1a_hex(folder)}};
  }
  size_t skipped = 0;
  // Locked before it is read or truncated: a second run on the same --out refuses.
  LockedOutput out(out_path, a.has("resume"));
  // A manifest beside a results file; none beside a device or a pipe (--out /dev/stdout).
  const bool with_manifest = fs::is_regular_file(out_path, ec);
  if (with_manifest && a.has("resume") && fs::exists(manifest_path(out_path), ec)) {
    BatchManifest before = read_manifest(out_path);
    std::string part = differing_part(before, manifest);
    if (before.shard != shard || before.shards != shards)
      throw std::runtime_error("--resume: " + out_path + " holds shard " + std::to_string(before.shard) + "/" +
                               std::to_string(before.shards) + " (" + manifest_path(out_path) + "), not " +
                               std::to_string(shard) + "/" + std::to_string(shards));
    if (!part.empty())
      throw std::runtime_error("--resume: " + out_path + " was written by a run with other " + part + " (" +
                               manifest_path(out_path) + "); give another --out, or run without --resume");
  }
  if (with_manifest) write_manifest(out_path, manifest, files);
  if (a.has("resume")) {
    std::set<std::string> done = resume_done(out_path, out, a.has("retry-errors"));
    std::vector<std::string> rest;
    for (auto& f : files)
      if (done.count(f)) ++skipped;
      else rest.push_back(std::move(f));
    files = std::move(rest);
  }

  perception::Perceiver perc(perceivable_task_folder(a), a.get_or("calibration", ""),
                            perceive_options(a));
  const size_t n = files.size();
  const size_t window = 4 * jobs;  // results waiting in the reorder buffer at most
  std::mutex mu;
  std::condition_variable cv_done, cv_room;
  std::map<size_t, std::string> ready;
  size_t next_write = 0;
  std::atomic<size_t> next_job{0};
  std::atomic<bool> stop{false};
  std::string worker_error;
  auto worker = [&] {
    try {
      plan::Session session(program, o, rules_path);
      for (;;) {
        size_t i = next_job.fetch_add(1);
        if (i >= n || stop) return;
        {
          std::unique_lock lk(mu);
          cv_room.wait(lk, [&] { return i < next_write + window || stop; });
          if (stop) return;
        }
        auto bad = unreadable.find(files[i]);
        std::string line = bad != unreadable.end() ? json{{"image", files[i]}, {"error", bad->second}}.dump() + "\n"
                                                   : process(files[i], perc, session, max_pixels);
        std::lock_guard lk(mu);
        ready.emplace(i, std::move(line));
        cv_done.notify_all();
      }
    } catch (const std::exception& e) {
      std::lock_guard lk(mu);
      worker_error = e.what();
      stop = true;
      cv_done.notify_all();
      cv_room.notify_all();
    }
  };
  auto t0 = std::chrono::steady_clock::now();
  std::vector<std::thread> pool;
  for (size_t t = 0; t < std::min(jobs, std::max<size_t>(n, 1)); ++t) pool.emplace_back(worker);
  size_t failed = 0;
  const bool quiet = a.has("quiet");
  const bool tty = ::isatty(2) != 0;
  while (next_write < n) {
    std::string line;
    {
      std::unique_lock lk(mu);
      cv_done.wait(lk, [&] { return ready.count(next_write) || stop; });
      if (!ready.count(next_write)) break;
      line = std::move(ready[next_write]);
      ready.erase(next_write);
    }
    if (line.rfind("{\"error\"", 0) == 0 || line.find("\"error\":") != std::string::npos) ++failed;
    try {
      out.write(line);  // one whole line; a failed write (a full disk) stops the run
    } catch (...) {
      {
        std::lock_guard lk(mu);
        stop = true;
        cv_room.notify_all();
      }
      for (auto& t : pool) t.join();
      throw;
    }
    {
      std::lock_guard lk(mu);
      ++next_write;
      cv_room.notify_all();
    }
    if (!quiet && tty) {  // a bar on a terminal; a line every tenth of the work otherwise
      double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      int bar = int(30.0 * double(next_write) / double(n));
      std::fprintf(stderr, "\r[%.*s%*s] %zu/%zu images, %zu failed, %.1f images/s", bar,
                   "##############################", 30 - bar, "", next_write, n, failed, double(next_write) / std::max(s, 1e-9));
    } else if (!quiet && (next_write == n || next_write % std::max<size_t>(1, n / 10) == 0)) {
      std::fprintf(stderr, "strata batch: %zu/%zu images, %zu failed\n", next_write, n, failed);
    }
  }
  for (auto& t : pool) t.join();
  out.close();
  double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!quiet && tty && n) std::fprintf(stderr, "\n");
  if (!worker_error.empty()) throw std::runtime_error(worker_error);
  std::fprintf(stderr, "strata batch: %zu images (%zu already done, skipped), %zu failed, %.2f s, %.2f images/s, -j %zu%s\n",
               n, skipped, failed, secs, secs > 0 ? double(n) / secs : 0.0, jobs,
               shards > 1 ? (", shard " + std::to_string(shard) + "/" + std::to_string(shards)).c_str() : "");
  return failed && a.has("strict") ? 1 : 0;
}

}  // namespace strata::cli
#endif
