// python/src/perceived.hpp — strata.Perceived: one frame's perception result, shared by the
// perception binding (which makes it) and the plan binding (which takes its grounding).
#pragma once

#include <pybind11/pybind11.h>

#include "strata/perception/perception.hpp"

namespace strata::python {

struct Perceived {
  perception::SceneResult scene;
  pybind11::list detections() const;
  pybind11::list sites() const;
  pybind11::dict atoms() const;
  pybind11::list groups() const;
};

}  // namespace strata::python
