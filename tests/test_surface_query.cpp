// What is under the pen (view/surface_query.h): the one ray cast finds the first crossing of
// the surface, does not step over thin parts, agrees with the renderer's exact picking and
// with dense sampling, and the part and primitive at a point agree with each other.
#include <gtest/gtest.h>

#include <cmath>

#include "blot/blobtree/eval_reference.h"
#include "blot/blobtree/scene.h"
#include "blot/render/renderer.h"
#include "blot/sketch/sketcher.h"
#include "blot/view/surface_query.h"

using namespace blot::blobtree;
using blot::view::Ray;
using blot::view::SurfaceQuery;
using blot::view::TraceHit;
using blot::view::ViewRays;

namespace {

// The dog of the bundled strokes, sketched.
const blot::sketch::StrokeFile& dogStrokes() {
  static blot::sketch::StrokeFile f =
      blot::sketch::loadStrokeFile(std::string(BLOT_SOURCE_DIR) + "/scenes/strokes/dog.json");
  return f;
}
const Scene& dog() {
  static Scene s = [] {
    Scene out;
    blot::sketch::playStrokes(dogStrokes(), out);
    return out;
  }();
  return s;
}

// Rays through a grid of pixels of the strokes' window.
std::vector<Ray> gridRays(const ViewRays& rays, int step) {
  std::vector<Ray> out;
  for (int y = 0; y < rays.view().height; y += step)
    for (int x = 0; x < rays.view().width; x += step) out.push_back(rays.ray(x + 0.5, y + 0.5));
  return out;
}

}  // namespace

// Each hit is on the surface (the reference field is 0.5 there, within the bisection's
// tolerance) and is the first crossing: 4000 samples before it along the ray are all below 0.5
// (apart from the last one or two, at the hit itself). Rays that miss have no sample at 0.5.
TEST(SurfaceQuery, FindsTheFirstCrossingAlongEachRay) {
  const Tree& t = dog().tree;
  const ViewRays rays(dogStrokes().view);
  const std::vector<Ray> r = gridRays(rays, 40);
  const std::vector<TraceHit> hits = SurfaceQuery(t).cast(r);
  ReferenceEvaluator ref(t);
  const Box3 b = t.worldBounds();
  int hitCount = 0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    double t0 = 0, t1 = INFINITY;
    const bool meets = clipRayToBox(r[i].origin, r[i].dir, b, t0, t1);
    if (hits[i].hit) {
      ++hitCount;
      ASSERT_TRUE(meets);
      EXPECT_NEAR(ref.value(hits[i].point), 0.5, 2e-4) << "ray " << i;
      for (int k = 0; k < 4000; ++k) {
        const double s = t0 + (hits[i].t - t0) * k / 4000.0;
        if (hits[i].t - s < 1e-4) break;
        ASSERT_LT(ref.value(r[i].at(s)), 0.5) << "ray " << i << " crosses before its hit, at " << s;
      }
    } else if (meets) {
      for (int k = 0; k <= 4000; ++k) ASSERT_LT(ref.value(r[i].at(t0 + (t1 - t0) * k / 4000.0)), 0.5) << "ray " << i;
    }
  }
  EXPECT_GT(hitCount, 40);
  EXPECT_LT(hitCount, int(r.size()));
}

// A plate far thinner than a 256th of the scene's box (which a fixed-step march of 256 samples
// steps over) is found, at its face.
TEST(SurfaceQuery, DoesNotStepOverThinParts) {
  Tree t;
  Node big = makeNode(NodeType::Point);
  big.id = t.allocateId();
  big.center = {-3, 0, 0}, big.radius = 1;
  Node disc = makeNode(NodeType::Disc);
  disc.id = t.allocateId();
  disc.center = {3, 0, 0}, disc.normal = {0, 0, 1}, disc.disc_radius = 1, disc.radius = 0.004;
  Node u = makeNode(NodeType::Union);
  u.id = t.allocateId();
  u.children = {big.id, disc.id};
  t.put(big), t.put(disc), t.put(u);
  t.setRoot(u.id);
  t.relink();
  const SurfaceQuery q(t);
  const Ray down{{3.2, 0.1, 50}, {0, 0, -1}};
  const std::optional<double> hit = q.cast(down);
  ASSERT_TRUE(hit.has_value());
  ReferenceEvaluator ref(t);
  EXPECT_NEAR(ref.value(down.at(*hit)), 0.5, 1e-3);
  EXPECT_NEAR(down.at(*hit).z, 0.004 * kernelIsoRadius(Kernel::Wyvill), 1e-4);
  EXPECT_EQ(blot::view::primitiveAt(t, down.at(*hit)), disc.id);
}

// The renderer's exact picking is this query: the same hit distance and primitive for every
// pixel of a grid over the dog; and the part at a hit is the root child holding its primitive.
TEST(SurfaceQuery, RendererPicksAndPartsAgree) {
  const Tree& t = dog().tree;
  const blot::view::View v = dogStrokes().view;
  const ViewRays rays(v);
  blot::render::RenderOptions ro;
  ro.exact = true;
  blot::render::Renderer renderer(t, ro);
  const SurfaceQuery q(t);
  int compared = 0;
  for (int y = 0; y < v.height; y += 50)
    for (int x = 0; x < v.width; x += 50) {
      const blot::render::Pick p = renderer.pick(v, x + 0.5, y + 0.5);
      const std::optional<double> d = q.cast(rays.ray(x + 0.5, y + 0.5));
      ASSERT_EQ(p.hit, d.has_value()) << x << ", " << y;
      if (!p.hit) continue;
      ++compared;
      EXPECT_NEAR(p.distance, *d, 1e-6 * (1 + *d)) << x << ", " << y;
      const Vec3 at = rays.ray(x + 0.5, y + 0.5).at(*d);
      const NodeId prim = blot::view::primitiveAt(t, at);
      EXPECT_EQ(p.primitive, prim) << x << ", " << y;
      ASSERT_NE(prim, kNoNode);
      // The part: the root itself unless the root is a union; otherwise an ancestor of prim.
      const NodeId part = blot::view::partAt(t, at);
      if (t.node(t.root()).type == NodeType::Union) {
        EXPECT_EQ(t.parentOf(part), t.root());
        NodeId a = prim;
        while (a != kNoNode && a != part) a = t.parentOf(a);
        EXPECT_EQ(a, part) << "the part holds the primitive";
      } else {
        EXPECT_EQ(part, t.root());
      }
    }
  EXPECT_GT(compared, 20);
}

// With another iso-value the query finds that level set: a point primitive's iso-sphere of
// value k lies where the Wyvill kernel is k.
TEST(SurfaceQuery, FindsTheLevelSetItIsAskedFor) {
  Tree t;
  Node p = makeNode(NodeType::Point);
  p.id = t.allocateId();
  p.radius = 2;
  t.put(p);
  t.setRoot(p.id);
  for (double iso : {0.2, 0.5, 0.8}) {
    const SurfaceQuery q(t, iso);
    const std::optional<double> d = q.cast(Ray{{0, 0, 10}, {0, 0, -1}});
    ASSERT_TRUE(d.has_value()) << iso;
    // (1 - r^2 / R^2)^3 = iso.
    const double r = 2 * std::sqrt(1 - std::cbrt(iso));
    EXPECT_NEAR(10 - *d, r, 1e-5) << iso;
  }
}
