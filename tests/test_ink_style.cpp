// Pen-and-ink: the three hidden-line methods, interior-stroke measures and directions, cross
// hatching, stroke stylisation (taper, width by depth and tone, filled outlines) and the
// scene's `style` object (npr/visibility.h, npr/hatching.h, npr/strokes.h, npr/ink.h).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "blot/blobtree/json.h"
#include "blot/npr/hatching.h"
#include "blot/npr/ink.h"
#include "blot/npr/visibility.h"
#include "error_helpers.h"
#include "ink_scenes.h"

using namespace blot;
using namespace blot::npr;
using namespace blot::npr::inktest;
using blobtree::Kernel;

namespace {

constexpr double kPi = std::numbers::pi;
const double kIso = blobtree::kernelIsoRadius(Kernel::Wyvill);

const HiddenLineMethod kMethods[] = {HiddenLineMethod::RayMesh, HiddenLineMethod::RayField,
                                     HiddenLineMethod::Surfels};

view::View viewOf(const blobtree::Scene& s, int w = 800, int h = 800) {
  view::View v;
  v.width = w, v.height = h;
  v.camera = s.camera;
  return v;
}

// Particles on the scene's surface (for the surfel method).
std::vector<Particle> particlesOf(const blobtree::Scene& s, std::size_t n = 4000) {
  Field f(s.tree);
  ParticleOptions po;
  po.target = n;
  return sampleSurface(f, po);
}

// Runs f, which must throw blot::Error, and returns its full message ("" if it does not).
template <class F>
std::string errorText(F&& f) {
  std::optional<Error> e = blot::test::errorOf(std::forward<F>(f));
  return e ? std::string(e->what()) : std::string();
}

template <class F>
void expectError(F&& f, const std::string& part) {
  const std::string e = errorText(std::forward<F>(f));
  EXPECT_NE(e.find(part), std::string::npos) << "error: " << e;
}

json::Value parseJson(const std::string& text) { return json::parse(text, "s.json"); }

int countNear(const InkDrawing& d, Vec2 c, double rpx) {
  int n = 0;
  for (const Stroke& s : d.strokes)
    for (const Vec2& p : s.points) n += std::abs(blobtree::length(p - c) - rpx) < 1.5;
  return n;
}

}  // namespace

TEST(HiddenLines, FarSideOfASphereIsRemovedByEveryMethod) {
  // The great circle y = 0 of a sphere seen from +z: its front half (z > 0) is seen, its back
  // half is behind the sphere. Each method must keep the first and remove the second (with a
  // margin near the outline, where z -> 0 and the bias decides).
  blobtree::Scene s = spheres({{{0, 0, 0}, 2.0}});
  const double r = kIso * 2;
  SurfaceCurve circle;
  circle.closed = true;
  for (int i = 0; i < 360; ++i) {
    const double t = 2 * kPi * (i + 0.5) / 360;
    circle.points.push_back({r * std::cos(t), 0, r * std::sin(t)});
  }
  const std::vector<Particle> particles = particlesOf(s);
  render::RenderOptions ro;
  ro.width = ro.height = 800;
  const render::Renderer mesh(s.tree, ro);
  for (HiddenLineMethod m : kMethods) {
    SCOPED_TRACE(toString(m));
    VisibilityOptions vo;
    vo.method = m;
    const Visibility vis(s.tree, viewOf(s), &mesh, particles, vo);
    int front = 0, frontSeen = 0, back = 0, backSeen = 0;
    for (const Vec3& p : circle.points) {
      if (p.z > 0.2 * r) ++front, frontSeen += vis.visible(p);
      if (p.z < -0.2 * r) ++back, backSeen += vis.visible(p);
    }
    EXPECT_EQ(frontSeen, front) << "every front point is seen";
    EXPECT_EQ(backSeen, 0) << "no back point is seen (of " << back << ")";
    // Through visibleStrokes: one run, the front half, projected onto the line y = 400.
    std::size_t hidden = 0;
    std::vector<Stroke> st = visibleStrokes(circle, vis, "hatch", 1.0, &hidden);
    ASSERT_EQ(st.size(), 1u);
    EXPECT_NEAR(double(hidden), 180, 12);
    for (const Vec2& q : st[0].points) EXPECT_NEAR(q.y, 400, 1e-6);
  }
}

