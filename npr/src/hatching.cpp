#include "blot/npr/hatching.h"

#include <cmath>
#include <numbers>

namespace blot::npr {

using blobtree::splitmix64;

Vec3 principalDirection(const Field& field, const Vec3& p, HatchDirection which, const Vec3& light, bool* umbilic) {
  Vec3 g;
  field.valueAndGradient(p, g);
  const double gl = blobtree::length(g);
  if (umbilic) *umbilic = true;
  if (!(gl > 0)) return {0, 0, 0};
  const Vec3 n = g * (-1 / gl);
  // A tangent basis (t1, t2) at n.
  const Vec3 h = std::abs(n.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  const Vec3 t1 = blobtree::normalize(blobtree::cross(n, h)), t2 = blobtree::cross(n, t1);
  // The shape operator in that basis: S_ab = -t_a . H t_b / |g| (P t = t for tangents).
  const Mat3 H = field.hessian(p, 1e-4 * field.size());
  const double a = -blobtree::dot(t1, H * t1) / gl, b = -blobtree::dot(t1, H * t2) / gl,
               d = -blobtree::dot(t2, H * t2) / gl;
  // Eigen-decomposition of the symmetric 2x2 [a b; b d]: curvatures (a + d)/2 +- r.
  const double r = std::hypot(0.5 * (a - d), b);
  const double scale = std::max({std::abs(a), std::abs(d), std::abs(b), 1e-300});
  if (r < 1e-3 * scale) {
    // Umbilic: the light's direction in the tangent plane (or t1 if the light is normal).
    Vec3 l = blobtree::normalize(light);
    Vec3 lt = l - n * blobtree::dot(l, n);
    return blobtree::length(lt) > 1e-9 ? blobtree::normalize(lt) : t1;
  }
  if (umbilic) *umbilic = false;
  // Eigenvector of the larger or the smaller curvature: angle theta with
  // tan(2 theta) = 2b / (a - d) for the larger; the smaller one is perpendicular.
  const double theta = 0.5 * std::atan2(2 * b, a - d) + (which == HatchDirection::MinCurvature ? std::numbers::pi / 2 : 0);
  return t1 * std::cos(theta) + t2 * std::sin(theta);
}

std::vector<Vec3> placeStipples(const std::vector<Particle>& particles, const sketch::View& view,
                                const HatchOptions& o) {
  std::vector<Vec3> out;
  const sketch::ViewRays rays(view);
  const bool ortho = view.camera.projection == blobtree::Camera::Projection::Orthographic;
  const Vec3 light = blobtree::normalize(o.light);
  for (std::size_t i = 0; i < particles.size(); ++i) {
    const Particle& p = particles[i];
    const Vec3 v = ortho ? rays.forward() : blobtree::normalize(p.position - rays.eye());
    if (blobtree::dot(p.normal, v) > -0.05) continue;
    const double tone = 1 - std::max(0.0, blobtree::dot(p.normal, light));
    if (tone < o.toneThreshold) continue;
    // A stream separate from the hatching's, so the two modes combine independently.
    const double u = double(splitmix64(~o.seed ^ splitmix64(i + 0x5851f42d4c957f2dull)) >> 11) * 0x1.0p-53;
    if (u < std::pow(tone, 1.5)) out.push_back(p.position);
  }
  return out;
}

std::vector<SurfaceCurve> traceHatching(const Field& field, const std::vector<Particle>& particles,
                                        const sketch::View& view, const HatchOptions& o, HatchStats* stats) {
  std::vector<SurfaceCurve> out;
  HatchStats st;
  const sketch::ViewRays rays(view);
  const bool ortho = view.camera.projection == blobtree::Camera::Projection::Orthographic;
  const Vec3 light = blobtree::normalize(o.light);
  const double tol = 1e-6 * field.size();
  for (std::size_t i = 0; i < particles.size(); ++i) {
    const Particle& p = particles[i];
    // Only particles facing the viewer (visibility against other surfaces comes later).
    const Vec3 v = ortho ? rays.forward() : blobtree::normalize(p.position - rays.eye());
    if (blobtree::dot(p.normal, v) > -0.05) continue;
    // 1. Tone from the key light; hatch with probability tone^2 above the threshold.
    const double tone = 1 - std::max(0.0, blobtree::dot(p.normal, light));
    if (tone < o.toneThreshold) continue;
    ++st.candidates;
    const double u = double(splitmix64(o.seed ^ splitmix64(i)) >> 11) * 0x1.0p-53;
    if (u >= tone * tone) continue;
    // 2. A short stroke through the particle: half its length each way, RK2 steps.
    const double len = o.lengthPx * rays.pixelSize(p.position);
    const int steps = 6;
    const double h = 0.5 * len / steps;
    bool umb = false;
    const Vec3 d0 = principalDirection(field, p.position, o.direction, light, &umb);
    if (blobtree::length(d0) == 0) continue;
    st.umbilic += umb;
    auto walk = [&](Vec3 dir, std::vector<Vec3>& pts) {
      Vec3 x = p.position, prev = dir;
      for (int k = 0; k < steps; ++k) {
        // Midpoint rule on the (sign-less) direction field, kept coherent with prev.
        Vec3 d1 = principalDirection(field, x, o.direction, light);
        if (blobtree::dot(d1, prev) < 0) d1 = -d1;
        Vec3 mid = x + d1 * (0.5 * h);
        Vec3 d2 = principalDirection(field, mid, o.direction, light);
        if (blobtree::dot(d2, d1) < 0) d2 = -d2;
        Vec3 y = x + d2 * h;
        if (!projectToSurface(field, y, tol)) return;
        pts.push_back(y);
        x = y, prev = d2;
      }
    };
    std::vector<Vec3> fwd, back;
    walk(d0, fwd);
    walk(-d0, back);
    SurfaceCurve c;
    c.points.assign(back.rbegin(), back.rend());
    c.points.push_back(p.position);
    c.points.insert(c.points.end(), fwd.begin(), fwd.end());
    if (c.points.size() >= 3) out.push_back(std::move(c)), ++st.strokes;
  }
  if (stats) *stats = st;
  return out;
}

}  // namespace blot::npr
