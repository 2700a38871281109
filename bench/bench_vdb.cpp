// OpenVDB export and meshing. Run: build/bench/bench_vdb --benchmark_format=json.
//   BM_VdbBuild_Gremlin/N: buildVdbGrid (what `blot vdb` does, without file I/O) for the
//     gremlin scene at resolution N = 128, 256: the sparse narrow-band level set.
//   BM_Blob64_DenseVolumeToMesh/sampling:1 and /sampling:0: the comparison. The 64-blob
//     field (a blend of 64 point primitives of radius 0.5, centres uniform in [-1, 1]^3 from
//     std::mt19937 seed 1, uniform_real_distribution<double>(-1, 1), x, y, z per centre) is
//     sampled on a DENSE 256^3 grid of voxel centres over [-1.5, 1.5]^3 with
//     Program::evaluateParallel, stored as s = 0.5 - f in a FloatGrid (copyFromDense;
//     background 0.5, so voxels with f == 0 become inactive background), then meshed with
//     openvdb::tools::volumeToMesh(grid, points, quads, 0). sampling:1 times everything;
//     sampling:0 builds the grid once and times volumeToMesh alone.
//   BM_Blob64_SparseVolumeToMesh: the same field through buildVdbGrid (resolution 256 over
//     the field's own bounds, narrow band), then volumeToMesh: the sparse alternative.
// Counters: "samples" = field evaluations per second (as in bench_field); "voxels" = field
// evaluations per iteration; "quads", "tris" (= 2 quads) and "points" per iteration;
// "active_voxels" of the grid.
#include <benchmark/benchmark.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/Dense.h>
#include <openvdb/tools/VolumeToMesh.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <memory>
#include <random>
#include <string>
#include <vector>

#include "bench_common.h"
#include "blot/blobtree/program.h"
#include "blot/blobtree/scene.h"
#include "blot/polygonize/vdb_export.h"

using namespace blot::blobtree;
using blot::polygonize::buildVdbGrid;
using blot::polygonize::VdbGrid;
using blot::polygonize::VdbOptions;

namespace {

constexpr int kDense = 256;          // dense samples per axis
constexpr double kHalfExtent = 1.5;  // the dense box is [-1.5, 1.5]^3

const Scene& gremlin() {
  static Scene s = loadScene(std::string(BLOT_SOURCE_DIR) + "/scenes/gremlin.json");
  return s;
}

// The 64-blob shape (same construction as bench_field.cpp).
const Tree& blob64() {
  static const Tree t = blot::bench::makeBlob64();
  return t;
}

// Dense sampling into a FloatGrid holding s = 0.5 - f. Voxel (i, j, k) is centred at
// -1.5 + (i + 0.5) h, h = 3 / 256. The field is evaluated one x-slab (256^2 points, z
// fastest, the layout of openvdb::tools::Dense's LayoutZYX) at a time, straight into the
// dense buffer.
openvdb::FloatGrid::Ptr sampleDense(const Program& prog) {
  const double h = 2 * kHalfExtent / kDense;
  const std::size_t slab = std::size_t(kDense) * kDense;
  std::vector<float> values(slab * kDense);
  std::vector<float> y(slab), z(slab), x(slab);
  for (int j = 0; j < kDense; ++j)
    for (int k = 0; k < kDense; ++k) {
      y[std::size_t(j) * kDense + k] = float(-kHalfExtent + (j + 0.5) * h);
      z[std::size_t(j) * kDense + k] = float(-kHalfExtent + (k + 0.5) * h);
    }
  for (int i = 0; i < kDense; ++i) {
    std::fill(x.begin(), x.end(), float(-kHalfExtent + (i + 0.5) * h));
    prog.evaluateParallel(PointsSoA{x.data(), y.data(), z.data(), slab},
                          FieldSoA{values.data() + std::size_t(i) * slab});
  }
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, values.size(), 1 << 16), [&](const auto& r) {
    for (std::size_t n = r.begin(); n != r.end(); ++n) values[n] = 0.5f - values[n];
  });
  openvdb::CoordBBox box(openvdb::Coord(0), openvdb::Coord(kDense - 1));
  openvdb::tools::Dense<float, openvdb::tools::LayoutZYX> dense(box, values.data());
  auto grid = openvdb::FloatGrid::create(0.5f);
  auto xf = openvdb::math::Transform::createLinearTransform(h);
  xf->postTranslate(openvdb::Vec3d(-kHalfExtent + 0.5 * h));
  grid->setTransform(xf);
  openvdb::tools::copyFromDense(dense, *grid, 0.0f);
  return grid;
}

