// The modeler's interactive paths (issue 7), with the code the app runs on its mesh worker
// (app/src/gui/mesh_worker.cpp): the tree is copied into the request, the worker's
// polygonize::Mesher re-meshes the bricks that meet the edit's dirty box (Mesher::update), or
// builds a fresh lattice when the model left the lattice's size range, and the mesh is
// copied out for the UI thread. Resolution 128, the app's default. Not timed there: the GL
// upload; the frame of an orbit is BM_OrbitFrame below.
//   BM_StrokeToMesh/0: stroke release -> sketcher (filter, fit, template, add) -> the full
//     mesh, the first shape of an empty scene (no lattice yet: the coarse mesh, then the full).
//   BM_StrokeToMesh/1: a stroke blended onto a sketched body (surface placement; incremental).
//   BM_StrokeToCoarseMesh: the same first stroke up to the worker's coarse first mesh (half
//     the resolution), which it publishes before the full one when it builds a new lattice.
//   BM_DragGremlin/N: one pointer move of a drag: the translation of one gremlin primitive
//     set through the drag's open EditHistory group (as the canvas move handle does), then the
//     incremental re-mesh. N = 0: the last point primitive (a claw tip); 1: "chest".
//   BM_OrbitFrame/N: one frame of orbiting the gremlin's mesh with the modeler's own GL code
//     (ViewCamera, MeshView) in an EGL context without a display; N = 0 the CPU side
//     (camera update + draw-call submission), 1 the whole frame on Mesa's llvmpipe.
//   BM_OrbitCamera: the camera update and the frame's matrices alone, without GL.
//   BM_ReliefStrokeToShell/N: a relief stroke (the cat mask's stroke N) to the first shell the
//     worker publishes.
//   BM_EditOnScreen/N: from a drag's pointer move (BM_DragGremlin/N) to the mesh on screen:
//     the re-mesh, the changed bricks' pieces (MeshPieces), MeshView::apply uploading their
//     buffer ranges and the frame drawn, to glFinish, on Mesa's llvmpipe.
//   BM_UploadAfterEdit/part/pieces: the UI thread's upload of an edit's result alone: the
//     whole mesh (pieces:0, as before per-brick buffers) or the changed bricks' ranges.
//   BM_TapGremlin/N: a tap on the gremlin (its camera, 1280x800, a pixel on the chest): the
//     ray cast and the primitive under it, as Modeler::tapSelect does. N = 0: the first tap
//     after an edit (the surface query is built: compile and tracer); 1: a later tap (the
//     query kept for the tree's revision). BM_TapGremlinRenderer: the same through an exact
//     render::Renderer built for the tap, as the modeler did before the view layer.
// Run: build/bench/bench_app --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <optional>
#include <random>

#include "blot/blobtree/edit.h"
#include "blot/blobtree/scene.h"
#include "blot/polygonize/mesher.h"
#include "blot/render/renderer.h"
#include "blot/sketch/sketcher.h"
#include "blot/sketch/stroke_file.h"
#include "blot/view/surface_query.h"

#ifdef BLOT_BENCH_EGL
#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <string>

#include "mesh_view.h"    // app/src/gui: the modeler's GL mesh view and camera
#include "view_camera.h"
#endif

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
  view::View view;  // 1280 x 800, the default camera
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

