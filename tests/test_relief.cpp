// Relief regions (blot/blobtree/relief.h, seed 000): the Poisson height field against analytic
// solutions (a disc with constant f is a paraboloid), the locality of hard bumps, feature-line
// creases, soft bumps, refine heights, the kept factorisation, the shell field (surface,
// gradient, bounds, Lipschitz), topology with holes, and the errors for bad relief nodes.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "blot/blobtree/edit.h"
#include "blot/blobtree/error.h"
#include "blot/blobtree/eval_reference.h"
#include "blot/blobtree/program.h"
#include "blot/blobtree/relief.h"
#include "blot/blobtree/relief_detail.h"
#include "blot/blobtree/scene.h"
#include "blot/npr/creases.h"
#include "blot/npr/ink.h"
#include "blot/polygonize/mesh_checks.h"
#include "blot/polygonize/mesher.h"
#include "error_helpers.h"
#include "tree_helpers.h"

using namespace blot::blobtree;
using namespace blot::polygonize;

namespace {

using blot::test::single;

// The relief tests sample circles at 96 points.
std::vector<Vec2> circle(Vec2 c, double r, int n = 96, bool clockwise = false) {
  return blot::test::circle(c, r, n, clockwise);
}

constexpr double kPi = std::numbers::pi;

Node reliefNode(Contours curve, double f = 1) {
  Node n = makeNode(NodeType::Relief);
  n.id = 1;
  n.curve = std::move(curve);
  n.laplacian = f;
  n.radius = 0.3;
  n.thickness = 0.15;
  validateNode(n);
  return n;
}


// f must throw blot::Error whose message holds `part`.
template <class F>
void expectMessage(F&& f, const std::string& part) {
  const auto err = blot::test::errorOf(f);
  ASSERT_TRUE(err);
  EXPECT_NE(std::string(err->what()).find(part), std::string::npos) << "got: " << err->what();
}

}  // namespace

TEST(Relief, DiscWithConstantLaplacianIsTheParaboloid) {
  // -Δφ = f / S on a disc of radius a = S with φ = 0 on the circle: φ = f (a² - r²) / (4 S).
  for (double f : {1.0, -2.5}) {
    Node n = reliefNode({circle({0, 0}, 1)}, f);
    auto r = ReliefSurface::of(n);
    EXPECT_DOUBLE_EQ(r->size(), 1.0);
    const double peak = std::abs(f) / 4;
    double worst = 0;
    for (int i = 0; i < 400; ++i) {
      const double rho = 0.95 * std::sqrt((i + 0.5) / 400), a = i * 2.39996;
      const Vec2 p{rho * std::cos(a), rho * std::sin(a)};
      worst = std::max(worst, std::abs(r->height(p) - f * (1 - rho * rho) / 4));
    }
    EXPECT_LT(worst, 0.01 * peak) << "f = " << f;
    // The gradient of the paraboloid, -f r / (2 S), at half the radius.
    Vec2 g;
    r->height({0.5, 0}, &g);
    EXPECT_NEAR(g.x, -f * 0.5 / 2, 0.02 * std::abs(f));
    EXPECT_NEAR(g.y, 0, 0.01 * std::abs(f));
  }
}

TEST(Relief, SolutionIsLinearInTheLaplacianAndReusesTheFactorisation) {
  // The factorisation is kept with the node: an edit of its f in the tree re-solves only.
  Tree t = single(reliefNode({circle({0.3, -0.2}, 1.2)}, 0.7));
  const Node a = t.node(t.root());
  auto ra = ReliefSurface::of(a);
  EditHistory h(t);
  h.setParam(t.root(), "laplacian", 2.1);
  auto rb = ReliefSurface::of(t.node(t.root()));
  EXPECT_TRUE(rb->stats().factor_reused) << "a new f must re-solve on the kept factorisation";
  ASSERT_EQ(ra->heights().size(), rb->heights().size());
  for (std::size_t k = 0; k < ra->heights().size(); k += 7)
    ASSERT_NEAR(rb->heights()[k], 3 * ra->heights()[k], 1e-9 * (1 + std::abs(rb->heights()[k])));
  // A fresh build factorises again and gives the same heights.
  auto fresh = ReliefSurface::build(a, true);
  EXPECT_FALSE(fresh->stats().factor_reused);
  EXPECT_GT(fresh->stats().unknowns, 5000u);
  for (std::size_t k = 0; k < ra->heights().size(); k += 7) ASSERT_NEAR(fresh->heights()[k], ra->heights()[k], 1e-12);
}

