// Silhouettes and the first pen-and-ink pipeline (npr/silhouette.h, npr/ink.h, npr/strokes.h):
// the traced outline of an orthographic sphere against the exact circle, hidden-line removal
// by ray casting, plotting order, SVG and PNG output, determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "blot/blobtree/node.h"
#include "blot/blobtree/scene.h"
#include "blot/npr/hatching.h"
#include "blot/npr/ink.h"
#include "blot/npr/silhouette.h"
#include "blot/npr/strokes.h"
#include "ink_scenes.h"

using namespace blot;
using namespace blot::npr;
using blobtree::Kernel;
using blobtree::Node;
using blobtree::NodeType;
using namespace blot::npr::inktest;

namespace {

constexpr double kPi = std::numbers::pi;

}  // namespace

TEST(Silhouette, OrthographicSphereOutlineIsTheExactCircle) {
  // A point primitive of radius 2 at the origin: a sphere of radius 0.9084, seen from +z.
  const double r = blobtree::kernelIsoRadius(Kernel::Wyvill) * 2;
  blobtree::Scene s = spheres({{{0, 0, 0}, 2.0}});
  InkDrawing d = drawInk(s, options());
  ASSERT_EQ(d.strokes.size(), 1u) << "one closed outline";
  EXPECT_TRUE(d.strokes[0].closed);
  const Vec2 c{400, 400};
  const double rpx = r * 200;
  std::vector<int> bins(360, 0);
  double worst = 0;
  const auto& pts = d.strokes[0].points;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Vec2 q = pts[i] - c;
    worst = std::max(worst, std::abs(blobtree::length(q) - rpx));
    double a = std::atan2(q.y, q.x);
    bins[std::size_t(int(std::floor((a + kPi) / (2 * kPi) * 360)) % 360)]++;
    // No gaps: consecutive points (and the closing segment) are close.
    const Vec2 next = pts[(i + 1) % pts.size()];
    ASSERT_LT(blobtree::length(next - pts[i]), 3.0) << "gap after point " << i;
  }
  EXPECT_LT(worst, 0.5) << "pixels off the analytic circle";
  for (int b = 0; b < 360; ++b) EXPECT_GT(bins[std::size_t(b)], 0) << "degree " << b << " not covered";
}

TEST(Silhouette, PerspectiveSphereOutlineIsTheTangentCone) {
  // In perspective the outline is where rays from the eye graze the sphere: angular radius
  // asin(r / d) about the view axis.
  const double r = blobtree::kernelIsoRadius(Kernel::Wyvill) * 2;
  blobtree::Scene s = spheres({{{0, 0, 0}, 2.0}}, false);
  InkDrawing d = drawInk(s, options());
  ASSERT_FALSE(d.strokes.empty());
  view::View v;
  v.width = v.height = 800;
  v.camera = s.camera;
  view::ViewRays rays(v);
  const double theta = std::asin(r / 6);
  for (const Stroke& st : d.strokes)
    for (const Vec2& p : st.points) {
      view::Ray ray = rays.ray(p.x, p.y);
      double ang = std::acos(std::clamp(blobtree::dot(ray.dir, rays.forward()), -1.0, 1.0));
      ASSERT_NEAR(ang, theta, 0.6 * rays.pixelSize({0, 0, 0}) / 6) << p.x << "," << p.y;
    }
}

