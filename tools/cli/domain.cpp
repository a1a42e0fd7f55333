// strata train / experiment / block-plan: the block-assembly world (the domain layer).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

#include "cli.hpp"
#include "merge_kinds.hpp"
#include "output.hpp"
#include "strata/domain/demos.hpp"
#include "strata/domain/metrics.hpp"
#include "strata/domain/planner.hpp"
#include "strata/domain/world.hpp"
#include "task.hpp"
#include "strata/domain/experiment.hpp"
#include "strata/domain/staged.hpp"

namespace strata::cli {

namespace {

using namespace strata::domain;

bool is_task_index(const std::string& v) {
  return v == "test" || (!v.empty() && v.size() < 6 && v.find_first_not_of("0123456789") == std::string::npos);
}

// --which T|test picks the generated task. `--task T|test` was its name before --task named the
// task folder: still read so, with a note, when the value is no folder.
Args with_which(const std::vector<std::string>& argv) {
  Args a(argv, {});
  if (auto t = a.get("task"); t && is_task_index(*t) && !std::filesystem::is_directory(*t)) {
    if (a.has("which")) throw UsageError("--task " + *t + " is --which " + *t + " (--task names a task folder)");
    std::fprintf(stderr, "strata: --task %s is now --which %s (--task names a task folder)\n", t->c_str(), t->c_str());
    std::vector<std::string> v;
    for (size_t i = 0; i < argv.size(); ++i) {
      if (argv[i] == "--task" && i + 1 < argv.size()) {
        v.push_back("--which");
        v.push_back(argv[++i]);
      } else if (argv[i] == "--task=" + *t) {
        v.push_back("--which=" + *t);
      } else {
        v.push_back(argv[i]);
      }
    }
    return Args(v, {});
  }
  return a;
}

const Task& pick_task(const Repetition& r, const std::string& which) {
  if (which == "test") return r.test;
  char* end = nullptr;
  long k = std::strtol(which.c_str(), &end, 10);
  if (which.empty() || *end || k < 0 || size_t(k) >= r.train.size())
    throw UsageError("--which needs 0.." + std::to_string(r.train.size() - 1) + " or 'test', got '" + which + "'");
  return r.train[size_t(k)];
}

const Block& block_of(const World& w, const std::string& constant) {
  for (const Block& b : w.catalogue.blocks)
    if (b.constant == constant) return b;
  throw std::runtime_error("the plan names " + constant + ", which is not in the catalogue");
}

void write_file(const std::string& path, const std::string& text) { write_file_atomic(path, text); }

std::string pct(double x) {
  char b[16];
  std::snprintf(b, sizeof b, "%.0f%%", x * 100);
  return b;
}

}  // namespace

int cmd_block_plan(const std::vector<std::string>& argv) {
  Args a = with_which(argv);
  a.check_known({"rules", "seed", "rep", "which", "task", "world", "data"});
  const World& w = task_world(a);
  Repetition r = generate_repetition(w, a.get_u64("seed", 1), int(a.get_u64("rep", 0)));
  const Task& t = pick_task(r, a.get_or("which", "test"));
  std::string rules = a.has("rules") ? read_text(*a.get("rules")) : w.h_gt;
  Planner p(w, t, rules);
  auto plan = p.first();
  std::fprintf(stderr, "task %s: heights", t.name.c_str());
  for (int h : t.heights) std::fprintf(stderr, " %d", h);
  std::fprintf(stderr, ", blocked");
  for (const auto& s : t.blocked) std::fprintf(stderr, " %s", s.c_str());
  std::fprintf(stderr, "\n");
  if (!plan) {
    std::printf("no plan\n");
    return 1;
  }
  for (size_t i = 0; i < plan->towers.size(); ++i) {
    std::string line = "% tower at " + plan->towers[i].site + ":";
    for (const auto& b : plan->towers[i].blocks) {
      const Block& blk = block_of(w, b);
      line += " " + b + "(" +
              (t.is_distractor(blk.id) ? std::string("?") : w.catalogue.value(blk, w.spec.generator.class_attribute)) + ")";
    }
    std::printf("%s\n", line.c_str());
  }
  for (const Action& act : plan->actions) std::printf("%s\n", act.to_string().c_str());
  Simulator sim(w, t);
  Execution e = sim.execute(plan->actions);
  std::printf("%% goal satisfied under H_GT: %s\n", e.goal ? "yes" : "no");
  return e.goal ? 0 : 1;
}

int cmd_train(const std::vector<std::string>& argv) {
  Args a = with_which(argv);
  a.check_known({"seed", "rep", "which", "task", "out", "export", "world", "data", "timeout", "stages"});
  if (!a.has("out")) throw UsageError("--out H.pl is required");
  const World& w = task_world(a);
  uint64_t seed = a.get_u64("seed", 1);
  int rep = int(a.get_u64("rep", 0));
  Repetition r = generate_repetition(w, seed, rep);
  std::string which = a.get_or("which", "0");
  if (which == "test") throw UsageError("--which: the test task has no demonstrations to learn from");
  TrainOptions to;
  to.seed = seed;
  to.rep = rep;
  to.task = int(&pick_task(r, which) - &r.train[0]);
  to.timeout = a.get_seconds("timeout", kTrain.timeout);
  if (auto d = a.get("export")) to.export_dir = *d;
  TrainResult tr = train_rules(w, to);
  std::fprintf(stderr, "task %s: %zu demonstrations\n", tr.task_name.c_str(), tr.demonstrations);
  for (const auto& st : tr.staged.stages)
    std::fprintf(stderr, "  %-17s %3zu pos %3zu neg  %s  %.3f s\n", st.target.c_str(), st.positives, st.negatives,
                 st.found ? (st.complete ? "optimal" : "found") : "NOT FOUND", st.seconds);
  write_file(*a.get("out"), tr.text);
  bool ok = tr.complete;
  return ok ? 0 : 1;
}

int cmd_experiment(const std::vector<std::string>& argv) {
  Args a(argv, {"quiet"});
  a.check_known({"reps", "seed", "out", "export", "jobs", "fractions", "task", "world", "data", "timeout", "quiet", "select", "stages",
                 "shard"});
  if (a.positional().size() != 1 || a.positional()[0] != "paper")
    throw UsageError("expected the experiment's name: paper");
  const World& w = task_world(a);
  ExperimentOptions o;
  o.reps = int(a.get_u64("reps", 10));
  o.seed = a.get_u64("seed", 1);
  // Training tasks in parallel (the results do not depend on it); two by default, as many as
  // there are cores when fewer.
  unsigned hw = std::thread::hardware_concurrency();
  o.jobs = int(a.get_u64("jobs", hw == 1 ? 1 : 2));
  o.select = a.get_or("select", "random");
  if (o.select != "random" && o.select != "informative")
    throw UsageError("--select needs random or informative, got '" + o.select + "'");
  o.learn.timeout = a.get_seconds("timeout", kTrain.timeout);
  if (auto e = a.get("export")) o.export_dir = *e;
  if (auto f = a.get("fractions")) {
    o.fractions.clear();
    std::stringstream ss(*f);
    std::string x;
    while (std::getline(ss, x, ',')) {
      char* end = nullptr;
      double v = std::strtod(x.c_str(), &end);
      if (x.empty() || *end || !(v > 0 && v <= 1)) throw UsageError("--fractions needs numbers in (0,1], got '" + x + "'");
      o.fractions.push_back(v);
    }
    if (o.fractions.empty() || o.fractions.back() != 1.0) o.fractions.push_back(1.0);
  }
  if (!a.has("quiet")) o.progress = [](const std::string& s) { std::fprintf(stderr, "%s\n", s.c_str()); };
  std::string out = a.get_or("out", "results");
  if (auto sh = a.get("shard")) {  // a part of the repetitions, for `strata merge`
    if (!a.has("out")) throw UsageError("--shard needs --out DIR (the shard's folder)");
    const ShardSpec spec = parse_shard(*sh);
    std::vector<int> reps;
    for (int rep = 0; rep < o.reps; ++rep)
      if (size_t(rep) % spec.count == spec.index) reps.push_back(rep);
    std::vector<ExperimentTaskRecord> recs = run_experiment_reps(w, o, reps);
    write_experiment_shard(out, spec, w, o, recs);
    std::fprintf(stderr, "wrote shard %zu of %zu (%zu of %d repetitions) in %s: shard.json, records.jsonl\n", spec.index,
                 spec.count, reps.size(), o.reps, out.c_str());
    return 0;
  }
  ExperimentResult r = run_paper_experiment(w, o);
  return finish_experiment(out, o, r);
}

int finish_experiment(const std::string& out, const ExperimentOptions& o, const ExperimentResult& r) {
  {
    std::error_code ec;
    std::filesystem::create_directories(out, ec);
    if (ec) throw std::runtime_error(out + ": cannot create: " + ec.message());
  }
  write_file(out + "/results.json", r.json());
  write_file(out + "/results.csv", r.csv());
  write_file(out + "/results.svg", r.svg());
  std::string rules;
  for (const auto& c : r.example_rules) rules += c + "\n";
  write_file(out + "/learned_rules.pl", "% The rule set H learned from " + r.example_task + " (full budget).\n" + rules);

  const auto& paper = r.reference;
  const std::string ref_col = r.reference_name.empty() ? std::string("-") : r.reference_name;
  std::printf("%-17s %8s %8s %8s %8s %8s %8s\n", "target", "goal-tr", "goal-te", "match", "syntax", "demos", ref_col.c_str());
  for (const auto& key : r.keys) {
    const Scores& s = r.full().at(key);
    auto need = r.demos_needed.at(key);
    char nb[32], pb[32];
    if (need) std::snprintf(nb, sizeof nb, "%.1f", *need); else std::snprintf(nb, sizeof nb, "never");
    auto p = paper.find(o.select == "informative" ? key + "_hand_picked" : key);
    if (p != paper.end()) std::snprintf(pb, sizeof pb, "%.0f", p->second); else std::snprintf(pb, sizeof pb, "-");
    std::printf("%-17s %8s %8s %8s %8s %8s %8s\n", key.c_str(), pct(s.goal_train).c_str(), pct(s.goal_test).c_str(),
                pct(s.rule_match).c_str(), pct(s.syntactic).c_str(), nb, pb);
  }
  std::vector<double> ts = r.timing.task_seconds;
  std::sort(ts.begin(), ts.end());
  double med = ts.empty() ? 0 : (ts.size() % 2 ? ts[ts.size() / 2] : (ts[ts.size() / 2 - 1] + ts[ts.size() / 2]) / 2);
  std::fprintf(stderr, "%zu evaluations; learning every target and planning the test task: median %.3f s per task; total %.1f s\n",
               ts.size(), med, r.timing.total_seconds);
  std::fprintf(stderr, "wrote %s/results.json, results.csv, results.svg, learned_rules.pl\n", out.c_str());
  return 0;
}

}  // namespace strata::cli
