// Benchmarks of strata's knowledge compiler (strata/prob/bdd.hpp, strata/prob/wmc.hpp):
// compile time and WMC time on reachability (two-terminal network reliability) in grids and
// random graphs, a DNF of simple paths, n-queens, and evaluation-only (re-weighting) runs.
// Counters: bdd = BDD nodes of the query, gates = formula nodes, p = the computed value.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "strata/prob/bdd.hpp"
#include "strata/prob/formula.hpp"
#include "strata/prob/wmc.hpp"

using namespace strata::prob;

namespace {

struct Graph {
  int nodes = 0;
  std::vector<std::pair<int, int>> edges;  // undirected; edge i is variable i
};

Graph grid(int n) {
  Graph g;
  g.nodes = n * n;
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      if (c + 1 < n) g.edges.emplace_back(r * n + c, r * n + c + 1);
      if (r + 1 < n) g.edges.emplace_back(r * n + c, (r + 1) * n + c);
    }
  return g;
}

Graph random_graph(int nodes, double p, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::bernoulli_distribution keep(p);
  Graph g;
  g.nodes = nodes;
  for (int u = 0; u < nodes; ++u)
    for (int v = u + 1; v < nodes; ++v)
      if (keep(rng)) g.edges.emplace_back(u, v);
  return g;
}

std::vector<double> edge_probs(size_t n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> d(0.3, 0.9);
  std::vector<double> p(n);
  for (auto& x : p) x = d(rng);
  return p;
}

// reach(t) from s by iterating r_{k+1}(v) = r_k(v) | OR_{(u,v)} (r_k(u) & e_uv), |V|-1 rounds,
// as a formula (what a grounder produces for path/2 after breaking cycles).
Formula::Node reach_formula(Formula& f, const Graph& g, int s, int t) {
  std::vector<Formula::Node> r(g.nodes, Formula::kFalse);
  r[s] = Formula::kTrue;
  std::vector<std::vector<std::pair<int, Var>>> adj(g.nodes);
  for (size_t i = 0; i < g.edges.size(); ++i) {
    adj[g.edges[i].first].emplace_back(g.edges[i].second, static_cast<Var>(i));
    adj[g.edges[i].second].emplace_back(g.edges[i].first, static_cast<Var>(i));
  }
  for (size_t i = 0; i < g.edges.size(); ++i) f.var(static_cast<Var>(i));
  for (int round = 1; round < g.nodes; ++round) {
    std::vector<Formula::Node> next(g.nodes);
    for (int v = 0; v < g.nodes; ++v) {
      std::vector<Formula::Node> alts{r[v]};
      for (auto [u, e] : adj[v]) alts.push_back(f.conj({r[u], f.var(e)}));
      next[v] = f.disj(alts);
    }
    r.swap(next);
  }
  return r[t];
}

// The same reachability computed directly on BDDs, iterated to the fixpoint (detected by
// canonicity: no reach function changed).
Bdd reach_fixpoint(BddManager& m, const Graph& g, int s, int t, int* rounds) {
  std::vector<Bdd> r(g.nodes, m.bdd_false());
  r[s] = m.bdd_true();
  *rounds = 0;
  for (bool changed = true; changed; ++*rounds) {
    changed = false;
    std::vector<Bdd> next = r;
    for (size_t i = 0; i < g.edges.size(); ++i) {
      const auto [a, b] = g.edges[i];
      const Bdd e = m.var(static_cast<Var>(i));
      next[b] |= r[a] & e;
      next[a] |= r[b] & e;
    }
    for (int v = 0; v < g.nodes; ++v)
      if (!(next[v] == r[v])) changed = true;
    r.swap(next);
  }
  return r[t];
}

