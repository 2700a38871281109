#include "blot/blobtree/edit.h"

#include <algorithm>
#include <exception>

#include "blot/blobtree/error.h"
#include "derived.h"

namespace blot::blobtree {

namespace {

std::string nodeRef(NodeId id) { return "node " + std::to_string(id); }

// The node snapshots of the latest steps of each history keep what was built for them (the
// derived data they share with the tree they came from), so undoing or redoing those rebuilds
// nothing; older steps keep parameters only, so that a long history of shape edits does not
// hold a template or a factorisation per step.
constexpr std::size_t kStepsWithDerived = 8;

template <class Steps>
void forgetOldDerived(Steps& steps) {
  if (steps.size() <= kStepsWithDerived) return;
  for (auto& c : steps[steps.size() - 1 - kStepsWithDerived].changes) {
    if (c.before) c.before->derived = {};
    if (c.after) c.after->derived = {};
  }
}

}  // namespace

EditHistory::Guard::Guard(EditHistory& hist) : h(hist), exceptions(std::uncaught_exceptions()) {}
EditHistory::Guard::~Guard() {
  if (std::uncaught_exceptions() > exceptions) h.abortCurrent();
}

void EditHistory::abortCurrent() {
  if (!current_) return;
  Transaction t = std::move(*current_);
  current_.reset();
  groupDepth_ = 0;
  for (Change& c : t.changes) c.after = tree_.find(c.id) ? std::optional<Node>(tree_.node(c.id)) : std::nullopt;
  apply(t, false);
}

void EditHistory::open(const char* label) {
  if (!current_) {
    current_ = Transaction{};
    current_->label = label;
    current_->rootBefore = tree_.root();
  }
}

EditResult EditHistory::close(EditResult r) {
  current_->dirty.extend(r.dirty);
  if (groupDepth_ > 0) return r;
  // Finish the transaction: record every touched node's state after the edit.
  Transaction t = std::move(*current_);
  current_.reset();
  for (Change& c : t.changes)
    if (const Node* n = tree_.find(c.id)) c.after = *n;
  t.rootAfter = tree_.root();
  if (!t.changes.empty() || t.rootBefore != t.rootAfter) {
    undo_.push_back(std::move(t));
    forgetOldDerived(undo_);
    redo_.clear();
  }
  return r;
}

void EditHistory::touch(NodeId id) {
  for (const Change& c : current_->changes)
    if (c.id == id) return;
  Change c{id, std::nullopt, std::nullopt};
  if (const Node* n = tree_.find(id)) c.before = *n;
  current_->changes.push_back(std::move(c));
}

void EditHistory::structureDirty(NodeId parent, Box3& dirty) const {
  const Node* n = tree_.find(parent);
  if (n && (n->type == NodeType::Intersection || n->type == NodeType::Difference))
    dirty.extend(tree_.worldBounds(parent));
}

void EditHistory::detach(NodeId id, Box3& dirty) {
  NodeId p = tree_.parentOf(id);
  if (p == kNoNode) {
    if (tree_.root() == id) tree_.setRoot(kNoNode);
    return;
  }
  touch(p);
  structureDirty(p, dirty);
  Node pn = tree_.node(p);
  pn.children.erase(std::remove(pn.children.begin(), pn.children.end(), id), pn.children.end());
  tree_.put(pn);  // refresh parent links
  if (pn.children.empty()) {
    // An operator without children has no meaning: remove it as well.
    detach(p, dirty);
    tree_.erase(p);
  } else {
    structureDirty(p, dirty);
  }
}

void EditHistory::attach(NodeId id, NodeId parent, std::size_t index, Box3& dirty) {
  touch(parent);
  structureDirty(parent, dirty);
  Node pn = tree_.node(parent);
  std::size_t at = std::min(index, pn.children.size());
  pn.children.insert(pn.children.begin() + std::ptrdiff_t(at), id);
  tree_.put(pn);
  structureDirty(parent, dirty);
}

EditResult EditHistory::add(NodeId parent, Node node, std::size_t index) {
  // Validate everything before changing anything.
  if (!isPrimitive(node.type))
    throw Error("add: " + std::string(nodeTypeName(node.type)) +
                " is an operator; insert operators with wrap() so they always have a child");
  node.children.clear();
  validateNode(node);
  // What only a build can find (a curve without interior) rejects the edit too; the built
  // objects stay with the node.
  detail::renewDerived(node, nullptr);
  detail::buildDerived(node);
  if (node.id != kNoNode && tree_.contains(node.id))
    throw Error("add: id " + std::to_string(node.id) + " is already used");
  if (parent == kNoNode) {
    if (!tree_.empty()) throw Error("add: the tree has a root; give a parent");
  } else {
    const Node& pn = tree_.node(parent);
    NodeClass c = nodeClass(pn.type);
    if (c == NodeClass::Primitive) throw Error("add: " + nodeRef(parent) + " is a primitive");
    if (c == NodeClass::Warp && !pn.children.empty())
      throw Error("add: " + nodeRef(parent) + " is a warp and already has its one child");
  }
  if (tree_.depth() >= Tree::kMaxDepth && parent != kNoNode)
    throw Error("add: the tree would be deeper than " + std::to_string(Tree::kMaxDepth) + " levels");

  open("add");
  Guard guard(*this);
  if (node.id == kNoNode) node.id = tree_.allocateId();
  else tree_.reserveId(node.id);
  NodeId id = node.id;
  Box3 dirty;
  touch(id);
  tree_.put(node);
  if (parent == kNoNode) {
    tree_.setRoot(id);
  } else {
    attach(id, parent, index, dirty);
  }
  dirty.extend(tree_.worldBounds(id));
  return close({dirty, id});
}

EditResult EditHistory::wrap(NodeId target, Node op) {
  const Node& t = tree_.node(target);
  (void)t;
  if (isPrimitive(op.type)) throw Error("wrap: " + std::string(nodeTypeName(op.type)) + " is a primitive");
  op.children.clear();
  validateNode(op);
  if (op.id != kNoNode && tree_.contains(op.id))
    throw Error("wrap: id " + std::to_string(op.id) + " is already used");
  if (tree_.depth() >= Tree::kMaxDepth)
    throw Error("wrap: the tree would be deeper than " + std::to_string(Tree::kMaxDepth) + " levels");

  open("wrap");
  Guard guard(*this);
  Box3 before = tree_.worldBounds(target);
  if (op.id == kNoNode) op.id = tree_.allocateId();
  else tree_.reserveId(op.id);
  NodeId id = op.id;
  NodeId parent = tree_.parentOf(target);
  touch(id);
  op.children = {target};
  if (parent == kNoNode) {
    tree_.put(op);
    tree_.setRoot(id);
  } else {
    touch(parent);
    Node pn = tree_.node(parent);
    std::replace(pn.children.begin(), pn.children.end(), target, id);
    tree_.put(op);
    tree_.put(pn);
  }
  // A blend or union of one child, with no transform or colour of its own, is its child's
  // field exactly: wrapping in one changes nothing that caches or the mesher keep.
  const Node& w = tree_.node(id);
  const bool identity = (w.type == NodeType::Blend || w.type == NodeType::Union) && !w.transform && !w.color;
  Box3 dirty;
  if (!identity) dirty = before, dirty.extend(tree_.worldBounds(id));
  return close({dirty, id});
}

EditResult EditHistory::remove(NodeId id) {
  tree_.node(id);  // throws for an unknown id
  open("remove");
  Guard guard(*this);
  Box3 dirty = tree_.worldBounds(id);
  for (NodeId n : tree_.subtree(id)) touch(n);
  detach(id, dirty);
  for (NodeId n : tree_.subtree(id)) tree_.erase(n);
  return close({dirty, id});
}

EditResult EditHistory::reparent(NodeId id, NodeId newParent, std::size_t index) {
  tree_.node(id);
  const Node& np = tree_.node(newParent);
  if (tree_.parentOf(id) == kNoNode) throw Error("reparent: the root has no parent to leave");
  auto sub = tree_.subtree(id);
  if (std::find(sub.begin(), sub.end(), newParent) != sub.end())
    throw Error("reparent: " + nodeRef(newParent) + " is inside the subtree being moved");
  NodeClass c = nodeClass(np.type);
  if (c == NodeClass::Primitive) throw Error("reparent: " + nodeRef(newParent) + " is a primitive");
  if (c == NodeClass::Warp && !np.children.empty() && tree_.parentOf(id) != newParent)
    throw Error("reparent: " + nodeRef(newParent) + " is a warp and already has its one child");
  // Moving id away collapses the chain of single-child ancestors above it; the new parent
  // must not be one of them.
  for (NodeId a = tree_.parentOf(id); a != kNoNode && tree_.node(a).children.size() == 1;
       a = tree_.parentOf(a))
    for (NodeId b = newParent; b != kNoNode; b = tree_.parentOf(b))
      if (a == b) throw Error("reparent: would leave " + nodeRef(a) + " without children");

  open("reparent");
  Guard guard(*this);
  Box3 dirty = tree_.worldBounds(id);
  detach(id, dirty);
  // (The checks above guarantee that collapsing did not remove the new parent.)
  attach(id, newParent, index, dirty);
  dirty.extend(tree_.worldBounds(id));
  return close({dirty, id});
}

EditResult EditHistory::replace(const char* label, Node n, bool fieldChanges) {
  validateNode(n);  // throws before any change
  // Built before the change too, keeping what the node's parameters still share with its
  // current record (a move keeps the template).
  detail::renewDerived(n, tree_.find(n.id));
  detail::buildDerived(n);
  open(label);
  Guard guard(*this);
  NodeId id = n.id;
  Box3 dirty = fieldChanges ? tree_.worldBounds(id) : Box3{};
  touch(id);
  tree_.put(std::move(n));
  if (fieldChanges) dirty.extend(tree_.worldBounds(id));
  return close({dirty, id});
}

EditResult EditHistory::setParam(NodeId id, std::string_view key, const ParamValue& value) {
  Node n = tree_.node(id);
  const ParamSpec* spec = findParam(n.type, key);
  if (!spec)
    throw Error("setParam: a " + std::string(nodeTypeName(n.type)) + " node has no parameter \"" +
                std::string(key) + "\"");
  blobtree::setParam(n, *spec, value);  // validates; throws before any change
  return replace("set parameter", std::move(n), true);
}

EditResult EditHistory::setColor(NodeId id, std::optional<Color> color) {
  Node n = tree_.node(id);
  n.color = color;
  return replace("set colour", std::move(n), true);
}

EditResult EditHistory::setName(NodeId id, std::string name) {
  Node n = tree_.node(id);
  n.name = std::move(name);
  return replace("rename", std::move(n), false);  // the field does not change
}

EditResult EditHistory::setTransform(NodeId id, std::optional<Transform> t) {
  Node n = tree_.node(id);
  n.transform = t;
  return replace("set transform", std::move(n), true);
}

void EditHistory::beginGroup(std::string label) {
  if (groupDepth_++ == 0) {
    open("group");
    current_->label = std::move(label);
  }
}

EditResult EditHistory::endGroup() {
  if (groupDepth_ == 0) throw Error("endGroup without beginGroup");
  EditResult r{current_->dirty, kNoNode};
  --groupDepth_;
  close({});
  return r;
}

void EditHistory::cancelGroup() {
  if (groupDepth_ == 0) throw Error("cancelGroup without beginGroup");
  groupDepth_ = 0;
  Transaction t = std::move(*current_);
  current_.reset();
  for (Change& c : t.changes)
    if (const Node* n = tree_.find(c.id)) c.after = *n;
  apply(t, false);
}

void EditHistory::apply(const Transaction& t, bool forward) {
  for (const Change& c : t.changes) {
    const std::optional<Node>& s = forward ? c.after : c.before;
    if (s) tree_.put(*s);
    else tree_.erase(c.id);
  }
  tree_.setRoot(forward ? t.rootAfter : t.rootBefore);
  tree_.relink();
}

EditResult EditHistory::step(bool forward) {
  const char* what = forward ? "redo" : "undo";
  if (groupDepth_ > 0) throw Error(std::string(what) + " inside an edit group");
  auto& from = forward ? redo_ : undo_;
  auto& to = forward ? undo_ : redo_;
  if (from.empty()) throw Error(std::string("nothing to ") + what);
  Transaction t = std::move(from.back());
  from.pop_back();
  apply(t, forward);
  EditResult r{t.dirty, kNoNode};
  to.push_back(std::move(t));
  forgetOldDerived(to);
  return r;
}

}  // namespace blot::blobtree
