// The patch primitive: a trimmed bicubic B-spline surface (seed 001) as a thin shell. Its
// Bézier form and continuity, the closest-point search, the shell's field against its
// definition, its bounds, Lipschitz and interval bounds, the compiled program, meshing, and
// the scene file's errors.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "blot/blobtree/eval_reference.h"
#include "blot/blobtree/patch.h"
#include "blot/blobtree/program.h"
#include "blot/blobtree/scene.h"
#include "blot/polygonize/mesh_checks.h"
#include "blot/polygonize/mesher.h"
#include "error_helpers.h"
#include "patch_primitive.h"
#include "tree_helpers.h"

using namespace blot::blobtree;
using namespace blot::polygonize;
using blot::test::single;

namespace {

// A wavy 7 x 6 net over [0, 2] x [0, 1.5] (spans 0.5), trimmed to an ellipse inside it.
Node wavyPatch(double thickness = 0.06, double radius = 0.25) {
  Node n = makeNode(NodeType::Patch);
  n.id = 1;
  n.patch_rows = 6, n.patch_cols = 7, n.span_u = 0.5, n.span_v = 0.5;
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 7; ++c)
      n.points.push_back({0.5 * (c - 1), 0.5 * (r - 1), 0.25 * std::sin(1.3 * c) * std::cos(0.9 * r)});
  std::vector<Vec2> ellipse;
  for (int k = 0; k < 48; ++k) {
    const double a = 2 * std::numbers::pi * k / 48;
    ellipse.push_back({1.0 + 0.7 * std::cos(a), 0.75 + 0.5 * std::sin(a)});
  }
  n.curve = {ellipse};
  n.thickness = thickness;
  n.radius = radius;
  validateNode(n);
  return n;
}

Vec3 unitNormal(const SurfaceJet& j) { return normalize(cross(j.du, j.dv)); }

}  // namespace

TEST(Patch, BezierPatchesReproduceTheSurfaceAndJoinC1) {
  const BSplineSurface s = BSplineSurface::of(wavyPatch());
  const auto nets = s.bezierPatches();
  ASSERT_EQ(nets.size(), 4u * 3u);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u01(0, 1);
  for (int k = 0; k < 200; ++k) {
    const int i = int(rng() % 4), j = int(rng() % 3);
    const double a = u01(rng), b = u01(rng);
    const SurfaceJet e = s.jet({(i + a) * s.spanU(), (j + b) * s.spanV()});
    Vec3 ds, dt;
    const Vec3 p = bezierPatchPoint(nets[j * 4 + i], a, b, &ds, &dt);
    ASSERT_LT(length(p - e.p), 1e-12);
    ASSERT_LT(length(ds / s.spanU() - e.du), 1e-11);
    ASSERT_LT(length(dt / s.spanV() - e.dv), 1e-11);
  }
  // Across every interior boundary the two patches' points and cross-boundary tangents agree.
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 4; ++i)
      for (double t : {0.0, 0.3, 0.71, 1.0}) {
        Vec3 dl, dr, x;
        if (i + 1 < 4) {
          const Vec3 pl = bezierPatchPoint(nets[j * 4 + i], 1, t, &dl, &x);
          const Vec3 pr = bezierPatchPoint(nets[j * 4 + i + 1], 0, t, &dr, &x);
          EXPECT_LT(length(pl - pr), 1e-12);
          EXPECT_LT(length(dl - dr), 1e-9) << "C1 along u at patch " << i << "," << j;
        }
        if (j + 1 < 3) {
          const Vec3 pb = bezierPatchPoint(nets[j * 4 + i], t, 1, &x, &dl);
          const Vec3 pt = bezierPatchPoint(nets[(j + 1) * 4 + i], t, 0, &x, &dr);
          EXPECT_LT(length(pb - pt), 1e-12);
          EXPECT_LT(length(dl - dr), 1e-9) << "C1 along v at patch " << i << "," << j;
        }
      }
}

TEST(Patch, ClosestPointFindsTheFootAlongTheNormal) {
  const BSplineSurface s = BSplineSurface::of(wavyPatch());
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> uu(0.2, 1.8), uv(0.2, 1.3), ue(-0.15, 0.15), du(-0.1, 0.1);
  for (int k = 0; k < 300; ++k) {
    const Vec2 uv0{uu(rng), uv(rng)};
    const SurfaceJet j = s.jet(uv0);
    const double e = ue(rng);
    const Vec3 p = j.p + unitNormal(j) * e;
    const SurfaceClosest c = s.closest(p, uv0 + Vec2{du(rng), du(rng)});
    ASSERT_TRUE(c.interior);
    EXPECT_LT(length(c.uv - uv0), 1e-8) << k;
    EXPECT_NEAR(std::sqrt(c.dist2), std::abs(e), 1e-9);
  }
}

