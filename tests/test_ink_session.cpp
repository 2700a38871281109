// Drawings kept between views (npr::InkSession): after a view change the model's stages are
// kept and the drawing has the fresh one's statistics (its creases are traced at the old
// view's pixel size, within 10 % of the new), or is the fresh one when the creases are traced
// again; after an edit the model is made again around the change, with the fresh drawing's
// statistics through a sequence of edits and view changes; a given mesh of the tree is used
// instead of meshing it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "blot/blobtree/edit.h"
#include "blot/blobtree/scene.h"
#include "blot/npr/ink.h"
#include "blot/polygonize/mesher.h"

using namespace blot::blobtree;
using namespace blot::npr;

namespace {

Scene gremlin() { return loadScene(std::string(BLOT_SOURCE_DIR) + "/scenes/gremlin.json"); }

InkOptions small() {
  InkOptions o;
  o.width = 480, o.height = 300;
  o.meshResolution = 96;
  o.particles = 800;
  return o;
}

// The camera turned about its target by `degrees` around the up axis (an orbit step).
Camera orbited(const Camera& c, double degrees) {
  Camera o = c;
  const double a = degrees * std::numbers::pi / 180, ca = std::cos(a), sa = std::sin(a);
  const Vec3 up = normalize(c.up), d = c.eye - c.target;
  // Rodrigues' rotation of d about up.
  o.eye = c.target + d * ca + cross(up, d) * sa + up * (dot(up, d) * (1 - ca));
  return o;
}

// The strokes of a kind (or of every other kind), in a fixed order: the plotting order of a
// drawing depends on all its strokes, creases included.
std::vector<Stroke> ofKind(const InkDrawing& d, const std::string& kind, bool is) {
  std::vector<Stroke> out;
  for (const Stroke& s : d.strokes)
    if ((s.kind == kind) == is) out.push_back(s);
  std::sort(out.begin(), out.end(), [](const Stroke& a, const Stroke& b) {
    if (a.kind != b.kind) return a.kind < b.kind;
    if (a.points.size() != b.points.size()) return a.points.size() < b.points.size();
    for (std::size_t k = 0; k < a.points.size(); ++k) {
      if (a.points[k].x != b.points[k].x) return a.points[k].x < b.points[k].x;
      if (a.points[k].y != b.points[k].y) return a.points[k].y < b.points[k].y;
    }
    return false;
  });
  return out;
}

// Total screen length of strokes.
double inkLength(const std::vector<Stroke>& strokes) {
  double L = 0;
  for (const Stroke& s : strokes)
    for (std::size_t k = 1; k < s.points.size(); ++k) L += std::hypot(s.points[k].x - s.points[k - 1].x, s.points[k].y - s.points[k - 1].y);
  return L;
}

bool sameStrokes(const std::vector<Stroke>& a, const std::vector<Stroke>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].kind != b[i].kind || a[i].points.size() != b[i].points.size() || a[i].closed != b[i].closed) return false;
    else
      for (std::size_t k = 0; k < a[i].points.size(); ++k)
        if (a[i].points[k].x != b[i].points[k].x || a[i].points[k].y != b[i].points[k].y) return false;
  return true;
}

}  // namespace

TEST(InkSession, AViewChangeKeepsTheModelAndMatchesAFreshDrawing) {
  Scene s = gremlin();
  const InkOptions o = small();
  InkSession session;
  const InkDrawing first = session.draw(s, o);
  EXPECT_FALSE(session.keptModel());
  EXPECT_TRUE(sameStrokes(first.strokes, drawInk(s, o).strokes)) << "the first drawing is drawInk's";
  // An orbit step: the model's stages are kept, and the drawing has the fresh drawing's
  // statistics (the creases are the old view's, which can change how strokes are joined for
  // plotting): per kind of stroke, as many and as long within 10 %.
  s.camera = orbited(s.camera, 4);
  const InkDrawing turned = session.draw(s, o);
  EXPECT_TRUE(session.keptModel());
  EXPECT_TRUE(session.keptCreases());
  const InkDrawing fresh = drawInk(s, o);
  for (const char* k : {"silhouette", "crease", "hatch"}) {
    const std::vector<Stroke> a = ofKind(turned, k, true), b = ofKind(fresh, k, true);
    EXPECT_NEAR(double(a.size()), double(b.size()), 0.1 * double(b.size()) + 1) << k;
    EXPECT_NEAR(inkLength(a), inkLength(b), 0.1 * inkLength(b)) << k;
  }
  EXPECT_EQ(turned.stats.particleCount, fresh.stats.particleCount);
  EXPECT_EQ(turned.stats.meshSeconds, 0.0);
  EXPECT_EQ(turned.stats.particleSeconds, 0.0);
  // A zoom by half: the creases are traced again at the new pixel size.
  s.camera.eye = s.camera.target + (s.camera.eye - s.camera.target) * 0.5;
  const InkDrawing zoomed = session.draw(s, o);
  EXPECT_TRUE(session.keptModel());
  EXPECT_FALSE(session.keptCreases());
  EXPECT_TRUE(sameStrokes(zoomed.strokes, drawInk(s, o).strokes)) << "creases traced again: the fresh drawing";
}

