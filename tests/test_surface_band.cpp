// Where the surface can be (view/surface_band.h): the band's classification is sound (no
// point at or above the iso-value in an empty cell, none below it in a full one), its
// segments are exactly the band cells along a ray, its size follows the surface's area, and
// the tracer marching only the band finds the same first crossings as without it.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "blot/blobtree/error.h"
#include "blot/blobtree/scene.h"
#include "blot/view/surface_band.h"
#include "blot/view/surface_query.h"
#include "tree_gen.h"

using namespace blot::blobtree;
using blot::view::FieldTracer;
using blot::view::SurfaceBand;
using blot::view::TraceHit;
using blot::view::TraceRay;

namespace {

using Cell = SurfaceBand::Cell;

Scene bundled(const char* name) { return loadScene(std::string(BLOT_SOURCE_DIR) + "/scenes/" + name); }

Vec3 randomIn(const Box3& b, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  return {b.lo.x + u(rng) * (b.hi.x - b.lo.x), b.lo.y + u(rng) * (b.hi.y - b.lo.y), b.lo.z + u(rng) * (b.hi.z - b.lo.z)};
}

// Rays from outside the bounds through random points of them.
std::vector<TraceRay> randomRays(const Box3& b, int n, std::mt19937& rng) {
  std::vector<TraceRay> rays;
  const double diag = length(b.hi - b.lo);
  const Vec3 c = (b.lo + b.hi) * 0.5;
  std::normal_distribution<double> g(0, 1);
  for (int i = 0; i < n; ++i) {
    Vec3 from = c + normalize(Vec3{g(rng), g(rng), g(rng)}) * diag;
    Vec3 to = randomIn(b, rng);
    rays.push_back({from, normalize(to - from), 0, 3 * diag});
  }
  return rays;
}

}  // namespace

TEST(SurfaceBand, ClassificationIsSound) {
  std::mt19937 rng(7);
  for (const char* name : {"gremlin.json", "jug.json", "blend.json", "centipede.json"}) {
    SCOPED_TRACE(name);
    Scene s = bundled(name);
    Program p = Program::compile(s.tree);
    const Box3 b = s.tree.worldBounds();
    SurfaceBand band(p, b, 0.5, 48);
    EXPECT_GT(band.bandCells(), 0u);
    int wrong = 0, inBand = 0, sampled = 0;
    for (int i = 0; i < 20000; ++i) {
      const Vec3 q = randomIn(b.grown(0.1 * length(b.hi - b.lo)), rng);
      const double f = p.value(q);
      const Cell c = band.at(q);
      wrong += (f >= 0.5 && c == Cell::Empty) || (f < 0.5 && c == Cell::Full);
      inBand += c == Cell::Band, ++sampled;
    }
    EXPECT_EQ(wrong, 0) << "a point on the wrong side of the iso-value in a decided cell";
    EXPECT_LT(inBand, sampled / 2) << "most of the box is decided";
  }
}

TEST(SurfaceBand, SegmentsAreTheBandCellsAlongTheRay) {
  std::mt19937 rng(8);
  Scene s = bundled("gremlin.json");
  Program p = Program::compile(s.tree);
  const Box3 b = s.tree.worldBounds();
  SurfaceBand band(p, b, 0.5, 40);
  int disagree = 0, samples = 0;
  for (const TraceRay& r : randomRays(b, 200, rng)) {
    std::vector<std::pair<double, double>> segs{{-1, -1}};  // a previous ray's segment: not merged
    band.segments(r.origin, r.dir, r.tmin, r.tmax, segs);
    for (std::size_t i = 2; i < segs.size(); ++i) ASSERT_LT(segs[i - 1].second, segs[i].first) << "sorted, apart";
    for (std::size_t i = 1; i < segs.size(); ++i) {
      ASSERT_LE(segs[i].first, segs[i].second);
      ASSERT_GE(segs[i].first, r.tmin);
      ASSERT_LE(segs[i].second, r.tmax);
    }
    // Dense samples: in a band cell exactly when inside a segment (away from cell faces),
    // up to the first full cell.
    const double h = band.cellSize();
    for (double t = r.tmin; t < r.tmax; t += 0.05 * h) {
      if (band.at(r.origin + r.dir * t) == Cell::Full) break;
      bool inSeg = false, nearEnd = false;
      for (std::size_t i = 1; i < segs.size(); ++i) {
        inSeg = inSeg || (t > segs[i].first && t < segs[i].second);
        nearEnd = nearEnd || std::abs(t - segs[i].first) < 1e-6 * h || std::abs(t - segs[i].second) < 1e-6 * h;
      }
      if (nearEnd) continue;
      disagree += inSeg != (band.at(r.origin + r.dir * t) == Cell::Band), ++samples;
    }
  }
  EXPECT_GT(samples, 10000);
  EXPECT_EQ(disagree, 0);
}

TEST(SurfaceBand, GrowsWithTheSurfaceNotTheVolume) {
  Node n = makeNode(NodeType::Point);
  n.radius = 1;
  Tree t = blot::test::combineNodes(NodeType::Blend, {n});
  Program p = Program::compile(t);
  const std::size_t a = SurfaceBand(p, t.worldBounds(), 0.5, 32).bandCells();
  const std::size_t b = SurfaceBand(p, t.worldBounds(), 0.5, 64).bandCells();
  EXPECT_GT(double(b) / double(a), 2.5);
  EXPECT_LT(double(b) / double(a), 6.0) << "twice the cells per side: about four times the band";
  EXPECT_THROW(SurfaceBand(p, t.worldBounds(), 0.5, 0), blot::Error);
  EXPECT_THROW(SurfaceBand(p, t.worldBounds(), 0.5, 2000), blot::Error);
  EXPECT_EQ(SurfaceBand(p, Box3{}, 0.5, 8).bandCells(), 0u) << "an empty box has no band";
}

TEST(SurfaceBand, TracingTheBandFindsTheSameCrossings) {
  std::mt19937 rng(9);
  blot::test::TreeGen gen(10);
  std::vector<Tree> trees;
  for (const char* name : {"gremlin.json", "jug.json", "centipede.json"}) trees.push_back(bundled(name).tree);
  for (int i = 0; i < 4; ++i) trees.push_back(gen.tree(5));
  for (const Tree& tree : trees) {
    Program p = Program::compile(tree);
    const Box3 b = tree.worldBounds();
    if (b.isEmpty()) continue;
    const double diag = length(b.hi - b.lo);
    FieldTracer plain(p, tree, b, 1e-5 * diag), banded(p, tree, b, 1e-5 * diag);
    banded.useBand(std::make_shared<SurfaceBand>(p, b, 0.5, 48));
    const std::vector<TraceRay> rays = randomRays(b, 250, rng);
    std::vector<TraceHit> h0, h1;
    const auto s0 = plain.trace(rays, h0, true), s1 = banded.trace(rays, h1, true);
    int hits = 0, differ = 0;
    for (std::size_t i = 0; i < rays.size(); ++i) {
      hits += h0[i].hit;
      differ += h0[i].hit != h1[i].hit || (h0[i].hit && std::abs(h0[i].t - h1[i].t) > 1e-4 * diag);
    }
    EXPECT_EQ(differ, 0) << hits << " hits";
    EXPECT_LT(s1, s0) << "fewer field samples through the band";
  }
}
