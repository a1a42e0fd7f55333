// strata — command-line entry point. Each subcommand is a thin wrapper over a library call.
#include <cctype>
#include <cmath>
#include <pthread.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>
#include <iostream>

#include "cli.hpp"
#include "output.hpp"
#include "strata/logic/engine.hpp"
#include "strata/logic/io.hpp"

namespace strata::cli {

// Commands that need the perception layer: run here in strata-perception, handed to it by
// strata (see tools/CMakeLists.txt).
#if STRATA_CLI_PERCEPTION
#define STRATA_PCMD(fn) fn
#else
#define STRATA_PCMD(fn) forward_perception
#endif

static std::string g_command;  // the subcommand being run, for forward_perception

int forward_perception(const std::vector<std::string>& args) { return run_in_perception(g_command, args); }

int run_in_perception(const std::string& command, const std::vector<std::string>& args) {
  char self[4096];
  ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
  if (n <= 0) throw std::runtime_error(std::string("cannot locate this executable: ") + std::strerror(errno));
  self[n] = 0;
  std::string dir(self);
  dir = dir.substr(0, dir.rfind('/') + 1);
  std::string helper = dir + "strata-perception";
  if (access(helper.c_str(), X_OK) != 0)
    throw std::runtime_error("strata " + command + " needs the perception layer's executable " + helper +
                             ", which is not there (a build configured with -DSTRATA_WITH_PERCEPTION=OFF has none)");
  std::vector<std::string> all{helper, command};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> av;
  for (auto& x : all) av.push_back(x.data());
  av.push_back(nullptr);
  std::fflush(stdout);
  std::fflush(stderr);
  std::cout.flush();
  execv(helper.c_str(), av.data());
  throw std::runtime_error("strata " + command + " needs the perception layer's executable " + helper + ": " +
                           std::strerror(errno));
}

std::string read_text(const std::string& path) { return logic::read_file(path); }

bool is_image_path(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  for (const char* x : {".png", ".jpg", ".jpeg", ".pgm", ".ppm", ".bmp"})
    if (e == x) return true;
  return false;
}

static const Command kCommands[] = {
    {"prove", "prove [--max-depth N] [--max-steps N] [--timeout S] [--max-memory MB] [--max-answers N] FILE.pl GOAL",
     "print every answer of GOAL against FILE.pl, as SWI-Prolog's print/1 writes it", cmd_prove},
    {"check", "check [--max-depth N] [--max-steps N] [--timeout S] [--max-memory MB] FILE.pl...", "parse the files and report their errors", cmd_check},
    {"prob", "prob [--emit ground|circuit.dot] [--evidence 'ATOM[=true|false];...'] [--timeout S] "
             "[--max-steps N] [--max-depth N] [--max-memory MB] [--log] [--approx exact|sample|bounds] [--samples N] [--seed S] "
             "[--depth D] FILE.pl",
     "ProbLog inference: the probability of every query, given the evidence (exact by default; "
     "sampling with 95% intervals or anytime bounds on request)", cmd_prob},
    {"mpe", "mpe [--timeout S] [--max-steps N] [--max-depth N] [--max-memory MB] FILE.pl", "the most probable world given the evidence, and its probability", cmd_mpe},
    {"explain", "explain [--k N] [--timeout S] [--max-steps N] [--max-depth N] [--max-memory MB] FILE.pl QUERY",
     "the N most probable explanations of QUERY (conjunctions of choices), with probabilities", cmd_explain},
    {"learn", "learn [--noisy] [--json] [--stats] [--quiet] [--timeout S] [--max-tested N] [--max-steps N] "
              "[--max-depth N] [--max-body N] [--max-vars N] [--max-memory MB] [--max-inventions N] "
              "[--ignore-unsupported] [--strict] DIR",
     "learn a program from a Popper task directory (bk.pl, exs.pl, bias.pl)", cmd_learn},
    {"render", "render [--task DIR] [--scene workspace|state] [--seed S] [--count N] [--noise KNOB=LEVEL,...] [--spares N] --out DIR",
     "render block-world scenes with AprilTags and their ground-truth JSON", STRATA_PCMD(cmd_render)},
    {"perceive", "perceive [--task DIR] [--calibration C.json] [--mode perceived|catalogue] [--max-pixels N] [--camera CAM.json] "
                 "[--emit problog] [--out atoms.jsonl] [--decimate F] [--sigma F] [--refine 0|1] [--detector-threads N] "
                 "[--population spares|plain] IMAGE|DIR",
     "detect tagged blocks in images and ground them into weighted atoms (one JSON line per image)", STRATA_PCMD(cmd_perceive)},
    {"calibrate", "calibrate [--task DIR] [--scenes N] [--seed S] [--max-level L] [--report DIR] --out C.json",
     "render calibration sets, fit detection and attribute confidences (Ceres), report NLL and ECE", STRATA_PCMD(cmd_calibrate)},
    {"perception-report", "perception-report [--task DIR] [--calibration C.json] [--scenes N] [--levels 0,1,2,3] [--knobs K,...] [--out DIR]",
     "recall, wrong ids, attribute accuracy and calibration per noise knob and level, and timings", STRATA_PCMD(cmd_perception_report)},
    {"block-plan", "block-plan [--task DIR] [--rules H.pl] [--seed S] [--rep R] [--which T|test]",
     "the crisp plan for a generated task of a task folder under a rule set (default H_GT), as pick/place actions",
     cmd_block_plan},
    {"train", "train [--task DIR] [--stages FILE] [--seed S] [--rep R] [--which T] [--export DIR] [--timeout S] --out H.pl",
     "learn a task's rule set H (every stage of stages.txt, or of --stages FILE) from generated demonstrations",
     cmd_train},
    {"experiment", "experiment paper [--reps N] [--seed S] [--out DIR] [--export DIR] [--jobs J] "
                   "[--fractions F,...] [--select random|informative] [--timeout S] [--task DIR] [--stages FILE] "
                   "[--quiet] [--shard I/N]",
     "the paper's experiment: goal satisfaction, rule match and demonstrations needed; results.json/csv/svg",
     cmd_experiment},
    {"plan", "plan --rules H.pl --atoms ATOMS.pl|IMAGE [--task DIR] [--heights 2,3,4] [--k N] [--min-prob P] [--json] [--stages] "
             "[--bk FILE|none] [--objective FILE|none] [--calibration C.json] [--timeout S] [--max-expansions N] "
             "[--max-candidates N] [--max-steps N] [--lineage-steps N] [--explain N] [--grounding auto|lineage|problog] "
             "[--max-pixels N] [--max-memory MB] [--population spares|plain]",
     "the most probable plan whose towers satisfy the objective, its pick/place actions and why", cmd_plan},
    {"batch", "batch DIR [--task DIR] [--rules H.pl] --out results.jsonl [--calibration C.json] [-j N] [--resume] [--strict] "
              "[--shard I/N] [--heights 2,3,4] [--k N] [--min-prob P] [--timeout S] [--max-candidates N] "
              "[--max-expansions N] [--max-steps N] [--lineage-steps N] [--grounding auto|lineage|problog] [--quiet] "
              "[--retry-errors] [--max-pixels N] [--max-memory MB] [--population spares|plain]",
     "every image of DIR (recursively) through perception and the planner, one JSON line each, in path order", STRATA_PCMD(cmd_batch)},
    {"merge", "merge --out OUT [--quiet] SHARD.jsonl...|SHARD_DIR...",
     "combine the shards of batch, robustness or experiment paper --shard I/N into the output of one run",
     cmd_merge},
    {"submit", "submit slurm batch|robustness|experiment ... --out OUT [--shards N] [--partition P] [--time T] "
               "[--cpus-per-task C] [--mem M] [--account A] [--qos Q] [--work DIR] [--strata PATH] [--dry-run]",
     "run a batch, a robustness sweep or the paper's experiment as a Slurm array job and a dependent merge job",
     STRATA_PCMD(cmd_submit)},
    {"robustness", "robustness --noise KNOB[+KNOB...]|--knobs K1,K2+K3,...|all --out DIR [--task DIR] [--levels 0,1,2,3] [--scenes N] [--seed S] "
                   "[--spares N] [--rules H.pl] [--mode catalogue|perceived] [--calibration C.json] [--heights 2,3,4] [-j N] "
                   "[--shard I/N]",
     "goal satisfaction against a noise knob's levels for the probabilistic planner, a crisp baseline and an oracle, "
     "on the same rendered scenes; JSON and plots", STRATA_PCMD(cmd_robustness)},
};

static void usage(std::FILE* f) {
  std::fprintf(f, "usage: strata COMMAND [ARGS]\n\ncommands:\n");
  for (const Command& c : kCommands) std::fprintf(f, "  %-8s %s\n", c.name, c.summary);
  std::fprintf(f, "\n'strata COMMAND --help' shows a command's options.\n");
}

Args::Args(const std::vector<std::string>& argv, const std::vector<std::string>& flags) {
  bool only_pos = false;
  for (size_t i = 0; i < argv.size(); ++i) {
    std::string a = argv[i];
    // short options: -j 2, -j2 (a dash and a letter), read as --j
    if (!only_pos && a.size() >= 2 && a[0] == '-' && a[1] != '-' && std::isalpha(static_cast<unsigned char>(a[1]))) {
      std::string name(1, a[1]);
      a = a.size() > 2 ? "--" + name + "=" + a.substr(2) : "--" + name;
    }
    if (only_pos || a.size() < 3 || a.compare(0, 2, "--") != 0) {
      if (a == "--") {
        only_pos = true;
        continue;
      }
      pos_.push_back(a);
      continue;
    }
    std::string name = a.substr(2), value;
    auto eq = name.find('=');
    if (eq != std::string::npos) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
    } else if (std::find(flags.begin(), flags.end(), name) == flags.end()) {
      if (i + 1 >= argv.size()) throw UsageError("option --" + name + " needs a value");
      value = argv[++i];
    }
    opts_[name] = value;
  }
}

