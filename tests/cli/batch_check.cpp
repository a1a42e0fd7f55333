// Runs `strata batch` on a small rendered folder with bad files mixed in, and checks what the
// issue promises: one line per image in sorted path order whatever -j is (runs differ only in
// `timings`), an error line per bad file with the run going on (exit 0; --strict: exit 1), a
// run killed with SIGKILL and then resumed gives the same result set as an uninterrupted one,
// and --shard I/N splits the folder into disjoint parts that cover it.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "check.hpp"

namespace fs = std::filesystem;
using json = nlohmann::json;

const char* const kCheckName = "batch_check";

static std::vector<std::string> lines_of(const fs::path& p) {
  std::vector<std::string> out;
  std::istringstream in(slurp(p));
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

// The lines of a results file without their timings, by image.
static std::map<std::string, std::string> results(const fs::path& p) {
  std::map<std::string, std::string> out;
  for (const auto& l : lines_of(p)) {
    json j = json::parse(l, nullptr, false);
    if (j.is_discarded()) {
      out["<not JSON: " + l + ">"] = "";
      continue;
    }
    j.erase("timings");
    out[j.at("image").get<std::string>()] = j.dump();
  }
  return out;
}

static int run(const std::string& cmd) {
  int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : 128;
}

int main(int argc, char** argv) {
  if (argc != 3) return fail("usage: batch_check STRATA OUTDIR");
  const std::string strata = argv[1];
  const fs::path out = argv[2];
  fs::remove_all(out);
  fs::create_directories(out / "images" / "sub");
  const fs::path images = out / "images";
  if (run(strata + " render --scene workspace --seed 3 --count 10 --noise pixel=1,jitter=0.5 --out " +
          (images / "sub").string() + " > /dev/null 2>&1") != 0)
    return fail("render failed");
  for (const auto& e : fs::directory_iterator(images / "sub"))
    if (e.path().extension() == ".json") fs::remove(e.path());
  // Bad files: an empty image, a truncated one, a text file named .png; a .txt file is not an image.
  std::ofstream(images / "empty.png").close();
  {
    std::string png = slurp(images / "sub" / "workspace_3.png");
    std::ofstream(images / "truncated.png", std::ios::binary) << png.substr(0, png.size() / 3);
  }
  std::ofstream(images / "notes.png") << "not an image\n";
  std::ofstream(images / "readme.txt") << "ignored\n";
  const size_t good = 10, bad = 3;

  auto batch = [&](const std::string& args, const fs::path& res) {
    return run(strata + " batch " + images.string() + " --out " + res.string() + " --quiet " + args + " 2> " +
               res.string() + ".log");
  };
  if (int rc = batch("-j 2", out / "j2.jsonl"); rc != 0) return fail("batch -j 2 exited " + std::to_string(rc));
  if (int rc = batch("-j 1", out / "j1.jsonl"); rc != 0) return fail("batch -j 1 exited " + std::to_string(rc));
  auto l2 = lines_of(out / "j2.jsonl");
  if (l2.size() != good + bad) return fail("expected " + std::to_string(good + bad) + " lines, got " + std::to_string(l2.size()));
  std::vector<std::string> order;
  size_t errors = 0, plans = 0;
  for (const auto& l : l2) {
    json j = json::parse(l);
    order.push_back(j.at("image"));
    if (j.contains("error")) {
      ++errors;
      continue;
    }
    for (const char* k : {"detections", "atoms", "plan", "alternatives", "timings"})
      if (!j.contains(k)) return fail(std::string("a result line lacks ") + k + ": " + l);
    if (!j["plan"].is_null()) {
      ++plans;
      for (const char* k : {"probability", "actions", "towers"})
        if (!j["plan"].contains(k)) return fail(std::string("a plan lacks ") + k);
    }
  }
  if (errors != bad) return fail("expected " + std::to_string(bad) + " error lines, got " + std::to_string(errors));
  if (plans == 0) return fail("no image got a plan");
  if (!std::is_sorted(order.begin(), order.end())) return fail("lines are not in sorted path order");
  if (results(out / "j1.jsonl") != results(out / "j2.jsonl")) return fail("-j 1 and -j 2 differ beyond timings");
  if (slurp(out / "j2.jsonl.log").find("3 failed") == std::string::npos)
    return fail("the summary does not count the 3 failures: " + slurp(out / "j2.jsonl.log"));
  if (batch("-j 2 --strict", out / "strict.jsonl") != 1) return fail("--strict with bad files did not exit 1");

  // Kill -9 after a few lines, then resume.
  const fs::path killed = out / "killed.jsonl";
  pid_t pid = fork();
  if (pid == 0) {
    std::string log = killed.string() + ".log";
    std::freopen(log.c_str(), "w", stderr);
    execl(strata.c_str(), strata.c_str(), "batch", images.string().c_str(), "--out", killed.string().c_str(), "-j", "1",
          "--quiet", static_cast<char*>(nullptr));
    _exit(127);
  }
  auto t0 = std::chrono::steady_clock::now();
  while (lines_of(killed).size() < 3 && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(120)) {
    int st = 0;
    if (waitpid(pid, &st, WNOHANG) == pid) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  const size_t before = lines_of(killed).size();
  if (int rc = batch("-j 2 --resume", killed); rc != 0) return fail("--resume exited " + std::to_string(rc));
  if (results(killed) != results(out / "j1.jsonl")) return fail("killed then resumed differs from an uninterrupted run");
  if (lines_of(killed).size() != good + bad) return fail("resumed output has a duplicate or missing line");

  // Shards: disjoint, covering.
  std::map<std::string, std::string> all;
  for (int i = 0; i < 3; ++i) {
    const fs::path s = out / ("shard" + std::to_string(i) + ".jsonl");
    if (int rc = batch("--shard " + std::to_string(i) + "/3", s); rc != 0) return fail("--shard exited " + std::to_string(rc));
    for (auto& [k, v] : results(s))
      if (!all.emplace(k, v).second) return fail("an image is in two shards: " + k);
  }
  if (all != results(out / "j1.jsonl")) return fail("the shards together differ from the whole run");
  std::printf("batch_check: ok (%zu images, %zu bad files, killed after %zu lines and resumed)\n", good, bad, before);
  return 0;
}
