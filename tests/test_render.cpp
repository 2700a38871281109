// The ray-traced renderer (render/renderer.h): silhouettes against the analytic disc of a
// point primitive, mesh and exact-field renders of the bundled scenes against each other,
// picking (primitive ids through transforms and warps), shadows where the geometry casts
// them, determinism across runs and thread counts, scene lights and their errors, PNG output,
// and option checks.
#include <gtest/gtest.h>
#include <png.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "blot/blobtree/error.h"
#include "blot/blobtree/eval_reference.h"
#include "blot/blobtree/json.h"
#include "blot/blobtree/scene.h"
#include "blot/render/image.h"
#include "blot/render/renderer.h"
#include "blot/sketch/sketcher.h"
#include "blot/sketch/stroke_file.h"
#include "blot/view/view.h"
#include "test_files.h"
#include "tree_gen.h"

using namespace blot::blobtree;
using blot::render::Image;
using blot::render::Light;
using blot::render::Pick;
using blot::render::RenderOptions;
using blot::render::Renderer;
using blot::view::View;
using blot::view::ViewRays;
using blot::test::combineNodes;

namespace {

constexpr double kPi = std::numbers::pi;
const Vec3 kMagenta{1, 0, 1};  // a background no shaded surface can have

std::string scenePath(const std::string& name) { return std::string(BLOT_SOURCE_DIR) + "/scenes/" + name; }

Node point(const Vec3& c, double R, std::optional<Color> color = std::nullopt) {
  Node n = makeNode(NodeType::Point);
  n.center = c;
  n.radius = R;
  n.color = color;
  return n;
}

View orthoView(int w, int h, const Vec3& eye, const Vec3& target, double height, const Vec3& up = {0, 1, 0}) {
  View v;
  v.width = w, v.height = h;
  v.camera.eye = eye, v.camera.target = target, v.camera.up = up;
  v.camera.projection = Camera::Projection::Orthographic;
  v.camera.height = height;
  return v;
}

// Options for comparisons: the view's size, no ambient occlusion (no sampling noise), a flat
// magenta background so that coverage is "differs from magenta".
RenderOptions testOptions(const View& v, bool exact) {
  RenderOptions o;
  o.width = v.width, o.height = v.height;
  o.exact = exact;
  o.aoSamples = 0;
  o.backgroundTop = o.backgroundBottom = kMagenta;
  return o;
}

bool isBackground(const Image& img, int x, int y) {
  Vec3 c = img.at(x, y);
  return c.x == float(kMagenta.x) && c.y == float(kMagenta.y) && c.z == float(kMagenta.z);
}

double luminance(const Vec3& c) { return (c.x + c.y + c.z) / 3; }

const char* pathName(bool exact) { return exact ? "exact" : "mesh"; }

// A small tree builder: nodes get fresh ids in the order they are added.
struct Builder {
  Tree t;
  NodeId add(Node n, std::vector<NodeId> children = {}) {
    n.id = t.allocateId();
    n.children = std::move(children);
    t.put(n);
    return n.id;
  }
  Tree finish(NodeId root) {
    t.setRoot(root);
    t.relink();
    t.checkInvariants();
    return t;
  }
};

// "FILE:LINE:COL" of the first occurrence of `needle` in `text` (1-based).
std::string locationOf(const std::string& file, const std::string& text, const std::string& needle) {
  std::size_t at = text.find(needle);
  EXPECT_NE(at, std::string::npos) << needle;
  int line = 1, col = 1;
  for (std::size_t i = 0; i < at; ++i) {
    if (text[i] == '\n') ++line, col = 1;
    else ++col;
  }
  return file + ":" + std::to_string(line) + ":" + std::to_string(col);
}

}  // namespace

// ---- 1. Silhouette of a point primitive ---------------------------------------------------

// An orthographic view of a lone point primitive is the disc of radius 0.4542 R about the
// projected centre: every pixel whose centre is more than 1 px inside the circle is covered,
// every one more than 1 px outside is background. Checked on the rendered image and on
// Renderer::trace through every pixel centre (the same rays), for a view along an axis and an
// oblique one, on both paths.
TEST(RenderDisc, OrthographicPointCoversTheAnalyticDisc) {
  const Vec3 c{0.3, -0.2, 0.1};
  const double R = 1.5, r = kernelIsoRadius(Kernel::Wyvill) * R;
  Tree tree = combineNodes(NodeType::Blend, {point(c, R)});
  for (Vec3 eye : {Vec3{0, 0, 6}, Vec3{3, 2.5, 4}}) {
    View view = orthoView(120, 100, eye, {0, 0, 0}, 3.0);
    ViewRays rays(view);
    const Vec2 cp = rays.project(c);
    const double rpx = r / rays.pixelSize(c);
    for (bool exact : {false, true}) {
      SCOPED_TRACE(std::string(pathName(exact)) + ", eye " + std::to_string(eye.x));
      Renderer renderer(tree, testOptions(view, exact));
      Image img = renderer.render(view, blot::render::defaultLights(view.camera));
      ASSERT_EQ(img.width, 120);
      ASSERT_EQ(img.height, 100);
      int inside = 0, outside = 0, missed = 0, spurious = 0, covered = 0, disagree = 0;
      double worstRadius = 0;
      for (int y = 0; y < view.height; ++y)
        for (int x = 0; x < view.width; ++x) {
          const double d = std::hypot(x + 0.5 - cp.x, y + 0.5 - cp.y);
          const bool hit = !isBackground(img, x, y);
          covered += hit;
          auto p = renderer.trace(rays.ray(x + 0.5, y + 0.5));
          disagree += bool(p) != hit;
          if (p) worstRadius = std::max(worstRadius, std::abs(length(p->point - c) - r));
          if (d < rpx - 1) ++inside, missed += !hit;
          if (d > rpx + 1) ++outside, spurious += hit;
        }
      EXPECT_GT(inside, 1000);
      EXPECT_GT(outside, 5000);
      EXPECT_EQ(missed, 0) << "pixels well inside the disc not covered";
      EXPECT_EQ(spurious, 0) << "pixels well outside the disc covered";
      EXPECT_EQ(disagree, 0) << "Renderer::trace and the image disagree";
      EXPECT_NEAR(covered, kPi * rpx * rpx, 2 * kPi * rpx);
      // Hits lie on the sphere.
      EXPECT_LT(worstRadius, exact ? 1e-3 * R : 5e-3 * R);
      // Over the centre, the normal faces the viewer.
      auto mid = renderer.trace(rays.ray(cp.x, cp.y));
      ASSERT_TRUE(mid.has_value());
      EXPECT_GT(dot(mid->normal, -rays.forward()), 0.99);
      EXPECT_NEAR(length(mid->point - c), r, 5e-3 * R);
    }
  }
}

