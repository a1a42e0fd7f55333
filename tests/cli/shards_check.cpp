// Runs split over machines (issue #18): `strata robustness --shard I/N` and
// `strata experiment paper --shard I/N`, merged with `strata merge`, give every file of the
// one-machine run byte for byte, and the same report on stdout; and the merge refuses an
// incomplete or inconsistent set of shards (missing, given twice, different splits, different
// options, truncated records), naming the problem.
//   shards_check STRATA OUTDIR robustness CALIBRATION.json | shards_check STRATA OUTDIR experiment
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "check.hpp"

const char* const kCheckName = "shards_check";

namespace {

namespace fs = std::filesystem;

std::string g_strata, g_out, g_calibration;

// Runs `strata ARGS`, stdout to OUT/NAME.stdout and stderr to OUT/NAME.stderr; its exit status.
int run(const std::string& name, const std::string& args) {
  const std::string cmd =
      g_strata + " " + args + " > " + g_out + "/" + name + ".stdout 2> " + g_out + "/" + name + ".stderr";
  int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : 128;
}

std::string out_of(const std::string& name) { return slurp(g_out + "/" + name + ".stdout"); }
std::string err_of(const std::string& name) { return slurp(g_out + "/" + name + ".stderr"); }

// Every file under `dir`, relative, sorted.
std::vector<std::string> files_under(const std::string& dir) {
  std::vector<std::string> v;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) v.push_back(fs::relative(e.path(), dir).string());
  std::sort(v.begin(), v.end());
  return v;
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (size_t i = 0; (i = s.find(from, i)) != std::string::npos; i += to.size()) s.replace(i, from.size(), to);
  return s;
}

// The trees `a` and `b` hold the same files with the same bytes; "" or what differs.
std::string same_tree(const std::string& a, const std::string& b) {
  const auto fa = files_under(a), fb = files_under(b);
  if (fa != fb) {
    std::string la, lb;
    for (const auto& f : fa) la += " " + f;
    for (const auto& f : fb) lb += " " + f;
    return "different files: " + a + ":" + la + "; " + b + ":" + lb;
  }
  if (fa.empty()) return "no files in " + a;
  for (const auto& f : fa)
    if (slurp(a + "/" + f) != slurp(b + "/" + f)) return f + " differs between " + a + " and " + b;
  return "";
}

// `strata merge --out OUT/NAME INPUTS` must fail, saying `why`.
std::string refused(const std::string& name, const std::string& inputs, const std::string& why) {
  if (run(name, "merge --out " + g_out + "/" + name + " " + inputs) == 0) return name + ": the merge did not refuse";
  if (err_of(name).find(why) == std::string::npos)
    return name + ": expected an error saying '" + why + "', got: " + err_of(name);
  return "";
}

