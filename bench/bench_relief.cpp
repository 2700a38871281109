// Relief regions (blobtree/relief.h) built from the bundled examples of every row of Table 1
// of RegionSketch (Liu, Hou, Hao & Qin), at the Table's vertex counts (the grid picked so the relief's unknowns
// match them). The Table reports, on a 4-core 3.6 GHz CPU, 2D meshing + height-field time per
// model; the target is a fifth of that sum for the whole build here, and the first shell the
// person sees (the build and the modeler's first mesh of it) within 100 ms.
//   BM_ReliefBuild       everything a new boundary costs: curve fit and template,
//                        factorisation, the right-hand side from the detail strokes, solve and
//                        extension;
//   BM_ReliefFirstShell  the build and then the shell polygonized at the modeler's first
//                        resolution (64: its coarse preview, half its 128) and at its 128;
//   BM_ReliefResolve     a detail edit (a new f): right-hand side and solve on the kept factor;
//   BM_ReliefMesh        the shell polygonized at resolution 160 (the bundled scene's grid).
// Run: build/bench/bench_relief --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <string>

#include "blot/blobtree/relief.h"
#include "blot/blobtree/scene.h"
#include "blot/polygonize/mesher.h"

namespace {

using namespace blot::blobtree;

// One row of Table 1: the bundled example, the grid that gives its vertex count, and the
// Table's vertices, 2D meshing and height-field times (ms).
struct Row {
  const char* name;
  const char* file;
  int grid;
  int vertices;
  double meshing_ms, height_ms;
};
constexpr Row kRows[] = {
    {"gecko (fig. 10b)", "gecko", 232, 5416, 58, 83},
    {"leaf (fig. 7m)", "leaf", 208, 10291, 94, 288},
    {"butterfly (fig. 5)", "butterfly", 200, 14371, 75, 371},
    {"cat mask (fig. 7c)", "cat_mask", 160, 10682, 85, 356},
    {"Baymax (fig. 7e)", "baymax", 152, 6443, 60, 110},
    {"bag (fig. 7k)", "bag", 156, 6723, 70, 116},
    {"butterfly (fig. 7a)", "butterfly_lace", 88, 2213, 19, 42},
};

Scene scene(const Row& row) { return loadScene(std::string(BLOT_SOURCE_DIR) + "/scenes/relief/" + row.file + ".json"); }

Node example(const Row& row) {
  const Scene s = scene(row);
  Node n = s.tree.node(s.tree.root());
  n.grid = row.grid;
  return n;
}

// Moves the boundary by a billionth more than ever before (also across repetitions), so no
// cache answers: each iteration is a new boundary.
void newBoundary(Node& n) {
  static double shift = 0;
  shift += 1e-9;
  for (auto& c : n.curve)
    for (auto& p : c) p.x += shift;
}

void counters(benchmark::State& state, const Row& row, const ReliefSurface& r) {
  state.counters["unknowns"] = double(r.stats().unknowns);
  state.counters["table_vertices"] = row.vertices;
  state.counters["target_ms"] = (row.meshing_ms + row.height_ms) / 5;
  state.counters["template_ms"] = r.stats().template_ms;
  state.counters["factor_ms"] = r.stats().factor_ms;
  state.counters["rhs_ms"] = r.stats().rhs_ms;
  state.counters["solve_ms"] = r.stats().solve_ms;
  state.SetLabel(row.name);
}

// Arg: the row of Table 1.
void BM_ReliefBuild(benchmark::State& state) {
  const Row& row = kRows[state.range(0)];
  Node n = example(row);
  std::shared_ptr<const ReliefSurface> r;
  for (auto _ : state) {
    state.PauseTiming();
    newBoundary(n);
    state.ResumeTiming();
    r = ReliefSurface::build(n, true);
    benchmark::DoNotOptimize(r.get());
  }
  counters(state, row, *r);
}
BENCHMARK(BM_ReliefBuild)->DenseRange(0, 6)->Unit(benchmark::kMillisecond);

// Args: the row, the mesh resolution.
void BM_ReliefFirstShell(benchmark::State& state) {
  const Row& row = kRows[state.range(0)];
  Node n = example(row);
  blot::polygonize::MeshOptions o;
  o.resolution = int(state.range(1));
  std::size_t tris = 0;
  for (auto _ : state) {
    // A tree with the new relief, as a stroke leaves it: the mesher builds the height field
    // (the node's derived data) on its first question.
    state.PauseTiming();
    newBoundary(n);
    Tree tree;
    tree.put(n);
    tree.setRoot(n.id);
    tree.relink();
    state.ResumeTiming();
    auto m = blot::polygonize::polygonize(tree, o);
    tris = m.triangles.size();
    benchmark::DoNotOptimize(tris);
  }
  state.counters["triangles"] = double(tris);
  state.counters["target_ms"] = 100;
  state.SetLabel(row.name);
}
BENCHMARK(BM_ReliefFirstShell)->ArgsProduct({benchmark::CreateDenseRange(0, 6, 1), {64, 128}})->Unit(benchmark::kMillisecond);

void BM_ReliefResolve(benchmark::State& state) {
  // The boundary's factorisation, kept in the derived data of the node's tree record (which
  // the copy shares while its boundary stays the same).
  const Row& row = kRows[state.range(0)];
  const Node e = example(row);
  Tree tree;
  tree.put(e);
  Node n = tree.node(e.id);
  ReliefSurface::of(n);
  std::shared_ptr<const ReliefSurface> r;
  for (auto _ : state) {
    n.laplacian += 1e-6;
    r = ReliefSurface::build(n, false);
    benchmark::DoNotOptimize(r.get());
  }
  counters(state, row, *r);
}
BENCHMARK(BM_ReliefResolve)->DenseRange(0, 6)->Unit(benchmark::kMillisecond);

void BM_ReliefMesh(benchmark::State& state) {
  const Row& row = kRows[state.range(0)];
  const Scene s = scene(row);
  blot::polygonize::MeshOptions o;
  o.resolution = 160;
  std::size_t tris = 0;
  for (auto _ : state) {
    auto m = blot::polygonize::polygonize(s.tree, o);
    tris = m.triangles.size();
    benchmark::DoNotOptimize(tris);
  }
  state.counters["triangles"] = double(tris);
  state.SetLabel(row.name);
}
BENCHMARK(BM_ReliefMesh)->DenseRange(0, 6)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
