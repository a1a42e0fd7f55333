// Block-world benchmark: per training task, learning every target of the stage list (staged, full
// example budget) and planning the held-out test task with the learned rules — the paper's "for
// each task, inducing rules for all targets and planning at test time took a few seconds in
// total". Data generation (demonstrations, examples) is timed apart. Prints the median per task
// (CPU time of the thread), for the default stage list (the paper's three targets, tower_site/1
// inventing its neighbour predicate) and for stages_neighbour.txt (an anchor_neighbour/1 stage).
#include <algorithm>
#include <ctime>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "strata/domain/demos.hpp"
#include "strata/domain/planner.hpp"
#include "strata/domain/world.hpp"
#include "strata/domain/experiment.hpp"
#include "strata/domain/staged.hpp"

using namespace strata::domain;
// CPU time of this thread (the figures hold on a loaded machine too).
struct Clock {
  using time_point = double;
  static double now() {
    timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) / 1e6;
  }
};

static double ms_since(double t0) { return Clock::now() - t0; }

static double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : (v.size() % 2 ? v[v.size() / 2] : (v[v.size() / 2 - 1] + v[v.size() / 2]) / 2);
}

// Learns and plans `reps` repetitions' training tasks with the stage list of `w`; prints the medians.
static void run(const World& w, const char* label, int reps) {
  std::vector<double> gen, learn_plan, plan_only;
  std::map<std::string, std::vector<double>> per_target;
  int goals = 0, tasks = 0;
  for (int rep = 0; rep < reps; ++rep) {
    Repetition r = generate_repetition(w, 1, rep);
    for (size_t k = 0; k < r.train.size(); ++k) {
      const Task& t = r.train[k];
      auto t0 = Clock::now();
      auto demos = make_demonstrations(w, t);
      auto pools = extract_examples(w, t, demos, stage_targets(w));
      gen.push_back(ms_since(t0));
      ExperimentOptions defaults;
      std::map<std::string, std::vector<LabelledExample>> exs;
      for (const auto& st : w.stages)
        exs[st.target] = subsample(pools[st.target], negative_rate_for(w, defaults, st.target), 1, st.target,
                                   uint64_t(rep) * 16 + k);
      auto t1 = Clock::now();
      StagedOptions so;
      so.learn = defaults.learn;
      StagedResult s = learn_staged(w, t, exs, so);
      auto t2 = Clock::now();
      Planner p(w, r.test, s.rules);
      auto plan = p.first();
      learn_plan.push_back(ms_since(t1));
      plan_only.push_back(ms_since(t2));
      for (const auto& st : s.stages) per_target[st.target].push_back(st.seconds * 1e3);
      if (plan) {
        Simulator sim(w, r.test);
        goals += sim.execute(plan->actions).goal;
      }
      ++tasks;
    }
  }
  std::printf("block world, %s, %d training tasks: demonstrations and examples: median %.1f ms per task\n", label,
              tasks, median(gen));
  std::printf("  learning every target and planning the test task: median %.1f ms per task (goal: < 100 ms; "
              "planning alone %.1f ms); test goals satisfied %d/%d\n",
              median(learn_plan), median(plan_only), goals, tasks);
  std::printf("  learning, median per target (wall):");
  for (const auto& st : w.stages) std::printf(" %s %.1f ms", st.target.c_str(), median(per_target[st.target]));
  std::printf("\n");
}

int main() {
  run(embedded_world(), "stages.txt (tower_site/1 invents its neighbour predicate)", 2);
  run(with_stages(embedded_world(), "stages_neighbour.txt"), "stages_neighbour.txt (an anchor_neighbour/1 stage)", 3);
  return 0;
}