// A relief stroke in the modeler, to the first shell the worker publishes: the cat mask's
// strokes before stroke N are replayed (not timed), then stroke N goes through the sketcher
// (the relief's Poisson solve) and the worker meshes the result: the coarse first mesh when
// the stroke made a new model (N = 0, the boundary in an empty scene), else the incremental
// update. N = 0: the outer boundary; 1: a hole (another boundary stroke); 3: a hard bump;
// 4: a soft bump; 8: a feature line.
void BM_ReliefStrokeToShell(benchmark::State& state) {
  const sketch::StrokeFile f = sketch::loadStrokeFile(std::string(BLOT_SOURCE_DIR) + "/scenes/relief/cat_mask.strokes.json");
  const std::size_t n = std::size_t(state.range(0));
  std::size_t bricks = 0;
  for (auto _ : state) {
    state.PauseTiming();
    Tree tree;
    EditHistory history(tree);
    sketch::Sketcher sketcher(history, f.view);
    for (std::size_t i = 0; i < n; ++i) sketcher.apply(f.strokes[i], i);
    std::unique_ptr<polygonize::Mesher> mesher;
    if (n > 0) workerMesh(mesher, tree, Box3{});  // the mesh shown before the stroke
    state.ResumeTiming();
    const sketch::SketchResult r = sketcher.apply(f.strokes[n], n);
    Tree request = tree;
    std::shared_ptr<const polygonize::Mesh> shell;
    if (mesher) {
      shell = std::make_shared<const polygonize::Mesh>(mesher->update(request, r.dirty));
      bricks = mesher->stats().bricksMeshed;
    } else {
      polygonize::MeshOptions o;
      o.resolution = kResolution / 2;
      polygonize::Mesher coarse(request, o);
      shell = std::make_shared<const polygonize::Mesh>(coarse.remesh(request));
      bricks = coarse.stats().bricksMeshed;
    }
    benchmark::DoNotOptimize(shell);
  }
  state.counters["bricks_meshed"] = double(bricks);
}
BENCHMARK(BM_ReliefStrokeToShell)->Arg(0)->Arg(1)->Arg(3)->Arg(4)->Arg(8)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_StrokeToCoarseMesh(benchmark::State& state) {
  view::View view;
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

// A drag of one gremlin part (0: the last point primitive, a claw tip; 1: "chest") through
// the drag's open EditHistory group, as the canvas move handle does: each step() is one
// pointer move (2 px of view-plane motion, back and forth across 20 moves) and the worker's
// incremental re-mesh of the tree copy it is sent, and returns the mesh the worker publishes.
struct GremlinDrag {
  Scene s = loadScene(std::string(BLOT_SOURCE_DIR) + "/scenes/gremlin.json");
  EditHistory h{s.tree};
  NodeId target = kNoNode;
  std::unique_ptr<polygonize::Mesher> mesher;
  Transform t0;
  int moves = 0;
  explicit GremlinDrag(int part) {
    for (NodeId id : s.tree.subtree(s.tree.root())) {
      const Node& n = s.tree.node(id);
      if (part == 0 ? n.type == NodeType::Point : n.name == "chest") target = id;
    }
    workerMesh(mesher, s.tree, Box3{});
    t0 = s.tree.node(target).transform.value_or(Transform{});
    h.beginGroup("drag");  // one drag = one undo step
  }
  ~GremlinDrag() { h.endGroup(); }
  std::shared_ptr<const polygonize::Mesh> step() {
    Transform t = t0;
    t.translate.x += 0.01 * double(moves < 10 ? moves : 20 - moves);
    moves = (moves + 1) % 20;
    EditResult r = h.setTransform(target, t);
    Tree request = s.tree;
    return std::make_shared<const polygonize::Mesh>(workerMesh(mesher, request, r.dirty));
  }
};

void BM_DragGremlin(benchmark::State& state) {
  GremlinDrag drag(int(state.range(0)));
  std::size_t bricks = 0;
  for (auto _ : state) {
    auto mesh = drag.step();
    bricks = drag.mesher->stats().bricksMeshed;
    benchmark::DoNotOptimize(mesh);
  }
  state.counters["bricks_meshed"] = double(bricks);
  state.counters["updates_per_s"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_DragGremlin)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// The gremlin and the pixel of the tap.
const Scene& gremlin() {
  static Scene s = loadScene(std::string(BLOT_SOURCE_DIR) + "/scenes/gremlin.json");
  return s;
}
view::View tapView() { return view::View{1280, 800, gremlin().camera}; }
constexpr double kTapX = 640, kTapY = 420;

void BM_TapGremlin(benchmark::State& state) {
  const Tree& t = gremlin().tree;
  const view::Ray ray = view::ViewRays(tapView()).ray(kTapX, kTapY);
  std::optional<view::SurfaceQuery> kept;
  if (state.range(0) == 1) kept.emplace(t);
  NodeId picked = kNoNode;
  for (auto _ : state) {
    std::optional<view::SurfaceQuery> fresh;
    if (state.range(0) == 0) fresh.emplace(t);
    const view::SurfaceQuery& q = fresh ? *fresh : *kept;
    if (std::optional<double> d = q.cast(ray)) picked = view::primitiveAt(t, ray.at(*d));
    benchmark::DoNotOptimize(picked);
  }
  if (picked == kNoNode) state.SkipWithError("the tap missed the gremlin");
}
BENCHMARK(BM_TapGremlin)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_TapGremlinRenderer(benchmark::State& state) {
  const Tree& t = gremlin().tree;
  render::RenderOptions ro;
  ro.exact = true;
  NodeId picked = kNoNode;
  for (auto _ : state) {
    render::Renderer r(t, ro);
    picked = r.pick(tapView(), kTapX, kTapY).primitive;
    benchmark::DoNotOptimize(picked);
  }
  if (picked == kNoNode) state.SkipWithError("the tap missed the gremlin");
}
BENCHMARK(BM_TapGremlinRenderer)->Unit(benchmark::kMillisecond)->UseRealTime();

#ifdef BLOT_BENCH_EGL
// An OpenGL 3.3 core context without a display: Mesa's EGL on the surfaceless platform
// (EGL_MESA_platform_surfaceless), drawing into a 1280 x 800 framebuffer object, the
// modeler's default window. The renderer is whatever Mesa picks (llvmpipe here).
struct HeadlessGl {
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
  GLuint fbo = 0, color = 0, depth = 0;
  std::string error, renderer;

  HeadlessGl(int w, int h) {
    auto getPlatformDisplay = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
    if (getPlatformDisplay) display = getPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    EGLint major = 0, minor = 0;
    if (display == EGL_NO_DISPLAY || !eglInitialize(display, &major, &minor)) {
      error = "no EGL surfaceless display (Mesa's EGL_MESA_platform_surfaceless)";
      return;
    }
    eglBindAPI(EGL_OPENGL_API);
    const EGLint configAttr[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
    EGLConfig config = nullptr;
    EGLint n = 0;
    eglChooseConfig(display, configAttr, &config, 1, &n);
    const EGLint contextAttr[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 3, EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                  EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
    context = eglCreateContext(display, n ? config : EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, contextAttr);
    if (context == EGL_NO_CONTEXT || !eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context)) {
      error = "no OpenGL 3.3 core context from EGL";
      return;
    }
    renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    // The window's framebuffer: colour and depth renderbuffers.
    glGenFramebuffers(1, &fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glGenRenderbuffers(1, &color);
    glBindRenderbuffer(GL_RENDERBUFFER, color);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w, h);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color);
    glGenRenderbuffers(1, &depth);
    glBindRenderbuffer(GL_RENDERBUFFER, depth);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, w, h);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) error = "the framebuffer object is incomplete";
  }
  ~HeadlessGl() {
    if (context != EGL_NO_CONTEXT) {
      glDeleteFramebuffers(1, &fbo);
      glDeleteRenderbuffers(1, &color);
      glDeleteRenderbuffers(1, &depth);
      eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      eglDestroyContext(display, context);
    }
    if (display != EGL_NO_DISPLAY) eglTerminate(display);
  }
};

