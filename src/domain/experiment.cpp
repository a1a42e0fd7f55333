// The paper's experiment.
#include "strata/domain/experiment.hpp"
#include "strata/domain/plot.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <sstream>
#include <thread>
#include <unordered_map>

#include <nlohmann/json.hpp>

#include "strata/domain/demos.hpp"
#include "strata/domain/metrics.hpp"
#include "strata/domain/planner.hpp"
#include "strata/domain/staged.hpp"

namespace strata::domain {

double negative_rate_for(const World& world, const ExperimentOptions& opts, const std::string& target) {
  if (auto it = opts.negative_rate.find(target); it != opts.negative_rate.end()) return it->second;
  if (auto it = world.spec.negative_rate.find(target); it != world.spec.negative_rate.end()) return it->second;
  return 1.0;
}

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Memo of metric evaluations keyed by task and rule text (learned programs repeat a lot).
class MetricCache {
 public:
  bool goal(const World& w, const Task& t, const std::string& rules) {
    return get(goal_, t.name + "\n" + rules, [&] { return goal_satisfaction(w, t, rules); });
  }
  bool match(const World& w, const Task& t, const std::string& rules) {
    return get(match_, t.name + "\n" + rules, [&] { return rule_match(w, t, rules).equal; });
  }

 private:
  template <class F>
  bool get(std::unordered_map<std::string, bool>& m, const std::string& key, F f) {
    {
      std::lock_guard<std::mutex> l(mu_);
      auto it = m.find(key);
      if (it != m.end()) return it->second;
    }
    bool v = f();
    std::lock_guard<std::mutex> l(mu_);
    m.emplace(key, v);
    return v;
  }
  std::mutex mu_;
  std::unordered_map<std::string, bool> goal_, match_;
};

using Eval = TaskEvaluation;

std::string join_lines(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += x + "\n";
  return s;
}

ExperimentTaskRecord run_task(const World& world, const Repetition& rep, size_t k, const ExperimentOptions& opts,
                              MetricCache& cache) {
  const Task& task = rep.train[k];
  const Task& test = rep.test;
  std::vector<std::string> targets = stage_targets(world);
  auto demos = make_demonstrations(world, task);
  auto pools = extract_examples(world, task, demos, targets);
  uint64_t task_key = uint64_t(rep.index) * 16 + k;
  std::map<std::string, std::vector<LabelledExample>> sampled;
  for (const auto& t : targets) sampled[t] = subsample(pools[t], negative_rate_for(world, opts, t), opts.seed, t, task_key);
  ExperimentTaskRecord out;
  out.rep = rep.index;
  out.task = int(k);
  out.task_name = task.name;
  for (size_t fi = 0; fi < opts.fractions.size(); ++fi) {
    double f = opts.fractions[fi];
    bool full = fi + 1 == opts.fractions.size();
    std::map<std::string, std::vector<LabelledExample>> exs;
    for (const auto& t : targets) {
      size_t n = size_t(std::ceil(f * double(sampled[t].size()) - 1e-9));
      exs[t] = budget(sampled[t], n, derive_seed(opts.seed, stable_hash(t), task_key, 4));
    }
    std::map<std::string, Eval> ev;
    StagedOptions so;
    so.learn = opts.learn;
    bool informative = opts.select == "informative";
    // (a) Each target alone, the earlier targets' H_GT in B; evaluated with H_GT for the others.
    // H_GT's target clauses may call predicates no stage learns: those join B from the start.
    std::string joined = join_lines(auxiliary_clauses(world));
    for (const Stage& st : world.stages) {
      StageResult r;
      Eval e;
      if (informative) {
        Selection sel = select_and_learn_stage(world, task, st, joined, pools[st.target], opts.seed, so);
        r = sel.stage;
        e.examples = double(sel.examples.size());
      } else {
        r = learn_stage(world, task, st, joined, exs[st.target], so);
        e.examples = double(exs[st.target].size());
      }
      std::string rules = combine_rules(world, {{st.target, r.clauses}});
      e.goal_train = cache.goal(world, task, rules);
      e.goal_test = cache.goal(world, test, rules);
      e.match = cache.match(world, test, rules);
      std::string mine = join_lines(r.clauses) + join_lines(st.inject);
      e.syntactic = syntactic_match(mine, world.h_gt, {st.target});
      ev[st.target] = e;
      joined += join_lines(clauses_of(world.h_gt, st.target));
    }
    // (b) The staged learner over every target.
    auto t0 = std::chrono::steady_clock::now();
    if (full && !opts.export_dir.empty())
      so.export_dir = opts.export_dir + "/rep" + std::to_string(rep.index) + "/task" + std::to_string(k);
    std::map<std::string, std::vector<LabelledExample>> chosen;
    StagedResult s = informative ? learn_staged_informative(world, task, pools, opts.seed, so, &chosen)
                                 : learn_staged(world, task, exs, so);
    Eval e;
    for (const auto& t : targets) e.examples += double((informative ? chosen : exs)[t].size());
    e.goal_test = cache.goal(world, test, s.rules);
    if (full) out.task_seconds = seconds_since(t0);  // learning every target and planning the test task
    e.goal_train = cache.goal(world, task, s.rules);
    e.match = cache.match(world, test, s.rules);
    e.syntactic = syntactic_match(s.rules, world.h_gt, targets);
    ev["all"] = e;
    if (full) {
      for (const auto& line : std::vector<std::string>{s.rules}) {
        std::istringstream in(line);
        std::string l;
        while (std::getline(in, l))
          if (!l.empty()) out.full_rules.push_back(l);
      }
    }
    out.by_fraction.push_back(std::move(ev));
  }
  return out;
}

// Numbers in results.json/csv/svg: "%.4f" without trailing zeros.
std::string num(double x) { return plot::fixed(x); }

std::string jstr(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o + "\"";
}

}  // namespace

