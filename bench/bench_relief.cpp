// Relief regions (blobtree/relief.h, seed 000) built from the bundled examples at the vertex
// counts of seed 000's Table 1, which reports, on a 4-core 3.6 GHz CPU, 2D meshing + height-field
// solve of 19 + 42 ms (butterfly, fig. 7a, 2.2k vertices), 94 + 288 ms (leaf, 10.3k),
// 85 + 356 ms (cat mask, 10.7k) and 75 + 371 ms (butterfly, fig. 5, 14.4k); the target is a
// fifth of those (12, 76, 88, 89 ms) for the whole build here.
//   BM_ReliefBuild    everything a new boundary costs: curve fit and template, factorisation,
//                     the right-hand side from the detail strokes, solve and extension;
//   BM_ReliefResolve  a detail edit (a new f): right-hand side and solve on the kept factor;
//   BM_ReliefMesh     the shell polygonized at resolution 160 (what the person then sees).
// Run: build/bench/bench_relief --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <string>

#include "blot/blobtree/relief.h"
#include "blot/blobtree/scene.h"
#include "blot/polygonize/mesher.h"

namespace {

using namespace blot::blobtree;

const char* const kExamples[] = {"leaf", "butterfly", "cat_mask"};

Node example(int which, int grid) {
  const Scene s = loadScene(std::string(BLOT_SOURCE_DIR) + "/scenes/relief/" + kExamples[which] + ".json");
  Node n = s.tree.node(s.tree.root());
  n.grid = grid;
  return n;
}

void counters(benchmark::State& state, const ReliefSurface& r) {
  state.counters["unknowns"] = double(r.stats().unknowns);
  state.counters["template_ms"] = r.stats().template_ms;
  state.counters["factor_ms"] = r.stats().factor_ms;
  state.counters["rhs_ms"] = r.stats().rhs_ms;
  state.counters["solve_ms"] = r.stats().solve_ms;
}

// Args: example (0 leaf, 1 butterfly, 2 cat mask), grid.
void BM_ReliefBuild(benchmark::State& state) {
  Node n = example(int(state.range(0)), int(state.range(1)));
  std::shared_ptr<const ReliefSurface> r;
  for (auto _ : state) {
    // A new boundary each time (moved by a billionth more than ever before, also across
    // repetitions), so no cache answers.
    state.PauseTiming();
    static double shift = 0;
    shift += 1e-9;
    for (auto& c : n.curve)
      for (auto& p : c) p.x += shift;
    state.ResumeTiming();
    r = ReliefSurface::build(n, true);
    benchmark::DoNotOptimize(r.get());
  }
  counters(state, *r);
  state.SetLabel(kExamples[state.range(0)]);
}
BENCHMARK(BM_ReliefBuild)->Args({1, 96})->Args({0, 224})->Args({2, 160})->Args({1, 192})->Unit(benchmark::kMillisecond);

void BM_ReliefResolve(benchmark::State& state) {
  // The boundary's factorisation, kept in the derived data of the node's tree record (which
  // the copy shares while its boundary stays the same).
  const Node e = example(int(state.range(0)), int(state.range(1)));
  Tree tree;
  tree.put(e);
  Node n = tree.node(e.id);
  ReliefSurface::of(n);
  std::shared_ptr<const ReliefSurface> r;
  for (auto _ : state) {
    n.laplacian += 1e-6;
    r = ReliefSurface::build(n, false);
    benchmark::DoNotOptimize(r.get());
  }
  counters(state, *r);
  state.SetLabel(kExamples[state.range(0)]);
}
BENCHMARK(BM_ReliefResolve)->Args({1, 96})->Args({0, 224})->Args({2, 160})->Args({1, 192})->Unit(benchmark::kMillisecond);

void BM_ReliefMesh(benchmark::State& state) {
  const Scene s = loadScene(std::string(BLOT_SOURCE_DIR) + "/scenes/relief/" + kExamples[state.range(0)] + ".json");
  blot::polygonize::MeshOptions o;
  o.resolution = 160;
  std::size_t tris = 0;
  for (auto _ : state) {
    auto m = blot::polygonize::polygonize(s.tree, o);
    tris = m.triangles.size();
    benchmark::DoNotOptimize(tris);
  }
  state.counters["triangles"] = double(tris);
  state.SetLabel(kExamples[state.range(0)]);
}
BENCHMARK(BM_ReliefMesh)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
