// Formulas shared by the reference evaluator and the compiled program, templated on the
// scalar type so that both evaluate the same expressions: kernels on squared distances,
// skeleton distances, the bounded blend and the inverse warps with their Jacobians
// (ALGORITHMS.md §1).
#pragma once

#include <algorithm>
#include <cmath>

#include "blot/blobtree/math.h"
#include "blot/blobtree/node.h"

namespace blot::blobtree::detail {

// ---- Kernels ------------------------------------------------------------------------------
// Evaluated on t2 = (d/R)^2 so that point and segment skeletons need no square root.
// Returns g and writes dg/d(t2).

// Wyvill: g = (1 - t^2)^3 for t < 1.
template <class T>
inline T wyvillKernel(T t2, T& dg_dt2) {
  T w = std::max(T(0), T(1) - t2);
  dg_dt2 = T(-3) * w * w;
  return w * w * w;
}

// Soft objects (Wyvill, McPheeters & Wyvill 1986): 1 - 4/9 t^6 + 17/9 t^4 - 22/9 t^2.
template <class T>
inline T softKernel(T t2, T& dg_dt2) {
  T s = std::min(t2, T(1));
  T inside = t2 < T(1) ? T(1) : T(0);
  dg_dt2 = inside * (T(-4.0 / 3.0) * s * s + T(34.0 / 9.0) * s - T(22.0 / 9.0));
  T g = T(1) + s * (T(-22.0 / 9.0) + s * (T(17.0 / 9.0) + s * T(-4.0 / 9.0)));
  g = g > T(0) ? g : T(0);  // the polynomial's root at t = 1 rounds to slightly below 0
  return inside * g;
}

template <class T>
inline T kernel(Kernel k, T t2, T& dg_dt2) {
  return k == Kernel::Wyvill ? wyvillKernel(t2, dg_dt2) : softKernel(t2, dg_dt2);
}

// ---- Bounded blend (Barthe et al. 2003; ALGORITHMS.md §1) -----------------------------------
// With k = tan(theta): inside the wedge f2 > k f1 and f1 > k f2 the result is the root C of
// (2k^2 - (k-1)^2) C^2 - 2k (f1+f2) C + (f1^2+f2^2) = 0 that equals max(f1, f2) on the wedge
// edges, written in the cancellation-free form C = q / (k s + sqrt(k^2 s^2 - a q)).
// Elsewhere C = max(f1, f2). The result is G1 across the wedge edges; it is clamped to 1.
template <class T>
inline T boundedBlend(T k, T f1, T f2, T& dc_df1, T& dc_df2) {
  T c;
  if (f2 > k * f1 && f1 > k * f2) {
    T a = T(2) * k * k - (k - T(1)) * (k - T(1));
    T s = f1 + f2, q = f1 * f1 + f2 * f2;
    T disc = std::max(T(0), k * k * s * s - a * q);
    T root = std::sqrt(disc);
    c = q / (k * s + root);
    // Implicit differentiation: dC/dfi = (fi - k C) / sqrt(disc).
    if (root > T(0)) {
      dc_df1 = (f1 - k * c) / root;
      dc_df2 = (f2 - k * c) / root;
    } else {
      dc_df1 = dc_df2 = T(0.5);
    }
  } else if (f1 >= f2) {
    c = f1, dc_df1 = T(1), dc_df2 = T(0);
  } else {
    c = f2, dc_df1 = T(0), dc_df2 = T(1);
  }
  if (c >= T(1)) c = T(1), dc_df1 = dc_df2 = T(0);
  return c;
}

// ---- Warps --------------------------------------------------------------------------------
// A warp node evaluates its child at w(p), where w is the inverse of the deformation it
// shows (ALGORITHMS.md, "Inverse warps"). Each warp works in an orthonormal frame (e0, e1, e2)
// of its node's local space; J is the 3x3 Jacobian dw/dp in frame coordinates, row-major.

struct WarpFrame {
  Vec3 e0, e1, e2;  // rows of the frame rotation
};

inline double kTaperMinScale() { return 0.05; }

// Twist about e2 by rate k rad/unit: the child is seen rotated by -k * p2. Trig is the type
// the sine and cosine are computed in (the compiled program uses float: they dominate the
// cost of a warp, and float's 1e-7 is far inside its tolerance).
template <class T, class Trig = T>
inline void twistInverse(T k, T p0, T p1, T p2, T& q0, T& q1, T& q2, T* J) {
  Trig th = Trig(k * p2);
  T c = T(std::cos(th)), s = T(std::sin(th));
  q0 = c * p0 + s * p1;
  q1 = -s * p0 + c * p1;
  q2 = p2;
  if (J) {
    J[0] = c, J[1] = s, J[2] = k * q1;
    J[3] = -s, J[4] = c, J[5] = -k * q0;
    J[6] = 0, J[7] = 0, J[8] = 1;
  }
}

// Taper along e2: q = (p0 s, p1 s, p2) with s = max(1 + k p2, smin); the child appears
// scaled by 1/s at height p2.
template <class T>
inline void taperInverse(T k, T p0, T p1, T p2, T& q0, T& q1, T& q2, T* J) {
  T raw = T(1) + k * p2;
  T smin = T(kTaperMinScale());
  T s = std::max(raw, smin);
  T ds = raw > smin ? k : T(0);
  q0 = p0 * s;
  q1 = p1 * s;
  q2 = p2;
  if (J) {
    J[0] = s, J[1] = 0, J[2] = p0 * ds;
    J[3] = 0, J[4] = s, J[5] = p1 * ds;
    J[6] = 0, J[7] = 0, J[8] = 1;
  }
}

// Inverse of Barr's bend (1984) of the e1 axis towards e2 with curvature k > 0 over
// e1 in [lo, hi], fixed at the origin (y0 = 0). Frame coordinates are (x, y, z) = (p0, p1, p2).
// Forward map for lo <= y <= hi: the point (y, z) goes to angle theta = k y on the circle of
// radius 1/k - z about (0, 1/k); beyond the range the map continues rigidly. The inverse picks
// the region by the two half-planes through the end rays, then inverts that piece.
// The per-node constants of a bend: its end angles' sines and cosines.
template <class T>
struct BendConsts {
  T k = 1, lo = 0, hi = 0, invk = 1, cmax = 1, smax = 0, cmin = 1, smin = 0;
  BendConsts() = default;
  BendConsts(T k_, T lo_, T hi_)
      : k(k_), lo(lo_), hi(hi_), invk(T(1) / k_), cmax(std::cos(k_ * hi_)), smax(std::sin(k_ * hi_)),
        cmin(std::cos(k_ * lo_)), smin(std::sin(k_ * lo_)) {}
};

template <class T, class Trig = T>
inline void bendInverse(const BendConsts<T>& b, T p0, T p1, T p2, T& q0, T& q1, T& q2, T* J) {
  const T k = b.k, lo = b.lo, hi = b.hi, invk = b.invk;
  const T cmax = b.cmax, smax = b.smax, cmin = b.cmin, smin = b.smin;
  T dY = p1, dZ = p2 - invk;
  T upper = dY * cmax + dZ * smax;  // distance past the upper end, in its rigid frame
  T lower = dY * cmin + dZ * smin;  // distance before the lower end (negative = before)
  // A rigid piece owns a point only on the near side of the bend centre (child z < 1/k);
  // there the three pieces do not overlap for bends of up to half a turn. Points on the far
  // side (where Barr's map folds) go to whichever rigid piece they are past.
  bool upOK = upper > T(0) && -dY * smax + dZ * cmax <= T(0);
  bool loOK = lower < T(0) && -dY * smin + dZ * cmin <= T(0);
  bool inWedge = !(upper > T(0)) && !(lower < T(0));
  bool useUpper = upOK || (!loOK && !inWedge && upper > T(0));
  bool useLower = !useUpper && (loOK || (!inWedge && lower < T(0)));
  q0 = p0;
  if (useUpper) {
    q1 = hi + upper;
    q2 = invk - dY * smax + dZ * cmax;
    if (J) J[3] = 0, J[4] = cmax, J[5] = smax, J[6] = 0, J[7] = -smax, J[8] = cmax;
  } else if (useLower) {
    q1 = lo + lower;
    q2 = invk - dY * smin + dZ * cmin;
    if (J) J[3] = 0, J[4] = cmin, J[5] = smin, J[6] = 0, J[7] = -smin, J[8] = cmin;
  } else {
    T rho2 = std::max(dY * dY + dZ * dZ, T(1e-24));
    T rho = std::sqrt(rho2);
    q1 = T(std::atan2(Trig(dY), Trig(-dZ))) * invk;
    q2 = invk - rho;
    if (J) {
      J[3] = 0, J[4] = -dZ / (k * rho2), J[5] = dY / (k * rho2);
      J[6] = 0, J[7] = -dY / rho, J[8] = -dZ / rho;
    }
  }
  if (J) J[0] = 1, J[1] = 0, J[2] = 0;
}

template <class T>
inline void bendInverse(T k, T lo, T hi, T p0, T p1, T p2, T& q0, T& q1, T& q2, T* J) {
  bendInverse(BendConsts<T>(k, lo, hi), p0, p1, p2, q0, q1, q2, J);
}

// ---- Boxes through warps (conservative forward images of a child's box) -------------------

// The child's box expressed as a box in frame coordinates (conservative).
Box3 toFrame(const WarpFrame& f, const Box3& b);
// The world box of a box given in frame coordinates (exact for the box).
Box3 fromFrame(const WarpFrame& f, const Box3& fb);

Box3 twistForwardBox(const WarpFrame& f, double k, const Box3& child);
Box3 taperForwardBox(const WarpFrame& f, double k, const Box3& child);
Box3 bendForwardBox(const WarpFrame& f, double k, double lo, double hi, const Box3& child);

// sup |J_w| over the points whose field comes from the child: the warp's Lipschitz factor.
// `out`, when given, is a box of the warp's output space (the warp node's local space, before
// its own transform) outside which the bound is not needed; the supremum is then taken only
// over the points in it, which for a region near the axis (twist, taper) or far from the
// bend's centre is much smaller than over all of the child.
double twistLipschitzFactor(const WarpFrame& f, double k, const Box3& child, const Box3* out = nullptr);
double taperLipschitzFactor(const WarpFrame& f, double k, const Box3& child, const Box3* out = nullptr);
double bendLipschitzFactor(const WarpFrame& f, double k, const Box3& child, const Box3* out = nullptr);

// The frame of a warp node, with its rate sign normalised for bend (k > 0) and false when the
// warp is the identity (|rate| tiny).
struct WarpSetup {
  WarpFrame frame;
  double k = 0, lo = 0, hi = 0;
  bool identity = true;
};
WarpSetup warpSetup(const Node& n);
// A mirror node's reflection in its plane (node-local coordinates): an isometry, its own
// inverse.
Affine mirrorMap(const Node& n);
Box3 warpForwardBox(const Node& n, const Box3& child);
double warpLipschitzFactor(const Node& n, const Box3& child, const Box3* out = nullptr);

}  // namespace blot::blobtree::detail