TEST(Silhouette, HiddenPartsAreRemovedByRayCasting) {
  // A small sphere in front of a big one: the big sphere's outline is whole (it is wider),
  // the small one's outline is whole (it is in front); the big sphere's far-side curves are
  // hidden. Then the small sphere behind: its outline, inside the big disc, is hidden.
  const double rb = blobtree::kernelIsoRadius(Kernel::Wyvill) * 2, rs = blobtree::kernelIsoRadius(Kernel::Wyvill) * 0.6;
  InkDrawing front = drawInk(spheres({{{0, 0, 0}, 2.0}, {{0.2, 0.1, 1.6}, 0.6}}), options());
  InkDrawing behind = drawInk(spheres({{{0, 0, 0}, 2.0}, {{0.2, 0.1, -1.6}, 0.6}}), options());
  auto countNear = [](const InkDrawing& d, Vec2 c, double rpx) {
    int n = 0;
    for (const Stroke& s : d.strokes)
      for (const Vec2& p : s.points) n += std::abs(blobtree::length(p - c) - rpx) < 1.5;
    return n;
  };
  const Vec2 small{400 + 0.2 * 200, 400 - 0.1 * 200};
  EXPECT_GT(countNear(front, small, rs * 200), 100) << "the small sphere in front is drawn";
  EXPECT_EQ(countNear(behind, small, rs * 200), 0) << "the small sphere behind is hidden";
  EXPECT_GT(countNear(behind, {400, 400}, rb * 200), 500) << "the big outline is drawn";
  // A small sphere behind the big one's edge: the part of its outline inside the big disc
  // is traced (it is seeded from the part outside) and removed.
  InkDrawing edge = drawInk(spheres({{{0, 0, 0}, 2.0}, {{0.95, 0, -1.2}, 0.6}}), options());
  EXPECT_GT(edge.stats.hiddenPoints, 20u);
  const Vec2 ec{400 + 0.95 * 200, 400};
  int drawn = 0;
  for (const Stroke& st : edge.strokes)
    for (const Vec2& p : st.points)
      if (std::abs(blobtree::length(p - ec) - rs * 200) < 1.5) {
        ++drawn;
        EXPECT_GT(blobtree::length(p - Vec2{400, 400}), rb * 200 - 2) << "a hidden point was drawn";
      }
  EXPECT_GT(drawn, 30);
}

TEST(Silhouette, DrawingsAreDeterministicAndPlotterOrdered) {
  blobtree::Scene s = blobtree::loadScene(std::string(BLOT_SOURCE_DIR) + "/scenes/union.json");
  InkOptions o = options();
  o.width = 400, o.height = 300;
  InkDrawing a = drawInk(s, o), b = drawInk(s, o);
  EXPECT_EQ(toSvg(a.strokes, a.width, a.height), toSvg(b.strokes, b.width, b.height));
  ASSERT_GT(a.strokes.size(), 0u);
  // Greedy ordering never travels further than the original order.
  std::vector<Stroke> shuffled = a.strokes;
  std::reverse(shuffled.begin(), shuffled.end());
  const double before = penUpTravel(shuffled);
  orderForPlotting(shuffled);
  EXPECT_LE(penUpTravel(shuffled), before + 1e-9);
}

TEST(Silhouette, ParticlesNearTheContourSeedTraces) {
  // With particles and without, the sphere's outline is the same single closed stroke; with
  // them, some particles are edge-on and are offered as seeds.
  blobtree::Scene s = spheres({{{0, 0, 0}, 2.0}});
  InkOptions with = options(), without = options();
  without.particles = 0;
  InkDrawing a = drawInk(s, with), b = drawInk(s, without);
  EXPECT_GT(a.stats.particleCount, 1500u);
  EXPECT_GT(a.stats.particleSeeds, 20u);
  EXPECT_EQ(b.stats.particleSeeds, 0u);
  ASSERT_EQ(a.strokes.size(), 1u);
  ASSERT_EQ(b.strokes.size(), 1u);
  EXPECT_TRUE(a.strokes[0].closed && b.strokes[0].closed);
}

namespace {

// Two equal point primitives at (+-a, 0, 0) under `op`, seen orthographically from +z.
blobtree::Scene pair(NodeType op, double a, double R) {
  blobtree::Scene s = spheres({{{-a, 0, 0}, R}, {{a, 0, 0}, R}});
  s.tree.mutableNode(100).type = op;
  s.tree.checkInvariants();
  return s;
}

}  // namespace

