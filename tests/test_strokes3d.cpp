// 3D strokes (sketch/strokes3d.h): the file format and its errors, tubes of the stroke's
// radius, association by voting (near strokes join a group, far ones start one, a stroke
// between two groups goes to the one it lies in most), and watertight meshes.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>

#include "blot/blobtree/eval_reference.h"
#include "blot/polygonize/mesher.h"
#include "blot/blobtree/patch.h"
#include "blot/sketch/strokes3d.h"
#include "error_helpers.h"

using namespace blot;
using namespace blot::sketch;
using blobtree::Vec3;

namespace {

Stroke3D line(Vec3 a, Vec3 b, int n = 20) {
  Stroke3D s;
  for (int i = 0; i <= n; ++i) s.points.push_back(a + (b - a) * (double(i) / n));
  return s;
}

Stroke3D circle(Vec3 c, double r, int n = 48) {
  Stroke3D s;
  for (int i = 0; i <= n; ++i) {
    const double t = 2 * std::numbers::pi * i / n;
    s.points.push_back(c + Vec3{r * std::cos(t), r * std::sin(t), 0});
  }
  return s;
}

// Each undirected edge used by exactly two triangles, and the Euler characteristic.
bool closedManifold(const polygonize::Mesh& m, long* euler = nullptr) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> edges;
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k) {
      std::uint32_t a = t[k], b = t[(k + 1) % 3];
      edges[{std::min(a, b), std::max(a, b)}]++;
    }
  for (const auto& [e, n] : edges)
    if (n != 2) return false;
  if (euler) *euler = long(m.vertexCount()) - long(edges.size()) + long(m.triangleCount());
  return true;
}

}  // namespace

TEST(Strokes3D, NearStrokesJoinAGroupFarOnesStartOne) {
  StrokeGrouper g;
  const double r = 0.1;
  EXPECT_EQ(g.add(line({0, 0, 0}, {2, 0, 0}), r, 0), 0u);
  EXPECT_EQ(g.add(line({1, -1, 0}, {1, 1, 0}), r, 0), 0u) << "crosses the first";
  EXPECT_EQ(g.add(line({2.25, 0, 0}, {3, 0.5, 0}), r, 0), 0u) << "starts in the buffer zone at the end of the first";
  EXPECT_EQ(g.add(line({0, 0, 5}, {2, 0, 5}), r, 0), 1u) << "far above: a new group";
  EXPECT_EQ(g.add(circle({1, 0, 5.1}, 0.5), r, 0), 1u) << "a loop around the second group's middle";
  EXPECT_EQ(g.groupCount(), 2u);
  const blobtree::Tree& t = g.tree();
  t.checkInvariants();
  const blobtree::Node& root = t.node(t.root());
  EXPECT_EQ(root.type, blobtree::NodeType::Union);
  ASSERT_EQ(root.children.size(), 2u);
  EXPECT_EQ(t.node(root.children[0]).type, blobtree::NodeType::Blend);
  EXPECT_EQ(t.node(root.children[0]).children.size(), 3u);
  EXPECT_EQ(t.node(root.children[1]).children.size(), 2u);
}

TEST(Strokes3D, AStrokeBetweenGroupsGoesWhereMostOfItLies) {
  StrokeGrouper g;
  g.add(line({0, 0, 0}, {2, 0, 0}), 0.1, 0);
  g.add(line({0, 3, 0}, {2, 3, 0}), 0.1, 0);
  ASSERT_EQ(g.groupCount(), 2u);
  // From near the upper group, mostly along it, then down towards the lower one.
  Stroke3D s;
  for (int i = 0; i <= 30; ++i) s.points.push_back({2.0 * i / 30, 3.15, 0});
  for (int i = 1; i <= 5; ++i) s.points.push_back({2.0, 3.15 - 0.5 * i, 0});
  EXPECT_EQ(g.add(s, 0.1, 0), 1u);
  // With a demanding vote threshold a stroke barely touching a group starts its own.
  StrokeGrouper strict(blobtree::Tree{}, GroupingOptions{0.9});
  strict.add(line({0, 0, 0}, {2, 0, 0}), 0.1, 0);
  EXPECT_EQ(strict.add(line({1.9, 0, 0}, {1.9, 3, 0}), 0.1, 0), 1u);
}