int robustness() {
  const std::string common = "robustness --knobs pixel,tagsize --levels 0,2 --scenes 2 --seed 3 -j 1";
  if (run("full", common + " --out " + g_out + "/full") != 0) return fail("the whole run failed: " + err_of("full"));
  for (int i = 0; i < 3; ++i) {
    const std::string n = "s" + std::to_string(i);
    if (run(n, common + " --shard " + std::to_string(i) + "/3 --out " + g_out + "/" + n) != 0)
      return fail("shard " + std::to_string(i) + " failed: " + err_of(n));
  }
  // in any order
  if (run("merged", "merge --out " + g_out + "/merged " + g_out + "/s2 " + g_out + "/s0 " + g_out + "/s1") != 0)
    return fail("the merge failed: " + err_of("merged"));
  if (auto d = same_tree(g_out + "/full", g_out + "/merged"); !d.empty()) return fail(d);
  if (replace_all(out_of("merged"), g_out + "/merged", g_out + "/full") != out_of("full"))
    return fail("the merge's report differs from the whole run's:\n" + out_of("merged") + "---\n" + out_of("full"));

  // one knob: the sweep files in the folder itself
  const std::string one = "robustness --noise tagsize --levels 0,2 --scenes 2 --seed 3 -j 1";
  if (run("one", one + " --out " + g_out + "/one") != 0) return fail("the one-knob run failed: " + err_of("one"));
  for (int i = 0; i < 2; ++i)
    if (run("o" + std::to_string(i), one + " --shard " + std::to_string(i) + "/2 --out " + g_out + "/o" + std::to_string(i)) != 0)
      return fail("a one-knob shard failed: " + err_of("o" + std::to_string(i)));
  if (run("onemerged", "merge --out " + g_out + "/onemerged " + g_out + "/o0 " + g_out + "/o1") != 0)
    return fail("the one-knob merge failed: " + err_of("onemerged"));
  if (auto d = same_tree(g_out + "/one", g_out + "/onemerged"); !d.empty()) return fail(d);

  // refusals
  const std::string s0 = g_out + "/s0", s1 = g_out + "/s1", s2 = g_out + "/s2";
  if (run("seed", common + " --seed 4 --shard 1/3 --out " + g_out + "/s1seed") != 0) return fail("a shard failed: " + err_of("seed"));
  if (run("split", common + " --shard 0/2 --out " + g_out + "/s0of2") != 0) return fail("a shard failed: " + err_of("split"));
  {  // the shipped calibration with a byte more: the same numbers, another file
    std::ofstream(g_out + "/cal.json", std::ios::binary) << slurp(g_calibration) << " ";
  }
  if (run("cal", common + " --calibration " + g_out + "/cal.json --shard 1/3 --out " + g_out + "/s1cal") != 0)
    return fail("a shard failed: " + err_of("cal"));
  fs::remove_all(g_out + "/s1cut");
  fs::copy(s1, g_out + "/s1cut");
  {  // drop the last scene record
    std::string rec = slurp(s1 + "/records.jsonl");
    rec.pop_back();
    rec = rec.substr(0, rec.rfind('\n') + 1);
    std::ofstream(g_out + "/s1cut/records.jsonl", std::ios::binary) << rec;
  }
  for (const std::string& e :
       {refused("missing", s0 + " " + s1, "shard 2 of 3 is missing"),
        refused("twice", s0 + " " + s1 + " " + s1 + " " + s2, "shard 1 of 3 is given twice"),
        refused("mixed", s0 + " " + g_out + "/s1seed " + s2, "shard 1's options differ from shard 0's"),
        refused("calibration", s0 + " " + g_out + "/s1cal " + s2, "shard 1's calibration differs from shard 0's"),
        refused("splits", s0 + " " + s1 + " " + s2 + " " + g_out + "/s0of2", "different splits"),
        refused("cut", s0 + " " + g_out + "/s1cut " + s2, "is incomplete: cell 1 (knob pixel, level 2) has 1 of its 2 scenes")})
    if (!e.empty()) return fail(e);
  if (run("badshard", common + " --shard 3/3 --out " + g_out + "/bad") != 2) return fail("--shard 3/3 was taken");
  return 0;
}

int experiment() {
  // The anchor_neighbour stage list: this checks the sharding, not tower_site/1's search (seconds a learning).
  const std::string common = "experiment paper --reps 2 --fractions 1 --seed 1 --jobs 1 --quiet --stages stages_neighbour.txt";
  if (run("efull", common + " --out " + g_out + "/efull") != 0) return fail("the whole run failed: " + err_of("efull"));
  for (int i = 0; i < 2; ++i) {
    const std::string n = "e" + std::to_string(i);
    if (run(n, common + " --shard " + std::to_string(i) + "/2 --out " + g_out + "/" + n) != 0)
      return fail("shard " + std::to_string(i) + " failed: " + err_of(n));
  }
  if (run("emerged", "merge --out " + g_out + "/emerged " + g_out + "/e1 " + g_out + "/e0") != 0)
    return fail("the merge failed: " + err_of("emerged"));
  if (auto d = same_tree(g_out + "/efull", g_out + "/emerged"); !d.empty()) return fail(d);
  if (out_of("emerged") != out_of("efull"))
    return fail("the merge's table differs from the whole run's:\n" + out_of("emerged") + "---\n" + out_of("efull"));
  // refusals: a missing shard, one given twice, a shard of other options
  const std::string e0 = g_out + "/e0", e1 = g_out + "/e1";
  fs::remove_all(g_out + "/e1seed");
  fs::copy(e1, g_out + "/e1seed");
  {  // the same records under another seed's manifest: the options' digest must catch it
    std::string m = slurp(e1 + "/shard.json");
    m = replace_all(m, "\"seed\": 1", "\"seed\": 2");
    std::ofstream(g_out + "/e1seed/shard.json", std::ios::binary) << m;
  }
  for (const std::string& e : {refused("emissing", e0, "shard 1 of 2 is missing"),
                               refused("etwice", e0 + " " + e0 + " " + e1, "shard 0 of 2 is given twice"),
                               refused("eedited", e0 + " " + g_out + "/e1seed", "do not match their digest")})
    if (!e.empty()) return fail(e);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) return fail("usage: shards_check STRATA OUTDIR robustness CALIBRATION.json | STRATA OUTDIR experiment");
  g_strata = argv[1];
  g_out = argv[2];
  if (argc > 4) g_calibration = argv[4];
  fs::remove_all(g_out);
  fs::create_directories(g_out);
  const std::string what = argv[3];
  if (what == "robustness") {
    if (g_calibration.empty()) return fail("robustness needs the shipped calibration file");
    return robustness();
  }
  if (what == "experiment") return experiment();
  return fail("unknown part " + what);
}
