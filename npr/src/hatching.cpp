#include "blot/npr/hatching.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "blot/blobtree/error.h"

namespace blot::npr {

using blobtree::splitmix64;

std::string toString(HatchDirection d) {
  switch (d) {
    case HatchDirection::MaxCurvature: return "max";
    case HatchDirection::MinCurvature: return "min";
    case HatchDirection::Contour: return "contour";
  }
  return "max";
}

std::string toString(HatchMeasure m) {
  switch (m) {
    case HatchMeasure::Tone: return "tone";
    case HatchMeasure::Curvature: return "curvature";
    case HatchMeasure::Depth: return "depth";
    case HatchMeasure::Silhouette: return "silhouette";
  }
  return "tone";
}

HatchDirection parseHatchDirection(const std::string& s) {
  for (HatchDirection d : {HatchDirection::MaxCurvature, HatchDirection::MinCurvature, HatchDirection::Contour})
    if (s == toString(d)) return d;
  throw Error("unknown hatching direction \"" + s + "\" (expected \"max\", \"min\" or \"contour\")");
}

HatchMeasure parseHatchMeasure(const std::string& s) {
  for (HatchMeasure m : {HatchMeasure::Tone, HatchMeasure::Curvature, HatchMeasure::Depth, HatchMeasure::Silhouette})
    if (s == toString(m)) return m;
  throw Error("unknown hatching measure \"" + s + "\" (expected \"tone\", \"curvature\", \"depth\" or \"silhouette\")");
}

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

double meanCurvature(const Field& field, const Vec3& p) {
  Vec3 g;
  field.valueAndGradient(p, g);
  const double gl = blobtree::length(g);
  if (!(gl > 0)) return 0;
  const Mat3 H = field.hessian(p, 1e-4 * field.size());
  const double trH = H(0, 0) + H(1, 1) + H(2, 2);
  return (blobtree::dot(g, H * g) - gl * gl * trH) / (2 * gl * gl * gl);
}

namespace {

// The view direction at p (from the eye towards p; the forward axis when orthographic).
Vec3 viewDir(const view::ViewRays& rays, const Vec3& p) {
  return rays.view().camera.projection == blobtree::Camera::Projection::Orthographic
             ? rays.forward()
             : blobtree::normalize(p - rays.eye());
}

// A uniform number in [0, 1) from the seed, the particle and the stream.
double uniform(std::uint64_t seed, std::size_t i, std::uint64_t stream) {
  return double(splitmix64(seed ^ splitmix64(i + stream)) >> 11) * 0x1.0p-53;
}

// The stroke direction field at x: a principal direction, or the contour direction n x v.
Vec3 strokeDirection(const Field& field, const view::ViewRays& rays, const Vec3& x, HatchDirection dir,
                     const Vec3& light, bool* umbilic = nullptr) {
  if (dir != HatchDirection::Contour) return principalDirection(field, x, dir, light, umbilic);
  if (umbilic) *umbilic = false;
  Vec3 g;
  field.valueAndGradient(x, g);
  const Vec3 t = blobtree::cross(g, viewDir(rays, x));
  const double l = blobtree::length(t);
  return l > 1e-12 ? t / l : Vec3{0, 0, 0};
}

// The direction across `dir`, for cross hatching.
HatchDirection across(HatchDirection dir) {
  return dir == HatchDirection::MaxCurvature ? HatchDirection::MinCurvature : HatchDirection::MaxCurvature;
}

}  // namespace

std::vector<double> particleMeasures(const Field& field, const std::vector<Particle>& particles,
                                     const view::View& view, HatchMeasure measure, const Vec3& lightIn) {
  const view::ViewRays rays(view);
  const Vec3 light = blobtree::normalize(lightIn);
  std::vector<double> m(particles.size(), -1.0);
  std::vector<double> raw;
  for (std::size_t i = 0; i < particles.size(); ++i) {
    const Particle& p = particles[i];
    const Vec3 v = viewDir(rays, p.position);
    const double nv = blobtree::dot(p.normal, v);
    if (nv > -0.05) continue;  // facing away (visibility against other surfaces comes later)
    switch (measure) {
      case HatchMeasure::Tone: m[i] = 1 - std::max(0.0, blobtree::dot(p.normal, light)); break;
      case HatchMeasure::Silhouette: m[i] = 1 - std::abs(nv); break;
      case HatchMeasure::Curvature: m[i] = std::abs(meanCurvature(field, p.position)); break;
      case HatchMeasure::Depth: m[i] = blobtree::dot(p.position - rays.eye(), rays.forward()); break;
    }
    raw.push_back(m[i]);
  }
  if (raw.empty()) return m;
  // Normalise the scale-dependent measures over the particles facing the viewer.
  if (measure == HatchMeasure::Curvature) {
    std::vector<double> s = raw;
    auto k = s.begin() + std::ptrdiff_t(0.9 * double(s.size() - 1));
    std::nth_element(s.begin(), k, s.end());
    const double q90 = *k > 0 ? *k : 1;
    for (double& x : m)
      if (x >= 0) x = std::min(1.0, x / q90);
  } else if (measure == HatchMeasure::Depth) {
    const auto [lo, hi] = std::minmax_element(raw.begin(), raw.end());
    const double span = std::max(*hi - *lo, 1e-12);
    for (std::size_t i = 0; i < m.size(); ++i)
      if (m[i] != -1.0) m[i] = 1 - (m[i] - *lo) / span;
  }
  return m;
}

std::vector<Vec3> placeStipples(const Field& field, const std::vector<Particle>& particles, const view::View& view,
                                const HatchOptions& o) {
  std::vector<Vec3> out;
  const std::vector<double> m = particleMeasures(field, particles, view, o.measure, o.light);
  for (std::size_t i = 0; i < particles.size(); ++i) {
    if (m[i] < 0 || m[i] < o.threshold) continue;
    // A stream separate from the hatching's, so the two modes combine independently.
    if (uniform(~o.seed, i, 0x5851f42d4c957f2dull) < std::pow(m[i], 1.5)) out.push_back(particles[i].position);
  }
  return out;
}

std::vector<SurfaceCurve> traceHatching(const Field& field, const std::vector<Particle>& particles,
                                        const view::View& view, const HatchOptions& o, HatchStats* stats) {
  std::vector<SurfaceCurve> out;
  HatchStats st;
  const view::ViewRays rays(view);
  const Vec3 light = blobtree::normalize(o.light);
  const double tol = 1e-6 * field.size();
  const std::vector<double> m = particleMeasures(field, particles, view, o.measure, light);
  // One short stroke through particle p along `dir`: half its length each way, RK2 steps.
  auto stroke = [&](const Particle& p, HatchDirection dir) -> bool {
    const double len = o.lengthPx * rays.pixelSize(p.position);
    const int steps = 6;
    const double h = 0.5 * len / steps;
    bool umb = false;
    Vec3 d0 = strokeDirection(field, rays, p.position, dir, light, &umb);
    if (blobtree::length(d0) == 0) return false;
    st.umbilic += umb;
    // Cross strokes at umbilics: the fallback direction turned a right angle.
    const bool turn = umb && dir != o.direction;
    if (turn) d0 = blobtree::cross(p.normal, d0);
    auto walk = [&](Vec3 first, std::vector<Vec3>& pts) {
      Vec3 x = p.position, prev = first;
      auto at = [&](const Vec3& y, const Vec3& ref) {
        Vec3 d = strokeDirection(field, rays, y, dir, light);
        if (turn) {
          Vec3 g;
          field.valueAndGradient(y, g);
          d = blobtree::cross(blobtree::normalize(-g), d);
        }
        return blobtree::dot(d, ref) < 0 ? -d : d;
      };
      for (int k = 0; k < steps; ++k) {
        // Midpoint rule on the (sign-less) direction field, kept coherent with prev.
        const Vec3 d1 = at(x, prev);
        const Vec3 d2 = at(x + d1 * (0.5 * h), d1);
        if (blobtree::length(d2) == 0) return;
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
    if (c.points.size() < 3) return false;
    out.push_back(std::move(c));
    return true;
  };
  for (std::size_t i = 0; i < particles.size(); ++i) {
    // 1. The measure picks the particle: above the threshold, with probability m^2.
    if (m[i] < 0 || m[i] < o.threshold) continue;
    ++st.candidates;
    if (uniform(o.seed, i, 0) >= m[i] * m[i]) continue;
    // 2. The stroke, and where the measure is high a second one across it.
    st.strokes += stroke(particles[i], o.direction);
    if (o.crossHatch && m[i] >= o.crossThreshold) {
      const HatchDirection x = o.direction == HatchDirection::Contour ? HatchDirection::MaxCurvature : across(o.direction);
      st.crossStrokes += stroke(particles[i], x);
    }
  }
  if (stats) *stats = st;
  return out;
}

}  // namespace blot::npr
