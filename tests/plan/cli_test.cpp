// strata plan on the command line: text and JSON output, exit codes, the minimum-probability floor.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {

struct CliRun {
  int code = -1;
  std::string out;
};

CliRun run(const std::string& args) {
  std::string cmd = std::string(STRATA_CLI) + " plan " + args + " 2>/dev/null";
  CliRun r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  int st = pclose(p);
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

std::string atoms_file() {
  auto path = std::filesystem::temp_directory_path() / ("strata_plan_cli_" + std::to_string(::getpid()) + ".pl");
  std::ofstream o(path);
  const char* blocks[][2] = {{"b1", "stone"}, {"b2", "stone"}, {"b3", "brick"}, {"b4", "brick"},
                             {"b5", "glass"}, {"b6", "stone"}, {"b7", "brick"}};
  for (auto& b : blocks) {
    o << "0.95::block(" << b[0] << ").\n";
    o << "0.9::material(" << b[0] << "," << b[1] << "); 0.05::material(" << b[0] << ",wood) :- block(" << b[0] << ").\n";
  }
  o << "0.9::blocked(s12).\n";
  return path.string();
}

const std::string kRules = std::string(STRATA_SOURCE_DIR) + "/datasets/block_assembly/h_gt.pl";

}  // namespace

TEST(PlanCli, PlanTextJsonAndFloor) {
  std::string atoms = atoms_file();
  CliRun r = run("--rules " + kRules + " --atoms " + atoms + " --heights 2,3 --k 1");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("plan: P = "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("tower 1 at s22:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(",s22,z1)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("alternative 1: P = "), std::string::npos) << r.out;

  CliRun j = run("--rules " + kRules + " --atoms " + atoms + " --heights 2,3 --json");
  EXPECT_EQ(j.code, 0);
  EXPECT_EQ(j.out.rfind("{\"plan\":{\"probability\":", 0), 0u) << j.out.substr(0, 200);

  CliRun f = run("--rules " + kRules + " --atoms " + atoms + " --heights 2,3 --min-prob 0.999");
  EXPECT_EQ(f.code, 1);
  EXPECT_NE(f.out.find("no plan: no plan reaches the minimum probability 0.999"), std::string::npos) << f.out;

  CliRun bad = run("--rules " + kRules + " --atoms " + atoms + " --heights 2,x");
  EXPECT_EQ(bad.code, 2);
  std::filesystem::remove(atoms);
}
