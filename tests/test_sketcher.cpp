// The sketch pipeline end to end (sketch/sketcher.h): strokes in window pixels become
// primitives placed in the view — on the origin plane over empty space, at the surface depth
// over the model — and join the model by their action; each stroke is one undo step; bad
// strokes fail with their location and change nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "blot/blobtree/edit.h"
#include "blot/blobtree/error.h"
#include "blot/blobtree/eval_reference.h"
#include "blot/blobtree/program.h"
#include "blot/blobtree/relief.h"
#include "blot/blobtree/scene.h"
#include "blot/polygonize/mesh_checks.h"
#include "blot/polygonize/mesher.h"
#include "blot/sketch/gestures.h"
#include "blot/sketch/paste.h"
#include "blot/sketch/sketcher.h"
#include "blot/view/surface_query.h"
#include "blot/sketch/stroke_file.h"

using namespace blot::blobtree;
using namespace blot::sketch;
using blot::polygonize::analyzeTopology;
using blot::polygonize::enclosedVolume;
using blot::polygonize::TopologyReport;

namespace {

constexpr double kPi = std::numbers::pi;

View orthoView() {
  View v;
  v.width = 1000, v.height = 800;
  v.camera.projection = Camera::Projection::Orthographic;
  v.camera.height = 4;  // 200 px per world unit
  return v;
}

SketchStroke ellipseStroke(Action action, double cx, double cy, double rx, double ry, int n = 150) {
  SketchStroke s;
  s.action = action;
  for (int i = 0; i <= n + 3; ++i) {  // a little overshoot past the start, as people draw
    double a = 2 * kPi * i / n;
    s.points.push_back({cx + rx * std::cos(a), cy + ry * std::sin(a), 8.0 * i});
  }
  s.where = blot::FileLoc{"test.json", 3 + int(n % 7), 5};
  return s;
}

SketchStroke polygonStroke(Action action, std::vector<Vec2> corners, int perSide = 40) {
  SketchStroke s;
  s.action = action;
  for (std::size_t k = 0; k <= corners.size(); ++k)
    for (int i = 0; i < perSide && (k < corners.size() || i == 0); ++i) {
      Vec2 a = corners[k % corners.size()], b = corners[(k + 1) % corners.size()];
      Vec2 p = a + (b - a) * (double(i) / perSide);
      s.points.push_back({p.x, p.y, double(s.points.size())});
    }
  s.where = blot::FileLoc{"test.json", 9, 2};
  return s;
}

struct Session {
  Tree tree;
  EditHistory history{tree};
  Sketcher sketcher;
  explicit Session(const View& v) : sketcher(history, v) {}
  NodeId draw(const SketchStroke& s, std::size_t i = 0) { return sketcher.apply(s, i).primitive; }
};

blot::polygonize::Mesh meshOf(const Tree& t, int resolution = 96) {
  blot::polygonize::MeshOptions o;
  o.resolution = resolution;
  return blot::polygonize::polygonize(t, o);
}

// Whether the ray through a window pixel hits the model.
bool hits(const Tree& t, const ViewRays& rays, double px, double py) {
  return blot::view::SurfaceQuery(t).cast(rays.ray(px, py)).has_value();
}

std::string errorOf(const std::function<void()>& f, blot::FileLoc* where = nullptr) {
  try {
    f();
  } catch (const blot::Error& e) {
    if (where) *where = e.location();
    return e.message();
  }
  return "";
}

}  // namespace

TEST(Sketcher, CircleOverEmptySpaceInflatesOnTheOriginPlane) {
  Session s(orthoView());
  NodeId id = s.draw(ellipseStroke(Action::Inflate, 500, 400, 200, 200));
  const Node& n = s.tree.node(id);
  EXPECT_EQ(n.type, NodeType::Inflation);
  EXPECT_NEAR(dot(n.center, Vec3{0, 0, 1}), 0.0, 1e-9) << "the plane through the origin";
  EXPECT_EQ(n.plane_x, (Vec3{1, 0, 0}));
  EXPECT_EQ(n.plane_y, (Vec3{0, 1, 0}));
  // A sphere of radius 1 (200 px): its outline seen from the view is the stroke.
  ReferenceEvaluator e(s.tree);
  const ViewRays& rays = s.sketcher.rays();
  for (int k = 0; k < 16; ++k) {
    double a = 2 * kPi * k / 16;
    EXPECT_TRUE(hits(s.tree, rays, 500 + 196 * std::cos(a), 400 + 196 * std::sin(a))) << k;
    EXPECT_FALSE(hits(s.tree, rays, 500 + 204 * std::cos(a), 400 + 204 * std::sin(a))) << k;
  }
  auto t = blot::view::SurfaceQuery(s.tree).cast(rays.ray(500, 400));
  ASSERT_TRUE(t.has_value());
  EXPECT_NEAR(rays.ray(500, 400).at(*t).z, 1.0, 0.02) << "width 1: as thick as it is wide";
}

TEST(Sketcher, StrokeOverTheModelLandsAtTheSurfaceDepth) {
  Session s(orthoView());
  s.draw(ellipseStroke(Action::Inflate, 500, 400, 200, 200));
  // A small stroke over the sphere's front: its plane passes through the surface under the
  // stroke's centre (z = sqrt(1 - 0.3^2) at x = 0.3).
  SketchResult r = s.sketcher.apply(ellipseStroke(Action::Inflate, 560, 400, 30, 30), 1);
  EXPECT_TRUE(r.overSurface);
  const Node& n = s.tree.node(r.primitive);
  EXPECT_NEAR(n.center.z, std::sqrt(1 - 0.09), 0.02);
  EXPECT_NEAR(n.center.x, 0.3, 1e-3);
  // Inflate unites with the model: a union at the root holding both.
  const Node& root = s.tree.node(s.tree.root());
  EXPECT_EQ(root.type, NodeType::Union);
  EXPECT_EQ(root.children.size(), 2u);
  // Explicit placements.
  SketchStroke far = ellipseStroke(Action::Inflate, 560, 400, 30, 30);
  far.place = Placement::Origin;
  EXPECT_NEAR(s.tree.node(s.draw(far, 2)).center.z, 0.0, 1e-9);
  SketchStroke deep = far;
  deep.depth = 0.5;  // away from the viewer
  EXPECT_NEAR(s.tree.node(s.draw(deep, 3)).center.z, -0.5, 1e-9);
  // Middle: halfway through the model along the centre ray (here the sphere alone).
  Session m(orthoView());
  m.draw(ellipseStroke(Action::Inflate, 500, 400, 200, 200));
  SketchStroke mid = far;
  mid.place = Placement::Middle;
  EXPECT_NEAR(m.tree.node(m.draw(mid, 1)).center.z, 0.0, 0.02);
}

TEST(Sketcher, BlendJoinsOnlyThePartUnderTheStroke) {
  Session s(orthoView());
  NodeId left = s.draw(ellipseStroke(Action::Inflate, 250, 400, 120, 120));
  NodeId right = s.draw(ellipseStroke(Action::Inflate, 750, 400, 120, 120), 1);
  SketchStroke b = ellipseStroke(Action::Blend, 750, 280, 60, 60);
  NodeId arm = s.draw(b, 2);
  NodeId blend = s.tree.parentOf(arm);
  EXPECT_EQ(s.tree.node(blend).type, NodeType::Blend);
  EXPECT_EQ(s.tree.parentOf(right), blend);
  EXPECT_EQ(s.tree.node(s.tree.parentOf(left)).type, NodeType::Union);
  TopologyReport r = analyzeTopology(meshOf(s.tree));
  EXPECT_TRUE(r.watertight());
  EXPECT_EQ(r.components, 2u);
  // A second blend over the same part joins the same blend node.
  EXPECT_EQ(s.tree.parentOf(s.draw(ellipseStroke(Action::Blend, 850, 400, 50, 50), 3)), blend);
  // The blend primitive option.
  SketchStroke sw = ellipseStroke(Action::Blend, 250, 300, 50, 50);
  sw.primitive = Action::Sweep;
  EXPECT_EQ(s.tree.node(s.draw(sw, 4)).type, NodeType::Sweep);
}

