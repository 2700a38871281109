// Conformance of the compiled program with the reference evaluator, on random trees and on
// every bundled scene, over uniform and near-surface points; plus determinism across batch
// layouts and thread counts, and the effect of pruning.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <tbb/global_control.h>

#include "blot/blobtree/isa.h"
#include "blot/blobtree/program.h"
#include "blot/blobtree/scene.h"
#include "isa_helpers.h"
#include "tree_gen.h"

using namespace blot::blobtree;
using blot::test::TreeGen;
using blot::test::translated;

namespace {

using blot::test::forEachIsa;

using blot::test::Points;

struct Results {
  std::vector<float> v, gx, gy, gz;
  explicit Results(std::size_t n) : v(n), gx(n), gy(n), gz(n) {}
  FieldSoA soa() { return {v.data(), gx.data(), gy.data(), gz.data()}; }
};

// Uniform points in the (slightly grown) bounds, and points near the surface found by
// rejection with the reference field in [0.3, 0.7].
Points samplePoints(const Tree& t, unsigned seed, std::size_t uniform, std::size_t nearSurface,
                    const Vec3& origin = {}) {
  ReferenceEvaluator ev(t);
  TreeGen g(seed);
  Box3 b = t.worldBounds().grown(0.2);
  Points pts;
  pts.origin = origin;
  auto rnd = [&] { return Vec3{g.uni(b.lo.x, b.hi.x), g.uni(b.lo.y, b.hi.y), g.uni(b.lo.z, b.hi.z)}; };
  for (std::size_t i = 0; i < uniform; ++i) pts.add(rnd());
  std::size_t found = 0;
  for (std::size_t tries = 0; found < nearSurface && tries < nearSurface * 400; ++tries) {
    Vec3 p = rnd();
    double v = ev.value(p);
    if (v > 0.3 && v < 0.7) pts.add(p), ++found;
  }
  return pts;
}

// Compares the program with the reference at every point (the points are floats, so both
// see the same positions). Gradients may differ at a CSG switch or a clamp, where float and
// double can pick different branches; those are counted, and must be rare.
void expectConforms(const Tree& t, const Points& pts, const std::string& what) {
  ReferenceEvaluator ref(t);
  Program prog = Program::compile(t);
  Workspace ws;
  Results r(pts.size());
  prog.evaluate(pts.soa(), r.soa(), ws);
  std::size_t gradMismatch = 0;
  double worst = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    FieldSample s = ref.sample(pts.at(i));
    double dv = std::abs(s.value - r.v[i]);
    worst = std::max(worst, dv);
    ASSERT_LT(dv, 2e-5) << what << " point " << i;
    ASSERT_GE(r.v[i], 0.f);
    ASSERT_LE(r.v[i], 1.f);
    Vec3 g{r.gx[i], r.gy[i], r.gz[i]};
    if (length(g - s.gradient) > 2e-3 * (1 + length(s.gradient))) ++gradMismatch;
  }
  EXPECT_LE(gradMismatch, pts.size() / 500 + 1) << what << ": worst value error " << worst;
}

}  // namespace

TEST(Program, ConformsOnRandomTrees) {
  for (unsigned seed = 1; seed <= 60; ++seed) {
    TreeGen g(seed);
    Tree t = g.tree(5);
    expectConforms(t, samplePoints(t, seed, 1500, 500), "random tree seed " + std::to_string(seed));
  }
}

TEST(Program, ConformsOnEveryBundledScene) {
  int scenes = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::string(BLOT_SOURCE_DIR) + "/scenes")) {
    if (e.path().extension() != ".json") continue;
    Scene s = loadScene(e.path().string());
    expectConforms(s.tree, samplePoints(s.tree, 5, 4000, 2000), e.path().filename().string());
    ++scenes;
  }
  EXPECT_GE(scenes, 1);
}

