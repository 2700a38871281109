// Derived data per node revision (blobtree/src/derived.h): a planar node's template and field
// object, a relief's height field, and every node's bounds and Lipschitz bound are built once
// per revision, shared by the programs and evaluators made from a tree and by its copies,
// rebuilt after an edit of that node only, and followed by its ancestors; validation builds
// nothing and names the offending key.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <thread>
#include <vector>

#include "blot/blobtree/edit.h"
#include "blot/blobtree/error.h"
#include "blot/blobtree/eval_reference.h"
#include "blot/blobtree/program.h"
#include "blot/blobtree/relief.h"
#include "blot/blobtree/scene.h"
#include "derived.h"
#include "sketch_primitive.h"
#include "tree_helpers.h"

using namespace blot::blobtree;

namespace {

using blot::test::circle;

// Snapshot of the build counters, to count what one step builds.
struct Counts {
  std::size_t templates, factorisations, surfaces, fields, bounds, lipschitz;
  static Counts now() {
    const auto& c = detail::derivedCounters();
    return {c.templates.load(), c.factorisations.load(), c.surfaces.load(), c.fields.load(), c.bounds.load(),
            c.lipschitz.load()};
  }
  Counts since(const Counts& before) const {
    return {templates - before.templates, factorisations - before.factorisations, surfaces - before.surfaces,
            fields - before.fields, bounds - before.bounds, lipschitz - before.lipschitz};
  }
};

Node inflation(Vec2 c, double r) {
  Node n = makeNode(NodeType::Inflation);
  n.curve = {circle(c, r, 48)};
  n.radius = 0.2;
  n.grid = 64;
  return n;
}

// A blend of three inflations (ids 2, 3, 4) under a transform (id 1).
Tree threeParts() {
  Tree t;
  Node top = makeNode(NodeType::Transform);
  top.id = 1;
  top.children = {5};
  Node blend = makeNode(NodeType::Blend);
  blend.id = 5;
  for (int i = 0; i < 3; ++i) {
    Node p = inflation({1.2 * i, 0.1 * i}, 0.5 + 0.1 * i);
    p.id = NodeId(2 + i);
    blend.children.push_back(p.id);
    t.put(p);
  }
  t.put(blend);
  t.put(top);
  t.setRoot(1);
  t.relink();
  t.checkInvariants();
  return t;
}

const detail::PlanarField* fieldOf(const Tree& t, NodeId id) { return detail::planarField(t.node(id)).get(); }

}  // namespace

TEST(Derived, BuiltOncePerRevisionAndSharedByProgramsEvaluatorsAndCopies) {
  const Counts c0 = Counts::now();
  Tree t = threeParts();
  EXPECT_EQ(Counts::now().since(c0).templates, 0u) << "putting nodes in a tree builds nothing";
  const Program a = Program::compile(t);
  Counts d = Counts::now().since(c0);
  EXPECT_EQ(d.templates, 3u);
  EXPECT_EQ(d.fields, 3u);
  EXPECT_EQ(d.bounds, t.size()) << "each node's local bounds once";
  EXPECT_EQ(d.lipschitz, t.size()) << "each node's Lipschitz bound once";
  // A second program, a reference evaluator and a program of a copy build nothing more.
  const Counts c1 = Counts::now();
  const Program b = Program::compile(t);
  ReferenceEvaluator e(t);
  const Tree copy = t;
  const Program c = Program::compile(copy);
  d = Counts::now().since(c1);
  EXPECT_EQ(d.templates, 0u);
  EXPECT_EQ(d.fields, 0u);
  EXPECT_EQ(d.bounds, 0u);
  EXPECT_EQ(d.lipschitz, 0u);
  EXPECT_EQ(fieldOf(t, 3), fieldOf(copy, 3)) << "the copy shares the built object";
  EXPECT_EQ(a.lipschitz(), c.lipschitz());
  for (double x : {-0.3, 0.4, 1.3, 2.5}) EXPECT_NEAR(a.value({x, 0.1, 0.05}), e.value({x, 0.1, 0.05}), 1e-5);
  (void)b;
}

TEST(Derived, ConcurrentReadersOfCopiesBuildEachObjectOnce) {
  Tree t = threeParts();
  const Counts c0 = Counts::now();
  std::vector<Tree> copies(4, t);
  std::vector<std::thread> threads;
  std::vector<double> L(copies.size());
  for (std::size_t i = 0; i < copies.size(); ++i)
    threads.emplace_back([&, i] { L[i] = Program::compile(copies[i]).lipschitz(); });
  for (auto& th : threads) th.join();
  const Counts d = Counts::now().since(c0);
  EXPECT_EQ(d.templates, 3u);
  EXPECT_EQ(d.fields, 3u);
  EXPECT_EQ(d.lipschitz, t.size());
  for (double l : L) EXPECT_EQ(l, L[0]);
}

