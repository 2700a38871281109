// Edits of one part of a large sketched model, whose templates are derived data kept per node
// revision (blobtree/src/derived.h). The
// model is N inflations of seeded circles and ellipses (64 points each, template grid 128),
// blended together on a square layout in the view plane so that neighbours overlap (N = 100:
// 10 x 10). One part (the middle one) is moved by an edit transaction, as the modeler's move
// handle does; what follows the edit should cost in proportion to that part, not to the model:
//   BM_MoveSketchedPartCompile/N: the move and Program::compile of the edited tree.
//   BM_MoveSketchedPartRemesh/N/C: the move, the worker's copy of the tree and the incremental
//     re-mesh (polygonize::Mesher::update, which compiles the program too) at the cell size of
//     resolution 128 on the 100-part model, so that N = 25 and 400 mesh the moved part with
//     the same cells (resolution 64 and 256 over their models); C = 1 through the field caches
//     (MeshOptions::cache), which keep the field of the parts the move did not touch.
// Counters: parts, bricks_meshed (bricks the update re-meshed), updates_per_s.
// Run: build/bench/bench_derived --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <random>

#include "blot/blobtree/edit.h"
#include "blot/blobtree/program.h"
#include "blot/polygonize/mesher.h"

using namespace blot;
using namespace blot::blobtree;

namespace {

constexpr int kResolution = 128;  // over the 100-part model

// The model and the part that is moved.
struct Model {
  Tree tree;
  NodeId moved = kNoNode;
};

// side x side inflations 0.8 apart, each an ellipse with semi-axes in [0.3, 0.5] turned by a
// random angle and jittered by up to 0.1 (std::mt19937 seed 16), blended.
Model makeModel(int side) {
  Model m;
  std::mt19937 rng(16);
  std::uniform_real_distribution<double> axis(0.3, 0.5), turn(0, std::numbers::pi), jitter(-0.1, 0.1);
  Node blend = makeNode(NodeType::Blend);
  blend.id = m.tree.allocateId();
  blend.name = "100 sketched parts";
  for (int i = 0; i < side * side; ++i) {
    Node p = makeNode(NodeType::Inflation);
    p.id = m.tree.allocateId();
    const double a = axis(rng), b = axis(rng), phi = turn(rng);
    const double x = 0.8 * (i % side - 0.5 * (side - 1)) + jitter(rng), y = 0.8 * (i / side - 0.5 * (side - 1)) + jitter(rng);
    std::vector<Vec2> c;
    for (int k = 0; k < 64; ++k) {
      const double t = 2 * std::numbers::pi * k / 64;
      const double u = a * std::cos(t), v = b * std::sin(t);
      c.push_back({u * std::cos(phi) - v * std::sin(phi), u * std::sin(phi) + v * std::cos(phi)});
    }
    p.curve = {c};
    p.center = {x, y, 0};
    p.radius = 0.25 * std::min(a, b);
    p.name = "part " + std::to_string(i);
    validateNode(p);
    blend.children.push_back(p.id);
    if (i == (side / 2) * side + side / 2) m.moved = p.id;
    m.tree.put(p);
  }
  m.tree.put(blend);
  m.tree.setRoot(blend.id);
  m.tree.relink();
  return m;
}

// A pointer move of the drag: 0.01 of view-plane motion, back and forth across 20 moves.
Transform dragStep(int step) {
  Transform t;
  t.translate.x = 0.01 * double(step < 10 ? step : 20 - step);
  return t;
}

int sideOf(const benchmark::State& state) { return int(std::lround(std::sqrt(double(state.range(0))))); }

void BM_MoveSketchedPartCompile(benchmark::State& state) {
  Model m = makeModel(sideOf(state));
  Program::compile(m.tree);  // the model as it was before the drag
  EditHistory h(m.tree);
  h.beginGroup("drag");  // one drag = one undo step
  int step = 0;
  for (auto _ : state) {
    EditResult r = h.setTransform(m.moved, dragStep(step));
    step = (step + 1) % 20;
    Program p = Program::compile(m.tree);
    benchmark::DoNotOptimize(p.bounds());
    benchmark::DoNotOptimize(r.dirty);
  }
  h.endGroup();
  state.counters["parts"] = double(state.range(0));
}
BENCHMARK(BM_MoveSketchedPartCompile)->Arg(25)->Arg(100)->Arg(400)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_MoveSketchedPartRemesh(benchmark::State& state) {
  Model m = makeModel(sideOf(state));
  polygonize::MeshOptions o;
  static const double cell = [] {
    const Box3 b = makeModel(10).tree.worldBounds();
    return std::max({b.hi.x - b.lo.x, b.hi.y - b.lo.y, b.hi.z - b.lo.z}) / kResolution;
  }();
  o.cellSize = cell;
  o.cache = state.range(1) == 1;
  polygonize::Mesher mesher(m.tree, o);
  mesher.remesh(m.tree);  // the mesh shown before the drag
  EditHistory h(m.tree);
  h.beginGroup("drag");
  int step = 0;
  std::size_t bricks = 0;
  for (auto _ : state) {
    EditResult r = h.setTransform(m.moved, dragStep(step));
    step = (step + 1) % 20;
    // The worker meshes a copy of the tree (mesh_worker.cpp).
    Tree request = m.tree;
    const polygonize::Mesh& mesh = mesher.update(request, r.dirty);
    bricks = mesher.stats().bricksMeshed;
    benchmark::DoNotOptimize(mesh.triangleCount());
  }
  h.endGroup();
  state.counters["parts"] = double(state.range(0));
  state.counters["bricks_meshed"] = double(bricks);
  state.counters["updates_per_s"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_MoveSketchedPartRemesh)->ArgsProduct({{25, 100, 400}, {0, 1}})->ArgNames({"parts", "cache"})->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
