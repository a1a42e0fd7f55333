// strata/logic/location.hpp — a position in a source text (used by the AST and by errors).
#pragma once

#include <memory>
#include <string>

namespace strata::logic {

/// A position in a source text. `line` and `col` are 1-based; `col` counts bytes.
struct Location {
  std::shared_ptr<const std::string> file;  ///< file name as given by the caller (may be null)
  int line = 0;
  int col = 0;

  std::string file_name() const { return file ? *file : std::string("<input>"); }
  std::string str() const { return file_name() + ":" + std::to_string(line) + ":" + std::to_string(col); }
};

}  // namespace strata::logic