TEST(Relief, HardBumpLeavesTheSurfaceOutsideItUnchanged) {
  // A circular hard bump has zero net Laplacian and is radially symmetric, so (by Gauss'
  // theorem and the mean-value property of the Green's function's regular part) the
  // solution outside it is exactly the base surface's.
  Node base = reliefNode({circle({0, 0}, 1)}, 1);
  Node bump = base;
  for (double q : {3.0, -3.0}) {
    bump.hard_bumps = {{circle({0.25, 0.1}, 0.3), q, 0.05, {1, 0}}};
    validateNode(bump);
    auto r0 = ReliefSurface::of(base), r1 = ReliefSurface::of(bump);
    double inside = 0, outside = 0;
    for (int i = 0; i < 2000; ++i) {
      const double rho = 0.97 * std::sqrt((i + 0.5) / 2000), a = i * 2.39996;
      const Vec2 p{rho * std::cos(a), rho * std::sin(a)};
      const double d = length(p - Vec2{0.25, 0.1}), diff = r1->height(p) - r0->height(p);
      if (d < 0.2) inside = std::max(inside, q * diff);
      if (d > 0.36) outside = std::max(outside, std::abs(diff));
    }
    EXPECT_GT(inside, 0.02) << "q = " << q << " raises (q > 0) or sinks (q < 0) the inside";
    EXPECT_LT(outside, 0.03 * inside) << "q = " << q << ": the surface outside the bump moved";
  }
}

TEST(Relief, SoftBumpSetsItsOwnLaplacian) {
  Node base = reliefNode({circle({0, 0}, 1)}, 0.5);
  Node dent = base;
  dent.soft_bumps = {{circle({0, 0}, 0.4), -3, 0, {1, 0}}};
  auto r0 = ReliefSurface::of(base), r1 = ReliefSurface::of(dent);
  EXPECT_LT(r1->height({0, 0}), r0->height({0, 0}) - 0.05) << "a negative f dents the middle";
  // Inside the sub-region the solved f is the bump's.
  const auto& f = r1->laplacians();
  int hits = 0;
  for (double v : f) hits += v == -3;
  EXPECT_GT(hits, 500);
}

TEST(Relief, FeatureLineMakesACreaseOfTheRequestedDepth) {
  Node base = reliefNode({circle({0, 0}, 1)}, 0.5);
  base.grid = 192;
  for (double p : {0.6, -0.6}) {
    Node line = base;
    line.feature_lines = {{{{-0.6, 0}, {0.6, 0}}, p, 0.1, {1, 0}}};
    auto r0 = ReliefSurface::of(base), r1 = ReliefSurface::of(line);
    // Across the middle of the line: a tent p gamma / 2 high on the line, nothing beyond gamma.
    const double onLine = r1->height({0, 0}) - r0->height({0, 0});
    const double beyond = r1->height({0, 0.3}) - r0->height({0, 0.3});
    EXPECT_NEAR(onLine, p * 0.1 / 2, 0.25 * std::abs(p) * 0.05) << "p = " << p;
    EXPECT_LT(std::abs(beyond), 0.15 * std::abs(onLine)) << "p = " << p;
    // A crease: the slope across the line jumps by about p.
    Vec2 gl, gr;
    r1->height({0, -0.02}, &gl);
    r1->height({0, 0.02}, &gr);
    Vec2 bl, br;
    r0->height({0, -0.02}, &bl);
    r0->height({0, 0.02}, &br);
    EXPECT_NEAR((gl.y - bl.y) - (gr.y - br.y), p, 0.35 * std::abs(p)) << "p = " << p;
  }
}

// A feature line may run far out of the region (a stray point of a stroke, or a fuzzed file):
// only the stretch over the grid counts, so it costs the grid it crosses, not its length (a
// point at 1e6 once made ten million empty bins), and the crease inside is the one of the line
// stopped just past the region's edge.
TEST(Relief, AFeatureLineRunningFarOutCostsOnlyTheGrid) {
  Node base = reliefNode({circle({0, 0}, 1)}, 0.5);
  Node near = base, far = base;
  near.feature_lines = {{{{-0.6, 0}, {0.6, 0}, {1.5, 0}}, 0.6, 0.1, {1, 0}}};
  far.feature_lines = {{{{-0.6, 0}, {0.6, 0}, {1e6, 0}}, 0.6, 0.1, {1, 0}}};
  auto rn = ReliefSurface::of(near), rf = ReliefSurface::of(far);
  for (double x : {-0.4, 0.0, 0.4})
    EXPECT_NEAR(rf->height({x, 0}), rn->height({x, 0}), 0.02 * std::abs(rn->height({x, 0}))) << x;
  // The file the fuzzer found (a leaf whose last feature line has a point at x = 927515).
  const Scene s = loadScene(std::string(BLOT_SOURCE_DIR) + "/tests/data/relief_far_feature_line.json");
  MeshOptions mo;
  mo.resolution = 64;
  const TopologyReport t = analyzeTopology(polygonize(s.tree, mo));
  EXPECT_TRUE(t.watertight());
}

