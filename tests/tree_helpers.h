// Small builders shared by the primitive tests: sampled circles and one-node trees.
#pragma once

#include <cmath>
#include <numbers>
#include <vector>

#include "blot/blobtree/node.h"

namespace blot::test {

// n points on a circle, counter-clockwise (or clockwise), the first at angle 0.
inline std::vector<blobtree::Vec2> circle(blobtree::Vec2 c, double r, int n = 128, bool clockwise = false) {
  std::vector<blobtree::Vec2> p;
  for (int i = 0; i < n; ++i) {
    const double a = (clockwise ? -1 : 1) * 2 * std::numbers::pi * i / n;
    p.push_back({c.x + r * std::cos(a), c.y + r * std::sin(a)});
  }
  return p;
}

// A tree of the one node (given id 1), checked.
inline blobtree::Tree single(blobtree::Node n) {
  blobtree::Tree t;
  n.id = 1;
  t.put(n);
  t.setRoot(1);
  t.relink();
  t.checkInvariants();
  return t;
}

// The gradient of a scalar field by central differences of step h.
template <class F>
blobtree::Vec3 centralGradient(F&& value, const blobtree::Vec3& p, double h) {
  blobtree::Vec3 g;
  for (int k = 0; k < 3; ++k) {
    blobtree::Vec3 d{0, 0, 0};
    d[k] = h;
    g[k] = (value(p + d) - value(p - d)) / (2 * h);
  }
  return g;
}

}  // namespace blot::test
