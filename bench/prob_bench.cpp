// ProbLog-layer benchmarks: the block-world tower query over 12 uncertain blocks (whole
// pipeline and re-evaluation with new weights), and reachability on random probabilistic
// graphs of growing size, showing where exact compilation stops within its budget and the
// anytime bounds and Monte Carlo sampling take over.
#include <chrono>
#include <cstdio>
#include <random>
#include <sstream>
#include <string>

#include "strata/prob/problog.hpp"

using namespace strata::prob;
using Clock = std::chrono::steady_clock;

static double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

static std::string block_world(std::mt19937& rng) {
  std::ostringstream o;
  o.precision(6);
  std::uniform_real_distribution<double> u(0.05, 0.9);
  const char* mats[] = {"stone", "brick", "glass", "wood"};
  for (int b = 0; b < 12; ++b) {
    o << 0.6 + 0.4 * u(rng) / 0.9 << "::block(b" << b << ").\n";
    double w[4], s = 0;
    for (double& x : w) s += (x = u(rng));
    for (int m = 0; m < 4; ++m) o << (m ? "; " : "") << 0.98 * w[m] / s << "::material(b" << b << "," << mats[m] << ")";
    o << " :- block(b" << b << ").\n";
  }
  o << "level(stone, z1). level(brick, z2). level(glass, z3). level(wood, z4).\n"
       "succ_z(z1, z2). succ_z(z2, z3). succ_z(z3, z4).\n"
       "target_z(B, Z) :- material(B, M), level(M, Z).\n"
       "tower_from([B], Z) :- target_z(B, Z).\n"
       "tower_from([B|R], Z) :- R = [_|_], target_z(B, Z), succ_z(Z, Z1), tower_from(R, Z1).\n"
       "query(tower_from([b0,b1,b2,b3], z1)).\n";
  return o.str();
}

int main() {
  std::mt19937 rng(7);
  {
    std::string prog = block_world(rng);
    const int reps = 200;
    auto t0 = Clock::now();
    double p = 0;
    for (int i = 0; i < reps; ++i) p = ProbLog::from_string(prog, "blocks.pl").evaluate()[0].p;
    double whole = ms_since(t0) / reps;
    ProbLog pl = ProbLog::from_string(prog, "blocks.pl");
    pl.evaluate();
    auto t1 = Clock::now();
    for (int i = 0; i < reps * 10; ++i) {
      pl.set_probability("block(b0)", 0.5 + 0.4 * double(i % 10) / 10);
      pl.evaluate();
    }
    double reeval = ms_since(t1) / (reps * 10) * 1000;
    std::printf("block world, tower_from([b0,b1,b2,b3],z1) over 12 uncertain blocks: P = %.6f\n", p);
    std::printf("  parse + ground + compile + evaluate: %.3f ms per query; re-evaluation with new weights: %.1f us\n",
                whole, reeval);
  }
  std::printf("reachability path(0,n-1) on random graphs (a backbone i -> i+1 with p = 0.9, and n random edges\n"
              "with p = 0.3, so that the target is reachable and the cycles many):\n");
  for (int n : {10, 20, 30, 40, 60, 80, 100, 150, 200}) {
    std::ostringstream o;
    std::uniform_int_distribution<int> node(0, n - 1);
    for (int k = 0; k + 1 < n; ++k) o << "0.9::e(" << k << "," << k + 1 << ").\n";
    for (int k = 0; k < n; ++k) {
      int a = node(rng), b = node(rng);
      if (a != b) o << "0.3::e(" << a << "," << b << ").\n";
    }
    o << "path(X,Y) :- e(X,Y).\npath(X,Y) :- e(X,Z), path(Z,Y).\nquery(path(0," << n - 1 << ")).\n";
    ProbLogOptions opts;
    opts.limits.timeout = 10;
    opts.bdd_node_limit = 2'000'000;
    auto t0 = Clock::now();
    try {
      auto r = ProbLog::from_string(o.str(), "graph.pl", opts).evaluate();
      std::printf("  n = %3d: exact   %9.2f ms  P = %.6f\n", n, ms_since(t0), r.empty() ? 0.0 : r[0].p);
      continue;
    } catch (const std::exception& e) {
      std::printf("  n = %3d: exact   stopped after %.0f ms: %s\n", n, ms_since(t0), e.what());
    }
    // Where exact compilation stops, the anytime bounds and sampling take over.
    try {
      ProbLog pl = ProbLog::from_string(o.str(), "graph.pl", opts);
      auto t1 = Clock::now();
      pl.ground();
      double tg = ms_since(t1);
      t1 = Clock::now();
      BoundsOptions bo;
      bo.timeout = 3;
      auto b = pl.bounds(bo);
      double tb = ms_since(t1);
      t1 = Clock::now();
      SampleOptions so;
      so.samples = 20000;
      auto s = pl.sample(so);
      double ts = ms_since(t1);
      std::printf("           bounds  %9.2f ms  P in [%.6f, %.6f] (depth %u, stopped by %s; grounding %.1f ms)\n", tb,
                  b.results[0].lower, b.results[0].upper, b.depth, b.stopped_by.c_str(), tg);
      std::printf("           sample  %9.2f ms  P = %.6f, 95%% interval [%.6f, %.6f] (%llu worlds)\n", ts,
                  s.results[0].p, s.results[0].lower, s.results[0].upper, (unsigned long long)s.samples);
    } catch (const std::exception& e) {
      std::printf("           approximate inference failed: %s\n", e.what());
    }
  }
  return 0;
}