TEST(Creases, UnionOfTwoSpheresHasACreaseAlongTheJunctionCircle) {
  // Spheres of radius r = 0.4542 R about (+-0.4, 0, 0) meet in the circle x = 0 of radius
  // sqrt(r^2 - 0.16); seen from +z its visible front half is the segment x = 400 px,
  // |y - 400| <= 200 rho.
  const double R = 2, r = blobtree::kernelIsoRadius(Kernel::Wyvill) * R, rho = std::sqrt(r * r - 0.16);
  InkDrawing d = drawInk(pair(NodeType::Union, 0.4, R), options());
  std::vector<Vec2> crease = pointsOfKind(d, "crease");
  ASSERT_GT(crease.size(), 20u);
  double lo = 1e9, hi = -1e9;
  for (const Vec2& p : crease) {
    EXPECT_NEAR(p.x, 400, 1.0);
    lo = std::min(lo, p.y), hi = std::max(hi, p.y);
  }
  EXPECT_GT(hi - lo, 0.9 * 2 * 200 * rho) << "the crease covers the junction";
}

TEST(Creases, IntersectionAndDifferenceHaveCreasesABlendHasNone) {
  InkDrawing lens = drawInk(pair(NodeType::Intersection, 0.4, 2), options());
  EXPECT_GT(pointsOfKind(lens, "crease").size(), 20u) << "the lens's rim";
  InkDrawing bite = drawInk(pair(NodeType::Difference, 0.4, 2), options());
  EXPECT_GT(pointsOfKind(bite, "crease").size(), 20u) << "the rim of the bite";
  InkDrawing smooth = drawInk(pair(NodeType::Blend, 0.4, 2), options());
  EXPECT_EQ(pointsOfKind(smooth, "crease").size(), 0u) << "a smooth blend has no crease";
  EXPECT_GT(pointsOfKind(smooth, "silhouette").size(), 100u);
}

TEST(Hatching, PrincipalDirections) {
  // A sphere is umbilic everywhere (the light's tangent direction is used); on a tube along x
  // the larger curvature runs round the tube, the smaller along it.
  blobtree::Scene ball = spheres({{{0, 0, 0}, 2.0}});
  Field fb(ball.tree);
  const double r = blobtree::kernelIsoRadius(Kernel::Wyvill) * 2;
  bool umbilic = false;
  Vec3 d = principalDirection(fb, {0, 0, r}, HatchDirection::MaxCurvature, {1, 0, 1}, &umbilic);
  EXPECT_TRUE(umbilic);
  EXPECT_NEAR(std::abs(d.x), 1.0, 1e-6) << "the light (1, 0, 1) projected into the tangent plane at +z";
  blobtree::Scene tube = inktest::tube(2, 1);
  Field ft(tube.tree);
  const double rt = blobtree::kernelIsoRadius(Kernel::Wyvill);
  Vec3 around = principalDirection(ft, {0.3, 0, rt}, HatchDirection::MaxCurvature, {0, 1, 1}, &umbilic);
  EXPECT_FALSE(umbilic);
  EXPECT_NEAR(std::abs(around.y), 1.0, 1e-3);
  Vec3 along = principalDirection(ft, {0.3, 0, rt}, HatchDirection::MinCurvature, {0, 1, 1});
  EXPECT_NEAR(std::abs(along.x), 1.0, 1e-3);
}

TEST(Hatching, StrokesFollowTheTubeAndStayInTheShade) {
  // A tube along x seen from +z: hatching along the larger curvature runs across the tube
  // (vertical on screen), and only on the side away from the key light (upper left).
  blobtree::Scene tube = inktest::tube(1.2, 1.5);
  InkOptions withHatching = options();
  withHatching.hatching = true;
  InkDrawing d = drawInk(tube, withHatching);
  int hatch = 0, vertical = 0, shaded = 0;
  for (const Stroke& s : d.strokes) {
    if (s.kind != "hatch") continue;
    const Vec2 a = s.points.front(), b = s.points.back(), m = (a + b) * 0.5;
    if (std::abs(m.x - 400) > 180) continue;  // the round (umbilic) end caps
    ++hatch;
    vertical += std::abs(b.y - a.y) > 2 * std::abs(b.x - a.x);
    // The lit side is up (screen y small): the key light comes from above.
    shaded += m.y > 400 - 40;
  }
  ASSERT_GT(hatch, 30);
  EXPECT_GT(vertical, 0.8 * hatch) << "strokes run round the tube";
  EXPECT_GT(shaded, 0.9 * hatch) << "strokes stay in the shade";
  InkOptions none = options();
  none.hatching = false;
  for (const Stroke& s : drawInk(tube, none).strokes) EXPECT_NE(s.kind, "hatch");
}