std::optional<std::string> Args::get(const std::string& name) const {
  auto it = opts_.find(name);
  if (it == opts_.end()) return std::nullopt;
  return it->second;
}

std::string Args::get_or(const std::string& name, const std::string& dflt) const {
  auto v = get(name);
  return v ? *v : dflt;
}

uint64_t Args::get_u64(const std::string& name, uint64_t dflt) const {
  auto v = get(name);
  if (!v) return dflt;
  char* end = nullptr;
  errno = 0;
  unsigned long long x = std::strtoull(v->c_str(), &end, 10);
  if (v->empty() || *end || errno || (*v)[0] == '-')
    throw UsageError("option --" + name + " needs a non-negative integer, got '" + *v + "'");
  return x;
}

double Args::get_double(const std::string& name, double dflt) const {
  auto v = get(name);
  if (!v) return dflt;
  char* end = nullptr;
  double x = std::strtod(v->c_str(), &end);
  if (v->empty() || *end || !(x >= 0) || std::isinf(x))
    throw UsageError("option --" + name + " needs a non-negative number, got '" + *v + "'");
  return x;
}

double Args::get_seconds(const std::string& name, double dflt) const {
  auto v = get(name);
  if (!v) return dflt;
  char* end = nullptr;
  double x = std::strtod(v->c_str(), &end);
  if (v->empty() || *end || !(x >= 0))  // NaN fails x >= 0
    throw UsageError("option --" + name + " needs a non-negative number of seconds or 'inf', got '" + *v + "'");
  return std::min(x, logic::kNoTimeLimit);
}

