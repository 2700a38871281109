// The polygonizer: analytic radius and volume, topology (genus, components), watertight and
// manifold meshes of every bundled scene, vertices on the iso-surface, outward normals,
// determinism across thread counts, and incremental re-meshing equal to a full re-mesh.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <filesystem>
#include <numbers>

#include "blot/blobtree/edit.h"
#include "blot/blobtree/eval_reference.h"
#include "blot/blobtree/scene.h"
#include "blot/polygonize/mesh_checks.h"
#include "blot/polygonize/mesher.h"
#include "tree_gen.h"

using namespace blot::blobtree;
using namespace blot::polygonize;

namespace {

Tree fromNodes(NodeType op, std::vector<Node> kids) { return blot::test::combineNodes(op, std::move(kids)); }

Node point(Vec3 c, double r) {
  Node n = makeNode(NodeType::Point);
  n.center = c, n.radius = r;
  return n;
}

void expectClosedManifold(const Mesh& m, const std::string& what) {
  TopologyReport r = analyzeTopology(m);
  EXPECT_GT(m.triangleCount(), 0u) << what;
  EXPECT_EQ(r.boundaryEdges, 0u) << what;
  EXPECT_EQ(r.nonManifoldEdges, 0u) << what;
  EXPECT_EQ(r.misorientedEdges, 0u) << what;
  EXPECT_EQ(r.degenerateTriangles, 0u) << what;
  EXPECT_EQ(r.unusedVertices, 0u) << what;
  EXPECT_GT(enclosedVolume(m), 0) << what << ": triangles must face outwards";
}

}  // namespace

TEST(Mesher, PointPrimitiveHasTheAnalyticRadiusAndVolume) {
  const double R = 1.3;
  Tree t = fromNodes(NodeType::Blend, {point({0.2, -0.1, 0.3}, R)});
  MeshOptions o;
  o.resolution = 128;
  Mesher mesher(t, o);
  const Mesh& m = mesher.remesh(t);
  expectClosedManifold(m, "sphere");
  TopologyReport r = analyzeTopology(m);
  EXPECT_EQ(r.components, 1u);
  EXPECT_EQ(r.genus(), 0);
  const double radius = kernelIsoRadius(Kernel::Wyvill) * R;
  for (std::size_t i = 0; i < m.vertexCount(); ++i) {
    Vec3 p{m.positions[i].x - 0.2, m.positions[i].y + 0.1, m.positions[i].z - 0.3};
    ASSERT_NEAR(length(p), radius, 1e-3 * R);
    // Normals point outwards, along the radius.
    Vec3 n{m.normals[i].x, m.normals[i].y, m.normals[i].z};
    ASSERT_GT(dot(n, p / length(p)), 0.999);
  }
  double v = 4.0 / 3.0 * std::numbers::pi * radius * radius * radius;
  EXPECT_NEAR(enclosedVolume(m), v, 0.01 * v);
  EXPECT_EQ(mesher.stats().seamMisses, 0u);
}

// A million units out the lattice and the vertices are floats relative to an origin near the
// scene: the sphere meshes as it does at the origin (no degenerate triangles, vertices on
// the analytic sphere, the same volume), and the exporters' world positions are exact.
TEST(Mesher, FarFromTheOriginMeshesAsAtTheOrigin) {
  const double R = 1.3, radius = kernelIsoRadius(Kernel::Wyvill) * R;
  MeshOptions o;
  o.resolution = 128;
  const Mesh near = polygonize(fromNodes(NodeType::Blend, {point({0.2, -0.1, 0.3}, R)}), o);
  for (const Vec3 c : {Vec3{1e3 + 0.2, -0.1, 0.3}, Vec3{1e6 + 0.2, -1e6 - 0.1, 0.5e6 + 0.3}}) {
    Tree t = blot::test::translated(fromNodes(NodeType::Blend, {point({0.2, -0.1, 0.3}, R)}), c - Vec3{0.2, -0.1, 0.3});
    Mesher mesher(t, o);
    const Mesh& m = mesher.remesh(t);
    const std::string what = "sphere at " + std::to_string(c.x);
    expectClosedManifold(m, what);
    EXPECT_EQ(m.origin, mesher.origin());
    EXPECT_LT(length(m.origin - c), Mesher::kOriginSpan * mesher.cellSize()) << what;
    double worst = 0;
    for (std::size_t i = 0; i < m.vertexCount(); ++i) {
      const Vec3 p = m.origin + Vec3{m.positions[i].x, m.positions[i].y, m.positions[i].z} - c;
      worst = std::max(worst, std::abs(length(p) - radius));
      Vec3 n{m.normals[i].x, m.normals[i].y, m.normals[i].z};
      ASSERT_GT(dot(n, p / length(p)), 0.999) << what;
    }
    EXPECT_LT(worst, 1e-3 * R) << what;
    EXPECT_NEAR(enclosedVolume(m), enclosedVolume(near), 2e-3 * enclosedVolume(near)) << what;
  }
}

