// Field evaluation throughput: the compiled program against the recursive reference
// evaluator, value and value+gradient, 1 and 2 threads, on the gremlin scene (points uniform
// in its bounds, and points near its surface), on the centipede (100 sketched parts) and on
// the 64-blob.
// Run: build/bench/bench_field --benchmark_format=json. Counter "samples" is per second.
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <random>

#include "bench_common.h"
#include "blot/blobtree/eval_reference.h"
#include "blot/blobtree/program.h"
#include "blot/blobtree/scene.h"

using namespace blot::blobtree;

namespace {

using blot::bench::Cloud;

Tree blob64() { return blot::bench::makeBlob64(); }

// 1,048,576 points uniform in [-1.5, 1.5]^3 (mt19937 seed 2).
const Cloud& blobPoints() {
  static Cloud c = [] {
    Cloud k;
    std::mt19937 rng(2);
    std::uniform_real_distribution<float> u(-1.5f, 1.5f);
    for (int i = 0; i < (1 << 20); ++i) k.x.push_back(u(rng)), k.y.push_back(u(rng)), k.z.push_back(u(rng));
    return k;
  }();
  return c;
}

const Scene& gremlin() {
  static Scene s = loadScene(std::string(BLOT_SOURCE_DIR) + "/scenes/gremlin.json");
  return s;
}

// Uniform points in the gremlin's bounds, or points near its surface (reference field in
// [0.25, 0.75], found by rejection), 2^20 of them, mt19937 seed 3.
const Cloud& gremlinPoints(bool nearSurface) {
  static Cloud clouds[2];
  Cloud& c = clouds[nearSurface];
  if (c.size()) return c;
  const Tree& t = gremlin().tree;
  c = nearSurface ? blot::bench::sampleCloud(Program::compile(t), t.worldBounds(), 1u << 20, 3, 0.25f, 0.75f)
                  : blot::bench::sampleCloud(Program::compile(t), t.worldBounds(), 1u << 20, 3);
  return c;
}

// The centipede of 100 sketched parts (scenes/strokes/centipede.json, sketched), and points
// near its surface as for the gremlin (mt19937 seed 4).
const Scene& centipede() {
  static Scene s = loadScene(std::string(BLOT_SOURCE_DIR) + "/scenes/centipede.json");
  return s;
}
const Cloud& centipedePoints() {
  static Cloud c = [] {
    const Tree& t = centipede().tree;
    return blot::bench::sampleCloud(Program::compile(t), t.worldBounds(), 1u << 20, 4, 0.25f, 0.75f);
  }();
  return c;
}

void runProgram(benchmark::State& state, const Tree& tree, const Cloud& pts, bool grad, int threads) {
  Program prog = Program::compile(tree);
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
  std::vector<float> v(pts.size()), gx(pts.size()), gy(pts.size()), gz(pts.size());
  FieldSoA out{v.data()};
  if (grad) out = {v.data(), gx.data(), gy.data(), gz.data()};
  for (auto _ : state) {
    prog.evaluateParallel(pts.soa(), out);
    benchmark::DoNotOptimize(v.data());
    benchmark::ClobberMemory();
  }
  state.counters["samples"] = benchmark::Counter(double(pts.size()), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["threads"] = threads;
}

void runReference(benchmark::State& state, const Tree& tree, const Cloud& pts, bool grad) {
  ReferenceEvaluator ref(tree);
  const std::size_t n = pts.size() / 16;  // the reference is slow: a 1/16 subset
  for (auto _ : state) {
    double acc = 0;
    for (std::size_t i = 0; i < n; ++i) {
      Vec3 p{pts.x[i], pts.y[i], pts.z[i]};
      acc += grad ? ref.sample(p).gradient.x : ref.value(p);
    }
    benchmark::DoNotOptimize(acc);
  }
  state.counters["samples"] = benchmark::Counter(double(n), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["threads"] = 1;
}

// The kernels on coherent work, as the mesher gives them: the 64-blob's box cut into bricks
// of 9^3 lattice points, each evaluated with the program prepared for the brick (one thread;
// run with BLOT_ISA=sse2|avx2|avx512 to compare the kernels built for each).
void BM_Blob64_Bricks(benchmark::State& state) {
  const Tree t = blob64();
  Program prog = Program::compile(t);
  const bool grad = state.range(0);
  const Box3 box = t.worldBounds();
  const int bricks = 12;  // per side
  const Vec3 step = (box.hi - box.lo) / double(bricks);
  std::vector<float> x(729), y(729), z(729), v(729), gx(729), gy(729), gz(729);
  for (int k = 0, i = 0; k < 9; ++k)
    for (int j = 0; j < 9; ++j)
      for (int l = 0; l < 9; ++l, ++i)
        x[i] = float(step.x * l / 8), y[i] = float(step.y * j / 8), z[i] = float(step.z * k / 8);
  Workspace ws;
  const FieldSoA out = grad ? FieldSoA{v.data(), gx.data(), gy.data(), gz.data()} : FieldSoA{v.data()};
  for (auto _ : state)
    for (int a = 0; a < bricks; ++a)
      for (int b = 0; b < bricks; ++b)
        for (int c = 0; c < bricks; ++c) {
          const Vec3 lo = box.lo + Vec3{step.x * a, step.y * b, step.z * c};
          prog.prepareBox({lo, lo + step}, ws);
          prog.evaluatePrepared({x.data(), y.data(), z.data(), 729, lo}, out, ws);
          benchmark::DoNotOptimize(v.data());
        }
  state.counters["samples"] =
      benchmark::Counter(double(729 * bricks * bricks * bricks), benchmark::Counter::kIsIterationInvariantRate);
}

void BM_Blob64_Program(benchmark::State& s) { runProgram(s, blob64(), blobPoints(), s.range(0), int(s.range(1))); }
void BM_Blob64_Reference(benchmark::State& s) { runReference(s, blob64(), blobPoints(), s.range(0)); }
void BM_Gremlin_Program(benchmark::State& s) {
  runProgram(s, gremlin().tree, gremlinPoints(s.range(2)), s.range(0), int(s.range(1)));
}
void BM_Centipede_Program(benchmark::State& s) {
  runProgram(s, centipede().tree, centipedePoints(), s.range(0), int(s.range(1)));
}
void BM_Gremlin_Reference(benchmark::State& s) { runReference(s, gremlin().tree, gremlinPoints(s.range(1)), s.range(0)); }

}  // namespace

// Args: gradient (0/1), threads (1/2) [, near surface (0 = uniform in bounds, 1 = near)].
BENCHMARK(BM_Blob64_Program)->ArgsProduct({{0, 1}, {1, 2}})->ArgNames({"grad", "threads"})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Blob64_Bricks)->Arg(0)->Arg(1)->ArgNames({"grad"})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Blob64_Reference)->Arg(0)->Arg(1)->ArgNames({"grad"})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Gremlin_Program)->ArgsProduct({{0, 1}, {1, 2}, {0, 1}})->ArgNames({"grad", "threads", "near"})->Unit(benchmark::kMillisecond)->UseRealTime();
// Near the surface only.
BENCHMARK(BM_Centipede_Program)->ArgsProduct({{0, 1}, {1, 2}})->ArgNames({"grad", "threads"})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Gremlin_Reference)->ArgsProduct({{0, 1}, {0, 1}})->ArgNames({"grad", "near"})->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
