// The shared formulas: inverse warps against forward maps written independently here,
// Jacobians against differences, and conservative forward boxes.
#include <gtest/gtest.h>

#include <numbers>

#include "field_math.h"
#include "tree_gen.h"

using namespace blot::blobtree;
using namespace blot::blobtree::detail;
using blot::test::TreeGen;

namespace {

// Forward deformations in frame coordinates (what the user sees happen to the child).
Vec3 twistForward(double k, Vec3 p) {
  double c = std::cos(k * p.z), s = std::sin(k * p.z);
  return {c * p.x - s * p.y, s * p.x + c * p.y, p.z};
}
Vec3 taperForward(double k, Vec3 p) {
  double s = std::max(1 + k * p.z, kTaperMinScale());
  return {p.x / s, p.y / s, p.z};
}
// Barr's bend with y0 = 0 (ALGORITHMS.md §1, the forward map).
Vec3 bendForward(double k, double lo, double hi, Vec3 p) {
  double yh = std::clamp(p.y, lo, hi), th = k * yh, C = std::cos(th), S = std::sin(th);
  return {p.x, -S * (p.z - 1 / k) + C * (p.y - yh), C * (p.z - 1 / k) + 1 / k + S * (p.y - yh)};
}

using InverseFn = std::function<void(Vec3, Vec3&, double*)>;

void checkJacobian(const InverseFn& inv, Vec3 p) {
  Vec3 q;
  double J[9];
  inv(p, q, J);
  for (int c = 0; c < 3; ++c) {
    Vec3 e{0, 0, 0};
    e[c] = 1e-6;
    Vec3 qp, qm;
    inv(p + e, qp, nullptr);
    inv(p - e, qm, nullptr);
    Vec3 d = (qp - qm) / 2e-6;
    for (int r = 0; r < 3; ++r) ASSERT_NEAR(J[r * 3 + c], d[r], 1e-5 * (1 + std::abs(d[r])));
  }
}

}  // namespace

TEST(Warps, TwistInverseUndoesForward) {
  TreeGen g(11);
  for (int i = 0; i < 500; ++i) {
    double k = g.uni(-3, 3);
    Vec3 p = g.vec(2), q;
    Vec3 w = twistForward(k, p);
    twistInverse(k, w.x, w.y, w.z, q.x, q.y, q.z, (double*)nullptr);
    ASSERT_LT(length(q - p), 1e-12);
    checkJacobian([&](Vec3 a, Vec3& b, double* J) { twistInverse(k, a.x, a.y, a.z, b.x, b.y, b.z, J); }, p);
  }
}

TEST(Warps, TaperInverseUndoesForward) {
  TreeGen g(12);
  for (int i = 0; i < 500; ++i) {
    double k = g.uni(-0.4, 0.4);
    Vec3 p = g.vec(2), q;
    Vec3 w = taperForward(k, p);
    taperInverse(k, w.x, w.y, w.z, q.x, q.y, q.z, (double*)nullptr);
    ASSERT_LT(length(q - p), 1e-12);
    checkJacobian([&](Vec3 a, Vec3& b, double* J) { taperInverse(k, a.x, a.y, a.z, b.x, b.y, b.z, J); }, p);
  }
}

TEST(Warps, BendInverseUndoesBarrForward) {
  // Points on the near side of the bend centre (z < 1/k) map back exactly, in the bent
  // range and in both rigid continuations. Far beyond the range the two rigid pieces of
  // Barr's map overlap (it is not injective there); the inverse must still return a
  // preimage.
  TreeGen g(13);
  int bent = 0, rigid = 0;
  for (int i = 0; i < 2000; ++i) {
    double lo = g.uni(-2, 0), hi = g.uni(0.1, 2);
    double k = g.uni(0.05, 1) * std::numbers::pi / (hi - lo);
    Vec3 p = g.vec(2.5);
    if (p.z > 0.8 / k) continue;
    Vec3 w = bendForward(k, lo, hi, p), q;
    bendInverse(k, lo, hi, w.x, w.y, w.z, q.x, q.y, q.z, (double*)nullptr);
    ASSERT_LT(length(bendForward(k, lo, hi, q) - w), 1e-9) << "k " << k << " range " << lo << " " << hi;
    bool inRange = p.y >= lo && p.y <= hi;
    bool nearRange = p.y >= lo - 0.3 && p.y <= hi + 0.3;
    if (nearRange) {
      ASSERT_LT(length(q - p), 1e-9) << "k " << k << " range " << lo << " " << hi;
    }
    if (nearRange) (inRange ? bent : rigid)++;
    checkJacobian([&](Vec3 a, Vec3& b, double* J) { bendInverse(k, lo, hi, a.x, a.y, a.z, b.x, b.y, b.z, J); }, w);
  }
  EXPECT_GT(bent, 300);
  EXPECT_GT(rigid, 100);
}

TEST(Warps, ForwardBoxesContainTheImage) {
  // Points of a child box, deformed forward, stay inside the warp's forward box.
  TreeGen g(14);
  for (int i = 0; i < 300; ++i) {
    Node n = makeNode(std::array{NodeType::Twist, NodeType::Taper, NodeType::Bend}[g.pick(3)]);
    n.axis = g.unitVec();
    n.direction = g.unitVec();
    n.rate = n.type == NodeType::Twist ? g.uni(-3, 3) : n.type == NodeType::Taper ? g.uni(-0.4, 0.4) : g.uni(-1, 1);
    n.range_lo = -1, n.range_hi = 1;
    WarpSetup w = warpSetup(n);
    Vec3 c = g.vec(1);
    Box3 child = Box3::of(c - Vec3{g.uni(0.1, 1), g.uni(0.1, 1), g.uni(0.1, 1)},
                          c + Vec3{g.uni(0.1, 1), g.uni(0.1, 1), g.uni(0.1, 1)});
    Box3 fwd = warpForwardBox(n, child);
    for (int j = 0; j < 200; ++j) {
      Vec3 p{g.uni(child.lo.x, child.hi.x), g.uni(child.lo.y, child.hi.y), g.uni(child.lo.z, child.hi.z)};
      Vec3 f{dot(w.frame.e0, p), dot(w.frame.e1, p), dot(w.frame.e2, p)};
      Vec3 m = n.type == NodeType::Twist   ? twistForward(w.k, f)
               : n.type == NodeType::Taper ? taperForward(w.k, f)
                                           : bendForward(w.k, w.lo, w.hi, f);
      Vec3 world = w.frame.e0 * m.x + w.frame.e1 * m.y + w.frame.e2 * m.z;
      ASSERT_TRUE(fwd.grown(1e-9).contains(world)) << nodeTypeName(n.type) << " case " << i;
    }
  }
}