// The same in perspective, with the sphere on the view axis: its outline is the circle whose
// rays are tangent to the sphere, of angular radius asin(r / D).
TEST(RenderDisc, PerspectivePointCoversTheTangentCone) {
  const Vec3 c{0, 0, 0};
  const double R = 1.2, r = kernelIsoRadius(Kernel::Wyvill) * R;
  Tree tree = combineNodes(NodeType::Blend, {point(c, R)});
  View view;
  view.width = 100, view.height = 80;
  view.camera.eye = {1.5, 2, 4};
  view.camera.target = c;
  view.camera.fov = 30;
  ViewRays rays(view);
  const double D = length(view.camera.eye - c);
  const double rpx = std::tan(std::asin(r / D)) / std::tan(view.camera.fov * kPi / 360) * 0.5 * view.height;
  const Vec2 cp = rays.project(c);
  for (bool exact : {false, true}) {
    SCOPED_TRACE(pathName(exact));
    Renderer renderer(tree, testOptions(view, exact));
    Image img = renderer.render(view, blot::render::defaultLights(view.camera));
    int missed = 0, spurious = 0;
    for (int y = 0; y < view.height; ++y)
      for (int x = 0; x < view.width; ++x) {
        const double d = std::hypot(x + 0.5 - cp.x, y + 0.5 - cp.y);
        const bool hit = !isBackground(img, x, y);
        if (d < rpx - 1) missed += !hit;
        if (d > rpx + 1) spurious += hit;
      }
    EXPECT_EQ(missed, 0);
    EXPECT_EQ(spurious, 0);
  }
}

// Rays that pass exactly through the lattice planes of the mesh (pixel centres at multiples
// of the polygonizer's cell size, as with this orthographic view: pixel 0.011, cell 4/192)
// meet the shared edges of its triangles. They must still stop at the front surface, not
// leak through to the back of the sphere (which then shades as a dark, wrongly lit pixel and
// lets shadow rays through).
TEST(RenderDisc, MeshRaysDoNotLeakThroughSharedEdges) {
  const double R = 2, r = kernelIsoRadius(Kernel::Wyvill) * R;
  Tree tree = combineNodes(NodeType::Blend, {point({0, 0, 0}, R)});
  View view = orthoView(200, 200, {0, 0, 6}, {0, 0, 0}, 2.2);
  ViewRays rays(view);
  for (int res : {128, 192, 256}) {
    SCOPED_TRACE("mesh resolution " + std::to_string(res));
    RenderOptions o = testOptions(view, false);
    o.meshResolution = res;
    Renderer renderer(tree, o);
    int leaks = 0, checked = 0;
    for (int y = 0; y < view.height; ++y)
      for (int x = 0; x < view.width; ++x) {
        const blot::view::Ray ray = rays.ray(x + 0.5, y + 0.5);
        const double rho = std::hypot(ray.origin.x, ray.origin.y);
        if (rho > r - 0.02) continue;
        ++checked;
        auto p = renderer.trace(ray);
        const double front = 6 - std::sqrt(r * r - rho * rho);
        if (!p || std::abs(p->distance - front) > 0.01) {
          if (++leaks <= 3)
            ADD_FAILURE() << "pixel " << x << "," << y << ": hit at t = " << (p ? p->distance : -1) << ", the front is at "
                          << front;
        }
      }
    EXPECT_GT(checked, 20000);
    EXPECT_EQ(leaks, 0);
  }
}

// ---- 2. Mesh and exact renders agree ----------------------------------------------------

namespace {

struct Agreement {
  double coverageDiff = 0;   // fraction of all pixels covered in one image only
  double colourClose = 0;    // fraction of the pixels covered in both within the tolerance
  int both = 0;
};

// Colours compared as 8-bit sRGB codes: "close" is every channel within `tol` codes.
Agreement compare(const Image& a, const Image& b, int tol) {
  Agreement g;
  int diff = 0, close = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      const bool ha = !isBackground(a, x, y), hb = !isBackground(b, x, y);
      if (ha != hb) ++diff;
      if (!ha || !hb) continue;
      ++g.both;
      Vec3 ca = a.at(x, y), cb = b.at(x, y);
      int worst = 0;
      for (int k = 0; k < 3; ++k)
        worst = std::max(worst, std::abs(int(blot::render::encodeSrgb(float(ca[k]))) - int(blot::render::encodeSrgb(float(cb[k])))));
      close += worst <= tol;
    }
  g.coverageDiff = double(diff) / (a.width * a.height);
  g.colourClose = g.both ? double(close) / g.both : 0;
  return g;
}

void expectPathsAgree(const Scene& scene, const std::string& name) {
  SCOPED_TRACE(name);
  View view;
  view.width = 160, view.height = 120;
  view.camera = scene.camera;
  const std::vector<Light> lights = blot::render::readLights(scene.lights, scene.camera, name);
  Renderer mesh(scene.tree, testOptions(view, false));
  Renderer exact(scene.tree, testOptions(view, true));
  Image a = mesh.render(view, lights), b = exact.render(view, lights);
  Agreement g = compare(a, b, 10);
  std::printf("  %s: %d pixels covered by both, coverage differs in %.3f%%, colours within 10/255 in %.2f%%"
              " (mesh %.3f s, exact %.3f s)\n",
              name.c_str(), g.both, 100 * g.coverageDiff, 100 * g.colourClose, mesh.stats().renderSeconds,
              exact.stats().renderSeconds);
  EXPECT_GT(g.both, 160 * 120 / 20) << "the scene should fill a good part of the view";
  EXPECT_LT(g.coverageDiff, 0.01);
  EXPECT_GT(g.colourClose, 0.95);
}

}  // namespace

TEST(RenderAgreement, MeshAndExactAgreeOnBundledScenes) {
  for (const char* name : {"jug.json", "blend.json", "union.json", "difference.json", "twist.json"})
    expectPathsAgree(loadScene(scenePath(name)), name);
}

TEST(RenderAgreement, MeshAndExactAgreeOnASketchedScene) {
  Scene scene;
  blot::sketch::playStrokes(blot::sketch::loadStrokeFile(scenePath("strokes/blend.json")), scene);
  ASSERT_FALSE(scene.tree.empty());
  expectPathsAgree(scene, "strokes/blend.json (sketched)");
}

// A colour change is not lost in the comparison: the two paths of differently coloured scenes
// do not "agree" (the comparison can fail).
TEST(RenderAgreement, ComparisonSeesAColourChange) {
  Scene s = loadScene(scenePath("blend.json"));
  View view;
  view.width = 80, view.height = 60;
  view.camera = s.camera;
  Tree grey = combineNodes(NodeType::Blend, {point({-0.4, 0, 0}, 1.8), point({0.4, 0.1, 0}, 1.5)});
  Renderer a(s.tree, testOptions(view, false)), b(grey, testOptions(view, false));
  auto lights = blot::render::defaultLights(view.camera);
  Agreement g = compare(a.render(view, lights), b.render(view, lights), 10);
  EXPECT_LT(g.coverageDiff, 0.01);
  EXPECT_LT(g.colourClose, 0.5);
}

// ---- 3. Picking ---------------------------------------------------------------------------

