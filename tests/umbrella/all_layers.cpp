// The umbrella header compiles as a whole (every layer's headers in one translation unit, with
// OpenCV's on the include path) and every layer links: one call into each of logic, world, ilp,
// prob, plan, domain, robustness and perception. Built in the tree (test umbrella.all_layers) and, by
// tests/install/run_install_test.sh, against the installed package (test install.find_package).
#include "strata/strata.hpp"

#include <cmath>
#include <cstdio>
#include <string>

int main() {
  namespace sl = strata::logic;
  sl::Engine engine;
  engine.consult_string("p(1).", "umbrella.pl");
  bool logic_ok = engine.query("p(1)").next();
  auto bias = strata::ilp::parse_bias("head_pred(f,1). body_pred(g,1).", "bias.pl");
  auto pl = strata::prob::ProbLog::from_string("0.25::a. query(a).");
  double p = pl.evaluate().at(0).p;
  auto atoms = strata::plan::parse_atoms("0.5::block(b1).");
  const auto& world = strata::domain::embedded_world();
  auto population = strata::perception::parse_population("plain");
  strata::world::Action place{strata::world::Action::Kind::place, "b17", "s22", "z2"};
  const std::string method = strata::domain::robustness_method(0);
  bool ok = logic_ok && bias.head.name == "f" && std::abs(p - 0.25) < 1e-12 && atoms.atoms.size() == 1 &&
            world.catalogue.blocks.size() == 60 && population == strata::perception::Population::plain &&
            place.to_string() == "place(b17,s22,z2)" && !method.empty();
  std::printf("umbrella: %s\n", ok ? "ok" : "FAILED");
  return ok ? 0 : 1;
}