TEST(Stipples, DotsInTheShadeOnly) {
  // A sphere lit from the upper left: stipples lie on the far (lower right) side, denser
  // where darker, hidden ones are dropped, and they combine with hatching.
  blobtree::Scene ball = spheres({{{0, 0, 0}, 2.0}});
  InkOptions o = options();
  o.stipples = true;
  o.particles = 4000;
  InkDrawing d = drawInk(ball, o);
  std::vector<Vec2> dots;
  for (const Stroke& s : d.strokes)
    if (s.kind == "stipple") {
      ASSERT_EQ(s.points.size(), 2u);
      EXPECT_EQ(s.points[0], s.points[1]);
      dots.push_back(s.points[0]);
    }
  ASSERT_GT(dots.size(), 50u);
  EXPECT_EQ(dots.size(), d.stats.stipples);
  // The key light comes from the upper left (screen -x, -y): dots sit to the lower right.
  int away = 0, nearLit = 0, nearDark = 0;
  for (const Vec2& p : dots) {
    const Vec2 q = p - Vec2{400, 400};
    away += -0.5 * q.x + 0.7 * -q.y < 0;
    // Density: the darkest quarter disc (lower right) has more dots than the band nearer the light.
    nearDark += q.x > 40 && q.y > 40;
    nearLit += q.x < -40 && q.y > 40;
  }
  EXPECT_GT(away, 0.8 * double(dots.size()));
  EXPECT_GT(nearDark, nearLit);
  o.hatching = true;
  InkDrawing both = drawInk(ball, o);
  int hatch = 0, stip = 0;
  for (const Stroke& s : both.strokes) hatch += s.kind == "hatch", stip += s.kind == "stipple";
  EXPECT_GT(hatch, 0);
  EXPECT_EQ(std::size_t(stip), dots.size()) << "stipples do not depend on hatching";
}

TEST(Strokes, SvgAndPngOutput) {
  std::vector<Stroke> strokes{{{{10, 10}, {90, 10}, {90, 50}}, "silhouette", 2.0, false, {}},
                              {{{20, 20}, {40, 20}, {40, 40}}, "crease", 1.0, true, {}}};
  std::string svg = toSvg(strokes, 100, 60);
  EXPECT_NE(svg.find("viewBox=\"0 0 100 60\""), std::string::npos);
  EXPECT_NE(svg.find("<polyline class=\"silhouette\" stroke-width=\"2\" points=\"10,10 90,10 90,50\"/>"), std::string::npos);
  EXPECT_NE(svg.find("<polygon class=\"crease\""), std::string::npos);
  render::Image img = rasterize(strokes, 100, 60);
  EXPECT_LT(img.at(50, 10).x, 0.05) << "on the line: ink";
  EXPECT_GT(img.at(50, 30).x, 0.99) << "off the lines: paper";
  EXPECT_LT(img.at(30, 30).x, 0.99) << "the closing side of the closed stroke is drawn";
  EXPECT_GT(img.at(30, 25).x, 0.99);
}

TEST(Ink, BadOptionsAndEmptyScenes) {
  blobtree::Scene s = spheres({{{0, 0, 0}, 1.0}});
  InkOptions o = options();
  o.width = 4;
  EXPECT_THROW(drawInk(s, o), Error);
  o = options();
  o.style.width = 0;
  EXPECT_THROW(drawInk(s, o), Error);
  blobtree::Scene empty;
  EXPECT_TRUE(drawInk(empty, options()).strokes.empty());
}
