// Operators with many children: a blend (or union) of N point primitives, scattered in a cube
// whose side grows with the cube root of N (so each overlaps a handful of neighbours at any
// N), as `n = n + blot.point(...)` in a Python loop builds it (bench/scenes/many_parts.py
// writes the same kind of scene). Times the Python-free part: building the tree, the whole
// field's Lipschitz bound, compiling, evaluating points (uniform in the bounds, one at a time
// and in parallel batches) and region bounds through a LipschitzIndex.
// Run: build/bench/bench_many_children --benchmark_format=json.
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <random>

#include "bench_common.h"
#include "blot/blobtree/program.h"

using namespace blot::blobtree;

namespace {

Tree manyPoints(NodeType op, std::size_t count) {
  std::mt19937 rng(1);
  const double side = 2 * std::cbrt(double(count));
  std::uniform_real_distribution<double> u(0, side);
  std::vector<Node> points;
  for (std::size_t i = 0; i < count; ++i) {
    Node p = makeNode(NodeType::Point);
    p.center = {u(rng), u(rng), u(rng)};
    points.push_back(p);
  }
  return blot::bench::treeOf(op, "", std::move(points));
}

const Tree& cached(NodeType op, std::size_t count) {
  static std::map<std::pair<NodeType, std::size_t>, Tree> trees;
  auto it = trees.find({op, count});
  if (it == trees.end()) it = trees.emplace(std::pair{op, count}, manyPoints(op, count)).first;
  return it->second;
}

void BM_Build(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(manyPoints(NodeType::Blend, std::size_t(state.range(0))).size());
}

void BM_Lipschitz(benchmark::State& state) {
  const Tree& t = cached(NodeType(state.range(1)), std::size_t(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(t.lipschitz(t.root()));
}

void BM_Compile(benchmark::State& state) {
  const Tree& t = cached(NodeType::Blend, std::size_t(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(Program::compile(t).stats().nodes);
}

// 2^16 points uniform in the bounds, evaluated in one call (binned, in parallel).
void BM_EvaluateParallel(benchmark::State& state) {
  const Tree& t = cached(NodeType(state.range(1)), std::size_t(state.range(0)));
  const Program prog = Program::compile(t);
  const blot::bench::Cloud pts = blot::bench::sampleCloud(prog, t.worldBounds(), 1 << 16, 2);
  std::vector<float> v(pts.size());
  for (auto _ : state) {
    prog.evaluateParallel(pts.soa(), {v.data()});
    benchmark::DoNotOptimize(v.data());
  }
  state.counters["samples"] = benchmark::Counter(double(pts.size()), benchmark::Counter::kIsIterationInvariantRate);
}

// Batches of 64 points spread over the whole scene (as a tile's rays are), one call each.
void BM_EvaluateSpreadBatches(benchmark::State& state) {
  const Tree& t = cached(NodeType::Blend, std::size_t(state.range(0)));
  const Program prog = Program::compile(t);
  const blot::bench::Cloud pts = blot::bench::sampleCloud(prog, t.worldBounds(), 1 << 14, 3);
  std::vector<float> v(pts.size());
  Workspace ws;
  for (auto _ : state) {
    for (std::size_t s = 0; s < pts.size(); s += 64)
      prog.evaluate({pts.x.data() + s, pts.y.data() + s, pts.z.data() + s, 64}, {v.data() + s}, ws);
    benchmark::DoNotOptimize(v.data());
  }
  state.counters["samples"] = benchmark::Counter(double(pts.size()), benchmark::Counter::kIsIterationInvariantRate);
}

// 256 region bounds (boxes of side 2 at random places) through an index built once.
void BM_RegionLipschitz(benchmark::State& state) {
  const Tree& t = cached(NodeType::Blend, std::size_t(state.range(0)));
  const LipschitzIndex index(t);
  std::mt19937 rng(4);
  const Box3 b = t.worldBounds();
  std::uniform_real_distribution<double> u(b.lo.x, b.hi.x);
  std::vector<Box3> regions;
  for (int i = 0; i < 256; ++i) {
    const Vec3 c{u(rng), u(rng), u(rng)};
    regions.push_back({c - Vec3{1, 1, 1}, c + Vec3{1, 1, 1}});
  }
  for (auto _ : state)
    for (const Box3& r : regions) benchmark::DoNotOptimize(t.lipschitz(t.root(), r, index));
}

constexpr auto kBlend = std::int64_t(NodeType::Blend), kUnion = std::int64_t(NodeType::Union);

}  // namespace

BENCHMARK(BM_Build)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Lipschitz)->Args({10000, kBlend})->Args({100000, kBlend})->Args({100000, kUnion})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Compile)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_EvaluateParallel)->Args({10000, kBlend})->Args({100000, kBlend})->Args({100000, kUnion})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_EvaluateSpreadBatches)->Arg(25000)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RegionLipschitz)->Arg(25000)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
