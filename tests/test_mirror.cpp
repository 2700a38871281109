// The mirror node (symmetry, seed 000 §5): the child and its reflection in a plane, blended
// or united. Its field against the definition, symmetry, the compiled program, bounds,
// meshes and the scene file's errors.
#include <gtest/gtest.h>

#include <random>

#include "blot/blobtree/eval_reference.h"
#include "blot/blobtree/program.h"
#include "blot/blobtree/scene.h"
#include "blot/polygonize/mesh_checks.h"
#include "blot/polygonize/mesher.h"
#include "error_helpers.h"
#include "tree_gen.h"

using namespace blot::blobtree;
using namespace blot::polygonize;

namespace {

// A mirror (plane through c with normal m) over a segment, blended (1) or united (0).
Tree mirrored(double blend, Vec3 c = {0.3, 0, 0}, Vec3 m = {1, 0.2, 0}) {
  Node seg = makeNode(NodeType::Segment);
  seg.a = {0.9, 0, 0}, seg.b = {1.6, 0.7, 0.2}, seg.radius = 0.8;
  Node mir = makeNode(NodeType::Mirror);
  mir.center = c, mir.normal = m, mir.mirror_blend = blend;
  Tree t;
  mir.id = t.allocateId();
  seg.id = t.allocateId();
  mir.children = {seg.id};
  t.put(seg);
  t.put(mir);
  t.setRoot(mir.id);
  t.relink();
  t.checkInvariants();
  return t;
}

Vec3 reflect(const Vec3& p, const Vec3& c, Vec3 m) {
  m = normalize(m);
  return p - m * (2 * dot(p - c, m));
}

}  // namespace

TEST(Mirror, FieldIsTheChildAndItsReflectionBlendedOrUnited) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-3, 3);
  for (double blend : {1.0, 0.0}) {
    const Tree t = mirrored(blend);
    // The same solid written out: the segment and its mirror image under a blend or union.
    Tree manual;
    Node op = makeNode(blend != 0 ? NodeType::Blend : NodeType::Union);
    Node a = t.node(t.node(t.root()).children[0]), b = a;
    b.a = reflect(a.a, {0.3, 0, 0}, {1, 0.2, 0}), b.b = reflect(a.b, {0.3, 0, 0}, {1, 0.2, 0});
    op.id = 1, a.id = 2, b.id = 3, op.children = {2, 3};
    manual.put(op), manual.put(a), manual.put(b);
    manual.setRoot(1);
    manual.relink();
    ReferenceEvaluator ev(t), man(manual);
    const Program prog = Program::compile(t);
    for (int i = 0; i < 2000; ++i) {
      const Vec3 p{u(rng), u(rng), u(rng)};
      const FieldSample s = ev.sample(p), m = man.sample(p);
      ASSERT_NEAR(s.value, m.value, 1e-12);
      ASSERT_LT(length(s.gradient - m.gradient), 1e-9);
      // Symmetric about the plane, and the program agrees.
      ASSERT_NEAR(ev.value(reflect(p, {0.3, 0, 0}, {1, 0.2, 0})), s.value, 1e-12);
      ASSERT_NEAR(prog.value(p), s.value, 2e-5);
      ASSERT_TRUE(!(s.value > 0) || t.worldBounds().contains(p)) << "field outside the bounds";
    }
  }
}

TEST(Mirror, UnitedWithAPlaneSymmetricChildChangesNothing) {
  // A sphere centred on the plane is its own image: united, the mirror is the sphere.
  Node ball = makeNode(NodeType::Point);
  ball.center = {0.3, 0, 2};
  const Tree alone = blot::test::combineNodes(NodeType::Union, {ball});
  Tree t = mirrored(0);
  const NodeId seg = t.node(t.root()).children[0];
  ball.id = seg;
  t.put(ball);
  t.relink();
  ReferenceEvaluator ev(t), one(alone);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-2, 4);
  for (int i = 0; i < 500; ++i) {
    const Vec3 p{u(rng) - 1, u(rng), u(rng)};
    ASSERT_NEAR(ev.value(p), one.value(p), 1e-12);
  }
}

TEST(Mirror, CopiesNearThePlaneBlendIntoOneShellAndUnitedApartStayTwo) {
  MeshOptions o;
  o.resolution = 80;
  const TopologyReport near = analyzeTopology(polygonize(mirrored(1, {0.6, 0, 0}), o));
  EXPECT_TRUE(near.watertight());
  EXPECT_EQ(near.components, 1u) << "blended across the plane";
  const TopologyReport apart = analyzeTopology(polygonize(mirrored(0, {-1, 0, 0}), o));
  EXPECT_TRUE(apart.watertight());
  EXPECT_EQ(apart.components, 2u) << "a copy on each side";
}

TEST(Mirror, SceneFileRoundTripAndErrors) {
  const std::string head = R"({"format": "blot-scene", "version": 1, "root": {"type": "mirror", )";
  const std::string child = R"("children": [{"type": "point", "center": [1, 0, 0]}]}})";
  const Scene s = parseScene(head + R"("normal": [0, 0, 2], "point": [0, 0, 1], "blend": 0, )" + child, "m.json");
  EXPECT_EQ(s.tree.node(s.tree.root()).mirror_blend, 0);
  EXPECT_TRUE(parseScene(writeScene(s), "again.json") == s);
  const std::pair<std::string, std::string> bad[] = {
      {head + R"("normal": [0, 0, 0], )" + child, "normal must be non-zero"},
      {head + R"("blend": 0.5, )" + child, "blend = 0.5 must be 1 (blend) or 0 (union)"},
      {head + R"("children": [{"type": "point"}, {"type": "point"}]}})", "child"},
  };
  for (const auto& [json, part] : bad) {
    SCOPED_TRACE(json);
    blot::test::expectErrorWith([&] { parseScene(json, "bad.json"); }, part, "bad.json:");
  }
}
