// The sketch chain of ALGORITHMS.md §2.1-2.2 on one 200-sample jittered closed stroke: stroke
// filtering, the variational curve fit, the 128^2 template, and all three in a row (the
// issue's budget for stroke -> primitive is 20 ms, so the chain should stay near 15 ms).
// Run: build/bench/bench_sketch --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

#include "blot/blobtree/template2d.h"
#include "blot/sketch/stroke.h"

using namespace blot;

namespace {

// 200 window-pixel samples (y down) of a lobed closed curve `size` px across,
// r(a) = size / 2 (1 + 0.2 sin 3a), drawn counter-clockwise on screen with uniform +-1.5 px
// jitter (std::mt19937 seed 7) and 8 ms between samples, as a mouse would give. The filter
// resamples at 2.5% of the diagonal clamped to 10 px: 300 px gives ~105 points (210 RBF
// centres), 600 px ~200 points (~400 centres, every raw sample's worth).
std::vector<sketch::StrokeSample> makeStroke(double size) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(-1.5, 1.5);
  std::vector<sketch::StrokeSample> out;
  for (int i = 0; i < 200; ++i) {
    double a = 2 * std::numbers::pi * i / 200;
    double r = 0.5 * size * (1 + 0.2 * std::sin(3 * a));
    double x = 400 + r * std::cos(a) + jitter(rng);
    double y = 300 - r * std::sin(a) + jitter(rng);
    out.push_back({x, y, 8.0 * i});
  }
  return out;
}

struct Fixture {
  std::vector<sketch::StrokeSample> stroke;
  sketch::FilteredStroke filtered;
  blobtree::VariationalCurve curve;
};

const Fixture& fixture(std::int64_t size) {
  static const Fixture small = [] {
    Fixture f{makeStroke(300), {}, {}};
    f.filtered = sketch::filterStroke(f.stroke);
    f.curve = sketch::fitCurve(std::span<const sketch::FilteredStroke>(&f.filtered, 1));
    return f;
  }();
  static const Fixture large = [] {
    Fixture f{makeStroke(600), {}, {}};
    f.filtered = sketch::filterStroke(f.stroke);
    f.curve = sketch::fitCurve(std::span<const sketch::FilteredStroke>(&f.filtered, 1));
    return f;
  }();
  return size <= 300 ? small : large;
}

// The argument of each benchmark is the stroke's size in pixels (300 or 600).
void BM_FilterStroke(benchmark::State& state) {
  const Fixture& f = fixture(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(sketch::filterStroke(f.stroke));
  state.counters["points"] = static_cast<double>(f.filtered.points.size());
}
BENCHMARK(BM_FilterStroke)->Arg(300)->Arg(600)->Unit(benchmark::kMillisecond);

void BM_FitCurve(benchmark::State& state) {
  const Fixture& f = fixture(state.range(0));
  for (auto _ : state)
    benchmark::DoNotOptimize(
        sketch::fitCurve(std::span<const sketch::FilteredStroke>(&f.filtered, 1)));
  state.counters["centres"] = static_cast<double>(f.curve.centreCount());
}
BENCHMARK(BM_FitCurve)->Arg(300)->Arg(600)->Unit(benchmark::kMillisecond);

// Second argument: TBB threads (1 = serial, 2 = this machine's cores).
void BM_Template128(benchmark::State& state) {
  const Fixture& f = fixture(state.range(0));
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism,
                              static_cast<std::size_t>(state.range(1)));
  blobtree::TemplateOptions o;
  o.resolution = 128;
  for (auto _ : state) benchmark::DoNotOptimize(blobtree::Template2D::build(f.curve, o));
}
BENCHMARK(BM_Template128)
    ->ArgsProduct({{300, 600}, {1, 2}})
    ->ArgNames({"size", "threads"})
    ->Unit(benchmark::kMillisecond);

void BM_StrokeToTemplate(benchmark::State& state) {
  const Fixture& fx = fixture(state.range(0));
  blobtree::TemplateOptions o;
  o.resolution = 128;
  for (auto _ : state) {
    sketch::FilteredStroke f = sketch::filterStroke(fx.stroke);
    blobtree::VariationalCurve c =
        sketch::fitCurve(std::span<const sketch::FilteredStroke>(&f, 1));
    benchmark::DoNotOptimize(blobtree::Template2D::build(c, o));
  }
}
BENCHMARK(BM_StrokeToTemplate)->Arg(300)->Arg(600)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