namespace {

// Picks over both primitives and the background, checking ids, points on the surface and
// normals towards the viewer.
void expectPicks(const Tree& tree, const View& view, const std::vector<std::pair<Vec3, NodeId>>& targets) {
  ReferenceEvaluator ref(tree);
  ViewRays rays(view);
  for (bool exact : {false, true}) {
    SCOPED_TRACE(pathName(exact));
    Renderer renderer(tree, testOptions(view, exact));
    for (const auto& [centre, id] : targets) {
      Vec2 px = rays.project(centre);
      ASSERT_TRUE(px.x > 0 && px.x < view.width && px.y > 0 && px.y < view.height);
      Pick p = renderer.pick(view, px.x, px.y);
      ASSERT_TRUE(p.hit) << "no hit over primitive " << id;
      EXPECT_EQ(p.primitive, id);
      EXPECT_NEAR(ref.value(p.point), 0.5, exact ? 2e-3 : 2e-2);
      const blot::view::Ray ray = rays.ray(px.x, px.y);
      EXPECT_LT(dot(p.normal, ray.dir), -0.9) << "the normal faces the viewer";
      EXPECT_NEAR(length(p.normal), 1, 1e-6);
      EXPECT_LT(length(ray.at(p.distance) - p.point), 1e-4);
      // The outward normal of the field: -grad f.
      Vec3 g = ref.sample(p.point).gradient;
      EXPECT_GT(dot(p.normal, -normalize(g)), 0.98);
    }
    Pick bg = renderer.pick(view, 0.5, 0.5);
    EXPECT_FALSE(bg.hit);
    EXPECT_EQ(bg.primitive, kNoNode);
  }
}

}  // namespace

TEST(RenderPick, TwoSeparatedPoints) {
  Tree tree = combineNodes(NodeType::Blend, {point({-1.1, 0, 0}, 1), point({1.1, 0.2, 0}, 1)});
  const auto& kids = tree.node(tree.root()).children;
  View view = orthoView(160, 100, {0.5, 1, 6}, {0, 0, 0}, 3.5);
  expectPicks(tree, view, {{{-1.1, 0, 0}, kids[0]}, {{1.1, 0.2, 0}, kids[1]}});
}

// Overlapping blended points: over each centre, that point contributes most.
TEST(RenderPick, BlendOfTwoPoints) {
  Tree tree = combineNodes(NodeType::Blend, {point({-0.5, 0, 0}, 1.4), point({0.6, 0.1, 0}, 1.1)});
  const auto& kids = tree.node(tree.root()).children;
  View view = orthoView(160, 100, {0, 0, 6}, {0, 0, 0}, 3.5);
  expectPicks(tree, view, {{{-0.5, 0, 0}, kids[0]}, {{0.6, 0.1, 0}, kids[1]}});
  // Between them, the larger (nearer the pick) one wins: a pixel just right of the middle
  // of the left point's half.
  ViewRays rays(view);
  Renderer r(tree, testOptions(view, true));
  Vec2 px = rays.project({-0.9, 0, 0});
  EXPECT_EQ(r.pick(view, px.x, px.y).primitive, kids[0]);
  px = rays.project({0.95, 0.1, 0});
  EXPECT_EQ(r.pick(view, px.x, px.y).primitive, kids[1]);
}

// Under a transform node (rotation, non-uniform scale, translation) the primitives are found
// where the transform puts them.
TEST(RenderPick, UnderATransformNode) {
  Builder b;
  NodeId a = b.add(point({-1, 0, 0}, 1)), c = b.add(point({1, 0, 0}, 1));
  NodeId blend = b.add(makeNode(NodeType::Blend), {a, c});
  Node tn = makeNode(NodeType::Transform);
  Transform T;
  T.translate = {0.3, 0.4, -0.2};
  T.axis = {0, 0, 1};
  T.angle = 90;  // x -> y
  T.scale = {0.9, 1.2, 1};
  tn.transform = T;
  NodeId root = b.add(tn, {blend});
  Tree tree = b.finish(root);
  const Affine M = T.matrix();
  const Vec3 wa = M.apply({-1, 0, 0}), wc = M.apply({1, 0, 0});
  EXPECT_NEAR(wa.x, 0.3, 1e-9);  // the rotation moved them onto a vertical line
  ReferenceEvaluator ref(tree);
  EXPECT_GT(ref.value(wa), 0.9);
  View view = orthoView(120, 120, {0.5, 0.5, 6}, {0.3, 0.4, 0}, 4.0);
  expectPicks(tree, view, {{wa, a}, {wc, c}});
}

// Under a twist, the primitives are found at their twisted places; evaluating them without
// the warp would find neither (both are 0 there), so the id comes from the path through the
// warp.
TEST(RenderPick, UnderATwistWarp) {
  Builder b;
  NodeId a = b.add(point({-1, 1, 0}, 1)), c = b.add(point({1, 1, 0}, 1));
  NodeId blend = b.add(makeNode(NodeType::Blend), {a, c});
  Node tw = makeNode(NodeType::Twist);
  tw.axis = {0, 1, 0};
  tw.rate = kPi / 2;  // a quarter turn at height 1
  NodeId root = b.add(tw, {blend});
  Tree tree = b.finish(root);
  // Right-hand rotation about +y by 90 degrees: (x, z) -> (x cos + z sin, -x sin + z cos).
  const Vec3 wa{0, 1, 1}, wc{0, 1, -1};
  ReferenceEvaluator ref(tree);
  ASSERT_GT(ref.value(wa), 0.9) << "twisted position of the first point";
  ASSERT_GT(ref.value(wc), 0.9) << "twisted position of the second point";
  // Seen from above.
  View view = orthoView(120, 120, {0, 6, 0}, {0, 0, 0}, 4.0, {0, 0, -1});
  expectPicks(tree, view, {{wa, a}, {wc, c}});
  // And a transform above the twist.
  Builder b2;
  NodeId a2 = b2.add(point({-1, 1, 0}, 1)), c2 = b2.add(point({1, 1, 0}, 1));
  NodeId blend2 = b2.add(makeNode(NodeType::Blend), {a2, c2});
  NodeId tw2 = b2.add(tw, {blend2});
  Node tn = makeNode(NodeType::Transform);
  Transform T;
  T.translate = {0.5, -0.5, 0.25};
  tn.transform = T;
  Tree tree2 = b2.finish(b2.add(tn, {tw2}));
  expectPicks(tree2, view, {{wa + T.translate, a2}, {wc + T.translate, c2}});
}

// ---- 4. Shadows ---------------------------------------------------------------------------