struct MeshCounts {
  std::size_t points = 0, quads = 0;
};

MeshCounts mesh(const openvdb::FloatGrid& grid) {
  std::vector<openvdb::Vec3s> points;
  std::vector<openvdb::Vec4I> quads;
  openvdb::tools::volumeToMesh(grid, points, quads, 0.0);
  benchmark::DoNotOptimize(points.data());
  benchmark::DoNotOptimize(quads.data());
  return {points.size(), quads.size()};
}

void meshCounters(benchmark::State& state, const MeshCounts& m, double voxels, std::size_t active) {
  state.counters["samples"] =
      benchmark::Counter(voxels, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["voxels"] = voxels;
  state.counters["quads"] = double(m.quads);
  state.counters["tris"] = double(2 * m.quads);
  state.counters["points"] = double(m.points);
  state.counters["active_voxels"] = double(active);
}

void BM_VdbBuild_Gremlin(benchmark::State& state) {
  openvdb::initialize();
  VdbOptions opt;
  opt.resolution = int(state.range(0));
  const Tree& tree = gremlin().tree;
  blot::polygonize::VdbStats stats;
  for (auto _ : state) {
    VdbGrid g = buildVdbGrid(tree, opt);
    stats = g.stats();
    benchmark::DoNotOptimize(stats.activeVoxels);
  }
  state.counters["samples"] =
      benchmark::Counter(double(stats.samples), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["voxels"] = double(stats.samples);
  state.counters["active_voxels"] = double(stats.activeVoxels);
  state.counters["leaves"] = double(stats.leaves);
  state.counters["bricks_sampled"] = double(stats.bricksSampled);
  state.counters["dense_voxels"] = double(stats.denseVoxels);
}

void BM_Blob64_DenseVolumeToMesh(benchmark::State& state) {
  openvdb::initialize();
  const bool countSampling = state.range(0) != 0;
  Program prog = Program::compile(blob64());
  MeshCounts m;
  std::size_t active = 0;
  if (countSampling) {
    for (auto _ : state) {
      openvdb::FloatGrid::Ptr grid = sampleDense(prog);
      m = mesh(*grid);
      active = grid->activeVoxelCount();
    }
  } else {
    openvdb::FloatGrid::Ptr grid = sampleDense(prog);
    active = grid->activeVoxelCount();
    for (auto _ : state) m = mesh(*grid);
  }
  const double samples = double(kDense) * kDense * kDense;
  meshCounters(state, m, countSampling ? samples : 0.0, active);
}

void BM_Blob64_SparseVolumeToMesh(benchmark::State& state) {
  openvdb::initialize();
  VdbOptions opt;
  opt.resolution = kDense;
  MeshCounts m;
  blot::polygonize::VdbStats stats;
  for (auto _ : state) {
    VdbGrid g = buildVdbGrid(blob64(), opt);
    auto grid = std::static_pointer_cast<const openvdb::FloatGrid>(g.openvdbGrid());
    m = mesh(*grid);
    stats = g.stats();
  }
  meshCounters(state, m, double(stats.samples), stats.activeVoxels);
}

}  // namespace

BENCHMARK(BM_VdbBuild_Gremlin)
    ->Arg(128)
    ->Arg(256)
    ->ArgNames({"N"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_Blob64_DenseVolumeToMesh)
    ->Arg(1)
    ->Arg(0)
    ->ArgNames({"sampling"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_Blob64_SparseVolumeToMesh)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