TEST(Mesher, TopologyOfRingTwoBlobsAndPiercedSphere) {
  MeshOptions o;
  o.resolution = 64;
  Node ring = makeNode(NodeType::Ring);
  ring.ring_radius = 1, ring.radius = 0.6;
  TopologyReport r = analyzeTopology(polygonize(fromNodes(NodeType::Blend, {ring}), o));
  EXPECT_EQ(r.components, 1u);
  EXPECT_EQ(r.euler, 0);  // a torus
  EXPECT_TRUE(r.watertight());

  Tree two = fromNodes(NodeType::Blend, {point({-1.5, 0, 0}, 1), point({1.5, 0, 0}, 1)});
  r = analyzeTopology(polygonize(two, o));
  EXPECT_EQ(r.components, 2u);
  EXPECT_EQ(r.genus(), 0);

  Node seg = makeNode(NodeType::Segment);
  seg.a = {0, 0, -2}, seg.b = {0, 0, 2}, seg.radius = 0.5;
  Tree pierced = fromNodes(NodeType::Difference, {point({0, 0, 0}, 2), seg});
  Mesh pm = polygonize(pierced, o);
  r = analyzeTopology(pm);
  expectClosedManifold(pm, "pierced sphere");
  EXPECT_EQ(r.components, 1u);
  EXPECT_EQ(r.genus(), 1);
}

TEST(Mesher, EveryBundledSceneIsWatertightWithVerticesOnTheSurface) {
  int scenes = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::string(BLOT_SOURCE_DIR) + "/scenes")) {
    if (e.path().extension() != ".json") continue;
    Scene s = loadScene(e.path().string());
    ReferenceEvaluator ref(s.tree);
    for (int res : {24, 48, 64, 80}) {
      MeshOptions o;
      o.resolution = res;
      Mesher mesher(s.tree, o);
      const Mesh& m = mesher.remesh(s.tree);
      std::string what = e.path().filename().string() + " at " + std::to_string(res);
      expectClosedManifold(m, what);
      EXPECT_EQ(mesher.stats().seamMisses, 0u) << what;
      // On the iso-surface: |f - 0.5| / |grad f| (a distance) is a small fraction of a cell.
      double h = mesher.cellSize(), worst = 0;
      std::size_t worstAt = 0;
      for (std::size_t i = 0; i < m.vertexCount(); i += 7) {
        FieldSample fs = ref.sample({m.positions[i].x, m.positions[i].y, m.positions[i].z});
        double g = length(fs.gradient);
        if (g > 1e-6 && std::abs(fs.value - 0.5) / g > worst) worst = std::abs(fs.value - 0.5) / g, worstAt = i;
      }
      EXPECT_LT(worst, 0.01 * h) << what << " vertex " << worstAt << " at " << m.positions[worstAt].x << ","
                                 << m.positions[worstAt].y << "," << m.positions[worstAt].z << " f-0.5="
                                 << ref.value({m.positions[worstAt].x, m.positions[worstAt].y, m.positions[worstAt].z}) - 0.5;
    }
    ++scenes;
  }
  EXPECT_GE(scenes, 10);
}

TEST(Mesher, RandomTreesGiveClosedManifoldMeshes) {
  for (unsigned seed = 1; seed <= 40; ++seed) {
    blot::test::TreeGen g(seed + 900);
    Tree t = g.tree(4);
    for (int res : {20, 37}) {
      MeshOptions o;
      o.resolution = res;
      o.colors = false;
      Mesher mesher(t, o);
      const Mesh& m = mesher.remesh(t);
      if (m.triangleCount() == 0) continue;  // nothing inside at this resolution
      TopologyReport r = analyzeTopology(m);
      std::string what = "seed " + std::to_string(seed) + " res " + std::to_string(res);
      ASSERT_EQ(r.boundaryEdges, 0u) << what;
      ASSERT_EQ(r.nonManifoldEdges, 0u) << what;
      ASSERT_EQ(r.misorientedEdges, 0u) << what;
      ASSERT_EQ(r.degenerateTriangles, 0u) << what;
      ASSERT_EQ(mesher.stats().seamMisses, 0u) << what;
    }
  }
}

TEST(Mesher, SameMeshForAnyThreadCount) {
  Scene s = loadScene(std::string(BLOT_SOURCE_DIR) + "/scenes/gremlin.json");
  MeshOptions o;
  o.resolution = 64;
  Mesh a, b;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    a = polygonize(s.tree, o);
  }
  b = polygonize(s.tree, o);
  EXPECT_GT(a.triangleCount(), 1000u);
  EXPECT_TRUE(a == b);
}

