// The pen-and-ink pipeline on the gremlin (npr/ink.h): 10,000 particles, silhouettes, creases,
// and ray-cast hidden-line removal at 800x600, with the time of each stage as counters (ms).
// and hatching. (Stipples are not built yet.)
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
BENCHMARK(BM_InkGremlin)->Arg(10000)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