TEST(Sketcher, CutsMakeAHoleThroughAndANotchAcrossTheSilhouette) {
  Session s(orthoView());
  SketchStroke block = polygonStroke(Action::Sweep, {{300, 250}, {700, 250}, {700, 550}, {300, 550}});
  block.length = 1.0;
  block.caps = Caps::Sharp;
  NodeId b = s.draw(block);
  EXPECT_NEAR(s.tree.node(b).length, 1.0, 0.0);
  double before = enclosedVolume(meshOf(s.tree));
  EXPECT_NEAR(before, 2 * 1.5 * 1.0, 0.05 * 3.0);
  NodeId hole = s.draw(ellipseStroke(Action::Cut, 450, 400, 60, 60), 1);
  const Node& diff = s.tree.node(s.tree.parentOf(hole));
  EXPECT_EQ(diff.type, NodeType::Difference);
  EXPECT_EQ(diff.children.front(), b);
  EXPECT_EQ(s.tree.node(hole).caps, Caps::Sharp);
  EXPECT_GT(s.tree.node(hole).length, 1.0) << "a cut passes right through";
  TopologyReport r = analyzeTopology(meshOf(s.tree));
  EXPECT_TRUE(r.watertight());
  EXPECT_EQ(r.genus(), 1);
  EXPECT_FALSE(hits(s.tree, s.sketcher.rays(), 450, 400)) << "one can see through the hole";
  // A notch across the corner: more volume goes, the hole stays.
  s.draw(polygonStroke(Action::Cut, {{640, 200}, {760, 200}, {760, 300}, {640, 300}}), 2);
  EXPECT_EQ(s.tree.node(s.tree.root()).children.size(), 3u) << "same difference node";
  EXPECT_FALSE(hits(s.tree, s.sketcher.rays(), 690, 260));
  blot::polygonize::Mesh m = meshOf(s.tree);
  EXPECT_LT(enclosedVolume(m), before - kPi * 0.09 * 1.0 * 0.9);
  EXPECT_EQ(analyzeTopology(m).genus(), 1);
}

TEST(Sketcher, ContourStrokeAddsAHole) {
  Session s(orthoView());
  NodeId ring = s.draw(ellipseStroke(Action::Inflate, 500, 400, 240, 200));
  EXPECT_EQ(s.draw(ellipseStroke(Action::Contour, 500, 400, 90, 80), 1), ring);
  EXPECT_EQ(s.tree.node(ring).curve.size(), 2u);
  TopologyReport r = analyzeTopology(meshOf(s.tree));
  EXPECT_EQ(r.components, 1u);
  EXPECT_EQ(r.genus(), 1);
  EXPECT_FALSE(hits(s.tree, s.sketcher.rays(), 500, 400));
}

TEST(Sketcher, RevolveAboutTheAxisGivesATorusOrASphere) {
  Session s(orthoView());
  SketchStroke torus = ellipseStroke(Action::Revolve, 400, 400, 60, 60);
  torus.axis = std::pair{Vec2{250, 100}, Vec2{250, 700}};  // 150 px to the left
  NodeId t = s.draw(torus);
  const Node& n = s.tree.node(t);
  EXPECT_NEAR(n.center.x, -1.25, 1e-6) << "the frame's origin lies on the axis";
  EXPECT_EQ(n.plane_y, (Vec3{0, 1, 0}));
  TopologyReport r = analyzeTopology(meshOf(s.tree));
  EXPECT_EQ(r.genus(), 1);
  // The default axis is the vertical through the stroke's centre: a spherical solid.
  Session o(orthoView());
  o.draw(ellipseStroke(Action::Revolve, 500, 400, 100, 160));
  r = analyzeTopology(meshOf(o.tree));
  EXPECT_EQ(r.components, 1u);
  EXPECT_EQ(r.genus(), 0);
  // A tilted axis: the primitive's axis follows it in the view plane.
  Session q(orthoView());
  SketchStroke tilted = ellipseStroke(Action::Revolve, 600, 400, 60, 60);
  tilted.axis = std::pair{Vec2{400, 600}, Vec2{500, 500}};
  EXPECT_NEAR(dot(q.tree.node(q.draw(tilted)).plane_y, normalize(Vec3{1, 1, 0})), 1.0, 1e-9);
}

TEST(Sketcher, SweepLengthDefaultsToTheSquareRootOfTheBoxArea) {
  Session s(orthoView());
  NodeId id = s.draw(polygonStroke(Action::Sweep, {{300, 300}, {600, 300}, {600, 500}, {300, 500}}));
  // 300 x 200 px = 1.5 x 1 world units.
  EXPECT_NEAR(s.tree.node(id).length, std::sqrt(1.5 * 1.0), 0.02);
  EXPECT_EQ(s.tree.node(id).caps, Caps::Round);
}

TEST(Sketcher, PerspectiveStrokesScaleWithDepth) {
  View v;  // the default perspective camera at z = 6
  Session s(v);
  NodeId id = s.draw(ellipseStroke(Action::Inflate, 640, 400, 100, 100));
  const ViewRays& rays = s.sketcher.rays();
  Box2 b;
  for (const auto& p : s.tree.node(id).curve[0]) b.extend(p);
  EXPECT_NEAR(0.5 * b.size().x, 100 * rays.pixelSize({0, 0, 0}), 0.01);
  EXPECT_NEAR(rays.project(rays.onViewPlane(123, 456, {0, 0, -2})).x, 123, 1e-9);
  EXPECT_NEAR(rays.project(rays.onViewPlane(123, 456, {0, 0, -2})).y, 456, 1e-9);
}

TEST(Sketcher, EachStrokeIsOneUndoStep) {
  Session s(orthoView());
  s.draw(ellipseStroke(Action::Inflate, 300, 400, 120, 120));
  Tree one = s.tree;
  s.draw(ellipseStroke(Action::Blend, 300, 280, 50, 50), 1);
  s.draw(ellipseStroke(Action::Cut, 300, 450, 30, 30), 2);
  EXPECT_EQ(s.history.undoCount(), 3u);
  s.history.undo();
  s.history.undo();
  EXPECT_TRUE(s.tree == one);
  s.history.redo();
  EXPECT_EQ(s.tree.node(s.tree.root()).type, NodeType::Blend);
}

TEST(Sketcher, BadStrokesFailAtTheirLocationAndChangeNothing) {
  Session s(orthoView());
  s.draw(ellipseStroke(Action::Inflate, 300, 400, 100, 100));
  const Tree before = s.tree;
  const std::size_t undo = s.history.undoCount();
  auto expectError = [&](const SketchStroke& st, const std::string& part) {
    blot::FileLoc where;
    std::string msg = errorOf([&] { s.sketcher.apply(st, 4); }, &where);
    EXPECT_NE(msg.find("stroke 4"), std::string::npos) << msg;
    EXPECT_NE(msg.find(part), std::string::npos) << msg;
    EXPECT_EQ(where.file, st.where.file);
    EXPECT_EQ(where.line, st.where.line);
    EXPECT_TRUE(s.tree == before) << msg;
    EXPECT_EQ(s.history.undoCount(), undo);
  };
  SketchStroke single;
  single.points = {{10, 10, 0}};
  single.where = {"test.json", 7, 3};
  expectError(single, "single sample");
  SketchStroke dot = single;
  dot.points = {{10, 10, 0}, {10.1, 10, 1}, {10, 10.1, 2}};
  expectError(dot, "");
  SketchStroke empty = single;
  empty.points.clear();
  expectError(empty, "no samples");
  SketchStroke nan = ellipseStroke(Action::Inflate, 300, 400, 50, 50);
  nan.points[7].x = std::nan("");
  expectError(nan, "not finite");
  SketchStroke huge = ellipseStroke(Action::Inflate, 300, 400, 50, 50);
  huge.points[3].y = 1e12;
  expectError(huge, "beyond");
  SketchStroke arc = ellipseStroke(Action::Inflate, 700, 400, 100, 100);
  arc.points.resize(arc.points.size() / 2);
  expectError(arc, "is open");
  // A figure eight crosses itself.
  SketchStroke eight;
  eight.action = Action::Inflate;
  eight.where = {"test.json", 11, 1};
  for (int i = 0; i <= 160; ++i) {
    double a = 2 * kPi * i / 160;
    eight.points.push_back({700 + 150 * std::cos(a), 400 + 80 * std::sin(2 * a), double(i)});
  }
  expectError(eight, "crosses itself");
  expectError(ellipseStroke(Action::Blend, 800, 400, 50, 50), "over the model");
  expectError(ellipseStroke(Action::Cut, 800, 400, 50, 50), "over the model");
  SketchStroke surf = ellipseStroke(Action::Inflate, 800, 400, 50, 50);
  surf.place = Placement::Surface;
  expectError(surf, "over the model");
  // A contour that crosses the outer one.
  s.draw(ellipseStroke(Action::Inflate, 600, 400, 100, 100), 5);
  const Tree withTwo = s.tree;
  std::string msg = errorOf([&] { s.sketcher.apply(ellipseStroke(Action::Contour, 700, 400, 60, 60), 6); });
  EXPECT_NE(msg.find("cross each other"), std::string::npos) << msg;
  EXPECT_TRUE(s.tree == withTwo);
  Session fresh(orthoView());
  blot::FileLoc where;
  EXPECT_NE(errorOf([&] { fresh.sketcher.apply(ellipseStroke(Action::Contour, 300, 400, 50, 50), 0); }, &where)
                .find("draw the outer contour first"),
            std::string::npos);
  EXPECT_TRUE(fresh.tree.empty());
}

