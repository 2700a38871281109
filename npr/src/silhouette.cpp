#include "blot/npr/silhouette.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "point_grid.h"

namespace blot::npr {

namespace {

using view::Ray;
using view::ViewRays;

bool orthographic(const ViewRays& rays) {
  return rays.view().camera.projection == blobtree::Camera::Projection::Orthographic;
}

// The direction from the eye to x (perspective) or the view direction (orthographic).
Vec3 viewVector(const ViewRays& rays, const Vec3& x) { return orthographic(rays) ? rays.forward() : x - rays.eye(); }

// F, G and their gradients at x.
struct Constraint {
  double F = 0, G = 0;
  Vec3 gF, gG;
};

Constraint evaluate(const Field& field, const ViewRays& rays, const Vec3& x) {
  Constraint c;
  c.F = field.valueAndGradient(x, c.gF) - Field::kIso;
  const Vec3 w = viewVector(rays, x);
  c.G = blobtree::dot(c.gF, w);
  // grad G = H w (+ grad F in perspective, where w depends on x).
  const Mat3 H = field.hessian(x, 1e-4 * field.size());
  c.gG = H * w;
  if (!orthographic(rays)) c.gG += c.gF;
  return c;
}

using detail::PointGrid;

// The unit tangent of the silhouette curve at a constraint point (zero if singular).
Vec3 tangent(const Constraint& c) {
  Vec3 t = blobtree::cross(c.gF, c.gG);
  const double l = blobtree::length(t);
  return l > 1e-14 * blobtree::length(c.gF) * blobtree::length(c.gG) && l > 0 ? t / l : Vec3{0, 0, 0};
}

}  // namespace

bool projectToSilhouette(const Field& field, const ViewRays& rays, Vec3& p, double tol, int maxSteps) {
  for (int k = 0; k < maxSteps; ++k) {
    const Constraint c = evaluate(field, rays, p);
    // Minimum-norm Newton step onto F = G = 0: x -= J^T (J J^T)^-1 [F; G].
    const double a = blobtree::dot(c.gF, c.gF), b = blobtree::dot(c.gF, c.gG), d = blobtree::dot(c.gG, c.gG);
    const double det = a * d - b * b;
    if (!(det > 1e-24 * a * d) || !(a > 0)) return false;
    const double l1 = (d * c.F - b * c.G) / det, l2 = (a * c.G - b * c.F) / det;
    Vec3 step = c.gF * l1 + c.gG * l2;
    // Limit a step to a tenth of the field's size: far starts converge instead of jumping.
    const double sl = blobtree::length(step), cap = 0.1 * field.size();
    if (sl > cap) step = step * (cap / sl);
    p -= step;
    if (sl < tol) return field.bounds().contains(p);
  }
  return false;
}

std::vector<SurfaceCurve> traceSilhouettes(const Field& field, const render::Renderer& tracer,
                                           const view::View& view, const SilhouetteOptions& o,
                                           SilhouetteStats* stats, const std::vector<Vec3>& extraSeeds) {
  std::vector<SurfaceCurve> curves;
  SilhouetteStats st;
  if (field.bounds().isEmpty()) return curves;
  const ViewRays rays(view);
  const double tol = o.tolerance * field.size();
  const double maxTurn = std::cos(15.0 * std::numbers::pi / 180.0);
  // 1. Seed rays on a coarse pixel grid.
  const int k = std::max(1, o.seedSpacingPx);
  const int nx = view.width / k + 1, ny = view.height / k + 1;
  struct Sample {
    bool hit = false;
    Vec3 p, n;
    double t = 0;
  };
  std::vector<Sample> grid(std::size_t(nx) * std::size_t(ny));
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      auto h = tracer.trace(rays.ray(i * k + 0.5, j * k + 0.5));
      if (h) grid[std::size_t(j) * std::size_t(nx) + std::size_t(i)] = {true, h->point, h->normal, h->distance};
    }
  // 2. Seeds between neighbours: hit next to miss (the outline), a jump in depth (an outline
  //    in front of another surface: the seed is the nearer point), or a sign change of n . v
  //    (a contour folding over the visible surface).
  std::vector<Vec3> seeds = extraSeeds;
  auto consider = [&](const Sample& a, const Sample& b) {
    if (!a.hit && !b.hit) return;
    if (a.hit != b.hit) {
      seeds.push_back(a.hit ? a.p : b.p);
      return;
    }
    if (std::abs(a.t - b.t) > 8 * k * rays.pixelSize(a.p)) {
      seeds.push_back(a.t < b.t ? a.p : b.p);
      return;
    }
    const double sa = blobtree::dot(a.n, viewVector(rays, a.p)), sb = blobtree::dot(b.n, viewVector(rays, b.p));
    if ((sa < 0) != (sb < 0)) seeds.push_back((a.p + b.p) * 0.5);
  };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const Sample& s = grid[std::size_t(j) * std::size_t(nx) + std::size_t(i)];
      if (i + 1 < nx) consider(s, grid[std::size_t(j) * std::size_t(nx) + std::size_t(i + 1)]);
      if (j + 1 < ny) consider(s, grid[std::size_t(j + 1) * std::size_t(nx) + std::size_t(i)]);
    }
  st.seeds = seeds.size();
  // 3. Trace from each seed not already covered.
  const double cellPx = std::max(o.stepPx, 0.25);
  PointGrid traced(2 * cellPx * rays.pixelSize(field.bounds().center()) + 1e-12);
  for (Vec3 seed : seeds) {
    // Seeds are surface points already: skip those a trace has passed before projecting.
    if (traced.near(seed, 4 * o.stepPx * rays.pixelSize(seed))) continue;
    if (!projectToSurface(field, seed, tol) || !projectToSilhouette(field, rays, seed, tol)) continue;
    const double s0 = o.stepPx * rays.pixelSize(seed);
    if (traced.near(seed, 3 * s0)) continue;
    ++st.traces;
    // Follow the curve one way, then (if it did not close) the other way from the seed.
    auto follow = [&](Vec3 x, Vec3 dir, std::vector<Vec3>& out) -> bool {
      double s = s0;
      double far = 0;
      // Points of this trace older than 10 steps: coming back onto them means the curve
      // closed without passing close enough to the seed, or it runs round a loop again.
      PointGrid self(2 * s0);
      std::vector<Vec3> recent;
      Vec3 prevT = dir;
      Constraint c = evaluate(field, rays, x);  // at x; reused from the accepted step
      for (int n = 0; n < o.maxSteps; ++n) {
        Vec3 t = tangent(c);
        if (t == Vec3{0, 0, 0}) return false;  // singular point
        if (blobtree::dot(t, prevT) < 0) t = -t;
        Vec3 y = x + t * s;
        bool ok = projectToSilhouette(field, rays, y, tol);
        Constraint cy;
        if (ok) cy = evaluate(field, rays, y);
        Vec3 tNew = ok ? tangent(cy) : Vec3{0, 0, 0};
        if (ok && blobtree::dot(tNew, t) < 0) tNew = -tNew;
        // Halve the step where the corrector fails or the tangent turns too much.
        if (!ok || blobtree::dot(tNew, t) < maxTurn || blobtree::length(y - x) > 2 * s) {
          if (s < s0 / 64) return false;
          s *= 0.5;
          continue;
        }
        x = y, prevT = tNew, c = cy;
        out.push_back(x);
        s = std::min(s0, s * 1.5);
        // Closed: back near the seed after having gone away from it (a step can pass the
        // seed by up to half a step, so "near" is one step).
        far = std::max(far, blobtree::length(x - seed));
        if (self.near(x, 0.75 * s0)) return false;
        recent.push_back(x);
        if (recent.size() > 10) self.add(recent[recent.size() - 11]);
        if (far > 3 * s0 && blobtree::length(x - seed) < s0) {
          out.pop_back();
          return true;
        }
        if (!field.bounds().contains(x)) return false;
      }
      return false;
    };
    Constraint c0 = evaluate(field, rays, seed);
    Vec3 t0 = tangent(c0);
    if (t0 == Vec3{0, 0, 0}) continue;
    SurfaceCurve curve;
    std::vector<Vec3> fwd, back;
    curve.closed = follow(seed, t0, fwd);
    if (!curve.closed) follow(seed, -t0, back);
    curve.points.assign(back.rbegin(), back.rend());
    curve.points.push_back(seed);
    curve.points.insert(curve.points.end(), fwd.begin(), fwd.end());
    for (const Vec3& p : curve.points) traced.add(p);
    st.points += curve.points.size();
    if (curve.points.size() >= 2) curves.push_back(std::move(curve));
  }
  if (stats) *stats = st;
  return curves;
}

}  // namespace blot::npr