// Far from the origin (inside the documented +-1e6) the program agrees with the reference as
// closely as at the origin: with points given relative to an origin near them, and with
// points given as world floats (coarse out there, but both evaluators see the same ones).
TEST(Program, ConformsFarFromTheOrigin) {
  for (double d : {1e3, 1e5, 1e6}) {
    const Vec3 offset{d, -0.6 * d, 0.3 * d};
    for (unsigned seed = 1; seed <= 12; ++seed) {
      TreeGen g(seed + 900);
      Tree t = translated(g.tree(5), offset);
      const std::string what = "offset " + std::to_string(d) + " seed " + std::to_string(seed);
      const Box3 b = t.worldBounds();
      expectConforms(t, samplePoints(t, seed, 500, 300, (b.lo + b.hi) * 0.5), what + " relative");
      expectConforms(t, samplePoints(t, seed, 300, 100), what + " world floats");
    }
    for (const char* name : {"jug.json", "gremlin.json"}) {
      Scene s = loadScene(std::string(BLOT_SOURCE_DIR) + "/scenes/" + name);
      Tree t = translated(s.tree, offset);
      const Box3 b = t.worldBounds();
      expectConforms(t, samplePoints(t, 5, 1500, 800, b.lo), name + std::string(" at ") + std::to_string(d));
    }
  }
}

namespace {


// The sketch primitives and reliefs of the scene format: an inflation with a hole, sweeps
// with round and sharp caps, revolutions beside and across their axis, in tilted planes,
// blended; and the bundled reliefs (bumps, feature lines, holes).
std::vector<std::pair<std::string, Tree>> planarTrees() {
  using blot::test::combineNodes;
  auto ring = [](Vec2 c, double r, int n) {
    std::vector<Vec2> p;
    for (int i = 0; i < n; ++i) p.push_back(c + Vec2{r * std::cos(6.283185307179586 * i / n), r * std::sin(6.283185307179586 * i / n)});
    return p;
  };
  std::vector<Node> kids;
  auto add = [&](NodeType type, std::vector<std::vector<Vec2>> curve, Vec3 at, double R) {
    Node n = makeNode(type);
    n.curve = std::move(curve);
    n.center = at, n.radius = R;
    n.plane_x = {1, 0.2, 0.1}, n.plane_y = {-0.1, 1, 0.3};
    kids.push_back(n);
    return &kids.back();
  };
  add(NodeType::Inflation, {ring({0, 0}, 0.8, 60), ring({0.1, 0}, 0.3, 30)}, {0, 0, 0}, 0.3)->width = 0.7;
  add(NodeType::Sweep, {ring({0, 0}, 0.6, 50)}, {1.2, 0.3, 0}, 0.25)->length = 0.8;
  Node* sharp = add(NodeType::Sweep, {ring({0, 0}, 0.5, 50)}, {-1.1, 0.2, 0.3}, 0.25);
  sharp->length = 0.6, sharp->caps = Caps::Sharp;
  add(NodeType::Revolution, {ring({0.9, 0}, 0.3, 40)}, {0, 1.4, 0}, 0.2);
  add(NodeType::Revolution, {ring({0.1, 0}, 0.5, 40)}, {0, -1.3, 0.2}, 0.25);
  std::vector<std::pair<std::string, Tree>> out;
  out.push_back({"sketch primitives", combineNodes(NodeType::Blend, kids)});
  for (const char* name : {"leaf.json", "cat_mask.json", "butterfly.json"})
    out.push_back({name, loadScene(std::string(BLOT_SOURCE_DIR) + "/scenes/relief/" + name).tree});
  return out;
}

// The same trees under every warp and a non-uniform transform.
std::vector<std::pair<std::string, Tree>> warped(const std::string& name, const Tree& t) {
  using blot::test::under;
  std::vector<std::pair<std::string, Tree>> out{{name, t}};
  Node twist = makeNode(NodeType::Twist);
  twist.axis = {0, 1, 0}, twist.rate = 0.8;
  Node taper = makeNode(NodeType::Taper);
  taper.axis = {0, 1, 0}, taper.rate = 0.25;
  Node bend = makeNode(NodeType::Bend);
  bend.axis = {1, 0, 0}, bend.direction = {0, 1, 0}, bend.rate = 0.4, bend.range_lo = -1, bend.range_hi = 1;
  Node squash = makeNode(NodeType::Transform);
  squash.transform = Transform{{0.1, 0.2, 0}, {0, 1, 1}, 20, {1, 1.5, 0.8}};
  out.push_back({name + " twisted", under(t, twist)});
  out.push_back({name + " tapered", under(t, taper)});
  out.push_back({name + " bent", under(t, bend)});
  out.push_back({name + " squashed", under(t, squash)});
  return out;
}

}  // namespace

