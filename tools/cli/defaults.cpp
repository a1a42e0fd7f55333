#include "defaults.hpp"

#include <cstdio>

namespace strata::cli {

std::string limit_help(const std::string& verb) {
  std::string out;
  for (const LimitDefault* d : kLimitDefaults) {
    // `verbs` lists the verbs (and verb variants such as "prob --approx bounds") it applies to.
    std::string vs = std::string(d->verbs) + ",";
    for (size_t b = 0, e; (e = vs.find(',', b)) != std::string::npos; b = e + 1) {
      std::string v = vs.substr(b, e - b);
      while (!v.empty() && v.front() == ' ') v.erase(0, 1);
      const std::string head = v.substr(0, v.find(' '));
      if (head != verb) continue;
      char t[32];
      std::snprintf(t, sizeof t, "%g", d->timeout);
      out += "  --timeout default" + (v.size() > head.size() ? " with" + v.substr(head.size()) : std::string()) +
             ": " + t + " s for " + d->covers + ". Why: " + d->reason + ".\n";
    }
  }
  return out;
}

}  // namespace strata::cli
