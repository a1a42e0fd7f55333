// strata prob: ProbLog inference.
#ifdef STRATA_HAVE_prob
#include <cstdio>
#include <iostream>

#include "cli.hpp"
#include "strata/prob/problog.hpp"

namespace strata::cli {

int cmd_prob(const std::vector<std::string>& argv) {
  Args a(argv, {"log"});
  a.check_known({"emit", "evidence", "timeout", "max-steps", "max-depth", "approx", "samples", "seed", "depth", "log"});
  if (a.positional().size() != 1) throw UsageError("expected one FILE.pl");
  prob::ProbLogOptions o;
  o.limits.max_seconds = a.get_double("timeout", 300);
  o.limits.max_steps = a.get_u64("max-steps", o.limits.max_steps);
  o.limits.max_depth = a.get_u64("max-depth", o.limits.max_depth);
  try {
    prob::ProbLog pl = prob::ProbLog::from_file(a.positional()[0], o);
    if (auto ev = a.get("evidence")) {
      // --evidence 'atom' or 'atom=false'; several separated by ';'
      std::string s = *ev;
      size_t start = 0;
      while (start <= s.size()) {
        size_t end = s.find(';', start);
        std::string item = s.substr(start, end == std::string::npos ? std::string::npos : end - start);
        if (!item.empty()) {
          bool value = true;
          auto eq = item.rfind('=');
          if (eq != std::string::npos && (item.substr(eq + 1) == "true" || item.substr(eq + 1) == "false")) {
            value = item.substr(eq + 1) == "true";
            item = item.substr(0, eq);
          }
          pl.add_evidence(item, value);
        }
        if (end == std::string::npos) break;
        start = end + 1;
      }
    }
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
    double budget = a.get_double("timeout", 300);
    if (approx == "sample") {
      prob::SampleOptions so;
      so.samples = a.get_u64("samples", so.samples);
      so.seed = a.get_u64("seed", so.seed);
      so.max_seconds = budget;
      rep = pl.sample(so);
      print(rep);
      std::fprintf(stderr, "%% sample: %llu worlds drawn, %llu consistent with the evidence (stopped by %s); "
                   "[lower, upper] is the 95%% Wilson interval\n",
                   (unsigned long long)rep.samples, (unsigned long long)rep.accepted, rep.stopped_by.c_str());
    } else if (approx == "bounds") {
      prob::BoundsOptions bo;
      bo.max_depth = uint32_t(a.get_u64("depth", bo.max_depth));
      bo.max_seconds = a.get_double("timeout", 10);
      rep = pl.bounds(bo);
      print(rep);
      std::fprintf(stderr, "%% bounds: unfolded to depth %u, stopped by %s%s; lower <= P <= upper, "
                   "the number shown is their midpoint\n", rep.depth, rep.stopped_by.c_str(),
                   rep.exact ? " (exact)" : "");
    } else {
      throw UsageError("--approx takes: exact, sample, bounds");
    }

  } catch (const prob::ProbLogError& e) {
    std::string m = e.what();
    std::cerr << m << (m.empty() || m.back() != '\n' ? "\n" : "");
    return 2;
  } catch (const logic::LimitExceeded& e) {
    std::cerr << "strata prob: error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}

int cmd_explain(const std::vector<std::string>& argv) {
  Args a(argv, {});
  a.check_known({"timeout", "k"});
  if (a.positional().size() != 2) throw UsageError("expected FILE.pl and QUERY");
  prob::ProbLogOptions o;
  o.limits.max_seconds = a.get_double("timeout", 300);
  try {
    prob::ProbLog pl = prob::ProbLog::from_file(a.positional()[0], o);
    auto ex = pl.explain(a.positional()[1], size_t(a.get_u64("k", 3)));
    if (ex.empty()) {
      std::printf("%% %s has no explanation (its probability is 0)\n", a.positional()[1].c_str());
      return 1;
    }
    for (const auto& e : ex) {
      std::printf("%.10g  %s :- ", e.p, e.query.c_str());
      for (size_t i = 0; i < e.literals.size(); ++i) std::printf("%s%s", i ? ", " : "", e.literals[i].c_str());
      std::printf("%s.\n", e.literals.empty() ? "true" : "");
    }
  } catch (const prob::ProbLogError& e) {
    std::string m = e.what();
    std::cerr << m << (m.empty() || m.back() != '\n' ? "\n" : "");
    return 2;
  }
  return 0;
}

int cmd_mpe(const std::vector<std::string>& argv) {
  Args a(argv, {});
  a.check_known({"timeout"});
  if (a.positional().size() != 1) throw UsageError("expected one FILE.pl");
  prob::ProbLogOptions o;
  o.limits.max_seconds = a.get_double("timeout", 300);
  try {
    prob::ProbLog pl = prob::ProbLog::from_file(a.positional()[0], o);
    prob::MpeResult r = pl.mpe();
    for (const auto& [atom, on] : r.facts) std::printf("%s%s\n", on ? "" : "\\+", atom.c_str());
    std::printf("%% probability: %.10g\n", r.p);
  } catch (const prob::ProbLogError& e) {
    std::string m = e.what();
    std::cerr << m << (m.empty() || m.back() != '\n' ? "\n" : "");
    return 2;
  }
  return 0;
}

}  // namespace strata::cli

#endif  // STRATA_HAVE_prob