TEST(HiddenLines, ASphereBehindAnotherIsHiddenByEveryMethod) {
  // As in the ray-casting silhouette test: a small sphere in front of a big one is drawn,
  // behind it is not, whichever the method.
  const double rs = kIso * 0.6;
  const Vec2 small{400 + 0.2 * 200, 400 - 0.1 * 200};
  for (HiddenLineMethod m : kMethods) {
    SCOPED_TRACE(toString(m));
    InkOptions o = options();
    o.visibility.method = m;
    InkDrawing front = drawInk(spheres({{{0, 0, 0}, 2.0}, {{0.2, 0.1, 1.6}, 0.6}}), o);
    InkDrawing behind = drawInk(spheres({{{0, 0, 0}, 2.0}, {{0.2, 0.1, -1.6}, 0.6}}), o);
    EXPECT_GT(countNear(front, small, rs * 200), 100) << "the small sphere in front is drawn";
    EXPECT_EQ(countNear(behind, small, rs * 200), 0) << "the small sphere behind is hidden";
    EXPECT_GT(countNear(behind, {400, 400}, kIso * 2 * 200), 500) << "the big outline is drawn";
  }
}

TEST(HiddenLines, SurfelsCoverTheSphereAndNeedParticles) {
  // The discs (radius 1.2 sigma) cover the sphere's disc on screen without gaps, and nothing
  // outside it (beyond a disc radius).
  blobtree::Scene s = spheres({{{0, 0, 0}, 2.0}});
  const std::vector<Particle> particles = particlesOf(s);
  VisibilityOptions vo;
  vo.method = HiddenLineMethod::Surfels;
  const Visibility vis(s.tree, viewOf(s), nullptr, particles, vo);
  const double rpx = kIso * 2 * 200, discArea = kPi * rpx * rpx / (800.0 * 800.0);
  EXPECT_GT(vis.surfelCoverage(), 0.98 * discArea);
  EXPECT_LT(vis.surfelCoverage(), 1.08 * discArea);
  expectError([&] { Visibility(s.tree, viewOf(s), nullptr, {}, vo); }, "needs particles");
  vo.method = HiddenLineMethod::RayMesh;
  expectError([&] { Visibility(s.tree, viewOf(s), nullptr, particles, vo); }, "needs a mesh renderer");
  EXPECT_EQ(parseHiddenLineMethod("field"), HiddenLineMethod::RayField);
  expectError([] { parseHiddenLineMethod("zbuffer"); }, "unknown hidden-line method \"zbuffer\"");
}

TEST(Hatching, MeanCurvatureOfSpheresAndTube) {
  // K_M = 1/r on a sphere of radius r, 1/(2 r) on a cylinder's side.
  for (double R : {1.0, 2.0}) {
    blobtree::Scene s = spheres({{{0, 0, 0}, R}});
    Field f(s.tree);
    const double r = kIso * R;
    EXPECT_NEAR(meanCurvature(f, {0, r, 0}), 1 / r, 0.01 / r);
    EXPECT_NEAR(meanCurvature(f, {r / std::sqrt(3.0), r / std::sqrt(3.0), r / std::sqrt(3.0)}), 1 / r, 0.01 / r);
  }
  blobtree::Scene t = tube(2, 1);
  Field ft(t.tree);
  EXPECT_NEAR(meanCurvature(ft, {0.3, 0, kIso}), 0.5 / kIso, 0.01 / kIso);
}