ExperimentOptions normalized_experiment_options(const ExperimentOptions& given) {
  if (given.select != "random" && given.select != "informative")
    throw WorldError("experiment: unknown selection `" + given.select + "` (random, informative)");
  ExperimentOptions opts = given;
  if (opts.select == "informative") opts.fractions = {1.0};
  if (opts.fractions.empty() || opts.fractions.back() != 1.0)
    throw WorldError("experiment: the fractions must end with 1 (the full budget)");
  return opts;
}

ExperimentShape experiment_shape(const World& world, const ExperimentOptions& /*opts*/) {
  ExperimentShape shape;
  shape.targets = stage_targets(world);
  shape.tasks_per_rep = world.spec.generator.train.tasks;
  shape.reference_name = world.spec.reference_name;
  shape.reference = world.spec.reference;
  return shape;
}

namespace {

// Every training task of the repetitions `rep_numbers` (checked), in (rep, task) order; `opts`
// normalised. Progress lines count from `t0`.
std::vector<ExperimentTaskRecord> run_reps(const World& world, const ExperimentOptions& opts,
                                           const std::vector<int>& rep_numbers,
                                           std::chrono::steady_clock::time_point t0) {
  std::vector<Repetition> reps;
  for (int r : rep_numbers) reps.push_back(generate_repetition(world, opts.seed, r));
  struct Unit {
    size_t rep, task;
  };
  std::vector<Unit> units;
  for (size_t r = 0; r < reps.size(); ++r)
    for (size_t k = 0; k < reps[r].train.size(); ++k) units.push_back({r, k});
  std::vector<ExperimentTaskRecord> outcomes(units.size());
  MetricCache cache;
  std::mutex mu;
  size_t next = 0, done = 0;
  std::exception_ptr error;
  auto worker = [&] {
    for (;;) {
      size_t i;
      {
        std::lock_guard<std::mutex> l(mu);
        if (next >= units.size() || error) return;
        i = next++;
      }
      try {
        outcomes[i] = run_task(world, reps[units[i].rep], units[i].task, opts, cache);
      } catch (...) {
        std::lock_guard<std::mutex> l(mu);
        if (!error) error = std::current_exception();
        return;
      }
      std::lock_guard<std::mutex> l(mu);
      ++done;
      if (opts.progress) {
        const auto& full = outcomes[i].by_fraction.back().at("all");
        char buf[200];
        std::snprintf(buf, sizeof buf, "[%zu/%zu] rep%d/task%zu: all targets at the full budget: goal %s/%s, rule match %s (%.2f s)",
                      done, units.size(), reps[units[i].rep].index, units[i].task, full.goal_train ? "yes" : "no",
                      full.goal_test ? "yes" : "no", full.match ? "yes" : "no", seconds_since(t0));
        opts.progress(buf);
      }
    }
  };
  int jobs = std::max(1, opts.jobs);
  if (jobs == 1) {
    worker();
  } else {
    std::vector<std::thread> ts;
    for (int j = 0; j < jobs; ++j) ts.emplace_back(worker);
    for (auto& t : ts) t.join();
  }
  if (error) std::rethrow_exception(error);
  return outcomes;
}

}  // namespace