TEST(Derived, AnEditRebuildsThatNodeOnlyAndKeepsWhatItsParametersShare) {
  Tree t = threeParts();
  Program::compile(t);
  const detail::PlanarField* other = fieldOf(t, 4);
  const Template2D* shape = &static_cast<const detail::SketchPrimitive*>(fieldOf(t, 3))->shape();
  EditHistory h(t);
  // A move keeps the template and the field object (the transform is the node's own).
  Counts c0 = Counts::now();
  Transform moved;
  moved.translate = {0.3, 0, 0};
  h.setTransform(3, moved);
  Program::compile(t);
  Counts d = Counts::now().since(c0);
  EXPECT_EQ(d.templates, 0u);
  EXPECT_EQ(d.fields, 0u);
  EXPECT_EQ(d.bounds, 3u) << "the moved node, its blend and the transform above";
  // A width keeps the template and builds one field object.
  c0 = Counts::now();
  h.setParam(3, "width", 1.5);
  Program::compile(t);
  d = Counts::now().since(c0);
  EXPECT_EQ(d.templates, 0u);
  EXPECT_EQ(d.fields, 1u);
  EXPECT_EQ(&static_cast<const detail::SketchPrimitive*>(fieldOf(t, 3))->shape(), shape);
  // A new curve builds one template; the other parts keep theirs.
  c0 = Counts::now();
  h.setParam(3, "curve", Contours{circle({1.2, 0.1}, 0.45, 40)});
  Program::compile(t);
  d = Counts::now().since(c0);
  EXPECT_EQ(d.templates, 1u);
  EXPECT_EQ(d.fields, 1u);
  EXPECT_EQ(fieldOf(t, 4), other);
  // Undo brings back the earlier revision with what was built for it.
  c0 = Counts::now();
  h.undo();
  Program::compile(t);
  EXPECT_EQ(Counts::now().since(c0).templates, 0u);
  EXPECT_EQ(&static_cast<const detail::SketchPrimitive*>(fieldOf(t, 3))->shape(), shape);
  // Removing a part leaves the others' built objects alone.
  c0 = Counts::now();
  h.remove(2);
  Program::compile(t);
  EXPECT_EQ(Counts::now().since(c0).fields, 0u);
  EXPECT_EQ(fieldOf(t, 4), other);
}

TEST(Derived, AncestorBoundsAndLipschitzFollowAnEditOfADescendant) {
  Tree t = threeParts();
  const Box3 before = t.bounds(1);
  const double L0 = t.lipschitz(1);
  const Tree copy = t;
  EditHistory h(t);
  Transform far;
  far.translate = {5, 0, 0};
  h.setTransform(4, far);
  EXPECT_NEAR(t.bounds(1).hi.x, before.hi.x + 5, 1e-9) << "the root's box follows the moved part";
  EXPECT_NEAR(t.worldBounds().hi.x, before.hi.x + 5, 1e-9);
  EXPECT_EQ(copy.bounds(1).hi.x, before.hi.x) << "a copy made before the edit keeps its bounds";
  // A smaller support radius is a steeper field: the root's Lipschitz bound grows.
  h.setParam(2, "radius", 0.05);
  EXPECT_GT(t.lipschitz(1), L0);
  EXPECT_EQ(copy.lipschitz(1), L0);
  // The same as computed from scratch on a tree built anew from the same nodes.
  Tree fresh;
  for (NodeId id : t.subtree(t.root())) {
    Node n = t.node(id);
    n.derived = {};
    fresh.put(n);
  }
  fresh.setRoot(t.root());
  fresh.relink();
  EXPECT_EQ(fresh.bounds(1).lo, t.bounds(1).lo);
  EXPECT_EQ(fresh.bounds(1).hi, t.bounds(1).hi);
  EXPECT_EQ(fresh.lipschitz(1), t.lipschitz(1));
  // Low-level changes drop them too.
  t.mutableNode(2).radius = 0.5;
  Tree check = fresh;
  check.mutableNode(2).radius = 0.5;
  EXPECT_EQ(t.lipschitz(1), check.lipschitz(1));
  EXPECT_LT(t.lipschitz(1), fresh.lipschitz(1));
}

TEST(Derived, ANodeChangedByHandNeverReadsTheObjectsOfItsOldRevision) {
  Tree t = threeParts();
  const Box3 kept = detail::planarField(t.node(3))->bounds();
  Node m = t.node(3);  // shares the record's derived data
  m.curve = {circle({0, 3}, 0.5, 48)};
  const Box3 moved = detail::planarField(m)->bounds();
  EXPECT_GT(moved.lo.y, kept.hi.y) << "the copy's own curve, not the record's template";
  EXPECT_EQ(detail::planarField(t.node(3))->bounds().lo, kept.lo);
}