// Disjunction over all simple s-t paths of the conjunction of their edges.
Formula::Node paths_dnf(Formula& f, const Graph& g, int s, int t) {
  std::vector<std::vector<std::pair<int, Var>>> adj(g.nodes);
  for (size_t i = 0; i < g.edges.size(); ++i) {
    adj[g.edges[i].first].emplace_back(g.edges[i].second, static_cast<Var>(i));
    adj[g.edges[i].second].emplace_back(g.edges[i].first, static_cast<Var>(i));
  }
  std::vector<Formula::Node> paths, edges;
  std::vector<uint8_t> on(g.nodes, 0);
  struct Item {
    int v;
    size_t next;
  };
  std::vector<Item> stack{{s, 0}};
  on[s] = 1;
  while (!stack.empty()) {
    Item& it = stack.back();
    if (it.v == t) {
      paths.push_back(f.conj(edges));
      on[it.v] = 0;
      stack.pop_back();
      if (!edges.empty()) edges.pop_back();
      continue;
    }
    if (it.next == adj[it.v].size()) {
      on[it.v] = 0;
      stack.pop_back();
      if (!edges.empty()) edges.pop_back();
      continue;
    }
    const auto [u, e] = adj[it.v][it.next++];
    if (on[u]) continue;
    on[u] = 1;
    edges.push_back(f.var(e));
    stack.push_back({u, 0});
  }
  return f.disj(paths);
}

Formula::Node queens_formula(Formula& f, int n) {
  auto x = [n](int r, int c) { return static_cast<Var>(r * n + c); };
  std::vector<Formula::Node> cs;
  for (int r = 0; r < n; ++r) {
    std::vector<Var> row;
    for (int c = 0; c < n; ++c) row.push_back(x(r, c));
    cs.push_back(f.exactly_one(row));
  }
  for (int c = 0; c < n; ++c) {
    std::vector<Var> col;
    for (int r = 0; r < n; ++r) col.push_back(x(r, c));
    cs.push_back(f.at_most_one(col));
  }
  for (int d = -(n - 1); d <= n - 1; ++d) {
    std::vector<Var> a, b;
    for (int r = 0; r < n; ++r) {
      if (r + d >= 0 && r + d < n) a.push_back(x(r, r + d));
      if (n - 1 - r + d >= 0 && n - 1 - r + d < n) b.push_back(x(r, n - 1 - r + d));
    }
    if (a.size() > 1) cs.push_back(f.at_most_one(a));
    if (b.size() > 1) cs.push_back(f.at_most_one(b));
  }
  // Row by row, each row with its constraints, keeps the intermediate BDDs small.
  Formula::Node all = Formula::kTrue;
  for (auto c : cs) all = f.conj({all, c});
  return all;
}

struct CountSemiring {
  using value_type = double;
  double zero() const { return 0; }
  double one() const { return 1; }
  double plus(double a, double b) const { return a + b; }
  double times(double a, double b) const { return a * b; }
  bool is_zero(double a) const { return a == 0; }
  bool is_one(double a) const { return a == 1; }
};

// Order settings of the compile benchmarks: 0 natural, 1 dfs, 2 force, 3 force + sifting
// during the build (BddOptions::auto_reorder).
OrderHeuristic heuristic(int64_t k) {
  return k == 0 ? OrderHeuristic::Natural : k == 1 ? OrderHeuristic::Dfs : OrderHeuristic::Force;
}
const char* heuristic_name(int64_t k) {
  return k == 0 ? "natural" : k == 1 ? "dfs" : k == 2 ? "force" : "force+sift";
}
BddOptions options_for(const Formula& f, Formula::Node q, int64_t k) {
  BddOptions o;
  o.order = variable_order(f, {q}, heuristic(k));
  o.auto_reorder = k == 3;
  return o;
}

// --- benchmarks ------------------------------------------------------------------------------

// Grid reachability corner to corner: formula -> order -> BDD -> circuit -> one evaluation.
// Arg 0: grid side; arg 1: order heuristic (0 natural, 1 dfs, 2 force).
void BM_GridReachCompile(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Graph g = grid(n);
  const auto p = edge_probs(g.edges.size(), 1);
  size_t nodes = 0, gates = 0;
  double prob = 0;
  for (auto _ : state) {
    Formula f;
    const auto q = reach_formula(f, g, 0, g.nodes - 1);
    BddManager m(f.num_vars(), options_for(f, q, state.range(1)));
    const Bdd b = m.build(f, q);
    const WmcCircuit c(b);
    prob = c.evaluate(probability_weights(p))[0];
    nodes = b.node_count();
    gates = f.size();
  }
  state.SetLabel(heuristic_name(state.range(1)));
  state.counters["bdd"] = static_cast<double>(nodes);
  state.counters["gates"] = static_cast<double>(gates);
  state.counters["p"] = prob;
}
BENCHMARK(BM_GridReachCompile)->ArgsProduct({{3, 4}, {0, 1, 2, 3}})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GridReachCompile)->Args({5, 2})->Unit(benchmark::kMillisecond)->Iterations(2);