std::vector<ExperimentTaskRecord> run_experiment_reps(const World& world, const ExperimentOptions& given,
                                                      const std::vector<int>& reps) {
  auto t0 = std::chrono::steady_clock::now();
  ExperimentOptions opts = normalized_experiment_options(given);
  std::vector<int> sorted = reps;
  std::sort(sorted.begin(), sorted.end());
  for (size_t i = 0; i < sorted.size(); ++i) {
    if (sorted[i] < 0 || sorted[i] >= opts.reps)
      throw WorldError("experiment: repetition " + std::to_string(sorted[i]) + " does not exist (there are " +
                       std::to_string(opts.reps) + ")");
    if (i > 0 && sorted[i] == sorted[i - 1])
      throw WorldError("experiment: repetition " + std::to_string(sorted[i]) + " is asked for twice");
  }
  return run_reps(world, opts, sorted, t0);
}

ExperimentResult run_paper_experiment(const World& world, const ExperimentOptions& given) {
  auto t0 = std::chrono::steady_clock::now();
  ExperimentOptions opts = normalized_experiment_options(given);
  std::vector<int> all;
  for (int r = 0; r < opts.reps; ++r) all.push_back(r);
  ExperimentResult res = summarize_experiment(opts, experiment_shape(world, opts), run_reps(world, opts, all, t0));
  res.timing.total_seconds = seconds_since(t0);
  return res;
}

ExperimentResult summarize_experiment(const ExperimentOptions& given, const ExperimentShape& shape,
                                      std::vector<ExperimentTaskRecord> outcomes) {
  ExperimentOptions opts = normalized_experiment_options(given);
  ExperimentResult res;
  res.reps = opts.reps;
  res.seed = opts.seed;
  res.select = opts.select;
  res.reference_name = shape.reference_name;
  res.reference = shape.reference;
  res.keys = shape.targets;
  res.keys.push_back("all");
  // Every (rep, task) once, each complete; then in (rep, task) order, the order of the sums.
  const size_t reps = size_t(std::max(0, opts.reps)), tasks = shape.tasks_per_rep;
  auto name = [](long rep, long task) { return "rep " + std::to_string(rep) + " task " + std::to_string(task); };
  std::vector<int> seen(reps * tasks, 0);
  for (const ExperimentTaskRecord& o : outcomes) {
    if (o.rep < 0 || o.task < 0 || size_t(o.rep) >= reps || size_t(o.task) >= tasks)
      throw WorldError("experiment: " + name(o.rep, o.task) + ": no such training task in the options");
    if (seen[size_t(o.rep) * tasks + size_t(o.task)]++)
      throw WorldError("experiment: " + name(o.rep, o.task) + ": recorded twice");
    if (o.by_fraction.size() != opts.fractions.size())
      throw WorldError("experiment: " + name(o.rep, o.task) + ": " + std::to_string(o.by_fraction.size()) +
                       " fractions recorded, the options have " + std::to_string(opts.fractions.size()));
    for (const auto& ev : o.by_fraction)
      for (const auto& key : res.keys)
        if (!ev.count(key)) throw WorldError("experiment: " + name(o.rep, o.task) + ": no evaluation of " + key);
  }
  for (size_t w = 0; w < seen.size(); ++w)
    if (!seen[w]) throw WorldError("experiment: " + name(long(w / tasks), long(w % tasks)) + ": missing");
  std::sort(outcomes.begin(), outcomes.end(), [](const ExperimentTaskRecord& x, const ExperimentTaskRecord& y) {
    return std::pair(x.rep, x.task) < std::pair(y.rep, y.task);
  });

  for (size_t fi = 0; fi < opts.fractions.size(); ++fi) {
    SweepPoint p;
    p.fraction = opts.fractions[fi];
    for (const auto& key : res.keys) {
      Scores s;
      for (const auto& o : outcomes) {
        const Eval& e = o.by_fraction[fi].at(key);
        s.goal_train += e.goal_train;
        s.goal_test += e.goal_test;
        s.rule_match += e.match;
        s.syntactic += e.syntactic;
        s.examples += e.examples;
        ++s.evaluations;
      }
      double n = double(std::max<size_t>(1, s.evaluations));
      s.goal_train /= n;
      s.goal_test /= n;
      s.rule_match /= n;
      s.syntactic /= n;
      s.examples /= n;
      p.scores[key] = s;
    }
    res.sweep.push_back(std::move(p));
  }
  // Demonstrations needed: the examples at the smallest fraction from which on goal satisfaction
  // (training and test) and rule match are all 100%.
  for (const auto& key : res.keys) {
    std::optional<double> need;
    for (size_t fi = res.sweep.size(); fi-- > 0;) {
      const Scores& s = res.sweep[fi].scores.at(key);
      if (s.goal_train == 1 && s.goal_test == 1 && s.rule_match == 1)
        need = s.examples;
      else
        break;
    }
    res.demos_needed[key] = need;
  }
  if (!outcomes.empty()) {
    res.example_rules = outcomes.front().full_rules;
    res.example_task = outcomes.front().task_name;
  }
  for (const auto& o : outcomes) {
    res.timing.task_seconds.push_back(o.task_seconds);
    res.timing.total_seconds += o.task_seconds;
  }
  return res;
}