TEST(Sketcher, PlayingAStrokeFileIsDeterministic) {
  StrokeFile f = loadStrokeFile(std::string(BLOT_SOURCE_DIR) + "/scenes/strokes/dog.json");
  Scene a, b;
  playStrokes(f, a);
  playStrokes(f, b);
  EXPECT_EQ(writeScene(a), writeScene(b));
  EXPECT_TRUE(a.camera == f.view.camera);
  // The dog is one closed piece.
  TopologyReport r = analyzeTopology(meshOf(a.tree, 128));
  EXPECT_TRUE(r.watertight());
  EXPECT_EQ(r.components, 1u);
  EXPECT_EQ(r.genus(), 0);
  // A saved sketch reloads to the same tree (so it stays editable).
  EXPECT_TRUE(parseScene(writeScene(a), "dog").tree == a.tree);
}

// The bundled centipede (scenes/centipede.json) is its stroke file played: 100 sketched parts
// in one blend, one closed piece.
TEST(Sketcher, TheBundledCentipedeIsItsStrokesPlayed) {
  StrokeFile f = loadStrokeFile(std::string(BLOT_SOURCE_DIR) + "/scenes/strokes/centipede.json");
  ASSERT_EQ(f.strokes.size(), 100u);
  Scene played;
  playStrokes(f, played);
  const Scene bundled = loadScene(std::string(BLOT_SOURCE_DIR) + "/scenes/centipede.json");
  EXPECT_TRUE(played.tree == bundled.tree);
  const Node& root = played.tree.node(played.tree.root());
  EXPECT_EQ(root.type, NodeType::Blend);
  EXPECT_EQ(root.children.size(), 100u);
  TopologyReport r = analyzeTopology(meshOf(played.tree, 256));
  EXPECT_TRUE(r.watertight());
  EXPECT_EQ(r.components, 1u);
}

// ---- relief strokes (seed 000) ---------------------------------------------------------

namespace {
SketchStroke openStroke(Action action, Vec2 a, Vec2 b, int n = 60) {
  SketchStroke s;
  s.action = action;
  for (int i = 0; i <= n; ++i) {
    const Vec2 p = a + (b - a) * (double(i) / n);
    s.points.push_back({p.x, p.y, 8.0 * i});
  }
  s.where = blot::FileLoc{"test.json", 21, 4};
  return s;
}
}  // namespace

TEST(Sketcher, ReliefStrokesBuildOneEditableReliefNode) {
  Session s(orthoView());
  // The boundary (a disc of radius 1 world unit), then a hole inside it: one relief node.
  SketchStroke b = ellipseStroke(Action::ReliefBoundary, 500, 400, 200, 200);
  b.laplacian = 1.5;
  const NodeId id = s.draw(b);
  EXPECT_EQ(s.tree.node(id).type, NodeType::Relief);
  EXPECT_DOUBLE_EQ(s.tree.node(id).laplacian, 1.5);
  EXPECT_EQ(s.draw(ellipseStroke(Action::ReliefBoundary, 440, 400, 30, 30), 1), id) << "a hole of the same relief";
  EXPECT_EQ(s.tree.node(id).curve.size(), 2u);
  // Details: each goes into the relief's lists with its stroke's parameters or defaults.
  SketchStroke hard = ellipseStroke(Action::HardBump, 560, 380, 50, 50);
  hard.q = -3;
  EXPECT_EQ(s.draw(hard, 2), id);
  EXPECT_EQ(s.draw(ellipseStroke(Action::SoftBump, 520, 480, 40, 30), 3), id);
  SketchStroke crease = openStroke(Action::FeatureLine, {380, 300}, {620, 300});
  crease.gamma = 0.08;
  EXPECT_EQ(s.draw(crease, 4), id);
  const Node& n = s.tree.node(id);
  ASSERT_EQ(n.hard_bumps.size(), 1u);
  EXPECT_DOUBLE_EQ(n.hard_bumps[0].value, -3);
  EXPECT_DOUBLE_EQ(n.hard_bumps[0].width, 0.04);
  ASSERT_EQ(n.soft_bumps.size(), 1u);
  EXPECT_DOUBLE_EQ(n.soft_bumps[0].value, 2.0);
  ASSERT_EQ(n.feature_lines.size(), 1u);
  EXPECT_DOUBLE_EQ(n.feature_lines[0].width, 0.08);
  // The crease lies in the relief's plane where it was drawn (200 px per unit, y up).
  EXPECT_NEAR(n.feature_lines[0].points.front().x - n.feature_lines[0].points.back().x, -1.2, 0.02);
  EXPECT_NEAR(n.feature_lines[0].points.front().y, 0.5, 0.02);
  // The hole stays open and the hard bump sinks the surface under it.
  EXPECT_FALSE(hits(s.tree, s.sketcher.rays(), 440, 400));
  auto r = ReliefSurface::of(n);
  Node plain = n;
  plain.hard_bumps.clear();
  EXPECT_LT(r->height({0.3, 0.1}), ReliefSurface::of(plain)->height({0.3, 0.1}) - 0.02);
  // Each stroke is one undo step.
  s.history.undo();
  EXPECT_TRUE(s.tree.node(id).feature_lines.empty());
}

TEST(Sketcher, RefineCurveFromTheSideSetsBoundaryHeights) {
  Session s(orthoView());
  const NodeId id = s.draw(ellipseStroke(Action::ReliefBoundary, 500, 400, 200, 200));
  // From below (looking up +y, screen up = +z): a straight refine stroke rising to the right
  // is the profile h(u) = 0.25 (u + 1) along x.
  SketchStroke refine = openStroke(Action::Refine, {300, 400}, {700, 300});
  Camera below = orthoView().camera;
  below.eye = {0, -6, 0}, below.target = {0, 0, 0}, below.up = {0, 0, 1};
  refine.camera = below;
  EXPECT_EQ(s.draw(refine, 1), id);
  const Node& n = s.tree.node(id);
  ASSERT_EQ(n.refine.size(), 1u);
  EXPECT_NEAR(n.refine[0].axis.x, 1, 1e-9);
  EXPECT_NEAR(n.refine[0].points.front().x, -1, 0.01);
  EXPECT_NEAR(n.refine[0].points.back().y, 0.5, 0.01);
  auto r = ReliefSurface::of(n);
  EXPECT_NEAR(r->height({0.95, 0}), 0.25 * 1.95, 0.03) << "the boundary follows the profile";
  EXPECT_NEAR(r->height({-0.95, 0}), 0.25 * 0.05, 0.03);
}

TEST(Sketcher, BadReliefStrokesAreExplainedAndChangeNothing) {
  Session s(orthoView());
  blot::FileLoc where;
  EXPECT_NE(errorOf([&] { s.draw(ellipseStroke(Action::SoftBump, 500, 400, 50, 50)); }, &where).find("draw a relief-boundary first"),
            std::string::npos);
  EXPECT_EQ(where.line, 3 + 150 % 7);
  EXPECT_TRUE(s.tree.empty());
  const NodeId id = s.draw(ellipseStroke(Action::ReliefBoundary, 500, 400, 200, 200));
  const Node before = s.tree.node(id);
  // A refine curve drawn looking onto the relief (not from the side).
  EXPECT_NE(errorOf([&] { s.draw(openStroke(Action::Refine, {300, 400}, {700, 300}), 1); }).find("from the side"),
            std::string::npos);
  // A hard bump too small for the grid, a bump that is not closed.
  EXPECT_NE(errorOf([&] { s.draw(ellipseStroke(Action::HardBump, 500, 400, 2, 2), 2); }).find("hard_bumps[0]"), std::string::npos);
  EXPECT_NE(errorOf([&] { s.draw(openStroke(Action::SoftBump, {400, 400}, {600, 420}), 3); }).find("stroke 3"), std::string::npos);
  EXPECT_TRUE(s.tree.node(id) == before);
}

