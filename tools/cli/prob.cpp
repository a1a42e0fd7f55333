// strata prob: ProbLog inference.
#include <algorithm>
#include <cstdio>
#include <iostream>

#include "cli.hpp"
#include "strata/prob/problog.hpp"

namespace strata::cli {

namespace {
// The limits of prob, mpe and explain: --timeout, --max-steps, --max-depth and --max-memory
// (MB: the grounding's term heap and resident growth, and the BDDs' nodes at ~64 bytes each).
// A ProbLog error or a hit limit: its message as it is when it names its file ("x.pl: error: ..."),
// else after "strata VERB: error: "; exit code 2.
int report(const strata::Error& e, const char* verb) {
  std::string m = e.what();
  if (m.find(": error: ") == std::string::npos) m = std::string("strata ") + verb + ": error: " + m;
  std::cerr << m << (m.empty() || m.back() != '\n' ? "\n" : "");
  return 2;
}

prob::ProbLogOptions problog_options(const Args& a) {
  prob::ProbLogOptions o;
  o.limits = limit_options(a, kInference.timeout);
  if (a.has("max-memory")) o.bdd_node_limit = std::min(o.bdd_node_limit, logic::mb_bytes(o.limits.max_memory_mb) / 64);
  return o;
}
}  // namespace

int cmd_prob(const std::vector<std::string>& argv) {
  Args a(argv, {"log"});
  a.check_known({"emit", "evidence", "timeout", "max-steps", "max-depth", "max-memory", "approx", "samples", "seed",
                 "depth", "log"});
  if (a.positional().size() != 1) throw UsageError("expected one FILE.pl");
  prob::ProbLogOptions o = problog_options(a);
  try {
    prob::ProbLog pl = prob::ProbLog::from_file(a.positional()[0], o);
    // --evidence 'atom', 'atom=false', several separated by ';': read as one term on its own
    if (auto ev = a.get("evidence")) pl.add_evidence_text(*ev, "--evidence");
    if (auto emit = a.get("emit")) {
      if (*emit == "ground") std::cout << pl.ground().to_string();
      else if (*emit == "circuit" || *emit == "circuit.dot") std::cout << pl.circuit_dot();
      else throw UsageError("--emit takes: ground, circuit.dot");
      return 0;
    }
    std::string approx = a.get("approx").value_or("exact");
    if (approx == "exact") {
      bool log = a.has("log");
      for (const auto& r : pl.evaluate()) std::printf("%s: %.10g\n", r.atom.c_str(), log ? r.log_p : r.p);
      return 0;
    }
    prob::ApproxReport rep;
    auto print = [](const prob::ApproxReport& r) {
      for (const auto& x : r.results)
        std::printf("%s: %.10g [%.10g, %.10g]\n", x.atom.c_str(), x.p, x.lower, x.upper);
      std::fflush(stdout);
    };
    double budget = a.get_seconds("timeout", kInference.timeout);
    if (approx == "sample") {
      prob::SampleOptions so;
      so.samples = a.get_u64("samples", so.samples);
      so.seed = a.get_u64("seed", so.seed);
      so.timeout = budget;
      rep = pl.sample(so);
      print(rep);
      std::fprintf(stderr, "%% sample: %llu worlds drawn, %llu consistent with the evidence (stopped by %s); "
                   "[lower, upper] is the 95%% Wilson interval\n",
                   (unsigned long long)rep.samples, (unsigned long long)rep.accepted, rep.stopped_by.c_str());
    } else if (approx == "bounds") {
      prob::BoundsOptions bo;
      bo.max_depth = uint32_t(a.get_u64("depth", bo.max_depth));
      bo.timeout = a.get_seconds("timeout", kBounds.timeout);
      rep = pl.bounds(bo);
      print(rep);
      std::fprintf(stderr, "%% bounds: unfolded to depth %u, stopped by %s%s; lower <= P <= upper, "
                   "the number shown is their midpoint\n", rep.depth, rep.stopped_by.c_str(),
                   rep.exact ? " (exact)" : "");
    } else {
      throw UsageError("--approx takes: exact, sample, bounds");
    }

  } catch (const strata::Error& e) {  // ProbLogError, LimitExceeded: the message says where
    return report(e, "prob");
  }
  return 0;
}

int cmd_explain(const std::vector<std::string>& argv) {
  Args a(argv, {});
  a.check_known({"timeout", "k", "max-steps", "max-depth", "max-memory"});
  if (a.positional().size() != 2) throw UsageError("expected FILE.pl and QUERY");
  prob::ProbLogOptions o = problog_options(a);
  try {
    prob::ProbLog pl = prob::ProbLog::from_file(a.positional()[0], o);
    const uint64_t k = a.get_u64("k", 3);
    if (k == 0) throw UsageError("--k must be at least 1");
    auto ex = pl.explain(a.positional()[1], size_t(k));
    if (ex.empty()) {
      std::printf("%% %s has no explanation (its probability is 0)\n", a.positional()[1].c_str());
      return 1;
    }
    for (const auto& e : ex) {
      std::printf("%.10g  %s :- ", e.p, e.query.c_str());
      for (size_t i = 0; i < e.literals.size(); ++i) std::printf("%s%s", i ? ", " : "", e.literals[i].c_str());
      std::printf("%s.\n", e.literals.empty() ? "true" : "");
    }
  } catch (const strata::Error& e) {
    return report(e, "explain");
  }
  return 0;
}

int cmd_mpe(const std::vector<std::string>& argv) {
  Args a(argv, {});
  a.check_known({"timeout", "max-steps", "max-depth", "max-memory"});
  if (a.positional().size() != 1) throw UsageError("expected one FILE.pl");
  prob::ProbLogOptions o = problog_options(a);
  try {
    prob::ProbLog pl = prob::ProbLog::from_file(a.positional()[0], o);
    prob::MpeResult r = pl.mpe();
    for (const auto& [atom, on] : r.facts) std::printf("%s%s\n", on ? "" : "\\+", atom.c_str());
    std::printf("%% probability: %.10g\n", r.p);
  } catch (const strata::Error& e) {
    return report(e, "mpe");
  }
  return 0;
}

}  // namespace strata::cli
