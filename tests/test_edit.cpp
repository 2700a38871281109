// Edit transactions: invariants after every edit, exact undo/redo, dirty boxes that cover
// every change of the field, and rejected edits that change nothing.
#include <gtest/gtest.h>

#include "blot/blobtree/edit.h"
#include "blot/blobtree/error.h"
#include "blot/blobtree/eval_reference.h"
#include "tree_gen.h"

using namespace blot::blobtree;
using blot::test::TreeGen;

namespace {

std::vector<NodeId> allIds(const Tree& t) { return t.empty() ? std::vector<NodeId>{} : t.subtree(t.root()); }

// One random edit; returns false if the chosen edit was not applicable.
bool randomEdit(EditHistory& h, TreeGen& g, EditResult& r) {
  const Tree& t = h.tree();
  auto ids = allIds(t);
  if (ids.empty()) {
    r = h.add(kNoNode, g.primitive());
    return true;
  }
  NodeId id = ids[g.pick(int(ids.size()))];
  const Node& n = t.node(id);
  switch (g.pick(7)) {
    case 0: {
      std::vector<NodeId> ops;
      for (NodeId x : ids)
        if (nodeClass(t.node(x).type) == NodeClass::Operator) ops.push_back(x);
      if (ops.empty()) return false;
      r = h.add(ops[g.pick(int(ops.size()))], g.primitive(), std::size_t(g.pick(3)));
      return true;
    }
    case 1:
      if (ids.size() < 3) return false;
      r = h.remove(id);
      return true;
    case 2: {
      Node op = makeNode(std::array{NodeType::Blend, NodeType::Union, NodeType::Difference,
                                    NodeType::Twist}[g.pick(4)]);
      op.rate = 0.5;
      r = h.wrap(id, op);
      return true;
    }
    case 3:
      if (!isPrimitive(n.type)) return false;
      r = h.setParam(id, "radius", g.uni(0.3, 1.2));
      return true;
    case 4: {
      r = h.setTransform(id, g.transform(true).value_or(Transform{}));
      return true;
    }
    case 5: {
      std::vector<NodeId> ops;
      auto sub = t.subtree(id);
      for (NodeId x : ids)
        if (nodeClass(t.node(x).type) == NodeClass::Operator &&
            std::find(sub.begin(), sub.end(), x) == sub.end())
          ops.push_back(x);
      if (ops.empty() || t.parentOf(id) == kNoNode) return false;
      try {
        r = h.reparent(id, ops[g.pick(int(ops.size()))]);
      } catch (const blot::Error&) {
        return false;  // would empty an ancestor of the target: correctly refused
      }
      return true;
    }
    default:
      r = h.setColor(id, Color{g.uni(0, 1), g.uni(0, 1), g.uni(0, 1)});
      return true;
  }
}

}  // namespace

TEST(Edit, RandomEditsKeepInvariantsAndUndoRedoExactly) {
  for (unsigned seed = 1; seed <= 15; ++seed) {
    TreeGen g(seed);
    Tree tree = g.tree(3);
    EditHistory h(tree);
    std::vector<Tree> states{tree};
    for (int step = 0; step < 40; ++step) {
      EditResult r;
      if (!randomEdit(h, g, r)) continue;
      ASSERT_NO_THROW(tree.checkInvariants()) << "seed " << seed << " step " << step;
      states.push_back(tree);
    }
    ASSERT_EQ(h.undoCount() + 1, states.size());
    for (std::size_t i = states.size() - 1; i > 0; --i) {
      h.undo();
      ASSERT_EQ(tree, states[i - 1]) << "seed " << seed << " undo to state " << i - 1;
      ASSERT_NO_THROW(tree.checkInvariants());
    }
    EXPECT_THROW(h.undo(), blot::Error);
    for (std::size_t i = 1; i < states.size(); ++i) {
      h.redo();
      ASSERT_EQ(tree, states[i]) << "seed " << seed << " redo to state " << i;
    }
    EXPECT_THROW(h.redo(), blot::Error);
  }
}

TEST(Edit, DirtyBoxCoversEveryChangeOfTheField) {
  int changedPoints = 0;
  for (unsigned seed = 1; seed <= 15; ++seed) {
    TreeGen g(seed + 100);
    Tree tree = g.tree(3);
    EditHistory h(tree);
    for (int step = 0; step < 25; ++step) {
      Tree before = tree;
      EditResult r;
      if (!randomEdit(h, g, r)) continue;
      ReferenceEvaluator eb(before), ea(tree);
      Box3 region = before.worldBounds();
      region.extend(tree.worldBounds());
      region = region.grown(0.1);
      for (int i = 0; i < 300; ++i) {
        Vec3 p{g.uni(region.lo.x, region.hi.x), g.uni(region.lo.y, region.hi.y), g.uni(region.lo.z, region.hi.z)};
        if (eb.value(p) != ea.value(p)) {
          ++changedPoints;
          ASSERT_TRUE(r.dirty.contains(p)) << "seed " << seed << " step " << step << " "
                                           << (h.undoCount() ? "" : "");
        }
      }
      // Undo reports the same box, and restores the field.
      EditResult u = h.undo();
      EXPECT_EQ(u.dirty, r.dirty);
      EXPECT_EQ(tree, before);
      h.redo();
    }
  }
  EXPECT_GT(changedPoints, 1000);
}

