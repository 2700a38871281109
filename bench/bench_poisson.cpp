// The relief regions' Poisson solve (blobtree/poisson2d.h) on a disc, at the unknown counts of
// seed 000's Table 1 (2k to 14k vertices): factorisation (once per region) and a re-solve
// (each change of f). Seed 000 reports 42-371 ms for its height-field solve on 4 cores.
// Run: build/bench/bench_poisson --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cmath>

#include "blot/blobtree/poisson2d.h"

namespace {

std::vector<char> discMask(int n) {
  std::vector<char> m(std::size_t(n) * std::size_t(n), 0);
  const double c = (n - 1) / 2.0, R = 0.45 * (n - 1);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) m[std::size_t(j * n + i)] = std::hypot(i - c, j - c) < R;
  return m;
}

// n nodes per side: a disc of about 0.64 n² unknowns (n = 56: 2k, 150: 14k).
void BM_PoissonFactor(benchmark::State& state) {
  const int n = int(state.range(0));
  const std::vector<char> mask = discMask(n);
  std::size_t unknowns = 0;
  for (auto _ : state) {
    blot::blobtree::PoissonGrid g(n, n, 1.0 / n, mask);
    unknowns = g.unknowns();
    benchmark::DoNotOptimize(&g);
  }
  state.counters["unknowns"] = double(unknowns);
}
BENCHMARK(BM_PoissonFactor)->Arg(56)->Arg(110)->Arg(150)->Unit(benchmark::kMillisecond);

void BM_PoissonResolve(benchmark::State& state) {
  const int n = int(state.range(0));
  const blot::blobtree::PoissonGrid g(n, n, 1.0 / n, discMask(n));
  const std::vector<double> f(std::size_t(n) * std::size_t(n), -4.0), bc(f.size(), 0.0);
  for (auto _ : state) benchmark::DoNotOptimize(g.solve(f, bc).data());
  state.counters["unknowns"] = double(g.unknowns());
}
BENCHMARK(BM_PoissonResolve)->Arg(56)->Arg(110)->Arg(150)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
