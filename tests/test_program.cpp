// Conformance of the compiled program with the reference evaluator, on random trees and on
// every bundled scene, over uniform and near-surface points; plus determinism across batch
// layouts and thread counts, and the effect of pruning.
#include <gtest/gtest.h>

#include <filesystem>
#include <tbb/global_control.h>

#include "blot/blobtree/program.h"
#include "blot/blobtree/scene.h"
#include "tree_gen.h"

using namespace blot::blobtree;
using blot::test::TreeGen;

namespace {

using blot::test::Points;

struct Results {
  std::vector<float> v, gx, gy, gz;
  explicit Results(std::size_t n) : v(n), gx(n), gy(n), gz(n) {}
  FieldSoA soa() { return {v.data(), gx.data(), gy.data(), gz.data()}; }
};

// Uniform points in the (slightly grown) bounds, and points near the surface found by
// rejection with the reference field in [0.3, 0.7].
Points samplePoints(const Tree& t, unsigned seed, std::size_t uniform, std::size_t nearSurface) {
  ReferenceEvaluator ev(t);
  TreeGen g(seed);
  Box3 b = t.worldBounds().grown(0.2);
  Points pts;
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
