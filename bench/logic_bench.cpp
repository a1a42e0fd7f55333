// Engine benchmarks: naive reverse (LIPS) and what the ILP learner does most, testing one
// clause against 1,000 examples over a fact base of 10,000 facts. Prints figures; with
// --emit DIR also writes the Prolog programs it ran, so tools/bench can time SWI-Prolog on them.
#include <ctime>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "strata/logic/engine.hpp"

using namespace strata::logic;
// CPU time of this thread: the figure SWI-Prolog's statistics(cputime, T) gives, and one that
// other load on the machine does not inflate.
struct Clock {
  using time_point = double;
  static double now() {
    timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + double(ts.tv_nsec) * 1e-9;
  }
};

static double seconds_since(double t0) { return Clock::now() - t0; }

static std::string read_file(const std::string& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A deterministic fact base of 10,000 facts and 1,000 examples of a target relation.
static std::string ilp_program() {
  std::ostringstream o;
  uint64_t s = 12345;
  auto rnd = [&](uint64_t n) {
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    return (s >> 33) % n;
  };
  const int blocks = 2000;
  static const char* const materials[] = {"stone", "brick", "glass", "wood"};
  static const char* const colours[] = {"red", "green", "blue", "yellow", "white"};
  std::vector<uint64_t> left(blocks);
  o << ":- discontiguous on/2, material/2, colour/2, size/2, left_of/2.\n";
  for (int i = 0; i < blocks; ++i) {
    left[size_t(i)] = rnd(blocks);
    o << "on(b" << i << ",b" << rnd(blocks) << ").\n";
    o << "material(b" << i << "," << materials[rnd(4)] << ").\n";
    o << "colour(b" << i << "," << colours[rnd(5)] << ").\n";
    o << "size(b" << i << "," << rnd(10) << ").\n";
    o << "left_of(b" << i << ",b" << left[size_t(i)] << ").\n";
  }
  // half the examples are left_of pairs (some covered), half random pairs
  for (int i = 0; i < 1000; ++i) {
    uint64_t a = rnd(blocks);
    o << "ex(b" << a << ",b" << (i % 2 ? rnd(blocks) : left[a]) << ").\n";
  }
  o << "stone(stone).\nred(red).\n";
  // The hypothesis under test, and a driver that counts the examples it covers.
  o << "h(A,B) :- on(A,C), material(C,M), stone(M), left_of(C,B).\n";
  o << "h(A,B) :- left_of(A,B), colour(A,K), red(K).\n";
  o << "covered(N) :- findall(x, (ex(A,B), once(h(A,B))), L), length(L, N).\n";
  o << "cover_loop(K) :- between(1, K, _), covered(_), fail.\ncover_loop(_).\n";
  return o.str();
}

int main(int argc, char** argv) {
  std::string emit, src = STRATA_BENCH_DIR;
  long reps = 200000;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--emit") && i + 1 < argc) emit = argv[++i];
    if (!std::strcmp(argv[i], "--reps") && i + 1 < argc) reps = std::atol(argv[++i]);
  }
  // naive reverse
  {
    Engine e;
    e.consult_string(read_file(src + "/logic/nrev.pl"), "nrev.pl");
    e.prove("nrev_loop(1000)");  // warm up
    auto t0 = Clock::now();
    e.prove("nrev_loop(" + std::to_string(reps) + ")");
    double t = seconds_since(t0);
    auto t1 = Clock::now();
    e.prove("empty_loop(" + std::to_string(reps) + ")");
    double te = seconds_since(t1);
    double lips = 496.0 * double(reps) / std::max(1e-9, t - te);
    std::printf("nrev30: %ld runs in %.3f s CPU (loop overhead %.3f s): %.2f M LIPS\n", reps, t, te, lips / 1e6);
  }
  // clause testing
  {
    std::string prog = ilp_program();
    Engine e;
    auto t0 = Clock::now();
    e.consult_string(prog, "ilp.pl");
    double tload = seconds_since(t0);
    auto ans = e.answers("covered(N)");
    const int K = 50;
    auto t1 = Clock::now();
    e.prove("cover_loop(" + std::to_string(K) + ")");
    double t = seconds_since(t1) / K;
    std::printf("clause test: 1,000 examples over 10,000 facts: %.3f ms per pass (%s), load %.1f ms\n", t * 1e3,
                ans.empty() ? "?" : ans[0].c_str(), tload * 1e3);
    if (!emit.empty()) {
      std::ofstream(emit + "/ilp.pl") << prog;
    }
  }
  return 0;
}