TEST(Sketcher, ABoundaryBesideTheReliefStartsANewOneAndAMovedReliefStillTakesItsStrokes) {
  Session s(orthoView());
  const NodeId a = s.draw(ellipseStroke(Action::ReliefBoundary, 300, 400, 100, 100));
  // Beside it (boxes apart): a second relief, which becomes the current one.
  const NodeId b = s.draw(ellipseStroke(Action::ReliefBoundary, 700, 400, 100, 100), 1);
  EXPECT_NE(a, b);
  EXPECT_EQ(s.tree.node(b).type, NodeType::Relief);
  EXPECT_EQ(s.sketcher.currentRelief(), b);
  const Vec3 origin = s.tree.node(b).center;  // about (1, 0, 0)
  // Moved towards the viewer and turned a quarter about its normal (through its origin), it
  // takes strokes where it now is: a hole drawn at world (1, 0.25), which is its own
  // (0.25, 0) after the quarter turn.
  Transform t;
  t.axis = {0, 0, 1}, t.angle = 90;
  t.translate = origin + Vec3{0, 0, 0.5} - Vec3{-origin.y, origin.x, 0};  // the turn about the origin
  s.history.setTransform(b, t);
  const NodeId c = s.draw(ellipseStroke(Action::ReliefBoundary, 200 * (origin.x) + 500, 350, 20, 20), 2);
  EXPECT_EQ(c, b) << "a hole of the moved relief";
  ASSERT_EQ(s.tree.node(b).curve.size(), 2u);
  Vec2 mid{0, 0};
  for (const Vec2& p : s.tree.node(b).curve[1]) mid = mid + p / double(s.tree.node(b).curve[1].size());
  EXPECT_NEAR(mid.x, 0.25, 0.01);
  EXPECT_NEAR(mid.y, 0.0, 0.01);
  // A bump drawn at world (1.2, 0) lands at its own (0, -0.2).
  SketchStroke bump = ellipseStroke(Action::HardBump, 200 * (origin.x + 0.2) + 500, 400, 25, 25);
  EXPECT_EQ(s.draw(bump, 3), b);
  Vec2 bm{0, 0};
  for (const Vec2& p : s.tree.node(b).hard_bumps[0].points) bm = bm + p / double(s.tree.node(b).hard_bumps[0].points.size());
  EXPECT_NEAR(bm.x, 0.0, 0.01);
  EXPECT_NEAR(bm.y, -0.2, 0.01);
  // Under a twist its plane is bent: a stroke cannot be laid on it, and says why.
  Node tw = makeNode(NodeType::Twist);
  tw.rate = 0.5;
  s.history.wrap(b, tw);
  EXPECT_NE(errorOf([&] { s.draw(ellipseStroke(Action::HardBump, 200 * (origin.x) + 500, 430, 20, 20), 4); }).find("twist, taper or bend"),
            std::string::npos);
}

// ---- patch strokes (3D strokes on a drawing board or the surface) ----------------------------

namespace {

// A wavy open stroke across the window, from (x0, y0) to (x1, y1), 80 samples.
SketchStroke lineStroke(double x0, double y0, double x1, double y1, std::optional<DrawingBoard> board = {}) {
  SketchStroke s;
  s.action = Action::PatchStroke;
  s.board = board;
  for (int i = 0; i <= 80; ++i) {
    const double t = i / 80.0;
    s.points.push_back({x0 + (x1 - x0) * t, y0 + (y1 - y0) * t + 6 * std::sin(6 * t), 8.0 * i});
  }
  s.where = blot::FileLoc{"strokes.json", 4, 7};
  return s;
}

}  // namespace

TEST(Sketcher, PatchStrokesOnABoardBecomeAPatchThatEachNearStrokeFitsAgain) {
  Session s(orthoView());
  // A board through the origin facing the view, tilted a little so the strokes have depth.
  const DrawingBoard board{{0, 0, 0}, normalize(Vec3{0.3, 0.2, 1})};
  const NodeId tube = s.draw(lineStroke(300, 400, 700, 400, board));
  ASSERT_EQ(s.tree.node(tube).type, NodeType::Polyline) << "one stroke waits as a tube";
  // Every point of the tube lies on the board.
  for (const Vec3& p : s.tree.node(tube).points) EXPECT_NEAR(dot(p - board.point, board.normal), 0, 1e-9);
  const NodeId patch = s.draw(lineStroke(500, 250, 500, 550, board), 1);
  ASSERT_EQ(s.tree.node(patch).type, NodeType::Patch) << "a stroke across the tube makes a patch";
  EXPECT_FALSE(s.tree.contains(tube)) << "the patch takes the tube's place";
  EXPECT_EQ(s.tree.node(patch).strokes.size(), 2u);
  const Tree two = s.tree;
  // A third stroke on the patch fits it again, with all three strokes.
  const NodeId again = s.draw(lineStroke(350, 300, 650, 500, board), 2);
  EXPECT_EQ(s.tree.node(again).type, NodeType::Patch);
  EXPECT_EQ(s.tree.node(again).strokes.size(), 3u);
  EXPECT_FALSE(s.tree.contains(patch));
  // The shell holds every stroke's points (they lie on the board, and so does the fit).
  ReferenceEvaluator ev(s.tree);
  for (const auto& st : s.tree.node(again).strokes)
    for (const Vec3& p : st) EXPECT_GT(ev.value(p), 0.5);
  // One undo step per stroke: undo gives back the two-stroke patch exactly.
  s.history.undo();
  EXPECT_TRUE(s.tree == two);
  s.history.redo();
  // Far from the patch: a new tube, not a refit.
  const NodeId far = s.draw(lineStroke(100, 700, 250, 720, board), 3);
  EXPECT_EQ(s.tree.node(far).type, NodeType::Polyline);
  EXPECT_TRUE(s.tree.contains(again));
  // The patch meshes closed.
  const TopologyReport t = analyzeTopology(meshOf(s.tree, 128));
  EXPECT_TRUE(t.watertight());
}

TEST(Sketcher, PatchStrokesOnTheSurfaceAndTheirErrors) {
  Session s(orthoView());
  s.draw(ellipseStroke(Action::Inflate, 500, 400, 250, 200));
  const std::size_t undo = s.history.undoCount();
  const Tree before = s.tree;
  // Off the model without a board.
  SketchStroke off = lineStroke(20, 20, 200, 60);
  std::string msg = errorOf([&] { s.sketcher.apply(off, 5); });
  EXPECT_NE(msg.find("mostly off the model"), std::string::npos) << msg;
  // A board seen edge-on.
  SketchStroke edge = lineStroke(300, 400, 700, 400, DrawingBoard{{0, 0, 0}, {1, 0, 0}});
  msg = errorOf([&] { s.sketcher.apply(edge, 6); });
  EXPECT_NE(msg.find("edge-on"), std::string::npos) << msg;
  EXPECT_TRUE(s.tree == before);
  EXPECT_EQ(s.history.undoCount(), undo);
  // Two crossing strokes on the body: a patch lying on its surface.
  s.draw(lineStroke(350, 400, 650, 400), 7);
  const NodeId p = s.draw(lineStroke(500, 280, 500, 520), 8);
  ASSERT_EQ(s.tree.node(p).type, NodeType::Patch);
  const ReferenceEvaluator body(before);
  for (const auto& st : s.tree.node(p).strokes)
    for (const Vec3& x : st) EXPECT_NEAR(body.value(x), 0.5, 1e-3) << "on the body's surface";
}