// One frame of orbiting the gremlin, as the modeler draws it (Modeler::frame): the orbit
// drag's camera update (ViewCamera::orbit, 0.01 rad of yaw per pointer move, as the orbit
// disc turns it per pixel) and MeshView::draw — clear, background, matrices, one
// glDrawElements of the gremlin's mesh at the app's resolution 128. Arg 0: the CPU side
// only, glFinish outside the timing (the driver's rasterizing is not counted); arg 1: the
// whole frame to glFinish, with Mesa's software rasterizer (llvmpipe), not a GPU; arg 2:
// the CPU side of a frame without the model (clear and background only), for comparison.
void BM_OrbitFrame(benchmark::State& state) {
  const bool finish = state.range(0) == 1, noModel = state.range(0) == 2;
  constexpr int kW = 1280, kH = 800;
  HeadlessGl gl(kW, kH);
  if (!gl.error.empty()) {
    state.SkipWithError(gl.error.c_str());
    return;
  }
  Scene s = loadScene(std::string(BLOT_SOURCE_DIR) + "/scenes/gremlin.json");
  polygonize::MeshOptions o;
  o.resolution = kResolution;
  const polygonize::Mesh mesh = polygonize::polygonize(s.tree, o);
  Box3 bounds;
  for (const auto& p : mesh.positions) bounds.extend(mesh.origin + Vec3{p.x, p.y, p.z});
  app::gui::MeshView view;
  view.upload(noModel ? polygonize::Mesh{} : mesh);
  app::gui::ViewCamera camera(s.camera);
  glFinish();
  for (auto _ : state) {
    camera.orbit(0.01, 0);
    view.draw(camera, bounds, kW, kH, double(kW) / kH);
    if (finish) {
      glFinish();
    } else {
      state.PauseTiming();
      glFinish();
      state.ResumeTiming();
    }
  }
  state.counters["triangles"] = noModel ? 0.0 : double(mesh.triangleCount());
  state.SetLabel(gl.renderer);
}
BENCHMARK(BM_OrbitFrame)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond)->UseRealTime();

