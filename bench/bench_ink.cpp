// The pen-and-ink pipeline on the gremlin (npr/ink.h) at 800x600: 10,000 particles,
// silhouettes, creases, hatching and hidden-line removal by each method (0 rays on the mesh,
// 1 rays on the exact field, 2 surfels), with the time of each stage as counters (ms).
// Run: build/bench/bench_ink --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "blot/blobtree/scene.h"
#include "blot/npr/ink.h"

using namespace blot;

namespace {

void BM_InkGremlin(benchmark::State& state) {
  const blobtree::Scene scene = blobtree::loadScene(std::string(BLOT_SOURCE_DIR) + "/scenes/gremlin.json");
  npr::InkOptions o;
  o.particles = std::size_t(state.range(0));
  o.visibility.method = npr::HiddenLineMethod(state.range(1));
  npr::InkStats s;
  for (auto _ : state) {
    npr::InkDrawing d = npr::drawInk(scene, o);
    s = d.stats;
    benchmark::DoNotOptimize(d.strokes.data());
  }
  state.counters["mesh_ms"] = 1e3 * s.meshSeconds;
  state.counters["particles_ms"] = 1e3 * s.particleSeconds;
  state.counters["silhouettes_ms"] = 1e3 * s.silhouetteSeconds;
  state.counters["creases_ms"] = 1e3 * s.creaseSeconds;
  state.counters["hatching_ms"] = 1e3 * s.hatchSeconds;
  state.counters["visibility_ms"] = 1e3 * s.visibilitySeconds;
  state.counters["strokes"] = double(s.strokes);
}
BENCHMARK(BM_InkGremlin)->Args({10000, 0})->Args({10000, 1})->Args({10000, 2})->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
