// Stroke -> primitive end to end through the Sketcher (sketch/sketcher.h): filter, place,
// fit the variational curve, build the 128^2 template and add the primitive to the tree —
// the budget is 20 ms for a 200-sample stroke. Each iteration draws the stroke a
// different hand jitter (a new seed), so the template cache never answers from memory (the
// curve is stored relative to its own centre, so moving the stroke would not do).
//   BM_StrokeToPrimitive/0: over empty space (no ray casting).
//   BM_StrokeToPrimitive/1: over a sketched model (placement casts rays against the field).
// Run: build/bench/bench_sketcher --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>
#include <random>

#include "blot/blobtree/edit.h"
#include "blot/sketch/sketcher.h"

using namespace blot;

namespace {

// 200 samples of a lobed closed curve 500 px across with +-1.5 px jitter, 8 ms apart.
sketch::SketchStroke makeStroke(double dx, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-1.5, 1.5);
  sketch::SketchStroke s;
  s.action = sketch::Action::Inflate;
  for (int i = 0; i < 200; ++i) {
    double a = 2 * std::numbers::pi * i / 200;
    double r = 250 * (1 + 0.2 * std::sin(3 * a));
    s.points.push_back({640 + dx + r * std::cos(a) + jitter(rng), 400 - r * std::sin(a) + jitter(rng), 8.0 * i});
  }
  return s;
}

void BM_StrokeToPrimitive(benchmark::State& state) {
  const bool overModel = state.range(0) != 0;
  view::View view;
  blobtree::Tree base;
  if (overModel) {
    // The model under the stroke: the dog's body, drawn first.
    blobtree::EditHistory h(base);
    sketch::Sketcher(h, view).apply(makeStroke(-3.3, 1), 0);
  }
  static unsigned seed = 100;  // never repeats, across repetitions too
  std::size_t centres = 0;
  for (auto _ : state) {
    state.PauseTiming();
    blobtree::Tree tree = base;
    blobtree::EditHistory history(tree);
    sketch::Sketcher sketcher(history, view);
    sketch::SketchStroke stroke = makeStroke(overModel ? 60 : 0, ++seed);
    if (overModel) stroke.place = sketch::Placement::Surface;
    state.ResumeTiming();
    sketch::SketchResult r = sketcher.apply(stroke, 1);
    benchmark::DoNotOptimize(r.primitive);
    centres = tree.node(r.primitive).curve[0].size();
  }
  state.counters["curve_points"] = double(centres);
}
BENCHMARK(BM_StrokeToPrimitive)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