std::string ExperimentResult::json() const {
  std::ostringstream o;
  o << "{\n";
  const auto& f = full();
  for (const auto& key : keys) {
    const Scores& s = f.at(key);
    o << "  " << jstr(key) << ": {\"goal_satisfaction_train\": " << num(s.goal_train)
      << ", \"goal_satisfaction_test\": " << num(s.goal_test) << ", \"rule_match\": " << num(s.rule_match)
      << ", \"syntactic_match\": " << num(s.syntactic) << ", \"demos_needed\": "
      << (demos_needed.at(key) ? num(*demos_needed.at(key)) : std::string("null"))
      << ", \"demos_full_budget\": " << num(s.examples) << ", \"evaluations\": " << s.evaluations << "},\n";
  }
  if (!reference_name.empty()) {
    o << "  " << jstr(reference_name + "_demos_needed") << ": {";
    bool first = true;
    for (const auto& [k, v] : reference) {
      o << (first ? "" : ", ") << jstr(k) << ": " << num(v);
      first = false;
    }
    o << "},\n";
  }
  o << "  \"reps\": " << reps << ",\n  \"seed\": " << seed << ",\n  \"select\": " << jstr(select)
    << ",\n  \"sweep\": [\n";
  for (size_t i = 0; i < sweep.size(); ++i) {
    o << "    {\"fraction\": " << num(sweep[i].fraction);
    for (const auto& key : keys) {
      const Scores& s = sweep[i].scores.at(key);
      o << ", " << jstr(key) << ": {\"demos\": " << num(s.examples) << ", \"goal_satisfaction_train\": " << num(s.goal_train)
        << ", \"goal_satisfaction_test\": " << num(s.goal_test) << ", \"rule_match\": " << num(s.rule_match)
        << ", \"syntactic_match\": " << num(s.syntactic) << "}";
    }
    o << "}" << (i + 1 < sweep.size() ? "," : "") << "\n";
  }
  o << "  ],\n  \"learned_rules\": {\"task\": " << jstr(example_task) << ", \"clauses\": [";
  for (size_t i = 0; i < example_rules.size(); ++i) o << (i ? ", " : "") << jstr(example_rules[i]);
  o << "]}\n}\n";
  return o.str();
}

