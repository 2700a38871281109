// Field cache throughput (polygonize/field_cache.h): the gremlin evaluated near its surface
// through the automatically placed caches (warm: every brick already filled), against the
// uncached compiled program; value and value+gradient, 1 and 2 threads. Also the cost of
// filling the caches from cold, one cache (the body) queried directly against its exact
// subtree program (points in random or Morton order), and the 64-blob shape, whose exact
// evaluation is O(N) per point.
// Run: build/bench/bench_field_cache --benchmark_format=json. Counter "samples" is per second.
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <random>

#include "bench_common.h"
#include "blot/blobtree/program.h"
#include "blot/blobtree/scene.h"
#include "blot/polygonize/field_cache.h"

using namespace blot::blobtree;
using namespace blot::polygonize;

namespace {

// The mesher cell the caches are planned for; the voxel is half of it.
constexpr double kMeshCell = 0.05;

using blot::bench::Cloud;

const Tree& gremlin() {
  static Scene s = loadScene(std::string(BLOT_SOURCE_DIR) + "/scenes/gremlin.json");
  return s.tree;
}

// 2^18 points near the gremlin's surface (exact field in [0.25, 0.75], by rejection from
// uniform points in its bounds; mt19937 seed 3).
const Cloud& nearSurface() {
  static const Cloud c =
      blot::bench::sampleCloud(Program::compile(gremlin()), gremlin().worldBounds(), 1u << 18, 3, 0.25f, 0.75f);
  return c;
}

// A mesher's sampling: the corners of a grid of cell kMeshCell over the gremlin's bounds
// (origin offset by a third of a cell, so that it is not the cache's lattice), in x-fastest
// order, kept where the exact field is in [0.1, 0.9] (the shell the mesher refines in).
const Cloud& gridShell() {
  static Cloud c = [] {
    Cloud k;
    const Tree& t = gremlin();
    Program prog = Program::compile(t);
    Box3 b = t.worldBounds();
    const double s = kMeshCell, o = s / 3;
    const int n[3] = {int((b.hi.x - b.lo.x) / s) + 2, int((b.hi.y - b.lo.y) / s) + 2, int((b.hi.z - b.lo.z) / s) + 2};
    Workspace ws;
    for (int iz = 0; iz < n[2]; ++iz) {
      Cloud slab;
      for (int iy = 0; iy < n[1]; ++iy)
        for (int ix = 0; ix < n[0]; ++ix)
          slab.x.push_back(float(b.lo.x - o + ix * s)), slab.y.push_back(float(b.lo.y - o + iy * s)),
              slab.z.push_back(float(b.lo.z - o + iz * s));
      std::vector<float> v(slab.size());
      prog.evaluate(slab.soa(), {v.data()}, ws);
      for (std::size_t i = 0; i < slab.size(); ++i)
        if (v[i] >= 0.1f && v[i] <= 0.9f) k.x.push_back(slab.x[i]), k.y.push_back(slab.y[i]), k.z.push_back(slab.z[i]);
    }
    return k;
  }();
  return c;
}

const Cloud& gremlinCloud(bool grid) { return grid ? gridShell() : nearSurface(); }

struct Outputs {
  std::vector<float> v, gx, gy, gz;
  explicit Outputs(std::size_t n) : v(n), gx(n), gy(n), gz(n) {}
  FieldSoA soa(bool grad) { return grad ? FieldSoA{v.data(), gx.data(), gy.data(), gz.data()} : FieldSoA{v.data()}; }
};

void finish(benchmark::State& state, std::size_t n, int threads) {
  state.counters["samples"] = benchmark::Counter(double(n), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["threads"] = threads;
}

// Args: gradient (0/1), threads, points (0: random near the surface, 1: the mesher's grid).
void BM_Gremlin_Uncached(benchmark::State& state) {
  const bool grad = state.range(0);
  const int threads = int(state.range(1));
  const Cloud& pts = gremlinCloud(state.range(2));
  Program prog = Program::compile(gremlin());
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
  Outputs out(pts.size());
  for (auto _ : state) {
    prog.evaluateParallel(pts.soa(), out.soa(grad));
    benchmark::DoNotOptimize(out.v.data());
    benchmark::ClobberMemory();
  }
  finish(state, pts.size(), threads);
}

void BM_Gremlin_CachedWarm(benchmark::State& state) {
  const bool grad = state.range(0);
  const int threads = int(state.range(1));
  const Cloud& pts = gremlinCloud(state.range(2));
  CacheSet caches(gremlin(), kMeshCell);
  Program prog = Program::compile(gremlin(), caches.options());
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
  Outputs out(pts.size());
  prog.evaluateParallel(pts.soa(), out.soa(true));  // fill every brick the points reach
  for (auto _ : state) {
    prog.evaluateParallel(pts.soa(), out.soa(grad));
    benchmark::DoNotOptimize(out.v.data());
    benchmark::ClobberMemory();
  }
  FieldCacheStats s = caches.stats();
  finish(state, pts.size(), threads);
  state.counters["caches"] = double(caches.size());
  state.counters["bricks"] = double(s.bricks);
  state.counters["MiB"] = double(s.bytes) / (1 << 20);
}

// From cold: every iteration clears the caches and evaluates the points once (the fills
// dominate). Args: threads.
void BM_Gremlin_CachedCold(benchmark::State& state) {
  const int threads = int(state.range(0));
  const Cloud& pts = nearSurface();
  CacheSet caches(gremlin(), kMeshCell);
  Program prog = Program::compile(gremlin(), caches.options());
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
  Outputs out(pts.size());
  std::size_t fills0 = caches.stats().fills;
  for (auto _ : state) {
    caches.clear();
    prog.evaluateParallel(pts.soa(), out.soa(true));
    benchmark::DoNotOptimize(out.v.data());
    benchmark::ClobberMemory();
  }
  FieldCacheStats s = caches.stats();
  finish(state, pts.size(), threads);
  state.counters["bricks"] = double(s.bricks);
  state.counters["fills/iter"] = double(s.fills - fills0) / double(state.iterations());
}

// The near-surface points sorted along a Morton curve of 0.1-unit cells: spatially coherent
// batches, as the program's binning or a mesher's sweep produce.
const Cloud& nearSurfaceSorted() {
  static Cloud c = [] {
    const Cloud& r = nearSurface();
    std::vector<std::pair<std::uint64_t, std::uint32_t>> keys;
    for (std::uint32_t i = 0; i < r.size(); ++i) {
      std::uint64_t k = 0;
      const std::uint32_t q[3] = {std::uint32_t((r.x[i] + 8) * 10), std::uint32_t((r.y[i] + 8) * 10),
                                  std::uint32_t((r.z[i] + 8) * 10)};
      for (int bit = 0; bit < 10; ++bit)
        for (int a = 0; a < 3; ++a) k |= std::uint64_t((q[a] >> bit) & 1) << (3 * bit + a);
      keys.push_back({k, i});
    }
    std::sort(keys.begin(), keys.end());
    Cloud s;
    for (auto [k, i] : keys) s.x.push_back(r.x[i]), s.y.push_back(r.y[i]), s.z.push_back(r.z[i]);
    return s;
  }();
  return c;
}

// One cache queried directly (the body, the largest subtree) against its exact program,
// single-threaded, in batches of 256. Args: gradient (0/1), cached (0/1), sorted (0/1).
void BM_Body_Direct(benchmark::State& state) {
  const bool grad = state.range(0), cached = state.range(1);
  const Cloud& pts = state.range(2) ? nearSurfaceSorted() : nearSurface();
  const Tree& t = gremlin();
  NodeId body = kNoNode;
  for (NodeId id : t.subtree(t.root()))
    if (t.node(id).name == "body") body = id;
  FieldCache cache(t, body, kMeshCell / 2);
  Program exact = Program::compile(t.worldSubtree(body));
  Outputs out(pts.size());
  Workspace ws;
  auto run = [&] {
    if (!cached) {
      exact.evaluate(pts.soa(), out.soa(grad), ws);
      return;
    }
    for (std::size_t b = 0; b < pts.size(); b += kBatchSize) {
      std::size_t m = std::min(kBatchSize, pts.size() - b);
      cache.evaluate(pts.x.data() + b, pts.y.data() + b, pts.z.data() + b, m, out.v.data() + b,
                     grad ? out.gx.data() + b : nullptr, out.gy.data() + b, out.gz.data() + b);
    }
  };
  run();  // warm
  for (auto _ : state) {
    run();
    benchmark::DoNotOptimize(out.v.data());
    benchmark::ClobberMemory();
  }
  finish(state, pts.size(), 1);
}

// The 64-blob shape of bench_field.cpp (a blend of 64 overlapping points of radius 0.5,
// centres uniform in [-1, 1]^3, mt19937 seed 1): every point meets dozens of primitives, so
// the exact cost is O(N) where the cache's is O(1). The automatic plan never caches a root,
// so an explicit plan caches the blend.
Tree blob64() { return blot::bench::makeBlob64(); }

// 2^18 points near the 64-blob's surface (field in [0.25, 0.75]; mt19937 seed 4).
const Cloud& blobPoints() {
  static const Cloud c = blot::bench::sampleCloud(Program::compile(blob64()),
                                                  Box3::of({-1.6, -1.6, -1.6}, {1.6, 1.6, 1.6}), 1u << 18, 4,
                                                  0.25f, 0.75f);
  return c;
}

// Args: gradient (0/1), cached (0/1); one thread.
void BM_Blob64(benchmark::State& state) {
  const bool grad = state.range(0), cached = state.range(1);
  static const Tree tree = blob64();
  const Cloud& pts = blobPoints();
  CachePlan plan;
  plan.voxel[tree.root()] = kMeshCell / 2;
  CacheSet caches(tree, plan);
  Program prog = cached ? Program::compile(tree, caches.options()) : Program::compile(tree);
  Outputs out(pts.size());
  Workspace ws;
  prog.evaluate(pts.soa(), out.soa(true), ws);  // warm
  for (auto _ : state) {
    prog.evaluate(pts.soa(), out.soa(grad), ws);
    benchmark::DoNotOptimize(out.v.data());
    benchmark::ClobberMemory();
  }
  finish(state, pts.size(), 1);
}

}  // namespace

BENCHMARK(BM_Gremlin_Uncached)->ArgsProduct({{0, 1}, {1, 2}, {0, 1}})->ArgNames({"grad", "threads", "grid"})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Gremlin_CachedWarm)->ArgsProduct({{0, 1}, {1, 2}, {0, 1}})->ArgNames({"grad", "threads", "grid"})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Gremlin_CachedCold)->Arg(1)->Arg(2)->ArgNames({"threads"})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Blob64)->ArgsProduct({{0, 1}, {0, 1}})->ArgNames({"grad", "cached"})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Body_Direct)->ArgsProduct({{0, 1}, {0, 1}, {0, 1}})->ArgNames({"grad", "cached", "sorted"})->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
