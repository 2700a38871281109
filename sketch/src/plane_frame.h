// Planes the sketcher draws on: a node's sketch plane, a drawing board, and where a pixel's
// ray meets them. Shared by the sketcher's actions.
#pragma once

#include <algorithm>
#include <cmath>
#include <optional>

#include "blot/blobtree/error.h"
#include "blot/blobtree/node.h"
#include "blot/sketch/stroke_file.h"
#include "blot/view/view.h"

namespace blot::sketch::detail {

// A plane in 3D with an orthonormal in-plane frame (the node's origin, x_axis, y_axis).
struct PlaneFrame {
  Vec3 origin, x, y;
  // A planar node's frame: origin, x_axis and y_axis made orthonormal (Gram-Schmidt).
  static PlaneFrame of(const blobtree::Node& n) {
    const Vec3 ex = blobtree::normalize(n.plane_x);
    return {n.center, ex, blobtree::normalize(n.plane_y - ex * blobtree::dot(n.plane_y, ex))};
  }
  Vec3 normal() const { return blobtree::cross(x, y); }
  Vec2 coords(const Vec3& w) const { return {blobtree::dot(w - origin, x), blobtree::dot(w - origin, y)}; }
  Vec3 point(const Vec2& c) const { return origin + x * c.x + y * c.y; }
  Vec3 point(const Vec2& c, double height) const { return point(c) + normal() * height; }
};

// Rounds plane coordinates to 6 significant digits of the curve's size, so saved files stay
// short and read back exactly (k / 10^d is the double nearest the decimal).
inline void roundCurve(blobtree::Contours& curve) {
  blobtree::Box2 b;
  for (const auto& c : curve)
    for (const auto& p : c) b.extend(p);
  const double side = std::max({b.size().x, b.size().y, 1e-300});
  const double inv = std::pow(10.0, 5 - std::floor(std::log10(side)));
  for (auto& c : curve)
    for (auto& p : c) p = {std::round(p.x * inv) / inv, std::round(p.y * inv) / inv};
}

// Where a pixel's ray meets a plane (any orientation); nothing if parallel or behind.
inline std::optional<Vec3> hitPlane(const ViewRays& rays, const Vec2& px, const PlaneFrame& f) {
  Ray r = rays.ray(px.x, px.y);
  const Vec3 n = f.normal();
  double den = blobtree::dot(r.dir, n);
  if (std::abs(den) < 1e-9) return std::nullopt;
  double t = blobtree::dot(f.origin - r.origin, n) / den;
  if (!(t > 0)) return std::nullopt;
  return r.at(t);
}

// A drawing board's plane as a frame: x along the view's right laid on it, y completing a
// frame whose normal (its third axis) faces the viewer. Throws blot::Error when the board is
// seen edge-on.
inline PlaneFrame boardFrame(const DrawingBoard& board, const ViewRays& rays) {
  Vec3 nv = blobtree::normalize(board.normal);
  if (blobtree::dot(nv, rays.forward()) > 0) nv = -nv;
  if (blobtree::dot(nv, rays.forward()) > -0.05)
    throw Error("the drawing board is edge-on to this view; turn the view or the board");
  const Vec3 x = blobtree::normalize(rays.right() - nv * blobtree::dot(rays.right(), nv));
  return {board.point, x, blobtree::cross(nv, x)};
}

// The map from node `id`'s own coordinates to world space: the transforms of the node and of
// its ancestors (transform nodes too) composed; nothing when a twist, taper or bend above it
// bends space. A mirror above keeps the drawn copy where it was drawn, so it adds nothing.
inline std::optional<blobtree::Affine> localToWorld(const blobtree::Tree& tree, blobtree::NodeId id) {
  blobtree::Affine a{blobtree::Mat3::identity(), Vec3{0, 0, 0}};
  for (blobtree::NodeId n = id; n != blobtree::kNoNode; n = tree.parentOf(n)) {
    const blobtree::Node& an = tree.node(n);
    if (n != id && blobtree::nodeClass(an.type) == blobtree::NodeClass::Warp && an.type != blobtree::NodeType::Transform &&
        an.type != blobtree::NodeType::Mirror)
      return std::nullopt;
    if (an.transform) a = an.transform->matrix() * a;
  }
  return a;
}

// A node's sketch plane seen from world space: its frame in the node's own coordinates and
// the maps between those and world space, so that a stroke meets the plane where the node
// now is (moved, rotated or scaled since it was drawn) and lands in the node's own frame.
struct WorldPlane {
  PlaneFrame local;
  blobtree::Affine toWorld, toLocal;
  // The plane in world space (its axes mapped, so not unit under a scale; hitPlane needs
  // only the plane).
  PlaneFrame world() const { return {toWorld.apply(local.origin), toWorld.linear * local.x, toWorld.linear * local.y}; }
  // The plane coordinates of a world point, and the world point of plane coordinates at a
  // height along the plane's normal (both in the node's own units).
  Vec2 coords(const Vec3& w) const { return local.coords(toLocal.apply(w)); }
  Vec3 point(const Vec2& c, double height = 0) const { return toWorld.apply(local.point(c) + local.normal() * height); }
  // A world direction in the node's own coordinates, unit length.
  Vec3 direction(const Vec3& d) const { return blobtree::normalize(toLocal.linear * d); }
  // Node `id`'s plane (a planar node's origin, x_axis and y_axis), or nothing under a warp
  // that bends space.
  static std::optional<WorldPlane> of(const blobtree::Tree& tree, blobtree::NodeId id) {
    const auto a = localToWorld(tree, id);
    if (!a) return std::nullopt;
    return WorldPlane{PlaneFrame::of(tree.node(id)), *a, a->inverse()};
  }
};

// Whether neither node `id` nor an ancestor has been moved or warped since it was drawn, so
// its coordinates (a sketch plane, a tube's points) are world ones. A mirror above keeps the
// drawn copy where it was drawn.
inline bool inWorldFrame(const blobtree::Tree& tree, blobtree::NodeId id) {
  for (blobtree::NodeId a = id; a != blobtree::kNoNode; a = tree.parentOf(a)) {
    const blobtree::Node& an = tree.node(a);
    if (an.transform || (an.type != blobtree::NodeType::Transform && an.type != blobtree::NodeType::Mirror &&
                         blobtree::nodeClass(an.type) == blobtree::NodeClass::Warp))
      return false;
  }
  return true;
}

}  // namespace blot::sketch::detail