namespace {

// A small sphere (centre (0, 1.2, 0), surface radius 0.2725) above a wide flat disc (top at
// y = 0.2271), seen from above at an angle.
Tree shadowScene() {
  Node ground = makeNode(NodeType::Disc);
  ground.center = {0, 0, 0};
  ground.normal = {0, 1, 0};
  ground.disc_radius = 3;
  ground.radius = 0.5;
  return combineNodes(NodeType::Union, {point({0, 1.2, 0}, 0.6), ground});
}
constexpr double kGroundTop = 0.5 * 0.4542;
constexpr double kBall = 0.6 * 0.4542;

struct GroundSample {
  double x;
  double lum;
};

// Luminance of the ground along the line z = 0, y = top, for x in [x0, x1].
std::vector<GroundSample> groundLine(Renderer& r, const View& view, const std::vector<Light>& lights, double x0, double x1) {
  Image img = r.render(view, lights);
  ViewRays rays(view);
  std::vector<GroundSample> out;
  for (double x = x0; x <= x1 + 1e-9; x += 0.02) {
    Vec2 p = rays.project({x, kGroundTop, 0});
    const int px = int(std::floor(p.x)), py = int(std::floor(p.y));
    auto hit = r.trace(rays.ray(px + 0.5, py + 0.5));
    EXPECT_TRUE(hit && std::abs(hit->point.y - kGroundTop) < 0.01) << "the pixel at x = " << x << " shows the ground";
    // The x of the ground point actually under the pixel centre.
    out.push_back({hit ? hit->point.x : x, luminance(img.at(px, py))});
  }
  return out;
}

}  // namespace

TEST(RenderShadow, ABallShadowsTheGroundBelowIt) {
  Tree tree = shadowScene();
  View view = orthoView(200, 150, {0, 5, 6}, {0, 0, 0}, 5.0);
  const double margin = 2.5 * ViewRays(view).pixelSize({0, 0, 0});
  Light down;  // towards the light: straight up, so the light shines straight down
  down.direction = {0, 1, 0};
  Light slanted;
  slanted.direction = {1, 1, 0};  // from the upper right: the shadow moves to -x
  for (bool exact : {false, true}) {
    SCOPED_TRACE(pathName(exact));
    RenderOptions o = testOptions(view, exact);
    Renderer r(tree, o);
    // Straight down: the shadow is the ball's disc, |x| < 0.2725.
    auto line = groundLine(r, view, {down}, -1.2, 1.2);
    const double far = line.front().lum;
    EXPECT_NEAR(line.back().lum, far, 0.02);
    int shadowed = 0, lit = 0;
    for (const GroundSample& s : line) {
      if (std::abs(s.x) < kBall - margin) {
        EXPECT_LT(s.lum, 0.4 * far) << "x = " << s.x;
        ++shadowed;
      }
      if (std::abs(s.x) > kBall + margin) {
        EXPECT_NEAR(s.lum, far, 0.03) << "x = " << s.x;
        ++lit;
      }
    }
    EXPECT_GE(shadowed, 15);
    EXPECT_GE(lit, 80);
    // Slanted at 45 degrees: the shadow is centred on x = -(1.2 - top) and stretched by
    // sqrt(2) along x; the ground under the ball is lit.
    const double cx = -(1.2 - kGroundTop), half = kBall * std::sqrt(2.0);
    line = groundLine(r, view, {slanted}, -2.2, 1.2);
    const double farS = line.back().lum;
    shadowed = lit = 0;
    for (const GroundSample& s : line) {
      if (std::abs(s.x - cx) < half - margin) {
        EXPECT_LT(s.lum, 0.45 * farS) << "x = " << s.x;
        ++shadowed;
      }
      if (std::abs(s.x - cx) > half + margin) {
        EXPECT_NEAR(s.lum, farS, 0.03) << "x = " << s.x;
        ++lit;
      }
    }
    EXPECT_GE(shadowed, 25);
    EXPECT_GE(lit, 80);
    // Without shadows, the ground under the ball is as bright as far from it.
    o.shadows = false;
    Renderer flat(tree, o);
    line = groundLine(flat, view, {down}, -1.2, 1.2);
    for (const GroundSample& s : line) EXPECT_NEAR(s.lum, line.front().lum, 0.03) << "x = " << s.x;
    // A light with shadows switched off casts none either.
    Light noShadow = down;
    noShadow.shadows = false;
    line = groundLine(r, view, {noShadow}, -1.2, 1.2);
    for (const GroundSample& s : line) EXPECT_NEAR(s.lum, line.front().lum, 0.03) << "x = " << s.x;
  }
}

// ---- 5. Determinism -----------------------------------------------------------------------

namespace {

bool identical(const Image& a, const Image& b) {
  return a.width == b.width && a.height == b.height && a.rgb.size() == b.rgb.size() &&
         std::memcmp(a.rgb.data(), b.rgb.data(), a.rgb.size() * sizeof(float)) == 0;
}

}  // namespace

TEST(RenderDeterminism, SameImageEveryTimeAndOnAnyThreadCount) {
  Scene scene = loadScene(scenePath("jug.json"));
  View view;
  view.width = 96, view.height = 72;
  view.camera = scene.camera;
  const auto lights = blot::render::readLights(scene.lights, scene.camera);
  for (bool exact : {false, true}) {
    SCOPED_TRACE(pathName(exact));
    RenderOptions o;
    o.width = view.width, o.height = view.height;
    o.exact = exact;
    o.aoSamples = 6;
    o.supersample = 2;
    Renderer r(scene.tree, o);
    Image first = r.render(view, lights);
    Image again = r.render(view, lights);
    EXPECT_TRUE(identical(first, again)) << "the same renderer twice";
    Renderer r2(scene.tree, o);
    EXPECT_TRUE(identical(first, r2.render(view, lights))) << "a second renderer";
    Image one, two;
    {
      tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 1);
      one = r.render(view, lights);
    }
    {
      tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 2);
      two = r.render(view, lights);
    }
    EXPECT_TRUE(identical(one, two)) << "1 thread against 2";
    EXPECT_TRUE(identical(first, one)) << "1 thread against the default";
    // The seed drives the ambient-occlusion samples: another seed gives another image.
    o.seed = 12345;
    Renderer r3(scene.tree, o);
    EXPECT_FALSE(identical(first, r3.render(view, lights)));
  }
}

// ---- 6. Lights ----------------------------------------------------------------------------

namespace {

const std::string kLightsFile = "lights.json";

std::string sceneWithLights(const std::string& lights) {
  return "{\"format\": \"blot-scene\", \"version\": 1, \"root\": null,\n"
         " \"camera\": {\"eye\": [0, 0, 5]},\n"
         " \"lights\": " + lights + "}\n";
}

// readLights on the scene's "lights" fails at the first occurrence of `at` with `message`.
void expectLightsError(const std::string& lights, const std::string& at, const std::string& message) {
  SCOPED_TRACE(lights);
  const std::string text = sceneWithLights(lights);
  Scene s = parseScene(text, kLightsFile);
  try {
    blot::render::readLights(s.lights, s.camera, kLightsFile);
    ADD_FAILURE() << "no error";
  } catch (const blot::Error& e) {
    const std::string what = e.what(), loc = locationOf(kLightsFile, text, at);
    EXPECT_EQ(what.rfind(loc + ": ", 0), 0u) << what << " (expected at " << loc << ")";
    EXPECT_NE(what.find(message), std::string::npos) << what;
  }
}

}  // namespace

