// compile: a ground program's atoms into BDDs over its choices (see strata/prob/compile.hpp).
#include <algorithm>
#include <utility>

#include "strata/logic/writer.hpp"
#include "strata/prob/compile.hpp"
#include "strata/prob/weigh.hpp"

namespace strata::prob {

ChoiceEncoding encode_choices(std::span<const GroundProgram::Choice> choices, BddManager& mgr, const CompileOptions& opts) {
  const bool one_hot = opts.one_hot, simplify = opts.simplify;
  ChoiceEncoding e;
  e.eliminated.assign(choices.size(), false);
  e.constraint = mgr.bdd_true();
  e.choice.resize(choices.size());
  e.choice_var.assign(choices.size(), 0);
  const std::vector<double> p = choice_probabilities(choices);
  const std::vector<double> q = sequential_q(choices, p);
  for (size_t i = 0; i < choices.size();) {
    size_t k = 1;
    while (i + k < choices.size() && choices[i + k].group == choices[i].group) ++k;
    if (!one_hot || k == 1) {
      Bdd prefix = mgr.bdd_true();
      for (size_t h = 0; h < k; ++h) {
        Var v = mgr.new_var();
        e.pos.push_back(q[i + h]);
        e.neg.push_back(1 - q[i + h]);
        e.choice_var[i + h] = v;
        if (simplify && (q[i + h] >= 1.0 || q[i + h] <= 0.0)) {
          e.eliminated[i + h] = true;
          e.choice[i + h] = q[i + h] >= 1.0 ? prefix : mgr.bdd_false();
          if (q[i + h] >= 1.0) prefix = mgr.bdd_false();
        } else {
          e.choice[i + h] = prefix & mgr.var(v);
          prefix &= ~mgr.var(v);
        }
      }
    } else {
      std::vector<Var> vars;
      double sum = 0;
      for (size_t h = 0; h < k; ++h) {
        Var v = mgr.new_var();
        e.pos.push_back(choices[i + h].p);
        e.neg.push_back(1);
        e.choice_var[i + h] = v;
        e.choice[i + h] = mgr.var(v);
        vars.push_back(v);
        sum += choices[i + h].p;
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


CompiledProgram compile(const GroundProgram& g, BddManager& mgr, const CompileOptions& opts, const std::string& name) {
  CompiledProgram c;
  c.encoding = encode_choices(g.choices, mgr, opts);
  const std::vector<Bdd>& choice_bdd = c.encoding.choice;
  Components cs = atom_components(g, name);
  c.atom.assign(g.atoms.size(), mgr.bdd_false());
  for (size_t ci = 0; ci < cs.comps.size(); ++ci) {
    const auto& cc = cs.comps[ci];
    const bool cyclic = cs.cyclic[ci];
    for (;;) {  // a positive cycle is iterated from false to its least fixpoint
      bool changed = false;
      for (uint32_t a : cc) {
        Bdd f = mgr.bdd_false();
        for (const auto& body : g.rules[a]) {
          Bdd conj = mgr.bdd_true();
          for (const auto& l : body) {
            if (l.kind == GroundProgram::Literal::Choice) conj &= choice_bdd[l.index];
            else if (l.kind == GroundProgram::Literal::Atom) conj &= c.atom[l.index];
            else conj &= ~c.atom[l.index];
            if (conj.is_false()) break;
          }
          f |= conj;
          if (f.is_true()) break;
        }
        if (f.id() != c.atom[a].id()) {
          c.atom[a] = f;
          changed = true;
        }
      }
      if (!cyclic || !changed) break;
    }
  }
  c.evidence = mgr.bdd_true();
  for (auto [a, v] : g.evidence) c.evidence &= v ? c.atom[a] : ~c.atom[a];
  return c;
}

Bdd proof_bdd(const Proof& proof, const std::vector<Bdd>& choice, BddManager& mgr) {
  Bdd c = mgr.bdd_true();
  if (proof.choices) {
    for (int64_t i : *proof.choices) {
      c &= choice.at(size_t(i));
      if (c.is_false()) break;
    }
    return c;
  }
  if (!proof.term) return c;
  for (const auto& x : proof.term->args) {
    if (x.kind == logic::Ast::Kind::Int) {
      c &= choice.at(size_t(x.ival));
    } else if (x.is_compound("n", 1)) {
      Bdd d = mgr.bdd_false();
      for (const auto& f : x.args[0].args) d |= proof_bdd(Proof{nullptr, &f}, choice, mgr);
      c &= ~d;
    } else {
      throw ProbLogError("lineage: unexpected proof element " + logic::format_term(x, logic::OpTable()));
    }
    if (c.is_false()) break;
  }
  return c;
}

}  // namespace strata::prob
