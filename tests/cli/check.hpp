// Shared by the CLI end-to-end checks (robustness_check, batch_check): read a file whole, and
// report a failure as "<tool>: <why>" on stderr with exit status 1.
#pragma once

#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

inline std::string slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

extern const char* const kCheckName;  // the tool's name, defined by each check

inline int fail(const std::string& why) {
  std::cerr << kCheckName << ": " << why << "\n";
  return 1;
}