TEST(Relief, RefineSetsTheBoundaryHeights) {
  // Boundary heights h(u) = 0.3 u along x over the whole disc: with f = 0 the harmonic
  // solution is the plane φ = 0.3 x.
  Node n = reliefNode({circle({0, 0}, 1)}, 0);
  n.refine = {{{{-1.5, -0.45}, {1.5, 0.45}}, 0, 0, {1, 0}}};
  validateNode(n);
  auto r = ReliefSurface::of(n);
  double worst = 0;
  for (int i = 0; i < 300; ++i) {
    const double rho = 0.95 * std::sqrt((i + 0.5) / 300), a = i * 2.39996;
    const Vec2 p{rho * std::cos(a), rho * std::sin(a)};
    worst = std::max(worst, std::abs(r->height(p) - 0.3 * p.x));
  }
  EXPECT_LT(worst, 0.005);
  // A profile over the right half only lifts that side and leaves the far side at 0.
  Node half = reliefNode({circle({0, 0}, 1)}, 0);
  half.refine = {{{{0.2, 0}, {1.2, 0.5}}, 0, 0, {1, 0}}};
  auto rh = ReliefSurface::of(half);
  EXPECT_GT(rh->height({0.9, 0}), 0.25);
  EXPECT_NEAR(rh->height({-0.9, 0}), 0, 0.02);
}

TEST(Relief, ShellFieldIsHalfOnItsSurfaces) {
  Node n = reliefNode({circle({0, 0}, 1)}, 1);
  Tree t = single(n);
  ReferenceEvaluator e(t);
  auto r = ReliefSurface::of(n);
  const double half = 0.5 * n.thickness * r->size();
  for (Vec2 p : {Vec2{0, 0}, Vec2{0.4, 0.3}, Vec2{-0.6, 0.1}}) {
    Vec2 g;
    const double phi = r->height(p, &g), N = std::sqrt(1 + dot(g, g));
    EXPECT_GT(e.value({p.x, p.y, phi}), 0.5);
    EXPECT_NEAR(e.value({p.x, p.y, phi + half * N}), 0.5, 0.01) << p.x << "," << p.y;
    EXPECT_NEAR(e.value({p.x, p.y, phi - half * N}), 0.5, 0.01) << p.x << "," << p.y;
    EXPECT_LT(e.value({p.x, p.y, phi + 2 * half * N}), 0.5);
  }
  // Outside the region the field is below the iso-value, and 0 farther than R.
  EXPECT_LT(e.value({1.05, 0, 0}), 0.5);
  EXPECT_EQ(e.value({1.5, 0, 0}), 0.0);
}

TEST(Relief, GradientBoundsAndCompiledProgram) {
  Node n = reliefNode({circle({0, 0}, 1), circle({0.3, 0.2}, 0.25, 64, true)}, 1.5);
  n.hard_bumps = {{circle({-0.4, -0.3}, 0.3), 2, 0.05, {1, 0}}};
  n.feature_lines = {{{{-0.8, 0.5}, {0.0, 0.7}, {0.6, 0.55}}, -0.5, 0.05, {1, 0}}};
  n.center = {0.2, -0.1, 0.3};
  n.plane_x = {0.8, 0, 0.6};
  n.plane_y = {0, 1, 0};
  validateNode(n);
  Tree t = single(n);
  ReferenceEvaluator e(t);
  std::mt19937 rng(7);
  const Box3 b = t.worldBounds();
  const double L = t.lipschitz(t.root());
  const Box3 wide = b.grown(0.3 * length(b.hi - b.lo));
  std::uniform_real_distribution<double> ux(wide.lo.x, wide.hi.x), uy(wide.lo.y, wide.hi.y), uz(wide.lo.z, wide.hi.z);
  int checked = 0, inside = 0;
  double worstRatio = 0;
  const Program prog = Program::compile(t);
  for (int i = 0; i < 40000; ++i) {
    const Vec3 p{ux(rng), uy(rng), uz(rng)};
    const FieldSample s = e.sample(p);
    if (!b.contains(p)) {
      ASSERT_EQ(s.value, 0.0) << "field outside its bounds";
    }
    worstRatio = std::max(worstRatio, length(s.gradient) / L);
    inside += s.value > 0.5;
    // The compiled program evaluates the same field (in float).
    ASSERT_NEAR(prog.value(p), s.value, 2e-5);
    if (s.value < 0.02 || s.value > 0.98 || checked >= 300) continue;
    const Vec3 fd = blot::test::centralGradient([&](const Vec3& q) { return e.value(q); }, p, 1e-6);
    // Away from the crease where the wall meets the sheets (d = max(s, sz) switches).
    if (length(fd - s.gradient) < 2e-3 * std::max(1.0, length(fd))) ++checked;
  }
  EXPECT_GT(inside, 20);
  EXPECT_GE(checked, 250) << "the gradient matches finite differences away from creases";
  EXPECT_LE(worstRatio, 1.0) << "|grad f| above the Lipschitz bound";
}

