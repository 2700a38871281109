#include <algorithm>
#include <cmath>
#include <optional>

#include "blot/blobtree/relief.h"
#include "blot/npr/creases.h"

namespace blot::npr {

namespace {

using blobtree::Affine;
using blobtree::Node;
using blobtree::NodeId;
using blobtree::Tree;
using blobtree::Vec2;

// The map from a node's local space to world space, or nothing when a warp other than a plain
// transform lies on the way up (its curves would bend in ways an affine map cannot follow).
std::optional<Affine> localToWorld(const Tree& tree, NodeId id) {
  Affine m = tree.node(id).transform ? tree.node(id).transform->matrix() : Affine{blobtree::Mat3::identity(), {0, 0, 0}};
  for (NodeId a = tree.parentOf(id); a != blobtree::kNoNode; a = tree.parentOf(a)) {
    const Node& n = tree.node(a);
    if (blobtree::nodeClass(n.type) == blobtree::NodeClass::Warp && n.type != blobtree::NodeType::Transform)
      return std::nullopt;
    if (n.transform) m = n.transform->matrix() * m;
  }
  return m;
}

}  // namespace

std::vector<SurfaceCurve> reliefDesignLines(const Tree& tree) {
  std::vector<SurfaceCurve> out;
  if (tree.empty()) return out;
  for (NodeId id : tree.subtree(tree.root())) {
    const Node& n = tree.node(id);
    if (n.type != blobtree::NodeType::Relief || (n.feature_lines.empty() && n.hard_bumps.empty())) continue;
    const std::optional<Affine> world = localToWorld(tree, id);
    if (!world) continue;
    const auto surf = blobtree::ReliefSurface::of(n);
    const Vec3 ex = blobtree::normalize(n.plane_x);
    const Vec3 ey = blobtree::normalize(n.plane_y - ex * blobtree::dot(n.plane_y, ex));
    const Vec3 ez = blobtree::cross(ex, ey);
    const double half = 0.5 * n.thickness * surf->size(), step = surf->size() / 200;
    // A plane polyline, resampled every S/200, on the upper (+1) or lower (-1) sheet: the
    // sheet lies t/2 from the height surface along its normal, so t/2 sqrt(1 + |grad φ|²)
    // above or below it.
    // Points past the rim (within t/2 of the boundary, where the sheets round into the wall)
    // split the curve.
    auto lay = [&](const std::vector<Vec2>& pts, bool closed, double side) {
      std::vector<Vec2> q;
      const std::size_t m = closed ? pts.size() : pts.size() - 1;
      for (std::size_t i = 0; i < m; ++i) {
        const Vec2 a = pts[i], b = pts[(i + 1) % pts.size()];
        const int k = std::max(1, int(std::ceil(blobtree::length(b - a) / step)));
        for (int j = 0; j < k; ++j) q.push_back(a + (b - a) * (double(j) / k));
      }
      q.push_back(closed ? pts.front() : pts.back());
      SurfaceCurve c;
      bool whole = true;
      auto flush = [&] {
        if (c.points.size() >= 2) out.push_back(c);
        c.points.clear();
      };
      for (const Vec2& p : q) {
        if (surf->region().signedDistance(p) >= -half) {
          whole = false;
          flush();
          continue;
        }
        Vec2 g;
        const double z = surf->height(p, &g) + side * half * std::sqrt(1 + blobtree::dot(g, g));
        c.points.push_back(world->apply(n.center + ex * p.x + ey * p.y + ez * z));
      }
      if (closed && whole && c.points.size() >= 3) {
        c.points.pop_back();  // the first point again
        c.closed = true;
      }
      flush();
    };
    for (double side : {1.0, -1.0}) {
      for (const auto& l : n.feature_lines) lay(l.points, false, side);
      for (const auto& b : n.hard_bumps) lay(b.points, true, side);
    }
  }
  return out;
}

}  // namespace blot::npr
