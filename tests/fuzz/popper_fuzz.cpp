// popper_fuzz.cpp — libFuzzer target: Popper's task files. The input is split at its first NUL
// byte into bias.pl and exs.pl text; the bias is read (parse_bias) and, when it reads, the
// examples against its head (parse_examples, syntax errors as skipped clauses). Only BiasError,
// TaskError and logic::ParseError may escape the readers.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "strata/ilp/bias.hpp"
#include "strata/ilp/learner.hpp"

using namespace strata;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string all(reinterpret_cast<const char*>(data), size);
  size_t nul = all.find('\0');
  const std::string bias_text = all.substr(0, nul);
  const std::string exs_text = nul == std::string::npos ? std::string() : all.substr(nul + 1);
  try {
    ilp::BiasReadOptions bo;
    bo.ignore_unsupported = (size & 1) != 0;
    ilp::Bias b = ilp::parse_bias(bias_text, "bias.pl", bo);
    std::vector<std::string> warnings;
    auto exs = ilp::parse_examples(exs_text, "exs.pl", b.head, &warnings);
    (void)exs.size();
  } catch (const ilp::BiasError&) {
  } catch (const ilp::TaskError&) {
  } catch (const logic::ParseError&) {
  }
  return 0;
}
