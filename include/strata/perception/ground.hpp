// strata/perception/ground.hpp — Gamma(x): perceived blocks become weighted atoms.
//
// Each detection of a catalogue id gives `p::block(bN).` (p = calibrated correctness; several
// detections of one id combine as 1 - prod(1 - p)); each attribute an annotated disjunction
// conditioned on it, `0.8::material(b17,stone); 0.15::material(b17,glass) :- block(b17).`; in
// catalogue mode the catalogue's value with probability 1 (nothing for the task's distractors'
// material). State scenes add `p::at(bN,Site,Level).` for detections on the grid; obstacle markers
// give `p::blocked(S).`, the calibration's prior where a site cannot be seen. Example:
//   Grounding g = ground(blocks, sites, GroundOptions{});
//   std::string text = to_problog(g);   // the ProbLog fragment
#pragma once

#include <array>
#include <string>
#include <vector>

#include "strata/logic/weighted.hpp"
#include "strata/perception/attributes.hpp"
#include "strata/perception/detect.hpp"

namespace strata::perception {

enum class GroundingMode { perceived, catalogue };

/// One detection with its calibrated probability and (perceived mode) attribute distributions.
struct PerceivedBlock {
  Detection det;
  double p_correct = 1;
  std::array<Distribution, kAttributes> attrs;  ///< empty labels: not perceived
};

/// What was seen of a site's obstacle marker: p_blocked, or seen == false.
struct SiteObservation {
  std::string site;
  bool seen = false;
  double p_blocked = 0;
};

struct GroundOptions {
  GroundingMode mode = GroundingMode::perceived;
  bool state = true;               ///< emit at/3
  double blocked_prior = 0.3;      ///< for unseen sites
  /// Attribute atoms below this are left in the "none" mass: a label under 2% never makes a
  /// plan's block (a tower using it has P < 0.02), while each one adds candidate towers (0.005
  /// made planning a scene with spares 1.3x slower, with the same plans and probabilities to 3
  /// digits on the acceptance sweeps).
  double min_attribute_p = 0.02;
  /// The catalogue: the objects' constants and attribute names (perceived mode too), every
  /// attribute's value in catalogue mode, the attributes not drawn (read through the tag id) in
  /// both. Without it, the block world's names (b<id>, color, material, shape).
  const Catalogue* catalogue = nullptr;
  std::vector<int> distractors;    ///< catalogue mode: no material for these
  /// The predicates of the atoms: an object's presence, a blocked place's (task.json facts).
  std::string object_predicate = "block", blocked_predicate = "blocked";
  std::vector<std::string> levels;  ///< state atoms' level names, bottom first (empty: z1, z2, ...)
};

struct Grounding {
  std::vector<logic::WeightedAtom> atoms;
  std::vector<logic::CategoricalGroup> groups;
};

Grounding ground(const std::vector<PerceivedBlock>& blocks, const std::vector<SiteObservation>& sites,
                 const GroundOptions& opts);
/// The ProbLog fragment: one fact or annotated disjunction per line, probabilities with 6 digits.
std::string to_problog(const Grounding& g);
/// JSON array of {"atom", "p"} and {"atom", "p", "group"} objects (one per atom).
std::string to_json(const Grounding& g);

}  // namespace strata::perception