TEST(Sketcher, PatchStrokeFilesRoundTripAndCheckTheBoard) {
  StrokeFile f;
  f.view = orthoView();
  f.strokes.push_back(lineStroke(300, 400, 700, 400, DrawingBoard{{0, 1, 2}, {0, 0, 1}}));
  const StrokeFile back = parseStrokeFile(writeStrokeFile(f), "again.json");
  ASSERT_EQ(back.strokes.size(), 1u);
  EXPECT_EQ(back.strokes[0].action, Action::PatchStroke);
  ASSERT_TRUE(back.strokes[0].board);
  EXPECT_EQ(*back.strokes[0].board, (DrawingBoard{{0, 1, 2}, {0, 0, 1}}));
  const std::string head = R"({"format": "blot-strokes", "version": 1, "view": {"width": 100, "height": 100},
    "strokes": [{"points": [[0, 0], [50, 50]], )";
  const std::pair<std::string, std::string> bad[] = {
      {R"("action": "contour", "board": {"point": [0, 0, 0], "normal": [0, 0, 1]}}]})", "board applies to the inflate, sweep"},
      {R"("action": "patch-stroke", "board": {"point": [0, 0, 0], "normal": [0, 0, 0]}}]})", "board.normal must be non-zero"},
      {R"("action": "patch-stroke", "board": {"point": [0, 0, 0]}}]})", "normal"},
      {R"("action": "patch-stroke", "board": {"point": [0, 0, 0], "normal": [0, 0, 1], "size": 3}}]})", "size"},
  };
  for (const auto& [tail, part] : bad) {
    const std::string m = errorOf([&] { parseStrokeFile(head + tail, "bad.json"); });
    EXPECT_NE(m.find(part), std::string::npos) << m;
  }
}

TEST(Sketcher, ANewViewKeepsThePreviousPrimitiveAndTheCurrentRelief) {
  // A resized window gives the sketcher a new view; what later strokes need stays.
  Session s(orthoView());
  const NodeId relief = s.draw(ellipseStroke(Action::ReliefBoundary, 300, 400, 150, 120));
  ASSERT_EQ(s.sketcher.currentRelief(), relief);
  View wide = orthoView();
  wide.width = 1400, wide.height = 900;
  s.sketcher.setView(wide);
  EXPECT_EQ(s.sketcher.currentRelief(), relief);
  // A soft bump in the new view lands on the same relief, and a contour stroke still adds to
  // the previous primitive.
  SketchStroke bump = ellipseStroke(Action::SoftBump, 300 * 1.4 - 60, 400 * 900 / 800.0, 40, 40);
  EXPECT_EQ(s.draw(bump, 1), relief);
  EXPECT_EQ(s.tree.node(relief).soft_bumps.size(), 1u);
  const NodeId ring = s.draw(ellipseStroke(Action::Inflate, 1000, 450, 200, 180), 2);
  s.sketcher.setView(orthoView());
  EXPECT_EQ(s.draw(ellipseStroke(Action::Contour, 1000 * 1000 / 1400.0, 450 * 800 / 900.0, 60, 50), 3), ring);
  EXPECT_EQ(s.tree.node(ring).curve.size(), 2u);
}

TEST(Sketcher, DetailStrokesGoToTheReliefUnderThemAnyReliefAndAReopenedOne) {
  Session s(orthoView());
  const NodeId left = s.draw(ellipseStroke(Action::ReliefBoundary, 300, 400, 150, 120));
  const NodeId right = s.draw(ellipseStroke(Action::ReliefBoundary, 750, 400, 150, 120), 1);
  ASSERT_NE(left, right);
  EXPECT_EQ(s.sketcher.currentRelief(), right);
  // Drawn over the left relief (not the last one made): it details the left one.
  EXPECT_EQ(s.draw(ellipseStroke(Action::SoftBump, 300, 400, 40, 40), 2), left);
  EXPECT_EQ(s.tree.node(left).soft_bumps.size(), 1u);
  EXPECT_TRUE(s.tree.node(right).soft_bumps.empty());
  EXPECT_EQ(s.sketcher.currentRelief(), left);
  // The person selects the right one.
  s.sketcher.setCurrentRelief(right);
  EXPECT_EQ(s.sketcher.currentRelief(), right);
  EXPECT_NE(errorOf([&] { s.sketcher.setCurrentRelief(999); }).find("not a relief"), std::string::npos);
  // A reopened scene: a new sketcher on the saved tree details the relief it is drawn over.
  Scene saved;
  saved.tree = s.tree;
  Tree reopened = parseScene(writeScene(saved), "again.json").tree;
  EditHistory h(reopened);
  Sketcher fresh(h, orthoView());
  EXPECT_EQ(fresh.currentRelief(), kNoNode);
  EXPECT_EQ(fresh.apply(ellipseStroke(Action::HardBump, 750, 400, 50, 40), 3).primitive, right);
  EXPECT_EQ(reopened.node(right).hard_bumps.size(), 1u);
}

TEST(Sketcher, PrimitivesAndReliefsDrawnOnABoardTakeItsPlane) {
  Session s(orthoView());
  // A board tilted 40 degrees about the vertical, through (0.3, 0, -0.5).
  const double a = 40 * kPi / 180;
  const DrawingBoard board{{0.3, 0, -0.5}, {std::sin(a), 0, std::cos(a)}};
  for (Action act : {Action::Inflate, Action::ReliefBoundary, Action::Revolve}) {
    SketchStroke st = ellipseStroke(act, 500, 400, 120, 90);
    st.board = board;
    const NodeId id = s.draw(st, 1);
    const Node& n = s.tree.node(id);
    const Vec3 ex = normalize(n.plane_x), ey = normalize(n.plane_y - ex * dot(n.plane_y, ex));
    // The primitive's plane is the board's, its normal towards the viewer.
    EXPECT_NEAR(dot(cross(ex, ey), board.normal), 1, 1e-9) << actionName(act);
    EXPECT_NEAR(dot(n.center - board.point, board.normal), 0, 1e-9) << actionName(act);
    s.history.undo();
  }
  // Edge-on, the board is refused.
  SketchStroke edge = ellipseStroke(Action::Inflate, 500, 400, 120, 90);
  edge.board = DrawingBoard{{0, 0, 0}, {1, 0, 0}};
  EXPECT_NE(errorOf([&] { s.sketcher.apply(edge, 2); }).find("edge-on"), std::string::npos);
}

TEST(Sketcher, SymmetricStrokesMakeTheirMirrorImage) {
  Session s(orthoView());
  const DrawingBoard plane{{0, 0, 0}, {1, 0, 0}};
  // A body across the plane, then an ear blended on to one side: both ears, and the body
  // stays as drawn (its mirror image united with it).
  SketchStroke body = ellipseStroke(Action::Inflate, 500, 450, 200, 150);
  body.mirror = plane;
  const NodeId b = s.draw(body);
  SketchStroke ear = ellipseStroke(Action::Blend, 620, 280, 40, 70);
  ear.mirror = plane;
  const NodeId e = s.draw(ear, 1);
  EXPECT_EQ(s.tree.node(s.tree.parentOf(e)).type, NodeType::Mirror);
  EXPECT_EQ(s.tree.node(s.tree.parentOf(b)).type, NodeType::Mirror);
  ReferenceEvaluator ev(s.tree);
  // The ear's centre (its plane's origin) and its mirror image (x -> -x) are both inside.
  const Vec3 c = s.tree.node(e).center;
  EXPECT_GT(ev.value(c), 0.5);
  EXPECT_GT(ev.value({-c.x, c.y, c.z}), 0.5);
  for (double x = -1.5; x <= 1.5; x += 0.1)
    for (double y = -1; y <= 1.5; y += 0.1) ASSERT_NEAR(ev.value({x, y, 0.1}), ev.value({-x, y, 0.1}), 1e-9);
  // A contour stroke still adds to the mirrored primitive in its plane.
  EXPECT_EQ(s.draw(ellipseStroke(Action::Contour, 620, 280, 12, 20), 2), e);
  // One undo step each.
  EXPECT_EQ(s.history.undoCount(), 3u);
  // The stroke file keeps the plane.
  StrokeFile f;
  f.view = orthoView();
  f.strokes.push_back(ear);
  EXPECT_EQ(*parseStrokeFile(writeStrokeFile(f), "again.json").strokes[0].mirror, plane);
}

TEST(Sketcher, ABoundaryDrawnInOpenStrokesWhoseEndsMeetIsOneClosedRegion) {
  // A disc of radius 200 px drawn as three open arcs: the first anticlockwise, the second
  // from the first's end on, the third drawn backwards from the chain's start round to its
  // other end. Only the last makes the relief, the same region as the disc in one stroke.
  auto arcStroke = [](double a0, double a1) {
    SketchStroke s;
    s.action = Action::ReliefBoundary;
    const int n = 60;
    for (int i = 0; i <= n; ++i) {
      const double a = a0 + (a1 - a0) * i / n;
      s.points.push_back({500 + 200 * std::cos(a), 400 + 200 * std::sin(a), 8.0 * i});
    }
    return s;
  };
  Session s(orthoView());
  SketchResult r1 = s.sketcher.apply(arcStroke(0, 0.7 * kPi), 0);
  EXPECT_EQ(r1.primitive, kNoNode);
  EXPECT_NE(r1.note.find("boundary piece 1"), std::string::npos) << r1.note;
  SketchResult r2 = s.sketcher.apply(arcStroke(0.7 * kPi, 1.4 * kPi), 1);
  EXPECT_EQ(r2.primitive, kNoNode);
  EXPECT_EQ(s.sketcher.openBoundaryPieces(), 2u);
  EXPECT_TRUE(s.tree.empty()) << "pieces change nothing until they close";
  EXPECT_FALSE(s.history.canUndo());
  EXPECT_TRUE(s.sketcher.continuesOpenBoundary(arcStroke(2 * kPi, 1.4 * kPi).points, orthoView().camera));
  SketchStroke last = arcStroke(2 * kPi, 1.4 * kPi);  // backwards: from the start to the end
  last.laplacian = 2;
  SketchResult r3 = s.sketcher.apply(last, 2);
  ASSERT_NE(r3.primitive, kNoNode);
  EXPECT_NE(r3.note.find("closed from 3 open strokes"), std::string::npos) << r3.note;
  EXPECT_EQ(s.sketcher.openBoundaryPieces(), 0u);
  const Node& n = s.tree.node(r3.primitive);
  EXPECT_EQ(n.type, NodeType::Relief);
  EXPECT_EQ(n.laplacian, 2) << "the options of the piece that closed it";
  ASSERT_EQ(n.curve.size(), 1u);
  // The same disc as one closed stroke: every boundary point within 1 % of the radius (1
  // world unit at 200 px per unit), and one undo step.
  for (const Vec2& p : n.curve[0]) EXPECT_NEAR(length(p), 1.0, 0.02);
  Session one(orthoView());
  const Node& m = one.tree.node(one.draw(ellipseStroke(Action::ReliefBoundary, 500, 400, 200, 200)));
  EXPECT_NEAR(ReliefSurface::of(n)->maxHeight() / 2, ReliefSurface::of(m)->maxHeight(), 0.02 * ReliefSurface::of(m)->maxHeight());
  EXPECT_EQ(s.history.undoCount(), 1u);
}

TEST(Sketcher, OpenBoundaryPiecesThatDoNotMeetStartAfreshAndAnUnclosedFileIsAnError) {
  auto line = [](Vec2 a, Vec2 b) { return openStroke(Action::ReliefBoundary, a, b); };
  Session s(orthoView());
  s.sketcher.apply(line({300, 300}, {700, 300}), 0);
  // 100 px from either end: a new boundary, said so.
  SketchResult far = s.sketcher.apply(line({300, 400}, {700, 400}), 1);
  EXPECT_NE(far.note.find("meets neither end"), std::string::npos) << far.note;
  EXPECT_EQ(s.sketcher.openBoundaryPieces(), 1u);
  // A change of view starts afresh too.
  SketchStroke turned = line({700, 400}, {700, 600});
  Camera c = orthoView().camera;
  c.eye = {0.5, 0, 6};
  turned.camera = c;
  EXPECT_NE(s.sketcher.apply(turned, 2).note.find("the view changed"), std::string::npos);
  EXPECT_EQ(s.sketcher.openBoundaryPieces(), 1u);
  // A stroke file that ends with pieces that never closed: an error, the scene unchanged.
  StrokeFile f;
  f.view = orthoView();
  f.strokes = {line({300, 300}, {700, 300}), line({700, 300}, {500, 600})};
  Scene scene;
  EXPECT_NE(errorOf([&] { playStrokes(f, scene); }).find("2 open strokes whose ends never meet"), std::string::npos);
  EXPECT_TRUE(scene.tree.empty());
  // Closed by a third: a triangle.
  f.strokes.push_back(line({500, 600}, {300, 300}));
  playStrokes(f, scene);
  EXPECT_EQ(scene.tree.node(scene.tree.root()).type, NodeType::Relief);
}

TEST(Sketcher, AnAlignCurveMovesTheSelectedBoundaryOntoTheOtherSurfaceKeepingItsDetails) {
  // Seed 000 Fig. 6 in miniature: a body (a sphere of radius 1 at the origin) and a wing (a
  // relief disc of radius 0.5 at x = 1.8, in the plane z = 0) with a gap of 0.3 between them.
  // A select-boundary stroke around the wing's inner edge, then an align stroke drawn down the
  // sphere at x = 0.9: the selected edge moves onto the sphere.
  Session s(orthoView());  // 200 px per unit, the origin at (500, 400)
  Node body = makeNode(NodeType::Point);
  body.radius = 1 / kernelIsoRadius(body.kernel);
  s.history.add(kNoNode, body);
  SketchStroke wing = ellipseStroke(Action::ReliefBoundary, 860, 400, 100, 100);
  wing.place = Placement::Origin;
  wing.laplacian = 0.6;
  const NodeId id = s.draw(wing, 1);
  SketchStroke bump = ellipseStroke(Action::HardBump, 880, 400, 30, 30);
  bump.q = 3;
  s.draw(bump, 2);
  const Node before = s.tree.node(id);
  ASSERT_NEAR(before.center.x, 1.8, 1e-3);
  ASSERT_NEAR(before.plane_x.x, 1, 1e-12);
  // The bump's rise over its rim, a profile of its shape.
  auto rise = [](const Node& n) {
    auto r = ReliefSurface::of(n);
    const Vec2 c{1.9 - n.center.x, 0};  // the bump's centre in the plane's frame
    double rim = 0;
    for (int i = 0; i < 32; ++i) rim += r->height(c + Vec2{0.22 * std::cos(i * kPi / 16), 0.22 * std::sin(i * kPi / 16)}) / 32;
    return r->height(c) - rim;
  };
  // 1. The selection: a closed stroke round the edge nearest the body (world x < 1.45).
  SketchStroke sel = ellipseStroke(Action::SelectBoundary, 760, 400, 40, 90);
  SketchResult sr = s.sketcher.apply(sel, 3);
  EXPECT_EQ(sr.primitive, id);
  const auto selection = s.sketcher.boundarySelection();
  ASSERT_TRUE(selection);
  ASSERT_GE(selection->points.size(), 5u);
  EXPECT_FALSE(s.history.undoCount() > 3) << "a selection is not an edit";
  // 2. The align curve, down the sphere's front at x = 0.9 (window x 680).
  SketchStroke al = openStroke(Action::Align, {680, 320}, {680, 480});
  SketchResult ar = s.sketcher.apply(al, 4);
  ASSERT_EQ(ar.primitive, id);
  ASSERT_TRUE(ar.detail);
  EXPECT_EQ(ar.detail->list, "align");
  EXPECT_FALSE(s.sketcher.boundarySelection()) << "the align ends the selection";
  const Node& n = s.tree.node(id);
  ASSERT_EQ(n.align.size(), 1u);
  // Every selected boundary point now lies within one grid cell of the sphere: the curve
  // points (same indices as before) that were inside the selection curve.
  auto r = ReliefSurface::of(n);
  const double cell = r->region().cellSize();
  auto insideSel = [&](Vec2 q) { return blot::blobtree::pointInPolygon(q, selection->curve); };
  ASSERT_EQ(n.curve[0].size(), before.curve[0].size());
  std::size_t checked = 0, followed = 0;
  for (std::size_t i = 0; i < n.curve[0].size(); ++i) {
    const Vec2 p = n.curve[0][i];
    if (!insideSel(before.curve[0][i])) {
      followed += !(p == before.curve[0][i]);
      continue;
    }
    const Vec3 w = n.center + normalize(n.plane_x) * p.x + normalize(n.plane_y) * p.y + Vec3{0, 0, 1} * r->height(p);
    EXPECT_LE(std::abs(length(w) - 1), cell) << "boundary point " << i << " at " << p.x << ", " << p.y;
    ++checked;
  }
  EXPECT_EQ(checked, selection->points.size());
  EXPECT_GT(followed, 2u) << "the boundary beyond the stretch follows part of the way";
  // The gap is closed: the point of the new edge nearest the body is on it.
  double nearest = INFINITY;
  for (const Vec2& p : n.curve[0]) nearest = std::min(nearest, n.center.x + p.x);
  EXPECT_LT(nearest, 0.95);
  // The bump keeps its shape to 5 %.
  EXPECT_NEAR(rise(n), rise(before), 0.05 * rise(before));
  // One undo step restores the wing.
  s.history.undo();
  EXPECT_TRUE(s.tree.node(id) == before);
}

TEST(Sketcher, AlignAndSelectStrokesThatCannotApplyAreExplained) {
  Session s(orthoView());
  EXPECT_NE(errorOf([&] { s.draw(ellipseStroke(Action::SelectBoundary, 500, 400, 50, 50)); }).find("there is no relief"),
            std::string::npos);
  const NodeId id = s.draw(ellipseStroke(Action::ReliefBoundary, 500, 400, 200, 200));
  EXPECT_NE(errorOf([&] { s.draw(openStroke(Action::Align, {300, 400}, {700, 400}), 1); }).find("no boundary is selected"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { s.draw(ellipseStroke(Action::SelectBoundary, 500, 400, 50, 50), 2); }).find("encloses none"),
            std::string::npos);
  s.draw(ellipseStroke(Action::SelectBoundary, 700, 400, 40, 60), 3);
  // Over nothing but the relief itself: no other part to align to.
  EXPECT_NE(errorOf([&] { s.draw(openStroke(Action::Align, {450, 380}, {550, 420}), 4); }).find("over no other part"),
            std::string::npos);
  EXPECT_TRUE(s.tree.node(id).align.empty());
}

TEST(Sketcher, APastedCopyOfAReliefLandsUnderThePointerAndStaysEditable) {
  Session s(orthoView());  // 200 px per unit, the origin at (500, 400)
  const NodeId id = s.draw(ellipseStroke(Action::ReliefBoundary, 400, 400, 80, 80));
  SketchStroke bump = ellipseStroke(Action::HardBump, 400, 400, 30, 30);
  bump.q = 3;
  s.draw(bump, 1);
  const Node original = s.tree.node(id);
  const std::size_t steps = s.history.undoCount();
  // Pasted at window (750, 300): over empty space, so on the view plane through the
  // original's centre, 1.75 units right and 0.5 up of it.
  const Tree clipboard = s.tree;
  const PasteResult r = pasteCopy(s.history, s.sketcher.rays(), clipboard, id, {750, 300});
  EXPECT_FALSE(r.onSurface);
  EXPECT_NEAR(r.offset.x, 1.75, 2e-3);
  EXPECT_NEAR(r.offset.y, 0.5, 2e-3);
  EXPECT_NEAR(r.offset.z, 0, 1e-6);
  EXPECT_EQ(s.history.undoCount(), steps + 1) << "one undo step";
  const Node& c = s.tree.node(r.copy);
  EXPECT_EQ(c.type, NodeType::Relief);
  EXPECT_EQ(c.hard_bumps, original.hard_bumps) << "the details come with it";
  EXPECT_EQ(c.curve, original.curve);
  EXPECT_FALSE(c.transform) << "a primitive moves its own plane, so it stays editable";
  EXPECT_NEAR(length(c.center - original.center - r.offset), 0, 1e-12);
  EXPECT_TRUE(s.tree.node(id) == original) << "the original is untouched";
  // A detail stroke drawn over the copy details the copy.
  EXPECT_EQ(s.draw(ellipseStroke(Action::SoftBump, 750, 300, 30, 30), 2), r.copy);
  EXPECT_EQ(s.tree.node(r.copy).soft_bumps.size(), 1u);
  EXPECT_TRUE(s.tree.node(id).soft_bumps.empty());
  // Pasted over the model: on its surface (the ray through the copy's centre hits it).
  const PasteResult onto = pasteCopy(s.history, s.sketcher.rays(), clipboard, id, {400, 400});
  EXPECT_TRUE(onto.onSurface);
  EXPECT_GT(onto.offset.z, 0.05) << "lifted to the surface in front";
  // An operator's copy gets the move as its transform; undo takes the paste back.
  const NodeId root = s.tree.root();
  const std::size_t before = s.tree.size();
  const PasteResult whole = pasteCopy(s.history, s.sketcher.rays(), s.tree, root, {500, 700});
  ASSERT_TRUE(s.tree.node(whole.copy).transform);
  EXPECT_NEAR(length(s.tree.node(whole.copy).transform->translate - whole.offset), 0, 1e-12);
  s.history.undo();
  EXPECT_EQ(s.tree.size(), before);
  EXPECT_NE(errorOf([&] { pasteCopy(s.history, s.sketcher.rays(), s.tree, 999, {500, 400}); }).find("not in the copied model"),
            std::string::npos);
}

TEST(Sketcher, OversketchStrokesRedrawAContourOfAMovedPartOrOneWithSkewAxes) {
  // A disc of radius 0.5 (100 px) at the origin; an oversketch from its right end round its
  // top to its left end, 40 px outside: the top half bulges out, one undo step.
  auto arcOut = [](double cx, double cy, double r) {
    SketchStroke s;
    s.action = Action::Oversketch;
    for (int i = 0; i <= 60; ++i) {
      const double a = kPi * i / 60, rr = r + 40 * std::sin(a);
      s.points.push_back({cx + rr * std::cos(a), cy - rr * std::sin(a), 8.0 * i});
    }
    return s;
  };
  for (const char* what : {"plain", "moved and turned", "skew axes"}) {
    SCOPED_TRACE(what);
    Session s(orthoView());  // 200 px per unit, the origin at (500, 400)
    const NodeId id = s.draw(ellipseStroke(Action::Inflate, 500, 400, 100, 100));
    double cx = 500, cy = 400;
    if (std::string(what) == "moved and turned") {
      Transform t;
      t.axis = {0, 0, 1}, t.angle = 30, t.translate = {0.5, 0.25, 0};
      s.history.setTransform(id, t);
      cx = 600, cy = 350;
    } else if (std::string(what) == "skew axes") {
      // y_axis saved at an angle to x_axis: the field (and the sketcher) use it made
      // perpendicular, so the plane is the same; the curve must land where it is drawn.
      s.history.setParam(id, "y_axis", Vec3{0.4, 1, 0});
    }
    const std::size_t before = s.tree.node(id).curve[0].size();
    SketchResult r = s.sketcher.apply(arcOut(cx, cy, 100), 1);
    ASSERT_EQ(r.primitive, id);
    const Node& n = s.tree.node(id);
    EXPECT_NE(n.curve[0].size(), before);
    // The top of the contour now reaches 140 px above the centre, on screen.
    const auto toWorld = localToWorld(s.tree, id);
    ASSERT_TRUE(toWorld);
    const Vec3 ex = normalize(n.plane_x), ey = normalize(n.plane_y - ex * dot(n.plane_y, ex));
    double top = 0;
    for (const Vec2& p : n.curve[0]) {
      const Vec2 q = s.sketcher.rays().project(toWorld->apply(n.center + ex * p.x + ey * p.y));
      top = std::max(top, std::hypot(q.x - cx, q.y - cy));
    }
    EXPECT_NEAR(top, 140, 3);
    s.history.undo();
    EXPECT_EQ(s.tree.node(id).curve[0].size(), before);
  }
  Session s(orthoView());
  s.draw(ellipseStroke(Action::Inflate, 500, 400, 100, 100));
  EXPECT_NE(errorOf([&] { s.draw(arcOut(900, 400, 50), 1); }).find("not on one"), std::string::npos);
}

TEST(Sketcher, SurfaceStrokesLayEachBrushAlongTheSurfaceAndPressureSetsTheRadius) {
  // A sphere of radius 1 at the origin, seen from the front; a stroke across its front from
  // x = -0.6 to 0.6 (window 380 to 620).
  auto across = [](std::optional<Brush> brush, bool pressed) {
    SketchStroke s;
    s.action = Action::Surface;
    s.brush = brush;
    for (int i = 0; i <= 60; ++i)
      s.points.push_back({380 + 4.0 * i, 400, 8.0 * i, pressed ? 0.2 + 0.6 * i / 60 : -1});
    return s;
  };
  auto session = [] {
    auto s = std::make_unique<Session>(orthoView());
    Node body = makeNode(NodeType::Point);
    body.radius = 1 / kernelIsoRadius(body.kernel);
    s->history.add(kNoNode, body);
    return s;
  };
  {
    auto s = session();
    const NodeId t = s->draw(across(std::nullopt, false));
    const Node& n = s->tree.node(t);
    ASSERT_EQ(n.type, NodeType::Polyline);
    EXPECT_EQ(s->tree.node(s->tree.parentOf(t)).type, NodeType::Blend);
    for (const Vec3& p : n.points) EXPECT_NEAR(length(p), 1, 0.01) << "the centre line lies on the sphere";
    EXPECT_TRUE(n.radii.empty());
  }
  {
    auto s = session();
    const NodeId t = s->draw(across(Brush::Tube, true));
    const Node& n = s->tree.node(t);
    ASSERT_EQ(n.radii.size(), n.points.size());
    EXPECT_LT(n.radii.front(), 0.5 * n.radius) << "light pressure: thin";
    EXPECT_GT(n.radii.back(), 1.5 * n.radius) << "firm pressure: thick";
  }
  {
    auto s = session();
    const NodeId g = s->draw(across(Brush::Groove, false));
    EXPECT_EQ(s->tree.node(s->tree.parentOf(g)).type, NodeType::Difference) << "a groove is cut in";
    auto plain = session();
    const auto t0 = blot::view::SurfaceQuery(plain->tree).cast(plain->sketcher.rays().ray(500, 400));
    const auto t1 = blot::view::SurfaceQuery(s->tree).cast(s->sketcher.rays().ray(500, 400));
    ASSERT_TRUE(t0 && t1);
    EXPECT_GT(*t1, *t0 + 0.01) << "the groove sinks the surface under the stroke";
  }
  {
    auto s = session();
    const NodeId b = s->draw(across(Brush::Beads, false));
    const Node& g = s->tree.node(b);
    EXPECT_EQ(g.type, NodeType::Union);
    ASSERT_GE(g.children.size(), 3u);
    const double r = s->tree.node(g.children[0]).radius;
    for (std::size_t i = 1; i < g.children.size(); ++i)
      EXPECT_NEAR(length(s->tree.node(g.children[i]).center - s->tree.node(g.children[i - 1]).center), 3 * r, 0.05 * r)
          << "beads every three radii";
  }
  {
    auto s = session();
    const NodeId b = s->draw(across(Brush::Ribbon, false));
    for (NodeId c : s->tree.node(b).children) {
      const Node& d = s->tree.node(c);
      ASSERT_EQ(d.type, NodeType::Disc);
      EXPECT_GT(dot(d.normal, normalize(d.center)), 0.99) << "the disc lies on the surface";
    }
  }
  auto s = session();
  SketchStroke off = across(std::nullopt, false);
  for (auto& p : off.points) p.y = 50;  // above the sphere
  EXPECT_NE(errorOf([&] { s->draw(off); }).find("mostly off it"), std::string::npos);
}

TEST(StrokeFile, PressureAndBrushesAreReadWrittenAndChecked) {
  const std::string good = R"({"format": "blot-strokes", "version": 1, "view": {"width": 800, "height": 600},
    "strokes": [{"action": "surface", "brush": "beads", "points": [[1, 2, 0, 0.25], [3, 4, 8, 1]]}]})";
  const StrokeFile f = parseStrokeFile(good, "s.json");
  ASSERT_EQ(f.strokes.size(), 1u);
  EXPECT_EQ(f.strokes[0].brush, Brush::Beads);
  EXPECT_EQ(f.strokes[0].points[0].pressure, 0.25);
  const StrokeFile back = parseStrokeFile(writeStrokeFile(f), "again.json");
  EXPECT_EQ(back.strokes[0].points[1].pressure, 1);
  EXPECT_EQ(back.strokes[0].brush, Brush::Beads);
  const std::string head = R"({"format": "blot-strokes", "version": 1, "view": {"width": 800, "height": 600}, "strokes": [)";
  for (const auto& [bad, msg] : std::vector<std::pair<std::string, std::string>>{
           {R"({"action": "surface", "points": [[1, 2, 0, 1.5], [3, 4]]}]})", "the pressure, must be in [0, 1]"},
           {R"({"action": "surface", "points": [[1, 2, 0, 1, 5], [3, 4]]}]})", "or [x, y, t_ms, pressure]"},
           {R"({"action": "surface", "brush": "spray", "points": [[1, 2], [3, 4]]}]})", "brush must be"},
           {R"({"action": "inflate", "brush": "tube", "points": [[1, 2], [3, 4]]}]})", "applies to the \"surface\" action only"}}) {
    SCOPED_TRACE(bad);
    EXPECT_NE(errorOf([&] { parseStrokeFile(head + bad, "bad.json"); }).find(msg), std::string::npos);
  }
}