// From an edit to the updated mesh on screen: the drag's pointer move and incremental re-mesh
// (GremlinDrag), the worker's pieces of it, the UI thread's upload of their ranges
// (MeshView::apply; counter uploaded_kB per edit) and one frame
// drawn with it (frame:1; frame:0 stops after the upload), to glFinish (Mesa's llvmpipe
// rasterizes on the CPU: a GPU would be faster).
// The drag of part range(0) with the modeler's mesh view in a headless context, the first mesh
// shown; skips the benchmark without a context.
struct DragOnScreen {
  static constexpr int kW = 1280, kH = 800;
  HeadlessGl gl{kW, kH};
  std::optional<GremlinDrag> drag;
  std::optional<app::gui::MeshView> view;
  explicit DragOnScreen(benchmark::State& state) {
    if (!gl.error.empty()) {
      state.SkipWithError(gl.error.c_str());
      return;
    }
    drag.emplace(int(state.range(0)));
    view.emplace();
    view->apply(app::gui::MeshPieces::changedIn(*drag->mesher));
  }
};

void BM_EditOnScreen(benchmark::State& state) {
  DragOnScreen on(state);
  if (!on.view) return;
  constexpr int kW = DragOnScreen::kW, kH = DragOnScreen::kH;
  GremlinDrag& drag = *on.drag;
  app::gui::MeshView& view = *on.view;
  const bool frame = state.range(1) == 1;
  app::gui::ViewCamera camera(drag.s.camera);
  const Box3 bounds = drag.s.tree.worldBounds();
  double uploaded = 0;
  for (auto _ : state) {
    auto mesh = drag.step();
    // The worker's pieces of the update, and the UI thread's upload of their ranges.
    view.apply(app::gui::MeshPieces::changedIn(*drag.mesher));
    uploaded += double(view.uploadedBytes());
    if (frame) view.draw(camera, bounds, kW, kH, double(kW) / kH);
    glFinish();
  }
  state.counters["uploaded_kB"] = uploaded / 1024 / double(state.iterations());
  state.SetLabel(on.gl.renderer);
}
BENCHMARK(BM_EditOnScreen)->ArgsProduct({{0, 1}, {0, 1}})->ArgNames({"part", "frame"})->Unit(benchmark::kMillisecond)->UseRealTime();

// The UI thread's share of an edit: uploading the worker's result, as the whole mesh
// (MeshView::upload, what the modeler did before per-brick buffers; pieces:0) or as the
// changed bricks' ranges (MeshView::apply; pieces:1), to glFinish. The re-mesh is not timed.
void BM_UploadAfterEdit(benchmark::State& state) {
  DragOnScreen on(state);
  if (!on.view) return;
  GremlinDrag& drag = *on.drag;
  app::gui::MeshView& view = *on.view;
  const bool pieces = state.range(1) == 1;
  double uploaded = 0;
  for (auto _ : state) {
    state.PauseTiming();
    auto mesh = drag.step();
    app::gui::MeshPieces p = app::gui::MeshPieces::changedIn(*drag.mesher);
    state.ResumeTiming();
    if (pieces) view.apply(p);
    else view.upload(*mesh);
    glFinish();
    uploaded += double(view.uploadedBytes());
  }
  state.counters["uploaded_kB"] = uploaded / 1024 / double(state.iterations());
}
BENCHMARK(BM_UploadAfterEdit)->ArgsProduct({{0, 1}, {0, 1}})->ArgNames({"part", "pieces"})->Unit(benchmark::kMillisecond)->UseRealTime();

// The modeler's own CPU work per orbit frame without the driver: the camera update and the
// matrices MeshView::draw hands to GL (view, projection bracketing the model, their product).
void BM_OrbitCamera(benchmark::State& state) {
  Scene s = loadScene(std::string(BLOT_SOURCE_DIR) + "/scenes/gremlin.json");
  const Box3 bounds = s.tree.worldBounds();
  app::gui::ViewCamera camera(s.camera);
  for (auto _ : state) {
    camera.orbit(0.01, 0);
    const app::gui::Mat4 view = camera.viewMatrix();
    benchmark::DoNotOptimize(app::gui::multiply(camera.projectionMatrix(1280.0 / 800, bounds), view));
  }
}
BENCHMARK(BM_OrbitCamera)->Unit(benchmark::kNanosecond);
#endif

}  // namespace

BENCHMARK_MAIN();
