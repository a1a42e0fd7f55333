// Runs `strata robustness` on a tiny sweep twice (1 and 2 threads) and checks its outputs: the
// files, their shape, the oracle's plans all succeed, the probabilistic planner succeeds on
// noise-free scenes with a high plan probability, and the two runs are byte-identical.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "check.hpp"

const char* const kCheckName = "robustness_check";

int main(int argc, char** argv) {
  if (argc != 3) return fail("usage: robustness_check STRATA OUTDIR");
  std::string strata = argv[1], out = argv[2];
  for (int j : {2, 1}) {
    std::string cmd = strata + " robustness --noise tagsize --levels 0,1.5 --scenes 3 --seed 1 -j " +
                      std::to_string(j) + " --out " + out + "/j" + std::to_string(j) + " > " + out + "/j" +
                      std::to_string(j) + ".txt 2>&1";
    std::system(("mkdir -p " + out).c_str());
    if (std::system(cmd.c_str()) != 0) return fail("command failed: " + cmd + "\n" + slurp(out + "/j" + std::to_string(j) + ".txt"));
  }
  for (const char* f : {"robustness.json", "scenes.jsonl", "robustness.svg", "reliability.svg"})
    if (slurp(out + "/j1/" + f) != slurp(out + "/j2/" + f)) return fail(std::string(f) + " differs between -j 1 and -j 2");
  auto r = nlohmann::json::parse(slurp(out + "/j1/robustness.json"));
  if (r.at("per_level").size() != 2) return fail("expected 2 levels");
  for (const auto& lv : r.at("per_level")) {
    if (lv.at("scenes") != 3) return fail("expected 3 scenes per level");
    if (lv.at("methods").at("oracle").at("goal_satisfaction") != 1.0) return fail("an oracle plan failed");
  }
  const auto& clean = r.at("per_level")[0].at("methods").at("probabilistic");
  if (clean.at("goal_satisfaction") != 1.0) return fail("a probabilistic plan failed on a noise-free scene");
  if (clean.at("mean_plan_probability").get<double>() < 0.5) return fail("low plan probability on noise-free scenes");
  std::istringstream lines(slurp(out + "/j1/scenes.jsonl"));
  std::string line;
  int n = 0;
  while (std::getline(lines, line)) {
    auto s = nlohmann::json::parse(line);
    if (!s.contains("probabilistic") || !s.contains("crisp") || !s.contains("oracle")) return fail("a scene line lacks a method");
    ++n;
  }
  if (n != 6) return fail("expected 6 scene lines, got " + std::to_string(n));
  if (slurp(out + "/j1/robustness.svg").find("<svg") == std::string::npos) return fail("no plot");
  std::printf("robustness_check: ok\n");
  return 0;
}