TEST(Mesher, IncrementalUpdatesEqualAFullRemesh) {
  blot::test::TreeGen g(21);
  for (const char* name : {"gremlin.json", "jug.json", "blend.json"}) {
    Scene s = loadScene(std::string(BLOT_SOURCE_DIR) + "/scenes/" + name);
    Tree& tree = s.tree;
    EditHistory h(tree);
    MeshOptions o;
    o.resolution = 48;
    Mesher inc(tree, o);
    inc.remesh(tree);
    std::vector<NodeId> prims;
    for (NodeId id : tree.subtree(tree.root()))
      if (isPrimitive(tree.node(id).type)) prims.push_back(id);
    std::size_t full = inc.stats().bricks;
    for (int step = 0; step < 6; ++step) {
      NodeId id = prims[g.pick(int(prims.size()))];
      Transform t = tree.node(id).transform.value_or(Transform{});
      t.translate += g.vec(0.3);
      EditResult r = h.setTransform(id, t);
      const Mesh& m = inc.update(tree, r.dirty);
      if (std::string(name) == "gremlin.json") {
        EXPECT_LT(inc.stats().bricksMeshed, full / 2) << "an edit re-meshes only part of the model";
      }
      Mesher fresh(tree, o);
      fresh.remesh(tree);  // same lattice: the cell size comes from the options and the bounds
      if (fresh.cellSize() != inc.cellSize()) continue;  // the bounds changed the lattice
      ASSERT_TRUE(m == fresh.mesh()) << name << " step " << step;
      expectClosedManifold(m, std::string(name) + " after edit");
    }
    // Undo everything: back to the original mesh.
    while (h.canUndo()) inc.update(tree, h.undo().dirty);
    Mesher again(tree, o);
    EXPECT_TRUE(inc.mesh() == again.remesh(tree));
  }
}

TEST(Mesher, CachedIncrementalUpdatesEqualAFreshCachedRemesh) {
  // Through field caches the mesh follows the cached field; invalidation must leave the
  // caches exactly as a fresh build would, so incremental and fresh meshes are equal.
  blot::test::TreeGen g(33);
  Scene s = loadScene(std::string(BLOT_SOURCE_DIR) + "/scenes/gremlin.json");
  Tree& tree = s.tree;
  EditHistory h(tree);
  MeshOptions o;
  o.resolution = 48;
  o.cache = true;
  Mesher inc(tree, o);
  expectClosedManifold(inc.remesh(tree), "cached gremlin");
  ReferenceEvaluator ref0(tree);
  // The cached surface stays close to the true one: most vertices within a tenth of a cell
  // (first-order distance), all within one (the largest errors sit at creases).
  std::vector<double> dist;
  for (std::size_t i = 0; i < inc.mesh().vertexCount(); i += 3) {
    const auto& p = inc.mesh().positions[i];
    FieldSample fs = ref0.sample({p.x, p.y, p.z});
    if (length(fs.gradient) > 1e-3) dist.push_back(std::abs(fs.value - 0.5) / length(fs.gradient));
  }
  std::sort(dist.begin(), dist.end());
  ASSERT_GT(dist.size(), 1000u);
  EXPECT_LT(dist[dist.size() * 99 / 100], 0.1 * inc.cellSize());
  EXPECT_LT(dist.back(), inc.cellSize());
  std::vector<NodeId> prims;
  for (NodeId id : tree.subtree(tree.root()))
    if (isPrimitive(tree.node(id).type)) prims.push_back(id);
  for (int step = 0; step < 4; ++step) {
    NodeId id = prims[g.pick(int(prims.size()))];
    Transform t = tree.node(id).transform.value_or(Transform{});
    t.translate += g.vec(0.2);
    EditResult r = h.setTransform(id, t);
    const Mesh& m = inc.update(tree, r.dirty);
    Mesher fresh(tree, o);
    if (fresh.cellSize() != inc.cellSize()) continue;
    ASSERT_TRUE(m == fresh.remesh(tree)) << "step " << step;
  }
}

TEST(Mesher, CancelAndProgress) {
  Scene s = loadScene(std::string(BLOT_SOURCE_DIR) + "/scenes/gremlin.json");
  MeshOptions o;
  o.resolution = 48;
  std::vector<double> seen;
  o.progress = [&](double f) {
    seen.push_back(f);
    return true;
  };
  polygonize(s.tree, o);
  ASSERT_FALSE(seen.empty());
  EXPECT_DOUBLE_EQ(seen.back(), 1.0);
  EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
  o.progress = [](double f) { return f < 0.3; };
  EXPECT_THROW(polygonize(s.tree, o), blot::Error);
}
