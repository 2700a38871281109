#include "blot/npr/creases.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "point_grid.h"
#include <optional>

namespace blot::npr {

namespace {

// The outward unit normal at a surface point (zero where the gradient vanishes).
Vec3 normalAt(const Field& f, const Vec3& p) {
  Vec3 g;
  f.valueAndGradient(p, g);
  const double l = blobtree::length(g);
  return l > 0 ? g * (-1 / l) : Vec3{0, 0, 0};
}

// p projected onto the surface, or nothing.
std::optional<Vec3> onSurface(const Field& f, Vec3 p, double tol) {
  if (!projectToSurface(f, p, tol)) return std::nullopt;
  return p;
}

double angleBetween(const Vec3& a, const Vec3& b) {
  return std::acos(std::clamp(blobtree::dot(a, b), -1.0, 1.0));
}

struct CreasePoint {
  Vec3 p, n1, n2;  // the point and the normals just either side
};

// Bisects between surface points a and b (normals differing by more than minAngle) to where
// the normal switches sides. Fails if the sides stop differing or a projection fails.
// On a smooth surface the normals at the interval's ends come together as it shrinks, while
// across a crease they stay apart: the search stops as soon as they come within minAngle.
std::optional<CreasePoint> locate(const Field& f, Vec3 a, Vec3 b, double minAngle, double tol) {
  Vec3 na = normalAt(f, a), nb = normalAt(f, b);
  if (angleBetween(na, nb) < minAngle) return std::nullopt;
  const Vec3 n0a = na, n0b = nb;  // the sides, as first seen
  for (int it = 0; it < 40 && blobtree::length(b - a) > tol; ++it) {
    auto m = onSurface(f, (a + b) * 0.5, tol * 0.01);
    if (!m) return std::nullopt;
    const Vec3 nm = normalAt(f, *m);
    if (angleBetween(nm, n0a) < angleBetween(nm, n0b)) a = *m, na = nm;
    else b = *m, nb = nm;
    if (angleBetween(na, nb) < minAngle) return std::nullopt;
  }
  auto c = onSurface(f, (a + b) * 0.5, tol * 0.01);
  if (!c) return std::nullopt;
  return CreasePoint{*c, na, nb};
}

// An orthonormal tangent basis at normal n.
void tangents(const Vec3& n, Vec3& t1, Vec3& t2) {
  const Vec3 h = std::abs(n.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  t1 = blobtree::normalize(blobtree::cross(n, h));
  t2 = blobtree::cross(n, t1);
}

using detail::PointGrid;

}  // namespace

std::vector<SurfaceCurve> traceCreases(const Field& field, const std::vector<Particle>& particles,
                                       const view::View& view, const CreaseOptions& o, CreaseStats* stats,
                                       const std::vector<SurfaceCurve>& known, const Box3* searchIn) {
  std::vector<SurfaceCurve> curves = known;
  CreaseStats st;
  if (particles.empty() || field.bounds().isEmpty()) return curves;
  const view::ViewRays rays(view);
  const double minAngle = o.angleDegrees * std::numbers::pi / 180;
  const double tol = 1e-7 * field.size();
  const double s0 = o.stepPx * rays.pixelSize(field.bounds().center());
  // Crease points are located to a fiftieth of a pixel: finer is invisible and costs
  // bisection steps.
  const double locateTol = std::max(tol, 0.02 * rays.pixelSize(field.bounds().center()));
  PointGrid traced(2 * s0);
  for (const SurfaceCurve& c : known)
    for (const Vec3& p : c.points) traced.add(p);
  // 1. Detect, for all particles at once (but those a known crease explains, or outside the
  //    search box): surface points
  //    1.5 sigma off either side in four tangent directions, projected in batches (float; the
  //    located crease is refined in double below), and their normals.
  std::vector<std::size_t> live;
  for (std::size_t i = 0; i < particles.size(); ++i)
    if ((!searchIn || searchIn->contains(particles[i].position)) &&
        (known.empty() || !traced.near(particles[i].position, 1.5 * particles[i].sigma + 3 * s0)))
      live.push_back(i);
  const std::size_t np = live.size();
  std::vector<Vec3> probe(np * 8);
  for (std::size_t j = 0; j < np; ++j) {
    const Particle& q = particles[live[j]];
    Vec3 t1, t2;
    tangents(q.normal, t1, t2);
    const Vec3 dirs[4] = {t1, t2, blobtree::normalize(t1 + t2), blobtree::normalize(t1 - t2)};
    const double d = 1.5 * q.sigma;
    for (int k = 0; k < 4; ++k) {
      probe[8 * j + 2 * std::size_t(k)] = q.position - dirs[k] * d;
      probe[8 * j + 2 * std::size_t(k) + 1] = q.position + dirs[k] * d;
    }
  }
  std::vector<char> ok;
  std::vector<Vec3> normals;
  projectToSurface(field, probe, ok, 1e-5 * field.size(), 8, &normals);
  for (std::size_t j = 0; j < np; ++j) {
    const Particle& q = particles[live[j]];
    std::optional<CreasePoint> seed;
    for (std::size_t k = 0; k < 4 && !seed; ++k) {
      const std::size_t a = 8 * j + 2 * k, b = a + 1;
      if (!ok[a] || !ok[b] || angleBetween(normals[a], normals[b]) < minAngle) continue;
      // A crease already traced within the probe's reach explains this one.
      if (traced.near(q.position, 1.5 * q.sigma + 3 * s0)) break;
      ++st.candidates;
      // 2. Locate it (double precision from here on).
      auto pa = onSurface(field, probe[a], tol), pb = onSurface(field, probe[b], tol);
      if (pa && pb) seed = locate(field, *pa, *pb, minAngle, locateTol);
    }
    if (!seed || traced.near(seed->p, 3 * s0)) continue;
    ++st.traces;
    // 3. Trace both ways along n1 x n2.
    auto follow = [&](CreasePoint c, double sign, std::vector<Vec3>& out) -> bool {
      Vec3 prevT = blobtree::normalize(blobtree::cross(c.n1, c.n2)) * sign;
      double far = 0;
      // Points of this trace older than 10 steps: coming back onto them means the curve
      // closed without passing close enough to the seed, or it runs round a loop again.
      PointGrid self(2 * s0);
      std::vector<Vec3> recent;
      for (int n = 0; n < o.maxSteps; ++n) {
        Vec3 t = blobtree::normalize(blobtree::cross(c.n1, c.n2));
        if (blobtree::dot(t, prevT) < 0) t = -t;
        // Predict, then find the crease again across the step: the across direction lies
        // in the mean tangent plane, perpendicular to t.
        const Vec3 guess = c.p + t * s0;
        const Vec3 across = blobtree::normalize(blobtree::cross(t, blobtree::normalize(c.n1 + c.n2)));
        auto a = onSurface(field, guess - across * s0, tol), b = onSurface(field, guess + across * s0, tol);
        if (!a || !b) return false;
        auto next = locate(field, *a, *b, minAngle, locateTol);
        if (!next || blobtree::length(next->p - c.p) > 3 * s0) return false;  // the crease ends
        c = *next, prevT = t;
        out.push_back(c.p);
        // Closed: back near the seed after having gone away from it (a step can pass the
        // seed by up to a step or so: the re-located point drifts sideways).
        far = std::max(far, blobtree::length(c.p - seed->p));
        if (self.near(c.p, 0.75 * s0)) return false;
        recent.push_back(c.p);
        if (recent.size() > 10) self.add(recent[recent.size() - 11]);
        if (far > 3 * s0 && blobtree::length(c.p - seed->p) < 1.5 * s0) {
          out.pop_back();
          return true;
        }
        if (!field.bounds().contains(c.p)) return false;
      }
      return false;
    };
    SurfaceCurve curve;
    std::vector<Vec3> fwd, back;
    curve.closed = follow(*seed, 1, fwd);
    if (!curve.closed) follow(*seed, -1, back);
    curve.points.assign(back.rbegin(), back.rend());
    curve.points.push_back(seed->p);
    curve.points.insert(curve.points.end(), fwd.begin(), fwd.end());
    for (const Vec3& p : curve.points) traced.add(p);
    st.points += curve.points.size();
    if (curve.points.size() >= 3) curves.push_back(std::move(curve));
  }
  if (stats) *stats = st;
  return curves;
}

}  // namespace blot::npr
