// The world tests' helper: the message of the WorldError a call throws.
#pragma once

#include <string>

#include "strata/world/vocabulary.hpp"

namespace strata::world::test {

/// The message of the WorldError `f` throws ("" when it throws none).
template <class F>
std::string error_of(F f) {
  try {
    f();
  } catch (const WorldError& e) {
    return e.what();
  }
  return "";
}

}  // namespace strata::world::test