// The same query computed by BDD operations to the fixpoint (no formula).
void BM_GridReachFixpoint(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Graph g = grid(n);
  // Row-major edge numbering interleaves horizontal and vertical edges: a good grid order.
  size_t nodes = 0;
  int rounds = 0;
  for (auto _ : state) {
    BddManager m(static_cast<uint32_t>(g.edges.size()));
    const Bdd b = reach_fixpoint(m, g, 0, g.nodes - 1, &rounds);
    nodes = b.node_count();
  }
  state.counters["bdd"] = static_cast<double>(nodes);
  state.counters["rounds"] = rounds;
}
BENCHMARK(BM_GridReachFixpoint)->DenseRange(3, 4)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GridReachFixpoint)->Arg(5)->Unit(benchmark::kMillisecond)->Iterations(2);

// DNF of all simple corner-to-corner paths (184 paths in 4x4, 8512 in 5x5).
void BM_GridPathsDnf(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Graph g = grid(n);
  const auto p = edge_probs(g.edges.size(), 1);
  size_t nodes = 0, gates = 0;
  double prob = 0;
  for (auto _ : state) {
    Formula f;
    const auto q = paths_dnf(f, g, 0, g.nodes - 1);
    BddManager m(f.num_vars(), options_for(f, q, state.range(1)));
    const Bdd b = m.build(f, q);
    prob = wmc(b, probability_weights(p));
    nodes = b.node_count();
    gates = f.size();
  }
  state.SetLabel(heuristic_name(state.range(1)));
  state.counters["bdd"] = static_cast<double>(nodes);
  state.counters["gates"] = static_cast<double>(gates);
  state.counters["p"] = prob;
}
BENCHMARK(BM_GridPathsDnf)->ArgsProduct({{3, 4}, {0, 1, 2, 3}})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GridPathsDnf)->ArgsProduct({{5}, {0, 3}})->Unit(benchmark::kMillisecond)->Iterations(2);

// Reachability between nodes 0 and n-1 of a random graph G(n, 0.3).
void BM_RandomGraphReach(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Graph g = random_graph(n, 0.3, 42 + static_cast<uint64_t>(n));
  const auto p = edge_probs(g.edges.size(), 2);
  size_t nodes = 0;
  double prob = 0;
  for (auto _ : state) {
    Formula f;
    const auto q = reach_formula(f, g, 0, n - 1);
    BddManager m(f.num_vars(), options_for(f, q, state.range(1)));
    const Bdd b = m.build(f, q);
    prob = wmc(b, probability_weights(p));
    nodes = b.node_count();
  }
  state.SetLabel(heuristic_name(state.range(1)));
  state.counters["edges"] = static_cast<double>(g.edges.size());
  state.counters["bdd"] = static_cast<double>(nodes);
  state.counters["p"] = prob;
}
BENCHMARK(BM_RandomGraphReach)->ArgsProduct({{10, 14}, {0, 1, 2, 3}})->Unit(benchmark::kMillisecond);

// One explicit reorder() after the build (timed alone): shrinks the circuit that is then
// evaluated many times. Arg 0: 0 = grid reach formula, 1 = grid path DNF (dfs order); arg 1:
// grid side.
void BM_ReorderAfterBuild(benchmark::State& state) {
  const int n = static_cast<int>(state.range(1));
  const Graph g = grid(n);
  size_t before = 0, after = 0;
  for (auto _ : state) {
    state.PauseTiming();
    Formula f;
    const auto q = state.range(0) == 0 ? reach_formula(f, g, 0, g.nodes - 1) : paths_dnf(f, g, 0, g.nodes - 1);
    BddManager m(f.num_vars(), BddOptions{.order = variable_order(
                                              f, {q}, state.range(0) == 0 ? OrderHeuristic::Force : OrderHeuristic::Dfs)});
    const Bdd b = m.build(f, q);
    before = b.node_count();
    state.ResumeTiming();
    m.reorder();
    after = b.node_count();
  }
  state.SetLabel(state.range(0) == 0 ? "reach/force" : "paths/dfs");
  state.counters["before"] = static_cast<double>(before);
  state.counters["after"] = static_cast<double>(after);
}
BENCHMARK(BM_ReorderAfterBuild)->Args({0, 4})->Args({0, 5})->Args({1, 4})->Unit(benchmark::kMillisecond);