TEST(Sketcher, ABlindCutGoesFromTheSurfaceIntoThePartByItsDepth) {
  // A thick slab (a sweep 2 units deep, its front at z = 1) and a cut 0.6 deep drawn over
  // it: the material is gone from the front surface to 0.6 behind it, and stays beyond.
  Session s(orthoView());  // 200 px per unit, looking down -z
  SketchStroke slab = polygonStroke(Action::Sweep, {{200, 150}, {800, 150}, {800, 650}, {200, 650}});
  slab.length = 2;
  s.draw(slab);
  SketchStroke cut = ellipseStroke(Action::Cut, 500, 400, 60, 60);
  cut.cutDepth = 0.6;
  const NodeId c = s.draw(cut, 1);
  const Node& n = s.tree.node(c);
  ASSERT_EQ(n.type, NodeType::Sweep);
  const blot::blobtree::ReferenceEvaluator ev(s.tree);
  // The slab's front surface, where the cut starts, seen along the centre ray.
  Tree plain = s.tree;
  EditHistory h(plain);
  h.remove(c);
  const double front = 6 - *blot::view::SurfaceQuery(plain).cast(s.sketcher.rays().ray(500, 400));
  EXPECT_LT(ev.value({0, 0, front - 0.3}), 0.5) << "hollow 0.3 into the part";
  EXPECT_LT(ev.value({0, 0, front - 0.5}), 0.5) << "hollow 0.5 into the part";
  EXPECT_GT(ev.value({0, 0, front - 0.9}), 0.5) << "material beyond the cut's depth";
  EXPECT_GT(ev.value({0, 0, front - 1.5}), 0.5);
  // Without cut_depth the cut goes right through.
  Session t(orthoView());
  t.draw(slab);
  t.draw(ellipseStroke(Action::Cut, 500, 400, 60, 60), 1);
  const blot::blobtree::ReferenceEvaluator through(t.tree);
  EXPECT_LT(through.value({0, 0, front - 1.5}), 0.5);
}