std::string ExperimentResult::csv() const {
  std::ostringstream o;
  o << "key,fraction,demos,goal_satisfaction_train,goal_satisfaction_test,rule_match,syntactic_match\n";
  for (const auto& p : sweep)
    for (const auto& key : keys) {
      const Scores& s = p.scores.at(key);
      o << key << "," << num(p.fraction) << "," << num(s.examples) << "," << num(s.goal_train) << ","
        << num(s.goal_test) << "," << num(s.rule_match) << "," << num(s.syntactic) << "\n";
    }
  return o.str();
}

std::string ExperimentResult::svg() const {
  // Two panels side by side: goal satisfaction on the test tasks, and rule match, each against
  // the number of demonstrations (log-free linear axis up to the largest count).
  const int W = 1020, H = 380, pw = 380, ph = 260, top = 50, left0 = 70, gap = 70;
  const char* colours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#d62728", "#8c564b"};
  double xmax = 1;
  for (const auto& p : sweep)
    for (const auto& key : keys) xmax = std::max(xmax, p.scores.at(key).examples);
  plot::Doc d(W, H, plot::fixed);
  const char* titles[] = {"Goal satisfaction (test tasks)", "Logical rule match (test tasks)"};
  for (int panel = 0; panel < 2; ++panel) {
    int x0 = left0 + panel * (pw + gap), y0 = top;
    d.text(x0 + pw / 2, y0 - 15, titles[panel], "middle", 14, nullptr);
    d.frame(x0, y0, pw, ph);
    for (int t = 0; t <= 4; ++t) {
      double v = t / 4.0;
      int y = y0 + ph - int(v * ph);
      d.element("line", {{"x1", d.n(x0 - 4)}, {"y1", d.n(y)}, {"x2", d.n(x0)}, {"y2", d.n(y)}, {"stroke", "black"}},
                std::nullopt, false);
      d.text(x0 - 8, y + 4, std::to_string(int(v * 100)) + "%", "end", 0, nullptr);
      int x = x0 + int(v * pw);
      d.element("line", {{"x1", d.n(x)}, {"y1", d.n(y0 + ph)}, {"x2", d.n(x)}, {"y2", d.n(y0 + ph + 4)}, {"stroke", "black"}},
                std::nullopt, false);
      d.text(x, y0 + ph + 18, num(std::round(v * xmax)), "middle", 0, nullptr);
    }
    d.text(x0 + pw / 2, y0 + ph + 36, "demonstrations (pos/neg examples per task)", "middle", 0, nullptr);
    for (size_t k = 0; k < keys.size(); ++k) {
      std::vector<std::pair<double, double>> pts;
      for (const auto& p : sweep) {
        const Scores& s = p.scores.at(keys[k]);
        double v = panel == 0 ? s.goal_test : s.rule_match;
        pts.emplace_back(x0 + s.examples / xmax * pw, y0 + ph - v * ph);
      }
      d.polyline(pts, colours[k % 6]);
      if (panel == 1)
        d.element("text", {{"x", d.n(x0 + pw + 8)}, {"y", d.n(y0 + 14 + int(k) * 16)}, {"fill", colours[k % 6]}}, keys[k]);
    }
  }
  return d.str();
}

TrainResult train_rules(const World& w, const TrainOptions& o) {
  Repetition r = generate_repetition(w, o.seed, o.rep);
  if (o.task < 0 || size_t(o.task) >= r.train.size())
    throw WorldError("train_rules: no training task " + std::to_string(o.task));
  const Task& t = r.train[size_t(o.task)];
  ExperimentOptions defaults;
  auto demos = make_demonstrations(w, t);
  auto pools = extract_examples(w, t, demos, stage_targets(w));
  std::map<std::string, std::vector<LabelledExample>> exs;
  for (const auto& st : w.stages) {
    exs[st.target] = subsample(pools[st.target], negative_rate_for(w, defaults, st.target), o.seed,
                               st.target, uint64_t(o.rep) * 16 + uint64_t(o.task));
  }
  StagedOptions so;
  so.learn = defaults.learn;
  so.learn.timeout = o.timeout;
  so.export_dir = o.export_dir;
  TrainResult res;
  res.task_name = t.name;
  res.demonstrations = demos.size();
  res.staged = learn_staged(w, t, exs, so);
  res.complete = true;
  for (const auto& st : res.staged.stages) res.complete = res.complete && st.found;
  std::ostringstream text;
  text << "% The rule set H learned by `strata train --seed " << o.seed << " --rep " << o.rep << " --which " << o.task
       << "` from the demonstrations of " << w.spec.name << "'s " << t.name << ":\n"
       << "% the learned clauses of each target, in stage order, and the injected prior knowledge.\n"
       << "% Load after " << w.spec.name << "'s " << w.spec.background << " and a task's facts.\n"
       << res.staged.rules;
  res.text = text.str();
  return res;
}

