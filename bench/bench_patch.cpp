// Patches from 3D strokes (sketch/patch_fit.h, seed 001). Target: a refit after each new
// stroke of a group in at most 30 ms for 20 strokes of 200 samples, so the modeler can refit
// live.
//   BM_PatchFit/strokes:N   the fit of N strokes of 200 samples each (iso-curves and free
//                           curves over a curved leaf-like surface), from scratch: principal
//                           plane, adaptive network, parameter correction; counters: spans,
//                           max_error (fraction of the size);
//   BM_PatchField           building the shell's field object (guess and occupancy grids,
//                           bounds, Lipschitz) for the fitted patch;
//   BM_PatchMesh            the shell polygonized at resolution 128.
// Run: build/bench/bench_patch --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "blot/blobtree/patch.h"
#include "blot/polygonize/mesher.h"
#include "blot/sketch/patch_fit.h"
#include "patch_primitive.h"

namespace {

using namespace blot::blobtree;

// A curved surface (a leaf cupped along its midrib and bent along its length) and strokes on
// it: alternately across, along, and wavy, each of 200 points.
std::vector<std::vector<Vec3>> leafStrokes(int count) {
  auto S = [](double u, double v) {
    return Vec3{u, v, 0.35 * v * v - 0.25 * u * u + 0.1 * std::sin(2 * u)};
  };
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> at(-0.8, 0.8), ph(0, 6.28);
  std::vector<std::vector<Vec3>> out;
  for (int k = 0; k < count; ++k) {
    const double a = at(rng), phase = ph(rng);
    std::vector<Vec3> st;
    for (int i = 0; i < 200; ++i) {
      const double t = -1 + 2.0 * i / 199;
      const int kind = k % 3;
      st.push_back(kind == 0 ? S(1.5 * t, a) : kind == 1 ? S(1.5 * a, t) : S(1.5 * t, 0.6 * std::sin(2 * t + phase)));
    }
    out.push_back(std::move(st));
  }
  return out;
}

void BM_PatchFit(benchmark::State& state) {
  const auto strokes = leafStrokes(int(state.range(0)));
  blot::sketch::PatchFitOptions o;
  o.trimGrowth = 0.1;
  o.border = 0.15;
  std::optional<blot::sketch::PatchFit> fit;
  for (auto _ : state) {
    fit = blot::sketch::fitPatch(strokes, o);
    benchmark::DoNotOptimize(fit);
  }
  state.counters["spans"] = fit ? double(fit->spansU * fit->spansV) : 0.0;
  state.counters["max_error"] = fit ? fit->maxError / 3.6 : 0.0;
}
BENCHMARK(BM_PatchFit)->ArgName("strokes")->Arg(5)->Arg(20)->Unit(benchmark::kMillisecond)->UseRealTime();

Node fittedLeaf() {
  blot::sketch::PatchFitOptions o;
  o.trimGrowth = 0.1;
  o.border = 0.15;
  Node n = blot::sketch::patchNode(*blot::sketch::fitPatch(leafStrokes(20), o), 0.04, 0.1);
  n.id = 1;
  return n;
}

void BM_PatchField(benchmark::State& state) {
  const Node n = fittedLeaf();
  for (auto _ : state) benchmark::DoNotOptimize(detail::PatchPrimitive(n));
}
BENCHMARK(BM_PatchField)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_PatchMesh(benchmark::State& state) {
  Tree t;
  t.put(fittedLeaf());
  t.setRoot(1);
  t.relink();
  blot::polygonize::MeshOptions o;
  o.resolution = 128;
  std::size_t tris = 0;
  for (auto _ : state) {
    // A fresh copy of the tree each time, so the field is built again as after a refit.
    Tree fresh;
    Node n = t.node(1);
    n.derived = {};
    fresh.put(n);
    fresh.setRoot(1);
    fresh.relink();
    tris = blot::polygonize::polygonize(fresh, o).triangleCount();
  }
  state.counters["triangles"] = double(tris);
}
BENCHMARK(BM_PatchMesh)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