TEST(Sketcher, AnAxisStrokeTurnsTheRevolutionsProfileAboutTheLineDrawn) {
  // A circle of radius 0.3 at the origin revolved about its own vertical (a ball); then an
  // axis drawn at x = -1 (window x 300, bottom to top): the same profile turned about that
  // line is a ring of radius 1 round it.
  Session s(orthoView());  // 200 px per unit, the origin at (500, 400)
  const NodeId id = s.draw(ellipseStroke(Action::Revolve, 500, 400, 60, 60));
  SketchStroke axis = openStroke(Action::Axis, {300, 600}, {300, 200});
  SketchResult r = s.sketcher.apply(axis, 1);
  ASSERT_EQ(r.primitive, id);
  EXPECT_NE(r.note.find("a ring"), std::string::npos) << r.note;
  const blot::blobtree::ReferenceEvaluator ev(s.tree);
  EXPECT_GT(ev.value({0, 0, 0}), 0.5) << "the profile stays where it was drawn";
  EXPECT_GT(ev.value({-2, 0, 0}), 0.5) << "and turns about the axis";
  EXPECT_GT(ev.value({-1, 0, 1}), 0.5);
  EXPECT_GT(ev.value({-1 + std::sqrt(0.5), 0.1, std::sqrt(0.5)}), 0.5);
  EXPECT_LT(ev.value({-1, 0, 0}), 0.5) << "a ring: the axis is outside it";
  EXPECT_LT(ev.value({-0.5, 0, 0}), 0.5);
  // Across the profile: a solid again, and one undo step each.
  SketchStroke across = openStroke(Action::Axis, {500, 600}, {500, 200});
  EXPECT_NE(s.sketcher.apply(across, 2).note.find("solid"), std::string::npos);
  const blot::blobtree::ReferenceEvaluator ball(s.tree);
  EXPECT_GT(ball.value({0, 0, 0.2}), 0.5);
  EXPECT_LT(ball.value({-2, 0, 0}), 0.5);
  s.history.undo();
  EXPECT_GT(blot::blobtree::ReferenceEvaluator(s.tree).value({-2, 0, 0}), 0.5);
  // With no revolution to turn: an error that says so.
  Session t(orthoView());
  t.draw(ellipseStroke(Action::Inflate, 500, 400, 60, 60));
  EXPECT_NE(errorOf([&] { t.draw(openStroke(Action::Axis, {300, 600}, {300, 200}), 1); }).find("draw a revolve stroke first"),
            std::string::npos);
}

