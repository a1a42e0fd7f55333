// strata prove / strata check.
#include <chrono>
#include <iostream>

#include "cli.hpp"
#include "strata/logic/engine.hpp"

namespace strata::cli {

using namespace strata::logic;

logic::Limits limit_options(const Args& a, double default_timeout) {
  logic::Limits l;
  l.max_depth = a.get_u64("max-depth", l.max_depth);
  l.max_steps = a.get_u64("max-steps", l.max_steps);
  // One deadline for the whole command (the directives run while loading, then the query).
  l.timeout = a.get_seconds("timeout", default_timeout);
  if (l.timeout > 0 && l.timeout < logic::kNoTimeLimit)
    l.deadline = std::chrono::steady_clock::now() + std::chrono::microseconds(int64_t(l.timeout * 1e6));
  uint64_t mb = a.get_u64("max-memory", l.max_memory_mb);
  if (mb < 1) throw UsageError("--max-memory must be at least 1 (MB)");
  if (mb > (uint64_t(1) << 40)) throw UsageError("--max-memory is above 2^40 MB");
  l.max_memory_mb = mb;
  // The memory the command may take beyond what it holds now, builtins' copies included.
  l.max_resident_bytes = logic::resident_ceiling(logic::mb_bytes(l.max_memory_mb));
  return l;
}

static EngineOptions engine_options(const Args& a) {
  EngineOptions o;
  o.limits = limit_options(a, kInference.timeout);
  return o;
}

int cmd_prove(const std::vector<std::string>& argv) {
  Args a(argv, {});
  a.check_known({"max-depth", "max-steps", "timeout", "max-memory", "max-answers"});
  if (a.positional().size() != 2) throw UsageError("expected FILE.pl and GOAL");
  if (a.positional()[1].find_first_not_of(" \t\r\n") == std::string::npos) throw UsageError("the goal is empty");
  uint64_t max_answers = a.get_u64("max-answers", UINT64_MAX);
  Engine e(engine_options(a));
  e.set_output(&std::cout);
  try {
    e.consult_file(a.positional()[0]);
  } catch (const HaltRequest& h) {
    return h.code();
  } catch (const ParseError& err) {
    std::cerr << err.what();
    return 2;
  } catch (const IoError& err) {
    std::cerr << "strata prove: error: " << err.what() << "\n";
    return 2;
  }
  for (const std::string& w : e.warnings()) std::cerr << w;
  uint64_t n = 0;
  try {
    auto q = e.query(a.positional()[1]);
    while (n < max_answers && q.next()) {
      std::cout << q.goal_text() << "\n";
      ++n;
    }
  } catch (const ParseError& err) {
    std::cerr << err.what();
    return 2;
  } catch (const LimitExceeded& err) {
    std::cout.flush();
    std::cerr << "strata prove: error: " << err.what() << " after " << n << " answer(s)\n";
    return 2;
  } catch (const PrologError& err) {
    std::cout.flush();
    std::cerr << "strata prove: error: " << err.what() << "\n";
    return 2;
  } catch (const HaltRequest& h) {
    return h.code();
  }
  return n > 0 ? 0 : 1;
}

int cmd_check(const std::vector<std::string>& argv) {
  Args a(argv, {});
  a.check_known({"max-depth", "max-steps", "timeout", "max-memory"});
  if (a.positional().empty()) throw UsageError("expected at least one FILE.pl");
  int rc = 0;
  for (const std::string& f : a.positional()) {
    // Directives run while the file loads: with limits (kCheck), each file its own.
    EngineOptions eo;
    eo.limits = limit_options(a, kCheck.timeout);
    Engine e(eo);
    try {
      e.consult_file(f);
      for (const std::string& w : e.warnings()) std::cerr << w;
    } catch (const ParseError& err) {
      std::cerr << err.what();
      rc = 2;
    } catch (const IoError& err) {
      std::cerr << "strata check: error: " << err.what() << "\n";
      rc = 2;
    } catch (const HaltRequest& h) {
      // halt/0,1 in a directive ends the load, as in SWI-Prolog: not an error of the file.
      for (const std::string& w : e.warnings()) std::cerr << w;
      std::cerr << f << ": note: halt(" << h.code() << ") called while loading; the rest of the file is not checked\n";
    }
  }
  return rc;
}

}  // namespace strata::cli