// Sketch primitives and reliefs conform like the skeletal primitives: under every warp, far
// from the origin, with every instruction set.
TEST(Program, SketchPrimitivesAndReliefsConform) {
  for (const auto& [name, tree] : planarTrees())
    for (const auto& [what, t] : warped(name, tree)) {
      const Points pts = samplePoints(t, 21, 1200, 600);
      const Box3 b = t.worldBounds();
      const Tree far = translated(t, {1e5, -2e5, 3e4});
      const Points farPts = samplePoints(far, 22, 400, 200, (b.lo + b.hi) * 0.5 + Vec3{1e5, -2e5, 3e4});
      forEachIsa([&](const std::string& isa) {
        expectConforms(t, pts, what + isa);
        expectConforms(far, farPts, what + " at 1e5" + isa);
      });
    }
}

// Over boxes, the sketch primitives' and reliefs' interval bounds hold every value (through
// every warp), the program specialised to a box gives the same bits as the unspecialised one,
// and the bounds are tight enough to prove most boxes where the field is 0 to be 0 (they are
// built from the template's distance, not from a Lipschitz bound over the whole primitive).
TEST(Program, PlanarIntervalsHoldAndProveZero) {
  for (const auto& [name, tree] : planarTrees())
    for (const auto& [what, t] : warped(name, tree)) {
      Program prog = Program::compile(t);
      Workspace ws;
      TreeGen g(31);
      const Box3 world = t.worldBounds();
      int zero = 0, proven = 0;
      for (int b = 0; b < 150; ++b) {
        const Vec3 c{g.uni(world.lo.x, world.hi.x), g.uni(world.lo.y, world.hi.y), g.uni(world.lo.z, world.hi.z)};
        const double r = g.uni(0.01, 0.3);
        const Box3 box = Box3::of(c - Vec3{r, r, r}, c + Vec3{r, r, r});
        auto [lo, hi] = prog.interval(box, ws);
        Points pts;
        for (int i = 0; i < 200; ++i) pts.add({g.uni(box.lo.x, box.hi.x), g.uni(box.lo.y, box.hi.y), g.uni(box.lo.z, box.hi.z)});
        for (int i = 0; i < 8; ++i) pts.add(box.corner(i));
        Results inBox(pts.size()), whole(pts.size());
        prog.evaluateInBox(pts.soa(), inBox.soa(), box, ws);
        prog.evaluate(pts.soa(), whole.soa(), ws);
        bool allZero = true;
        for (std::size_t i = 0; i < pts.size(); ++i) {
          ASSERT_EQ(inBox.v[i], whole.v[i]) << what << " box " << b << " point " << i;
          ASSERT_EQ(inBox.gx[i], whole.gx[i]) << what << " box " << b << " point " << i;
          ASSERT_GE(inBox.v[i], lo) << what << " box " << b;
          ASSERT_LE(inBox.v[i], hi) << what << " box " << b;
          allZero = allZero && whole.v[i] == 0.f;
        }
        zero += allZero;
        proven += hi == 0.f;
      }
      // Sketch primitives prove emptiness from their template; reliefs use the Lipschitz
      // bound at the box centre, which never reaches 0.
      if (name == "sketch primitives") {
        EXPECT_GE(zero, 20) << what;
        EXPECT_GE(proven, zero * 4 / 10) << what << ": " << proven << " of " << zero << " empty boxes proven";
      }
    }
}

// The skeletal kernels built for each instruction set agree with the reference as the
// baseline's do, and give the same results for any batch layout.
TEST(Program, ConformsWithEveryInstructionSet) {
  for (unsigned seed = 1; seed <= 20; ++seed) {
    TreeGen g(seed + 300);
    Tree t = g.tree(5);
    const Points pts = samplePoints(t, seed, 1000, 400);
    forEachIsa([&](const std::string& isa) { expectConforms(t, pts, "random tree seed " + std::to_string(seed) + isa); });
  }
  Scene s = loadScene(std::string(BLOT_SOURCE_DIR) + "/scenes/gremlin.json");
  const Points pts = samplePoints(s.tree, 5, 4000, 2000);
  Program prog = Program::compile(s.tree);
  forEachIsa([&](const std::string& isa) {
    expectConforms(s.tree, pts, "gremlin" + isa);
    Results serial(pts.size()), parallel(pts.size());
    Workspace ws;
    prog.evaluate(pts.soa(), serial.soa(), ws);
    prog.evaluateParallel(pts.soa(), parallel.soa());
    EXPECT_EQ(serial.v, parallel.v) << isa;
    EXPECT_EQ(serial.gx, parallel.gx) << isa;
    std::vector<float> valuesOnly(pts.size());
    prog.evaluate(pts.soa(), {valuesOnly.data()}, ws);
    EXPECT_EQ(valuesOnly, serial.v) << isa;
  });
}

