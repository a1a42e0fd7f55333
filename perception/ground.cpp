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
  // Per id: noisy-or of the detections' correctness; attributes from the most confident one.
  std::map<int, std::pair<double, const PerceivedBlock*>> by_id;
  std::map<std::string, double> at;
  std::vector<std::string> at_order;
  for (const PerceivedBlock& b : blocks) {
    auto [it, fresh] = by_id.try_emplace(b.det.id, 0.0, &b);
    it->second.first = 1 - (1 - it->second.first) * (1 - b.p_correct);
    if (!fresh && b.p_correct > it->second.second->p_correct) it->second.second = &b;
    if (opts.state && !b.det.site.empty()) {
      std::string a = std::string("at(b").append(std::to_string(b.det.id)) + "," + b.det.site + ",z" + std::to_string(b.det.level) + ")";
      auto [jt, nw] = at.try_emplace(a, 0.0);
      if (nw) at_order.push_back(a);
      jt->second = 1 - (1 - jt->second) * (1 - b.p_correct);
    }
  }
  for (auto& [id, v] : by_id) {
    const std::string c = std::string("b").append(std::to_string(id)), cond = "block(" + c + ")";
    g.atoms.push_back({cond, v.first});
    const PerceivedBlock& best = *v.second;
    for (int a = 0; a < kAttributes; ++a) {
      const std::string name = attribute_name(Attribute(a));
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
  }
  for (const std::string& a : at_order) g.atoms.push_back({a, at[a]});
  for (const SiteObservation& s : sites)
    g.atoms.push_back({"blocked(" + s.site + ")", s.seen ? s.p_blocked : opts.blocked_prior});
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
