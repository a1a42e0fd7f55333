// The paper's metrics.
#include "strata/domain/metrics.hpp"

#include <algorithm>
#include <cctype>
#include <functional>
#include <memory>
#include <mutex>
#include <set>
#include <unordered_map>

#include "strata/domain/planner.hpp"
#include "strata/domain/program.hpp"
#include "strata/logic/parser.hpp"
#include "strata/logic/writer.hpp"

namespace strata::domain {

namespace {

const logic::Ast& head_of(const logic::Ast& clause) {
  return clause.is_compound(":-", 2) ? clause.args[0] : clause;
}

void flatten_body(const logic::Ast& b, std::vector<logic::Ast>& out) {
  if (b.is_compound(",", 2)) {
    flatten_body(b.args[0], out);
    flatten_body(b.args[1], out);
  } else {
    out.push_back(b);
  }
}

// A variable bijection between two clauses, extended as terms are matched.
struct Bijection {
  std::map<std::string, std::string> ab, ba;
};

bool match_term(const logic::Ast& a, const logic::Ast& b, Bijection& m) {
  using K = logic::Ast::Kind;
  if (a.kind != b.kind) return false;
  switch (a.kind) {
    case K::Var: {
      auto ia = m.ab.find(a.name);
      auto ib = m.ba.find(b.name);
      if (ia == m.ab.end() && ib == m.ba.end()) {
        m.ab[a.name] = b.name;
        m.ba[b.name] = a.name;
        return true;
      }
      return ia != m.ab.end() && ib != m.ba.end() && ia->second == b.name && ib->second == a.name;
    }
    case K::Int:
      return a.ival == b.ival;
    case K::Float:
      return a.fval == b.fval;
    default:
      break;
  }
  if (a.name != b.name || a.args.size() != b.args.size() || bool(a.tail) != bool(b.tail)) return false;
  for (size_t i = 0; i < a.args.size(); ++i)
    if (!match_term(a.args[i], b.args[i], m)) return false;
  return !a.tail || match_term(*a.tail, *b.tail, m);
}

bool match_body(const std::vector<logic::Ast>& a, const std::vector<logic::Ast>& b, size_t i,
                std::vector<bool>& used, const Bijection& m) {
  if (i == a.size()) return true;
  for (size_t j = 0; j < b.size(); ++j) {
    if (used[j]) continue;
    Bijection m2 = m;
    if (!match_term(a[i], b[j], m2)) continue;
    used[j] = true;
    if (match_body(a, b, i + 1, used, m2)) return true;
    used[j] = false;
  }
  return false;
}

// Equal up to variable renaming and the order of body literals.
bool same_clause(const logic::Ast& a, const logic::Ast& b) {
  std::vector<logic::Ast> ba, bb;
  if (a.is_compound(":-", 2)) flatten_body(a.args[1], ba);
  if (b.is_compound(":-", 2)) flatten_body(b.args[1], bb);
  if (ba.size() != bb.size()) return false;
  Bijection m;
  if (!match_term(head_of(a), head_of(b), m)) return false;
  std::vector<bool> used(bb.size(), false);
  return match_body(ba, bb, 0, used, m);
}

const std::string& pred_name(const logic::Ast& clause) { return head_of(clause).name; }

}  // namespace

std::vector<std::string> clauses_of(std::string_view program, const std::string& pred) {
  logic::OpTable ops;
  std::vector<std::string> out;
  for (const auto& rc : logic::parse_program(program, "rules.pl", ops)) {
    if (rc.term.is_compound(":-", 1)) continue;  // directive
    if (pred_name(rc.term) == pred) out.push_back(logic::format_term(rc.term, ops) + ".");
  }
  return out;
}

std::vector<std::string> auxiliary_clauses(const World& world) {
  logic::OpTable ops;
  std::vector<std::string> out;
  for (const auto& rc : logic::parse_program(world.h_gt, "h_gt.pl", ops)) {
    if (rc.term.is_compound(":-", 1)) continue;
    const std::string& p = pred_name(rc.term);
    if (std::none_of(world.stages.begin(), world.stages.end(), [&](const Stage& st) { return st.target == p; }))
      out.push_back(logic::format_term(rc.term, ops) + ".");
  }
  return out;
}

std::string combine_rules(const World& world, const std::map<std::string, std::vector<std::string>>& learned) {
  std::string s;
  bool ground_truth = false;
  for (const Stage& st : world.stages) {
    auto it = learned.find(st.target);
    if (it != learned.end()) {
      for (const auto& c : it->second) s += c + "\n";
      for (const auto& c : st.inject) s += c + "\n";
    } else {
      for (const auto& c : clauses_of(world.h_gt, st.target)) s += c + "\n";
      ground_truth = true;
    }
  }
  if (ground_truth)
    for (const auto& c : auxiliary_clauses(world)) s += c + "\n";
  return s;
}

bool goal_satisfaction(const World& world, const Task& task, std::string_view rules) {
  Planner p(world, task, rules);
  auto plan = p.first();
  if (!plan) return false;
  Simulator sim(world, task);
  return sim.execute(plan->actions).goal;
}

namespace {

struct QuerySet {
  std::vector<std::string> queries;
};

// Every ground query of the task (task.json "rule_match"), for the targets of the stage list.
std::vector<std::string> ground_queries(const World& world, const Task& task) {
  std::vector<std::string> q;
  std::vector<std::string> objects;
  for (int id : task.blocks) objects.push_back(world.catalogue.at(id).constant);
  auto has = [&](const std::string& t) {
    for (const auto& s : world.stages)
      if (s.target == t) return true;
    return false;
  };
  auto domain = [&](const std::string& d) -> const std::vector<std::string>& {
    return d == "objects" ? objects : d == "places" ? world.sites : world.levels;
  };
  // Every list of 1..max distinct elements of pool, depth first (a list before its extensions).
  std::function<void(const std::vector<std::string>&, size_t, std::vector<std::string>&, std::vector<bool>&,
                     const std::function<void(const std::vector<std::string>&)>&)>
      tuples = [&](const std::vector<std::string>& pool, size_t max, std::vector<std::string>& cur,
                   std::vector<bool>& used, const std::function<void(const std::vector<std::string>&)>& f) {
        if (!cur.empty()) f(cur);
        if (cur.size() == max) return;
        for (size_t i = 0; i < pool.size(); ++i) {
          if (used[i]) continue;
          used[i] = true;
          cur.push_back(pool[i]);
          tuples(pool, max, cur, used, f);
          cur.pop_back();
          used[i] = false;
        }
      };
  for (const world::QueryTemplate& t : world.spec.rule_match) {
    if (!has(t.target)) continue;
    std::vector<std::pair<std::string, std::string>> values;
    // Variable by variable, the first outermost.
    std::function<void(size_t)> bind = [&](size_t i) {
      if (i == t.vars.size()) {
        q.push_back(world::fill_template(t.atom, values));
        return;
      }
      const world::QueryTemplate::Var& v = t.vars[i];
      const auto& pool = domain(v.domain);
      if (v.max_length == 0) {
        for (const std::string& x : pool) {
          values.push_back({v.name, x});
          bind(i + 1);
          values.pop_back();
        }
        return;
      }
      std::vector<std::string> cur;
      std::vector<bool> used(pool.size(), false);
      tuples(pool, v.max_length, cur, used, [&](const std::vector<std::string>& l) {
        values.push_back({v.name, prolog_list(l)});
        bind(i + 1);
        values.pop_back();
      });
    };
    bind(0);
  }
  return q;
}

std::vector<bool> truth(const World& world, const Task& task, std::string_view rules,
                        const std::vector<std::string>& queries) {
  TaskProgram p(world, task, rules, 200'000);
  std::vector<bool> out;
  out.reserve(queries.size());
  for (const auto& q : queries) out.push_back(p.holds(q));
  return out;
}

}  // namespace

RuleMatch rule_match(const World& world, const Task& task, std::string_view rules) {
  static std::mutex mu;
  static std::unordered_map<std::string, std::shared_ptr<std::pair<std::vector<std::string>, std::vector<bool>>>> gt_cache;
  // The queries depend on the stage list's targets as well as on the task and the programs.
  std::string key = task_facts(task, world) + "\n" + world.h_gt + world.bk;
  for (const Stage& st : world.stages) key += "\n% stage " + st.target;
  std::shared_ptr<std::pair<std::vector<std::string>, std::vector<bool>>> ref;
  {
    std::lock_guard<std::mutex> lock(mu);
    auto it = gt_cache.find(key);
    if (it != gt_cache.end()) ref = it->second;
  }
  if (!ref) {
    auto qs = ground_queries(world, task);
    auto t = truth(world, task, world.h_gt, qs);
    ref = std::make_shared<std::pair<std::vector<std::string>, std::vector<bool>>>(std::move(qs), std::move(t));
    std::lock_guard<std::mutex> lock(mu);
    gt_cache.emplace(key, ref);
  }
  RuleMatch m;
  auto mine = truth(world, task, rules, ref->first);
  m.queries = mine.size();
  for (size_t i = 0; i < mine.size(); ++i)
    if (mine[i] != ref->second[i]) {
      if (m.mismatches++ == 0) m.example = ref->first[i] + (ref->second[i] ? " (true under H_GT)" : " (false under H_GT)");
    }
  m.equal = m.mismatches == 0;
  return m;
}

namespace {

// The clauses of `preds` in a program, and the names of the other predicates it defines.
struct Defined {
  std::vector<logic::Ast> clauses;
  std::map<std::string, size_t> others;  ///< name -> arity
};

Defined read_defined(std::string_view text, const std::vector<std::string>& preds, logic::OpTable& ops) {
  Defined d;
  for (auto& rc : logic::parse_program(text, "rules.pl", ops)) {
    if (rc.term.is_compound(":-", 1)) continue;
    const logic::Ast& h = head_of(rc.term);
    if (std::find(preds.begin(), preds.end(), h.name) == preds.end()) {
      d.others[h.name] = h.args.size();
      continue;
    }
    d.clauses.push_back(std::move(rc.term));
  }
  return d;
}

bool same_clause_sets(const std::vector<logic::Ast>& a, const std::vector<logic::Ast>& b) {
  if (a.size() != b.size()) return false;
  std::vector<bool> used(b.size(), false);
  for (const auto& c : a) {
    bool found = false;
    for (size_t j = 0; j < b.size() && !found; ++j)
      if (!used[j] && same_clause(c, b[j])) used[j] = found = true;
    if (!found) return false;
  }
  return true;
}

}  // namespace

std::string rename_predicate(std::string_view text, const std::string& from, const std::string& to) {
  auto word = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; };
  std::string r;
  for (size_t i = 0; i < text.size();) {
    const size_t end = i + from.size();
    if ((i == 0 || !word(text[i - 1])) && text.compare(i, from.size(), from) == 0 &&
        (end == text.size() || !word(text[end]))) {
      r += to;
      i = end;
    } else {
      r += text[i++];
    }
  }
  return r;
}

bool syntactic_match(std::string_view learned, std::string_view reference, const std::vector<std::string>& preds) {
  logic::OpTable ops;
  Defined a = read_defined(learned, preds, ops), b = read_defined(reference, preds, ops);
  if (same_clause_sets(a.clauses, b.clauses)) return true;
  // An invented predicate (named <target>_inv1 by the staged learner) may be the reference's
  // auxiliary predicate under another name: try each of the reference's of its arity.
  for (const auto& [inv, arity] : a.others) {
    if (inv.size() < 5 || inv.compare(inv.size() - 5, 5, "_inv1") != 0) continue;
    for (const auto& [aux, aux_arity] : b.others) {
      if (aux_arity != arity) continue;
      std::vector<std::string> with = preds;
      with.push_back(aux);
      Defined a2 = read_defined(rename_predicate(learned, inv, aux), with, ops);
      Defined b2 = read_defined(reference, with, ops);
      if (same_clause_sets(a2.clauses, b2.clauses)) return true;
    }
  }
  return false;
}

}  // namespace strata::domain