// A single sample takes its point in double: out at 1e6 it is not rounded to float's 1/16.
TEST(Program, SampleTakesItsPointInDouble) {
  Tree t = translated(blot::test::combineNodes(NodeType::Blend, {makeNode(NodeType::Point)}), {1e6, 0, 0});
  ReferenceEvaluator ref(t);
  Program prog = Program::compile(t);
  for (double x : {1e6 + 0.01, 1e6 + 0.3, 1e6 + 0.51, 1e6 - 0.77}) {
    const Vec3 p{x, 0.02, -0.01};
    EXPECT_NEAR(prog.value(p), ref.value(p), 2e-6) << x;
    EXPECT_NEAR(prog.sample(p).gradient.x, ref.sample(p).gradient.x, 2e-4) << x;
  }
}

TEST(Program, SameResultsForAnyBatchLayoutAndThreadCount) {
  TreeGen g(77);
  Tree t = g.tree(5);
  Program prog = Program::compile(t);
  Points pts = samplePoints(t, 77, 150000, 0);
  Results all(pts.size()), par1(pts.size()), par2(pts.size());
  Workspace ws;
  prog.evaluate(pts.soa(), all.soa(), ws);
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    prog.evaluateParallel(pts.soa(), par1.soa());
  }
  prog.evaluateParallel(pts.soa(), par2.soa());
  for (std::size_t i = 0; i < pts.size(); i += 7) {
    FieldSample s = prog.sample(pts.at(i));
    ASSERT_EQ(float(s.value), all.v[i]);
    ASSERT_EQ(float(s.gradient.x), all.gx[i]);
  }
  EXPECT_EQ(all.v, par1.v);
  EXPECT_EQ(all.v, par2.v);
  EXPECT_EQ(all.gz, par2.gz);
  // Value-only evaluation gives the same values.
  std::vector<float> vOnly(pts.size());
  prog.evaluate(pts.soa(), {vOnly.data()}, ws);
  EXPECT_EQ(vOnly, all.v);
}

TEST(Program, EmptyTreeAndFarPointsAreZero) {
  Program empty = Program::compile(Tree{});
  EXPECT_EQ(empty.value({0, 0, 0}), 0.0);
  TreeGen g(5);
  Tree t = g.tree(3);
  Program prog = Program::compile(t);
  EXPECT_EQ(prog.value({100, 100, 100}), 0.0);
  EXPECT_EQ(prog.bounds(), t.worldBounds());
}

TEST(Program, FoldsSimilarityTransformsIntoSkeletons) {
  // A rotated, uniformly scaled primitive compiles to one node; a non-uniform scale needs a
  // frame push. Both conform.
  Tree t;
  Node p = makeNode(NodeType::Segment);
  p.id = 1;
  p.a = {0, 0, 0}, p.b = {1, 0, 0};
  Transform tr;
  tr.axis = {0, 1, 1}, tr.angle = 30, tr.scale = {2, 2, 2}, tr.translate = {0.1, 0.2, 0.3};
  p.transform = tr;
  t.put(p);
  t.setRoot(1);
  Program a = Program::compile(t);
  EXPECT_EQ(a.stats().nodes, 1u);
  EXPECT_EQ(a.stats().framePushes, 0u);
  expectConforms(t, samplePoints(t, 1, 2000, 500), "similarity");
  t.mutableNode(1).transform->scale = {2, 1, 0.5};
  Program b = Program::compile(t);
  EXPECT_EQ(b.stats().framePushes, 1u);
  expectConforms(t, samplePoints(t, 2, 2000, 500), "non-uniform scale");
}