TEST(Patch, ShellFieldIsHalfOnItsSurfacesAndZeroBeyondTheTrim) {
  const Node n = wavyPatch();
  const Tree t = single(n);
  ReferenceEvaluator ev(t);
  const BSplineSurface s = BSplineSurface::of(n);
  for (Vec2 uv : {Vec2{1.0, 0.75}, Vec2{0.6, 0.6}, Vec2{1.4, 0.95}}) {
    const SurfaceJet j = s.jet(uv);
    const Vec3 nn = unitNormal(j);
    EXPECT_GT(ev.value(j.p), 0.5);
    EXPECT_NEAR(ev.value(j.p + nn * (0.5 * n.thickness)), 0.5, 1e-9);
    EXPECT_NEAR(ev.value(j.p - nn * (0.5 * n.thickness)), 0.5, 1e-9);
    EXPECT_LT(ev.value(j.p + nn * n.thickness), 0.5);
  }
  // Outside the trim ellipse (inside the domain) the shell has ended.
  for (Vec2 uv : {Vec2{0.1, 0.1}, Vec2{1.95, 1.4}, Vec2{1.0, 0.1}}) EXPECT_EQ(ev.value(s.point(uv)), 0.0);
}

TEST(Patch, GradientLipschitzRangeAndCompiledProgramAgree) {
  Node n = wavyPatch();
  n.transform = Transform{{0.3, -0.2, 0.5}, normalize(Vec3{1, 1, 0}), 35, {1, 1, 1}};
  const Tree t = single(n);
  ReferenceEvaluator ev(t);
  const Program prog = Program::compile(t);
  const Box3 b = t.worldBounds();
  const double L = t.lipschitz(t.root());
  const Box3 wide = b.grown(0.2 * length(b.hi - b.lo));
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> ux(wide.lo.x, wide.hi.x), uy(wide.lo.y, wide.hi.y), uz(wide.lo.z, wide.hi.z);
  int inside = 0, checked = 0;
  double worst = 0;
  // Half the points anywhere around the bounds, half near the shell.
  const BSplineSurface surf = BSplineSurface::of(n);
  std::uniform_real_distribution<double> pu(0, 2), pv(0, 1.5), pe(-0.2, 0.2);
  for (int i = 0; i < 30000; ++i) {
    Vec3 p{ux(rng), uy(rng), uz(rng)};
    if (i % 2) {
      const SurfaceJet j = surf.jet({pu(rng), pv(rng)});
      p = n.transform->matrix().apply(j.p + unitNormal(j) * pe(rng));
    }
    const FieldSample f = ev.sample(p);
    if (!b.contains(p)) {
      ASSERT_EQ(f.value, 0.0) << "field outside its bounds";
    }
    ASSERT_NEAR(prog.value(p), f.value, 2e-5);
    inside += f.value > 0.5;
    worst = std::max(worst, length(f.gradient) / L);
    if (f.value < 0.02 || f.value > 0.98 || checked >= 300) continue;
    const Vec3 fd = blot::test::centralGradient([&](const Vec3& q) { return ev.value(q); }, p, 1e-6);
    if (length(fd - f.gradient) < 2e-3 * std::max(1.0, length(fd))) ++checked;
  }
  EXPECT_GT(inside, 20);
  EXPECT_GE(checked, 250) << "the gradient matches finite differences away from the rim's crease";
  EXPECT_LE(worst, 1.0) << "|grad f| above the Lipschitz bound";
  // Pairs of nearby points: |f(p) - f(q)| <= L |p - q|.
  for (int i = 0; i < 20000; ++i) {
    const Vec3 p{ux(rng), uy(rng), uz(rng)};
    const Vec3 q = p + Vec3{ux(rng) - p.x, uy(rng) - p.y, uz(rng) - p.z} * 0.02;
    ASSERT_LE(std::abs(ev.value(p) - ev.value(q)), L * length(p - q) * (1 + 1e-9) + 1e-12);
  }
  // Interval bounds hold at sampled points of random boxes, and a box they call empty is.
  const auto field = blot::blobtree::detail::planarField(n);
  const Affine inv = n.transform->matrix().inverse();
  double A[9], off[3];
  for (int k = 0; k < 9; ++k) A[k] = inv.linear.m[k];
  for (int k = 0; k < 3; ++k) off[k] = inv.offset[k];
  int empty = 0;
  for (int r = 0; r < 400; ++r) {
    const Vec3 c{ux(rng), uy(rng), uz(rng)};
    const double h = std::uniform_real_distribution<double>(0.01, 0.3)(rng);
    const Box3 box{c - Vec3{h, h, h}, c + Vec3{h, h, h}};
    double lo, hi;
    field->range(A, off, box, lo, hi);
    empty += hi == 0;
    for (int i = 0; i < 60; ++i) {
      const Vec3 p{std::uniform_real_distribution<double>(box.lo.x, box.hi.x)(rng),
                   std::uniform_real_distribution<double>(box.lo.y, box.hi.y)(rng),
                   std::uniform_real_distribution<double>(box.lo.z, box.hi.z)(rng)};
      const double v = ev.value(p);
      ASSERT_GE(v, lo);
      ASSERT_LE(v, hi);
    }
  }
  EXPECT_GT(empty, 40) << "boxes away from the shell are called empty";
}

