// A complete program using strata's logic engine: load rules, ask a query, read the answers.
// Build it against an installed strata with CMake:
//   find_package(strata REQUIRED)
//   target_link_libraries(my_app PRIVATE strata::logic)
#include <iostream>

#include "strata/strata.hpp"

int main() {
  strata::logic::Engine engine;
  engine.consult_string(R"(
      material(b1, stone). material(b2, brick). material(b3, glass).
      level(stone, z1). level(brick, z2). level(glass, z3).
      target_z(B, Z) :- material(B, M), level(M, Z).
  )", "example.pl");

  auto q = engine.query("target_z(B, Z)");
  int n = 0;
  while (q.next()) {
    std::cout << q.goal_text() << "   B = " << strata::logic::format_term(q.binding("B"), engine.ops()) << "\n";
    ++n;
  }
  return n == 3 ? 0 : 1;
}
