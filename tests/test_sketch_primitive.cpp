// The sketch primitives (inflation, sweep, revolution; blobtree/src/sketch_primitive.h):
// analytic shapes from analytic curves (a circle inflates to a sphere, a rectangle sweeps to
// a slab of the requested length, a circle revolves to a torus or a sphere), the silhouette
// property of inflation, topology, gradients, Lipschitz and interval bounds, compiled versus
// reference evaluation, and the errors for bad curves and frames.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "blot/blobtree/error.h"
#include "blot/blobtree/eval_reference.h"
#include "blot/blobtree/program.h"
#include "blot/blobtree/scene.h"
#include "blot/polygonize/mesh_checks.h"
#include "blot/polygonize/mesher.h"
#include "sketch_primitive.h"
#include "tree_helpers.h"

using namespace blot::blobtree;
using namespace blot::polygonize;

namespace {

using blot::test::circle;
using blot::test::single;

constexpr double kPi = std::numbers::pi;


// A rectangle sampled along its sides (corners included), counter-clockwise.
std::vector<Vec2> rectangle(double w, double h, int perSide = 40) {
  std::vector<Vec2> p;
  const Vec2 c[4] = {{-w / 2, -h / 2}, {w / 2, -h / 2}, {w / 2, h / 2}, {-w / 2, h / 2}};
  for (int k = 0; k < 4; ++k)
    for (int i = 0; i < perSide; ++i) p.push_back(c[k] + (c[(k + 1) % 4] - c[k]) * (double(i) / perSide));
  return p;
}

// A peanut: two lobes (half-height 105 px-equivalents) joined by a waist (15).
std::vector<Vec2> peanut(int n = 160) {
  std::vector<Vec2> p;
  for (int i = 0; i < n; ++i) {
    double a = 2 * kPi * i / n;
    p.push_back({1.5 * std::cos(a), (0.6 + 0.45 * std::cos(2 * a)) * std::sin(a)});
  }
  return p;
}

Node sketchNode(NodeType type, Contours curve, double R) {
  Node n = makeNode(type);
  n.id = 1;
  n.curve = std::move(curve);
  n.radius = R;
  return n;
}


// The distance along the ray from `from` in direction `dir` at which the field falls
// through 0.5 (the field is >= 0.5 at `from`), by bracketing then bisection.
double rootAlong(const ReferenceEvaluator& e, Vec3 from, Vec3 dir, double maxDist) {
  double lo = 0, hi = maxDist;
  EXPECT_GE(e.value(from), 0.5);
  EXPECT_LT(e.value(from + dir * hi), 0.5);
  for (int k = 0; k < 60; ++k) {
    double mid = 0.5 * (lo + hi);
    (e.value(from + dir * mid) >= 0.5 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

Mesh meshOf(const Tree& t, int resolution = 96) {
  MeshOptions o;
  o.resolution = resolution;
  return polygonize(t, o);
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const blot::Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(SketchPrimitive, InflatedCircleIsNearlyASphere) {
  // A unit circle, width 1: the surface is |z| = sqrt(D (2 Dmax - D)) = sqrt(1 - rho^2).
  Tree t = single(sketchNode(NodeType::Inflation, {circle({0, 0}, 1)}, 0.3));
  ReferenceEvaluator e(t);
  // Radial distance of the surface over many directions (a Fibonacci sphere).
  double worst = 0;
  for (int i = 0; i < 200; ++i) {
    double z = 1 - 2 * (i + 0.5) / 200, r = std::sqrt(1 - z * z), a = i * kPi * (3 - std::sqrt(5.0));
    Vec3 d{r * std::cos(a), r * std::sin(a), z};
    worst = std::max(worst, std::abs(rootAlong(e, {0, 0, 0}, d, 2) - 1));
  }
  EXPECT_LT(worst, 0.02) << "largest radial deviation from the unit sphere";
  Mesh m = meshOf(t);
  TopologyReport r = analyzeTopology(m);
  EXPECT_TRUE(r.watertight());
  EXPECT_EQ(r.components, 1u);
  EXPECT_EQ(r.genus(), 0);
  EXPECT_NEAR(enclosedVolume(m), 4.0 / 3.0 * kPi, 0.03 * 4.0 / 3.0 * kPi);
}

TEST(SketchPrimitive, InflationWidthScalesOnlyTheThickness) {
  Node n = sketchNode(NodeType::Inflation, {circle({0, 0}, 1)}, 0.3);
  n.width = 0.4;
  Tree t = single(n);
  ReferenceEvaluator e(t);
  EXPECT_NEAR(rootAlong(e, {0, 0, 0}, {0, 0, 1}, 2), 0.4, 0.01);
  EXPECT_NEAR(rootAlong(e, {0, 0, 0}, {1, 0, 0}, 2), 1.0, 0.01);
}

TEST(SketchPrimitive, InflationSilhouetteIsTheContour) {
  // Seen along the plane normal, the outline of the inflated volume is where the field at
  // z = 0 crosses 0.5 (the field falls off in |z| everywhere), and it lies on the contour.
  const std::vector<Vec2> c = peanut();
  Tree t = single(sketchNode(NodeType::Inflation, {c}, 0.25));
  ReferenceEvaluator e(t);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.8, 1.8);
  for (int i = 0; i < 500; ++i) {
    Vec3 p{u(rng), u(rng), 0};
    for (double z : {0.05, 0.2, 0.5}) ASSERT_LE(e.value({p.x, p.y, z}), e.value(p) + 1e-12);
  }
  double worst = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    // Along the outward normal of the contour at each sample: the field at z = 0 crosses
    // 0.5 within a small distance of the sample.
    Vec2 tan = normalize(c[(i + 1) % c.size()] - c[(i + c.size() - 1) % c.size()]);
    Vec3 out{tan.y, -tan.x, 0};
    Vec3 base{c[i].x, c[i].y, 0};
    Vec3 in = base - out * 0.1;
    worst = std::max(worst, std::abs(rootAlong(e, in, out, 0.4) - 0.1));
  }
  EXPECT_LT(worst, 0.01 * 3.0) << "silhouette off the contour by more than 1% of the size";
  // Thick parts stay thick, thin parts thin: the waist is much thinner than a lobe.
  double lobe = rootAlong(e, {-1.0, 0, 0}, {0, 0, 1}, 3), waist = rootAlong(e, {0, 0, 0}, {0, 0, 1}, 3);
  EXPECT_LT(waist, 0.75 * lobe);
  EXPECT_GT(waist, 0.1);
}

TEST(SketchPrimitive, SweptRectangleIsASlabOfTheRequestedLength) {
  for (Caps caps : {Caps::Sharp, Caps::Round}) {
    Node n = sketchNode(NodeType::Sweep, {rectangle(2, 1)}, 0.2);
    n.length = 0.8;
    n.caps = caps;
    Tree t = single(n);
    ReferenceEvaluator e(t);
    EXPECT_NEAR(rootAlong(e, {0, 0, 0}, {0, 0, 1}, 2), 0.4, 1e-3) << capsName(caps);
    EXPECT_NEAR(rootAlong(e, {0, 0, 0}, {0, 0, -1}, 2), 0.4, 1e-3) << capsName(caps);
    EXPECT_NEAR(rootAlong(e, {0, 0, 0}, {1, 0, 0}, 2), 1.0, 0.01) << capsName(caps);
    EXPECT_NEAR(rootAlong(e, {0, 0, 0}, {0, 1, 0}, 2), 0.5, 0.01) << capsName(caps);
    Mesh m = meshOf(t);
    TopologyReport r = analyzeTopology(m);
    EXPECT_TRUE(r.watertight());
    EXPECT_EQ(r.genus(), 0);
    // Sharp caps keep the box's volume (less the rounded corners of the curve); round caps
    // shave the rims.
    double v = enclosedVolume(m), box = 2 * 1 * 0.8;
    if (caps == Caps::Sharp) {
      EXPECT_NEAR(v, box, 0.04 * box);
    } else {
      Node sharp = n;
      sharp.caps = Caps::Sharp;
      EXPECT_LT(v, enclosedVolume(meshOf(single(sharp))));
    }
  }
}

TEST(SketchPrimitive, RevolvedCircleBesideTheAxisIsATorus) {
  // Circle of radius 0.6 centred 2 from the axis: a torus of volume 2 pi^2 R r^2.
  Tree t = single(sketchNode(NodeType::Revolution, {circle({2, 0}, 0.6)}, 0.2));
  Mesh m = meshOf(t, 128);
  TopologyReport r = analyzeTopology(m);
  EXPECT_TRUE(r.watertight());
  EXPECT_EQ(r.components, 1u);
  EXPECT_EQ(r.genus(), 1);
  EXPECT_NEAR(enclosedVolume(m), 2 * kPi * kPi * 2 * 0.36, 0.03 * 2 * kPi * kPi * 2 * 0.36);
  // A curve wholly on the other side of the axis gives the same solid.
  Tree mirrored = single(sketchNode(NodeType::Revolution, {circle({-2, 0}, 0.6)}, 0.2));
  ReferenceEvaluator a(t), b(mirrored);
  for (double x : {1.5, 2.0, 2.5, 2.7})
    EXPECT_NEAR(a.value({x, 0.1, 0.3}), b.value({x, 0.1, 0.3}), 1e-3);
}

TEST(SketchPrimitive, RevolvedCircleCrossingTheAxisIsASphere) {
  // A unit circle centred on the axis gives the unit sphere; one crossing it off-centre gives
  // a genus-0 solid, smooth on the axis (the template is even in x there).
  Tree centred = single(sketchNode(NodeType::Revolution, {circle({0, 0}, 1)}, 0.3));
  ReferenceEvaluator e(centred);
  for (Vec3 d : {Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 0, 1}, normalize(Vec3{1, 1, 1})})
    EXPECT_NEAR(rootAlong(e, {0, 0, 0}, d, 2), 1.0, 0.01);
  Tree off = single(sketchNode(NodeType::Revolution, {circle({0.3, 0}, 1)}, 0.3));
  TopologyReport r = analyzeTopology(meshOf(off));
  EXPECT_TRUE(r.watertight());
  EXPECT_EQ(r.components, 1u);
  EXPECT_EQ(r.genus(), 0);
  ReferenceEvaluator o(off);
  for (double y : {-1.05, -0.95, 0.9, 1.0}) {
    // Where the axis meets the surface, just off the axis, the radial slope vanishes (no
    // cone point): it is O(r).
    ASSERT_GT(o.value({1e-4, y, 0}), 0.01);
    ASSERT_LT(o.value({1e-4, y, 0}), 0.99);
    // Just off the axis the radial slope vanishes (no cone point): it is O(r).
    FieldSample s = o.sample({1e-4, y, 0});
    EXPECT_LT(std::abs(s.gradient.x), 0.05 * length(s.gradient)) << "y = " << y;
    // Rotational symmetry.
    EXPECT_NEAR(o.value({0.7, y, 0}), o.value({0, y, 0.7}), 1e-12);
  }
  // The revolved region is the circle united with its mirror image: 1.3 from the axis.
  EXPECT_NEAR(rootAlong(o, {0, 0, 0}, {1, 0, 0}, 2), 1.3, 0.01);
  EXPECT_NEAR(rootAlong(o, {0, 0, 0}, {0, 0, -1}, 2), 1.3, 0.01);
}

TEST(SketchPrimitive, ContourWithAnInnerContourInflatesToGenusOne) {
  Tree t = single(sketchNode(NodeType::Inflation, {circle({0, 0}, 1), circle({0.05, 0}, 0.4, 64)}, 0.2));
  TopologyReport r = analyzeTopology(meshOf(t));
  EXPECT_TRUE(r.watertight());
  EXPECT_EQ(r.components, 1u);
  EXPECT_EQ(r.genus(), 1);
  // Two disjoint outer contours: two pieces.
  Tree two = single(sketchNode(NodeType::Inflation, {circle({-1, 0}, 0.5), circle({1, 0}, 0.5)}, 0.15));
  EXPECT_EQ(analyzeTopology(meshOf(two)).components, 2u);
}

namespace {

// Trees with each sketch primitive in a tilted plane under a non-uniform transform, for
// the generic field checks.
std::vector<Tree> variedTrees() {
  std::vector<Tree> out;
  for (NodeType type : {NodeType::Inflation, NodeType::Sweep, NodeType::Revolution}) {
    Node n = sketchNode(type, {peanut(100)}, 0.3);
    if (type == NodeType::Revolution) n.curve = {circle({1.2, 0.1}, 0.5, 80)};
    n.center = {0.2, -0.1, 0.3};
    n.plane_x = {1, 0.2, 0.1};
    n.plane_y = {-0.1, 1, 0.3};
    if (type == NodeType::Inflation) n.width = 0.7;
    if (type == NodeType::Sweep) n.length = 0.9, n.caps = Caps::Sharp;
    n.transform = Transform{{0.1, 0.2, 0}, {0, 1, 1}, 20, {1, 1.5, 0.8}};
    out.push_back(single(n));
  }
  return out;
}

}  // namespace

TEST(SketchPrimitive, GradientMatchesFiniteDifferences) {
  std::mt19937 rng(3);
  for (const Tree& t : variedTrees()) {
    ReferenceEvaluator e(t);
    Box3 b = t.worldBounds();
    std::uniform_real_distribution<double> ux(b.lo.x, b.hi.x), uy(b.lo.y, b.hi.y), uz(b.lo.z, b.hi.z);
    int checked = 0;
    for (int i = 0; i < 4000 && checked < 200; ++i) {
      Vec3 p{ux(rng), uy(rng), uz(rng)};
      FieldSample s = e.sample(p);
      if (s.value < 0.02 || s.value > 0.98) continue;
      const Vec3 fd = blot::test::centralGradient([&](const Vec3& q) { return e.value(q); }, p, 1e-5);
      ASSERT_LT(length(fd - s.gradient), 2e-3 * std::max(1.0, length(fd)))
          << nodeTypeName(t.node(t.root()).type) << " at " << p.x << "," << p.y << "," << p.z;
      ++checked;
    }
    EXPECT_GE(checked, 100);
  }
}

TEST(SketchPrimitive, BoundsAndLipschitzHold) {
  std::mt19937 rng(5);
  for (const Tree& t : variedTrees()) {
    ReferenceEvaluator e(t);
    Box3 b = t.worldBounds();
    const double L = t.lipschitz(t.root());
    ASSERT_TRUE(std::isfinite(L) && L > 0);
    Box3 wide = b.grown(0.5 * length(b.hi - b.lo));
    std::uniform_real_distribution<double> ux(wide.lo.x, wide.hi.x), uy(wide.lo.y, wide.hi.y), uz(wide.lo.z, wide.hi.z);
    double worstRatio = 0;
    int inside = 0;
    for (int i = 0; i < 20000; ++i) {
      Vec3 p{ux(rng), uy(rng), uz(rng)};
      FieldSample s = e.sample(p);
      if (!b.contains(p)) {
        ASSERT_EQ(s.value, 0.0) << "field outside its bounds";
      }
      if (s.value > 0.5) ++inside;
      worstRatio = std::max(worstRatio, length(s.gradient) / L);
    }
    EXPECT_GT(inside, 10);
    EXPECT_LE(worstRatio, 1.0) << nodeTypeName(t.node(t.root()).type) << ": |grad f| above the Lipschitz bound";
  }
}

TEST(SketchPrimitive, CompiledProgramMatchesTheReference) {
  std::mt19937 rng(11);
  for (const Tree& t : variedTrees()) {
    ReferenceEvaluator e(t);
    Program p = Program::compile(t);
    Box3 b = t.worldBounds();
    std::uniform_real_distribution<double> ux(b.lo.x, b.hi.x), uy(b.lo.y, b.hi.y), uz(b.lo.z, b.hi.z);
    for (int i = 0; i < 2000; ++i) {
      Vec3 q{ux(rng), uy(rng), uz(rng)};
      // Compare at the float-rounded point the program sees.
      Vec3 qf{double(float(q.x)), double(float(q.y)), double(float(q.z))};
      FieldSample r = e.sample(qf), c = p.sample(qf);
      ASSERT_NEAR(c.value, r.value, 1e-5);
      ASSERT_LT(length(c.gradient - r.gradient), 1e-4 * std::max(1.0, length(r.gradient)));
    }
    // Intervals over boxes contain every sampled value.
    Workspace ws;
    for (int i = 0; i < 200; ++i) {
      Vec3 c{ux(rng), uy(rng), uz(rng)};
      double h = 0.02 + 0.3 * std::uniform_real_distribution<double>(0, 1)(rng);
      Box3 box{c - Vec3{h, h, h}, c + Vec3{h, h, h}};
      auto [lo, hi] = p.interval(box, ws);
      for (int k = 0; k < 20; ++k) {
        std::uniform_real_distribution<double> d(-h, h);
        double v = e.value(c + Vec3{d(rng), d(rng), d(rng)});
        ASSERT_GE(v, lo - 1e-6);
        ASSERT_LE(v, hi + 1e-6);
      }
    }
  }
}

TEST(SketchPrimitive, SceneRoundTripKeepsTheField) {
  for (const Tree& t : variedTrees()) {
    Scene s;
    s.tree = t;
    Scene back = parseScene(writeScene(s), "rt");
    ASSERT_TRUE(back.tree == s.tree);
    ReferenceEvaluator a(s.tree), b(back.tree);
    for (double x : {-0.5, 0.0, 0.4, 1.1}) EXPECT_EQ(a.value({x, 0.1, 0.2}), b.value({x, 0.1, 0.2}));
  }
}

TEST(SketchPrimitive, BadCurvesAndFramesAreReportedAtTheNode) {
  auto load = [](const std::string& node) {
    return errorOf([&] { parseScene("{\"format\": \"blot-scene\", \"version\": 1,\n \"root\": " + node + "}", "s.json"); });
  };
  const std::string sq = "[[[0,0],[1,0],[1,1],[0,1]]]";
  EXPECT_EQ(load("{\"type\": \"inflation\", \"curve\": " + sq + "}"), "");
  EXPECT_EQ(load("{\"type\": \"sweep\", \"curve\": " + sq + ", \"length\": 2, \"caps\": \"sharp\"}"), "");
  EXPECT_NE(load("{\"type\": \"inflation\"}").find("missing the required key \"curve\""), std::string::npos);
  EXPECT_NE(load("{\"type\": \"inflation\", \"curve\": []}").find("at least one closed contour"), std::string::npos);
  EXPECT_NE(load("{\"type\": \"inflation\", \"curve\": [[[0,0],[1,0]]]}").find("needs at least 3"), std::string::npos);
  EXPECT_NE(load("{\"type\": \"inflation\", \"curve\": [[[0,0],[1,0],[2,0],[3,0]]]}").find("curve:"), std::string::npos)
      << "a collinear contour has no interior";
  EXPECT_NE(load("{\"type\": \"inflation\", \"curve\": [[[0,0],[1],[1,1]]]}").find("s.json:2:49: curve[0][1] must be a 2D point"),
            std::string::npos);
  EXPECT_NE(load("{\"type\": \"inflation\", \"curve\": " + sq + ", \"y_axis\": [2, 0, 0]}").find("parallel"),
            std::string::npos);
  EXPECT_NE(load("{\"type\": \"inflation\", \"curve\": " + sq + ", \"width\": 0}").find("width"), std::string::npos);
  EXPECT_NE(load("{\"type\": \"sweep\", \"curve\": " + sq + ", \"caps\": \"flat\"}").find("caps must be"), std::string::npos);
  EXPECT_NE(load("{\"type\": \"sweep\", \"curve\": " + sq + ", \"grid\": 100.5}").find("whole number"), std::string::npos);
  EXPECT_NE(load("{\"type\": \"revolution\", \"curve\": [[[0,0],[1,0],[1,1e400]]]}"), "");
  // Contours must be simple and apart (or nested).
  EXPECT_NE(load("{\"type\": \"inflation\", \"curve\": [[[0,0],[2,0],[2,2],[0,2]], [[1,1],[3,1],[3,1.5],[1,1.5]]]}")
                .find("contours 0 and 1 cross each other"),
            std::string::npos);
  EXPECT_NE(load("{\"type\": \"inflation\", \"curve\": [[[0,0],[2,2],[2,0],[0,2]]]}").find("crosses itself"),
            std::string::npos);
}

TEST(SketchPrimitive, SparsePolygonsFitLikeDenseOnes) {
  // A rectangle given by its four corners sweeps to the same slab as a densely sampled one.
  Node sparse = sketchNode(NodeType::Sweep, {{{-1, -0.5}, {1, -0.5}, {1, 0.5}, {-1, 0.5}}}, 0.25);
  sparse.length = 0.4;
  Tree t = single(sparse);
  ReferenceEvaluator e(t);
  EXPECT_EQ(e.value({0, 0.9, 0}), 0.0);
  EXPECT_NEAR(rootAlong(e, {0, 0, 0}, {0, 1, 0}, 2), 0.5, 0.01);
  EXPECT_NEAR(rootAlong(e, {0, 0, 0}, {1, 0, 0}, 2), 1.0, 0.01);
  TopologyReport r = analyzeTopology(meshOf(t));
  EXPECT_TRUE(r.watertight());
  EXPECT_EQ(r.genus(), 0);
}