TEST(Hatching, MeasuresPickTheirParticles) {
  // Two spheres side by side, a big one and a small one: the curvature measure puts the
  // strokes on the small sphere; the silhouette measure near the outlines; the depth measure
  // on the near sides.
  blobtree::Scene s = spheres({{{-0.6, 0, 0}, 2.0}, {{1.1, 0, 0}, 0.7}});
  InkOptions o = options();
  o.hatching = true;
  o.particles = 6000;
  o.hatchOptions.measure = HatchMeasure::Curvature;
  o.hatchOptions.threshold = 0.5;
  int onSmall = 0, onBig = 0;
  for (const Vec2& p : pointsOfKind(drawInk(s, o), "hatch")) (p.x > 400 + 0.75 * 200 ? onSmall : onBig)++;
  EXPECT_GT(onSmall, 4 * onBig) << "strokes where the curvature is high";
  // Silhouette measure on one sphere: stroke midpoints lie in the outer ring of the disc.
  blobtree::Scene ball = spheres({{{0, 0, 0}, 2.0}});
  o.hatchOptions.measure = HatchMeasure::Silhouette;
  o.hatchOptions.threshold = 0.6;
  const double rpx = kIso * 2 * 200;
  int outer = 0, inner = 0;
  for (const Stroke& st : drawInk(ball, o).strokes)
    if (st.kind == "hatch") (blobtree::length(st.points[st.points.size() / 2] - Vec2{400, 400}) > 0.7 * rpx ? outer : inner)++;
  EXPECT_GT(outer, 20);
  EXPECT_EQ(inner, 0) << "|n . v| < 0.4 only in the outer ring (radius > 0.92 r)";
  // Depth measure in perspective, two equal spheres one behind the other (offset sideways):
  // the near one gets the strokes.
  blobtree::Scene two = spheres({{{-0.8, 0, 1.0}, 1.2}, {{0.8, 0, -1.0}, 1.2}}, false);
  o.hatchOptions.measure = HatchMeasure::Depth;
  o.hatchOptions.threshold = 0.5;
  view::ViewRays rays(viewOf(two));
  const Vec2 nearC = rays.project({-0.8, 0, 1.0}), farC = rays.project({0.8, 0, -1.0});
  int nearN = 0, farN = 0;
  for (const Vec2& p : pointsOfKind(drawInk(two, o), "hatch"))
    (blobtree::length(p - nearC) < blobtree::length(p - farC) ? nearN : farN)++;
  EXPECT_GT(nearN, 4 * farN);
  EXPECT_EQ(parseHatchMeasure("curvature"), HatchMeasure::Curvature);
  expectError([] { parseHatchMeasure("colour"); }, "unknown hatching measure");
}

TEST(Hatching, ContourDirectionRunsAlongTheOutline) {
  // On an orthographic sphere the contour direction n x v is tangent to the circles about the
  // view axis: each stroke runs perpendicular to its radius on screen.
  blobtree::Scene ball = spheres({{{0, 0, 0}, 2.0}});
  InkOptions o = options();
  o.hatching = true;
  o.hatchOptions.direction = HatchDirection::Contour;
  int n = 0, tangential = 0;
  for (const Stroke& st : drawInk(ball, o).strokes) {
    if (st.kind != "hatch" || st.points.size() < 3) continue;
    const Vec2 a = st.points.front(), b = st.points.back(), m = st.points[st.points.size() / 2] - Vec2{400, 400};
    if (blobtree::length(m) < 30) continue;
    ++n;
    const Vec2 ab = b - a;
    tangential += std::abs(blobtree::dot(ab, m)) < 0.25 * blobtree::length(ab) * blobtree::length(m);
  }
  ASSERT_GT(n, 20);
  EXPECT_GT(tangential, 0.95 * n);
  EXPECT_EQ(parseHatchDirection("contour"), HatchDirection::Contour);
  expectError([] { parseHatchDirection("diagonal"); }, "unknown hatching direction");
}

TEST(Hatching, CrossHatchingAddsStrokesAcrossTheFirst) {
  // On a tube the first layer runs round it (vertical on screen), the cross layer along it.
  blobtree::Scene t = tube(1.2, 1.5);
  InkOptions o = options();
  o.hatching = true;
  o.hatchOptions.crossHatch = true;
  o.hatchOptions.crossThreshold = 0.6;
  InkDrawing d = drawInk(t, o);
  EXPECT_GT(d.stats.hatching.crossStrokes, 10u);
  int vertical = 0, horizontal = 0;
  for (const Stroke& s : d.strokes) {
    if (s.kind != "hatch") continue;
    const Vec2 a = s.points.front(), b = s.points.back(), m = (a + b) * 0.5;
    if (std::abs(m.x - 400) > 180) continue;
    vertical += std::abs(b.y - a.y) > 2 * std::abs(b.x - a.x);
    horizontal += std::abs(b.x - a.x) > 2 * std::abs(b.y - a.y);
  }
  EXPECT_GT(vertical, 20);
  EXPECT_GT(horizontal, 10) << "the cross layer runs along the tube";
  o.hatchOptions.crossHatch = false;
  EXPECT_EQ(drawInk(t, o).stats.hatching.crossStrokes, 0u);
}

