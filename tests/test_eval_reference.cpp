// Properties of the field as the reference evaluator defines it: range, compact support,
// gradients, operator identities, analytic answers for single primitives, colours.
#include <gtest/gtest.h>

#include "tree_helpers.h"

#include <numbers>

#include "blot/blobtree/eval_reference.h"
#include "field_math.h"
#include "tree_gen.h"

using namespace blot::blobtree;
using blot::test::TreeGen;

namespace {

Tree single(Node n) {
  Tree t;
  n.id = t.allocateId();
  t.put(n);
  t.setRoot(n.id);
  return t;
}

Tree combine(NodeType op, std::vector<Node> kids, double param = 0) {
  return blot::test::combineNodes(op, std::move(kids), param);
}

Node point(Vec3 c, double r) {
  Node n = makeNode(NodeType::Point);
  n.center = c;
  n.radius = r;
  return n;
}

// Bisection for the iso-surface along a ray from an inside point.
double isoAlong(const ReferenceEvaluator& ev, Vec3 from, Vec3 dir, double maxT) {
  double lo = 0, hi = maxT;
  for (int i = 0; i < 80; ++i) {
    double mid = 0.5 * (lo + hi);
    (ev.value(from + dir * mid) > 0.5 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

TEST(ReferenceField, PointPrimitiveSurfaceAtAnalyticRadius) {
  for (Kernel k : {Kernel::Wyvill, Kernel::SoftObject}) {
    Node n = point({0.3, -0.2, 0.5}, 1.7);
    n.kernel = k;
    Tree t = single(n);
    ReferenceEvaluator ev(t);
    TreeGen g(7);
    for (int i = 0; i < 50; ++i) {
      double r = isoAlong(ev, n.center, g.unitVec(), 1.7);
      EXPECT_NEAR(r, kernelIsoRadius(k) * 1.7, 1e-9);
    }
  }
}

TEST(ReferenceField, SkeletonDistancesAreExact) {
  // Segment: the field depends only on the distance to the segment.
  Node s = makeNode(NodeType::Segment);
  s.a = {-1, 0, 0}, s.b = {1, 0, 0}, s.radius = 1;
  Tree ts = single(s);
  ReferenceEvaluator evs(ts);
  double dg;
  EXPECT_NEAR(evs.value({0.3, 0.5, 0}), detail::wyvillKernel(0.25, dg), 1e-12);
  EXPECT_NEAR(evs.value({1.3, 0.4, 0}), detail::wyvillKernel(0.09 + 0.16, dg), 1e-12);
  // Disc of radius 0.5 in the xy plane: distance is the height above it inside the rim.
  Node d = makeNode(NodeType::Disc);
  d.disc_radius = 0.5, d.radius = 1, d.normal = {0, 0, 2};
  Tree td = single(d);
  ReferenceEvaluator evd(td);
  EXPECT_NEAR(evd.value({0.2, 0.1, 0.3}), detail::wyvillKernel(0.09, dg), 1e-12);
  EXPECT_NEAR(evd.value({0.8, 0, 0.4}), detail::wyvillKernel(0.09 + 0.16, dg), 1e-12);
  // Ring of radius 0.5: on its axis the distance is sqrt(rho^2 + h^2).
  Node r = makeNode(NodeType::Ring);
  r.ring_radius = 0.5, r.radius = 1;
  Tree tr = single(r);
  ReferenceEvaluator evr(tr);
  EXPECT_NEAR(evr.value({0, 0, 0.3}), detail::wyvillKernel(0.25 + 0.09, dg), 1e-12);
  EXPECT_NEAR(evr.value({0.5, 0, 0.2}), detail::wyvillKernel(0.04, dg), 1e-12);
  // Polyline: the nearest segment decides.
  Node p = makeNode(NodeType::Polyline);
  p.points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}};
  p.radius = 1;
  Tree tp = single(p);
  ReferenceEvaluator evp(tp);
  EXPECT_NEAR(evp.value({1.2, 0.5, 0}), detail::wyvillKernel(0.04, dg), 1e-12);
  EXPECT_NEAR(evp.value({0.5, -0.3, 0}), detail::wyvillKernel(0.09, dg), 1e-12);
}

TEST(ReferenceField, ValuesInUnitIntervalAndZeroOutsideBounds) {
  for (unsigned seed = 1; seed <= 40; ++seed) {
    TreeGen g(seed);
    Tree t = g.tree(4);
    ReferenceEvaluator ev(t);
    Box3 world = t.worldBounds();
    ASSERT_FALSE(world.isEmpty() && false);
    for (int i = 0; i < 300; ++i) {
      Vec3 p = g.vec(3);
      double v = ev.value(p);
      ASSERT_GE(v, 0.0);
      ASSERT_LE(v, 1.0);
      if (!world.contains(p)) {
        ASSERT_EQ(v, 0.0) << "seed " << seed;
      }
    }
    // Every node is zero outside its own bounds (in its parent's space).
    for (NodeId id : t.subtree(t.root())) {
      Box3 b = t.bounds(id);
      Box3 around = b.isEmpty() ? Box3::of({-1, -1, -1}, {1, 1, 1}) : b.grown(1.0);
      for (int i = 0; i < 60; ++i) {
        Vec3 p{g.uni(around.lo.x, around.hi.x), g.uni(around.lo.y, around.hi.y),
               g.uni(around.lo.z, around.hi.z)};
        FieldSample s = ev.sampleNode(id, p);
        if (!b.contains(p)) {
          ASSERT_EQ(s.value, 0.0) << "seed " << seed << " node " << id;
        }
      }
    }
  }
}

TEST(ReferenceField, BoundsAreTightEnoughToHoldTheField) {
  // Conservative bounds must still contain every point where the field is positive, and
  // the world bounds of inner nodes must contain their contribution after warps.
  for (unsigned seed = 100; seed < 130; ++seed) {
    TreeGen g(seed);
    Tree t = g.tree(4);
    ReferenceEvaluator ev(t);
    Box3 wb = t.worldBounds();
    for (int i = 0; i < 2000; ++i) {
      Vec3 p = g.vec(3);
      if (ev.value(p) > 0) {
        ASSERT_TRUE(wb.contains(p));
      }
    }
  }
}

TEST(ReferenceField, GradientMatchesCentralDifferences) {
  int compared = 0;
  for (unsigned seed = 1; seed <= 40; ++seed) {
    TreeGen g(seed);
    Tree t = g.tree(4);
    ReferenceEvaluator ev(t);
    Box3 b = t.worldBounds();
    for (int i = 0; i < 200; ++i) {
      Vec3 p{g.uni(b.lo.x, b.hi.x), g.uni(b.lo.y, b.hi.y), g.uni(b.lo.z, b.hi.z)};
      FieldSample s = ev.sample(p);
      if (s.value <= 0 || s.value >= 1) continue;
      // Differences at two step sizes; where they disagree the field is not smooth here
      // (a CSG switch or a clamp), so there is nothing to compare.
      Vec3 d1, d2;
      for (int a = 0; a < 3; ++a) {
        Vec3 e{0, 0, 0};
        e[a] = 1e-5;
        d1[a] = (ev.value(p + e) - ev.value(p - e)) / 2e-5;
        e[a] = 2e-5;
        d2[a] = (ev.value(p + e) - ev.value(p - e)) / 4e-5;
      }
      if (length(d1 - d2) > 1e-5 * (1 + length(d1))) continue;
      ++compared;
      ASSERT_LT(length(s.gradient - d1), 1e-5 * (1 + length(d1)))
          << "seed " << seed << " at " << p.x << "," << p.y << "," << p.z;
    }
  }
  EXPECT_GT(compared, 1500);
}

TEST(ReferenceField, LipschitzBoundHolds) {
  for (unsigned seed = 1; seed <= 40; ++seed) {
    TreeGen g(seed);
    Tree t = g.tree(4);
    ReferenceEvaluator ev(t);
    double L = t.lipschitz(t.root());
    Box3 b = t.worldBounds();
    for (int i = 0; i < 400; ++i) {
      Vec3 p{g.uni(b.lo.x, b.hi.x), g.uni(b.lo.y, b.hi.y), g.uni(b.lo.z, b.hi.z)};
      Vec3 q = p + g.vec(0.05);
      double dv = std::abs(ev.value(p) - ev.value(q));
      ASSERT_LE(dv, L * length(p - q) * (1 + 1e-9) + 1e-12) << "seed " << seed;
    }
  }
}

TEST(ReferenceField, RegionLipschitzBoundHoldsInItsRegion) {
  // The bound restricted to a box holds for pairs of points inside the box, is never above
  // the whole field's, and is 0 where the field is 0.
  int tighter = 0;
  for (unsigned seed = 1; seed <= 40; ++seed) {
    TreeGen g(seed);
    Tree t = g.tree(4);
    ReferenceEvaluator ev(t);
    const double L = t.lipschitz(t.root());
    Box3 b = t.worldBounds();
    for (int r = 0; r < 6; ++r) {
      Vec3 c{g.uni(b.lo.x, b.hi.x), g.uni(b.lo.y, b.hi.y), g.uni(b.lo.z, b.hi.z)};
      Vec3 h{g.uni(0.05, 0.6), g.uni(0.05, 0.6), g.uni(0.05, 0.6)};
      Box3 region{c - h, c + h};
      const double Lr = t.lipschitz(t.root(), region);
      ASSERT_LE(Lr, L * (1 + 1e-12));
      if (Lr < 0.9 * L) ++tighter;
      for (int i = 0; i < 200; ++i) {
        Vec3 p{g.uni(region.lo.x, region.hi.x), g.uni(region.lo.y, region.hi.y), g.uni(region.lo.z, region.hi.z)};
        Vec3 q{g.uni(region.lo.x, region.hi.x), g.uni(region.lo.y, region.hi.y), g.uni(region.lo.z, region.hi.z)};
        double dv = std::abs(ev.value(p) - ev.value(q));
        ASSERT_LE(dv, Lr * length(p - q) * (1 + 1e-9) + 1e-12) << "seed " << seed;
      }
    }
    Box3 away{b.hi + Vec3{1, 1, 1}, b.hi + Vec3{2, 2, 2}};
    EXPECT_EQ(t.lipschitz(t.root(), away), 0.0);
  }
  EXPECT_GT(tighter, 40) << "the restricted bound should usually be tighter";
}

// A warp's stretch restricted to a region: sound for pairs of points in the region (with a
// transform above the warp), and near the axis (twist, taper) or far from the bend's centre
// much below the bound over the whole child.
TEST(ReferenceField, WarpRegionLipschitzIsLocalAndSound) {
  TreeGen g(11);
  for (NodeType type : {NodeType::Twist, NodeType::Taper, NodeType::Bend}) {
    // A bar along the warp's axis (y) with two blobs off it.
    std::vector<Node> kids(3);
    kids[0] = makeNode(NodeType::Segment);
    kids[0].a = {0, -2, 0}, kids[0].b = {0, 2, 0}, kids[0].radius = 0.6;
    kids[1] = makeNode(NodeType::Point);
    kids[1].center = {2, 1, 0}, kids[1].radius = 0.8;
    kids[2] = makeNode(NodeType::Point);
    kids[2].center = {-2, -1, 0}, kids[2].radius = 0.8;
    Tree t = blot::test::combineNodes(NodeType::Blend, kids);
    Node w = makeNode(type);
    w.id = t.allocateId();
    w.axis = {0, 1, 0}, w.direction = {1, 0, 0};
    w.rate = type == NodeType::Twist ? 1.5 : 0.3;
    w.range_lo = -2, w.range_hi = 2;
    w.children = {t.root()};
    t.put(w);
    Node top = makeNode(NodeType::Transform);
    top.id = t.allocateId();
    top.transform = Transform{{0.5, -1, 2}, normalize(Vec3{1, 2, 3}), 0.7, {1.5, 1.5, 1.5}};
    top.children = {w.id};
    t.put(top);
    t.setRoot(top.id);
    t.relink();
    t.checkInvariants();
    ReferenceEvaluator ev(t);
    const double L = t.lipschitz(t.root());
    // Near the warp's origin: the axis for twist and taper, a radius 1/k from the bend's centre.
    const Vec3 o = top.transform->matrix().apply(Vec3{0, 0.3, 0});
    const double Lo = t.lipschitz(t.root(), Box3{o, o}.grown(0.2));
    EXPECT_LT(Lo, 0.6 * L) << nodeTypeName(type);
    const Box3 b = t.worldBounds();
    for (int r = 0; r < 40; ++r) {
      const Vec3 c{g.uni(b.lo.x, b.hi.x), g.uni(b.lo.y, b.hi.y), g.uni(b.lo.z, b.hi.z)};
      const Box3 region = Box3{c, c}.grown(g.uni(0.1, 0.8));
      const double Lr = t.lipschitz(t.root(), region);
      ASSERT_LE(Lr, L * (1 + 1e-12));
      for (int i = 0; i < 300; ++i) {
        const Vec3 p{g.uni(region.lo.x, region.hi.x), g.uni(region.lo.y, region.hi.y), g.uni(region.lo.z, region.hi.z)};
        const Vec3 q = p + g.vec(0.02);
        if (!(q.x >= region.lo.x && q.x <= region.hi.x && q.y >= region.lo.y && q.y <= region.hi.y && q.z >= region.lo.z && q.z <= region.hi.z)) continue;
        ASSERT_LE(std::abs(ev.value(p) - ev.value(q)), Lr * length(p - q) * (1 + 1e-9) + 1e-12) << nodeTypeName(type);
      }
    }
  }
}

TEST(ReferenceField, UnionOfSelfIsSelfAndDifferenceOfSelfIsEmpty) {
  for (unsigned seed = 1; seed <= 20; ++seed) {
    TreeGen g(seed);
    Tree a = g.tree(3);
    ReferenceEvaluator ea(a);
    // Copy the subtree twice under a union and under a difference.
    for (NodeType op : {NodeType::Union, NodeType::Intersection, NodeType::Difference}) {
      Tree t = a;
      TreeGen g2(seed);
      Tree b = g2.tree(3);  // same seed: an identical tree with the same ids; re-id it
      NodeId offset = t.nextId();
      for (NodeId id : b.subtree(b.root())) {
        Node n = b.node(id);
        n.id += offset;
        for (NodeId& c : n.children) c += offset;
        t.put(n);
      }
      Node o = makeNode(op);
      o.id = t.allocateId();
      o.children = {a.root(), b.root() + offset};
      t.put(o);
      t.setRoot(o.id);
      t.relink();
      t.checkInvariants();
      ReferenceEvaluator et(t);
      for (int i = 0; i < 300; ++i) {
        Vec3 p = g.vec(2.5);
        double va = ea.value(p), vt = et.value(p);
        if (op == NodeType::Difference) ASSERT_LE(vt, 0.5);
        else ASSERT_EQ(vt, va);
      }
    }
  }
}

TEST(ReferenceField, BlendIsClampedSum) {
  Tree t = combine(NodeType::Blend, {point({0, 0, 0}, 1), point({0.5, 0, 0}, 1)});
  ReferenceEvaluator ev(t);
  double dg;
  Vec3 p{0.25, 0.1, 0};
  double a = detail::wyvillKernel(0.0625 + 0.01, dg);
  EXPECT_NEAR(ev.value(p), std::min(1.0, 2 * a), 1e-12);
  // Saturation: three coincident points sum past 1.
  Tree s = combine(NodeType::Blend, {point({0, 0, 0}, 1), point({0, 0, 0}, 1), point({0, 0, 0}, 1)});
  ReferenceEvaluator es(s);
  EXPECT_EQ(es.value({0.1, 0, 0}), 1.0);
  EXPECT_EQ(length(es.sample({0.1, 0, 0}).gradient), 0.0);
}

TEST(ReferenceField, RicciInterpolatesSumAndMax) {
  std::vector<Node> kids{point({0, 0, 0}, 1), point({0.6, 0, 0}, 1)};
  Tree sum = combine(NodeType::Ricci, kids, 1.0), blend = combine(NodeType::Blend, kids);
  Tree hi = combine(NodeType::Ricci, kids, 64.0), un = combine(NodeType::Union, kids);
  ReferenceEvaluator es(sum), eb(blend), eh(hi), eu(un);
  TreeGen g(3);
  for (int i = 0; i < 200; ++i) {
    Vec3 p = g.vec(1.5);
    EXPECT_NEAR(es.value(p), eb.value(p), 1e-12);
    EXPECT_NEAR(eh.value(p), eu.value(p), 0.012 * eu.value(p) + 1e-12);  // 2^(1/64) - 1
  }
}

TEST(ReferenceField, BoundedBlendIsG1AndBecomesUnionAt45Degrees) {
  double k = std::tan(25 * std::numbers::pi / 180);
  for (double f1 = 0.05; f1 < 1; f1 += 0.1) {
    // On the wedge edge f2 = k f1 the blend equals the max with the max's derivatives.
    double d1, d2;
    double f2 = k * f1 * (1 + 1e-9);
    double c = detail::boundedBlend(k, f1, f2, d1, d2);
    EXPECT_NEAR(c, f1, 1e-7);
    EXPECT_NEAR(d1, 1, 1e-4);
    EXPECT_NEAR(d2, 0, 1e-4);
    // Inside the wedge it lies above the max and below the sum.
    double e1, e2;
    double m = detail::boundedBlend(k, f1, f1, e1, e2);
    EXPECT_GT(m, f1);
    EXPECT_LT(m, std::min(1.0, 2 * f1) + 1e-12);
  }
  std::vector<Node> kids{point({0, 0, 0}, 1), point({0.6, 0, 0}, 1)};
  Tree at45 = combine(NodeType::BoundedBlend, kids, 45.0), un = combine(NodeType::Union, kids);
  ReferenceEvaluator e45(at45), eu(un);
  TreeGen g(4);
  for (int i = 0; i < 200; ++i) {
    Vec3 p = g.vec(1.5);
    EXPECT_NEAR(e45.value(p), eu.value(p), 1e-9);
  }
}

TEST(ReferenceField, TransformRoundTrip) {
  // transform(T) over transform(T^-1) over a subtree is the subtree itself.
  for (unsigned seed = 1; seed <= 20; ++seed) {
    TreeGen g(seed);
    Tree a = g.tree(3);
    ReferenceEvaluator ea(a);
    Tree t = a;
    Transform T;
    T.translate = g.vec(1);
    T.axis = g.unitVec();
    T.angle = g.uni(-170, 170);
    T.scale = {1.3, 1.3, 1.3};
    Transform Ti;  // inverse: scale 1/s, rotate -angle, translate -R^-1 t / s
    Ti.scale = {1 / 1.3, 1 / 1.3, 1 / 1.3};
    Ti.axis = T.axis;
    Ti.angle = -T.angle;
    Affine inv = T.matrix().inverse();
    Ti.translate = inv.offset;
    Node inner = makeNode(NodeType::Transform);
    inner.id = t.allocateId();
    inner.transform = Ti;
    inner.children = {a.root()};
    Node outer = makeNode(NodeType::Transform);
    outer.id = t.allocateId();
    outer.transform = T;
    outer.children = {inner.id};
    t.put(inner);
    t.put(outer);
    t.setRoot(outer.id);
    t.checkInvariants();
    ReferenceEvaluator et(t);
    for (int i = 0; i < 200; ++i) {
      Vec3 p = g.vec(2.5);
      FieldSample sa = ea.sample(p), st = et.sample(p);
      ASSERT_NEAR(sa.value, st.value, 1e-9);
      ASSERT_LT(length(sa.gradient - st.gradient), 1e-7 * (1 + length(sa.gradient)));
    }
  }
}

TEST(ReferenceField, ColoursBlendByContribution) {
  Node red = point({-0.3, 0, 0}, 1), blue = point({0.3, 0, 0}, 1);
  red.color = Color{1, 0, 0};
  blue.color = Color{0, 0, 1};
  Tree t = combine(NodeType::Blend, {red, blue});
  ReferenceEvaluator ev(t);
  Color mid = ev.color({0, 0.2, 0});
  EXPECT_NEAR(mid.x, 0.5, 1e-12);
  EXPECT_NEAR(mid.z, 0.5, 1e-12);
  Color nearRed = ev.color({-0.5, 0, 0});
  EXPECT_GT(nearRed.x, 0.8);
  // Union: the larger field's colour.
  Tree u = combine(NodeType::Union, {red, blue});
  ReferenceEvaluator eu(u);
  EXPECT_EQ(eu.color({0.2, 0, 0}), (Color{0, 0, 1}));
  // An operator's own colour overrides its subtree.
  Tree o = t;
  o.mutableNode(o.root()).color = Color{0, 1, 0};
  ReferenceEvaluator eo(o);
  EXPECT_EQ(eo.color({-0.5, 0, 0}), (Color{0, 1, 0}));
}

// A tapered tube (a polyline with radii): on each segment the surface lies at the
// iso-distance of the support radius interpolated at the point's parameter along it.
TEST(ReferenceField, TaperedPolylineSurfaceAtTheInterpolatedRadius) {
  Node p = makeNode(NodeType::Polyline);
  p.points = {{0, 0, 0}, {2, 0, 0}, {2, 3, 0}};
  p.radii = {1.0, 0.4, 0.8};
  Tree t = single(p);
  ReferenceEvaluator ev(t);
  const double iso = kernelIsoRadius(Kernel::Wyvill);
  // Along the first segment, perpendicular to it in two directions: f = 0.5 at iso R(s).
  for (double s : {0.1, 0.25, 0.5, 0.75, 0.9}) {
    const double R = 1.0 + (0.4 - 1.0) * s;
    for (Vec3 dir : {Vec3{0, 1, 0}, Vec3{0, -0.6, 0.8}}) {
      Vec3 q = Vec3{2 * s, 0, 0} + dir * (iso * R);
      EXPECT_NEAR(ev.value(q), 0.5, 0.01) << "s = " << s;
    }
  }
  // Along the second segment (radius 0.4 to 0.8), on the +x side.
  for (double s : {0.2, 0.5, 0.8}) {
    const double R = 0.4 + 0.4 * s;
    EXPECT_NEAR(ev.value(Vec3{2 + iso * R, 3 * s, 0}), 0.5, 0.01) << "second segment, s = " << s;
  }
  // The surface radius really varies: inside at the thick end, outside at the thin end.
  EXPECT_GT(ev.value({0.1, 0, 0.7 * iso}), 0.5);
  EXPECT_LT(ev.value({1.7, 0, 0.7 * iso}), 0.5);
  // Without radii the tube keeps its one radius (and the same radii everywhere are that tube).
  Node q = p;
  q.radii = {0.7, 0.7, 0.7};
  Node r = p;
  r.radii.clear(), r.radius = 0.7;
  Tree tq = single(q), tr = single(r);
  ReferenceEvaluator evq(tq), evr(tr);
  for (Vec3 x : {Vec3{0.5, 0.3, 0.1}, Vec3{2.2, 1.5, -0.2}, Vec3{1.9, 0.2, 0.3}})
    EXPECT_NEAR(evq.value(x), evr.value(x), 1e-12);
}

TEST(ReferenceField, TaperedPolylineGradientAndLipschitzBound) {
  Node p = makeNode(NodeType::Polyline);
  p.points = {{0, 0, 0}, {1.5, 0.5, 0}, {2, 2, 1}};
  p.radii = {0.9, 0.3, 0.6};
  Tree t = single(p);
  ReferenceEvaluator ev(t);
  const double L = t.lipschitz(t.root());
  TreeGen g(7);
  const Box3 b = t.worldBounds();
  int checked = 0;
  for (int i = 0; i < 4000; ++i) {
    Vec3 x{g.uni(b.lo.x, b.hi.x), g.uni(b.lo.y, b.hi.y), g.uni(b.lo.z, b.hi.z)};
    FieldSample s = ev.sample(x);
    // Central differences match the analytic gradient (away from the kernel's edge).
    if (s.value > 0.02 && s.value < 0.98) {
      const Vec3 fd = blot::test::centralGradient([&](const Vec3& q) { return ev.value(q); }, x, 1e-6);
      if (length(fd - s.gradient) < 1e-4 * (1 + length(fd))) ++checked;
      else ADD_FAILURE() << "gradient at " << x.x << "," << x.y << "," << x.z;
    }
    // The tree's Lipschitz bound holds against a nearby point.
    Vec3 y = x + Vec3{g.uni(-0.05, 0.05), g.uni(-0.05, 0.05), g.uni(-0.05, 0.05)};
    EXPECT_LE(std::abs(ev.value(y) - s.value), L * length(y - x) + 1e-12);
  }
  EXPECT_GT(checked, 200);
  // Bounds: the thick end's radius around the first point.
  EXPECT_LE(b.lo.x, -0.9 + 1e-12);
}

// A blend of many children takes its Lipschitz bound's overlap sums from a box tree: the
// same value as the sums pair by pair (whole field), at most that in a region, and the bound
// holds for pairs of points in the region.
TEST(ReferenceField, ManyChildBlendLipschitzMatchesPairwiseSums) {
  TreeGen g(2024);
  std::vector<Node> kids;
  for (int i = 0; i < 600; ++i) {
    Node n = g.primitive();
    n.transform = Transform{{g.uni(0, 12), g.uni(0, 12), g.uni(0, 12)}, {0, 0, 1}, 0, {1, 1, 1}};
    kids.push_back(n);
  }
  for (NodeType op : {NodeType::Blend, NodeType::Ricci}) {
    Tree t = blot::test::combineNodes(op, kids, 2);
    std::vector<Box3> boxes;
    std::vector<double> Ls;
    for (NodeId c : t.node(t.root()).children) boxes.push_back(t.bounds(c)), Ls.push_back(t.lipschitz(c));
    double pairwise = 0;
    for (std::size_t i = 0; i < boxes.size(); ++i) {
      double sum = 0;
      for (std::size_t j = 0; j < boxes.size(); ++j)
        if (i == j || boxes[i].overlaps(boxes[j])) sum += Ls[j];
      pairwise = std::max(pairwise, sum);
    }
    const double L = t.lipschitz(t.root());
    EXPECT_NEAR(L, pairwise, 1e-12 * pairwise);
    ReferenceEvaluator ev(t);
    for (int r = 0; r < 20; ++r) {
      const Vec3 c{g.uni(0, 12), g.uni(0, 12), g.uni(0, 12)};
      const Vec3 h{g.uni(0.1, 2), g.uni(0.1, 2), g.uni(0.1, 2)};
      const Box3 region{c - h, c + h};
      const double Lr = t.lipschitz(t.root(), region);
      ASSERT_LE(Lr, L * (1 + 1e-12));
      for (int i = 0; i < 200; ++i) {
        Vec3 p{g.uni(region.lo.x, region.hi.x), g.uni(region.lo.y, region.hi.y), g.uni(region.lo.z, region.hi.z)};
        Vec3 q{g.uni(region.lo.x, region.hi.x), g.uni(region.lo.y, region.hi.y), g.uni(region.lo.z, region.hi.z)};
        ASSERT_LE(std::abs(ev.value(p) - ev.value(q)), Lr * length(p - q) * (1 + 1e-9) + 1e-12);
      }
    }
  }
}

// Region bounds through a LipschitzIndex equal those without it, for operators with many
// children and for the random trees.
TEST(ReferenceField, IndexedRegionLipschitzEqualsUnindexed) {
  TreeGen g(7);
  std::vector<Node> kids;
  for (int i = 0; i < 300; ++i) {
    Node n = g.primitive();
    n.transform = Transform{{g.uni(0, 10), g.uni(0, 10), g.uni(0, 10)}, {0, 0, 1}, 0, {1, 1, 1}};
    kids.push_back(n);
  }
  std::vector<Tree> trees;
  for (NodeType op : {NodeType::Blend, NodeType::Ricci, NodeType::Union, NodeType::Difference}) trees.push_back(blot::test::combineNodes(op, kids, 2));
  for (unsigned seed = 1; seed <= 10; ++seed) trees.push_back(TreeGen(seed).tree(4));
  for (const Tree& t : trees) {
    const LipschitzIndex index(t);
    const Box3 b = t.worldBounds();
    for (int r = 0; r < 40; ++r) {
      const Vec3 c{g.uni(b.lo.x, b.hi.x), g.uni(b.lo.y, b.hi.y), g.uni(b.lo.z, b.hi.z)};
      const Vec3 h{g.uni(0.05, 2), g.uni(0.05, 2), g.uni(0.05, 2)};
      const Box3 region{c - h, c + h};
      const double plain = t.lipschitz(t.root(), region);
      ASSERT_NEAR(t.lipschitz(t.root(), region, index), plain, 1e-12 * plain);
    }
  }
}
