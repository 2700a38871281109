// Small fixed-size linear algebra for the BlobTree: 3-vectors, 3x3 matrices, affine maps and
// axis-aligned boxes, in double precision. The compiled field program keeps its own float
// copies; this header is for the tree, the reference evaluator and the file formats.
#pragma once

#include <cstdint>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace blot::blobtree {

struct Vec3 {
  double x = 0, y = 0, z = 0;

  constexpr Vec3() = default;
  constexpr Vec3(double x_, double y_, double z_) : x(x_), y(y_), z(z_) {}

  constexpr double operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
  constexpr double& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
  constexpr Vec3 operator+(const Vec3& o) const { return {x + o.x, y + o.y, z + o.z}; }
  constexpr Vec3 operator-(const Vec3& o) const { return {x - o.x, y - o.y, z - o.z}; }
  constexpr Vec3 operator-() const { return {-x, -y, -z}; }
  constexpr Vec3 operator*(double s) const { return {x * s, y * s, z * s}; }
  constexpr Vec3 operator/(double s) const { return {x / s, y / s, z / s}; }
  constexpr Vec3& operator+=(const Vec3& o) { x += o.x; y += o.y; z += o.z; return *this; }
  constexpr Vec3& operator-=(const Vec3& o) { x -= o.x; y -= o.y; z -= o.z; return *this; }
  constexpr Vec3& operator*=(double s) { x *= s; y *= s; z *= s; return *this; }
  constexpr bool operator==(const Vec3&) const = default;
};

constexpr Vec3 operator*(double s, const Vec3& v) { return v * s; }
constexpr double dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
constexpr Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double length(const Vec3& v) { return std::sqrt(dot(v, v)); }
inline Vec3 normalize(const Vec3& v) {
  double l = length(v);
  return l > 0 ? v / l : Vec3{0, 0, 0};
}
constexpr Vec3 cwiseMin(const Vec3& a, const Vec3& b) {
  return {std::min(a.x, b.x), std::min(a.y, b.y), std::min(a.z, b.z)};
}
constexpr Vec3 cwiseMax(const Vec3& a, const Vec3& b) {
  return {std::max(a.x, b.x), std::max(a.y, b.y), std::max(a.z, b.z)};
}
inline bool isFinite(const Vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// Two unit vectors u, v completing the unit vector n to a right-handed orthonormal frame
// (u, v, n). Duff et al., "Building an orthonormal basis, revisited" (JCGT 2017).
inline void orthonormalFrame(const Vec3& n, Vec3& u, Vec3& v) {
  double sign = std::copysign(1.0, n.z);
  double a = -1.0 / (sign + n.z);
  double b = n.x * n.y * a;
  u = {1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x};
  v = {b, sign + n.y * n.y * a, -n.y};
}

// Row-major 3x3 matrix.
struct Mat3 {
  std::array<double, 9> m{1, 0, 0, 0, 1, 0, 0, 0, 1};

  static constexpr Mat3 identity() { return Mat3{}; }
  static Mat3 diagonal(const Vec3& d) {
    Mat3 r;
    r.m = {d.x, 0, 0, 0, d.y, 0, 0, 0, d.z};
    return r;
  }
  // Rotation by angle (radians) about a unit axis (Rodrigues).
  static Mat3 rotation(const Vec3& axis, double angle);

  double operator()(int r, int c) const { return m[r * 3 + c]; }
  double& operator()(int r, int c) { return m[r * 3 + c]; }
  Vec3 operator*(const Vec3& v) const {
    return {m[0] * v.x + m[1] * v.y + m[2] * v.z, m[3] * v.x + m[4] * v.y + m[5] * v.z,
            m[6] * v.x + m[7] * v.y + m[8] * v.z};
  }
  Mat3 operator*(const Mat3& o) const;
  Mat3 transposed() const;
  double determinant() const;
  Mat3 inverse() const;  // undefined for singular matrices; callers validate first
  // Spectral norm bound: the Frobenius norm (>= the operator 2-norm), cheap and conservative.
  double normBound() const;
  bool operator==(const Mat3&) const = default;
};

// p -> linear * p + offset.
struct Affine {
  Mat3 linear;
  Vec3 offset;

  Vec3 apply(const Vec3& p) const { return linear * p + offset; }
  Affine operator*(const Affine& o) const { return {linear * o.linear, linear * o.offset + offset}; }
  Affine inverse() const {
    Mat3 li = linear.inverse();
    return {li, -(li * offset)};
  }
  bool isIdentity() const { return linear == Mat3::identity() && offset == Vec3{}; }
};

// Axis-aligned box. The default box is empty (lo > hi).
struct Box3 {
  Vec3 lo{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
          std::numeric_limits<double>::infinity()};
  Vec3 hi{-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
          -std::numeric_limits<double>::infinity()};

  static Box3 empty() { return Box3{}; }
  static Box3 of(const Vec3& a, const Vec3& b) { return {cwiseMin(a, b), cwiseMax(a, b)}; }

  bool isEmpty() const { return !(lo.x <= hi.x && lo.y <= hi.y && lo.z <= hi.z); }
  void extend(const Vec3& p) { lo = cwiseMin(lo, p); hi = cwiseMax(hi, p); }
  void extend(const Box3& b) {
    if (b.isEmpty()) return;
    lo = cwiseMin(lo, b.lo);
    hi = cwiseMax(hi, b.hi);
  }
  Box3 grown(double r) const {
    if (isEmpty()) return *this;
    return {lo - Vec3{r, r, r}, hi + Vec3{r, r, r}};
  }
  Box3 intersected(const Box3& b) const {
    Box3 r{cwiseMax(lo, b.lo), cwiseMin(hi, b.hi)};
    return r.isEmpty() ? Box3{} : r;
  }
  bool contains(const Vec3& p) const {
    return p.x >= lo.x && p.x <= hi.x && p.y >= lo.y && p.y <= hi.y && p.z >= lo.z && p.z <= hi.z;
  }
  bool overlaps(const Box3& b) const {
    return lo.x <= b.hi.x && hi.x >= b.lo.x && lo.y <= b.hi.y && hi.y >= b.lo.y &&
           lo.z <= b.hi.z && hi.z >= b.lo.z;
  }
  Vec3 size() const { return hi - lo; }
  Vec3 center() const { return (lo + hi) * 0.5; }
  Vec3 corner(int i) const { return {i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z}; }
  bool operator==(const Box3&) const = default;
};

// The box of the image of b under an affine map (exact for the box's corners).
Box3 transformBox(const Affine& a, const Box3& b);

// Narrows [t0, t1] to where the ray o + t d lies inside the box (slab method); false when
// nothing is left. An axis-parallel ray outside the box's slab misses.
inline bool clipRayToBox(const Vec3& o, const Vec3& d, const Box3& b, double& t0, double& t1) {
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d[i]) < 1e-300) {
      if (o[i] < b.lo[i] || o[i] > b.hi[i]) return false;
      continue;
    }
    double a = (b.lo[i] - o[i]) / d[i], c = (b.hi[i] - o[i]) / d[i];
    if (a > c) std::swap(a, c);
    t0 = std::max(t0, a), t1 = std::min(t1, c);
  }
  return t0 <= t1;
}

// Splitmix64 (Steele, Lea & Flood 2014): a counter-based hash for reproducible random
// streams, e.g. splitmix64(seed ^ splitmix64(index)).
constexpr std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

}  // namespace blot::blobtree
