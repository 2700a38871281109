// The pen-and-ink pipeline on the gremlin (npr/ink.h) at 800x600: 10,000 particles,
// silhouettes, creases, hatching and hidden-line removal by each method (0 rays on the mesh,
// 1 rays on the exact field, 2 surfels), with the time of each stage as counters (ms).
//
// BM_InkPreviewGremlin/N: the modeler's live preview of the gremlin (1280x800, the app's mesh
// resolution 128, the scene's style) through one npr::InkSession, as InkPreview draws it:
//   0  a first drawing (nothing kept);
//   1  after an orbit step (0.01 rad about the target): the model's stages kept;
//   2  after moving one part (a claw tip, 0.01 units), with the worker's incremental mesh of
//      the moved tree given (its re-mesh is BM_DragGremlin's in bench_app, not timed here);
//   3  the same without the mesh (the drawing meshes the tree itself, as it did before).
// Run: build/bench/bench_ink --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>

#include "blot/blobtree/edit.h"
#include "blot/blobtree/scene.h"
#include "blot/npr/ink.h"
#include "blot/polygonize/mesher.h"

using namespace blot;

namespace {

// The time of each stage (ms) and the stroke count, as counters.
void stageCounters(benchmark::State& state, const npr::InkStats& s) {
  state.counters["mesh_ms"] = 1e3 * s.meshSeconds;
  state.counters["particles_ms"] = 1e3 * s.particleSeconds;
  state.counters["silhouettes_ms"] = 1e3 * s.silhouetteSeconds;
  state.counters["creases_ms"] = 1e3 * s.creaseSeconds;
  state.counters["hatching_ms"] = 1e3 * s.hatchSeconds;
  state.counters["visibility_ms"] = 1e3 * s.visibilitySeconds;
  state.counters["strokes"] = double(s.strokes);
}

void BM_InkGremlin(benchmark::State& state) {
  const blobtree::Scene scene = blobtree::loadScene(std::string(BLOT_SOURCE_DIR) + "/scenes/gremlin.json");
  npr::InkOptions o;
  o.particles = std::size_t(state.range(0));
  o.visibility.method = npr::HiddenLineMethod(state.range(1));
  npr::InkStats s;
  for (auto _ : state) {
    npr::InkDrawing d = npr::drawInk(scene, o);
    s = d.stats;
    benchmark::DoNotOptimize(d.strokes.data());
  }
  stageCounters(state, s);
}
BENCHMARK(BM_InkGremlin)->Args({10000, 0})->Args({10000, 1})->Args({10000, 2})->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

void BM_InkPreviewGremlin(benchmark::State& state) {
  blobtree::Scene scene = blobtree::loadScene(std::string(BLOT_SOURCE_DIR) + "/scenes/gremlin.json");
  npr::InkOptions o;
  o.width = 1280, o.height = 800, o.meshResolution = 128;
  npr::applyStyle(scene.style, o, "gremlin.json");
  const int mode = int(state.range(0));
  blobtree::EditHistory h(scene.tree);
  blobtree::NodeId claw = blobtree::kNoNode;
  for (blobtree::NodeId id : scene.tree.subtree(scene.tree.root()))
    if (scene.tree.node(id).type == blobtree::NodeType::Point) claw = id;
  polygonize::MeshOptions mo;
  mo.resolution = o.meshResolution;
  polygonize::Mesher mesher(scene.tree, mo);
  std::shared_ptr<const polygonize::Mesh> mesh = std::make_shared<const polygonize::Mesh>(mesher.remesh(scene.tree));
  npr::InkSession session;
  session.draw(scene, o, mode == 3 ? nullptr : mesh);
  npr::InkStats s;
  int step = 0;
  bool kept = true;
  for (auto _ : state) {
    if (mode == 0) {
      state.PauseTiming();
      session.~InkSession();
      new (&session) npr::InkSession();
      state.ResumeTiming();
    } else if (mode == 1) {
      // Orbit about the target's vertical axis by 0.01 rad.
      const blobtree::Vec3 d = scene.camera.eye - scene.camera.target;
      const double c = std::cos(0.01), sn = std::sin(0.01);
      scene.camera.eye = scene.camera.target + blobtree::Vec3{c * d.x + sn * d.z, d.y, -sn * d.x + c * d.z};
    } else {
      state.PauseTiming();
      blobtree::Transform t = scene.tree.node(claw).transform.value_or(blobtree::Transform{});
      t.translate.x += (step++ % 2 ? -0.01 : 0.01);
      const blobtree::EditResult r = h.setTransform(claw, t);
      if (mode == 2) mesh = std::make_shared<const polygonize::Mesh>(mesher.update(scene.tree, r.dirty));
      state.ResumeTiming();
    }
    npr::InkDrawing d = session.draw(scene, o, mode == 3 || mode == 0 ? nullptr : mesh);
    kept = kept && session.keptModel() == (mode == 1);
    s = d.stats;
    benchmark::DoNotOptimize(d.strokes.data());
  }
  if (!kept) state.SkipWithError("the session kept the model when it should not have, or the reverse");
  stageCounters(state, s);
}
BENCHMARK(BM_InkPreviewGremlin)->DenseRange(0, 3)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