TEST(RenderLights, ErrorsAreLocated) {
  expectLightsError("{\"direction\": [0, 1, 0]}", "{\"direction\"", "lights must be");
  expectLightsError("[1]", "1]", "lights[0] must be");
  expectLightsError("[{\"direction\": [0, 1, 0], \"colour\": [1, 1, 1]}]", "[1, 1, 1]", "unknown key \"colour\"");
  expectLightsError("[{\"color\": [1, 1, 1]}]", "{\"color\"", "missing the required key \"direction\"");
  expectLightsError("[{\"direction\": [0, 0, 0]}]", "[0, 0, 0]", "non-zero");
  expectLightsError("[{\"direction\": [0, 1]}]", "[0, 1]", "array of 3 numbers");
  expectLightsError("[{\"direction\": [0, \"up\", 0]}]", "\"up\"", "lights[0].direction[1]");
  expectLightsError("[{\"direction\": [0, 1, 0], \"space\": \"screen\"}]", "\"screen\"", "\"world\" or \"camera\"");
  expectLightsError("[{\"direction\": [0, 1, 0], \"space\": 1}]", "1}", "lights[0].space");
  expectLightsError("[{\"direction\": [0, 1, 0], \"color\": [1.5, 0, 0]}]", "[1.5, 0, 0]", "[0, 1]");
  expectLightsError("[{\"direction\": [0, 1, 0], \"color\": [0.5, -0.1, 0]}]", "[0.5, -0.1, 0]", "[0, 1]");
  expectLightsError("[{\"direction\": [0, 1, 0], \"intensity\": 101}]", "101", "intensity must be in [0, 100]");
  expectLightsError("[{\"direction\": [0, 1, 0], \"intensity\": -1}]", "-1", "intensity must be in [0, 100]");
  expectLightsError("[{\"direction\": [0, 1, 0], \"intensity\": \"bright\"}]", "\"bright\"", "intensity");
  expectLightsError("[{\"direction\": [0, 1, 0], \"shadows\": \"yes\"}]", "\"yes\"", "shadows must be");
  expectLightsError("[{\"direction\": [0, 1, 0], \"shadows\": 1}]", "1}", "shadows must be");
  // The second entry is named as such, on its own line.
  expectLightsError("[{\"direction\": [0, 1, 0]},\n  {\"direction\": [0, 1, 0], \"intensity\": 200}]", "200",
                    "lights[1].intensity");
}

TEST(RenderLights, ValuesAndDefaults) {
  const std::string text = sceneWithLights(
      "[{\"direction\": [0, 2, 0], \"color\": [1, 0.5, 0], \"intensity\": 2.5, \"shadows\": false},"
      " {\"direction\": [3, 0, 4], \"space\": \"world\"}]");
  Scene s = parseScene(text, kLightsFile);
  auto lights = blot::render::readLights(s.lights, s.camera, kLightsFile);
  ASSERT_EQ(lights.size(), 2u);
  EXPECT_NEAR(length(lights[0].direction - Vec3{0, 1, 0}), 0, 1e-12);
  EXPECT_EQ(lights[0].color, (Vec3{1, 0.5, 0}));
  EXPECT_EQ(lights[0].intensity, 2.5);
  EXPECT_FALSE(lights[0].shadows);
  EXPECT_NEAR(length(lights[1].direction - Vec3{0.6, 0, 0.8}), 0, 1e-12);
  EXPECT_EQ(lights[1].color, (Vec3{1, 1, 1}));
  EXPECT_EQ(lights[1].intensity, 1);
  EXPECT_TRUE(lights[1].shadows);
  // An empty array: no lights at all.
  Scene e = parseScene(sceneWithLights("[]"), kLightsFile);
  EXPECT_TRUE(blot::render::readLights(e.lights, e.camera).empty());

  // Null (absent): the default key, fill and rim set, placed relative to the camera.
  for (Vec3 eye : {Vec3{0, 0, 6}, Vec3{4, 3, -5}}) {
    Camera cam;
    cam.eye = eye;
    auto d = blot::render::readLights(blot::json::Value{}, cam);
    auto def = blot::render::defaultLights(cam);
    ASSERT_EQ(d.size(), 3u);
    ASSERT_EQ(def.size(), 3u);
    View v;
    v.camera = cam;
    ViewRays rays(v);
    for (std::size_t i = 0; i < 3; ++i) {
      EXPECT_EQ(d[i].direction, def[i].direction);
      EXPECT_EQ(d[i].intensity, def[i].intensity);
      EXPECT_EQ(d[i].shadows, def[i].shadows);
      EXPECT_NEAR(length(d[i].direction), 1, 1e-12);
    }
    const Vec3 towardsViewer = -rays.forward();
    EXPECT_GT(dot(d[0].direction, towardsViewer), 0) << "key light in front";
    EXPECT_GT(dot(d[0].direction, rays.up()), 0) << "key light above";
    EXPECT_LT(dot(d[0].direction, rays.right()), 0) << "key light on the left";
    EXPECT_TRUE(d[0].shadows);
    EXPECT_GT(dot(d[1].direction, rays.right()), 0) << "fill light on the right";
    EXPECT_LT(dot(d[2].direction, towardsViewer), 0) << "rim light behind";
    EXPECT_GT(d[0].intensity, d[1].intensity);
  }
}

TEST(RenderLights, CameraSpaceDirections) {
  auto one = [](const std::string& camera, const std::string& dir) {
    const std::string text = "{\"format\": \"blot-scene\", \"version\": 1, \"root\": null, \"camera\": " + camera +
                             ", \"lights\": [{\"direction\": " + dir + ", \"space\": \"camera\"}]}";
    Scene s = parseScene(text, kLightsFile);
    auto l = blot::render::readLights(s.lights, s.camera, kLightsFile);
    EXPECT_EQ(l.size(), 1u);
    return l.empty() ? Vec3{} : l[0].direction;
  };
  auto near = [](const Vec3& a, const Vec3& b) { return length(a - b) < 1e-9; };
  const std::string front = "{\"eye\": [0, 0, 5]}";
  EXPECT_TRUE(near(one(front, "[0, 0, 1]"), {0, 0, 1}));  // towards the viewer
  EXPECT_TRUE(near(one(front, "[1, 0, 0]"), {1, 0, 0}));  // right
  EXPECT_TRUE(near(one(front, "[0, 1, 0]"), {0, 1, 0}));  // up
  EXPECT_TRUE(near(one(front, "[0, 0, -3]"), {0, 0, -1}));
  // A camera on +x looking at the origin: its z is world +x, its right is world -z.
  const std::string side = "{\"eye\": [5, 0, 0]}";
  EXPECT_TRUE(near(one(side, "[0, 0, 1]"), {1, 0, 0}));
  EXPECT_TRUE(near(one(side, "[1, 0, 0]"), {0, 0, -1}));
  EXPECT_TRUE(near(one(side, "[0, 1, 0]"), {0, 1, 0}));
  // From above (+y, up = -z): camera up is world -z, z is +y.
  const std::string top = "{\"eye\": [0, 5, 0], \"up\": [0, 0, -1]}";
  EXPECT_TRUE(near(one(top, "[0, 0, 1]"), {0, 1, 0}));
  EXPECT_TRUE(near(one(top, "[0, 1, 0]"), {0, 0, -1}));
  EXPECT_TRUE(near(one(top, "[1, 1, 0]"), normalize(Vec3{1, 0, -1})));
}

