#include "blot/blobtree/math.h"

namespace blot::blobtree {

Mat3 Mat3::rotation(const Vec3& axis, double angle) {
  // Rodrigues' formula: R = cI + s[a]x + (1 - c) a a^T.
  Vec3 a = normalize(axis);
  double c = std::cos(angle), s = std::sin(angle), t = 1 - c;
  Mat3 r;
  r.m = {c + t * a.x * a.x,       t * a.x * a.y - s * a.z, t * a.x * a.z + s * a.y,
         t * a.y * a.x + s * a.z, c + t * a.y * a.y,       t * a.y * a.z - s * a.x,
         t * a.z * a.x - s * a.y, t * a.z * a.y + s * a.x, c + t * a.z * a.z};
  return r;
}

Mat3 Mat3::operator*(const Mat3& o) const {
  Mat3 r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      r(i, j) = (*this)(i, 0) * o(0, j) + (*this)(i, 1) * o(1, j) + (*this)(i, 2) * o(2, j);
  return r;
}

Mat3 Mat3::transposed() const {
  Mat3 r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = (*this)(j, i);
  return r;
}

double Mat3::determinant() const {
  return m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) +
         m[2] * (m[3] * m[7] - m[4] * m[6]);
}

Mat3 Mat3::inverse() const {
  // Adjugate over determinant.
  double d = determinant();
  Mat3 r;
  r.m = {(m[4] * m[8] - m[5] * m[7]) / d, (m[2] * m[7] - m[1] * m[8]) / d,
         (m[1] * m[5] - m[2] * m[4]) / d, (m[5] * m[6] - m[3] * m[8]) / d,
         (m[0] * m[8] - m[2] * m[6]) / d, (m[2] * m[3] - m[0] * m[5]) / d,
         (m[3] * m[7] - m[4] * m[6]) / d, (m[1] * m[6] - m[0] * m[7]) / d,
         (m[0] * m[4] - m[1] * m[3]) / d};
  return r;
}

double Mat3::normBound() const {
  double s = 0;
  for (double v : m) s += v * v;
  return std::sqrt(s);
}

Box3 transformBox(const Affine& a, const Box3& b) {
  if (b.isEmpty()) return b;
  Box3 r;
  for (int i = 0; i < 8; ++i) r.extend(a.apply(b.corner(i)));
  return r;
}

}  // namespace blot::blobtree
