// Gamma(x): perceived blocks, attribute distributions and site observations to weighted atoms.
#include "strata/perception/ground.hpp"

#include <cstdio>
#include <map>

#include <nlohmann/json.hpp>

namespace strata::perception {

namespace {
std::string prob(double p) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", p);
  return buf;
}
}  // namespace

Grounding ground(const std::vector<PerceivedBlock>& blocks, const std::vector<SiteObservation>& sites,
                 const GroundOptions& opts) {
  Grounding g;
  if (opts.mode == GroundingMode::catalogue && !opts.catalogue)
    throw PerceptionError("", "catalogue grounding needs the catalogue");
  const Catalogue* cat = opts.catalogue;
  auto constant = [&](int id) {
    const Block* info = cat ? cat->find(id) : nullptr;
    return info ? info->constant : std::string("b").append(std::to_string(id));
  };
  auto level = [&](int z) {
    return z >= 1 && size_t(z) <= opts.levels.size() ? opts.levels[size_t(z - 1)] : "z" + std::to_string(z);
  };
  // The atoms' names of the three drawn attributes (Attribute order: colour, texture, outline).
  auto attr_name = [&](int a) {
    if (!cat) return std::string(attribute_name(Attribute(a)));
    return a == 0 ? cat->colour_attribute : a == 1 ? cat->texture_attribute : cat->outline_attribute;
  };
  // Per id: noisy-or of the detections' correctness; attributes from the most confident one.
  std::map<int, std::pair<double, const PerceivedBlock*>> by_id;
  std::map<std::string, double> at;
  std::vector<std::string> at_order;
  for (const PerceivedBlock& b : blocks) {
    auto [it, fresh] = by_id.try_emplace(b.det.id, 0.0, &b);
    it->second.first = 1 - (1 - it->second.first) * (1 - b.p_correct);
    if (!fresh && b.p_correct > it->second.second->p_correct) it->second.second = &b;
    if (opts.state && !b.det.site.empty()) {
      std::string a = "at(" + constant(b.det.id) + "," + b.det.site + "," + level(b.det.level) + ")";
      auto [jt, nw] = at.try_emplace(a, 0.0);
      if (nw) at_order.push_back(a);
      jt->second = 1 - (1 - jt->second) * (1 - b.p_correct);
    }
  }
  for (auto& [id, v] : by_id) {
    const std::string c = constant(id), cond = opts.object_predicate + "(" + c + ")";
    g.atoms.push_back({cond, v.first});
    const PerceivedBlock& best = *v.second;
    for (int a = 0; a < kAttributes; ++a) {
      const std::string name = attr_name(a);
      if (name.empty()) continue;  // the catalogue draws no attribute so
      logic::CategoricalGroup grp{name + "(" + c + ")", {}, cond};
      if (opts.mode == GroundingMode::catalogue) {
        const Block* info = opts.catalogue->find(id);
        if (!info) continue;
        bool distractor = false;
        for (int d : opts.distractors) distractor = distractor || d == id;
        if (a == int(Attribute::material) && distractor) continue;
        const std::string& val = a == 0 ? info->color : a == 1 ? info->material : info->shape;
        grp.atoms.push_back({name + "(" + c + "," + val + ")", 1.0});
      } else {
        const Distribution& d = best.attrs[size_t(a)];
        for (size_t k = 0; k < d.labels.size(); ++k)
          if (d.labels[k] != "none" && d.p[k] >= opts.min_attribute_p)
            grp.atoms.push_back({name + "(" + c + "," + d.labels[k] + ")", d.p[k]});
      }
      if (!grp.atoms.empty()) g.groups.push_back(std::move(grp));
    }
    // Attributes not drawn: read from the catalogue through the tag id, given the object.
    if (const Block* info = cat ? cat->find(id) : nullptr)
      for (size_t a = 0; a < cat->attributes.size(); ++a) {
        const world::Attribute& at = cat->attributes[a];
        if (!at.drawn_as.empty()) continue;
        bool distractor = false;
        for (int d : opts.distractors) distractor = distractor || d == id;
        if (at.withheld_for_distractors && distractor) continue;
        g.groups.push_back({at.name + "(" + c + ")", {{at.name + "(" + c + "," + info->values.at(a) + ")", 1.0}}, cond});
      }
  }
  for (const std::string& a : at_order) g.atoms.push_back({a, at[a]});
  for (const SiteObservation& s : sites)
    g.atoms.push_back({opts.blocked_predicate + "(" + s.site + ")", s.seen ? s.p_blocked : opts.blocked_prior});
  return g;
}

std::string to_problog(const Grounding& g) {
  std::string out;
  for (const auto& a : g.atoms) out += prob(a.p) + "::" + a.atom + ".\n";
  for (const auto& grp : g.groups) {
    for (size_t i = 0; i < grp.atoms.size(); ++i)
      out.append(i ? "; " : "").append(prob(grp.atoms[i].p)).append("::").append(grp.atoms[i].atom);
    out += (grp.condition.empty() ? "" : " :- " + grp.condition) + ".\n";
  }
  return out;
}

std::string to_json(const Grounding& g) {
  nlohmann::json arr = nlohmann::json::array();
  for (const auto& a : g.atoms) arr.push_back({{"atom", a.atom}, {"p", a.p}});
  for (const auto& grp : g.groups)
    for (const auto& a : grp.atoms) arr.push_back({{"atom", a.atom}, {"p", a.p}, {"group", grp.name}});
  return arr.dump();
}

}  // namespace strata::perception
