// strata robustness: how well plans hold up as perception gets worse — argument parsing,
// progress on stderr, the files and the report; the experiment itself is the library's
// (strata/domain/robustness.hpp: run_robustness).
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <thread>

#include "cli.hpp"
#include "task.hpp"
#include "merge_kinds.hpp"
#include "output.hpp"
#include "strata/domain/robustness.hpp"
#include "strata/perception/render.hpp"

namespace strata::cli {

namespace {

namespace fs = std::filesystem;

std::vector<double> parse_levels(const std::string& s) {
  std::vector<double> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    double v = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != 0 || !(v >= 0 && v <= 3)) throw UsageError("--levels takes levels in [0,3], e.g. 0,1,2,3");
    out.push_back(v);
  }
  if (out.empty()) throw UsageError("--levels takes levels in [0,3], e.g. 0,1,2,3");
  return out;
}

// Progress on stderr: a bar on a terminal, else a line every tenth of the scenes.
class Progress {
 public:
  Progress() : tty_(isatty(2)) {}
  // Called one at a time (RobustnessOptions::progress).
  void operator()(size_t d, size_t total) {
    if (tty_) {
      int width = 30, filled = int(double(d) / double(total) * width);
      std::fprintf(stderr, "\r[%s%s] %zu/%zu scenes", std::string(size_t(filled), '#').c_str(),
                   std::string(size_t(width - filled), ' ').c_str(), d, total);
      if (d == total) std::fprintf(stderr, "\n");
    } else if (d == total || d % std::max<size_t>(1, total / 10) == 0) {
      std::fprintf(stderr, "strata robustness: %zu/%zu scenes\n", d, total);
    }
  }

 private:
  bool tty_;
};

// The files of one sweep or of the summary in `dir` (created when missing), each replaced whole
// (output.hpp: a temporary file beside it, fsync'ed and renamed; any failure is an error and
// leaves the old file as it was).
void write_files(const fs::path& dir, const std::vector<domain::OutputFile>& files) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir.string() + ": cannot create: " + ec.message());
  for (const domain::OutputFile& f : files) write_file_atomic((dir / f.name).string(), f.text);
}

}  // namespace

RobustnessGrid robustness_grid(const Args& a) {
  if (!a.has("noise") && !a.has("knobs")) throw UsageError("--noise KNOB (or --knobs K1,K2,...|all) is required");
  if (a.has("noise") && a.has("knobs")) throw UsageError("give --noise KNOB or --knobs K1,K2,..., not both");
  const auto& known = perception::noise_knobs();
  std::vector<std::string> knobs;
  if (auto k = a.get("noise")) {
    knobs.push_back(*k);
  } else {
    std::string list = *a.get("knobs");
    if (list == "all") {
      knobs = known;
    } else {
      std::stringstream ss(list);
      std::string item;
      while (std::getline(ss, item, ','))
        if (std::find(knobs.begin(), knobs.end(), item) == knobs.end()) knobs.push_back(item);
    }
  }
  if (knobs.empty()) throw UsageError("--knobs names no knob");
  std::vector<double> levels = parse_levels(a.get_or("levels", "0,1,2,3"));
  std::sort(levels.begin(), levels.end());
  levels.erase(std::unique(levels.begin(), levels.end()), levels.end());
  return {knobs, levels};
}

