#include "sketch_primitive.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "blot/blobtree/curve2d.h"
#include "blot/blobtree/error.h"
#include "derived.h"
#include "field_math.h"
#include "patch_primitive.h"
#include "relief_primitive.h"

namespace blot::blobtree::detail {

namespace {

// Bound on |grad s| of the template's reconstructed distance: the blurred grid is
// 1-Lipschitz from node to node, and Catmull-Rom overshoots a slope by at most a quarter.
// Tested against sampled gradients in test_sketch_primitive.cpp.
constexpr double kDistanceSlope = 1.5;

// The largest variational system a sketch primitive solves (see buildTemplate).
constexpr std::size_t kMaxCentres = 800;

// Whether a revolution curve crosses its axis (x = 0): then the solid is spherical and the
// template is built from the region united with its mirror image.
bool crossesAxis(const Contours& curve) {
  double lo = INFINITY, hi = -INFINITY;
  for (const auto& c : curve)
    for (const auto& p : c) lo = std::min(lo, p.x), hi = std::max(hi, p.x);
  return lo < 0 && hi > 0;
}

// Whether segments [a, b] and [c, d] cross at a point inside both (touching ends excluded).
bool segmentsCross(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const double d1 = cross(b - a, c - a), d2 = cross(b - a, d - a);
  const double d3 = cross(d - c, a - c), d4 = cross(d - c, b - c);
  return ((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0));
}

// Whether segments [a, b] and [c, d] lie on one line and share more than a point (a contour
// drawn twice, or two contours along one edge).
bool segmentsOverlap(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  if (cross(b - a, c - a) != 0 || cross(b - a, d - a) != 0) return false;
  const Vec2 u = b - a;
  const double uu = dot(u, u);
  if (!(uu > 0)) return false;
  const double t0 = dot(c - a, u) / uu, t1 = dot(d - a, u) / uu;
  return std::min(1.0, std::max(t0, t1)) - std::max(0.0, std::min(t0, t1)) > 1e-12;
}

}  // namespace

// A curve's contours must be simple and must not cross or overlap one another (nested
// contours are holes, disjoint ones pieces): crossing contours have no consistent inside.
// Checked per pair of segments with a bounding-box reject; curves are a few hundred points.
void checkContours(const Contours& curve, const std::string& what) {
  const std::string prefix = what.empty() ? "" : what + ": ";
  struct Seg {
    Vec2 a, b;
    Box2 box;
    std::size_t contour, index;
  };
  std::vector<Seg> segs;
  for (std::size_t k = 0; k < curve.size(); ++k)
    for (std::size_t i = 0; i < curve[k].size(); ++i) {
      Seg s{curve[k][i], curve[k][(i + 1) % curve[k].size()], {}, k, i};
      s.box.extend(s.a), s.box.extend(s.b);
      segs.push_back(s);
    }
  for (std::size_t i = 0; i < segs.size(); ++i)
    for (std::size_t j = i + 1; j < segs.size(); ++j) {
      const Seg &s = segs[i], &t = segs[j];
      if (s.box.hi.x < t.box.lo.x || t.box.hi.x < s.box.lo.x || s.box.hi.y < t.box.lo.y || t.box.hi.y < s.box.lo.y)
        continue;
      if (segmentsCross(s.a, s.b, t.a, t.b)) {
        if (s.contour == t.contour)
          throw Error(prefix + "contour " + std::to_string(s.contour) + " crosses itself (segments " +
                      std::to_string(s.index) + " and " + std::to_string(t.index) + ")");
        throw Error(prefix + "contours " + std::to_string(s.contour) + " and " + std::to_string(t.contour) +
                    " cross each other; a hole must lie inside its contour and pieces apart");
      }
      if (s.contour != t.contour && segmentsOverlap(s.a, s.b, t.a, t.b))
        throw Error(prefix + "contours " + std::to_string(s.contour) + " and " + std::to_string(t.contour) +
                    " overlap along an edge (a contour drawn twice?); each contour must be drawn once");
    }
}

namespace {

// Sparse polygons (a rectangle given by its 4 corners) leave the thin-plate fit too few
// constraints to follow the sides: subdivide every edge longer than 1/48 of the curve's
// diagonal, so any polygon fits like a densely drawn stroke.
Contours densify(const Contours& curve) {
  Box2 b;
  for (const auto& c : curve)
    for (const auto& p : c) b.extend(p);
  const double h = b.diagonal() / 48;
  if (!(h > 0)) return curve;
  Contours out;
  for (const auto& c : curve) {
    std::vector<Vec2> d;
    for (std::size_t i = 0; i < c.size(); ++i) {
      const Vec2 a = c[i], e = c[(i + 1) % c.size()];
      const int n = std::max(1, int(std::ceil(length(e - a) / h)));
      for (int k = 0; k < n; ++k) d.push_back(a + (e - a) * (double(k) / n));
    }
    out.push_back(std::move(d));
  }
  return out;
}

// The template of a planar node's curve, built now: the contours checked, fitted with a
// variational curve and sampled on the template grid.
std::shared_ptr<const Template2D> buildTemplate(const Node& n) {
  derivedCounters().templates++;
  checkContours(n.curve);
  // At most kMaxCentres RBF centres (on-curve plus offset): the dense LU costs n^3, and
  // 800 keeps a primitive of any stroke within ~0.1 s (a long wild stroke filters to
  // 1000 samples, which would be 2000 centres and seconds).
  CurveFitOptions fit;
  fit.max_centres = kMaxCentres;
  auto curve = VariationalCurve::fitContours(densify(n.curve), fit);
  TemplateOptions opt;
  opt.resolution = int(std::lround(n.grid));
  opt.radius = n.radius;
  opt.mirror_x = n.type == NodeType::Revolution && crossesAxis(n.curve);
  return std::make_shared<const Template2D>(Template2D::build(curve, opt));
}

// The field object of a planar node, built now.
std::shared_ptr<const PlanarField> buildField(const Node& n) {
  derivedCounters().fields++;
  if (n.type == NodeType::Relief) return std::make_shared<const ReliefPrimitive>(n);
  if (n.type == NodeType::Patch) return std::make_shared<const PatchPrimitive>(n);
  return std::make_shared<const SketchPrimitive>(n);
}

}  // namespace

void planeFrame(const Node& n, Vec3& ex, Vec3& ey, Vec3& ez) {
  ex = normalize(n.plane_x);
  ey = normalize(n.plane_y - ex * dot(n.plane_y, ex));
  ez = cross(ex, ey);
}

std::shared_ptr<const PlanarField> planarField(const Node& n) {
  // Built once per revision of the node and kept in its derived data; a node without derived
  // data for its current parameters (not in a tree, or changed since) gets its own.
  if (const FieldSlot* slot = fieldSlot(n)) return slot->field.get([&] { return buildField(n); });
  return buildField(n);
}

std::shared_ptr<const Template2D> sketchTemplate(const Node& n) {
  if (const ShapeSlot* slot = shapeSlot(n)) return slot->tpl.get([&] { return buildTemplate(n); });
  return buildTemplate(n);
}

SketchPrimitive::SketchPrimitive(const Node& n)
    : type_(n.type), kernel_(n.kernel), tpl_(sketchTemplate(n)), origin_(n.center) {
  planeFrame(n, ex_, ey_, ez_);
  grid_ = PaddedGrid::of(tpl_->nodeValues(), tpl_->nx(), tpl_->ny(), tpl_->gridBox(), tpl_->cellSize());
  R_ = n.radius;
  t0_ = kernelIsoRadius(n.kernel);
  const double gmax = kernelLipschitz(n.kernel);
  const Box2 sup = tpl_->support();
  // The local box from plane coordinates: x in [x0, x1], y in [y0, y1], z in [z0, z1].
  auto box = [&](double x0, double x1, double y0, double y1, double z0, double z1) {
    Box3 b;
    for (int i = 0; i < 8; ++i)
      b.extend(origin_ + ex_ * (i & 1 ? x1 : x0) + ey_ * (i & 2 ? y1 : y0) + ez_ * (i & 4 ? z1 : z0));
    return b;
  };
  switch (type_) {
    case NodeType::Inflation: {
      width_ = n.width;
      dmax_ = std::max(tpl_->maxInteriorDistance(), 1e-12);
      Rp_ = 2 * dmax_ * R_;
      // g3 >= -(1 - t0) R' wherever f > 0, so (z/w)^2 <= Dmax^2 + (1 - t0) R' there.
      double zmax = width_ * std::sqrt(dmax_ * dmax_ + (1 - t0_) * Rp_);
      bounds_ = box(sup.lo.x, sup.hi.x, sup.lo.y, sup.hi.y, -zmax, zmax);
      // |grad g3| <= |2 Dmax - 2 D| |grad D| + 2 |z| / w^2, with D >= -(1 - t0) R on the
      // support; f = g((t0 R' - g3) / R') adds the factor gmax / R'.
      double gxy = (2 * dmax_ + 2 * (1 - t0_) * R_) * kDistanceSlope;
      double gz = 2 * zmax / (width_ * width_);
      lipschitz_ = gmax / Rp_ * std::hypot(gxy, gz);
      break;
    }
    case NodeType::Sweep: {
      half_ = 0.5 * n.length;
      round_ = n.caps == Caps::Round;
      double zmax = half_ + (1 - t0_) * R_;
      bounds_ = box(sup.lo.x, sup.hi.x, sup.lo.y, sup.hi.y, -zmax, zmax);
      // |grad max(dA, dz)| and |grad |(dA, dz)|| are at most max(|grad dA|, 1).
      lipschitz_ = gmax / R_ * kDistanceSlope;
      break;
    }
    case NodeType::Revolution: {
      // A curve wholly at x <= 0 is read at x = -r.
      double lo = INFINITY, hi = -INFINITY;
      for (const auto& c : n.curve)
        for (const auto& p : c) lo = std::min(lo, p.x), hi = std::max(hi, p.x);
      side_ = hi <= 0 ? -1 : 1;
      double rmax = std::max(std::abs(sup.lo.x), std::abs(sup.hi.x));
      bounds_ = box(-rmax, rmax, sup.lo.y, sup.hi.y, -rmax, rmax);
      lipschitz_ = gmax / R_ * kDistanceSlope;
      break;
    }
    default: throw Error("SketchPrimitive: not a sketch primitive");
  }
}

double SketchPrimitive::kernel(double t, double& dgdt) const {
  double dg2;
  double g = detail::kernel(kernel_, t * t, dg2);
  dgdt = 2 * t * dg2;
  return g;
}

double SketchPrimitive::value(const Vec3& p, Vec3* grad) const {
  // Plane coordinates.
  const Vec3 q = p - origin_;
  const double x = dot(q, ex_), y = dot(q, ey_), z = dot(q, ez_);
  if (grad) *grad = Vec3{0, 0, 0};
  switch (type_) {
    case NodeType::Inflation: {
      Vec2 gs;
      const double s = tpl_->signedDistanceAndGradient({x, y}, gs);
      const double D = -s;
      // g3 and its gradient (plane coordinates).
      const double g3 = D * (2 * dmax_ - D) - (z / width_) * (z / width_);
      const double t = (t0_ * Rp_ - g3) / Rp_;
      if (t >= 1) return 0;
      if (t <= 0) return 1;
      double dgdt;
      const double f = kernel(t, dgdt);
      if (grad) {
        // dg3/dD = 2 Dmax - 2 D and dD = -ds; dt = -dg3 / R'.
        const double a = -(2 * dmax_ - 2 * D) * dgdt / Rp_;
        const double gx = -a * gs.x, gy = -a * gs.y;
        const double gz = dgdt * (2 * z / (width_ * width_)) / Rp_;
        *grad = ex_ * gx + ey_ * gy + ez_ * gz;
      }
      return f;
    }
    case NodeType::Sweep: {
      Vec2 gs;
      const double s = tpl_->signedDistanceAndGradient({x, y}, gs);
      const double dA = std::max(0.0, s + t0_ * R_);
      const double dz = std::max(0.0, std::abs(z) - (half_ - t0_ * R_));
      double d, ga, gzz;  // d and its partial derivatives by dA and dz
      if (round_) {
        d = std::hypot(dA, dz);
        ga = d > 0 ? dA / d : 0, gzz = d > 0 ? dz / d : 0;
      } else {
        d = std::max(dA, dz);
        ga = dA >= dz ? 1 : 0, gzz = 1 - ga;
      }
      const double t = d / R_;
      if (t >= 1) return 0;
      double dgdt;
      const double f = kernel(t, dgdt);
      if (grad && d > 0) {
        const double k = dgdt / R_;
        const double ax = dA > 0 ? ga * gs.x : 0, ay = dA > 0 ? ga * gs.y : 0;
        const double az = dz > 0 ? gzz * (z >= 0 ? 1 : -1) : 0;
        *grad = (ex_ * ax + ey_ * ay + ez_ * az) * k;
      }
      return f;
    }
    case NodeType::Revolution: {
      // Radius from the axis (the plane's y axis); the template is read at (side * r, y).
      const double r = std::hypot(x, z);
      Vec2 gs;
      const double s = tpl_->signedDistanceAndGradient({side_ * r, y}, gs);
      const double dA = std::max(0.0, s + t0_ * R_);
      const double t = dA / R_;
      if (t >= 1) return 0;
      double dgdt;
      const double f = kernel(t, dgdt);
      if (grad && dA > 0) {
        // d/dx = ds/du * side * x / r (guarded on the axis, where it is 0 for the mirrored
        // template and a cone point for a curve that only touches the axis).
        const double k = dgdt / R_;
        const double gu = r > 1e-12 ? k * gs.x * side_ / r : 0;
        *grad = ex_ * (gu * x) + ey_ * (k * gs.y) + ez_ * (gu * z);
      }
      return f;
    }
    default: return 0;
  }
}

// The centre of the box's image under local = A p + b and the half extents of that image's
// bounding box.
void localBox(const double* A, const double* b, const Box3& box, Vec3& c, Vec3& h) {
  const Vec3 m = (box.lo + box.hi) * 0.5, e = (box.hi - box.lo) * 0.5;
  c = {A[0] * m.x + A[1] * m.y + A[2] * m.z + b[0], A[3] * m.x + A[4] * m.y + A[5] * m.z + b[1],
       A[6] * m.x + A[7] * m.y + A[8] * m.z + b[2]};
  h = {std::abs(A[0]) * e.x + std::abs(A[1]) * e.y + std::abs(A[2]) * e.z,
       std::abs(A[3]) * e.x + std::abs(A[4]) * e.y + std::abs(A[5]) * e.z,
       std::abs(A[6]) * e.x + std::abs(A[7]) * e.y + std::abs(A[8]) * e.z};
}

void PlanarField::range(const double* A, const double* b, const Box3& box, double& lo, double& hi) const {
  Vec3 c, h;
  localBox(A, b, box, c, h);
  const double f = value(c, nullptr), r = lipschitz() * length(h);
  lo = std::max(0.0, f - r) * (1 - 1e-6);
  hi = std::min(1.0, f + r + 1e-6);
}

void SketchPrimitive::range(const double* A, const double* b, const Box3& box, double& lo, double& hi) const {
  // 1. The box in plane coordinates: centre (px, py, pz) and half extents (hx, hy, hz) of the
  //    bounding box of its image.
  Vec3 c, h;
  localBox(A, b, box, c, h);
  const Vec3 q = c - origin_;
  const double px = dot(q, ex_), py = dot(q, ey_), pz = dot(q, ez_);
  auto half = [&](const Vec3& e) { return std::abs(e.x) * h.x + std::abs(e.y) * h.y + std::abs(e.z) * h.z; };
  const double hx = half(ex_), hy = half(ey_), hz = half(ez_);
  // Allowance for rounding: the batch kernels work in float, on a float copy of the grid.
  const double slack = 1e-5 * (1 + std::abs(px) + std::abs(py) + std::abs(pz) + hx + hy + hz + R_);
  // 2. The template's distance s over the box, from its value at the centre and its slope;
  //    a revolution reads it at (side r, y), and (r, y) moves no faster than the point.
  double sc, rho;
  if (type_ == NodeType::Revolution) {
    sc = tpl_->signedDistance({side_ * std::hypot(px, pz), py});
    rho = std::sqrt(hx * hx + hy * hy + hz * hz);
  } else {
    sc = tpl_->signedDistance({px, py});
    rho = std::hypot(hx, hy);
  }
  const double slo = sc - kDistanceSlope * rho - slack, shi = sc + kDistanceSlope * rho + slack;
  // 3. The kernel's argument t over the box: every formula is monotone in s and |z|.
  const double azlo = std::max(0.0, std::abs(pz) - hz - slack), azhi = std::abs(pz) + hz + slack;
  double tlo, thi;
  switch (type_) {
    case NodeType::Inflation: {
      // g3 = D (2 Dmax - D) - (z / w)^2, D = -s: a parabola in D peaking at Dmax.
      const double Dlo = -shi, Dhi = -slo;
      auto para = [&](double D) { return D * (2 * dmax_ - D); };
      const double pmax = para(std::clamp(dmax_, Dlo, Dhi)), pmin = std::min(para(Dlo), para(Dhi));
      const double iw = 1 / width_;
      const double g3hi = pmax - azlo * azlo * iw * iw, g3lo = pmin - azhi * azhi * iw * iw;
      tlo = (t0_ * Rp_ - g3hi) / Rp_ - 1e-5, thi = (t0_ * Rp_ - g3lo) / Rp_ + 1e-5;
      break;
    }
    case NodeType::Sweep: {
      const double dAlo = std::max(0.0, slo + t0_ * R_), dAhi = std::max(0.0, shi + t0_ * R_);
      const double hz0 = half_ - t0_ * R_;
      const double dzlo = std::max(0.0, azlo - hz0), dzhi = std::max(0.0, azhi - hz0);
      const double dlo = round_ ? std::hypot(dAlo, dzlo) : std::max(dAlo, dzlo);
      const double dhi = round_ ? std::hypot(dAhi, dzhi) : std::max(dAhi, dzhi);
      tlo = dlo / R_ - 1e-5, thi = dhi / R_ + 1e-5;
      break;
    }
    default: {  // revolution
      tlo = std::max(0.0, slo + t0_ * R_) / R_ - 1e-5, thi = std::max(0.0, shi + t0_ * R_) / R_ + 1e-5;
      break;
    }
  }
  // 4. The kernel is decreasing in t: f = 0 for t >= 1 exactly, and 1 at t <= 0 (which only
  //    the inflation reaches).
  double dg;
  hi = tlo >= 1 ? 0.0 : std::min(1.0, kernel(std::max(tlo, 0.0), dg) + 1e-6);
  lo = thi >= 1 ? 0.0 : std::max(0.0, kernel(std::clamp(thi, 0.0, 1.0), dg) - 1e-6);
}

}  // namespace blot::blobtree::detail
