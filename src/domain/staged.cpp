// The staged learner.
#include "strata/domain/staged.hpp"

#include <chrono>

#include "strata/domain/metrics.hpp"
#include "strata/logic/engine.hpp"
#include "strata/logic/parser.hpp"

namespace strata::domain {

std::vector<std::string> stage_targets(const World& world) {
  std::vector<std::string> t;
  for (const auto& s : world.stages) t.push_back(s.target);
  return t;
}

std::string stage_background(const World& world, const Task& task, const std::string& joined) {
  std::string s = world.bk + "\n" + task_facts(task, world);
  if (!joined.empty()) s += "\n% learned and injected clauses of the earlier stages\n" + joined;
  return s;
}


StageResult learn_stage(const World& world, const Task& task, const Stage& stage, const std::string& joined,
                        const std::vector<LabelledExample>& examples, const StagedOptions& opts) {
  auto t0 = std::chrono::steady_clock::now();
  StageResult r;
  r.target = stage.target;
  for (const auto& e : examples) (e.positive ? r.positives : r.negatives)++;
  std::string bk = stage_background(world, task, joined);
  std::string exs = exs_text(examples);
  if (!opts.export_dir.empty()) write_popper_task(opts.export_dir + "/" + stage.target, bk, exs, stage.bias);
  ilp::Task t;
  t.background = bk;
  t.background_name = "bk.pl";
  t.bias = ilp::parse_bias(stage.bias, stage.bias_file);
  t.examples = ilp::parse_examples(exs, "exs.pl", t.bias.head);
  ilp::LearnResult lr = ilp::learn(t, opts.learn);
  r.found = lr.found;
  r.complete = lr.complete_search;
  // A partial program is not the target's rule. The invented predicate (the learner names it
  // inv1, as Popper does) is renamed <target>_inv1: the next stages' background then holds it
  // under a name no other stage's invention takes.
  if (lr.found)
    for (const std::string& c : lr.program) r.clauses.push_back(rename_predicate(c, "inv1", stage.target + "_inv1"));
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

namespace {
// B <- B u H_tau: the stage's learned clauses and its injected ones join the rule set, and the
// background of the next stages (or H_GT's clauses for the target, with ground_truth_before).
void join_stage(const World& world, const Stage& st, StageResult r, const StagedOptions& opts, std::string& joined,
                StagedResult& out) {
  out.learned[st.target] = r.clauses;
  std::string mine;
  for (const auto& c : r.clauses) mine += c + "\n";
  for (const auto& c : st.inject) mine += c + "\n";
  out.rules += mine;
  if (opts.ground_truth_before) {
    for (const auto& c : clauses_of(world.h_gt, st.target)) joined += c + "\n";
  } else {
    joined += mine;
  }
  out.stages.push_back(std::move(r));
}
}  // namespace

StagedResult learn_staged(const World& world, const Task& task,
                          const std::map<std::string, std::vector<LabelledExample>>& examples,
                          const StagedOptions& opts) {
  auto t0 = std::chrono::steady_clock::now();
  StagedResult out;
  std::string joined;  // what has joined B so far
  for (const Stage& st : world.stages) {
    auto it = examples.find(st.target);
    if (it == examples.end()) throw WorldError("learn_staged: no examples for target `" + st.target + "`");
    StageResult r = learn_stage(world, task, st, joined, it->second, opts);
    join_stage(world, st, std::move(r), opts, joined, out);
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

std::vector<bool> covered(const World& world, const Task& task, const std::string& joined,
                          const std::vector<std::string>& clauses, const std::vector<LabelledExample>& examples) {
  logic::EngineOptions eo;
  eo.limits.max_steps = 200'000;
  eo.limits.max_depth = 10'000;
  eo.unknown_fails = true;
  logic::Engine e(eo);
  e.consult_string(stage_background(world, task, joined), "bk.pl");
  std::string h;
  for (const auto& c : clauses) h += c + "\n";
  e.consult_string(h, "hypothesis.pl");
  std::vector<bool> out;
  for (const auto& ex : examples) {
    bool v = false;
    try {
      v = e.prove(ex.atom);
    } catch (const logic::LimitExceeded&) {
    } catch (const logic::PrologError&) {
    }
    out.push_back(v);
  }
  return out;
}

Selection select_and_learn_stage(const World& world, const Task& task, const Stage& stage,
                                 const std::string& joined, const std::vector<LabelledExample>& pool,
                                 uint64_t seed, const StagedOptions& opts) {
  std::vector<LabelledExample> order = pool;
  Rng rng(derive_seed(seed, stable_hash(stage.target), 5));
  rng.shuffle(order);
  Selection sel;
  std::vector<bool> taken(order.size(), false);
  for (bool want : {true, false})
    for (size_t i = 0; i < order.size(); ++i)
      if (order[i].positive == want) {
        sel.examples.push_back(order[i]);
        taken[i] = true;
        break;
      }
  StagedOptions quiet = opts;
  quiet.export_dir.clear();
  for (;;) {
    sel.stage = learn_stage(world, task, stage, joined, sel.examples, quiet);
    std::vector<bool> cov = covered(world, task, joined, sel.stage.clauses, order);
    size_t pick = order.size();
    for (size_t i = 0; i < order.size() && pick == order.size(); ++i)
      if (!taken[i] && cov[i] != order[i].positive) pick = i;
    if (pick == order.size()) {
      // Nothing left to correct among the unselected examples: consistent when the selected ones
      // are classified correctly too.
      sel.consistent = true;
      for (size_t i = 0; i < order.size(); ++i)
        if (cov[i] != order[i].positive) sel.consistent = false;
      break;
    }
    taken[pick] = true;
    sel.examples.push_back(order[pick]);
  }
  if (!opts.export_dir.empty())
    write_popper_task(opts.export_dir + "/" + stage.target, stage_background(world, task, joined),
                      exs_text(sel.examples), stage.bias);
  return sel;
}

StagedResult learn_staged_informative(const World& world, const Task& task,
                                      const std::map<std::string, std::vector<LabelledExample>>& pools,
                                      uint64_t seed, const StagedOptions& opts,
                                      std::map<std::string, std::vector<LabelledExample>>* selected) {
  auto t0 = std::chrono::steady_clock::now();
  StagedResult out;
  std::string joined;
  for (const Stage& st : world.stages) {
    auto it = pools.find(st.target);
    if (it == pools.end()) throw WorldError("learn_staged_informative: no examples for target `" + st.target + "`");
    Selection s = select_and_learn_stage(world, task, st, joined, it->second, seed, opts);
    if (selected) (*selected)[st.target] = s.examples;
    join_stage(world, st, std::move(s.stage), opts, joined, out);
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace strata::domain
