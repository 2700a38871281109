// Small 2D vector and box types for the sketch module (strokes, variational curves and 2D
// templates; Turk & O'Brien 1999, Karpenko, Hughes & Raskar 2002, ShapeShop, Schmidt et al.
// 2005). Double precision; the sketch frame is x right, y up.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>

namespace blot::blobtree {

struct Vec2 {
  double x = 0, y = 0;

  constexpr Vec2() = default;
  constexpr Vec2(double x_, double y_) : x(x_), y(y_) {}

  constexpr Vec2 operator+(const Vec2& o) const { return {x + o.x, y + o.y}; }
  constexpr Vec2 operator-(const Vec2& o) const { return {x - o.x, y - o.y}; }
  constexpr Vec2 operator-() const { return {-x, -y}; }
  constexpr Vec2 operator*(double s) const { return {x * s, y * s}; }
  constexpr Vec2 operator/(double s) const { return {x / s, y / s}; }
  constexpr Vec2& operator+=(const Vec2& o) {
    x += o.x;
    y += o.y;
    return *this;
  }
  constexpr Vec2& operator-=(const Vec2& o) {
    x -= o.x;
    y -= o.y;
    return *this;
  }
  constexpr Vec2& operator*=(double s) {
    x *= s;
    y *= s;
    return *this;
  }
  constexpr bool operator==(const Vec2&) const = default;
};

constexpr Vec2 operator*(double s, const Vec2& v) { return v * s; }
constexpr double dot(const Vec2& a, const Vec2& b) { return a.x * b.x + a.y * b.y; }
// z component of the 3D cross product: > 0 when b is counter-clockwise from a.
constexpr double cross(const Vec2& a, const Vec2& b) { return a.x * b.y - a.y * b.x; }
// a rotated by +90 degrees (the left normal of a direction in the y-up frame).
constexpr Vec2 perpLeft(const Vec2& a) { return {-a.y, a.x}; }
inline double length(const Vec2& v) { return std::hypot(v.x, v.y); }
inline Vec2 normalize(const Vec2& v) {
  double l = length(v);
  return l > 0 ? v / l : Vec2{0, 0};
}
inline bool isFinite(const Vec2& v) { return std::isfinite(v.x) && std::isfinite(v.y); }

// Distance from p to the segment [a, b] (exact; a degenerate segment is a point).
inline double pointSegmentDistance(const Vec2& p, const Vec2& a, const Vec2& b) {
  Vec2 ab = b - a;
  double ll = dot(ab, ab);
  double s = ll > 0 ? std::clamp(dot(p - a, ab) / ll, 0.0, 1.0) : 0.0;
  return length(p - (a + ab * s));
}

// Shoelace signed area of a closed polygon (positive when counter-clockwise in y-up).
inline double signedArea(std::span<const Vec2> polygon) {
  double a = 0;
  std::size_t n = polygon.size();
  if (n < 3) return 0;
  // Shoelace about the first point, to keep precision away from the origin.
  const Vec2 o = polygon[0];
  for (std::size_t i = 1; i + 1 < n; ++i) a += cross(polygon[i] - o, polygon[i + 1] - o);
  return 0.5 * a;
}

struct Box2 {
  Vec2 lo{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  Vec2 hi{-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};

  bool empty() const { return !(lo.x <= hi.x && lo.y <= hi.y); }
  void extend(const Vec2& p) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y)};
  }
  Vec2 size() const { return empty() ? Vec2{0, 0} : hi - lo; }
  Vec2 center() const { return (lo + hi) * 0.5; }
  double diagonal() const { return length(size()); }
  bool contains(const Vec2& p) const {
    return p.x >= lo.x && p.x <= hi.x && p.y >= lo.y && p.y <= hi.y;
  }
  Box2 grown(double m) const { return {lo - Vec2{m, m}, hi + Vec2{m, m}}; }
};

}  // namespace blot::blobtree