int cmd_robustness(const std::vector<std::string>& argv) {
  Args a(argv, {});
  a.check_known({"noise", "knobs", "levels", "scenes", "seed", "out", "rules", "calibration", "data", "task", "j", "heights",
                 "mode", "spares", "shard"});
  if (!a.positional().empty()) throw UsageError("unexpected argument " + a.positional()[0]);
  auto out_dir = a.get("out");
  if ((!a.has("noise") && !a.has("knobs")) || !out_dir)
    throw UsageError("--noise KNOB (or --knobs K1,K2,...|all) and --out DIR are required");
  RobustnessGrid grid = robustness_grid(a);
  domain::RobustnessOptions o;
  o.knobs = std::move(grid.knobs);
  o.levels = std::move(grid.levels);
  o.scenes = int(a.get_u64("scenes", 20));
  if (o.scenes <= 0) throw UsageError("--scenes must be positive");
  uint64_t spares = a.get_u64("spares", 0);
  if (spares > 4) throw UsageError("--spares takes 0 to 4");
  o.spares = int(spares);
  o.seed = a.get_u64("seed", 1);
  o.mode = a.get_or("mode", "catalogue");
  if (o.mode != "catalogue" && o.mode != "perceived") throw UsageError("--mode takes catalogue or perceived");
  unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  o.jobs = unsigned(std::max<uint64_t>(1, a.get_u64("j", hw)));
  if (auto r = a.get("rules")) {
    o.rules = read_text(*r);
    o.rules_name = *r;
  }
  if (auto h = a.get("heights")) {
    o.heights.clear();
    std::stringstream ss(*h);
    std::string item;
    while (std::getline(ss, item, ',')) o.heights.push_back(std::atoi(item.c_str()));
  }
  o.data_dir = perceivable_task_folder(a);
  if (!a.has("heights")) o.heights = task_world(a).spec.generator.test.goal;
  o.calibration = a.get_or("calibration", "");
  o.summary = a.has("knobs");
  try {  // the knobs (one of noise_knobs() or a mixture K1+K2+...), levels, heights, ...
    domain::check_robustness_options(o);
  } catch (const world::WorldError& e) {
    throw UsageError(e.what());
  }
  o.progress = Progress();

  if (auto sh = a.get("shard")) {  // a part of the cells, for `strata merge`
    const ShardSpec spec = parse_shard(*sh);
    std::vector<size_t> cells;
    for (size_t c = 0; c < domain::robustness_cell_count(o); ++c)
      if (c % spec.count == spec.index) cells.push_back(c);
    std::vector<domain::RobustnessCell> done = domain::run_robustness_cells(task_world(a), o, cells);
    write_robustness_shard(*out_dir, spec, o, done);
    std::printf("wrote shard %zu of %zu (%zu of %zu cells) in %s: shard.json, records.jsonl\n", spec.index, spec.count,
                cells.size(), domain::robustness_cell_count(o), out_dir->c_str());
    return 0;
  }
  domain::RobustnessResult res = domain::run_robustness(task_world(a), o, [&](const domain::RobustnessSweep& sw) {
    write_robustness_sweep(*out_dir, o, sw);
  });
  return finish_robustness(*out_dir, o, res, false);
}

void write_robustness_sweep(const std::string& out_dir, const domain::RobustnessOptions& o,
                            const domain::RobustnessSweep& sw) {
  const fs::path dir(out_dir);
  write_files(o.summary ? dir / sw.knob : dir, domain::sweep_files(sw, o));
}

int finish_robustness(const std::string& out_dir, const domain::RobustnessOptions& o,
                      const domain::RobustnessResult& res, bool write_sweeps) {
  if (write_sweeps)
    for (const domain::RobustnessSweep& sw : res.sweeps) write_robustness_sweep(out_dir, o, sw);
  for (const domain::RobustnessSweep& sw : res.sweeps) std::fputs(domain::sweep_report(sw, o).c_str(), stdout);
  {  // timing goes to stderr only: the files are the same for any -j and machine
    std::vector<double> ms;
    for (const domain::RobustnessSweep& sw : res.sweeps)
      for (const domain::SceneRecord& r : sw.records)
        if (r.error.empty()) ms.push_back(r.plan_cpu_ms);
    if (!ms.empty()) {
      std::sort(ms.begin(), ms.end());
      std::fprintf(stderr, "strata robustness: probabilistic planning %.1f ms CPU per scene (median of %zu; max %.1f)\n",
                   ms[ms.size() / 2], ms.size(), ms.back());
    }
  }
  if (!o.summary) {
    std::printf("wrote robustness.json, scenes.jsonl, robustness.svg, reliability.svg in %s\n", out_dir.c_str());
    return 0;
  }
  write_files(fs::path(out_dir), domain::summary_files(res, o));
  std::fputs(domain::summary_report(res).c_str(), stdout);
  std::printf("wrote summary.json, summary.tsv, robustness.svg, reliability.svg in %s and one folder per knob\n",
              out_dir.c_str());
  return 0;
}

}  // namespace strata::cli
