// Runs `strata robustness` on a tiny sweep twice (1 and 2 threads) and checks its outputs: the
// files, their shape, the oracle's plans all succeed, the probabilistic planner succeeds on
// noise-free scenes with a high plan probability, and the two runs are byte-identical.
#include <cstdio>
#include <cmath>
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

  // Several knobs, scenes with spares, attributes perceived: the summary beside the per-knob
  // outputs, the calibration fields, and on these held-out scenes (seed 11; the shipped
  // calibration was fitted on other scenes) a statistical check of the plan probability: over
  // 36 plans its mean is within 0.12 of the success rate (about two standard errors), noise-free
  // plans all succeed with P >= 0.9, and its Brier score is below the crisp baseline's.
  {
    std::string dir = out + "/knobs";
    std::string cmd = strata + " robustness --knobs pixel,contrast --mode perceived --spares 2 --levels 0,1.5,2.5 "
                      "--scenes 6 --seed 11 -j 2 --out " + dir + " > " + out + "/knobs.txt 2>&1";
    if (std::system(cmd.c_str()) != 0) return fail("command failed: " + cmd + "\n" + slurp(out + "/knobs.txt"));
    for (const char* f : {"summary.json", "summary.tsv", "robustness.svg", "reliability.svg", "pixel/robustness.json",
                          "pixel/reliability.svg", "contrast/scenes.jsonl"})
      if (slurp(dir + "/" + f).empty()) return fail(std::string("missing ") + f);
    auto sum = nlohmann::json::parse(slurp(dir + "/summary.json"));
    if (sum.at("table").size() != 2 * 3 * 3) return fail("summary table: expected knob x level x method rows");
    if (!sum.at("probabilistic_plan_probability").at("per_knob").contains("contrast")) return fail("no per-knob calibration");
    double p = 0, y = 0, n = 0;
    for (const char* k : {"pixel", "contrast"}) {
      auto r = nlohmann::json::parse(slurp(dir + "/" + k + "/robustness.json"));
      if (r.at("spares") != 2) return fail("spares not recorded");
      for (const auto& lv : r.at("per_level")) {
        const auto& m = lv.at("methods");
        for (const char* f : {"brier", "log_loss", "ece"})
          if (!m.at("probabilistic").contains(f)) return fail(std::string("no ") + f);
        if (!lv.at("atoms").at("plan_events").contains("dispersion")) return fail("no atom diagnostics");
        if (!lv.contains("paired_difference_probabilistic_minus_crisp")) return fail("no paired difference");
      }
      std::istringstream ls(slurp(dir + "/" + k + "/scenes.jsonl"));
      for (std::string l; std::getline(ls, l);) {
        auto s = nlohmann::json::parse(l);
        const auto& pr = s.at("probabilistic");
        p += pr.at("probability").get<double>(), y += pr.at("success").get<bool>(), n += 1;
        if (s.at("level") == 0 && (!pr.at("success").get<bool>() || pr.at("probability").get<double>() < 0.9))
          return fail("a noise-free scene with spares: plan failed or P < 0.9: " + l);
      }
    }
    if (n != 36) return fail("expected 36 plans");
    if (std::abs(p / n - y / n) > 0.12)
      return fail("plan probability off its success rate: mean P " + std::to_string(p / n) + ", success " + std::to_string(y / n));
    double bp = 0, bc = 0;
    for (const auto& row : sum.at("table")) {
      if (row.at("method") == "probabilistic") bp += row.at("brier").get<double>();
      if (row.at("method") == "crisp") bc += row.at("brier").get<double>();
    }
    if (!(bp < bc)) return fail("the probabilistic plan's Brier score is not below the crisp baseline's");
  }
  std::printf("robustness_check: ok\n");
  return 0;
}
