// The data files of datasets/block_assembly, compiled in (generated embedded_data.cpp).
#pragma once

#include <string_view>
#include <vector>

namespace strata::domain {

struct EmbeddedFile {
  std::string_view name;
  std::string_view text;
};

const std::vector<EmbeddedFile>& embedded_files();

}  // namespace strata::domain