TEST(Strokes, TaperThinsBothEndsOfOpenStrokes) {
  Stroke s{{}, "hatch", 2.0, false, {}};
  for (int i = 0; i <= 100; ++i) s.points.push_back({double(i), 0});
  taper(s, 0.2, 0.1);
  ASSERT_EQ(s.widths.size(), s.points.size());
  EXPECT_NEAR(s.widths.front(), 0.2, 1e-12) << "the floor at the tip";
  EXPECT_NEAR(s.widths.back(), 0.2, 1e-12);
  EXPECT_NEAR(s.widths[10], 1.0, 1e-12) << "halfway up the 20 px taper";
  for (int i = 20; i <= 80; ++i) EXPECT_NEAR(s.widths[std::size_t(i)], 2.0, 1e-12);
  for (int i = 1; i <= 20; ++i) EXPECT_GE(s.widths[std::size_t(i)], s.widths[std::size_t(i - 1)]);
  Stroke closed{{{0, 0}, {10, 0}, {10, 10}}, "silhouette", 2.0, true, {}};
  taper(closed, 0.2);
  EXPECT_TRUE(closed.widths.empty()) << "closed strokes have no ends";
}

TEST(Strokes, OutlinesKeepTheWidthAcrossJoints) {
  // An L-shaped stroke of width 4: every outline vertex lies 2 px from the centre line (the
  // angled bisector at the corner, whose mitre 1/cos 45 deg is within the 0.5 clamp).
  Stroke s{{{10, 10}, {50, 10}, {50, 50}}, "hatch", 4.0, false, {4.0, 4.0, 4.0}};
  std::vector<std::vector<Vec2>> rings = strokeOutline(s);
  ASSERT_EQ(rings.size(), 1u);
  ASSERT_EQ(rings[0].size(), 6u);
  // Each outline vertex lies 2 px from the line of every segment meeting at its point.
  auto lineDistance = [](Vec2 q, Vec2 a, Vec2 b) {
    const Vec2 d = (b - a) / blobtree::length(b - a);
    return std::abs((q - a).x * d.y - (q - a).y * d.x);
  };
  const std::size_t owner[6] = {0, 1, 2, 2, 1, 0};  // left side forwards, right side back
  for (std::size_t k = 0; k < 6; ++k) {
    const std::size_t i = owner[k];
    if (i > 0) {
      EXPECT_NEAR(lineDistance(rings[0][k], s.points[i - 1], s.points[i]), 2.0, 1e-9) << k;
    }
    if (i < 2) {
      EXPECT_NEAR(lineDistance(rings[0][k], s.points[i], s.points[i + 1]), 2.0, 1e-9) << k;
    }
  }
  // The outer corner of the mitre is 2 sqrt 2 from the corner point (1 / cos 45 deg).
  EXPECT_NEAR(std::max(blobtree::length(rings[0][1] - s.points[1]), blobtree::length(rings[0][4] - s.points[1])),
              2 * std::sqrt(2.0), 1e-9);
  // A closed square gives two rings, the inner one reversed (opposite signed area).
  Stroke sq{{{0, 0}, {20, 0}, {20, 20}, {0, 20}}, "silhouette", 2.0, true, {2.0, 2.0, 2.0, 2.0}};
  rings = strokeOutline(sq);
  ASSERT_EQ(rings.size(), 2u);
  EXPECT_LT(blobtree::signedArea(rings[0]) * blobtree::signedArea(rings[1]), 0);
  EXPECT_NEAR(std::abs(std::abs(blobtree::signedArea(rings[0])) - std::abs(blobtree::signedArea(rings[1]))), 22.0 * 22 - 18 * 18, 1e-9);
  // In SVG a width-varying stroke is a filled path; in the PNG its thick end is wider.
  Stroke v{{{10, 30}, {90, 30}}, "hatch", 1.0, false, {8.0, 1.0}};
  const std::string svg = toSvg({v}, 100, 60);
  EXPECT_NE(svg.find("<path class=\"hatch\" fill=\"black\" stroke=\"none\" d=\"M"), std::string::npos);
  render::Image img = rasterize({v}, 100, 60);
  EXPECT_LT(img.at(15, 27).x, 0.2) << "3 px off the line at the 7.6 px end: ink";
  EXPECT_GT(img.at(85, 27).x, 0.99) << "3 px off the line at the 1.4 px end: paper";
}

