#include "blot/npr/field.h"

#include <cmath>
#include <vector>

namespace blot::npr {

Field::Field(const blobtree::Tree& tree) : ref_(tree), program_(blobtree::Program::compile(tree)) {
  bounds_ = tree.empty() ? Box3{} : tree.worldBounds();
  size_ = bounds_.isEmpty() ? 1 : std::max(1e-12, blobtree::length(bounds_.hi - bounds_.lo));
  if (!bounds_.isEmpty()) {
    const double span = 1024 * size_;
    for (int a = 0; a < 3; ++a) origin_[a] = std::round(bounds_.center()[a] / span) * span;
  }
}

blobtree::PointsSoA Field::offsets(std::span<const Vec3> p, std::vector<float>& x, std::vector<float>& y,
                                   std::vector<float>& z) const {
  x.resize(p.size()), y.resize(p.size()), z.resize(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3 d = p[i] - origin_;
    x[i] = float(d.x), y[i] = float(d.y), z[i] = float(d.z);
  }
  return {x.data(), y.data(), z.data(), p.size(), origin_};
}

double Field::valueAndGradient(const Vec3& p, Vec3& g) const {
  blobtree::FieldSample s = ref_.sample(p);
  g = s.gradient;
  return s.value;
}

Mat3 Field::hessian(const Vec3& p, double h) const {
  // Central differences of the gradient, evaluated by the compiled program (float) as one
  // batch of six points in the small box around p (one specialisation of the program): a
  // tenth of the cost of the double-precision reference, and the differences stay accurate
  // to ~1e-7 |grad| / h, far below the Hessian's own scale at the surface.
  thread_local blobtree::Workspace ws;
  // The six points as offsets from p itself, so they are exact wherever p is.
  float x[6] = {}, y[6] = {}, z[6] = {}, v[6], gx[6], gy[6], gz[6];
  float* axes[3] = {x, y, z};
  for (int k = 0; k < 6; ++k) axes[k / 2][k] = float(k % 2 ? -h : h);
  const Box3 box{p - Vec3{2 * h, 2 * h, 2 * h}, p + Vec3{2 * h, 2 * h, 2 * h}};
  program_.evaluateInBox({x, y, z, 6, p}, {v, gx, gy, gz}, box, ws);
  Vec3 cols[3];
  for (int k = 0; k < 3; ++k)
    cols[k] = Vec3{gx[2 * k] - gx[2 * k + 1], gy[2 * k] - gy[2 * k + 1], gz[2 * k] - gz[2 * k + 1]} / (2 * h);
  Mat3 H;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) H(i, j) = 0.5 * (cols[j][i] + cols[i][j]);
  return H;
}

void Field::values(std::span<const Vec3> p, std::span<double> out) const {
  std::vector<float> x, y, z, v(p.size());
  program_.evaluateParallel(offsets(p, x, y, z), {v.data()});
  for (std::size_t i = 0; i < p.size(); ++i) out[i] = v[i];
}

void Field::valuesAndGradients(std::span<const Vec3> p, std::span<double> v, std::span<Vec3> g) const {
  const std::size_t n = p.size();
  std::vector<float> x, y, z, fv(n), gx(n), gy(n), gz(n);
  program_.evaluateParallel(offsets(p, x, y, z), {fv.data(), gx.data(), gy.data(), gz.data()});
  for (std::size_t i = 0; i < n; ++i) v[i] = fv[i], g[i] = {gx[i], gy[i], gz[i]};
}

void projectToSurface(const Field& field, std::vector<Vec3>& p, std::vector<char>& ok, double tol, int maxSteps,
                      std::vector<Vec3>* normals) {
  const std::size_t n = p.size();
  ok.assign(n, 0);
  std::vector<double> v(n);
  std::vector<Vec3> g(n);
  std::vector<char> live(n, 1);
  // Newton steps for all points together; a point stops when its step is below tol.
  for (int k = 0; k < maxSteps; ++k) {
    field.valuesAndGradients(p, v, g);
    bool any = false;
    for (std::size_t i = 0; i < n; ++i) {
      if (!live[i]) continue;
      const double g2 = blobtree::dot(g[i], g[i]);
      if (!(g2 > 1e-20)) {
        live[i] = 0;
        continue;
      }
      const Vec3 step = g[i] * ((v[i] - Field::kIso) / g2);
      p[i] -= step;
      if (blobtree::length(step) < tol) ok[i] = 1, live[i] = 0;
      else any = true;
    }
    if (!any) break;
  }
  if (normals) {
    field.valuesAndGradients(p, v, g);
    normals->resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double l = blobtree::length(g[i]);
      (*normals)[i] = l > 0 ? g[i] * (-1 / l) : Vec3{0, 0, 0};
    }
  }
}

bool projectToSurface(const Field& field, Vec3& p, double tol, int maxSteps) {
  for (int k = 0; k < maxSteps; ++k) {
    Vec3 g;
    const double F = field.valueAndGradient(p, g) - Field::kIso;
    const double g2 = blobtree::dot(g, g);
    if (!(g2 > 1e-20)) return false;
    const Vec3 step = g * (F / g2);
    p -= step;
    if (blobtree::length(step) < tol) return true;
  }
  return false;
}

}  // namespace blot::npr