TEST(Derived, ValidationNamesTheKeyAndBuildsNothing) {
  const Counts c0 = Counts::now();
  auto keyOf = [](const Node& n) -> std::string {
    try {
      validateNode(n);
    } catch (const NodeError& e) {
      return e.key();
    }
    return "(valid)";
  };
  Node crossing = inflation({0, 0}, 1);
  crossing.curve = {{{0, 0}, {2, 2}, {2, 0}, {0, 2}}};
  EXPECT_EQ(keyOf(crossing), "curve");
  Node radius = inflation({0, 0}, 1);
  radius.radius = -1;
  EXPECT_EQ(keyOf(radius), "radius");
  Node frame = inflation({0, 0}, 1);
  frame.plane_y = {2, 0, 0};
  EXPECT_EQ(keyOf(frame), "y_axis");
  Node relief = makeNode(NodeType::Relief);
  relief.curve = {circle({0, 0}, 1, 48)};
  relief.hard_bumps = {{{{-0.5, -0.5}, {0.5, 0.5}, {0.5, -0.5}, {-0.5, 0.5}}, 1, 0.04, {1, 0}}};
  EXPECT_EQ(keyOf(relief), "hard_bumps");
  relief.hard_bumps.clear();
  relief.feature_lines = {{{{0, 0}, {0.5, 0}}, 1e9, 0.05, {1, 0}}};
  EXPECT_EQ(keyOf(relief), "feature_lines");
  Node scaled = inflation({0, 0}, 1);
  scaled.transform = Transform{};
  scaled.transform->scale = {1, 0, 1};
  EXPECT_EQ(keyOf(scaled), "transform");
  // A collinear curve has no interior, which only a fit finds: validation passes it.
  Node flat = inflation({0, 0}, 1);
  flat.curve = {{{0, 0}, {1, 0}, {2, 0}, {3, 0}}};
  EXPECT_EQ(keyOf(flat), "(valid)");
  const Counts d = Counts::now().since(c0);
  EXPECT_EQ(d.templates, 0u) << "validation fits no curve";
  EXPECT_EQ(d.factorisations, 0u);
  EXPECT_EQ(d.surfaces, 0u);
  // The build names the key.
  try {
    detail::buildDerived(flat);
    ADD_FAILURE() << "a collinear curve built";
  } catch (const NodeError& e) {
    EXPECT_EQ(e.key(), "curve");
  }
}

TEST(Derived, LoadingBuildsEachPlanarNodeOnceAndSavingBuildsNothingMore) {
  const std::string text = R"({"format": "blot-scene", "version": 1, "root": {"type": "blend", "children": [
    {"type": "inflation", "curve": [[[0,0],[1,0],[1,1],[0,1]]], "grid": 48},
    {"type": "relief", "curve": [[[0,0],[2,0],[2,2],[0,2]]], "grid": 48, "laplacian": 0.5}]}})";
  Counts c0 = Counts::now();
  Scene s = parseScene(text, "two.json");
  Counts d = Counts::now().since(c0);
  EXPECT_EQ(d.templates, 2u);
  EXPECT_EQ(d.factorisations, 1u);
  EXPECT_EQ(d.surfaces, 1u);
  c0 = Counts::now();
  Program::compile(s.tree);
  const std::string path = ::testing::TempDir() + "derived_two.json";
  saveScene(s, path);
  d = Counts::now().since(c0);
  EXPECT_EQ(d.templates, 0u);
  EXPECT_EQ(d.surfaces, 0u);
  EXPECT_EQ(d.fields, 0u);
  // A relief's new f re-solves on the kept factorisation.
  NodeId relief = kNoNode;
  for (NodeId id : s.tree.subtree(s.tree.root()))
    if (s.tree.node(id).type == NodeType::Relief) relief = id;
  EditHistory h(s.tree);
  c0 = Counts::now();
  h.setParam(relief, "laplacian", 1.0);
  d = Counts::now().since(c0);
  EXPECT_EQ(d.templates, 0u);
  EXPECT_EQ(d.factorisations, 0u);
  EXPECT_EQ(d.surfaces, 1u);
  EXPECT_TRUE(ReliefSurface::of(s.tree.node(relief))->stats().factor_reused);
}

TEST(Derived, OnlyTheLatestHistoryStepsKeepWhatWasBuiltForThem) {
  Tree t = threeParts();
  Program::compile(t);
  EditHistory h(t);
  for (int i = 1; i <= 10; ++i) h.setParam(3, "width", 1.0 + 0.1 * i);
  // The latest 8 steps undo without building anything.
  Counts c0 = Counts::now();
  for (int i = 0; i < 8; ++i) h.undo();
  Program::compile(t);
  EXPECT_EQ(Counts::now().since(c0).fields, 0u);
  // The two oldest kept their parameters only: the field object of the revision they bring
  // back is built again, on the template the node still shares.
  c0 = Counts::now();
  h.undo();
  h.undo();
  Program::compile(t);
  const Counts d = Counts::now().since(c0);
  EXPECT_EQ(d.fields, 1u);
  EXPECT_EQ(d.templates, 0u);
  EXPECT_EQ(t.node(3).width, 1.0);
}
