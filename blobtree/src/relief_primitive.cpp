#include "relief_primitive.h"

#include <algorithm>
#include <cmath>

#include "field_math.h"

namespace blot::blobtree::detail {

namespace {
// Bound on |grad s| of a template's reconstructed distance (as for the sketch primitives).
constexpr double kDistanceSlope = 1.5;
}  // namespace

ReliefPrimitive::ReliefPrimitive(const Node& n)
    : kernel_(n.kernel), surf_(ReliefSurface::of(n)), origin_(n.center) {
  planeFrame(n, ex_, ey_, ez_);
  R_ = n.radius;
  t0_ = kernelIsoRadius(n.kernel);
  half_ = 0.5 * n.thickness * surf_->size();
  solid_ = n.relief_solid != 0;
  const Template2D& tpl = surf_->region();
  region_ = PaddedGrid::of(tpl.nodeValues(), tpl.nx(), tpl.ny(), tpl.gridBox(), tpl.cellSize());
  heights_ = PaddedGrid::of(surf_->heights(), tpl.nx(), tpl.ny(), tpl.gridBox(), tpl.cellSize());
  // Where f > 0: d < (1 - t0) R, so |e| < t/2 + (1 - t0) R and |z - φ| < that times
  // sqrt(1 + |∇φ|²).
  const double reach = half_ + (1 - t0_) * R_;
  const double N = std::sqrt(1 + surf_->maxSlope() * surf_->maxSlope());
  const Box2 sup = surf_->region().support();
  double z0 = surf_->minHeight() - N * reach, z1 = surf_->maxHeight() + N * reach;
  if (solid_) z0 = std::min(z0, -2 * half_ - reach);  // the base plane
  for (int i = 0; i < 8; ++i)
    bounds_.extend(origin_ + ex_ * (i & 1 ? sup.hi.x : sup.lo.x) + ey_ * (i & 2 ? sup.hi.y : sup.lo.y) +
                   ez_ * (i & 4 ? z1 : z0));
  // |grad d| <= max(|grad s|, |grad e|); |grad e| <= 1 + |e| |grad N| / N <= 1 + reach |H|.
  lipschitz_ = kernelLipschitz(n.kernel) / R_ * std::max(kDistanceSlope, 1 + reach * surf_->maxCurvature());
}

double ReliefPrimitive::value(const Vec3& p, Vec3* grad) const {
  if (grad) *grad = Vec3{0, 0, 0};
  const Vec3 q = p - origin_;
  const double x = dot(q, ex_), y = dot(q, ey_), z = dot(q, ez_);
  Vec2 gs;
  const double s = surf_->region().signedDistanceAndGradient({x, y}, gs);
  if (s >= (1 - t0_) * R_) return 0;  // beyond the support of the wall
  // Distance to the height surface along its normal, to first order.
  Vec2 gp;
  double H[3];
  const double phi = surf_->height({x, y}, &gp, H);
  const double N = std::sqrt(1 + dot(gp, gp));
  const double e = (z - phi) / N;
  // grad e = (-∇φ, 1) / N - (z - φ) / N² ∇N, with ∇N = H ∇φ / N; grad s in the plane.
  auto gradE = [&] {
    const double Nx = (H[0] * gp.x + H[1] * gp.y) / N, Ny = (H[1] * gp.x + H[2] * gp.y) / N;
    return ex_ * (-gp.x / N - (z - phi) / (N * N) * Nx) + ey_ * (-gp.y / N - (z - phi) / (N * N) * Ny) + ez_ * (1 / N);
  };
  const Vec3 gradS = ex_ * gs.x + ey_ * gs.y;
  if (solid_) {
    // The solid down to the base plane z = -t S, its edges rounded with radius t S / 2 (the
    // base's face has grad (base - z) = -e_z).
    const SolidField so = solidField(kernel_, t0_, R_, half_, s, e, -2 * half_ - z);
    if (grad && (so.ds != 0 || so.de != 0)) *grad = gradS * so.ds + (so.top ? gradE() : -ez_) * so.de;
    return so.f;
  }
  // The shell with its rounded rim.
  const ShellField sh = shellField(kernel_, t0_, R_, half_, s, e);
  if (grad && (sh.ds != 0 || sh.de != 0)) *grad = gradS * sh.ds + gradE() * sh.de;
  return sh.f;
}

SolidField solidField(Kernel kernel, double t0, double R, double r, double s, double e, double below) {
  SolidField out;
  out.top = e >= below;
  const double ez = std::max(e, below);
  const double qx = s + r, qy = ez + r;
  const double ox = std::max(qx, 0.0), oy = std::max(qy, 0.0), len = std::hypot(ox, oy);
  const double t = t0 + (len + std::min(std::max(qx, qy), 0.0) - r) / R;
  if (t >= 1) return out;
  if (t <= 0) return out.f = 1, out;
  double dg2;
  out.f = detail::kernel(kernel, t * t, dg2);
  const double k = 2 * t * dg2 / R;  // dg/dd
  if (len > 0) out.ds = k * ox / len, out.de = k * oy / len;
  else (qx > qy ? out.ds : out.de) = k;
  return out;
}

ShellField shellField(Kernel kernel, double t0, double R, double half, double s, double e) {
  const double a = std::max(0.0, s + half);
  const double len = std::hypot(a, e);
  const double t = t0 + (len - half) / R;
  if (t >= 1) return {0, 0, 0};
  if (t <= 0) return {1, 0, 0};
  double dg2;
  ShellField out;
  out.f = detail::kernel(kernel, t * t, dg2);
  if (len > 0) {
    // grad d = (a grad s + e grad e) / |(a, e)|, and dg/dd = 2 t dg2 / R.
    const double k = 2 * t * dg2 / R;
    out.ds = k * a / len, out.de = k * e / len;
  }
  return out;
}

}  // namespace blot::blobtree::detail
