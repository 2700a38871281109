// Oversketching (ShapeShop, Schmidt et al., SBIM 2005, §4: "oversketch a contour to edit
// it"; ALGORITHMS.md §5): an open stroke that starts and ends near the contour of the
// selected sketch primitive replaces the stretch of contour between its ends; the curve is
// set as one undoable edit, and the primitive's template is rebuilt from it.
#include <algorithm>
#include <cmath>

#include "blot/blobtree/error.h"
#include "blot/blobtree/relief_detail.h"
#include "blot/view/view.h"
#include "modeler.h"

namespace blot::app::gui {

namespace {

constexpr double kSnapPx = 24;  // the stroke's ends must be this close to the contour

}  // namespace

bool Modeler::oversketch(const std::vector<sketch::StrokeSample>& samples) {
  // Only a part whose handle is shown (chosen by a tap or in the panel) is oversketched.
  if (!handlePos() || samples.size() < 2) return false;
  const blobtree::Tree& tree = doc_.tree();
  const blobtree::Node& n = tree.node(tree_.selected());
  if (!blobtree::isPlanarPrimitive(n.type) || n.curve.empty()) return false;  // sketch primitives and reliefs
  // 1. The plane's frame in world space: the node's own transform and its ancestors'.
  blobtree::Affine toWorld = n.transform ? n.transform->matrix() : blobtree::Affine{};
  for (NodeId a = tree.parentOf(n.id); a != blobtree::kNoNode; a = tree.parentOf(a))
    if (const auto& t = tree.node(a).transform) toWorld = t->matrix() * toWorld;
  const blobtree::Affine toLocal = toWorld.inverse();
  const Vec3 ox = blobtree::normalize(n.plane_x), oy = blobtree::normalize(n.plane_y);
  auto world = [&](const blobtree::Vec2& c) { return toWorld.apply(n.center + ox * c.x + oy * c.y); };
  const view::ViewRays rays(view());
  // 2. The contour point nearest to each end of the stroke (on screen), on one contour.
  auto nearest = [&](P2 p, std::size_t& contour, std::size_t& index) {
    double best = 1e300;
    for (std::size_t k = 0; k < n.curve.size(); ++k)
      for (std::size_t j = 0; j < n.curve[k].size(); ++j) {
        const blobtree::Vec2 q = rays.project(world(n.curve[k][j]));
        const double d = distance(p, {q.x, q.y});
        if (d < best) best = d, contour = k, index = j;
      }
    return best;
  };
  std::size_t k0 = 0, i0 = 0, k1 = 0, i1 = 0;
  if (nearest({samples.front().x, samples.front().y}, k0, i0) > kSnapPx ||
      nearest({samples.back().x, samples.back().y}, k1, i1) > kSnapPx || k0 != k1 || i0 == i1)
    return false;
  // 3. The stroke on the primitive's plane: each sample's ray meets the plane (world), then
  //    into the plane's frame.
  const Vec3 planeO = toWorld.apply(n.center);
  const Vec3 normal = blobtree::normalize(blobtree::cross(toWorld.linear * ox, toWorld.linear * oy));
  std::vector<blobtree::Vec2> line;
  for (const auto& s : samples) {
    const view::Ray r = rays.ray(s.x, s.y);
    const double den = blobtree::dot(r.dir, normal);
    if (std::abs(den) < 1e-6) return false;  // the plane is seen edge on
    const Vec3 local = toLocal.apply(r.at(blobtree::dot(planeO - r.origin, normal) / den)) - n.center;
    const blobtree::Vec2 q{blobtree::dot(local, ox), blobtree::dot(local, oy)};
    if (line.empty() || std::hypot(q.x - line.back().x, q.y - line.back().y) > 1e-9) line.push_back(q);
  }
  // 4. Replace the shorter stretch between the ends: following the contour forwards from i0
  //    to i1, or backwards (the stroke then runs against the contour's direction).
  const std::vector<blobtree::Vec2>& c = n.curve[k0];
  const std::size_t m = c.size();
  const std::size_t forward = (i1 + m - i0) % m;  // contour steps from i0 to i1
  std::vector<blobtree::Vec2> out;
  if (forward <= m - forward) {
    // The stroke goes i0 -> i1 in the contour's direction; keep i1 .. i0 (exclusive).
    out = line;
    for (std::size_t j = (i1 + 1) % m; j != i0; j = (j + 1) % m) out.push_back(c[j]);
  } else {
    // The stroke replaces i1 -> i0; keep i0 .. i1 (exclusive), then the stroke reversed.
    for (std::size_t j = (i0 + 1) % m; j != i1; j = (j + 1) % m) out.push_back(c[j]);
    out.insert(out.end(), line.rbegin(), line.rend());
  }
  if (out.size() < 3) return false;
  blobtree::Contours curve = n.curve;
  curve[k0] = out;
  const NodeId id = n.id;
  try {
    // One undo step; a relief's details keep their world shapes if its size changes.
    doc_.changed((n.type == blobtree::NodeType::Relief ? blobtree::setReliefCurve(doc_.history(), id, curve)
                                                        : doc_.history().setParam(id, "curve", curve))
                     .dirty);
  } catch (const Error& e) {
    report(std::string("oversketch: ") + e.what());
    return true;
  }
  setStatus("Oversketched the contour of #" + std::to_string(id) + " (Undo restores it).");
  return true;
}

}  // namespace blot::app::gui
