// Perception's hand-over read once as terms (see strata/prob/ground.hpp).
#include "strata/logic/parser.hpp"
#include "strata/logic/writer.hpp"
#include "strata/prob/ground.hpp"

namespace strata::prob {

logic::Ast read_term(const std::string& text, const std::string& what) {
  logic::OpTable ops;
  try {
    return logic::parse_term(text, what, ops).term;
  } catch (const logic::ParseError& e) {
    throw ProbLogError(what + ": " + e.what(), e.location());
  }
}

namespace {
WeightedTerms::Term read_atom(const logic::WeightedAtom& a, const char* what) {
  static const logic::OpTable ops;
  WeightedTerms::Term t{read_term(a.atom, std::string(what) + " " + a.atom), "", a.p};
  if (t.term.kind != logic::Ast::Kind::Atom && t.term.kind != logic::Ast::Kind::Compound)
    throw ProbLogError(std::string(what) + " " + a.atom + " is not an atom");
  t.text = logic::format_term(t.term, ops);
  return t;
}
}  // namespace

WeightedTerms WeightedTerms::read(const std::vector<logic::WeightedAtom>& atoms,
                                  const std::vector<logic::CategoricalGroup>& groups) {
  WeightedTerms w;
  w.atoms.reserve(atoms.size());
  for (const auto& a : atoms) w.atoms.push_back(read_atom(a, "weighted atom"));
  w.groups.reserve(groups.size());
  for (const auto& g : groups) {
    Group out;
    for (const auto& a : g.atoms) out.heads.push_back(read_atom(a, "group atom"));
    if (!g.condition.empty()) out.condition = read_term(g.condition, "condition " + g.condition);
    w.groups.push_back(std::move(out));
  }
  return w;
}

}  // namespace strata::prob
