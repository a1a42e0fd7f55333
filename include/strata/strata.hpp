// strata — learn interpretable task rules from demonstrations, use them under uncertainty.
// The umbrella header: includes every public header of the layers this build has.
#pragma once

#include "strata/logic/ast.hpp"
#include "strata/logic/engine.hpp"
#include "strata/logic/parser.hpp"
#include "strata/logic/weighted.hpp"
#include "strata/logic/writer.hpp"
#include "strata/world/vocabulary.hpp"

#if __has_include("strata/prob/bdd.hpp")
#include "strata/prob/bdd.hpp"
#endif
#if __has_include("strata/ilp/learner.hpp")
#include "strata/ilp/learner.hpp"
#endif
// Perception needs OpenCV on the include path (a target linked with strata::perception has it).
#if __has_include("strata/perception/perception.hpp") && __has_include(<opencv2/core.hpp>)
#include "strata/perception/perception.hpp"
#endif