TEST(Edit, RejectedEditsChangeNothing) {
  TreeGen g(3);
  Tree tree = g.tree(3);
  EditHistory h(tree);
  Tree before = tree;
  NodeId prim = kNoNode, op = kNoNode;
  for (NodeId id : tree.subtree(tree.root())) {
    if (isPrimitive(tree.node(id).type)) prim = id;
    else if (nodeClass(tree.node(id).type) == NodeClass::Operator) op = id;
  }
  ASSERT_NE(prim, kNoNode);
  EXPECT_THROW(h.setParam(prim, "radius", -1.0), blot::Error);
  EXPECT_THROW(h.setParam(prim, "radius", std::nan("")), blot::Error);
  EXPECT_THROW(h.setParam(prim, "no_such_key", 1.0), blot::Error);
  EXPECT_THROW(h.setParam(prim, "radius", Vec3{1, 2, 3}), blot::Error);
  EXPECT_THROW(h.setColor(prim, Color{2, 0, 0}), blot::Error);
  Transform bad;
  bad.scale = {1, 0, 1};
  EXPECT_THROW(h.setTransform(prim, bad), blot::Error);
  EXPECT_THROW(h.add(prim, g.primitive()), blot::Error);  // a primitive has no children
  EXPECT_THROW(h.add(kNoNode, g.primitive()), blot::Error);  // the tree has a root
  EXPECT_THROW(h.add(tree.root(), makeNode(NodeType::Blend)), blot::Error);
  EXPECT_THROW(h.remove(987654), blot::Error);
  EXPECT_THROW(h.reparent(tree.root(), prim), blot::Error);
  if (op != kNoNode && op != tree.root()) {
    EXPECT_THROW(h.reparent(tree.parentOf(op), op), blot::Error);  // into its own subtree
  }
  Node bend = makeNode(NodeType::Bend);
  bend.rate = 10;  // 10 rad over a range of 2: more than half a turn
  EXPECT_THROW(h.wrap(prim, bend), blot::Error);
  EXPECT_EQ(tree, before);
  EXPECT_FALSE(h.canUndo());
}

TEST(Edit, RemovingTheLastChildRemovesItsOperator) {
  Tree tree;
  EditHistory h(tree);
  NodeId a = h.add(kNoNode, makeNode(NodeType::Point)).id;
  NodeId blend = h.wrap(a, makeNode(NodeType::Blend)).id;
  NodeId b = h.add(blend, makeNode(NodeType::Segment)).id;
  NodeId u = h.wrap(b, makeNode(NodeType::Union)).id;
  EXPECT_EQ(tree.root(), blend);
  EXPECT_EQ(tree.parentOf(u), blend);
  h.remove(b);  // the union is left childless and goes too
  EXPECT_FALSE(tree.contains(u));
  EXPECT_EQ(tree.node(blend).children, std::vector<NodeId>{a});
  tree.checkInvariants();
  h.remove(a);  // ... and so does the root blend: the tree is empty
  EXPECT_TRUE(tree.empty());
  EXPECT_EQ(tree.size(), 0u);
  h.undo();
  h.undo();
  EXPECT_TRUE(tree.contains(u));
  tree.checkInvariants();
}

TEST(Edit, GroupsUndoAsOneStepAndIdsStayStable) {
  Tree tree;
  EditHistory h(tree);
  NodeId a = h.add(kNoNode, makeNode(NodeType::Point)).id;
  h.beginGroup("blend a new blob");
  NodeId blend = h.wrap(a, makeNode(NodeType::Blend)).id;
  Node s = makeNode(NodeType::Point);
  s.center = {1, 0, 0};
  NodeId b = h.add(blend, s).id;
  EditResult r = h.endGroup();
  EXPECT_TRUE(r.dirty.contains({1.5, 0, 0}));
  EXPECT_EQ(h.undoCount(), 2u);
  h.undo();
  EXPECT_EQ(tree.root(), a);
  EXPECT_FALSE(tree.contains(b));
  h.redo();
  EXPECT_EQ(tree.node(b).center, (Vec3{1, 0, 0}));
  // New ids never reuse old ones, even after undo.
  h.undo();
  NodeId c = h.wrap(a, makeNode(NodeType::Union)).id;
  EXPECT_GT(c, b);
}

TEST(Edit, CancelGroupRestoresTheTree) {
  TreeGen g(9);
  Tree tree = g.tree(3);
  Tree before = tree;
  EditHistory h(tree);
  h.beginGroup();
  h.wrap(tree.root(), makeNode(NodeType::Union));
  h.setName(tree.root(), "temp");
  h.cancelGroup();
  EXPECT_EQ(tree, before);
  EXPECT_FALSE(h.canUndo());
}
