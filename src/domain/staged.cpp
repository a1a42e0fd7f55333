// The staged learner.
#include "strata/domain/staged.hpp"

#include <chrono>

#include "strata/domain/metrics.hpp"
#include "strata/logic/parser.hpp"

namespace strata::domain {

std::vector<std::string> stage_targets(const World& world) {
  std::vector<std::string> t;
  for (const auto& s : world.stages) t.push_back(s.target);
  return t;
}

std::string stage_background(const World& world, const BlockTask& task, const std::string& joined) {
  std::string s = world.bk + "\n" + task_facts(task, world.catalogue);
  if (!joined.empty()) s += "\n% learned and injected clauses of the earlier stages\n" + joined;
  return s;
}

StageResult learn_stage(const World& world, const BlockTask& task, const Stage& stage, const std::string& joined,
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
  r.clauses = lr.program;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

StagedResult learn_staged(const World& world, const BlockTask& task,
                          const std::map<std::string, std::vector<LabelledExample>>& examples,
                          const StagedOptions& opts) {
  auto t0 = std::chrono::steady_clock::now();
  StagedResult out;
  std::string joined;  // what has joined B so far
  for (const Stage& st : world.stages) {
    auto it = examples.find(st.target);
    if (it == examples.end()) throw WorldError("learn_staged: no examples for target `" + st.target + "`");
    StageResult r = learn_stage(world, task, st, joined, it->second, opts);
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
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace strata::domain
