// Polygonizer throughput: the gremlin at resolutions 128, 256 and 512 (the 512/256 time ratio
// shows whether the cost follows the surface (about 4) or the volume (8)), the 64-blob shape
// at 256, and one incremental update at 128 after moving one primitive (the interactive
// case). Run: build/bench/bench_mesh --benchmark_format=json. Counters: tris, bricks.
#include <benchmark/benchmark.h>

#include <random>

#include "blot/blobtree/edit.h"
#include "blot/blobtree/scene.h"
#include "bench_common.h"
#include "blot/polygonize/mesher.h"

using namespace blot::blobtree;
using namespace blot::polygonize;

namespace {

Scene load(const char* name) { return loadScene(std::string(BLOT_SOURCE_DIR) + "/scenes/" + name); }

void meshScene(benchmark::State& state, const char* name) {
  Scene s = load(name);
  MeshOptions o;
  o.resolution = int(state.range(0));
  std::size_t tris = 0, bricks = 0;
  for (auto _ : state) {
    Mesher m(s.tree, o);
    const Mesh& mesh = m.remesh(s.tree);
    tris = mesh.triangleCount(), bricks = m.stats().bricks;
    benchmark::DoNotOptimize(mesh.positions.data());
  }
  state.counters["tris"] = double(tris);
  state.counters["bricks"] = double(bricks);
}

void meshTree(benchmark::State& state, const Tree& tree) {
  MeshOptions o;
  o.resolution = int(state.range(0));
  std::size_t tris = 0, bricks = 0;
  for (auto _ : state) {
    Mesher m(tree, o);
    const Mesh& mesh = m.remesh(tree);
    tris = mesh.triangleCount(), bricks = m.stats().bricks;
    benchmark::DoNotOptimize(mesh.positions.data());
  }
  state.counters["tris"] = double(tris);
  state.counters["bricks"] = double(bricks);
}

void BM_MeshGremlin(benchmark::State& s) { meshScene(s, "gremlin.json"); }
// The same 40 spheres sketched (inflated circles) and skeletal (points): the sketched
// model's meshing cost against the skeletal one's (templates are built once, before).
void BM_MeshSpheres40Sketched(benchmark::State& s) {
  static const Tree t = blot::bench::makeSpheres40(true);
  meshTree(s, t);
}
void BM_MeshSpheres40Points(benchmark::State& s) {
  static const Tree t = blot::bench::makeSpheres40(false);
  meshTree(s, t);
}
void BM_MeshBlob64(benchmark::State& s) { meshScene(s, "blob64.json"); }

// Move one primitive back and forth and update the mesh incrementally.
void BM_MeshGremlinMoveOne(benchmark::State& state) {
  Scene s = load("gremlin.json");
  EditHistory h(s.tree);
  MeshOptions o;
  o.resolution = int(state.range(0));
  Mesher m(s.tree, o);
  m.remesh(s.tree);
  // A finger-sized primitive: the last point primitive of the tree.
  NodeId target = kNoNode;
  for (NodeId id : s.tree.subtree(s.tree.root()))
    if (s.tree.node(id).type == NodeType::Point) target = id;
  Vec3 c = s.tree.node(target).center;
  int flip = 0;
  std::size_t bricks = 0;
  for (auto _ : state) {
    EditResult r = h.setParam(target, "center", c + Vec3{flip ? 0.0 : 0.05, 0, 0});
    flip ^= 1;
    m.update(s.tree, r.dirty);
    bricks = m.stats().bricksMeshed;
  }
  state.counters["bricks_remeshed"] = double(bricks);
  state.counters["bricks"] = double(m.stats().bricks);
}

}  // namespace

BENCHMARK(BM_MeshGremlin)->Arg(128)->Arg(256)->Arg(512)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_MeshBlob64)->Arg(256)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_MeshSpheres40Sketched)->Arg(256)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_MeshSpheres40Points)->Arg(256)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_MeshGremlinMoveOne)->Arg(128)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