// The fraction of the length of `a`'s strokes that lies within `px` pixels of one of `b`'s
// (sampled every pixel, against every segment of b).
double coverage(const std::vector<Stroke>& a, const std::vector<Stroke>& b, double px) {
  auto distToSegment = [](const Vec2& p, const Vec2& u, const Vec2& v) {
    const Vec2 d = v - u;
    const double l2 = d.x * d.x + d.y * d.y;
    const double t = l2 > 0 ? std::clamp(((p.x - u.x) * d.x + (p.y - u.y) * d.y) / l2, 0.0, 1.0) : 0.0;
    return std::hypot(p.x - (u.x + d.x * t), p.y - (u.y + d.y * t));
  };
  double total = 0, near = 0;
  for (const Stroke& s : a)
    for (std::size_t k = 1; k < s.points.size(); ++k) {
      const Vec2 u = s.points[k - 1], v = s.points[k];
      const double len = std::hypot(v.x - u.x, v.y - u.y);
      const int n = std::max(1, int(std::ceil(len)));
      for (int q = 0; q < n; ++q) {
        const Vec2 p = u + (v - u) * ((q + 0.5) / n);
        bool hit = false;
        for (const Stroke& t : b)
          for (std::size_t m = 1; m < t.points.size() && !hit; ++m) hit = distToSegment(p, t.points[m - 1], t.points[m]) <= px;
        total += len / n, near += hit ? len / n : 0;
      }
    }
  return total > 0 ? near / total : 1;
}

// The statistics a preview must share with a fresh drawing: the silhouettes cover each other
// (90 % of each within 2 px of the other), as many particles within 10 %, and as much ink in
// creases and hatching within 20 % (two fresh drawings with different particle seeds differ
// by up to 13 % in these at this size: which creases and hatches a sampling finds varies).
void expectLikeFresh(const InkDrawing& d, const InkDrawing& fresh, const std::string& what) {
  const std::vector<Stroke> a = ofKind(d, "silhouette", true), b = ofKind(fresh, "silhouette", true);
  EXPECT_GE(coverage(a, b, 2), 0.9) << what << ": the preview's silhouettes where the fresh drawing has none";
  EXPECT_GE(coverage(b, a, 2), 0.9) << what << ": the fresh drawing's silhouettes missing from the preview";
  for (const char* k : {"crease", "hatch"}) {
    const double x = inkLength(ofKind(d, k, true)), y = inkLength(ofKind(fresh, k, true));
    EXPECT_NEAR(x, y, 0.2 * y) << what << " " << k;
  }
  EXPECT_NEAR(double(d.stats.particleCount), double(fresh.stats.particleCount), 0.1 * double(fresh.stats.particleCount))
      << what;
}

// After moving a part the model is made again, keeping the particles and creases away from
// the change; a sequence of edits and view changes keeps the fresh drawing's statistics.
TEST(InkSession, EditsAndViewChangesKeepAFreshDrawingsStatistics) {
  Scene s = gremlin();
  InkOptions o = small();
  o.width = 1280, o.height = 800, o.particles = 2000;  // the modeler's window
  InkSession session;
  session.draw(s, o);
  EditHistory h(s.tree);
  NodeId chest = kNoNode, claw = kNoNode;
  for (NodeId id : s.tree.subtree(s.tree.root())) {
    if (s.tree.node(id).name == "chest") chest = id;
    if (s.tree.node(id).type == NodeType::Point) claw = id;
  }
  ASSERT_NE(chest, kNoNode);
  for (int step = 0; step < 6; ++step) {
    const std::string what = "step " + std::to_string(step);
    if (step % 2 == 0) {
      // Move a part, as the canvas handle does.
      const NodeId part = step == 2 ? chest : claw;
      Transform t = s.tree.node(part).transform.value_or(Transform{});
      t.translate.x += step == 4 ? -0.05 : 0.05;
      h.setTransform(part, t);
    } else {
      s.camera = orbited(s.camera, 5);
    }
    const InkDrawing d = session.draw(s, o);
    EXPECT_EQ(session.keptModel(), step % 2 == 1) << what;
    const InkDrawing f = drawInk(s, o);
    expectLikeFresh(d, f, what);
  }
  // Other options of the model's stages make it afresh: the fresh drawing exactly.
  InkOptions more = o;
  more.particles = 900;
  const InkDrawing d = session.draw(s, more);
  EXPECT_FALSE(session.keptModel());
  EXPECT_TRUE(sameStrokes(d.strokes, drawInk(s, more).strokes));
}

// With the tree's own mesh given, the drawing is the one that meshes it at that resolution.
TEST(InkSession, AGivenMeshIsUsedForVisibility) {
  Scene s = gremlin();
  const InkOptions o = small();
  blot::polygonize::MeshOptions mo;
  mo.resolution = o.meshResolution;
  auto mesh = std::make_shared<const blot::polygonize::Mesh>(blot::polygonize::polygonize(s.tree, mo));
  InkSession session;
  const InkDrawing given = session.draw(s, o, mesh);
  EXPECT_TRUE(sameStrokes(given.strokes, drawInk(s, o).strokes));
  session.draw(s, o, mesh);
  EXPECT_TRUE(session.keptModel());
}