// A tapered tube compiles to cones between the end radii: values and gradients match the
// reference, under a rotation and uniform scale (folded) and a non-uniform scale (a frame),
// and the interval bound holds.
TEST(Program, TaperedPolylineConformsAndIntervalsHold) {
  for (int variant = 0; variant < 3; ++variant) {
    Tree t;
    Node p = makeNode(NodeType::Polyline);
    p.id = t.allocateId();
    p.points = {{0, 0, 0}, {1.5, 0.5, 0}, {2, 2, 1}, {2, 2, 1.001}};
    p.radii = {0.9, 0.3, 0.6, 0.2};
    p.kernel = variant == 2 ? Kernel::SoftObject : Kernel::Wyvill;
    if (variant == 1) p.transform = Transform{{0.3, -1, 2}, {1, 1, 0}, 40, {1.5, 1.5, 1.5}};
    if (variant == 2) p.transform = Transform{{0, 0, 0}, {0, 0, 1}, 0, {1, 2, 0.7}};
    t.put(p);
    t.setRoot(p.id);
    const std::string what = "tapered polyline, variant " + std::to_string(variant);
    expectConforms(t, samplePoints(t, 11 + variant, 1500, 800), what);
    Program prog = Program::compile(t);
    Workspace ws;
    TreeGen g(99 + variant);
    Box3 world = t.worldBounds().grown(0.2);
    for (int b = 0; b < 200; ++b) {
      Vec3 c{g.uni(world.lo.x, world.hi.x), g.uni(world.lo.y, world.hi.y), g.uni(world.lo.z, world.hi.z)};
      double r = g.uni(0.02, 0.5);
      Box3 box = Box3::of(c - Vec3{r, r, r}, c + Vec3{r, r, r});
      auto [lo, hi] = prog.interval(box, ws);
      Points pts;
      for (int i = 0; i < 100; ++i) pts.add({g.uni(box.lo.x, box.hi.x), g.uni(box.lo.y, box.hi.y), g.uni(box.lo.z, box.hi.z)});
      std::vector<float> v(pts.size());
      prog.evaluate(pts.soa(), {v.data()}, ws);
      for (float x : v) {
        ASSERT_GE(x, lo) << what << " box " << b;
        ASSERT_LE(x, hi) << what << " box " << b;
      }
    }
  }
}

TEST(Program, IntervalContainsEveryValueInTheBox) {
  int straddling = 0, culled = 0;
  for (unsigned seed = 1; seed <= 60; ++seed) {
    TreeGen g(seed + 500);
    Tree t = g.tree(5);
    Program prog = Program::compile(t);
    Workspace ws;
    Box3 world = t.worldBounds().grown(0.3);
    for (int b = 0; b < 20; ++b) {
      Vec3 c{g.uni(world.lo.x, world.hi.x), g.uni(world.lo.y, world.hi.y), g.uni(world.lo.z, world.hi.z)};
      double r = g.uni(0.02, 0.6);
      Box3 box = Box3::of(c - Vec3{r, r, r}, c + Vec3{r, r, r});
      auto [lo, hi] = prog.interval(box, ws);
      ASSERT_LE(lo, hi);
      Points pts;
      for (int i = 0; i < 300; ++i)
        pts.add({g.uni(box.lo.x, box.hi.x), g.uni(box.lo.y, box.hi.y), g.uni(box.lo.z, box.hi.z)});
      for (int i = 0; i < 8; ++i) pts.add(box.corner(i));
      Results res(pts.size());
      prog.evaluateInBox(pts.soa(), res.soa(), box, ws);
      std::vector<float> check(pts.size());
      prog.evaluate(pts.soa(), {check.data()}, ws);
      for (std::size_t i = 0; i < pts.size(); ++i) {
        ASSERT_EQ(res.v[i], check[i]);  // the box path gives the same values
        ASSERT_GE(res.v[i], lo) << "seed " << seed << " box " << b;
        ASSERT_LE(res.v[i], hi) << "seed " << seed << " box " << b;
      }
      (lo <= 0.5f && hi >= 0.5f ? straddling : culled)++;
    }
  }
  // The bound is useful: many boxes are decided without sampling.
  EXPECT_GT(culled, 300);
  EXPECT_GT(straddling, 100);
}

