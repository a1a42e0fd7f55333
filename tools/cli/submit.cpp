// strata submit slurm: a batch, a robustness sweep or the paper's experiment as a Slurm array job
// and a dependent merge job (docs/cluster.md).
//
//   strata submit slurm batch DIR --out R.jsonl --shards N [SLURM OPTIONS] [batch options]
//   strata submit slurm robustness --out DIR [SLURM OPTIONS] [robustness options]
//   strata submit slurm experiment paper --out DIR [--reps R] [SLURM OPTIONS] [experiment options]
//
// It writes WORK/array.sbatch, WORK/merge.sbatch and WORK/submit.sh (WORK: --work, default
// OUT.slurm), then submits the array and the merge (afterok on the array) with sbatch, unless
// --dry-run. Array task I runs the command on its part (--shard I/N) into WORK/shards/, with
// --resume for batch, so that a requeued task (--requeue: node failure, `scontrol requeue`)
// carries on where it stopped; the merge job writes OUT with `strata merge`, exactly as one run
// on one machine would have.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <climits>
#include <cstdio>
#include <filesystem>
#include <set>

#include "cli.hpp"
#include "task.hpp"
#include "output.hpp"

namespace strata::cli {

namespace {

namespace fs = std::filesystem;

std::string sh_quote(const std::string& s) {
  if (!s.empty() && s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-./=:,+@%") ==
                        std::string::npos)
    return s;
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string self_path() {
  char buf[PATH_MAX];
  ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) throw std::runtime_error("cannot find strata's own path (/proc/self/exe); give --strata PATH");
  std::string p(buf, size_t(n));
  // strata hands image commands to strata-perception beside it; the scripts call strata itself.
  fs::path q(p);
  if (q.filename() == "strata-perception" && fs::exists(q.parent_path() / "strata")) return (q.parent_path() / "strata").string();
  return p;
}

// Runs a command line through /bin/sh; returns its stdout; throws with its output on failure.
std::string run_shell(const std::string& cmd) {
  std::string full = cmd + " 2>&1";
  std::FILE* p = ::popen(full.c_str(), "r");
  if (!p) throw std::runtime_error("cannot run " + cmd);
  std::string out;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  int st = ::pclose(p);
  if (st != 0) {
    int code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    throw std::runtime_error("`" + cmd + "` failed (exit " + std::to_string(code) + "): " + out);
  }
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return out;
}

}  // namespace

int cmd_submit(const std::vector<std::string>& argv) {
  if (argv.size() < 2 || argv[0] != "slurm")
    throw UsageError("expected: submit slurm batch|robustness|experiment ... (the one scheduler is Slurm)");
  const std::string verb = argv[1];
  if (verb != "batch" && verb != "robustness" && verb != "experiment")
    throw UsageError("submit slurm takes batch, robustness or experiment, not '" + verb + "'");
  // Submit's own options are taken out; every other argument goes to the verb as it is.
  static const std::set<std::string> own_valued = {"partition", "time", "cpus-per-task", "mem", "account", "qos",
                                                   "work", "strata", "shards", "sbatch", "out"};
  static const std::set<std::string> own_flags = {"dry-run"};
  std::map<std::string, std::string> own;
  std::vector<std::string> pass;
  for (size_t i = 2; i < argv.size(); ++i) {
    std::string x = argv[i];
    if (x == "-j" || (x.rfind("-j", 0) == 0 && x.size() > 2) || x == "--j" || x.rfind("--j=", 0) == 0 || x == "--jobs" ||
        x.rfind("--jobs=", 0) == 0)
      throw UsageError("give --cpus-per-task C: each array task runs with -j C");
    if (x == "--shard" || x.rfind("--shard=", 0) == 0) throw UsageError("--shard is set per array task; give --shards N");
    if (x.rfind("--", 0) == 0 && x.size() > 2) {
      std::string name = x.substr(2), value;
      bool inline_value = false;
      if (auto eq = name.find('='); eq != std::string::npos) {
        value = name.substr(eq + 1);
        name = name.substr(0, eq);
        inline_value = true;
      }
      if (own_flags.count(name)) {
        own[name] = "1";
        continue;
      }
      if (own_valued.count(name)) {
        if (!inline_value) {
          if (i + 1 >= argv.size()) throw UsageError("--" + name + " needs a value");
          value = argv[++i];
        }
        own[name] = value;
        continue;
      }
    }
    pass.push_back(x);
  }
  auto opt = [&](const std::string& k) -> std::optional<std::string> {
    auto it = own.find(k);
    return it == own.end() ? std::nullopt : std::optional<std::string>(it->second);
  };
  if (!opt("out")) throw UsageError("--out is required (the merged output)");
  const std::string out = *opt("out");
  size_t cpus = 1;
  if (auto c = opt("cpus-per-task")) {
    char* end = nullptr;
    unsigned long v = std::strtoul(c->c_str(), &end, 10);
    if (c->empty() || *end || v == 0 || v > 4096) throw UsageError("--cpus-per-task takes a positive number");
    cpus = v;
  }
  size_t tasks = 0;
  if (verb == "batch") {
    if (!opt("shards")) throw UsageError("--shards N is required: the number of array tasks");
    const std::string text = *opt("shards");  // (end points into it)
    char* end = nullptr;
    unsigned long v = std::strtoul(text.c_str(), &end, 10);
    if (text.empty() || *end || v == 0 || v > 100000) throw UsageError("--shards takes a positive number");
    tasks = v;
    bool has_dir = false;
    std::error_code dir_ec;
    for (const auto& p : pass)
      if (p.rfind("-", 0) != 0 && fs::is_directory(p, dir_ec)) has_dir = true;
    if (!has_dir) throw UsageError("expected the image folder (an existing directory): submit slurm batch DIR --out R.jsonl --shards N");
    if (!Args(pass, {"resume", "strict", "quiet", "retry-errors"}).has("rules")) {  // learned (or read from the cache) once, here, and handed to every task
      const std::string learned =
          fs::absolute(learned_rules_cached(task_world(Args(pass, {"resume", "strict", "quiet", "retry-errors"})), false)).string();
      pass.push_back("--rules");
      pass.push_back(learned);
    }
  } else if (verb == "robustness") {
    if (opt("shards")) throw UsageError("robustness runs one array task per knob and level: no --shards");
    // the knobs and levels as robustness reads them (it takes no flags): a task per cell
    const RobustnessGrid grid = robustness_grid(Args(pass, {}));
    tasks = grid.knobs.size() * grid.levels.size();
  } else {
    if (pass.empty() || pass[0] != "paper") throw UsageError("expected: submit slurm experiment paper ...");
    if (opt("shards")) throw UsageError("the experiment runs one array task per repetition: no --shards");
    tasks = Args(pass, {"quiet"}).get_u64("reps", 10);  // as `experiment` reads it
    if (tasks == 0) throw UsageError("--reps takes a positive number");
  }
  if (tasks == 0) throw UsageError("nothing to run");

  const fs::path cwd = fs::current_path();
  const fs::path work = fs::absolute(opt("work").value_or(out + ".slurm"));
  const std::string strata = opt("strata").value_or(self_path());
  const std::string sbatch = opt("sbatch").value_or("sbatch");
  std::error_code ec;
  fs::create_directories(work / "shards", ec);
  if (!ec) fs::create_directories(work / "logs", ec);
  if (ec) throw std::runtime_error(work.string() + ": cannot create: " + ec.message());

  // The array task's command and the shard outputs the merge takes.
  const bool dirs = verb != "batch";
  auto shard_out = [&](const std::string& id) {
    return (work / "shards").string() + "/shard-" + id + (dirs ? "" : ".jsonl");
  };
  std::string task_cmd = sh_quote(strata) + " " + verb;
  for (const auto& p : pass) task_cmd += " " + sh_quote(p);
  task_cmd += std::string(verb == "experiment" ? " --jobs " : " -j ") + std::to_string(cpus);
  // N itself, not $SLURM_ARRAY_TASK_COUNT: a task submitted again alone (sbatch --array=I) is
  // an array of one, and must still run part I of N.
  task_cmd += " --shard \"$SLURM_ARRAY_TASK_ID/" + std::to_string(tasks) + "\"";
  task_cmd += " --out " + sh_quote((work / "shards").string() + "/shard-") + "\"$SLURM_ARRAY_TASK_ID\"" + (dirs ? "" : ".jsonl");
  if (verb == "batch") task_cmd += " --resume";
  std::string merge_cmd = sh_quote(strata) + " merge --out " + sh_quote(fs::absolute(out).string());
  for (size_t i = 0; i < tasks; ++i) merge_cmd += " " + sh_quote(shard_out(std::to_string(i)));

  auto header = [&](const std::string& name, const std::string& log, bool array) {
    std::string h = "#!/bin/bash\n# written by strata submit slurm " + verb + " (docs/cluster.md)\n";
    h += "#SBATCH --job-name=" + name + "\n";
    if (array) h += "#SBATCH --array=0-" + std::to_string(tasks - 1) + "\n";
    h += "#SBATCH --cpus-per-task=" + std::string(array ? std::to_string(cpus) : "1") + "\n";
    h += "#SBATCH --ntasks=1\n";
    if (auto m = opt("mem")) h += "#SBATCH --mem=" + *m + "\n";
    if (auto t = opt("time")) h += "#SBATCH --time=" + *t + "\n";
    if (auto p = opt("partition")) h += "#SBATCH --partition=" + *p + "\n";
    if (auto a = opt("account")) h += "#SBATCH --account=" + *a + "\n";
    if (auto q = opt("qos")) h += "#SBATCH --qos=" + *q + "\n";
    h += "#SBATCH --requeue\n#SBATCH --open-mode=append\n";
    h += "#SBATCH --chdir=" + cwd.string() + "\n";
    h += "#SBATCH --output=" + (work / "logs").string() + "/" + log + "\n";
    h += "set -euo pipefail\n";
    return h;
  };
  const std::string array_path = (work / "array.sbatch").string(), merge_path = (work / "merge.sbatch").string();
  std::string array_script = header("strata-" + verb, "task-%a.log", true);
  array_script += "# array task I runs part I/" + std::to_string(tasks) +
                  std::string(verb == "batch" ? "; --resume: a requeued task goes on where it stopped" : "") +
                  "\n# one task again, alone: sbatch --array=I " + array_path + "\n";
  array_script += "exec " + task_cmd + "\n";
  std::string merge_script = header("strata-merge", "merge.log", false);
  merge_script += "exec " + merge_cmd + "\n";
  const std::string submit_cmd_array = sh_quote(sbatch) + " --parsable " + sh_quote(array_path);
  auto submit_cmd_merge = [&](const std::string& jid) {
    return sh_quote(sbatch) + " --parsable --dependency=afterok:" + jid + " --kill-on-invalid-dep=yes " + sh_quote(merge_path);
  };
  std::string submit_sh = "#!/bin/bash\n# written by strata submit slurm " + verb +
                          ": the array, then the merge once every array task has succeeded\nset -euo pipefail\n"
                          "jid=$(" + submit_cmd_array + ")\njid=${jid%%;*}\n" + submit_cmd_merge("$jid") + "\n";
  if (verb == "batch") {
    // The command checked here before anything is queued: the same batch on an empty shard (no
    // image falls in part 999999998 of 999999999) loads the rules, the calibration and the folder, as
    // every task will, in a few tens of milliseconds.
    std::string check = sh_quote(strata) + " batch";
    for (const auto& p : pass) check += " " + sh_quote(p);
    check += " --quiet -j 1 --shard 999999998/999999999 --out " + sh_quote((work / "check.jsonl").string());
    try {
      run_shell(check);
    } catch (const std::runtime_error& e) {
      throw std::runtime_error(std::string("the array's command fails here, nothing was submitted: ") + e.what());
    }
    fs::remove(work / "check.jsonl", ec);
    fs::remove(work / "check.jsonl.manifest", ec);
  }
  write_file_atomic(array_path, array_script);
  write_file_atomic(merge_path, merge_script);
  write_file_atomic((work / "submit.sh").string(), submit_sh);
  fs::permissions(work / "submit.sh", fs::perms::owner_exec | fs::perms::group_exec, fs::perm_options::add, ec);

  if (opt("dry-run")) {
    std::printf("wrote %s, %s and %s (%zu array tasks); not submitted (--dry-run): run %s\n", array_path.c_str(),
                merge_path.c_str(), (work / "submit.sh").c_str(), tasks, (work / "submit.sh").c_str());
    return 0;
  }
  std::string jid = run_shell(submit_cmd_array);
  jid = jid.substr(0, jid.find(';'));  // --parsable: "ID" or "ID;CLUSTER"
  if (jid.empty() || jid.find_first_not_of("0123456789") != std::string::npos)
    throw std::runtime_error("sbatch answered '" + jid + "', not a job id");
  std::string mid = run_shell(submit_cmd_merge(jid));
  mid = mid.substr(0, mid.find(';'));
  std::printf("array job %s (%zu tasks, logs in %s/logs), merge job %s (afterok:%s) -> %s\n", jid.c_str(), tasks,
              work.c_str(), mid.c_str(), jid.c_str(), out.c_str());
  std::fprintf(stderr, "strata submit: watch with `squeue -j %s,%s`; after a failed task, %s/merge.sbatch's command "
                       "names what is missing; `sbatch --array=I %s/array.sbatch` runs task I again\n",
               jid.c_str(), mid.c_str(), work.c_str(), work.c_str());
  return 0;
}

}  // namespace strata::cli