TEST(Strokes, WidthByDepthAndTone) {
  // Perspective, two equal spheres, one near and one far: by depth the near outline is
  // thicker. One lit sphere: by tone the outline is thicker on the side away from the light.
  blobtree::Scene two = spheres({{{-0.8, 0, 1.0}, 1.2}, {{0.8, 0, -1.0}, 1.2}}, false);
  InkOptions o = options();
  o.creases = false;
  o.style.widthBy = WidthBy::Depth;
  o.style.taper = 0;
  view::ViewRays rays(viewOf(two));
  const Vec2 nearC = rays.project({-0.8, 0, 1.0}), farC = rays.project({0.8, 0, -1.0});
  double nearW = 0, farW = 0;
  int nearN = 0, farN = 0;
  for (const Stroke& s : drawInk(two, o).strokes) {
    ASSERT_EQ(s.widths.size(), s.points.size());
    for (std::size_t i = 0; i < s.points.size(); ++i) {
      if (blobtree::length(s.points[i] - nearC) < blobtree::length(s.points[i] - farC))
        nearW += s.widths[i], ++nearN;
      else
        farW += s.widths[i], ++farN;
    }
  }
  ASSERT_GT(nearN, 50);
  ASSERT_GT(farN, 50);
  EXPECT_GT(nearW / nearN, 1.2 * (farW / farN));
  for (const Stroke& s : drawInk(two, o).strokes)
    for (double w : s.widths) EXPECT_TRUE(w >= 0.5 * 1.5 - 1e-9 && w <= 1.5 * 1.5 + 1e-9);
  // By tone: the key light is upper left, so the lower right of the outline is darker.
  o.style.widthBy = WidthBy::Tone;
  InkDrawing d = drawInk(spheres({{{0, 0, 0}, 2.0}}), o);
  ASSERT_EQ(d.strokes.size(), 1u);
  double lit = 0, dark = 0;
  for (std::size_t i = 0; i < d.strokes[0].points.size(); ++i) {
    const Vec2 q = d.strokes[0].points[i] - Vec2{400, 400};
    if (q.x < -100 && q.y < -100) lit = std::max(lit, d.strokes[0].widths[i]);
    if (q.x > 100 && q.y > 100) dark = std::max(dark, d.strokes[0].widths[i]);
  }
  EXPECT_GT(dark, 1.3 * lit);
  EXPECT_EQ(parseWidthBy("tone"), WidthBy::Tone);
  expectError([] { parseWidthBy("speed"); }, "unknown width mode");
}

TEST(InkStyle, SceneStyleSetsTheOptions) {
  json::Value v = parseJson(R"({"stroke_width": 2.5, "hatch_width": 0.5, "stipple_size": 2, "taper": 0.3,
    "width_by": "depth", "width_range": [0.4, 2], "particles": 5000, "seed": 7, "creases": false,
    "hatching": true, "hatch_direction": "contour", "hatch_measure": "silhouette", "hatch_length": 20,
    "hatch_threshold": 0.2, "cross_hatching": true, "stipples": true, "hidden_lines": "surfels"})");
  InkOptions o;
  applyStyle(v, o, "s.json");
  EXPECT_EQ(o.style.width, 2.5);
  EXPECT_EQ(o.style.hatchWidth, 0.5);
  EXPECT_EQ(o.style.stippleSize, 2);
  EXPECT_EQ(o.style.taper, 0.3);
  EXPECT_EQ(o.style.widthBy, WidthBy::Depth);
  EXPECT_EQ(o.style.widthMin, 0.4);
  EXPECT_EQ(o.style.widthMax, 2);
  EXPECT_EQ(o.particles, 5000u);
  EXPECT_EQ(o.seed, 7u);
  EXPECT_FALSE(o.creases);
  EXPECT_TRUE(o.hatching && o.stipples && o.hatchOptions.crossHatch);
  EXPECT_EQ(o.hatchOptions.direction, HatchDirection::Contour);
  EXPECT_EQ(o.hatchOptions.measure, HatchMeasure::Silhouette);
  EXPECT_EQ(o.hatchOptions.lengthPx, 20);
  EXPECT_EQ(o.hatchOptions.threshold, 0.2);
  EXPECT_EQ(o.visibility.method, HiddenLineMethod::Surfels);
  InkOptions d;
  applyStyle(json::Value{}, d, "s.json");  // null: the defaults stay
  EXPECT_EQ(d.style.width, InkOptions{}.style.width);
}

