// strata — learn interpretable task rules from demonstrations, use them under uncertainty.
// The umbrella header: includes every public header of every layer (tests/umbrella checks that
// none is missing). Link the layers you use: strata::logic, world, ilp, prob, plan, domain,
// robustness, perception.
#pragma once

// logic: terms, parser, writer, proof engine, errors (strata::logic)
#include "strata/logic/ast.hpp"
#include "strata/logic/engine.hpp"
#include "strata/logic/error.hpp"
#include "strata/logic/io.hpp"
#include "strata/logic/location.hpp"
#include "strata/logic/parser.hpp"
#include "strata/logic/weighted.hpp"
#include "strata/logic/writer.hpp"
#include "strata/world/task.hpp"
#include "strata/world/vocabulary.hpp"

// ilp: the learner (strata::ilp)
#include "strata/ilp/bias.hpp"
#include "strata/ilp/learner.hpp"

// prob: ProbLog programs, BDDs, weighted model counting (strata::prob)
// prob's stages: ground, compile, weigh, count (ground.hpp says which header is which)
#include "strata/prob/ground.hpp"
#include "strata/prob/lineage.hpp"
#include "strata/prob/compile.hpp"
#include "strata/prob/weigh.hpp"
#include "strata/prob/bdd.hpp"
#include "strata/prob/formula.hpp"
#include "strata/prob/semiring.hpp"
#include "strata/prob/wmc.hpp"
#include "strata/prob/problog.hpp"

// plan: the probabilistic planner (strata::plan)
#include "strata/plan/plan.hpp"

// domain: the block-assembly world (strata::domain; staged.hpp and experiment.hpp need strata::ilp;
// robustness.hpp is strata::robustness, which links perception)
#include "strata/domain/demos.hpp"
#include "strata/domain/experiment.hpp"
#include "strata/domain/metrics.hpp"
#include "strata/domain/planner.hpp"
#include "strata/domain/plot.hpp"
#include "strata/domain/program.hpp"
#include "strata/domain/robustness.hpp"
#include "strata/domain/staged.hpp"
#include "strata/domain/world.hpp"

// perception: rendering, tag detection, calibration, grounding (strata::perception). It needs
// OpenCV's headers, which a target linked with strata::perception has on its include path.
#if __has_include(<opencv2/core.hpp>)
#include "strata/perception/attributes.hpp"
#include "strata/perception/calibrate.hpp"
#include "strata/perception/detect.hpp"
#include "strata/perception/ground.hpp"
#include "strata/perception/image_io.hpp"
#include "strata/perception/perception.hpp"
#include "strata/perception/render.hpp"
#include "strata/perception/world.hpp"
#endif
