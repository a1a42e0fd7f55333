// Block-world benchmark: per training task, learning every target of the stage list (staged, full
// example budget) and planning the held-out test task with the learned rules — the paper's "for
// each task, inducing rules for all targets and planning at test time took a few seconds in
// total". Data generation (demonstrations, examples) is timed apart. Prints the median per task
// (CPU time of the thread).
#include <algorithm>
#include <ctime>
#include <cstdio>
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

int main() {
  const World& w = embedded_world();
  std::vector<double> gen, learn_plan, plan_only;
  int goals = 0, tasks = 0;
  for (int rep = 0; rep < 3; ++rep) {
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
      if (plan) {
        Simulator sim(w, r.test);
        goals += sim.execute(plan->actions).goal;
      }
      ++tasks;
    }
  }
  std::printf("block world, %d training tasks: demonstrations and examples: median %.1f ms per task\n", tasks,
              median(gen));
  std::printf("learning every target and planning the test task: median %.1f ms per task (goal: < 100 ms; "
              "planning alone %.1f ms); test goals satisfied %d/%d\n",
              median(learn_plan), median(plan_only), goals, tasks);
  return 0;
}