// The example of docs/scene-format.md#lights reads as described there.
TEST(RenderLights, DocumentedExample) {
  const std::string doc = blot::test::readFile(std::string(BLOT_SOURCE_DIR) + "/docs/scene-format.md");
  const std::size_t section = doc.find("\n## Lights");
  ASSERT_NE(section, std::string::npos);
  const std::size_t start = doc.find("```json\n", section), end = doc.find("```", start + 8);
  ASSERT_NE(start, std::string::npos);
  ASSERT_NE(end, std::string::npos);
  const std::string text =
      "{\"format\": \"blot-scene\", \"version\": 1, \"root\": null,\n" + doc.substr(start + 8, end - start - 8) + "}";
  Scene s = parseScene(text, "doc.json");
  auto lights = blot::render::readLights(s.lights, s.camera, "doc.json");
  ASSERT_EQ(lights.size(), 2u);
  View v;
  v.camera = s.camera;
  ViewRays rays(v);
  // The first is camera relative: upper left, in front.
  EXPECT_GT(dot(lights[0].direction, rays.up()), 0);
  EXPECT_LT(dot(lights[0].direction, rays.right()), 0);
  EXPECT_GT(dot(lights[0].direction, -rays.forward()), 0);
  EXPECT_EQ(lights[0].intensity, 0.9);
  EXPECT_NEAR(length(lights[1].direction - Vec3{0, -1, 0}), 0, 1e-12);
  EXPECT_FALSE(lights[1].shadows);
}

// The scene's lights reach the image: renderScene with a single red light from the front
// gives a red sphere; an empty light list leaves only ambient light.
TEST(RenderLights, SceneLightsAreUsed) {
  auto render = [](const std::string& lights) {
    const std::string text =
        "{\"format\": \"blot-scene\", \"version\": 1, \"camera\": {\"eye\": [0, 0, 6], \"projection\": "
        "\"orthographic\", \"height\": 3},\n \"root\": {\"type\": \"point\", \"radius\": 2, \"color\": [1, 1, 1]},\n"
        " \"lights\": " + lights + "}";
    Scene s = parseScene(text, "red.json");
    RenderOptions o;
    o.width = 40, o.height = 30, o.aoSamples = 0;
    return blot::render::renderScene(s, o, nullptr, "red.json").at(20, 15);
  };
  Vec3 red = render("[{\"direction\": [0, 0, 1], \"color\": [1, 0, 0], \"space\": \"camera\"}]");
  EXPECT_GT(red.x, 0.9);
  EXPECT_LT(red.y, 0.6);
  EXPECT_NEAR(red.y, red.z, 1e-6);
  Vec3 none = render("[]");
  EXPECT_NEAR(none.x, 0.28, 1e-3);  // ambient only
  EXPECT_NEAR(none.y, 0.28, 1e-3);
  // An error in the lights names the file given to renderScene.
  try {
    Scene s = parseScene("{\"format\": \"blot-scene\", \"version\": 1, \"root\": null, \"lights\": [{}]}", "x.json");
    blot::render::renderScene(s, RenderOptions{}, nullptr, "x.json");
    ADD_FAILURE() << "no error";
  } catch (const blot::Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("x.json:1:", 0), 0u) << e.what();
  }
}

// ---- 7. PNG -------------------------------------------------------------------------------

TEST(RenderPng, SrgbEncoding) {
  using blot::render::decodeSrgb;
  using blot::render::encodeSrgb;
  EXPECT_EQ(encodeSrgb(0.f), 0);
  EXPECT_EQ(encodeSrgb(1.f), 255);
  EXPECT_EQ(encodeSrgb(-3.f), 0);
  EXPECT_EQ(encodeSrgb(7.f), 255);
  EXPECT_EQ(encodeSrgb(INFINITY), 255);
  // Linear 0.5 is about 188 in sRGB; 18% grey about 118; the linear toe below 0.0031308.
  EXPECT_NEAR(encodeSrgb(0.5f), 188, 1);
  EXPECT_NEAR(encodeSrgb(0.18f), 118, 1);
  EXPECT_EQ(encodeSrgb(0.001f), std::uint8_t(std::lround(0.001 * 12.92 * 255)));
  int prev = 0;
  for (int i = 0; i <= 10000; ++i) {
    int v = encodeSrgb(float(i) / 10000);
    ASSERT_GE(v, prev) << "monotone at " << i;
    prev = v;
  }
  for (int v = 0; v < 256; ++v) EXPECT_EQ(encodeSrgb(decodeSrgb(std::uint8_t(v))), v);
  EXPECT_EQ(decodeSrgb(0), 0.f);
  EXPECT_EQ(decodeSrgb(255), 1.f);
}

TEST(RenderPng, RoundTrip) {
  Image img(13, 7);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-0.2f, 1.2f);
  for (float& f : img.rgb) f = u(rng);
  img.set(0, 0, {0, 0, 0});
  img.set(12, 6, {1, 1, 1});
  const std::string bytes = blot::render::encodePng(img);
  ASSERT_GT(bytes.size(), 8u);
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_NE(bytes.find("sRGB"), std::string::npos) << "an sRGB chunk";
  blot::test::TempDir dir("blot_render_png");
  const std::string path = dir / "out.png";
  blot::render::writePng(img, path);
  EXPECT_EQ(blot::test::readFile(path), bytes);
  EXPECT_EQ(blot::test::listDir(dir.path()), std::vector<std::string>{"out.png"});
  Image back = blot::render::readPng(path);
  ASSERT_EQ(back.width, 13);
  ASSERT_EQ(back.height, 7);
  int wrong = 0;
  for (std::size_t i = 0; i < img.rgb.size(); ++i)
    wrong += blot::render::encodeSrgb(img.rgb[i]) != blot::render::encodeSrgb(back.rgb[i]);
  EXPECT_EQ(wrong, 0);
  // Rows are in order from the top.
  EXPECT_EQ(back.at(0, 0), (Vec3{0, 0, 0}));
  EXPECT_EQ(back.at(12, 6), (Vec3{1, 1, 1}));
  // Overwriting replaces the file.
  Image small(2, 1);
  blot::render::writePng(small, path);
  EXPECT_EQ(blot::render::readPng(path).width, 2);
}

