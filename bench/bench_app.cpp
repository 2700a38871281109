// The modeler's interactive paths (issue 7), with the code the app runs on its mesh worker
// (app/src/gui/mesh_worker.cpp): the tree is copied into the request, the worker's
// polygonize::Mesher re-meshes the bricks that meet the edit's dirty box (Mesher::update), or
// builds a fresh lattice when the model left the lattice's size range, and the mesh is
// copied out for the UI thread. Resolution 128, the app's default. Not timed: the GL upload
// and the frame (a few ms under a hardware driver).
//   BM_StrokeToMesh/0: stroke release -> sketcher (filter, fit, template, add) -> the full
//     mesh, the first shape of an empty scene (no lattice yet: the coarse mesh, then the full).
//   BM_StrokeToMesh/1: a stroke blended onto a sketched body (surface placement; incremental).
//   BM_StrokeToCoarseMesh: the same first stroke up to the worker's coarse first mesh (half
//     the resolution), which it publishes before the full one when it builds a new lattice.
//   BM_DragGremlin/N: one pointer move of a drag: the translation of one gremlin primitive
//     set through the drag's open EditHistory group (as the canvas move handle does), then the
//     incremental re-mesh. N = 0: the last point primitive (a claw tip); 1: "chest".
// Run: build/bench/bench_app --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <random>

#include "blot/blobtree/edit.h"
#include "blot/blobtree/scene.h"
#include "blot/polygonize/mesher.h"
#include "blot/sketch/sketcher.h"

using namespace blot;
using namespace blot::blobtree;

namespace {

constexpr int kResolution = 128;

// 200 samples of a lobed closed curve `r` px across with +-1.5 px jitter, 8 ms apart.
sketch::SketchStroke makeStroke(double cx, double cy, double r0, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-1.5, 1.5);
  sketch::SketchStroke s;
  s.action = sketch::Action::Inflate;
  for (int i = 0; i < 200; ++i) {
    double a = 2 * std::numbers::pi * i / 200;
    double r = r0 * (1 + 0.2 * std::sin(3 * a));
    s.points.push_back({cx + r * std::cos(a) + jitter(rng), cy - r * std::sin(a) + jitter(rng), 8.0 * i});
  }
  return s;
}

// The worker's steps 1, 1b and 2 (mesh_worker.cpp): update when the model still fits the
// lattice, else a coarse mesh and then a full one on a new lattice.
const polygonize::Mesh& workerMesh(std::unique_ptr<polygonize::Mesher>& mesher, const Tree& tree, const Box3& dirty) {
  Box3 b = tree.worldBounds();
  double longest = b.isEmpty() ? 0 : std::max({b.size().x, b.size().y, b.size().z});
  bool fits = mesher && !b.isEmpty() && longest / mesher->cellSize() <= 1.5 * kResolution &&
              longest / mesher->cellSize() >= 0.67 * kResolution;
  if (fits) return mesher->update(tree, dirty);
  // A new lattice: the worker publishes a coarse mesh at half the resolution first.
  polygonize::MeshOptions o;
  o.resolution = kResolution / 2;
  if (!b.isEmpty()) benchmark::DoNotOptimize(std::make_shared<const polygonize::Mesh>(polygonize::Mesher(tree, o).remesh(tree)));
  o.resolution = kResolution;
  mesher = std::make_unique<polygonize::Mesher>(tree, o);
  return mesher->remesh(tree);
}

void BM_StrokeToMesh(benchmark::State& state) {
  const bool overModel = state.range(0) != 0;
  sketch::View view;  // 1280 x 800, the default camera
  Tree base;
  if (overModel) {
    EditHistory h(base);
    sketch::Sketcher(h, view).apply(makeStroke(640, 420, 250, 1), 0);
  }
  static unsigned seed = 100;  // a new hand jitter each time: no template cache hits
  std::size_t triangles = 0, bricks = 0;
  for (auto _ : state) {
    state.PauseTiming();
    Tree tree = base;
    EditHistory history(tree);
    sketch::Sketcher sketcher(history, view);
    std::unique_ptr<polygonize::Mesher> mesher;
    if (overModel) workerMesh(mesher, tree, Box3{});  // the mesh shown before the stroke
    sketch::SketchStroke stroke = overModel ? makeStroke(640, 240, 90, ++seed) : makeStroke(640, 400, 250, ++seed);
    if (overModel) stroke.action = sketch::Action::Blend, stroke.place = sketch::Placement::Surface;
    state.ResumeTiming();
    // Release: the sketcher's edit, the worker's copy of the tree, the mesh, the copy out.
    sketch::SketchResult r = sketcher.apply(stroke, 1);
    Tree request = tree;
    auto mesh = std::make_shared<const polygonize::Mesh>(workerMesh(mesher, request, r.dirty));
    triangles = mesh->triangleCount();
    bricks = mesher->stats().bricksMeshed;
    benchmark::DoNotOptimize(mesh);
  }
  state.counters["triangles"] = double(triangles);
  state.counters["bricks_meshed"] = double(bricks);
}
BENCHMARK(BM_StrokeToMesh)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_StrokeToCoarseMesh(benchmark::State& state) {
  sketch::View view;
  static unsigned seed = 5000;
  std::size_t triangles = 0;
  for (auto _ : state) {
    state.PauseTiming();
    Tree tree;
    EditHistory history(tree);
    sketch::Sketcher sketcher(history, view);
    sketch::SketchStroke stroke = makeStroke(640, 400, 250, ++seed);
    state.ResumeTiming();
    sketcher.apply(stroke, 1);
    Tree request = tree;
    polygonize::MeshOptions o;
    o.resolution = kResolution / 2;
    polygonize::Mesher coarse(request, o);
    auto mesh = std::make_shared<const polygonize::Mesh>(coarse.remesh(request));
    triangles = mesh->triangleCount();
    benchmark::DoNotOptimize(mesh);
  }
  state.counters["triangles"] = double(triangles);
}
BENCHMARK(BM_StrokeToCoarseMesh)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_DragGremlin(benchmark::State& state) {
  Scene s = loadScene(std::string(BLOT_SOURCE_DIR) + "/scenes/gremlin.json");
  EditHistory h(s.tree);
  NodeId target = kNoNode;
  for (NodeId id : s.tree.subtree(s.tree.root())) {
    const Node& n = s.tree.node(id);
    if (state.range(0) == 0 ? n.type == NodeType::Point : n.name == "chest") target = id;
  }
  std::unique_ptr<polygonize::Mesher> mesher;
  workerMesh(mesher, s.tree, Box3{});
  Transform t0 = s.tree.node(target).transform.value_or(Transform{});
  h.beginGroup("drag");  // one drag = one undo step
  int step = 0;
  std::size_t bricks = 0;
  for (auto _ : state) {
    // A pointer move: 2 px of view-plane motion, back and forth across 20 moves.
    Transform t = t0;
    t.translate.x += 0.01 * double(step < 10 ? step : 20 - step);
    step = (step + 1) % 20;
    EditResult r = h.setTransform(target, t);
    Tree request = s.tree;
    auto mesh = std::make_shared<const polygonize::Mesh>(workerMesh(mesher, request, r.dirty));
    bricks = mesher->stats().bricksMeshed;
    benchmark::DoNotOptimize(mesh);
  }
  h.endGroup();
  state.counters["bricks_meshed"] = double(bricks);
  state.counters["updates_per_s"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_DragGremlin)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
