// problog_fuzz.cpp — libFuzzer target: arbitrary bytes as a ProbLog program, read, grounded,
// compiled and evaluated under small limits. Every outcome but the library's typed errors
// (ProbLogError, logic::LimitExceeded, logic::PrologError, logic::ParseError, prob::CompileError)
// is a bug: a crash, a sanitizer report, another exception escaping.
#include <cstddef>
#include <cstdint>
#include <string>

#include "strata/prob/problog.hpp"

using namespace strata;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  prob::ProbLogOptions o;
  o.limits.timeout = 1;
  o.limits.max_steps = 200000;
  o.limits.max_depth = 2000;
  o.limits.max_memory_mb = 64;
  o.limits.max_resident_bytes = logic::resident_ceiling(size_t(256) << 20);
  o.bdd_node_limit = 100000;
  try {
    prob::ProbLog pl = prob::ProbLog::from_string(text, "fuzz.pl", o);
    for (const auto& r : pl.evaluate()) (void)r.p;
  } catch (const prob::ProbLogError&) {
  } catch (const prob::CompileError&) {
  } catch (const logic::LimitExceeded&) {
  } catch (const logic::PrologError&) {
  } catch (const logic::ParseError&) {
  } catch (const logic::HaltRequest&) {
  }
  return 0;
}