TEST(Gestures, TapsScribblesAndTheEraseActionTheyLeadTo) {
  EXPECT_TRUE(isTap({{500, 400, 0}, {502, 401, 100}}));
  EXPECT_FALSE(isTap({{500, 400, 0}, {520, 401, 100}})) << "moved too far";
  EXPECT_FALSE(isTap({{500, 400, 0}, {501, 400, 400}})) << "held too long";
  // A back-and-forth scribble, and a circle that is not one.
  std::vector<StrokeSample> scribble;
  for (int i = 0; i <= 120; ++i) {
    const double u = i / 20.0;  // six strokes of 120 px back and forth
    const double x = (int(u) % 2 == 0) ? 440 + 120 * (u - int(u)) : 560 - 120 * (u - int(u));
    scribble.push_back({x, 380 + 6.0 * u, 8.0 * i});
  }
  EXPECT_GE(countReversals(scribble), 4);
  EXPECT_TRUE(isScribble(scribble));
  SketchStroke circle = ellipseStroke(Action::Inflate, 500, 400, 80, 80);
  EXPECT_EQ(countReversals(circle.points), 0);
  EXPECT_FALSE(isScribble(circle.points));
  // The erase action: a scribble over the second of two parts removes it, one undo step.
  Session s(orthoView());
  s.draw(ellipseStroke(Action::Inflate, 300, 400, 60, 60));
  const NodeId b = s.draw(ellipseStroke(Action::Inflate, 500, 400, 60, 60), 1);
  SketchStroke e;
  e.action = Action::Erase;
  e.points = scribble;
  const SketchResult r = s.sketcher.apply(e, 2);
  EXPECT_FALSE(s.tree.contains(b));
  EXPECT_NE(r.note.find("erased"), std::string::npos);
  s.history.undo();
  EXPECT_TRUE(s.tree.contains(b));
  SketchStroke nothing = e;
  for (auto& p : nothing.points) p.y -= 300;  // over empty space
  EXPECT_NE(errorOf([&] { s.sketcher.apply(nothing, 3); }).find("no part lies under"), std::string::npos);
}