TEST(Strokes3D, TubesHaveTheStrokesRadiusAndMeshWatertight) {
  StrokeGrouper g;
  const double r = 0.15;
  g.add(line({-1, 0, 0}, {1, 0, 0}), r, 0);
  g.add(line({0, -1, 0}, {0, 1, 0}), r, 0);   // a cross: one group, blended at the middle
  g.add(circle({0, 0, 3}, 0.6), r, 0);        // a ring: its own group, genus 1
  const blobtree::Tree& t = g.tree();
  blobtree::ReferenceEvaluator ref(t);
  // Halfway along an arm, away from the blend, the surface is at distance r from the line.
  EXPECT_NEAR(ref.value({0.7, r, 0}), 0.5, 0.01);
  EXPECT_NEAR(ref.value({0.7, 0, -r}), 0.5, 0.01);
  polygonize::MeshOptions mo;
  mo.resolution = 128;
  polygonize::Mesh m = polygonize::polygonize(t, mo);
  long euler = 0;
  ASSERT_TRUE(closedManifold(m, &euler));
  EXPECT_EQ(euler, 2 + 0) << "a sphere-like cross (2) and a torus (0)";
}

TEST(Strokes3D, BaseScenesGroupsAreReused) {
  // A base whose root is a single primitive: it becomes group 0, and a stroke through it joins.
  blobtree::Tree base;
  blobtree::Node p = blobtree::makeNode(blobtree::NodeType::Point);
  p.id = 7, p.radius = 2;
  base.put(p);
  base.setRoot(7);
  base.relink();
  StrokeGrouper g(base);
  EXPECT_EQ(g.groupCount(), 1u);
  EXPECT_EQ(g.add(line({0, 0, 0}, {1.5, 0, 0}), 0.1, 0), 0u);
  EXPECT_EQ(g.add(line({10, 0, 0}, {12, 0, 0}), 0.1, 0), 1u);
  g.tree().checkInvariants();
  EXPECT_TRUE(g.tree().contains(7));
}

TEST(Strokes3D, DegenerateStrokesChangeNothing) {
  StrokeGrouper g;
  g.add(line({0, 0, 0}, {1, 0, 0}), 0.1, 0);
  const blobtree::Tree before = g.tree();
  Stroke3D dot;
  dot.points = {{0, 0, 0}, {0, 0, 0}};
  EXPECT_THROW(g.add(dot, 0.1, 0), Error);
  EXPECT_THROW(g.add(line({0, 0, 0}, {1, 0, 0}), 0, 0), Error);
  EXPECT_TRUE(g.tree() == before);
}

TEST(Strokes3D, FileRoundTripAndErrors) {
  Strokes3DFile f;
  f.radius = 0.07;
  f.buffer = 0.2;
  f.strokes.push_back(line({0, 0, 0}, {1, 2, 3}, 3));
  f.strokes.back().color = Vec3{1, 0.5, 0};
  f.strokes.back().name = "first";
  const Strokes3DFile g = parseStrokes3D(writeStrokes3D(f), "a.json");
  EXPECT_EQ(g.radius, 0.07);
  EXPECT_EQ(g.buffer, 0.2);
  ASSERT_EQ(g.strokes.size(), 1u);
  EXPECT_EQ(g.strokes[0].points, f.strokes[0].points);
  EXPECT_EQ(g.strokes[0].color, f.strokes[0].color);
  EXPECT_EQ(g.strokes[0].name, "first");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {R"({"format": @"blot-strokes", "version": 1, "strokes": []})", "format must be \"blot-strokes3d\""},
      {R"({"format": "blot-strokes3d", "version": @2, "strokes": []})", "version must be 1"},
      {R"({"format": "blot-strokes3d", "version": 1, "radius": @-1, "strokes": []})", "radius must be in (0, 1e+06]"},
      {R"({"format": "blot-strokes3d", "version": 1, "strokes": [{"points": @[[0, 0, 0]]}]})", "needs at least 2 points"},
      {R"({"format": "blot-strokes3d", "version": 1, "strokes": [{"points": [[0, 0, 0], @[1, 2]]}]})", "must be an array of 3 numbers"},
      {R"({"format": "blot-strokes3d", "version": 1, "strokes": [{"points": [[0, 0, 0], [1, 0, 0]], "color": @[2, 0, 0]}]})", "color components must be in [0, 1]"},
      {R"({"format": "blot-strokes3d", "version": 1, "strokes": [{"points": [[0, 0, 0], [1, 0, 0]], "width": @1}]})", "unknown key \"width\""},
      {R"({"format": "blot-strokes3d", "version": 1, "strokes": @{}})", "strokes must be an array"},
  };
  for (const auto& [text, want] : cases) {
    SCOPED_TRACE(text);
    const test::Marked m = test::mark(text);
    std::optional<Error> e = test::errorOf([&] { parseStrokes3D(m.text, "s.json"); });
    ASSERT_TRUE(e);
    const std::string where = "s.json:" + std::to_string(m.line) + ":" + std::to_string(m.column) + ": ";
    EXPECT_EQ(std::string(e->what()).rfind(where, 0), 0u) << e->what();
    EXPECT_NE(std::string(e->what()).find(want), std::string::npos) << e->what();
  }
}

