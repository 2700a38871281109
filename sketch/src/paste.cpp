#include "blot/sketch/paste.h"

#include "blot/blobtree/error.h"
#include "blot/view/surface_query.h"

namespace blot::sketch {

namespace {

using blobtree::EditHistory;
using blobtree::Node;
using blobtree::NodeId;
using blobtree::Vec3;
using view::Ray;

// Adds a copy of the subtree of `src` (from `from`, a snapshot of the tree) under operator
// `parent`; returns the copy's id. Primitives are added first and operators wrapped around
// them, as the edit history requires (an operator never lacks a child).
NodeId copyInto(EditHistory& h, const blobtree::Tree& from, NodeId src, NodeId parent, const Vec3& move, bool top) {
  Node n = from.node(src);
  n.id = blobtree::kNoNode;
  const std::vector<NodeId> kids = n.children;
  n.children.clear();
  if (top && !n.name.empty()) n.name += " copy";
  if (blobtree::isPrimitive(n.type)) {
    if (top) {
      if (n.transform) {
        n.transform->translate = n.transform->translate + move;
      } else {
        // Its own coordinates move: the plane's origin (sketched primitives, reliefs), the
        // centre (points, discs, rings), the points (segments, tubes, a patch's net) and a
        // patch's strokes.
        n.center = n.center + move;
        for (Vec3& p : n.points) p = p + move;
        for (auto& s : n.strokes)
          for (Vec3& p : s) p = p + move;
      }
    }
    return h.add(parent, std::move(n)).id;
  }
  // An operator or warp: its first child's copy, wrapped, then the other children.
  const NodeId first = copyInto(h, from, kids.front(), parent, Vec3{0, 0, 0}, false);
  if (top) {
    blobtree::Transform t = n.transform.value_or(blobtree::Transform{});
    t.translate = t.translate + move;
    n.transform = t;
  }
  const NodeId id = h.wrap(first, std::move(n)).id;
  for (std::size_t i = 1; i < kids.size(); ++i) copyInto(h, from, kids[i], id, Vec3{0, 0, 0}, false);
  return id;
}

}  // namespace

PasteResult pasteCopy(EditHistory& history, const view::ViewRays& rays, const blobtree::Tree& from, NodeId source,
                      const blobtree::Vec2& px) {
  // The source as it is now, whatever the edits below add to the model (it may be the model).
  const blobtree::Tree snapshot = from;
  if (!snapshot.contains(source)) throw Error("paste: node " + std::to_string(source) + " is not in the copied model");
  const blobtree::Box3 b = snapshot.worldBounds(source);
  if (b.isEmpty()) throw Error("paste: #" + std::to_string(source) + " is empty (no bounds) and cannot be placed");
  const Vec3 anchor = (b.lo + b.hi) * 0.5;
  // 1. Where it goes: the surface under the pointer, else the view plane through the
  //    original's centre.
  PasteResult r;
  Vec3 to = rays.onViewPlane(px.x, px.y, anchor);
  const blobtree::Tree& model = history.tree();
  if (!model.empty()) {
    const view::SurfaceQuery surface(model);
    const Ray ray = rays.ray(px.x, px.y);
    if (auto t = surface.cast(ray)) to = ray.at(*t), r.onSurface = true;
  }
  r.offset = to - anchor;
  // 2. The copy, united with the model, one undo step.
  history.beginGroup("paste");
  try {
    if (model.empty()) {
      // Into an empty model: the copy is the model (its first primitive the root).
      r.copy = copyInto(history, snapshot, source, blobtree::kNoNode, r.offset, true);
    } else {
      const NodeId root = model.root();
      const Node& rn = model.node(root);
      NodeId parent = root;
      if (rn.type != blobtree::NodeType::Union || rn.transform)
        parent = history.wrap(root, blobtree::makeNode(blobtree::NodeType::Union)).id;
      r.copy = copyInto(history, snapshot, source, parent, r.offset, true);
    }
    r.dirty = history.endGroup().dirty;
  } catch (const Error&) {
    // A failed edit may have abandoned the group already (the history's guard).
    try {
      history.cancelGroup();
    } catch (const Error&) {
    }
    throw;
  }
  return r;
}

}  // namespace blot::sketch
