// The perception layer's scene task for a block-world task (blocks, distractors, blocked sites,
// and with spares the look-alike distractors and faint or partly hidden markers).
#pragma once

#include "strata/domain/world.hpp"
#include "strata/perception/world.hpp"

namespace strata::cli {

inline perception::Task scene_task(const domain::BlockTask& t) {
  perception::Task s;
  s.blocks = t.blocks;
  s.distractors = t.distractors;
  s.blocked = t.blocked;
  for (const auto& l : t.lookalikes) s.lookalikes.push_back({l.id, l.material, l.strength});
  for (const auto& m : t.markers) s.markers.push_back({m.site, m.alpha, m.hidden, m.angle});
  return s;
}

}  // namespace strata::cli
