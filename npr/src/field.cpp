#include "blot/npr/field.h"

#include <cmath>
#include <vector>

namespace blot::npr {

Field::Field(const blobtree::Tree& tree) : ref_(tree), program_(blobtree::Program::compile(tree)) {
  bounds_ = tree.empty() ? Box3{} : tree.worldBounds();
  size_ = bounds_.isEmpty() ? 1 : std::max(1e-12, blobtree::length(bounds_.hi - bounds_.lo));
}

double Field::valueAndGradient(const Vec3& p, Vec3& g) const {
  blobtree::FieldSample s = ref_.sample(p);
  g = s.gradient;
  return s.value;
}

Mat3 Field::hessian(const Vec3& p, double h) const {
  Mat3 H;
  Vec3 cols[3];
  for (int k = 0; k < 3; ++k) {
    Vec3 d{0, 0, 0};
    d[k] = h;
    Vec3 gp, gm;
    valueAndGradient(p + d, gp);
    valueAndGradient(p - d, gm);
    cols[k] = (gp - gm) / (2 * h);
  }
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) H(i, j) = 0.5 * (cols[j][i] + cols[i][j]);
  return H;
}

void Field::values(std::span<const Vec3> p, std::span<double> out) const {
  std::vector<float> x(p.size()), y(p.size()), z(p.size()), v(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) x[i] = float(p[i].x), y[i] = float(p[i].y), z[i] = float(p[i].z);
  program_.evaluateParallel({x.data(), y.data(), z.data(), p.size()}, {v.data()});
  for (std::size_t i = 0; i < p.size(); ++i) out[i] = v[i];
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
