// How a sketched primitive joins the model: shared by the sketcher's actions.
#pragma once

#include <algorithm>
#include <vector>

#include "blot/blobtree/edit.h"
#include "blot/blobtree/eval_reference.h"

namespace blot::sketch::detail {

// Adds `prim` under an operator of type `op` that holds `target`: into target itself when it
// is already such an operator (without a transform of its own), else by wrapping target.
// With no target (an empty tree) prim becomes the root.
inline blobtree::NodeId joinUnder(blobtree::EditHistory& h, blobtree::NodeId target, blobtree::NodeType op,
                                  blobtree::Node prim) {
  const blobtree::Tree& t = h.tree();
  if (target == blobtree::kNoNode) return h.add(blobtree::kNoNode, std::move(prim)).id;
  const blobtree::Node& tn = t.node(target);
  blobtree::NodeId parent = target;
  if (tn.type != op || tn.transform) parent = h.wrap(target, blobtree::makeNode(op)).id;
  return h.add(parent, std::move(prim)).id;
}

// How many of the points node n's own field reaches (is non-zero at): its buffer zone, for
// a primitive whose support is about twice its surface's distance from its skeleton.
inline std::size_t pointsInReach(const blobtree::Node& n, const std::vector<blobtree::Vec3>& points) {
  blobtree::Tree one;
  blobtree::Node c = n;
  c.id = 1;
  one.put(std::move(c));
  one.setRoot(1);
  one.relink();
  const blobtree::ReferenceEvaluator ev(one);
  return std::size_t(std::count_if(points.begin(), points.end(), [&](const blobtree::Vec3& p) { return ev.value(p) > 0; }));
}

}  // namespace blot::sketch::detail