TEST(InkStyle, BadStylesAreReportedWhereTheyAreAndChangeNothing) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {R"({"stroke_width": @0})", "style.stroke_width must be in [0.01, 100]"},
      {R"({"taper": @0.9})", "style.taper must be in [0, 0.5]"},
      {R"({"taper": @"x"})", "style.taper must be a number, not a string"},
      {R"({"width_by": @"speed"})", "style.width_by: unknown width mode \"speed\""},
      {R"({"width_range": @[2, 1]})", "style.width_range must satisfy 0 < min <= max <= 20"},
      {R"({"width_range": @[1]})", "style.width_range must be an array of 2 numbers"},
      {R"({"particles": @50})", "style.particles must be 0 or a whole number in [100, 100000]"},
      {R"({"particles": @500.5})", "style.particles must be 0 or a whole number"},
      {R"({"seed": @-1})", "style.seed must be a whole number >= 0"},
      {R"({"hatching": @1})", "style.hatching must be a boolean, not a number"},
      {R"({"hatch_direction": @"up"})", "style.hatch_direction: unknown hatching direction \"up\""},
      {R"({"hatch_measure": @3})", "style.hatch_measure must be a string, not a number"},
      {R"({"hidden_lines": @"zbuffer"})", "style.hidden_lines: unknown hidden-line method"},
      {R"({"colour": @"red"})", "unknown key \"colour\" in style"},
      {R"(@[1, 2])", "style must be an object, not an array"},
  };
  for (const auto& [marked, want] : cases) {
    SCOPED_TRACE(marked);
    const blot::test::Marked m = blot::test::mark(marked);
    InkOptions o;
    o.style.width = 3;
    o.particles = 1234;
    const std::string err = errorText([&] { applyStyle(parseJson(m.text), o, "s.json"); });
    const std::string where = "s.json:" + std::to_string(m.line) + ":" + std::to_string(m.column) + ": ";
    EXPECT_EQ(err.rfind(where, 0), 0u) << err;
    EXPECT_NE(err.find(want), std::string::npos) << err;
    EXPECT_EQ(o.style.width, 3);
    EXPECT_EQ(o.particles, 1234u) << "a style that fails changes nothing";
  }
  // A good key before a bad one is not applied either.
  InkOptions o;
  EXPECT_THROW(applyStyle(parseJson(R"({"stroke_width": 4, "taper": 2})"), o, "s.json"), Error);
  EXPECT_EQ(o.style.width, InkOptions{}.style.width);
}

TEST(InkStyle, StylisedDrawingsAreDeterministic) {
  blobtree::Scene s = blobtree::loadScene(std::string(BLOT_SOURCE_DIR) + "/scenes/union.json");
  InkOptions o = options();
  o.width = 400, o.height = 300;
  o.hatching = o.stipples = true;
  o.hatchOptions.crossHatch = true;
  o.style.widthBy = WidthBy::Tone;
  o.visibility.method = HiddenLineMethod::Surfels;
  InkDrawing a = drawInk(s, o), b = drawInk(s, o);
  EXPECT_EQ(toSvg(a.strokes, a.width, a.height), toSvg(b.strokes, b.width, b.height));
  o.seed = 2;
  InkDrawing c = drawInk(s, o);
  EXPECT_NE(toSvg(a.strokes, a.width, a.height), toSvg(c.strokes, c.width, c.height)) << "the seed matters";
}