TEST(Relief, RegionWithTwoHolesMeshesToAGenusTwoShell) {
  // Ω = a disc with two holes; the shell around it is a closed surface of genus 2, and the
  // holes stay open (the field is below 0.5 at their centres).
  Node n = reliefNode({circle({0, 0}, 1), circle({-0.45, 0}, 0.25, 64, true), circle({0.45, 0}, 0.25, 64, true)}, 1);
  Tree t = single(n);
  ReferenceEvaluator e(t);
  auto r = ReliefSurface::of(n);
  for (Vec2 c : {Vec2{-0.45, 0}, Vec2{0.45, 0}})
    for (double z = -0.3; z <= 0.3; z += 0.02) EXPECT_LT(e.value({c.x, c.y, z}), 0.5) << "hole closed at z = " << z;
  // φ = 0 on the holes' rims too, so the middle between the holes stays low.
  EXPECT_LT(r->height({0, 0}), r->height({0, 0.6}));
  MeshOptions o;
  o.resolution = 128;
  Mesh m = polygonize(t, o);
  TopologyReport tr = analyzeTopology(m);
  EXPECT_TRUE(tr.watertight());
  EXPECT_EQ(tr.components, 1u);
  EXPECT_EQ(tr.genus(), 2);
}

TEST(Relief, SceneFileRoundTripAndErrors) {
  const std::string good = R"({"format": "blot-scene", "version": 1, "root": {"type": "relief", "curve": [[[0,0],[2,0],[2,2],[0,2]]], "laplacian": 0.5,
    "soft_bumps": [{"curve": [[0.5,0.5],[1,0.5],[1,1]], "f": -1}],
    "hard_bumps": [{"curve": [[1,1],[1.6,1],[1.6,1.6],[1,1.6]], "q": 2}],
    "feature_lines": [{"points": [[0.2,1.8],[1.8,1.8]], "p": 0.4, "gamma": 0.08}],
    "refine": [{"axis": [0, 1], "profile": [[0, 0], [2, 0.3]], "select": [[-1,-1],[3,-1],[3,0.5],[-1,0.5]]}],
    "align": [{"points": [[2, 1], [2, 2]], "select": [[1.5,0.5],[2.5,0.5],[2.5,2.5]]}, {"points": [[0, 0, 0.1], [1, 0, 0.2]]}]}})";
  blot::test::expectErrorWith([&] { parseScene(good, "relief.json"); }, "align[0].points[0] must be [x, y, h]", "relief.json:");
  const std::string fixed = std::string(good).replace(good.find("[[2, 1], [2, 2]]"), 16, "[[2, 1, 0.3], [2, 2, 0.4]]");
  Scene s = parseScene(fixed, "relief.json");
  const Node& n = s.tree.node(s.tree.root());
  ASSERT_EQ(n.hard_bumps.size(), 1u);
  EXPECT_DOUBLE_EQ(n.hard_bumps[0].width, 0.04) << "band defaults";
  EXPECT_DOUBLE_EQ(n.feature_lines[0].width, 0.08);
  EXPECT_EQ(n.refine[0].axis, (Vec2{0, 1}));
  EXPECT_EQ(n.refine[0].select.size(), 4u);
  ASSERT_EQ(n.align.size(), 2u);
  EXPECT_EQ(n.align[0].heights, (std::vector<double>{0.3, 0.4}));
  EXPECT_EQ(n.align[0].select.size(), 3u);
  Scene back = parseScene(writeScene(s), "again.json");
  EXPECT_TRUE(back.tree.node(back.tree.root()) == n);

  struct Bad {
    std::string json, message;
  };
  const std::string head = R"({"format": "blot-scene", "version": 1, "root": {"type": "relief", "curve": [[[0,0],[2,0],[2,2],[0,2]]], )";
  const Bad bad[] = {
      {head + R"("soft_bumps": [{"curve": [[0.5,0.5],[1,0.5],[1,1]]}]}})", "missing"},
      {head + R"("soft_bumps": [{"curve": [[0.5,0.5],[1,0.5],[1,1]], "f": 1, "q": 2}]}})", "unknown key \"q\""},
      {head + R"("soft_bumps": [{"curve": [[0.5,0.5],[1,0.5]], "f": 1}]}})", "soft_bumps[0].curve has 2 points"},
      {head + R"("hard_bumps": [{"curve": [[1,1],[1.6,1],[1.6,1.6]], "q": 1, "band": 0}]}})", "hard_bumps[0].band = 0"},
      {head + R"("hard_bumps": [{"curve": [[1,1],[1.01,1],[1.01,1.01]], "q": 1}]}})", "hard_bumps[0].curve encloses"},
      {head + R"("feature_lines": [{"points": [[0,0],[1,1]], "p": 1e9}]}})", "feature_lines[0].p = 1e+09"},
      {head + R"("refine": [{"profile": [[0,0],[1,1],[0.5,2]]}]}})", "monotonic"},
      {head + R"("refine": [{"axis": [0,0], "profile": [[0,0],[1,1]]}]}})", "axis must be non-zero"},
      {head + R"("thickness": 0}})", "thickness = 0"},
      {head + R"("refine": [{"profile": [[0,0],[1,1]], "select": [[0,0],[1,1]]}]}})", "refine[0].select has 2 points"},
      {head + R"("align": [{"points": [[0,0,1]]}]}})", "align[0].points has 1 points"},
      {head + R"("align": [{"points": [[0,0,1],[1,0,1e9]]}]}})", "out of range"},
      {head + R"("align": [{"points": [[0,0,1],[1,0,2]], "p": 1}]}})", "unknown key \"p\""},
      {head + R"("grid": 600}})", "grid = 600 is out of range [16, 512] for a relief"},
      {head + R"("laplacian": "big"}})", "laplacian must be"},
      // Details that would silently do nothing, or have no consistent inside.
      {head + R"("soft_bumps": [{"curve": [[3,3],[4,3],[4,4]], "f": 1}]}})", "soft_bumps[0].curve lies outside the relief's region"},
      {head + R"("hard_bumps": [{"curve": [[3,3],[4,3],[4,4]], "q": 1}]}})", "hard_bumps[0].curve lies outside the relief's region"},
      {head + R"("hard_bumps": [{"curve": [[-1,-1],[3,-1],[3,3],[-1,3]], "q": 1}]}})", "hard_bumps[0].curve is larger than the relief's region"},
      {head + R"("hard_bumps": [{"curve": [[0.5,0.5],[1.5,1.5],[1.5,0.5],[0.5,1.5]], "q": 1}]}})", "hard_bumps[0].curve: contour 0 crosses itself"},
      {head + R"("feature_lines": [{"points": [[3,3],[4,4]], "p": 0.4}]}})", "feature_lines[0] lies outside the relief's region"},
      {R"({"format": "blot-scene", "version": 1, "root": {"type": "relief", "curve": [[[0,0],[2,0],[2,2],[0,2]], [[0,0],[2,0],[2,2],[0,2]]]}})",
       "contours 0 and 1 overlap along an edge"},
  };
  for (const Bad& b : bad) {
    SCOPED_TRACE(b.json);
    blot::test::expectErrorWith([&] { parseScene(b.json, "bad.json"); }, b.message, "bad.json:");
  }
}

