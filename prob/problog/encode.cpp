#include "encode.hpp"

#include <algorithm>
#include <utility>

namespace strata::prob::detail {

ChoiceEncoding encode_choices(const GroundProgram& g, BddManager& mgr, bool one_hot, bool simplify) {
  ChoiceEncoding e;
  e.eliminated.assign(g.choices.size(), false);
  e.constraint = mgr.bdd_true();
  e.choice.resize(g.choices.size());
  e.choice_var.assign(g.choices.size(), 0);
  for (size_t i = 0; i < g.choices.size();) {
    size_t k = 1;
    while (i + k < g.choices.size() && g.choices[i + k].group == g.choices[i].group) ++k;
    if (!one_hot || k == 1) {
      double before = 0;
      Bdd prefix = mgr.bdd_true();
      for (size_t h = 0; h < k; ++h) {
        const auto& ch = g.choices[i + h];
        double rest = 1 - before;
        double q = rest <= 1e-15 ? 0.0 : std::min(1.0, ch.p / rest);
        Var v = mgr.new_var();
        e.pos.push_back(q);
        e.neg.push_back(1 - q);
        e.choice_var[i + h] = v;
        if (simplify && (q >= 1.0 || q <= 0.0)) {
          e.eliminated[i + h] = true;
          e.choice[i + h] = q >= 1.0 ? prefix : mgr.bdd_false();
          if (q >= 1.0) prefix = mgr.bdd_false();
        } else {
          e.choice[i + h] = prefix & mgr.var(v);
          prefix &= ~mgr.var(v);
        }
        before += ch.p;
      }
    } else {
      std::vector<Var> vars;
      double sum = 0;
      for (size_t h = 0; h < k; ++h) {
        Var v = mgr.new_var();
        e.pos.push_back(g.choices[i + h].p);
        e.neg.push_back(1);
        e.choice_var[i + h] = v;
        e.choice[i + h] = mgr.var(v);
        vars.push_back(v);
        sum += g.choices[i + h].p;
      }
      Var none = mgr.new_var();
      e.pos.push_back(std::max(0.0, 1 - sum));
      e.neg.push_back(1);
      vars.push_back(none);
      e.constraint &= mgr.exactly_one(vars);
    }
    i += k;
  }
  return e;
}

Components atom_components(const GroundProgram& g, const std::string& name) {
  size_t n = g.atoms.size();
  // Tarjan's algorithm, iterative; components come out children first.
  std::vector<int> index(n, -1), low(n, 0);
  Components r;
  r.comp.assign(n, -1);
  std::vector<uint32_t> stack;
  std::vector<bool> on(n, false);
  int counter = 0;
  auto succ = [&](uint32_t a) {
    std::vector<uint32_t> sv;
    for (const auto& body : g.rules[a])
      for (const auto& l : body)
        if (l.kind != GroundProgram::Literal::Choice) sv.push_back(l.index);
    return sv;
  };
  for (uint32_t root = 0; root < n; ++root) {
    if (index[root] != -1) continue;
    std::vector<std::pair<uint32_t, size_t>> work{{root, 0}};
    std::vector<std::vector<uint32_t>> succs{succ(root)};
    index[root] = low[root] = counter++;
    stack.push_back(root);
    on[root] = true;
    while (!work.empty()) {
      auto& [v, i] = work.back();
      auto& sv = succs.back();
      if (i < sv.size()) {
        uint32_t w = sv[i++];
        if (index[w] == -1) {
          index[w] = low[w] = counter++;
          stack.push_back(w);
          on[w] = true;
          work.emplace_back(w, 0);
          succs.push_back(succ(w));
        } else if (on[w]) {
          low[v] = std::min(low[v], index[w]);
        }
        continue;
      }
      if (low[v] == index[v]) {
        std::vector<uint32_t> cc;
        uint32_t w;
        do {
          w = stack.back();
          stack.pop_back();
          on[w] = false;
          r.comp[w] = int(r.comps.size());
          cc.push_back(w);
        } while (w != v);
        r.comps.push_back(std::move(cc));
      }
      uint32_t done = v;
      work.pop_back();
      succs.pop_back();
      if (!work.empty()) low[work.back().first] = std::min(low[work.back().first], low[done]);
    }
  }
  r.cyclic.assign(r.comps.size(), false);
  for (size_t ci = 0; ci < r.comps.size(); ++ci) {
    const auto& cc = r.comps[ci];
    bool cyclic = cc.size() > 1;
    for (uint32_t a : cc)
      for (const auto& body : g.rules[a])
        for (const auto& l : body) {
          if (l.kind == GroundProgram::Literal::Choice || r.comp[l.index] != int(ci)) continue;
          cyclic = true;
          if (l.kind == GroundProgram::Literal::NegAtom)
            throw ProbLogError(name + ": error: cycle through negation involving " + g.atoms[a] +
                               " (the program is not stratified)");
        }
    r.cyclic[ci] = cyclic;
  }
  return r;
}

}  // namespace strata::prob::detail
