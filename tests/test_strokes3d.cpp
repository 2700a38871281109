// 3D strokes (sketch/strokes3d.h): the file format and its errors, tubes of the stroke's
// radius, association by voting (near strokes join a group, far ones start one, a stroke
// between two groups goes to the one it lies in most), and watertight meshes.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>

#include "blot/blobtree/eval_reference.h"
#include "blot/polygonize/mesher.h"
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