TEST(Relief, DesignLinesLieOnTheShellAndDrawOnlyWhereVisible) {
  // A feature line and a hard bump: each laid on both sheets (4 curves), every point on the
  // shell's surface; drawn from the front only the upper sheet's copies show.
  Node n = reliefNode({circle({0, 0}, 1)}, 1);
  n.feature_lines = {{{{-0.6, -0.4}, {0.6, -0.4}}, 0.6, 0.05, {1, 0}}};
  n.hard_bumps = {{circle({0, 0.3}, 0.3), 2, 0.05, {1, 0}}};
  n.transform = Transform{{0.5, 0, 0}, {0, 1, 0}, 10, {1, 1, 1}};
  validateNode(n);
  Scene s;
  s.tree = single(n);
  s.camera.eye = {0.5, 0, 6};
  s.camera.target = {0.5, 0, 0};
  const auto lines = blot::npr::reliefDesignLines(s.tree);
  ASSERT_EQ(lines.size(), 4u);
  ReferenceEvaluator e(s.tree);
  std::size_t points = 0;
  for (const auto& c : lines)
    for (const Vec3& p : c.points) {
      ASSERT_NEAR(e.value(p), 0.5, 0.02) << p.x << "," << p.y << "," << p.z;
      ++points;
    }
  EXPECT_TRUE(lines[2].closed || lines[3].closed) << "the bump's rim is a closed curve";
  blot::npr::InkOptions o;
  o.width = 400, o.height = 300, o.particles = 1500;
  const blot::npr::InkDrawing d = blot::npr::drawInk(s, o);
  std::size_t drawn = 0;
  for (const auto& st : d.strokes)
    if (st.kind == "feature") drawn += st.points.size();
  EXPECT_GT(drawn, points / 4) << "the front copies are drawn";
  EXPECT_LT(drawn, 3 * points / 4) << "the back copies are hidden";
}