TEST(Program, ColoursMatchTheReferenceOnTheSurface) {
  int compared = 0;
  for (unsigned seed = 1; seed <= 40; ++seed) {
    TreeGen g(seed + 700);
    Tree t = g.tree(4);
    if (g.pick(2)) t.mutableNode(t.root()).color.reset();
    ReferenceEvaluator ref(t);
    Program prog = Program::compile(t);
    Workspace ws;
    Points pts = samplePoints(t, seed, 0, 300);
    if (pts.size() == 0) continue;
    Box3 box;
    for (std::size_t i = 0; i < pts.size(); ++i) box.extend(pts.at(i));
    std::vector<float> r(pts.size()), gg(pts.size()), b(pts.size());
    prog.colorsInBox(pts.soa(), r.data(), gg.data(), b.data(), box.grown(1e-3), ws);
    for (std::size_t i = 0; i < pts.size(); ++i) {
      Color c = ref.color(pts.at(i));
      ASSERT_NEAR(r[i], c.x, 1e-4) << "seed " << seed;
      ASSERT_NEAR(gg[i], c.y, 1e-4) << "seed " << seed;
      ASSERT_NEAR(b[i], c.z, 1e-4) << "seed " << seed;
      ++compared;
    }
  }
  EXPECT_GT(compared, 3000);
}

namespace {

// An operator over `count` random primitives scattered in a cube of side `side` (fixed seed):
// some placed by their own transform, a few small blends among them. The difference's first
// child is a large sphere over the cube; the intersection's children are large spheres that
// all contain the cube's centre, so that neither is empty.
Tree manyChildren(NodeType op, std::size_t count, unsigned seed, double side) {
  TreeGen g(seed);
  std::vector<Node> kids;
  for (std::size_t i = 0; i < count; ++i) {
    Node n = g.primitive();
    const Vec3 at{g.uni(0, side), g.uni(0, side), g.uni(0, side)};
    if (op == NodeType::Intersection) {
      n = makeNode(NodeType::Point);
      n.center = Vec3{side / 2, side / 2, side / 2} + g.vec(side / 4);
      n.radius = side;
    } else if (op == NodeType::Difference && i == 0) {
      n = makeNode(NodeType::Point);
      n.center = {side / 2, side / 2, side / 2};
      n.radius = side;
    } else if (g.pick(4) == 0) {
      n.transform = Transform{at, g.unitVec(), g.uni(-90, 90), {1, 1, 1}};
    } else {
      n = makeNode(NodeType::Point);
      n.center = at;
      n.radius = g.uni(0.5, 1.2);
    }
    kids.push_back(n);
  }
  Tree t = blot::test::combineNodes(op, kids, op == NodeType::Ricci ? 2.5 : 30);
  // A few children become blends of two (nested operators under the indexed one).
  for (int k = 0; k < 8; ++k) {
    const NodeId parent = t.root();
    const NodeId child = t.node(parent).children[std::size_t(g.pick(int(count - 1))) + 1];
    if (t.node(child).type != NodeType::Point) continue;
    Node extra = makeNode(NodeType::Point);
    extra.id = t.allocateId();
    extra.center = t.node(child).center + g.vec(0.5);
    Node b = makeNode(NodeType::Blend);
    b.id = t.allocateId();
    b.children = {child, extra.id};
    t.put(extra);
    t.put(b);
    auto& ch = t.mutableNode(parent).children;
    *std::find(ch.begin(), ch.end(), child) = b.id;
  }
  t.relink();
  t.checkInvariants();
  return t;
}

// Points in the root's box that lie outside the box of every child.
Points outsideEveryChild(const Tree& t, unsigned seed, std::size_t count) {
  TreeGen g(seed);
  const Box3 b = t.worldBounds().grown(0.5);
  std::vector<Box3> boxes;
  for (NodeId c : t.node(t.root()).children) boxes.push_back(t.bounds(c));
  Points pts;
  for (std::size_t tries = 0; pts.size() < count && tries < 400 * count; ++tries) {
    const Vec3 p{g.uni(b.lo.x, b.hi.x), g.uni(b.lo.y, b.hi.y), g.uni(b.lo.z, b.hi.z)};
    const Vec3 q{float(p.x), float(p.y), float(p.z)};
    if (std::none_of(boxes.begin(), boxes.end(), [&](const Box3& x) { return x.grown(1e-4).contains(q); })) pts.add(q);
  }
  return pts;
}

}  // namespace