// n-queens: compile the constraints, count the solutions by WMC in the counting semiring.
void BM_Queens(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  size_t nodes = 0;
  double solutions = 0;
  for (auto _ : state) {
    Formula f;
    const auto q = queens_formula(f, n);
    BddManager m(f.num_vars());
    const Bdd b = m.build(f, q);
    const size_t nv = f.num_vars();
    solutions = wmc(b, LiteralWeights<CountSemiring>(std::vector<double>(nv, 1), std::vector<double>(nv, 1)));
    nodes = b.node_count();
  }
  state.counters["bdd"] = static_cast<double>(nodes);
  state.counters["solutions"] = solutions;
}
BENCHMARK(BM_Queens)->DenseRange(6, 8)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Queens)->Arg(9)->Unit(benchmark::kMillisecond)->Iterations(3);

// Evaluation only: the circuit is compiled once, each iteration evaluates new weights.
void BM_GridWmcOnly(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Graph g = grid(n);
  Formula f;
  const auto q = reach_formula(f, g, 0, g.nodes - 1);
  BddManager m(f.num_vars(), BddOptions{.order = variable_order(f, {q}, OrderHeuristic::Force)});
  const WmcCircuit c(m.build(f, q));
  std::vector<LiteralWeights<ProbabilitySemiring>> ws;
  for (uint64_t s = 0; s < 16; ++s) ws.push_back(probability_weights(edge_probs(g.edges.size(), s)));
  size_t i = 0;
  double sum = 0;
  for (auto _ : state) {
    sum += c.evaluate(ws[i++ % ws.size()])[0];
    benchmark::DoNotOptimize(sum);
  }
  state.counters["bdd"] = static_cast<double>(c.size());
  state.counters["nodes/s"] = benchmark::Counter(static_cast<double>(c.size()), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_GridWmcOnly)->DenseRange(4, 5);

// Evaluation only in the log semiring (log-sum-exp per node) and the gradient pass.
void BM_GridWmcLogAndGradient(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Graph g = grid(n);
  Formula f;
  const auto q = reach_formula(f, g, 0, g.nodes - 1);
  BddManager m(f.num_vars(), BddOptions{.order = variable_order(f, {q}, OrderHeuristic::Force)});
  const WmcCircuit c(m.build(f, q));
  const auto p = edge_probs(g.edges.size(), 3);
  const auto lw = log_probability_weights(p);
  const auto pw = probability_weights(p);
  double sum = 0;
  for (auto _ : state) {
    if (state.range(1) == 0) sum += c.evaluate(lw)[0];
    else sum += c.gradient(pw).d_prob(0);
    benchmark::DoNotOptimize(sum);
  }
  state.SetLabel(state.range(1) == 0 ? "log" : "gradient");
  state.counters["bdd"] = static_cast<double>(c.size());
}
BENCHMARK(BM_GridWmcLogAndGradient)->ArgsProduct({{4, 5}, {0, 1}});

// End to end for the 4x4 grid query as the ProbLog pipeline sees it: build the formula,
// order, compile, snapshot, evaluate.
void BM_Grid4x4EndToEnd(benchmark::State& state) {
  const Graph g = grid(4);
  const auto p = edge_probs(g.edges.size(), 1);
  double prob = 0;
  for (auto _ : state) {
    Formula f;
    const auto q = reach_formula(f, g, 0, g.nodes - 1);
    BddManager m(f.num_vars(), BddOptions{.order = variable_order(f, {q}, OrderHeuristic::Force)});
    prob = WmcCircuit(m.build(f, q)).evaluate(probability_weights(p))[0];
    benchmark::DoNotOptimize(prob);
  }
  state.counters["p"] = prob;
}
BENCHMARK(BM_Grid4x4EndToEnd)->Unit(benchmark::kMicrosecond);

// Deep BDDs: a 10,000-variable parity and its WMC.
void BM_Parity10k(benchmark::State& state) {
  const unsigned n = 10000;
  double prob = 0;
  for (auto _ : state) {
    BddManager m(n);
    Bdd parity = m.bdd_false();
    for (Var v = n; v-- > 0;) parity = m.var(v) ^ parity;
    prob = wmc(parity, probability_weights(std::vector<double>(n, 0.3)));
    benchmark::DoNotOptimize(prob);
  }
  state.counters["p"] = prob;
}
BENCHMARK(BM_Parity10k)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