TEST(Patch, ShellMeshesWatertightAroundTheSurface) {
  const Node n = wavyPatch(0.08, 0.2);
  const Tree t = single(n);
  MeshOptions o;
  o.resolution = 96;
  const Mesh m = polygonize(t, o);
  const TopologyReport tr = analyzeTopology(m);
  EXPECT_TRUE(tr.watertight());
  EXPECT_EQ(tr.components, 1u);
  EXPECT_EQ(tr.genus(), 0) << "a trimmed shell is a closed disc-like solid";
  // Every vertex lies about half a thickness from the surface (the shell's sides) or on the
  // rim, never far from the trimmed surface.
  const BSplineSurface s = BSplineSurface::of(n);
  const auto field = blot::blobtree::detail::planarField(n);
  for (std::size_t i = 0; i < m.positions.size(); i += 7) {
    const Vec3 p = m.origin + Vec3{m.positions[i].x, m.positions[i].y, m.positions[i].z};
    double best = 1e9;
    Vec2 g;
    for (double u = 0; u <= 2; u += 0.1)
      for (double v = 0; v <= 1.5; v += 0.1) {
        const double d = length(s.point({u, v}) - p);
        if (d < best) best = d, g = {u, v};
      }
    const SurfaceClosest c = s.closest(p, g);
    EXPECT_LT(std::sqrt(c.dist2), 0.5 * n.thickness + 0.02) << i;
  }
}

TEST(Patch, SceneFileRoundTripAndErrors) {
  const std::string net = "[[0,0,0],[1,0,0],[2,0,0],[3,0,0],[0,1,0],[1,1,0.3],[2,1,0.3],[3,1,0],"
                          "[0,2,0],[1,2,0.3],[2,2,0.3],[3,2,0],[0,3,0],[1,3,0],[2,3,0],[3,3,0]]";
  const std::string head = R"({"format": "blot-scene", "version": 1, "root": {"type": "patch", "control": )" + net +
                           R"(, "rows": 4, "cols": 4, "radius": 0.2, )";
  const Scene s = parseScene(head + R"("trim": [[[0.2,0.2],[0.8,0.2],[0.5,0.8]]]}})", "patch.json");
  const Node& n = s.tree.node(s.tree.root());
  EXPECT_EQ(n.points.size(), 16u);
  const Scene back = parseScene(writeScene(s), "again.json");
  EXPECT_TRUE(back.tree.node(back.tree.root()) == n);
  EXPECT_GT(ReferenceEvaluator(s.tree).value(BSplineSurface::of(n).point({0.5, 0.4})), 0.5);
  struct Bad {
    std::string json, message;
  };
  const std::string tri = R"("trim": [[[0.2,0.2],[0.8,0.2],[0.5,0.8]]])";
  const Bad bad[] = {
      {head + R"("trim": [[[0.2,0.2],[0.8,0.2]]]}})", "trim contour 0 has 2 points"},
      {head + R"("trim": [[[5,5],[6,5],[5.5,6]]]}})", "trim region lies outside its surface's domain"},
      {head + R"("trim": [[[0.1,0.1],[0.9,0.9],[0.9,0.1],[0.1,0.9]]]}})", "crosses itself"},
      {head + R"("thickness": 0, )" + tri + "}}", "thickness = 0"},
      {R"({"format": "blot-scene", "version": 1, "root": {"type": "patch", "control": )" + net +
           R"(, "rows": 4, "cols": 5, )" + tri + "}}",
       "control has 16 points; rows x cols = 20"},
      {R"({"format": "blot-scene", "version": 1, "root": {"type": "patch", "control": )" + net +
           R"(, "rows": 4.5, "cols": 4, )" + tri + "}}",
       "rows = 4.5 must be a whole number"},
      {R"({"format": "blot-scene", "version": 1, "root": {"type": "patch", "control": )" + net + R"(, "rows": 4, )" +
           tri + "}}",
       "cols"},
  };
  for (const Bad& b : bad) {
    SCOPED_TRACE(b.json);
    blot::test::expectErrorWith([&] { parseScene(b.json, "bad.json"); }, b.message, "bad.json:");
  }
}
