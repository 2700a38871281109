// Witkin-Heckbert surface particles (npr/particles.h) on the gremlin scene, 2 threads.
//   BM_Particles/<target>: sampleSurface with the default 60 steps; items = particles
//                          returned; counters: the seeding time (lines and initial
//                          particles), fissions and deaths.
// Run: build/bench/bench_particles --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <string>

#include "blot/blobtree/scene.h"
#include "blot/npr/field.h"
#include "blot/npr/particles.h"

using namespace blot;

namespace {

const blobtree::Scene& gremlin() {
  static const blobtree::Scene s = blobtree::loadScene(std::string(BLOT_SOURCE_DIR) + "/scenes/gremlin.json");
  return s;
}

void BM_Particles(benchmark::State& state) {
  tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 2);
  const npr::Field field(gremlin().tree);
  npr::ParticleOptions o;
  o.target = std::size_t(state.range(0));
  npr::ParticleStats st;
  std::size_t n = 0;
  for (auto _ : state) n = npr::sampleSurface(field, o, &st).size();
  state.SetItemsProcessed(state.iterations() * std::int64_t(n));
  state.counters["particles"] = double(n);
  state.counters["seed_s"] = st.seedSeconds;
  state.counters["fissions"] = double(st.fissions);
  state.counters["deaths"] = double(st.deaths);
}
BENCHMARK(BM_Particles)->Arg(2000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
