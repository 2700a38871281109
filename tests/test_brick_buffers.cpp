// The mesh brick by brick (Mesher::piece, Mesher::changes) and the modeler's per-brick GPU
// buffers (app/src/gui/brick_buffers.h): the pieces together are the mesh, changes() names
// every brick whose piece differs after an edit, and buffers updated with only the changed
// pieces draw exactly the triangles of a full re-mesh, also when results are merged
// (skipped by the UI) and after the layout is compacted.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "blot/blobtree/edit.h"
#include "blot/blobtree/scene.h"
#include "blot/polygonize/mesher.h"
#include "brick_buffers.h"
#include "tree_gen.h"

using namespace blot::blobtree;
using namespace blot::polygonize;
using blot::app::gui::BrickBuffers;
using blot::app::gui::MeshPieces;

namespace {

// A triangle as its three vertices (position, normal, colour: 27 floats), rotated so that the
// smallest vertex comes first; the mesh as the sorted list of those.
using Corner = std::array<float, 9>;
using Tri = std::array<Corner, 3>;

Tri canonical(Tri t) {
  std::size_t m = std::size_t(std::min_element(t.begin(), t.end()) - t.begin());
  std::rotate(t.begin(), t.begin() + std::ptrdiff_t(m), t.end());
  return t;
}

Corner corner(const Mesh& m, std::uint32_t v) {
  const Vec3f p = m.positions[v], n = m.normals[v], c = m.colors[v];
  return {p.x, p.y, p.z, n.x, n.y, n.z, c.x, c.y, c.z};
}

std::vector<Tri> trianglesOf(const Mesh& m) {
  std::vector<Tri> out;
  for (const auto& t : m.triangles) out.push_back(canonical({corner(m, t[0]), corner(m, t[1]), corner(m, t[2])}));
  std::sort(out.begin(), out.end());
  return out;
}

// What the buffers draw: the triangles of their draw runs.
std::vector<Tri> trianglesOf(const BrickBuffers& b) {
  const auto& v = b.vertices();
  const auto& ix = b.indices();
  auto at = [&](std::uint32_t i) {
    Corner c;
    std::copy_n(v.begin() + std::ptrdiff_t(i) * BrickBuffers::kFloatsPerVertex, 9, c.begin());
    return c;
  };
  std::vector<Tri> out;
  for (std::size_t d = 0; d < b.drawFirst().size(); ++d) {
    EXPECT_EQ(b.drawCount()[d] % 3, 0u);
    EXPECT_LE(b.drawFirst()[d] + b.drawCount()[d], ix.size());
    if (d > 0) {
      EXPECT_GT(b.drawFirst()[d], b.drawFirst()[d - 1] + b.drawCount()[d - 1]) << "runs are joined";
    }
    for (std::size_t i = b.drawFirst()[d]; i < b.drawFirst()[d] + b.drawCount()[d]; i += 3)
      out.push_back(canonical({at(ix[i]), at(ix[i + 1]), at(ix[i + 2])}));
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<Tri> trianglesOfPieces(const Mesher& m) {
  std::vector<Tri> out;
  for (const auto& k : m.bricks()) {
    std::vector<Tri> p = trianglesOf(m.piece(k));
    out.insert(out.end(), p.begin(), p.end());
  }
  std::sort(out.begin(), out.end());
  return out;
}

struct Drag {
  Scene s = loadScene(std::string(BLOT_SOURCE_DIR) + "/scenes/gremlin.json");
  EditHistory h{s.tree};
  std::vector<NodeId> prims;
  blot::test::TreeGen g{5};
  Drag() {
    for (NodeId id : s.tree.subtree(s.tree.root()))
      if (isPrimitive(s.tree.node(id).type)) prims.push_back(id);
  }
  // Moves a random primitive (a claw tip, a small point primitive, with `small`) by up to
  // `reach`; returns the dirty box.
  Box3 step(double reach, bool small = false) {
    NodeId id;
    do id = prims[g.pick(int(prims.size()))];
    while (small && s.tree.node(id).type != NodeType::Point);
    Transform t = s.tree.node(id).transform.value_or(Transform{});
    t.translate += g.vec(reach);
    return h.setTransform(id, t).dirty;
  }
};

MeshOptions options(int resolution = 48) {
  MeshOptions o;
  o.resolution = resolution;
  return o;
}

// The gremlin meshed and in buffers.
struct Shown {
  Drag d;
  Mesher m{d.s.tree, options()};
  BrickBuffers b;
  Shown() {
    m.remesh(d.s.tree);
    b.apply(MeshPieces::changedIn(m));
  }
};

}  // namespace

TEST(MeshPieces, ThePiecesTogetherAreTheMesh) {
  Drag d;
  Mesher m(d.s.tree, options());
  const Mesh& mesh = m.remesh(d.s.tree);
  EXPECT_TRUE(m.changes().all);
  EXPECT_EQ(m.bricks().size(), m.stats().bricks);
  EXPECT_EQ(trianglesOfPieces(m), trianglesOf(mesh));
  EXPECT_TRUE(m.piece({1 << 20, 0, 0}).triangles.empty()) << "a brick without surface has no piece";
}

TEST(MeshPieces, ChangesNameEveryBrickWhosePieceDiffers) {
  Drag d;
  Mesher m(d.s.tree, options(96));
  m.remesh(d.s.tree);
  std::size_t sawChanged = 0, sawRemoved = 0;
  for (int step = 0; step < 8; ++step) {
    std::map<Mesher::BrickKey, Mesh> before;
    for (const auto& k : m.bricks()) before[k] = m.piece(k);
    m.update(d.s.tree, d.step(step % 2 ? 1.5 : 0.05, /*small=*/true));
    const auto& c = m.changes();
    ASSERT_FALSE(c.all);
    std::set<Mesher::BrickKey> changed(c.changed.begin(), c.changed.end()), removed(c.removed.begin(), c.removed.end());
    std::set<Mesher::BrickKey> now;
    for (const auto& k : m.bricks()) {
      now.insert(k);
      auto it = before.find(k);
      if (it == before.end() || !(it->second == m.piece(k))) {
        EXPECT_TRUE(changed.count(k)) << "step " << step << ": a piece changed unannounced";
      }
    }
    for (const auto& k : changed) EXPECT_TRUE(now.count(k)) << "a changed brick holds surface";
    for (const auto& [k, p] : before)
      EXPECT_EQ(removed.count(k), now.count(k) ? 0u : 1u) << "step " << step << ": removed bricks are the gone ones";
    sawChanged += changed.size(), sawRemoved += removed.size();
  }
  EXPECT_GT(sawChanged, 0u);
  EXPECT_GT(sawRemoved, 0u);
  m.update(d.s.tree, Box3{});
  EXPECT_TRUE(m.changes().changed.empty() && m.changes().removed.empty()) << "nothing dirty, nothing changed";
}

TEST(BrickBuffers, UpdatedWithChangedPiecesTheyDrawAFullRemesh) {
  Shown s;
  Drag& d = s.d;
  Mesher& m = s.m;
  BrickBuffers& b = s.b;
  EXPECT_TRUE(b.rebuilt());
  EXPECT_EQ(trianglesOf(b), trianglesOf(m.mesh()));
  EXPECT_EQ(b.triangles(), m.mesh().triangleCount());
  for (int step = 0; step < 16; ++step) {
    m.update(d.s.tree, d.step(step % 4 == 3 ? 0.6 : 0.08));
    b.apply(MeshPieces::changedIn(m));
    ASSERT_EQ(trianglesOf(b), trianglesOf(m.mesh())) << "step " << step;
    ASSERT_EQ(b.triangles(), m.mesh().triangleCount());
    for (std::size_t i = 1; i < b.indexRanges().size(); ++i)
      ASSERT_LT(b.indexRanges()[i - 1].end, b.indexRanges()[i].begin) << "ranges are sorted and disjoint";
  }
  Mesher fresh(d.s.tree, options());
  if (fresh.cellSize() == m.cellSize()) {
    EXPECT_EQ(trianglesOf(b), trianglesOf(fresh.remesh(d.s.tree)));
  }
}

TEST(BrickBuffers, ASmallEditUploadsASmallPart) {
  // The gremlin at the modeler's resolution: moving a claw tip rewrites a few bricks' ranges.
  Drag d;
  Mesher m(d.s.tree, options(128));
  m.remesh(d.s.tree);
  BrickBuffers b;
  b.apply(MeshPieces::changedIn(m));
  const std::size_t whole = b.vertices().size() * sizeof(float) + b.indices().size() * 4;
  for (int step = 0; step < 6; ++step) {
    m.update(d.s.tree, d.step(0.02, /*small=*/true));
    b.apply(MeshPieces::changedIn(m));
    ASSERT_FALSE(b.rebuilt());
    std::size_t sent = 0;
    for (const auto& r : b.vertexRanges()) sent += (r.end - r.begin) * sizeof(float);
    for (const auto& r : b.indexRanges()) sent += (r.end - r.begin) * 4;
    const double share = double(m.changes().changed.size()) / double(m.bricks().size());
    EXPECT_LT(share, 0.3) << "step " << step;
    EXPECT_LT(double(sent), 2 * share * double(whole) + 16384) << "step " << step << ": about the changed bricks' share";
  }
  EXPECT_EQ(trianglesOf(b), trianglesOf(m.mesh()));
}

TEST(BrickBuffers, RemovedAndReturningBricksCompactTheLayout) {
  Shown s;
  Mesher& m = s.m;
  BrickBuffers& b = s.b;
  const std::vector<Mesher::BrickKey> keys = m.bricks();
  // Half the bricks go (their ranges become dead room), then come back at the end: the dead
  // room outweighs the live triangles and the layout is rebuilt tightly.
  MeshPieces gone, back;
  for (std::size_t i = 0; i < keys.size(); i += 2) {
    gone.pieces[keys[i]] = nullptr;
    back.pieces[keys[i]] = std::make_shared<const Mesh>(m.piece(keys[i]));
  }
  gone.origin = back.origin = m.origin();
  bool compacted = false;
  for (int round = 0; round < 4 && !compacted; ++round) {
    b.apply(gone);
    compacted = compacted || b.rebuilt();
    b.apply(back);
    compacted = compacted || b.rebuilt();
    ASSERT_EQ(trianglesOf(b), trianglesOf(m.mesh())) << "round " << round;
  }
  EXPECT_TRUE(compacted);
  const std::size_t live = 3 * b.triangles();
  EXPECT_LT(b.indices().size(), 2 * live + 4096) << "compact: no more room than triangles";
}

TEST(BrickBuffers, MergedResultsDrawTheLatestMesh) {
  // The UI takes only the newest result: pieces of the ones it skipped are merged in order.
  Shown s;
  Drag& d = s.d;
  Mesher& m = s.m;
  BrickBuffers& b = s.b;
  MeshPieces pending;
  for (int step = 0; step < 6; ++step) {
    m.update(d.s.tree, d.step(0.2));
    pending.merge(MeshPieces::changedIn(m));
  }
  b.apply(pending);
  EXPECT_EQ(trianglesOf(b), trianglesOf(m.mesh()));
  // A full mesh merged after increments replaces them; increments after it apply on top.
  MeshPieces full = MeshPieces::changedIn(m);
  m.remesh(d.s.tree);
  MeshPieces again = MeshPieces::changedIn(m);
  m.update(d.s.tree, d.step(0.2));
  again.merge(MeshPieces::changedIn(m));
  full.merge(std::move(again));
  EXPECT_TRUE(full.all);
  BrickBuffers c;
  c.apply(full);
  EXPECT_EQ(trianglesOf(c), trianglesOf(m.mesh()));
}

TEST(BrickBuffers, AMeshAsOnePieceAndAnEmptyOne) {
  Drag d;
  Mesh mesh = polygonize(d.s.tree, options());
  BrickBuffers b;
  b.apply(MeshPieces::whole(mesh));
  EXPECT_EQ(trianglesOf(b), trianglesOf(mesh));
  Mesh bare = mesh;
  bare.normals.clear(), bare.colors.clear();
  b.apply(MeshPieces::whole(bare));
  EXPECT_EQ(b.triangles(), mesh.triangleCount()) << "normals from the triangles, grey";
  b.apply(MeshPieces::whole(Mesh{}));
  EXPECT_EQ(b.triangles(), 0u);
  EXPECT_TRUE(b.indices().empty());
}