TEST(RenderPng, Errors) {
  blot::test::TempDir dir("blot_render_png_err");
  const std::string missing = dir / "no/such/dir/out.png";
  EXPECT_THROW(blot::render::writePng(Image(4, 4), missing), blot::Error);
  EXPECT_FALSE(std::filesystem::exists(dir / "no"));
  EXPECT_TRUE(blot::test::listDir(dir.path()).empty());
  EXPECT_THROW(blot::render::encodePng(Image()), blot::Error);
  EXPECT_THROW(blot::render::readPng(dir / "absent.png"), blot::Error);
  blot::test::writeFile(dir / "text.png", "this is not a PNG file at all, just some text\n");
  EXPECT_THROW(blot::render::readPng(dir / "text.png"), blot::Error);
  // A PNG cut short.
  std::string bytes = blot::render::encodePng(Image(30, 20));
  blot::test::writeFile(dir / "short.png", bytes.substr(0, bytes.size() / 2));
  EXPECT_THROW(blot::render::readPng(dir / "short.png"), blot::Error);
  // An existing file is left as it was when the write fails.
  blot::test::writeFile(dir / "keep.png", "sentinel");
  EXPECT_THROW(blot::render::writePng(Image(), dir / "keep.png"), blot::Error);
  EXPECT_EQ(blot::test::readFile(dir / "keep.png"), "sentinel");
  EXPECT_EQ(blot::test::listDir(dir.path()), (std::vector<std::string>{"keep.png", "short.png", "text.png"}));
}

// ---- 8. Options and empty scenes -----------------------------------------------------------

TEST(RenderOptionsCheck, BadOptionsThrow) {
  Tree tree = combineNodes(NodeType::Blend, {point({0, 0, 0}, 1)});
  auto bad = [&](auto change) {
    RenderOptions o;
    o.width = 32, o.height = 24;
    change(o);
    for (bool exact : {false, true}) {
      o.exact = exact;
      EXPECT_THROW((Renderer{tree, o}), blot::Error);
    }
  };
  bad([](RenderOptions& o) { o.width = 0; });
  bad([](RenderOptions& o) { o.height = 0; });
  bad([](RenderOptions& o) { o.width = -5; });
  bad([](RenderOptions& o) { o.height = 20000; });
  bad([](RenderOptions& o) { o.width = 16385; });
  bad([](RenderOptions& o) { o.supersample = 0; });
  bad([](RenderOptions& o) { o.supersample = 9; });
  bad([](RenderOptions& o) { o.aoSamples = -1; });
  bad([](RenderOptions& o) { o.aoSamples = 257; });
  try {
    RenderOptions o;
    o.width = 0;
    Renderer r(tree, o);
    ADD_FAILURE();
  } catch (const blot::Error& e) {
    EXPECT_NE(std::string(e.what()).find("0x600"), std::string::npos) << e.what();
  }
  // The limits themselves are allowed.
  RenderOptions o;
  o.width = 1, o.height = 1, o.supersample = 8, o.aoSamples = 256;
  EXPECT_NO_THROW((Renderer{tree, o}));
}

TEST(RenderOptionsCheck, EmptySceneIsBackgroundOnly) {
  Scene scene = parseScene("{\"format\": \"blot-scene\", \"version\": 1, \"root\": null}", "empty.json");
  ASSERT_TRUE(scene.tree.empty());
  for (bool exact : {false, true}) {
    SCOPED_TRACE(pathName(exact));
    RenderOptions o;
    o.width = 37, o.height = 21, o.exact = exact;
    blot::render::RenderStats st;
    Image img = blot::render::renderScene(scene, o, &st, "empty.json");
    ASSERT_EQ(img.width, 37);
    ASSERT_EQ(img.height, 21);
    for (int y = 0; y < img.height; ++y) {
      const double a = double(y) / (img.height - 1);
      const Vec3 want = o.backgroundTop * (1 - a) + o.backgroundBottom * a;
      for (int x = 0; x < img.width; ++x) ASSERT_LT(length(img.at(x, y) - want), 1e-6) << x << "," << y;
    }
    EXPECT_EQ(st.primaryRays, 37u * 21u);
    EXPECT_EQ(st.shadowRays, 0u);
    EXPECT_EQ(st.aoRays, 0u);
    Renderer r(scene.tree, o);
    View view;
    view.width = 37, view.height = 21;
    EXPECT_FALSE(r.pick(view, 18, 10).hit);
    EXPECT_FALSE(r.trace(ViewRays(view).ray(18, 10)).has_value());
    EXPECT_EQ(r.triangleCount(), 0u);
  }
}

// Progress reaches 1, and returning false cancels with an error.
TEST(RenderOptionsCheck, ProgressAndCancel) {
  Tree tree = combineNodes(NodeType::Blend, {point({0, 0, 0}, 2)});
  View view;
  view.width = 64, view.height = 48;
  RenderOptions o = testOptions(view, false);
  double last = 0;
  int calls = 0;
  o.progress = [&](double f) {
    // (Not checked for monotony: tiles finishing together may report out of order.)
    last = std::max(last, f), ++calls;
    return true;
  };
  Renderer r(tree, o);
  r.render(view, blot::render::defaultLights(view.camera));
  EXPECT_EQ(calls, 4 * 3);  // 16x16 tiles
  EXPECT_DOUBLE_EQ(last, 1.0);
  o.progress = [](double) { return false; };
  Renderer c(tree, o);
  EXPECT_THROW(c.render(view, blot::render::defaultLights(view.camera)), blot::Error);
}

// ---- Images for compositing: transparency, flat backgrounds, depth and normal passes -------

namespace {

// A 16-bit grey PNG's samples (libpng's own reader, no transforms).
std::vector<std::uint16_t> readGray16(const std::string& bytes, int& w, int& h) {
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  struct Source {
    const std::string& b;
    std::size_t at = 8;
  } src{bytes};
  EXPECT_EQ(png_sig_cmp(reinterpret_cast<png_const_bytep>(bytes.data()), 0, 8), 0);
  png_set_read_fn(png, &src, [](png_structp p, png_bytep out, png_size_t n) {
    auto* s = static_cast<Source*>(png_get_io_ptr(p));
    std::memcpy(out, s->b.data() + s->at, n);
    s->at += n;
  });
  png_set_sig_bytes(png, 8);
  png_read_info(png, info);
  w = int(png_get_image_width(png, info)), h = int(png_get_image_height(png, info));
  EXPECT_EQ(png_get_bit_depth(png, info), 16);
  EXPECT_EQ(png_get_color_type(png, info), PNG_COLOR_TYPE_GRAY);
  std::vector<std::uint16_t> out;
  std::vector<png_byte> row(png_get_rowbytes(png, info));
  for (int y = 0; y < h; ++y) {
    png_read_row(png, row.data(), nullptr);
    for (int x = 0; x < w; ++x) out.push_back(std::uint16_t(row[2 * std::size_t(x)] << 8 | row[2 * std::size_t(x) + 1]));
  }
  png_destroy_read_struct(&png, &info, nullptr);
  return out;
}

}  // namespace

