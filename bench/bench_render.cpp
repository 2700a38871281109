// Ray-tracing throughput and render times (render/renderer.h) on the gremlin scene.
//   BM_PrimaryRays:       one primary ray per pixel at 1024x1024 on the gremlin mesh
//                         (resolution 256), 4x4 packets, 2 threads; items = rays.
//   BM_PrimaryShadowRays: the same plus one shadow ray per hit; items = all rays.
//   BM_Render/<exact>:    a full shaded render (shadows, 8 AO rays per pixel) at 320x240,
//                         mesh (0) and exact field (1), for their ratio; counter rays: all
//                         rays (primary, shadow, AO) per second; samples_per_ray: the exact
//                         path's field samples per ray.
// Run: build/bench/bench_render --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <memory>

#include "blot/blobtree/scene.h"
#include "blot/render/renderer.h"

using namespace blot;

namespace {

const blobtree::Scene& gremlin() {
  static const blobtree::Scene s = blobtree::loadScene(std::string(BLOT_SOURCE_DIR) + "/scenes/gremlin.json");
  return s;
}

render::Renderer& meshRenderer() {
  static std::unique_ptr<render::Renderer> r = [] {
    render::RenderOptions o;
    o.meshResolution = 256;
    return std::make_unique<render::Renderer>(gremlin().tree, o);
  }();
  return *r;
}

view::View view(int w, int h) {
  view::View v;
  v.width = w, v.height = h;
  v.camera = gremlin().camera;
  return v;
}

void BM_PrimaryRays(benchmark::State& state) {
  render::Renderer& r = meshRenderer();
  const view::View v = view(1024, 1024);
  std::uint64_t hits = 0;
  for (auto _ : state) hits = r.castRays(v);
  state.SetItemsProcessed(state.iterations() * 1024 * 1024);
  state.counters["hit_fraction"] = double(hits) / (1024.0 * 1024.0);
  state.counters["triangles"] = double(r.triangleCount());
}
BENCHMARK(BM_PrimaryRays)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_PrimaryShadowRays(benchmark::State& state) {
  render::Renderer& r = meshRenderer();
  const view::View v = view(1024, 1024);
  const render::Vec3 light{-0.5, 0.7, 0.5};
  std::uint64_t shadows = 0;
  for (auto _ : state) r.castRays(v, &light, &shadows);
  state.SetItemsProcessed(state.iterations() * std::int64_t(1024 * 1024 + shadows));
  state.counters["shadow_rays"] = double(shadows);
}
BENCHMARK(BM_PrimaryShadowRays)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Render(benchmark::State& state) {
  render::RenderOptions o;
  o.width = 320, o.height = 240;
  o.exact = state.range(0) != 0;
  o.meshResolution = 256;
  render::Renderer r(gremlin().tree, o);
  const auto lights = render::defaultLights(gremlin().camera);
  for (auto _ : state) benchmark::DoNotOptimize(r.render(view(320, 240), lights));
  state.counters["build_s"] = r.stats().buildSeconds;
  // Primary, shadow and ambient-occlusion rays together, per second of rendering.
  const auto& st = r.stats();
  state.counters["rays"] = benchmark::Counter(double(st.primaryRays + st.shadowRays + st.aoRays), benchmark::Counter::kIsRate);
  // Exact path: field samples (march steps, bisection, normals) per ray traced.
  if (o.exact) state.counters["samples_per_ray"] = double(st.fieldSamples) / double(st.primaryRays + st.shadowRays + st.aoRays);
}
BENCHMARK(BM_Render)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
