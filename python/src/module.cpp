// python/src/module.cpp — the Python module strata: the C++ library's layers with Python
// conventions. See docs/python.md.
#include "bindings.hpp"

#include <pybind11/stl.h>

PYBIND11_MODULE(strata, m) {
  namespace sp = strata::python;
  m.doc() =
      "strata: Prolog engine, ProbLog inference, ILP learner, AprilTag perception and a\n"
      "probabilistic planner for a block-assembly world (Python bindings of the C++ library).\n\n"
      "Engine      -- Prolog proofs (consult, query -> dicts of bindings)\n"
      "ProbLog     -- exact probabilistic inference (probabilities, gradient, mpe, explain)\n"
      "learn, Task -- learning a predicate from examples (Popper-style ILP)\n"
      "Perceiver   -- image (numpy uint8 array) -> detections -> weighted atoms\n"
      "Session     -- the most probable plans under perceived uncertainty\n"
      "batch       -- a folder of images through perception and the planner, on threads\n"
      "robustness  -- the robustness experiment: plans against noise levels, three methods\n"
      "Error       -- the base of every error strata raises\n\n"
      "Long calls release the GIL: a ThreadPoolExecutor over frames uses every core.";
  m.attr("__version__") = "0.1.0";
  sp::bind_errors(m);
  sp::bind_logic(m);
  sp::bind_prob(m);
  sp::bind_ilp(m);
  sp::bind_perception(m);
  sp::bind_plan(m);
  sp::bind_batch(m);
  sp::bind_robustness(m);
}