namespace {

using json = nlohmann::json;

[[noreturn]] void bad_record(const std::string& what) { throw WorldError("experiment record: " + what); }

const json& field(const json& j, const std::string& name) {
  if (!j.is_object()) bad_record("expected an object holding \"" + name + "\"");
  auto it = j.find(name);
  if (it == j.end()) bad_record("no field \"" + name + "\"");
  return *it;
}

// Doubles: nlohmann's shortest form reads back to the same bits; JSON has no non-finite numbers.
json exact(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return v;
}

double get_double(const json& j, const std::string& name) {
  const json& v = field(j, name);
  if (v.is_number()) return v.get<double>();
  if (v == "nan") return std::nan("");
  if (v == "inf") return HUGE_VAL;
  if (v == "-inf") return -HUGE_VAL;
  bad_record("field \"" + name + "\" is not a number");
}

bool get_bool(const json& j, const std::string& name) {
  const json& v = field(j, name);
  if (!v.is_boolean()) bad_record("field \"" + name + "\" is not true or false");
  return v.get<bool>();
}

int get_int(const json& j, const std::string& name) {
  const json& v = field(j, name);
  if (!v.is_number_integer()) bad_record("field \"" + name + "\" is not an integer");
  return v.get<int>();
}

std::string get_string(const json& j, const std::string& name) {
  const json& v = field(j, name);
  if (!v.is_string()) bad_record("field \"" + name + "\" is not a string");
  return v.get<std::string>();
}

}  // namespace

std::string experiment_record_json(const ExperimentTaskRecord& r) {
  json fractions = json::array();
  for (const auto& ev : r.by_fraction) {
    json m = json::object();
    for (const auto& [key, e] : ev)
      m[key] = {{"goal_train", e.goal_train}, {"goal_test", e.goal_test}, {"match", e.match},
                {"syntactic", e.syntactic}, {"examples", exact(e.examples)}};
    fractions.push_back(m);
  }
  json j = {{"rep", r.rep},
            {"task", r.task},
            {"task_name", r.task_name},
            {"by_fraction", fractions},
            {"full_rules", r.full_rules},
            {"task_seconds", exact(r.task_seconds)}};
  return j.dump();
}

ExperimentTaskRecord experiment_record_from_json(const std::string& text) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    bad_record(std::string("not JSON: ") + e.what());
  }
  ExperimentTaskRecord r;
  r.rep = get_int(j, "rep");
  r.task = get_int(j, "task");
  r.task_name = get_string(j, "task_name");
  const json& fr = field(j, "by_fraction");
  if (!fr.is_array()) bad_record("field \"by_fraction\" is not an array");
  for (const json& m : fr) {
    if (!m.is_object()) bad_record("an entry of \"by_fraction\" is not an object");
    std::map<std::string, TaskEvaluation> ev;
    for (auto it = m.begin(); it != m.end(); ++it) {
      TaskEvaluation e;
      e.goal_train = get_bool(it.value(), "goal_train");
      e.goal_test = get_bool(it.value(), "goal_test");
      e.match = get_bool(it.value(), "match");
      e.syntactic = get_bool(it.value(), "syntactic");
      e.examples = get_double(it.value(), "examples");
      ev[it.key()] = e;
    }
    r.by_fraction.push_back(std::move(ev));
  }
  const json& rules = field(j, "full_rules");
  if (!rules.is_array()) bad_record("field \"full_rules\" is not an array");
  for (const json& l : rules) {
    if (!l.is_string()) bad_record("a line of \"full_rules\" is not a string");
    r.full_rules.push_back(l.get<std::string>());
  }
  r.task_seconds = get_double(j, "task_seconds");
  return r;
}

}  // namespace strata::domain