void Args::check_known(const std::vector<std::string>& known) const {
  for (auto& [k, v] : opts_)
    if (std::find(known.begin(), known.end(), k) == known.end()) throw UsageError("unknown option --" + k);
}

}  // namespace strata::cli

namespace {
struct Job {
  int argc;
  char** argv;
  int rc = 0;
};

void* run_main(void* p) {
  using namespace strata::cli;
  Job& job = *static_cast<Job*>(p);
  if (job.argc < 2) {
    usage(stderr);
    job.rc = 2;
    return nullptr;
  }
  std::string name = job.argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    usage(stdout);
    return nullptr;
  }
  if (name == "--version") {
    std::printf("strata 0.1.0\n");
    return nullptr;
  }
  std::vector<std::string> args(job.argv + 2, job.argv + job.argc);
  for (const Command& c : kCommands) {
    if (name != c.name) continue;
    if (!args.empty() && (args[0] == "--help" || args[0] == "-h")) {
      std::printf("usage: strata %s\n  %s\n%s", c.usage, c.summary, limit_help(c.name).c_str());
      return nullptr;
    }
    g_command = c.name;
    try {
      job.rc = c.run(args);
    } catch (const UsageError& e) {
      std::fprintf(stderr, "strata %s: error: %s\nusage: strata %s\n", c.name, e.what(), c.usage);
      job.rc = 2;
    } catch (const std::bad_alloc&) {
      std::fprintf(stderr, "strata %s: error: out of memory (lower the limits, e.g. --max-memory)\n", c.name);
      job.rc = 2;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "strata %s: error: %s\n", c.name, e.what());
      job.rc = 2;
    }
    // No command succeeds after losing output: a failed write to stdout (a full disk, a closed
    // pipe, /dev/full) is an error.
    if (!check_stdout()) {
      std::fprintf(stderr, "strata %s: error: cannot write the output: %s\n", c.name, std::strerror(errno));
      job.rc = 2;
    }
    return nullptr;
  }
  std::fprintf(stderr, "strata: error: unknown command '%s'\n", name.c_str());
  usage(stderr);
  job.rc = 2;
  return nullptr;
}
}  // namespace

int main(int argc, char** argv) {
  std::ios::sync_with_stdio(false);
  // Deep recursion in user programs lives on the engine's own stacks; a large C stack covers
  // the recursive walks over deeply nested terms.
  Job job{argc, argv};
  pthread_attr_t attr;
  pthread_attr_init(&attr);
  pthread_attr_setstacksize(&attr, size_t(1) << 30);
  pthread_t t;
  if (pthread_create(&t, &attr, run_main, &job) != 0) {
    run_main(&job);
  } else {
    pthread_join(t, nullptr);
  }
  if (!strata::cli::check_stdout() && job.rc == 0) {
    std::fprintf(stderr, "strata: error: cannot write the output: %s\n", std::strerror(errno));
    job.rc = 2;
  }
  return job.rc;
}