TEST(Relief, ASolidReliefIsTheHeightFieldDownToItsBase) {
  // A disc of radius S = 1 with f = 2: φ = (1 - r²) / 2. The solid from φ down to the base
  // plane z = -t S holds ∫φ dA + π S² t S = π f S³ / 8 + π t S³ (less a little at its rounded
  // rims).
  Node n = reliefNode({circle({0, 0}, 1)}, 2);
  n.thickness = 0.2;
  n.relief_solid = 1;
  validateNode(n);
  const Tree t = single(n);
  ReferenceEvaluator e(t);
  EXPECT_GT(e.value({0, 0, 0.2}), 0.5) << "inside, under the top";
  EXPECT_GT(e.value({0.5, 0, -0.1}), 0.5) << "inside, above the base";
  EXPECT_LT(e.value({0.5, 0, -0.3}), 0.5) << "below the base";
  EXPECT_NEAR(e.value({0, 0, 0.5}), 0.5, 0.02) << "the top at φ(0) = 0.5";
  MeshOptions o;
  o.resolution = 128;
  const Mesh m = polygonize(t, o);
  const TopologyReport tr = analyzeTopology(m);
  EXPECT_TRUE(tr.watertight());
  EXPECT_EQ(tr.genus(), 0);
  const double expected = kPi * 2 / 8 + kPi * 0.2;
  EXPECT_NEAR(enclosedVolume(m), expected, 0.04 * expected);
  // The compiled program (the batch kernels) agrees with value(), and the gradient with
  // finite differences; |grad f| stays under the Lipschitz bound.
  const Program prog = Program::compile(t);
  const double L = t.lipschitz(t.root());
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.3, 1.3), w(-0.6, 0.8);
  int checked = 0;
  for (int i = 0; i < 20000; ++i) {
    const Vec3 p{u(rng), u(rng), w(rng)};
    const FieldSample s = e.sample(p);
    ASSERT_NEAR(prog.value(p), s.value, 2e-5);
    ASSERT_LE(length(s.gradient), L);
    if (s.value < 0.02 || s.value > 0.98 || checked >= 300) continue;
    const Vec3 fd = blot::test::centralGradient([&](const Vec3& q) { return e.value(q); }, p, 1e-6);
    if (length(fd - s.gradient) < 2e-3 * std::max(1.0, length(fd))) ++checked;
  }
  EXPECT_GE(checked, 250);
  // A shell and a solid differ only by the key; 0.5 is neither.
  n.relief_solid = 0.5;
  EXPECT_THROW(validateNode(n), NodeError);
}

