// How a sketched primitive joins the model: shared by the sketcher's actions.
#pragma once

#include "blot/blobtree/edit.h"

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

}  // namespace blot::sketch::detail
