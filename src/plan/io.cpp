// Reading weighted atoms from ProbLog text; JSON of plans and results.
#include <cmath>
#include <cstdio>
#include <sstream>

#include "strata/logic/parser.hpp"
#include "strata/logic/writer.hpp"
#include "strata/plan/plan.hpp"

namespace strata::plan {

namespace {

bool number(const logic::Ast& a, double& p) {
  if (a.kind == logic::Ast::Kind::Float) p = a.fval;
  else if (a.kind == logic::Ast::Kind::Int) p = double(a.ival);
  else return false;
  return true;
}

// Heads `p1::a1 ; p2::a2 ...` of an annotated disjunction; false if not of that form.
bool heads(const logic::Ast& h, const logic::OpTable& ops, std::vector<logic::WeightedAtom>& out) {
  if (h.is_compound(";", 2)) return heads(h.args[0], ops, out) && heads(h.args[1], ops, out);
  double p;
  if (!h.is_compound("::", 2) || !number(h.args[0], p)) return false;
  out.push_back({logic::format_term(h.args[1], ops), p});
  return true;
}

std::string esc(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\', o += c;
    else if (static_cast<unsigned char>(c) < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", c);
      o += b;
    } else o += c;
  }
  return o;
}

std::string num(double x) {
  if (!std::isfinite(x)) return "null";
  char b[32];
  std::snprintf(b, sizeof b, "%.10g", x);
  return b;
}

void towers_json(std::ostringstream& o, const std::vector<Tower>& ts) {
  o << "[";
  for (size_t i = 0; i < ts.size(); ++i) {
    o << (i ? "," : "") << "{\"site\":\"" << esc(ts[i].site) << "\",\"blocks\":[";
    for (size_t j = 0; j < ts[i].blocks.size(); ++j) o << (j ? "," : "") << "\"" << esc(ts[i].blocks[j]) << "\"";
    o << "]}";
  }
  o << "]";
}

void influence_json(std::ostringstream& o, const Influence& in) {
  o << "{\"atom\":\"" << esc(in.atom) << "\",\"p\":" << num(in.p) << ",\"p_goal_if_true\":" << num(in.p_goal_if_true)
    << ",\"p_goal_if_false\":" << num(in.p_goal_if_false) << ",\"gain\":" << num(in.gain)
    << ",\"if\":" << (in.if_true ? "true" : "false") << "}";
}

}  // namespace

AtomsText parse_atoms(const std::string& text, const std::string& name) {
  AtomsText out;
  logic::OpTable ops;
  std::vector<logic::ReadClause> clauses;
  try {
    clauses = logic::parse_program(text, name, ops);
  } catch (const logic::ParseError& e) {
    throw PlanError(e.what(), e.location());
  }
  std::ostringstream rest;
  for (const auto& rc : clauses) {
    const logic::Ast& t = rc.term;
    const logic::Ast* head = &t;
    std::string cond;
    if (t.is_compound(":-", 2) || t.is_compound("<-", 2)) {
      head = &t.args[0];
      cond = logic::format_term(t.args[1], ops);
    }
    std::vector<logic::WeightedAtom> hs;
    if (heads(*head, ops, hs)) {
      for (const auto& h : hs)
        if (!(h.p >= 0 && h.p <= 1))
          throw PlanError(name + ":" + std::to_string(rc.loc.line) + ": probability outside [0,1] for " + h.atom);
      if (hs.size() == 1 && cond.empty()) {
        out.atoms.push_back(hs[0]);
      } else {
        logic::CategoricalGroup g;
        g.name = hs[0].atom;
        g.atoms = std::move(hs);
        g.condition = cond;
        out.groups.push_back(std::move(g));
      }
      continue;
    }
    rest << logic::format_term(t, ops) << ".\n";
  }
  out.rest = rest.str();
  return out;
}

std::string to_json(const Plan& p) {
  std::ostringstream o;
  o << "{\"probability\":" << num(p.probability) << ",\"towers\":";
  towers_json(o, p.towers);
  o << ",\"actions\":[";
  for (size_t i = 0; i < p.actions.size(); ++i) o << (i ? "," : "") << "\"" << esc(p.actions[i].to_string()) << "\"";
  o << "],\"explanation\":[";
  for (size_t i = 0; i < p.explanation.size(); ++i) {
    if (i) o << ",";
    influence_json(o, p.explanation[i]);
  }
  o << "]}";
  return o.str();
}

std::string to_json(const Result& r) {
  std::ostringstream o;
  o << "{\"plan\":" << (r.best ? to_json(*r.best) : "null");
  if (!r.best) o << ",\"reason\":\"" << esc(r.reason) << "\"";
  o << ",\"exact\":" << (r.exact ? "true" : "false") << ",\"alternatives\":[";
  for (size_t i = 0; i < r.alternatives.size(); ++i) o << (i ? "," : "") << to_json(r.alternatives[i]);
  o << "],\"avoided\":[";
  for (size_t i = 0; i < r.avoided.size(); ++i) {
    const Avoided& a = r.avoided[i];
    o << (i ? "," : "") << "{\"block\":\"" << esc(a.block) << "\",\"tower\":[";
    for (size_t j = 0; j < a.best_tower.size(); ++j) o << (j ? "," : "") << "\"" << esc(a.best_tower[j]) << "\"";
    o << "],\"tower_probability\":" << num(a.tower_probability) << ",\"limiting\":";
    influence_json(o, a.limiting);
    o << ",\"text\":\"" << esc(a.text) << "\"}";
  }
  auto stage = [&](const char* key, const std::vector<StageProbability>& v, bool first) {
    o << (first ? "" : ",") << "\"" << key << "\":[";
    for (size_t i = 0; i < v.size(); ++i) o << (i ? "," : "") << "{\"atom\":\"" << esc(v[i].atom) << "\",\"p\":" << num(v[i].p) << "}";
    o << "]";
  };
  o << "],\"stages\":{";
  stage("atoms", r.stages.atoms, true);
  stage("towers", r.stages.towers, false);
  stage("sites", r.stages.sites, false);
  o << "},\"stats\":{\"candidates\":[";
  for (size_t i = 0; i < r.stats.candidates.size(); ++i) o << (i ? "," : "") << r.stats.candidates[i];
  o << "],\"site_lists\":" << r.stats.site_lists << ",\"expansions\":" << r.stats.expansions
    << ",\"evaluations\":" << r.stats.evaluations << ",\"ground_atoms\":" << r.stats.ground_atoms
    << ",\"choices\":" << r.stats.choices << ",\"reused\":" << (r.stats.reused ? "true" : "false")
    << ",\"independent\":" << (r.stats.independent ? "true" : "false")
    << ",\"limit_hit\":" << (r.stats.limit_hit.empty() ? "null" : "\"" + esc(r.stats.limit_hit) + "\"")
    << ",\"generate_ms\":" << num(r.stats.generate_ms) << ",\"ground_ms\":" << num(r.stats.ground_ms)
    << ",\"compile_ms\":" << num(r.stats.compile_ms) << ",\"search_ms\":" << num(r.stats.search_ms)
    << ",\"explain_ms\":" << num(r.stats.explain_ms) << ",\"total_ms\":" << num(r.stats.total_ms) << ",\"cpu_ms\":" << num(r.stats.cpu_ms) << "}}";
  return o.str();
}

}  // namespace strata::plan