TEST(RenderCompositing, TransparentBackgroundIsTheCoverage) {
  const double R = 1.5, r = kernelIsoRadius(Kernel::Wyvill) * R;
  Tree tree = combineNodes(NodeType::Blend, {point({0, 0, 0}, R)});
  View view = orthoView(120, 100, {0, 0, 6}, {0, 0, 0}, 3.0);
  ViewRays rays(view);
  const Vec2 cp = rays.project({0, 0, 0});
  const double rpx = r / rays.pixelSize({0, 0, 0});
  for (bool exact : {false, true}) {
    SCOPED_TRACE(pathName(exact));
    RenderOptions o = testOptions(view, exact);
    o.supersample = 2;
    const Image opaque = Renderer(tree, o).render(view, blot::render::defaultLights(view.camera));
    o.transparent = true;
    const Image clear = Renderer(tree, o).render(view, blot::render::defaultLights(view.camera));
    EXPECT_TRUE(opaque.alpha.empty());
    ASSERT_EQ(clear.alpha.size(), std::size_t(120 * 100));
    double coverage = 0;
    int partial = 0, wrongInside = 0, wrongOutside = 0;
    for (int y = 0; y < view.height; ++y)
      for (int x = 0; x < view.width; ++x) {
        const float a = clear.alpha[std::size_t(y) * 120 + std::size_t(x)];
        const double d = std::hypot(x + 0.5 - cp.x, y + 0.5 - cp.y);
        coverage += a;
        partial += a > 0 && a < 1;
        if (d < rpx - 1) wrongInside += a != 1 || !(clear.at(x, y) == opaque.at(x, y));
        if (d > rpx + 1) wrongOutside += a != 0 || !(clear.at(x, y) == Vec3{0, 0, 0});
        if (a > 0 && a < 1) {
          // An edge pixel: its colour is the grey surface's alone; magenta mixed in would lift
          // red and blue above green.
          const Vec3 c = clear.at(x, y);
          EXPECT_LT(std::max(c.x, c.z) - c.y, 0.05) << "no magenta mixed in at " << x << "," << y;
        }
      }
    EXPECT_EQ(wrongInside, 0) << "covered pixels: alpha 1 and the opaque image's colour";
    EXPECT_EQ(wrongOutside, 0) << "background pixels: alpha 0";
    EXPECT_GT(partial, 20) << "the outline is antialiased";
    EXPECT_NEAR(coverage, kPi * rpx * rpx, 2 * kPi * rpx);
  }
}

TEST(RenderCompositing, FlatBackground) {
  Tree tree = combineNodes(NodeType::Blend, {point({0, 0, 0}, 1)});
  View view = orthoView(40, 30, {0, 0, 6}, {0, 0, 0}, 3.0);
  RenderOptions o = testOptions(view, false);
  o.backgroundTop = o.backgroundBottom = {0.25, 0.5, 0.75};
  const Image img = Renderer(tree, o).render(view, blot::render::defaultLights(view.camera));
  for (auto [x, y] : {std::pair{0, 0}, {39, 0}, {0, 29}, {39, 29}}) EXPECT_EQ(img.at(x, y), (Vec3{0.25, 0.5, 0.75}));
}

TEST(RenderCompositing, DepthAndNormalPassesMatchTheSphere) {
  const Vec3 c{0.2, -0.1, 0};
  const double R = 1.5, r = kernelIsoRadius(Kernel::Wyvill) * R, D = 6;
  Tree tree = combineNodes(NodeType::Blend, {point(c, R)});
  View view = orthoView(120, 100, {c.x, c.y, D}, c, 3.0);
  ViewRays rays(view);
  const Vec2 cp = rays.project(c);
  const double px = rays.pixelSize(c);
  for (bool exact : {false, true}) {
    SCOPED_TRACE(pathName(exact));
    RenderOptions o = testOptions(view, exact);
    o.passes = true;
    Renderer renderer(tree, o);
    const Image img = renderer.render(view, blot::render::defaultLights(view.camera));
    ASSERT_EQ(img.depth.size(), std::size_t(120 * 100));
    ASSERT_EQ(img.normal.size(), std::size_t(3 * 120 * 100));
    double worstDepth = 0, worstNormal = 0;
    int checked = 0, mismatched = 0;
    for (int y = 0; y < view.height; ++y)
      for (int x = 0; x < view.width; ++x) {
        const std::size_t i = std::size_t(y) * 120 + std::size_t(x);
        const bool hit = !isBackground(img, x, y);
        mismatched += hit != std::isfinite(img.depth[i]) || hit != std::isfinite(img.normal[3 * i]);
        // Analytic: in an orthographic view, the sphere at pixel offset (u, v) from its centre
        // lies at depth D - sqrt(r^2 - rho^2) with the normal (u, -v, sqrt(r^2 - rho^2)) / r.
        const double u = (x + 0.5 - cp.x) * px, v = (y + 0.5 - cp.y) * px, rho2 = u * u + v * v;
        if (rho2 > 0.8 * r * r) continue;
        const double h = std::sqrt(r * r - rho2);
        worstDepth = std::max(worstDepth, std::abs(img.depth[i] - (D - h)));
        worstNormal = std::max({worstNormal, std::abs(img.normal[3 * i] - u / r), std::abs(img.normal[3 * i + 1] + v / r),
                                std::abs(img.normal[3 * i + 2] - h / r)});
        ++checked;
      }
    EXPECT_EQ(mismatched, 0) << "passes are set exactly where the image shows the surface";
    EXPECT_GT(checked, 1000);
    EXPECT_LT(worstDepth, exact ? 1e-3 * R : 5e-3 * R);
    EXPECT_LT(worstNormal, exact ? 0.01 : 0.03);
    // The depth PNG: the range maps to 0..65535, the background is 65535.
    const auto [nearD, farD] = blot::render::depthRange(tree.worldBounds(), view);
    EXPECT_NEAR(nearD, D - R, 1e-9);
    EXPECT_NEAR(farD, D + R, 1e-9);
    int w = 0, h = 0;
    const std::vector<std::uint16_t> d16 = readGray16(blot::render::encodeDepthPng(img, nearD, farD), w, h);
    ASSERT_EQ(w, 120);
    ASSERT_EQ(h, 100);
    const std::size_t mid = std::size_t(cp.y) * 120 + std::size_t(cp.x);
    EXPECT_EQ(d16[0], 65535);
    EXPECT_NEAR(d16[mid], 65535 * (img.depth[mid] - nearD) / (farD - nearD), 0.51);
  }
}

TEST(RenderPng, AlphaRoundTripAndPassErrors) {
  Image img(9, 5);
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  for (float& f : img.rgb) f = u(rng);
  img.alpha.resize(45);
  for (float& a : img.alpha) a = u(rng);
  blot::test::TempDir dir("blot_render_alpha");
  const std::string path = dir / "a.png";
  blot::render::writePng(img, path);
  Image back = blot::render::readPng(path);
  ASSERT_EQ(back.alpha.size(), 45u);
  for (std::size_t i = 0; i < 45; ++i) EXPECT_NEAR(back.alpha[i], img.alpha[i], 0.5 / 255 + 1e-6);
  EXPECT_THROW(blot::render::encodeDepthPng(img, 0, 1), blot::Error) << "no depth pass";
  EXPECT_THROW(blot::render::encodeNormalPng(img), blot::Error) << "no normal pass";
  img.depth.assign(45, 1.f);
  EXPECT_THROW(blot::render::encodeDepthPng(img, 1, 1), blot::Error) << "an empty depth range";
  img.alpha.resize(3);
  EXPECT_THROW(blot::render::encodePng(img), blot::Error) << "an alpha pass of the wrong size";
}