TEST(ReliefDetail, EditsOneDetailOnTheKeptFactorisationAndUndoes) {
  // A hard bump's q set negative through its reference turns the bump into a dent (the
  // paper's bump/dent ambiguity settled by the sign), re-solving on the kept factorisation;
  // its band and removal are one undoable edit each.
  Node n = reliefNode({circle({0, 0}, 1)}, 0.5);
  n.soft_bumps = {{circle({-0.5, 0}, 0.2), 2, 0, {1, 0}}};
  n.hard_bumps = {{circle({0.3, 0}, 0.3), 3, 0.05, {1, 0}}};
  n.feature_lines = {{{{-0.6, 0.5}, {0.6, 0.5}}, 0.5, 0.05, {1, 0}}};
  Tree t = single(n);
  const NodeId id = t.root();
  const double before = ReliefSurface::of(t.node(id))->height({0.3, 0});
  EditHistory h(t);
  const ReliefDetailRef bump{id, "hard_bumps", 0};
  EXPECT_EQ(detailLabel(bump), "hard bump 1");
  EXPECT_EQ(reliefDetail(t, bump).value, 3);
  setReliefDetail(h, bump, "q", -3);
  auto r = ReliefSurface::of(t.node(id));
  EXPECT_TRUE(r->stats().factor_reused) << "a detail's edit must re-solve on the kept factorisation";
  EXPECT_LT(r->height({0.3, 0}), before - 0.1) << "q < 0 sinks the bump into a dent";
  setReliefDetail(h, bump, "band", 0.1);
  EXPECT_EQ(t.node(id).hard_bumps[0].width, 0.1);
  // The crease's p and gamma; a soft bump's f.
  setReliefDetail(h, {id, "feature_lines", 0}, "p", -0.7);
  setReliefDetail(h, {id, "feature_lines", 0}, "gamma", 0.08);
  setReliefDetail(h, {id, "soft_bumps", 0}, "f", -1);
  EXPECT_EQ(t.node(id).feature_lines[0].value, -0.7);
  EXPECT_EQ(t.node(id).feature_lines[0].width, 0.08);
  EXPECT_EQ(t.node(id).soft_bumps[0].value, -1);
  removeReliefDetail(h, {id, "soft_bumps", 0});
  EXPECT_TRUE(t.node(id).soft_bumps.empty());
  // Six edits, six undo steps, back to the original node.
  EXPECT_EQ(h.undoCount(), 6u);
  for (int i = 0; i < 6; ++i) h.undo();
  EXPECT_EQ(t.node(id).hard_bumps, n.hard_bumps);
  EXPECT_EQ(t.node(id).soft_bumps, n.soft_bumps);
  EXPECT_EQ(t.node(id).feature_lines, n.feature_lines);
}

TEST(ReliefDetail, EachKindOfBadReferenceOrValueIsAnErrorThatChangesNothing) {
  Node n = reliefNode({circle({0, 0}, 1)}, 0.5);
  n.hard_bumps = {{circle({0.3, 0}, 0.3), 3, 0.05, {1, 0}}};
  Tree t = single(n);
  const NodeId id = t.root();
  EditHistory h(t);
  expectMessage([&] { reliefDetail(t, {id + 7, "hard_bumps", 0}); }, "is not a relief");
  expectMessage([&] { reliefDetail(t, {id, "bumps", 0}); }, "not \"bumps\"");
  expectMessage([&] { reliefDetail(t, {id, "hard_bumps", 1}); }, "has 1 hard_bumps, so no hard_bumps[1]");
  expectMessage([&] { setReliefDetail(h, {id, "hard_bumps", 0}, "p", 1); }, "takes q or band");
  expectMessage([&] { setReliefDetail(h, {id, "hard_bumps", 0}, "q", 101); }, "must be in [-100, 100]");
  expectMessage([&] { setReliefDetail(h, {id, "hard_bumps", 0}, "q", NAN); }, "must be in [-100, 100]");
  expectMessage([&] { setReliefDetail(h, {id, "hard_bumps", 0}, "band", 0); }, "must be in (0, 1]");
  expectMessage([&] { removeReliefDetail(h, {id, "refine", 0}); }, "has 0 refine");
  EXPECT_EQ(h.undoCount(), 0u);
  EXPECT_EQ(t.node(id).hard_bumps, n.hard_bumps);
}

TEST(Relief, ASelectionCurveLimitsARefineToTheBoundaryInsideIt) {
  // A refine lifting the whole span u in [-1, 1] by 0.4, but selected to the right half
  // (x > 0.3): the left edge stays at 0, the right edge rises.
  Node n = reliefNode({circle({0, 0}, 1)}, 0);
  n.refine = {{{{-1.2, 0.4}, {1.2, 0.4}}, 0, 0, {1, 0}, {{0.3, -2}, {2, -2}, {2, 2}, {0.3, 2}}, {}}};
  validateNode(n);
  auto r = ReliefSurface::of(n);
  EXPECT_NEAR(r->height({0.97, 0}), 0.4, 0.03) << "the selected edge takes the profile";
  EXPECT_NEAR(r->height({-0.97, 0}), 0.0, 0.03) << "the edge outside the selection keeps φ = 0";
  Node all = n;
  all.refine[0].select.clear();
  EXPECT_NEAR(ReliefSurface::of(all)->height({-0.97, 0}), 0.4, 0.03) << "without a selection the whole span is lifted";
}

