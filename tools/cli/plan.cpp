// strata plan: the most probable goal-satisfying plan from weighted atoms (or an image).
#ifdef STRATA_HAVE_plan
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "cli.hpp"
#include "strata/plan/plan.hpp"
#ifdef STRATA_HAVE_perception
#include <opencv2/imgcodecs.hpp>

#include "strata/perception/perception.hpp"
#endif

namespace strata::cli {

namespace fs = std::filesystem;

namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot read file");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool image_path(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  for (const char* x : {".png", ".jpg", ".jpeg", ".pgm", ".ppm", ".bmp"})
    if (e == x) return true;
  return false;
}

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

// bk.pl / objective.pl: the option, else next to the rules, else the data directory.
std::string companion(const Args& a, const std::string& opt, const std::string& file, const std::string& rules) {
  if (auto v = a.get(opt)) return *v == "none" ? "" : *v;
  std::error_code ec;
  fs::path next = fs::path(rules).parent_path() / file;
  if (fs::exists(next, ec)) return next.string();
  std::string data = a.get_or("data", "");
#ifdef STRATA_HAVE_perception
  if (data.empty()) data = perception::default_data_dir();
#endif
  if (data.empty()) {
    if (const char* env = std::getenv("STRATA_DATA")) data = env;
  }
  fs::path p = fs::path(data) / "block_assembly" / file;
  if (!data.empty() && fs::exists(p, ec)) return p.string();
  throw UsageError("cannot find " + file + " (give --" + opt + " FILE, or --" + opt + " none)");
}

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
                 "max-expansions", "max-candidates", "max-steps", "data", "calibration", "explain", "grounding"});
  if (!a.positional().empty()) throw UsageError("unexpected argument " + a.positional()[0]);
  if (!a.has("rules")) throw UsageError("--rules H.pl is required");
  if (!a.has("atoms")) throw UsageError("--atoms ATOMS.pl|IMAGE is required");
  std::string rules_path = *a.get("rules");
  plan::PlanOptions o;
  if (auto h = a.get("heights")) o.heights = parse_heights(*h);
  o.k = a.get_u64("k", 3);
  o.min_prob = a.get_double("min-prob", 0);
  if (o.min_prob < 0 || o.min_prob > 1) throw UsageError("--min-prob takes a probability in [0,1]");
  o.explain_atoms = a.get_u64("explain", o.explain_atoms);
  o.timeout_s = a.get_double("timeout", o.timeout_s);
  o.max_expansions = a.get_u64("max-expansions", o.max_expansions);
  o.max_candidates = a.get_u64("max-candidates", o.max_candidates);
  o.max_steps = a.get_u64("max-steps", o.max_steps);
  o.grounding = a.get_or("grounding", "auto");
  if (o.grounding != "auto" && o.grounding != "lineage" && o.grounding != "problog")
    throw UsageError("--grounding takes auto, lineage or problog");

  std::string program;
  for (const std::string& f : {companion(a, "bk", "bk.pl", rules_path), rules_path,
                               companion(a, "objective", "objective.pl", rules_path)})
    if (!f.empty()) program += read_text(f) + "\n";

  std::string atoms_path = *a.get("atoms");
  plan::AtomsText at;
  std::string perceived_json;
  if (image_path(atoms_path)) {
#ifdef STRATA_HAVE_perception
    perception::Perceiver perc(a.get_or("data", perception::default_data_dir()), a.get_or("calibration", ""));
    cv::Mat img = cv::imread(atoms_path, cv::IMREAD_COLOR);
    if (img.empty()) throw std::runtime_error(atoms_path + ": cannot read image");
    perception::SceneResult sr = perc.perceive(img);
    at.atoms = sr.grounding.atoms;
    at.groups = sr.grounding.groups;
    perceived_json = perception::to_json(sr.grounding);
#else
    throw UsageError("this strata was built without the perception layer: give --atoms a .pl file");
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
        std::printf("  %s: p = %.4f; if certain, P = %.6f (+%.6f)\n", in.atom.c_str(), in.p, in.p_goal_if_true, in.gain);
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
#endif