TEST(Strokes3D, ResamplingIsEvenAndKeepsTheEnds) {
  const std::vector<Vec3> p = resample3D({{0, 0, 0}, {1, 0, 0}, {1, 0, 0}, {1, 3, 0}}, 0.5);
  ASSERT_EQ(p.size(), 9u);  // length 4 in 8 steps of 0.5
  EXPECT_EQ(p.front(), (Vec3{0, 0, 0}));
  EXPECT_EQ(p.back(), (Vec3{1, 3, 0}));
  for (std::size_t i = 1; i < p.size(); ++i) {
    const double d = blobtree::length(p[i] - p[i - 1]);
    EXPECT_LE(d, 0.5 + 1e-12);
    EXPECT_GT(d, 0.35) << "chords across the corner are a little shorter";
  }
}

// ---- patches ---------------------------------------------------------------------------------

namespace {

// A straight stroke in (x, y) from (x0, y0) to (x1, y1) on the surface z = 0.1 sin(x) + c,
// and the ones along x (at y0) and along y (at x0).
Stroke3D onWave(double x0, double y0, double x1, double y1, double c) {
  Stroke3D s;
  for (int i = 0; i <= 40; ++i) {
    const double x = x0 + (x1 - x0) * i / 40, y = y0 + (y1 - y0) * i / 40;
    s.points.push_back({x, y, 0.1 * std::sin(x) + c});
  }
  return s;
}
Stroke3D alongX(double y0, double x0, double x1, double c = 0) { return onWave(x0, y0, x1, y0, c); }
Stroke3D alongY(double x0, double y0, double y1, double c = 0) { return onWave(x0, y0, x0, y1, c); }

GroupingOptions patches() {
  GroupingOptions o;
  o.fit = StrokeFit::Patches;
  return o;
}

}  // namespace

TEST(Strokes3DPatches, StrokesOnAPatchJoinAndRefitItFarOnesStartAGroup) {
  StrokeGrouper g(blobtree::Tree{}, patches());
  const double r = 0.03, buffer = 0.1;
  EXPECT_EQ(g.add(alongX(0, -1, 1), r, buffer), 0u);
  EXPECT_EQ(g.group(0).patch, blobtree::kNoNode) << "one stroke stays a tube";
  EXPECT_EQ(g.add(alongY(0, -0.8, 0.8), r, buffer), 0u) << "crosses the first";
  ASSERT_NE(g.group(0).patch, blobtree::kNoNode) << "two crossing strokes make a patch";
  const blobtree::Node first = g.tree().node(g.group(0).patch);
  // A stroke on the surface, inside the patch's buffer zone but away from both strokes.
  EXPECT_EQ(g.add(alongX(0.5, -0.9, 0.9), r, buffer), 0u) << "lies on the patch";
  EXPECT_NE(g.tree().node(g.group(0).patch).points, first.points) << "refitted";
  EXPECT_EQ(g.group(0).strokes.size(), 3u);
  EXPECT_TRUE(g.group(0).tubes.empty());
  // Far above the patch: a new group.
  EXPECT_EQ(g.add(alongX(0, -1, 1, 2.0), r, buffer), 1u);
  EXPECT_EQ(g.groupCount(), 2u);
  const blobtree::Tree& t = g.tree();
  t.checkInvariants();
  // The first group's blend holds only the patch; its tubes are gone from the tree.
  const blobtree::Node& blend = t.node(g.group(0).blend);
  ASSERT_EQ(blend.children.size(), 1u);
  EXPECT_EQ(t.node(blend.children[0]).type, blobtree::NodeType::Patch);
  for (blobtree::NodeId id : t.subtree(g.group(0).blend)) EXPECT_NE(t.node(id).type, blobtree::NodeType::Polyline);
}