// Operators with many children are specialised through a box tree over the children; the
// pruned program agrees with the reference evaluator everywhere, including between the
// children (where every child's box misses the point), through every entry point.
TEST(Program, ManyChildrenPrunedByBoxTreeConform) {
  const NodeType ops[] = {NodeType::Blend, NodeType::Union, NodeType::Intersection, NodeType::Difference,
                          NodeType::Ricci, NodeType::BoundedBlend};
  for (NodeType op : ops) {
    const std::string what = "many-children " + std::string(nodeTypeName(op));
    const unsigned seed = 40 + unsigned(op);
    Tree t = manyChildren(op, 400, seed, 16);
    expectConforms(t, samplePoints(t, seed, 2000, 600), what);
    // Between the children: the reference's field there, and the program's.
    Points gaps = outsideEveryChild(t, seed + 1, 400);
    if (op != NodeType::Intersection && op != NodeType::Difference) {
      ASSERT_GE(gaps.size(), 100u) << what;
      ReferenceEvaluator ref(t);
      for (std::size_t i = 0; i < gaps.size(); i += 37) ASSERT_EQ(ref.value(gaps.at(i)), 0.0) << what;
    }
    expectConforms(t, gaps, what + " (outside every child)");
    // The parallel path, boxes and intervals.
    Program prog = Program::compile(t);
    Points pts = samplePoints(t, seed + 2, 5000, 0);
    Results serial(pts.size()), par(pts.size());
    Workspace ws;
    prog.evaluate(pts.soa(), serial.soa(), ws);
    prog.evaluateParallel(pts.soa(), par.soa());
    EXPECT_EQ(serial.v, par.v) << what;
    ReferenceEvaluator ref(t);
    TreeGen g(seed + 3);
    const Box3 world = t.worldBounds();
    for (int b = 0; b < 40; ++b) {
      const Vec3 c{g.uni(world.lo.x, world.hi.x), g.uni(world.lo.y, world.hi.y), g.uni(world.lo.z, world.hi.z)};
      const double r = g.uni(0.05, 2.0);
      const Box3 box = Box3::of(c - Vec3{r, r, r}, c + Vec3{r, r, r});
      Points in;
      for (int i = 0; i < 64; ++i) in.add({g.uni(box.lo.x, box.hi.x), g.uni(box.lo.y, box.hi.y), g.uni(box.lo.z, box.hi.z)});
      std::vector<float> v(in.size());
      prog.evaluateInBox(in.soa(), {v.data()}, box, ws);
      auto [lo, hi] = prog.interval(box, ws);
      for (std::size_t i = 0; i < in.size(); ++i) {
        ASSERT_NEAR(v[i], ref.value(in.at(i)), 2e-5) << what << " box " << b;
        ASSERT_GE(v[i], lo) << what << " box " << b;
        ASSERT_LE(v[i], hi) << what << " box " << b;
      }
    }
  }
}

// Small batches spread over a scene of thousands of primitives (as a tile's rays are) are
// split before their tape is built: the values are those of each point on its own, bit for
// bit, and the reference's.
TEST(Program, SpreadBatchesOverManyChildrenSplitAndAgree) {
  Tree t = manyChildren(NodeType::Blend, 3000, 9, 30);
  Program prog = Program::compile(t);
  ReferenceEvaluator ref(t);
  Points pts = samplePoints(t, 10, 2000, 0);
  Workspace ws;
  std::vector<float> v(pts.size()), gx(pts.size()), gy(pts.size()), gz(pts.size());
  for (std::size_t s = 0; s < pts.size(); s += 50)
    prog.evaluate({pts.x.data() + s, pts.y.data() + s, pts.z.data() + s, 50},
                  {v.data() + s, gx.data() + s, gy.data() + s, gz.data() + s}, ws);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const FieldSample one = prog.sample(pts.at(i));
    ASSERT_EQ(float(one.value), v[i]) << i;
    ASSERT_EQ(float(one.gradient.y), gy[i]) << i;
    if (i % 5 == 0) {
      ASSERT_NEAR(ref.value(pts.at(i)), v[i], 2e-5) << i;
    }
  }
}
