#include "field_math.h"

#include <numbers>

namespace blot::blobtree::detail {

namespace {

Vec3 frameCoords(const WarpFrame& f, const Vec3& p) { return {dot(f.e0, p), dot(f.e1, p), dot(f.e2, p)}; }

// Whether some phi + 2*pi*m lies in [t0, t1].
bool containsAngle(double t0, double t1, double phi) {
  const double twoPi = 2 * std::numbers::pi;
  double m = std::ceil((t0 - phi) / twoPi);
  return phi + twoPi * m <= t1;
}

// Range of sin and cos over [t0, t1].
void trigRange(double t0, double t1, double& slo, double& shi, double& clo, double& chi) {
  const double pi = std::numbers::pi;
  slo = std::min(std::sin(t0), std::sin(t1));
  shi = std::max(std::sin(t0), std::sin(t1));
  clo = std::min(std::cos(t0), std::cos(t1));
  chi = std::max(std::cos(t0), std::cos(t1));
  if (containsAngle(t0, t1, pi / 2)) shi = 1;
  if (containsAngle(t0, t1, -pi / 2)) slo = -1;
  if (containsAngle(t0, t1, 0)) chi = 1;
  if (containsAngle(t0, t1, pi)) clo = -1;
}

double maxRadial(const WarpFrame& f, const Box3& child) {
  double r2 = 0;
  for (int i = 0; i < 8; ++i) {
    Vec3 q = frameCoords(f, child.corner(i));
    r2 = std::max(r2, q.x * q.x + q.y * q.y);
  }
  return std::sqrt(r2);
}

}  // namespace

Box3 toFrame(const WarpFrame& f, const Box3& b) {
  if (b.isEmpty()) return b;
  Box3 r;
  for (int i = 0; i < 8; ++i) r.extend(frameCoords(f, b.corner(i)));
  return r;
}

Box3 fromFrame(const WarpFrame& f, const Box3& fb) {
  if (fb.isEmpty()) return fb;
  Box3 r;
  for (int i = 0; i < 8; ++i) {
    Vec3 c = fb.corner(i);
    r.extend(f.e0 * c.x + f.e1 * c.y + f.e2 * c.z);
  }
  return r;
}

Box3 twistForwardBox(const WarpFrame& f, double k, const Box3& child) {
  // A twist turns each slice about the axis by k * height. Over the child's axial extent the
  // angle stays in [k amin, k amax]; the image of the child's (frame-aligned) box is inside
  // the union of its cross-section turned by every angle in that range, whose box is the box
  // of the arcs its four corners sweep. A full turn or more gives the enclosing cylinder.
  if (child.isEmpty()) return child;
  Box3 fb = toFrame(f, child);
  double t0 = k * fb.lo.z, t1 = k * fb.hi.z;
  if (t0 > t1) std::swap(t0, t1);
  Box3 out;
  out.lo.z = fb.lo.z, out.hi.z = fb.hi.z;
  if (t1 - t0 >= 2 * std::numbers::pi) {
    double r = maxRadial(f, child);
    out.lo.x = out.lo.y = -r;
    out.hi.x = out.hi.y = r;
    return fromFrame(f, out);
  }
  for (double x : {fb.lo.x, fb.hi.x})
    for (double y : {fb.lo.y, fb.hi.y}) {
      // The corner (x, y) = rho (cos phi, sin phi) sweeps angles phi + [t0, t1].
      double rho = std::hypot(x, y), phi = std::atan2(y, x);
      double slo, shi, clo, chi;
      trigRange(phi + t0, phi + t1, slo, shi, clo, chi);
      out.lo.x = std::min(out.lo.x, rho * clo), out.hi.x = std::max(out.hi.x, rho * chi);
      out.lo.y = std::min(out.lo.y, rho * slo), out.hi.y = std::max(out.hi.y, rho * shi);
    }
  return fromFrame(f, out);
}

Box3 taperForwardBox(const WarpFrame& f, double k, const Box3& child) {
  // World point q shows the child at (q0 s, q1 s, q2), so q0 = p0 / s; s is monotone in q2,
  // so the extremes are at the corners of (p0, s).
  if (child.isEmpty()) return child;
  Box3 fb = toFrame(f, child);
  double smin = kTaperMinScale();
  double s0 = std::max(1 + k * fb.lo.z, smin), s1 = std::max(1 + k * fb.hi.z, smin);
  double sl = std::min(s0, s1), sh = std::max(s0, s1);
  Box3 out;
  out.lo.z = fb.lo.z, out.hi.z = fb.hi.z;
  for (int i = 0; i < 2; ++i) {
    double a[4] = {fb.lo[i] / sl, fb.lo[i] / sh, fb.hi[i] / sl, fb.hi[i] / sh};
    out.lo[i] = *std::min_element(a, a + 4);
    out.hi[i] = *std::max_element(a, a + 4);
  }
  return fromFrame(f, out);
}

Box3 bendForwardBox(const WarpFrame& f, double k, double lo, double hi, const Box3& child) {
  if (child.isEmpty()) return child;
  Box3 fb = toFrame(f, child);
  double invk = 1 / k;
  Box3 out;  // in frame coordinates
  auto addYZ = [&](double Y, double Z) {
    out.extend(Vec3{fb.lo.x, Y, Z});
    out.extend(Vec3{fb.hi.x, Y, Z});
  };
  // Rigid continuation beyond an end of the range, at end angle th and end position y_end.
  auto rigid = [&](double y0, double y1, double yEnd) {
    double th = k * yEnd, C = std::cos(th), S = std::sin(th);
    for (double y : {y0, y1})
      for (double z : {fb.lo.z, fb.hi.z}) {
        double al = z - invk, be = y - yEnd;
        addYZ(-S * al + C * be, C * al + S * be + invk);
      }
  };
  if (fb.lo.y < lo) rigid(fb.lo.y, std::min(fb.hi.y, lo), lo);
  if (fb.hi.y > hi) rigid(std::max(fb.lo.y, hi), fb.hi.y, hi);
  double y0 = std::max(fb.lo.y, lo), y1 = std::min(fb.hi.y, hi);
  if (y0 <= y1) {
    // The bent part is an annular sector: (Y, Z) = (rho sin th, 1/k - rho cos th) with
    // rho = 1/k - z and th = k y. Its box is the box of its two bounding arcs.
    double slo, shi, clo, chi;
    trigRange(k * y0, k * y1, slo, shi, clo, chi);
    for (double rho : {invk - fb.hi.z, invk - fb.lo.z}) {
      double ya = rho * slo, yb = rho * shi;
      double za = invk - rho * clo, zb = invk - rho * chi;
      addYZ(ya, za);
      addYZ(yb, zb);
      addYZ(ya, zb);
      addYZ(yb, za);
    }
  }
  return fromFrame(f, out);
}

double twistLipschitzFactor(const WarpFrame& f, double k, const Box3& child, const Box3* out) {
  // J = rotation + a column k*(q1, -q0, 0): |J| <= 1 + |k| r. A twist keeps each point's
  // distance r from the axis, so r is bounded both over the child and over the output box.
  if (child.isEmpty()) return 1;
  double r = maxRadial(f, child);
  if (out && !out->isEmpty()) r = std::min(r, maxRadial(f, *out));
  return 1 + std::abs(k) * r;
}

double taperLipschitzFactor(const WarpFrame& f, double k, const Box3& child, const Box3* out) {
  // J = diag(s, s, 1) + a column k*(p0, p1, 0) with p the output point: |J| <= max(s, 1) +
  // |k| r_p. A taper keeps the height p2, so s ranges over the heights the child and the
  // output box share; r_p is at most the child's radius over the least s, and at most the
  // output box's radius.
  if (child.isEmpty()) return 1;
  Box3 fb = toFrame(f, child);
  double zlo = fb.lo.z, zhi = fb.hi.z;
  double rOut = std::numeric_limits<double>::infinity();
  if (out && !out->isEmpty()) {
    const Box3 ob = toFrame(f, *out);
    zlo = std::max(zlo, ob.lo.z), zhi = std::min(zhi, ob.hi.z);
    if (zlo > zhi) return 1;  // no point of the output box shows the child
    rOut = maxRadial(f, *out);
  }
  double smin = kTaperMinScale();
  double s0 = std::max(1 + k * zlo, smin), s1 = std::max(1 + k * zhi, smin);
  double rWorld = std::min(maxRadial(f, child) / std::min(s0, s1), rOut);
  return std::max(1.0, std::max(s0, s1)) + std::abs(k) * rWorld;
}

double bendLipschitzFactor(const WarpFrame& f, double k, const Box3& child, const Box3* out) {
  // In the bent region the rows of J have norms 1/(k rho) and 1 and are orthogonal, with
  // k rho = 1 - k z >= 1 - k zmax over the child (the rigid ends have |J| = 1). A bent point
  // lies at distance rho from the bend's centre line (frame y = 0, z = 1/k, along e0), so
  // rho is also at least the output box's distance from that line.
  if (child.isEmpty()) return 1;
  Box3 fb = toFrame(f, child);
  double m = 1 - k * fb.hi.z;
  if (out && !out->isEmpty()) {
    const Box3 ob = toFrame(f, *out);
    const double dy = std::max({ob.lo.y, -ob.hi.y, 0.0}), dz = std::max({ob.lo.z - 1 / k, 1 / k - ob.hi.z, 0.0});
    m = std::max(m, k * std::hypot(dy, dz));
  }
  return std::max(1.0, 1 / std::max(m, 0.01));
}

WarpSetup warpSetup(const Node& n) {
  WarpSetup w;
  if (n.type == NodeType::Twist || n.type == NodeType::Taper) {
    w.frame.e2 = normalize(n.axis);
    orthonormalFrame(w.frame.e2, w.frame.e0, w.frame.e1);
    w.k = n.rate;
    w.identity = std::abs(n.rate) < 1e-12;
  } else if (n.type == NodeType::Mirror) {
    w.identity = false;  // never: it adds the child's reflection (no frame or rate)
  } else if (n.type == NodeType::Bend) {
    Vec3 e1 = normalize(n.axis);
    Vec3 e2 = normalize(n.direction - e1 * dot(n.direction, e1));
    if (n.rate < 0) e2 = -e2;  // bend towards -direction with k > 0
    w.frame = {cross(e1, e2), e1, e2};
    w.k = std::abs(n.rate);
    w.lo = n.range_lo, w.hi = n.range_hi;
    w.identity = w.k < 1e-9;
  }
  return w;
}

Affine mirrorMap(const Node& n) {
  // p - 2 ((p - c) . m) m for the unit normal m: (I - 2 m m^T) p + 2 (c . m) m.
  const Vec3 m = normalize(n.normal);
  Mat3 L = Mat3::identity();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) L.m[3 * r + c] -= 2 * m[r] * m[c];
  return {L, m * (2 * dot(n.center, m))};
}

Box3 warpForwardBox(const Node& n, const Box3& child) {
  if (n.type == NodeType::Mirror) {
    // The child's box and its reflection's.
    Box3 b = child;
    if (!child.isEmpty()) b.extend(transformBox(mirrorMap(n), child));
    return b;
  }
  WarpSetup w = warpSetup(n);
  if (w.identity || child.isEmpty()) return child;
  switch (n.type) {
    case NodeType::Twist: return twistForwardBox(w.frame, w.k, child);
    case NodeType::Taper: return taperForwardBox(w.frame, w.k, child);
    case NodeType::Bend: return bendForwardBox(w.frame, w.k, w.lo, w.hi, child);
    default: return child;
  }
}

double warpLipschitzFactor(const Node& n, const Box3& child, const Box3* out) {
  WarpSetup w = warpSetup(n);
  if (w.identity) return 1;
  switch (n.type) {
    case NodeType::Twist: return twistLipschitzFactor(w.frame, w.k, child, out);
    case NodeType::Taper: return taperLipschitzFactor(w.frame, w.k, child, out);
    case NodeType::Bend: return bendLipschitzFactor(w.frame, w.k, child, out);
    default: return 1;
  }
}

}  // namespace blot::blobtree::detail