TEST(Relief, AnAlignEntrySetsTheBoundaryHeightsAlongItsPolyline) {
  // Heights 0 to 0.6 along the right half of a unit disc's edge: the edge follows them and
  // the change spreads smoothly (harmonically) inside; a hard bump's own height is kept.
  Node n = reliefNode({circle({0, 0}, 1)}, 0.5);
  n.hard_bumps = {{circle({-0.2, 0}, 0.3), 3, 0.05, {1, 0}, {}, {}}};
  const auto before = ReliefSurface::of(n);
  blot::blobtree::ReliefFeature al;
  for (int i = 0; i <= 40; ++i) {
    const double a = -kPi / 2 + kPi * i / 40;
    al.points.push_back({std::cos(a), std::sin(a)});
    al.heights.push_back(0.3 + 0.3 * std::sin(a));
  }
  n.align = {al};
  validateNode(n);
  const auto after = ReliefSurface::of(n);
  for (double a : {-1.2, -0.6, 0.0, 0.6, 1.2})
    EXPECT_NEAR(after->height({0.97 * std::cos(a), 0.97 * std::sin(a)}), 0.3 + 0.3 * std::sin(a), 0.04) << "a = " << a;
  EXPECT_NEAR(after->height({-0.97, 0}), before->height({-0.97, 0}), 0.02) << "the left edge is not aligned";
  // The bump's rise over its rim: the same to 2 %.
  auto rise = [](const ReliefSurface& s) {
    double rim = 0;
    for (int i = 0; i < 32; ++i) rim += s.height({-0.2 + 0.4 * std::cos(i * kPi / 16), 0.4 * std::sin(i * kPi / 16)}) / 32;
    return s.height({-0.2, 0}) - rim;
  };
  EXPECT_NEAR(rise(*after), rise(*before), 0.02 * rise(*before));
}

TEST(ReliefDetail, ANewCurveOfAnotherSizeKeepsTheDetailsWorldShapes) {
  // The boundary grows from a unit disc (S = 1) to an ellipse 1.5 wide (S = 1.5): Laplacians
  // in units of S scale by 1.5, widths by 1 / 1.5, in one undo step; the hard bump's rise
  // (its shape in world units) stays within 5 %.
  Node n = reliefNode({circle({0, 0}, 1)}, 0.5);
  n.hard_bumps = {{circle({0, 0}, 0.3), 3, 0.06, {1, 0}, {}, {}}};
  n.feature_lines = {{{{-0.6, 0.6}, {0.6, 0.6}}, 0.5, 0.09, {1, 0}, {}, {}}};
  Tree t = single(n);
  EditHistory h(t);
  Contours wide{{}};
  for (const Vec2& p : circle({0, 0}, 1)) wide[0].push_back({1.5 * p.x, p.y});
  auto rise = [](const Node& m) {
    auto r = ReliefSurface::of(m);
    double rim = 0;
    for (int i = 0; i < 32; ++i) rim += r->height({0.42 * std::cos(i * kPi / 16), 0.42 * std::sin(i * kPi / 16)}) / 32;
    return r->height({0, 0}) - rim;
  };
  const double before = rise(t.node(t.root()));
  setReliefCurve(h, t.root(), wide);
  const Node& m = t.node(t.root());
  EXPECT_DOUBLE_EQ(reliefSize(m), 1.5);
  EXPECT_NEAR(m.laplacian, 0.75, 1e-12);
  EXPECT_NEAR(m.hard_bumps[0].value, 4.5, 1e-12);
  EXPECT_NEAR(m.hard_bumps[0].width, 0.04, 1e-12);
  EXPECT_NEAR(m.feature_lines[0].width, 0.06, 1e-12);
  EXPECT_EQ(m.feature_lines[0].value, 0.5) << "a crease's p is a slope change: it keeps";
  EXPECT_NEAR(m.thickness, 0.1, 1e-12);
  EXPECT_NEAR(rise(m), before, 0.05 * before);
  EXPECT_EQ(h.undoCount(), 1u);
  h.undo();
  EXPECT_TRUE(t.node(t.root()).hard_bumps == n.hard_bumps);
  EXPECT_EQ(t.node(t.root()).curve, n.curve);
}