TEST(Strokes3DPatches, AStrokeOnTheZoneOfTwoPatchesGoesToTheOneWithMostVotes) {
  StrokeGrouper g(blobtree::Tree{}, patches());
  const double r = 0.03, buffer = 0.1;
  // Two patches side by side, 0.5 apart along x.
  g.add(alongX(0, -1.5, -0.25), r, buffer);
  g.add(alongY(-0.9, -0.6, 0.6), r, buffer);
  g.add(alongX(0, 0.25, 1.5), r, buffer);
  g.add(alongY(0.9, -0.6, 0.6), r, buffer);
  ASSERT_EQ(g.groupCount(), 2u);
  ASSERT_NE(g.group(0).patch, blobtree::kNoNode);
  ASSERT_NE(g.group(1).patch, blobtree::kNoNode);
  // From deep in the right patch across the gap to just inside the left one: most of it
  // lies on the right.
  EXPECT_EQ(g.add(alongX(0.3, -0.5, 1.2), r, buffer), 1u);
  EXPECT_EQ(g.add(alongX(-0.3, -1.2, 0.5), r, buffer), 0u);
}

TEST(Strokes3DPatches, ThePatchPassesThroughItsStrokesAndMeshesWatertight) {
  StrokeGrouper g(blobtree::Tree{}, patches());
  const double r = 0.04, buffer = 0.12;
  std::vector<Stroke3D> drawn = {alongX(0, -1, 1), alongY(0, -0.8, 0.8), alongX(0.5, -0.9, 0.9), alongX(-0.5, -0.9, 0.9),
                                 alongY(0.6, -0.7, 0.7)};
  for (const Stroke3D& s : drawn) EXPECT_EQ(g.add(s, r, buffer), 0u);
  const StrokeGroup& grp = g.group(0);
  ASSERT_NE(grp.patch, blobtree::kNoNode);
  const blobtree::Tree& t = g.tree();
  blobtree::ReferenceEvaluator ref(t);
  const blobtree::BSplineSurface surf = blobtree::BSplineSurface::of(t.node(grp.patch));
  for (const Stroke3D& s : drawn)
    for (const Vec3& p : s.points) {
      EXPECT_GT(ref.value(p), 0.5) << "the stroke lies inside the shell";
      // Its distance to the surface is within the fit's error.
      double best = 1e300;
      blobtree::Vec2 start;
      const blobtree::Box2 D = surf.domain();
      for (double u = D.lo.x; u <= D.hi.x; u += 0.05)
        for (double v = D.lo.y; v <= D.hi.y; v += 0.05) {
          const double d = blobtree::length(surf.point({u, v}) - p);
          if (d < best) best = d, start = {u, v};
        }
      EXPECT_LE(std::sqrt(surf.closest(p, start).dist2), grp.fitError + 1e-9);
    }
  polygonize::MeshOptions mo;
  mo.resolution = 128;
  long euler = 0;
  ASSERT_TRUE(closedManifold(polygonize::polygonize(t, mo), &euler));
  EXPECT_EQ(euler, 2) << "one closed disc-like shell";
}

TEST(Strokes3DPatches, OverlappingPatchesOfTwoGroupsAreBlended) {
  StrokeGrouper g(blobtree::Tree{}, patches());
  const double r = 0.03, buffer = 0.1;
  g.add(alongX(0, -1.5, -0.2), r, buffer);
  g.add(alongY(-0.9, -0.6, 0.6), r, buffer);
  // A second group beside the first, its first samples just inside the first one's zone.
  EXPECT_EQ(g.add(alongX(0, 0.0, 1.5), r, buffer), 1u);
  EXPECT_EQ(g.add(alongY(0.9, -0.3, 0.9), r, buffer), 1u);
  ASSERT_NE(g.group(0).patch, blobtree::kNoNode);
  ASSERT_NE(g.group(1).patch, blobtree::kNoNode);
  const blobtree::Tree& t = g.tree();
  t.checkInvariants();
  // Both group blends under one blend of the root union.
  const blobtree::NodeId joint = t.parentOf(g.group(0).blend);
  EXPECT_EQ(joint, t.parentOf(g.group(1).blend));
  EXPECT_EQ(t.node(joint).type, blobtree::NodeType::Blend);
  EXPECT_EQ(t.parentOf(joint), t.root());
  // One closed shell.
  polygonize::MeshOptions mo;
  mo.resolution = 128;
  long euler = 0;
  ASSERT_TRUE(closedManifold(polygonize::polygonize(t, mo), &euler));
  EXPECT_EQ(euler, 2);
  // A group far away stays apart, under the union.
  EXPECT_EQ(g.add(alongX(0, -1, 1, 3.0), r, buffer), 2u);
  EXPECT_EQ(g.add(alongY(0, -0.6, 0.6, 3.0), r, buffer), 2u);
  EXPECT_EQ(g.tree().parentOf(g.group(2).blend), g.tree().root());
}
