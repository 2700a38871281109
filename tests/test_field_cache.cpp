// The field cache (polygonize/field_cache.h; Schmidt, Wyvill & Galin 2005, ALGORITHMS.md
// §2.6): agreement with the exact program within the documented reconstruction error,
// exactness at lattice points, the gradient's scaling and component order (against central
// differences of the reconstruction and the analytic gradient of a point primitive),
// determinism and thread safety, invalidation, updates after edits, and the placement rules
// on the bundled scenes.
#include <gtest/gtest.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>
#include <random>
#include <set>
#include <thread>

#include "tree_gen.h"
#include "blot/blobtree/edit.h"
#include "blot/blobtree/error.h"
#include "blot/blobtree/program.h"
#include "blot/blobtree/scene.h"
#include "blot/polygonize/field_cache.h"

using namespace blot::blobtree;
using namespace blot::polygonize;

namespace {

// ---- Helpers --------------------------------------------------------------------------------

const Tree& sceneTree(const std::string& name) {
  static std::map<std::string, Scene> scenes;
  auto it = scenes.find(name);
  if (it == scenes.end())
    it = scenes.emplace(name, loadScene(std::string(BLOT_SOURCE_DIR) + "/scenes/" + name + ".json")).first;
  return it->second.tree;
}

NodeId byName(const Tree& t, const std::string& name) {
  NodeId found = kNoNode;
  for (NodeId id : t.subtree(t.root()))
    if (t.node(id).name == name) {
      EXPECT_EQ(found, kNoNode) << "two nodes named " << name;
      found = id;
    }
  EXPECT_NE(found, kNoNode) << "no node named " << name;
  return found;
}

using blot::test::Points;

struct Field {
  std::vector<float> v, gx, gy, gz;
  explicit Field(std::size_t n = 0) : v(n), gx(n), gy(n), gz(n) {}
  Vec3 grad(std::size_t i) const { return {gx[i], gy[i], gz[i]}; }
  FieldSoA soa(bool grad) { return grad ? FieldSoA{v.data(), gx.data(), gy.data(), gz.data()} : FieldSoA{v.data()}; }
};

Field evalProgram(const Program& p, const Points& pts, bool grad = true) {
  Field f(pts.size());
  Workspace ws;
  p.evaluate(pts.soa(), f.soa(grad), ws);
  return f;
}

// Through the FieldSource interface, in batches like the program's.
Field evalSource(const FieldSource& s, const Points& pts, bool grad = true) {
  Field f(pts.size());
  for (std::size_t b = 0; b < pts.size(); b += kBatchSize) {
    std::size_t m = std::min(kBatchSize, pts.size() - b);
    s.evaluate(pts.x.data() + b, pts.y.data() + b, pts.z.data() + b, m, f.v.data() + b,
               grad ? f.gx.data() + b : nullptr, f.gy.data() + b, f.gz.data() + b);
  }
  return f;
}

// Uniform random points in `box` whose exact field lies in [lo, hi] (rejection sampling).
Points bandPoints(const Program& exact, const Box3& box, unsigned seed, std::size_t n, float lo, float hi) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(box.lo.x, box.hi.x), uy(box.lo.y, box.hi.y), uz(box.lo.z, box.hi.z);
  Points out;
  for (int round = 0; round < 400 && out.size() < n; ++round) {
    Points cand;
    for (int i = 0; i < 4096; ++i) cand.add({ux(rng), uy(rng), uz(rng)});
    Field f = evalProgram(exact, cand, false);
    for (std::size_t i = 0; i < cand.size() && out.size() < n; ++i)
      if (f.v[i] >= lo && f.v[i] <= hi) out.add(cand.at(i));
  }
  return out;
}

// Lattice line i of voxel size h, as field_cache.h defines it: float(i * h).
float lattice(double h, std::int64_t i) { return float(double(i) * h); }

// The lattice cell holding x: lattice(h, i) <= x < lattice(h, i + 1).
std::int64_t cellOf(double h, float x) {
  auto i = std::int64_t(std::floor(double(x) / h));
  while (lattice(h, i) > x) --i;
  while (lattice(h, i + 1) <= x) ++i;
  return i;
}

// The 27 points of the cell holding each point at fractions 0, 1/2, 1 along each axis (27
// consecutive entries per point).
Points cellProbes(double h, const Points& pts) {
  Points out;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const float p[3] = {pts.x[i], pts.y[i], pts.z[i]};
    double lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      std::int64_t k = cellOf(h, p[a]);
      lo[a] = lattice(h, k), hi[a] = lattice(h, k + 1);
    }
    for (int k = 0; k < 27; ++k) {
      const int f[3] = {k % 3, (k / 3) % 3, k / 9};
      Vec3 q;
      for (int a = 0; a < 3; ++a) q[a] = lo[a] + (hi[a] - lo[a]) * 0.5 * f[a];
      out.add(q);
    }
  }
  return out;
}

// A local Lipschitz estimate L_local per point: the largest exact gradient norm over the 27
// probes of its cell (corners, edge and face midpoints, centre).
std::vector<double> cellLipschitz(double h, const Program& exact, const Points& pts) {
  Field f = evalProgram(exact, cellProbes(h, pts));
  std::vector<double> L(pts.size(), 0);
  for (std::size_t i = 0; i < pts.size(); ++i)
    for (int k = 0; k < 27; ++k) L[i] = std::max(L[i], length(f.grad(27 * i + k)));
  return L;
}

// Whether the exact gradient is smooth over the point's B-spline stencil (a cube of
// half-width 1.5h): second differences of the gradient along the 3 axes and the 4 diagonals
// (which together cross every plane that cuts the cube) stay below tau * L. A CSG crease or
// a clamp inside the stencil makes one of them O(|grad f|).
std::vector<bool> smoothAt(const Program& exact, const Points& pts, double h, double tau,
                           const std::vector<double>& L) {
  static const Vec3 dirs[7] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}, {1, 1, -1}, {1, -1, 1}, {-1, 1, 1}};
  Points probe;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    probe.add(pts.at(i));
    for (const Vec3& d : dirs) probe.add(pts.at(i) + d * (1.5 * h)), probe.add(pts.at(i) - d * (1.5 * h));
  }
  Field f = evalProgram(exact, probe);
  std::vector<bool> ok(pts.size(), true);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    std::size_t b = 15 * i;
    for (int k = 0; k < 7; ++k) {
      Vec3 second = f.grad(b + 1 + 2 * k) + f.grad(b + 2 + 2 * k) - 2.0 * f.grad(b);
      if (length(second) > tau * std::max(L[i], 1e-3)) ok[i] = false;
    }
  }
  return ok;
}

Program exactProgram(const Tree& t, NodeId id) { return Program::compile(t.worldSubtree(id)); }

// ---- Reconstruction ------------------------------------------------------------------------

// Measured bounds, stated in field_cache.h: values within kValueC * L_local * h where the
// field is smooth over the stencil and kValueCreaseC * L_local * h anywhere (trilinear);
// gradients within kGradTol * L_local away from creases.
constexpr double kValueC = 0.15;
constexpr double kValueCreaseC = 0.5;
constexpr double kQuadValueC = 0.15;  // tri-quadratic values where smooth (measured 0.071)
constexpr double kGradTol = 0.05;

TEST(FieldCache, ExactAtLatticePoints) {
  const Tree& t = sceneTree("gremlin");
  for (const char* name : {"body", "horned head"}) {
    NodeId id = byName(t, name);
    FieldCache cache(t, id, 0.03);
    Program exact = exactProgram(t, id);
    Points near = bandPoints(exact, exact.bounds(), 11, 1500, 0.05f, 0.95f);
    // Snap to the nearest lattice point.
    Points lattice;
    for (std::size_t i = 0; i < near.size(); ++i)
      lattice.add({cache.latticeCoord(std::llround(near.x[i] / cache.voxel())),
                   cache.latticeCoord(std::llround(near.y[i] / cache.voxel())),
                   cache.latticeCoord(std::llround(near.z[i] / cache.voxel()))});
    Field c = evalSource(cache, lattice), e = evalProgram(exact, lattice);
    std::size_t bitEqual = 0;
    for (std::size_t i = 0; i < lattice.size(); ++i) {
      ASSERT_NEAR(c.v[i], e.v[i], 2e-6) << name << " lattice point " << i;
      bitEqual += c.v[i] == e.v[i];
    }
    // Bit for bit: the fill ran the same program on the same float point (were a batch's
    // pruning ever to change the program's rounding, this would show it).
    EXPECT_EQ(bitEqual, lattice.size()) << name;
    std::printf("[ measure  ] %s: %zu of %zu lattice points bit-equal to the exact program\n", name, bitEqual,
                lattice.size());
  }
}

TEST(FieldCache, ValuesWithinReconstructionError) {
  struct Case {
    const char* scene;
    const char* node;
  };
  const Case cases[] = {{"gremlin", "body"}, {"gremlin", "horned head"}, {"jug", "solid jug"}, {"jug", "cavity"}};
  for (double h : {0.025, 0.05}) {
    for (const Case& k : cases) {
      const Tree& t = sceneTree(k.scene);
      NodeId id = byName(t, k.node);
      FieldCache cache(t, id, h);
      Program exact = exactProgram(t, id);
      Points pts = bandPoints(exact, exact.bounds(), 7, 2000, 0.05f, 0.95f);
      ASSERT_GT(pts.size(), 1000u);
      Field c = evalSource(cache, pts, false), e = evalProgram(exact, pts, false);
      std::vector<double> L = cellLipschitz(h, exact, pts);
      std::vector<bool> smooth = smoothAt(exact, pts, h, 0.2, L);
      double worst[2] = {0, 0}, mean = 0, worstAbs = 0;
      for (std::size_t i = 0; i < pts.size(); ++i) {
        double err = std::abs(double(c.v[i]) - e.v[i]);
        // Guaranteed: the subtree's global Lipschitz bound.
        ASSERT_LE(err, std::sqrt(3.0) / 2 * cache.lipschitz() * h + 1e-6) << k.node << " point " << i;
        double ratio = err / std::max(L[i] * h, 1e-9);
        if (L[i] * h > 1e-6) worst[smooth[i]] = std::max(worst[smooth[i]], ratio), mean += ratio;
        worstAbs = std::max(worstAbs, err);
        // Measured: kValueC where the field is smooth over the cell, kValueCreaseC anywhere.
        EXPECT_LE(err, (smooth[i] ? kValueC : kValueCreaseC) * L[i] * h + 2e-6)
            << k.node << " h " << h << " point " << i << (smooth[i] ? " (smooth)" : " (crease)");
      }
      std::printf("[ measure  ] %s/%s h=%.3f: value error / (L_local h): max %.3f smooth, %.3f at creases, "
                  "mean %.4f; max abs %.1e\n",
                  k.scene, k.node, h, worst[1], worst[0], mean / double(pts.size()), worstAbs);
    }
  }
}

TEST(FieldCache, TriQuadraticValuesWithinReconstructionError) {
  // The C1 value filter smooths: larger errors than trilinear, still within the bound.
  const std::pair<const char*, const char*> cases[] = {{"gremlin", "body"}, {"jug", "solid jug"}};
  for (double h : {0.025, 0.05}) {
    for (const auto& [scene, name] : cases) {
      const Tree& t = sceneTree(scene);
      NodeId id = byName(t, name);
      FieldCache cache(t, id, h, {ValueFilter::TriQuadratic, {}});
      Program exact = exactProgram(t, id);
      Points pts = bandPoints(exact, exact.bounds(), 8, 1500, 0.05f, 0.95f);
      Field c = evalSource(cache, pts, false), e = evalProgram(exact, pts, false);
      std::vector<double> L = cellLipschitz(h, exact, pts);
      std::vector<bool> smooth = smoothAt(exact, pts, h, 0.2, L);
      double worst[2] = {0, 0};
      for (std::size_t i = 0; i < pts.size(); ++i) {
        double err = std::abs(double(c.v[i]) - e.v[i]);
        ASSERT_LE(err, std::sqrt(3.0) / 2 * cache.lipschitz() * h + 1e-6) << name << " point " << i;
        worst[smooth[i]] = std::max(worst[smooth[i]], err / std::max(L[i] * h, 1e-9));
        EXPECT_LE(err, (smooth[i] ? kQuadValueC : kValueCreaseC) * L[i] * h + 2e-6) << name << " h " << h << " point " << i;
      }
      std::printf("[ measure  ] tri-quadratic values %s h=%.3f: error / (L_local h) max %.3f smooth, %.3f at creases\n",
                  name, h, worst[1], worst[0]);
    }
  }
}

TEST(FieldCache, GradientsWithinToleranceAwayFromCreases) {
  const Tree& g = sceneTree("gremlin");
  const Tree& j = sceneTree("jug");
  const std::pair<const Tree*, const char*> cases[] = {{&g, "body"}, {&g, "horned head"}, {&j, "solid jug"}};
  for (double h : {0.025, 0.05}) {
    for (const auto& [t, name] : cases) {
      NodeId id = byName(*t, name);
      FieldCache cache(*t, id, h);
      Program exact = exactProgram(*t, id);
      Points pts = bandPoints(exact, exact.bounds(), 5, 2000, 0.05f, 0.95f);
      Field c = evalSource(cache, pts), e = evalProgram(exact, pts);
      std::vector<double> L = cellLipschitz(h, exact, pts);
      std::vector<bool> smooth = smoothAt(exact, pts, h, 0.2, L);
      double worst = 0, mean = 0, cosWorst = 1;
      std::size_t used = 0;
      for (std::size_t i = 0; i < pts.size(); ++i) {
        if (!smooth[i]) continue;
        ++used;
        double err = length(c.grad(i) - e.grad(i)) / std::max(L[i], 1e-3);
        worst = std::max(worst, err), mean += err;
        EXPECT_LE(err, kGradTol) << name << " h " << h << " point " << i;
        if (length(e.grad(i)) > 0.1 * L[i] && length(c.grad(i)) > 0)
          cosWorst = std::min(cosWorst, dot(normalize(c.grad(i)), normalize(e.grad(i))));
      }
      EXPECT_GT(used, 100u) << name << ": the crease filter dropped almost every point";
      std::printf("[ measure  ] %s h=%.3f: gradient error max %.4f, mean %.4f (x L_local), %zu/%zu smooth points, worst normal cos %.5f\n",
                  name, h, worst, mean / double(used), used, pts.size(), cosWorst);
    }
  }
}

// A single point primitive: f = (1 - r^2/R^2)^3, grad f = -6 (1 - r^2/R^2)^2 (p - c) / R^2.
Tree pointTree(const Vec3& c, double R) {
  Tree t;
  Node p = makeNode(NodeType::Point);
  p.id = t.allocateId();
  p.center = c;
  p.radius = R;
  t.put(p);
  t.setRoot(p.id);
  t.relink();
  return t;
}

TEST(FieldCache, GradientMatchesPointPrimitiveAnalytically) {
  const Vec3 c{0.13, -0.21, 0.37};
  const double R = 1.1;
  Tree t = pointTree(c, R);
  // Points away from the centre in a direction whose components all differ (|z| the
  // largest, x the smallest), so a missing 1/h or a (gx, gy, gx) order shows at once.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  Points pts;
  while (pts.size() < 600) {
    Vec3 d{0.3 * u(rng), 0.6 * u(rng), 0.9 * u(rng)};
    double r = length(d);
    if (r > 0.2 && r < 0.8 * R) pts.add(c + d);
  }
  double previous = 0;
  for (double h : {0.08, 0.04, 0.02}) {
    FieldCache cache(t, t.root(), h);
    Field f = evalSource(cache, pts);
    double worst = 0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      Vec3 d = pts.at(i) - c;
      double s = 1 - dot(d, d) / (R * R);
      Vec3 g = d * (-6 * s * s / (R * R));
      // Component by component, in order.
      const double tol = 5 * h * h;  // measured: 4.3 h^2 at most
      EXPECT_NEAR(f.gx[i], g.x, tol) << "gx h " << h << " point " << i;
      EXPECT_NEAR(f.gy[i], g.y, tol) << "gy h " << h << " point " << i;
      EXPECT_NEAR(f.gz[i], g.z, tol) << "gz h " << h << " point " << i;
      worst = std::max(worst, length(f.grad(i) - g));
    }
    // The error falls with h (O(h^2)); a gradient not divided by h would scale with h.
    if (previous > 0) {
      EXPECT_LT(worst, 0.5 * previous) << "h " << h;
    }
    previous = worst;
    std::printf("[ measure  ] point primitive h=%.2f: worst gradient error %.2e = %.2f h^2 (max |grad| %.2f)\n", h,
                worst, worst / (h * h), kernelLipschitz(Kernel::Wyvill) / R);
  }
}

TEST(FieldCache, GradientIsDerivativeOfTriQuadraticReconstruction) {
  const Tree& t = sceneTree("gremlin");
  NodeId id = byName(t, "body");
  const double h = 0.04;
  FieldCache quad(t, id, h, {ValueFilter::TriQuadratic, {}});
  Program exact = exactProgram(t, id);
  Points pts = bandPoints(exact, exact.bounds(), 9, 500, 0.1f, 0.9f);
  // Central differences of the tri-quadratic values, per axis, against its gradient.
  const double eps = 0.02 * h;
  Field f = evalSource(quad, pts);
  for (int axis = 0; axis < 3; ++axis) {
    Points plus = pts, minus = pts;
    std::vector<float>& pp = axis == 0 ? plus.x : axis == 1 ? plus.y : plus.z;
    std::vector<float>& mm = axis == 0 ? minus.x : axis == 1 ? minus.y : minus.z;
    std::vector<double> step(pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i) {
      pp[i] = float(pp[i] + eps), mm[i] = float(mm[i] - eps);
      step[i] = double(pp[i]) - double(mm[i]);  // the float points' actual separation
    }
    Field fp = evalSource(quad, plus, false), fm = evalSource(quad, minus, false);
    const std::vector<float>& g = axis == 0 ? f.gx : axis == 1 ? f.gy : f.gz;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      double cd = (double(fp.v[i]) - fm.v[i]) / step[i];
      EXPECT_NEAR(g[i], cd, 2e-3 * (1 + std::abs(cd))) << "axis " << axis << " point " << i;
    }
  }
}

TEST(FieldCache, GradientEqualsTrilinearDifferencesAtCellCentres) {
  // At a cell centre the B-spline's derivative weights along the axis are (-1, 1)/h on the
  // cell's two faces and its other weights (1/2, 1/2): the gradient is exactly the central
  // difference of the trilinear values there (which are linear along each axis in a cell).
  const Tree& t = sceneTree("jug");
  NodeId id = byName(t, "solid jug");
  const double h = 0.05;
  FieldCache cache(t, id, h);
  Program exact = exactProgram(t, id);
  Points near = bandPoints(exact, exact.bounds(), 13, 400, 0.1f, 0.9f);
  Points centres;
  for (std::size_t i = 0; i < near.size(); ++i) {
    auto mid = [&](float x) {
      std::int64_t k = cellOf(h, x);
      return 0.5 * (double(cache.latticeCoord(k)) + cache.latticeCoord(k + 1));
    };
    centres.add({mid(near.x[i]), mid(near.y[i]), mid(near.z[i])});
  }
  Field f = evalSource(cache, centres);
  const double eps = h / 4;
  std::size_t checked = 0;
  for (int axis = 0; axis < 3; ++axis) {
    Points plus = centres, minus = centres;
    std::vector<float>& pp = axis == 0 ? plus.x : axis == 1 ? plus.y : plus.z;
    std::vector<float>& mm = axis == 0 ? minus.x : axis == 1 ? minus.y : minus.z;
    std::vector<double> step(centres.size());
    for (std::size_t i = 0; i < centres.size(); ++i) {
      pp[i] = float(pp[i] + eps), mm[i] = float(mm[i] - eps);
      step[i] = double(pp[i]) - double(mm[i]);
    }
    Field fp = evalSource(cache, plus, false), fm = evalSource(cache, minus, false);
    const std::vector<float>& g = axis == 0 ? f.gx : axis == 1 ? f.gy : f.gz;
    for (std::size_t i = 0; i < centres.size(); ++i) {
      double cd = (double(fp.v[i]) - fm.v[i]) / step[i];
      EXPECT_NEAR(g[i], cd, 2e-4 * (1 + std::abs(cd))) << "axis " << axis << " point " << i;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 3 * centres.size());
}

TEST(FieldCache, ZeroOutsideBoundsWithoutFilling) {
  const Tree& t = sceneTree("gremlin");
  NodeId id = byName(t, "left wrist");
  FieldCache cache(t, id, 0.05);
  Box3 b = cache.bounds();
  Points out;
  out.add(b.hi + Vec3{0.01, 0, 0});
  out.add(b.lo - Vec3{0, 0.5, 0});
  out.add({b.center().x, b.center().y, b.hi.z + 1});
  out.add({std::nanf(""), 0, 0});
  Field f = evalSource(cache, out);
  for (std::size_t i = 0; i < out.size(); ++i) {
    EXPECT_EQ(f.v[i], 0.f);
    EXPECT_EQ(f.gx[i], 0.f);
    EXPECT_EQ(f.gy[i], 0.f);
    EXPECT_EQ(f.gz[i], 0.f);
  }
  EXPECT_EQ(cache.brickCount(), 0u);
  EXPECT_EQ(cache.stats().fills, 0u);
}

TEST(FieldCache, CountersAndUniformBricks) {
  const Tree& t = sceneTree("gremlin");
  NodeId id = byName(t, "body");
  FieldCache cache(t, id, 0.05);
  Program exact = exactProgram(t, id);
  // Points far from any primitive but inside the bounds give uniform zero bricks.
  Points zeros = bandPoints(exact, exact.bounds(), 17, 300, 0.f, 0.f);
  Points near = bandPoints(exact, exact.bounds(), 18, 300, 0.2f, 0.8f);
  const std::size_t emptyBytes = cache.bytes();  // the lock-free index only
  evalSource(cache, zeros);
  FieldCacheStats a = cache.stats();
  EXPECT_GT(a.bricks, 0u);
  EXPECT_EQ(a.fills, a.bricks);
  evalSource(cache, near);
  FieldCacheStats b = cache.stats();
  EXPECT_GT(b.bricks - b.uniformBricks, 0u);
  EXPECT_LT(b.uniformBricks, b.bricks);
  EXPECT_GE(b.bytes, emptyBytes + (b.bricks - b.uniformBricks) * 1331 * sizeof(float));
  EXPECT_EQ(cache.bytes(), b.bytes);
  EXPECT_EQ(cache.brickCount(), b.bricks);
  // A warm cache computes nothing more.
  evalSource(cache, near);
  evalSource(cache, zeros);
  EXPECT_EQ(cache.stats().fills, b.fills);
  EXPECT_EQ(cache.stats().exactSamples, b.exactSamples);
  cache.clear();
  EXPECT_EQ(cache.brickCount(), 0u);
  EXPECT_EQ(cache.stats().uniformBricks, 0u);
  EXPECT_EQ(cache.bytes(), emptyBytes);
}

TEST(FieldCache, RejectsBadArguments) {
  const Tree& t = sceneTree("gremlin");
  EXPECT_THROW(FieldCache(t, byName(t, "body"), 0.0), blot::Error);
  EXPECT_THROW(FieldCache(t, byName(t, "body"), -1.0), blot::Error);
  EXPECT_THROW(FieldCache(t, byName(t, "body"), std::nan("")), blot::Error);
  EXPECT_THROW(FieldCache(t, byName(t, "body"), 1e-12), blot::Error);  // lattice too fine
  EXPECT_THROW(FieldCache(t, 999999, 0.05), blot::Error);
  // Below a bend: the program's coordinates there are not world coordinates.
  EXPECT_THROW(FieldCache(t, byName(t, "tail"), 0.05), blot::Error);
  EXPECT_THROW(planCaches(t, 0.0), blot::Error);
  EXPECT_THROW(planCaches(t, 0.1, {0.0, 1, 2}), blot::Error);
}

// ---- Concurrency ---------------------------------------------------------------------------

TEST(FieldCache, ConcurrentEvaluationIsDeterministic) {
  const Tree& t = sceneTree("gremlin");
  NodeId id = byName(t, "body");
  const double h = 0.04;
  Program exact = exactProgram(t, id);
  Points pts = bandPoints(exact, exact.bounds(), 21, 6000, 0.02f, 0.98f);
  // Single-threaded reference on its own cache.
  FieldCache serial(t, id, h);
  Field ref = evalSource(serial, pts);
  // A cold cache hit by 8 tasks at once, each evaluating every point in its own order (so
  // the tasks race to fill the same bricks).
  FieldCache shared(t, id, h);
  constexpr int kTasks = 8;
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, kTasks);
  std::vector<Field> results(kTasks, Field(pts.size()));
  std::mutex m;
  std::set<std::thread::id> seen;
  tbb::parallel_for(0, kTasks, 1, [&](int task) {
    {
      std::lock_guard<std::mutex> lock(m);
      seen.insert(std::this_thread::get_id());
    }
    std::vector<std::size_t> order(pts.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::shuffle(order.begin(), order.end(), std::mt19937(unsigned(100 + task)));
    Points mine;
    for (std::size_t i : order) mine.add(pts.at(i));
    Field f = evalSource(shared, mine);
    for (std::size_t k = 0; k < order.size(); ++k) {
      std::size_t i = order[k];
      results[task].v[i] = f.v[k], results[task].gx[i] = f.gx[k];
      results[task].gy[i] = f.gy[k], results[task].gz[i] = f.gz[k];
    }
  });
  std::printf("[ measure  ] %zu distinct threads ran the %d tasks\n", seen.size(), kTasks);
  for (int task = 0; task < kTasks; ++task) {
    EXPECT_EQ(std::memcmp(results[task].v.data(), ref.v.data(), pts.size() * sizeof(float)), 0) << task;
    EXPECT_EQ(std::memcmp(results[task].gx.data(), ref.gx.data(), pts.size() * sizeof(float)), 0) << task;
    EXPECT_EQ(std::memcmp(results[task].gy.data(), ref.gy.data(), pts.size() * sizeof(float)), 0) << task;
    EXPECT_EQ(std::memcmp(results[task].gz.data(), ref.gz.data(), pts.size() * sizeof(float)), 0) << task;
  }
  // Every brick was filled exactly once, and the two caches hold the same bricks.
  EXPECT_EQ(shared.stats().fills, shared.brickCount());
  EXPECT_EQ(shared.brickCount(), serial.brickCount());
}

TEST(CacheSet, ParallelProgramThroughCachesIsDeterministic) {
  const Tree& t = sceneTree("gremlin");
  Program exact = Program::compile(t);
  Points pts = bandPoints(exact, t.worldBounds(), 23, 20000, 0.02f, 0.98f);
  CacheSet a(t, 0.08), b(t, 0.08);
  Program pa = Program::compile(t, a.options()), pb = Program::compile(t, b.options());
  Field fa = evalProgram(pa, pts);
  Field fb(pts.size());
  {
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 4);
    pb.evaluateParallel(pts.soa(), fb.soa(true));
  }
  EXPECT_EQ(std::memcmp(fa.v.data(), fb.v.data(), pts.size() * sizeof(float)), 0);
  EXPECT_EQ(std::memcmp(fa.gx.data(), fb.gx.data(), pts.size() * sizeof(float)), 0);
  EXPECT_EQ(std::memcmp(fa.gy.data(), fb.gy.data(), pts.size() * sizeof(float)), 0);
  EXPECT_EQ(std::memcmp(fa.gz.data(), fb.gz.data(), pts.size() * sizeof(float)), 0);
}

// ---- Invalidation and edits ----------------------------------------------------------------

TEST(FieldCache, InvalidateDropsOnlyBricksMeetingTheBox) {
  const Tree& t = sceneTree("gremlin");
  NodeId id = byName(t, "body");
  FieldCache cache(t, id, 0.04);
  Program exact = exactProgram(t, id);
  evalSource(cache, bandPoints(exact, exact.bounds(), 31, 4000, 0.02f, 0.98f));
  auto keyOf = [](const BrickCoord& b) { return std::tuple{b.x, b.y, b.z}; };
  const Vec3 q = bandPoints(exact, exact.bounds(), 33, 1, 0.45f, 0.55f).at(0);
  Box3 boxes[] = {Box3::of({0.3, -1.8, -0.2}, {0.9, -1.2, 0.6}),  // around the left knee
                        Box3{},  // a small box around a surface point (below)
                        Box3{}};                                            // empty: drops nothing
  boxes[1] = Box3::of(q - Vec3{0.01, 0.01, 0.01}, q + Vec3{0.01, 0.01, 0.01});
  for (const Box3& box : boxes) {
    std::set<std::tuple<int, int, int>> before, expectKept;
    std::size_t meeting = 0;
    for (const BrickCoord& b : cache.brickCoords()) {
      before.insert(keyOf(b));
      if (!box.isEmpty() && cache.brickBounds(b).overlaps(box)) ++meeting;
      else expectKept.insert(keyOf(b));
    }
    const std::size_t n = cache.brickCount();
    ASSERT_EQ(n, before.size());
    if (!box.isEmpty()) {
      EXPECT_GT(meeting, 0u);
    }
    cache.invalidate(box);
    std::set<std::tuple<int, int, int>> after;
    for (const BrickCoord& b : cache.brickCoords()) after.insert(keyOf(b));
    EXPECT_EQ(cache.brickCount(), n - meeting);
    EXPECT_EQ(after, expectKept);
    std::printf("[ measure  ] invalidate: %zu bricks before, %zu met the box, %zu after\n", n, meeting,
                cache.brickCount());
  }
  // Refilled bricks give the same values as before.
  Points pts = bandPoints(exact, boxes[0], 32, 300, 0.05f, 0.95f);
  FieldCache fresh(t, id, 0.04);
  Field a = evalSource(cache, pts), b = evalSource(fresh, pts);
  EXPECT_EQ(std::memcmp(a.v.data(), b.v.data(), pts.size() * sizeof(float)), 0);
}

// Values of a program evaluated through caches of voxel h against a fresh uncached program
// at random points of `box` with field in [0.02, 0.98]: the largest error over L_local h,
// at points where the field is smooth over the stencil and anywhere.
struct Agreement {
  double smooth = 0, all = 0;
};
Agreement compareWithExact(const Tree& t, const Program& cached, double h, const Box3& box, unsigned seed,
                           std::size_t n) {
  Program exact = Program::compile(t);
  Points pts = bandPoints(exact, box, seed, n, 0.02f, 0.98f);
  EXPECT_GT(pts.size(), n / 2);
  Field c = evalProgram(cached, pts, false), e = evalProgram(exact, pts, false);
  std::vector<double> L = cellLipschitz(h, exact, pts);
  std::vector<bool> smooth = smoothAt(exact, pts, h, 0.2, L);
  Agreement a;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    double r = std::abs(double(c.v[i]) - e.v[i]) / std::max(L[i] * h, 1e-6);
    a.all = std::max(a.all, r);
    if (smooth[i]) a.smooth = std::max(a.smooth, r);
  }
  return a;
}

void expectAgrees(const Agreement& a, const char* what) {
  std::printf("[ measure  ] %s: error / (L_local h) max %.3f smooth, %.3f anywhere\n", what, a.smooth, a.all);
  EXPECT_LE(a.smooth, kValueC) << what;
  EXPECT_LE(a.all, kValueCreaseC) << what;
}

TEST(CacheSet, ParameterEditInsideCachedSubtree) {
  Tree t = sceneTree("gremlin");
  const double cell = 0.08, h = cell / 2;
  CacheSet caches(t, cell);
  Program prog = Program::compile(t, caches.options());
  // Warm every cache.
  Program exact0 = Program::compile(t);
  Points warm = bandPoints(exact0, t.worldBounds(), 41, 20000, 0.02f, 0.98f);
  evalProgram(prog, warm);
  // A stale copy that will not be told about the edit (negative control).
  CacheSet stale(t, cell);
  Program staleProg = Program::compile(t, stale.options());
  evalProgram(staleProg, warm);

  // Move the left knee (inside the cached "torso and legs", "body") by 0.3.
  NodeId knee = byName(t, "left knee");
  EditHistory history(t);
  EditResult r = history.setParam(knee, "center", Vec3{0.9, -1.45, 0.45});
  ASSERT_FALSE(r.dirty.isEmpty());
  std::size_t total = 0, meeting = 0;
  for (NodeId id : caches.nodes())
    for (const BrickCoord& b : caches.find(id)->brickCoords()) {
      ++total;
      meeting += caches.find(id)->brickBounds(b).overlaps(r.dirty);
    }
  CacheUpdate u = caches.update(t, r.dirty);
  EXPECT_EQ(u.kept, caches.size());
  EXPECT_EQ(u.created, 0u);
  EXPECT_EQ(u.dropped, 0u);
  // Only the bricks meeting the dirty box were dropped (in every cache, nested or not).
  EXPECT_EQ(caches.stats().bricks, total - meeting);
  EXPECT_GT(meeting, 0u);
  EXPECT_LT(meeting, total / 2);
  prog = Program::compile(t, caches.options());
  expectAgrees(compareWithExact(t, prog, h, r.dirty, 42, 1500), "after the edit, near the knee");
  expectAgrees(compareWithExact(t, prog, h, t.worldBounds(), 43, 3000), "after the edit, everywhere");
  // Without the update, the edit shows: the same comparison fails near the knee.
  Agreement staleErr = compareWithExact(t, staleProg, h, r.dirty, 42, 1500);
  EXPECT_GT(staleErr.all, 4 * kValueCreaseC) << "the edit is too small for the test to see a stale cache";
}

TEST(CacheSet, StructuralEdits) {
  Tree t = sceneTree("gremlin");
  const double cell = 0.1, h = cell / 2;
  CacheSet caches(t, cell);
  const std::size_t planned = caches.size();
  EXPECT_EQ(planned, 6u);
  Program prog = Program::compile(t, caches.options());
  Program exact0 = Program::compile(t);
  evalProgram(prog, bandPoints(exact0, t.worldBounds(), 51, 8000, 0.02f, 0.98f));
  EditHistory history(t);

  // 1. Add a primitive inside a cached subtree: the plan is unchanged, caches are kept.
  Node extra = makeNode(NodeType::Point);
  extra.center = {0.0, -0.3, 0.9};
  extra.radius = 0.6;
  EditResult r1 = history.add(byName(t, "torso"), extra);
  CacheUpdate u1 = caches.update(t, r1.dirty);
  EXPECT_EQ(u1.kept, planned);
  EXPECT_EQ(u1.created + u1.dropped, 0u);
  prog = Program::compile(t, caches.options());
  expectAgrees(compareWithExact(t, prog, h, r1.dirty, 52, 1000), "after adding a primitive");

  // 2. Wrap a cached node in a twist: it (and the cached node below it) may no longer be
  //    replaced, so their caches go; the rest stay.
  Node twist = makeNode(NodeType::Twist);
  twist.rate = 0.4;
  twist.axis = {0, 1, 0};
  NodeId wrist = byName(t, "left wrist");
  EditResult r2 = history.wrap(wrist, twist);
  CacheUpdate u2 = caches.update(t, r2.dirty);
  EXPECT_EQ(caches.find(wrist), nullptr);
  EXPECT_EQ(u2.dropped, 1u);
  EXPECT_EQ(u2.kept, planned - 1);
  prog = Program::compile(t, caches.options());
  expectAgrees(compareWithExact(t, prog, h, t.worldBounds(), 53, 2000), "after wrapping in a twist");

  // 3. Remove a cached node: its cache goes.
  NodeId head = byName(t, "head and ears");
  EditResult r3 = history.remove(head);
  CacheUpdate u3 = caches.update(t, r3.dirty);
  EXPECT_EQ(caches.find(head), nullptr);
  EXPECT_GE(u3.dropped, 1u);
  prog = Program::compile(t, caches.options());
  expectAgrees(compareWithExact(t, prog, h, t.worldBounds(), 54, 2000), "after removing a cached node");

  // 4. Undo everything: the original plan comes back (new caches for the restored nodes).
  for (int i = 0; i < 3; ++i) history.undo();
  Box3 all = t.worldBounds();
  CacheUpdate u4 = caches.update(t, all);
  EXPECT_EQ(caches.size(), planned);
  EXPECT_EQ(u4.created, 2u);
  prog = Program::compile(t, caches.options());
  expectAgrees(compareWithExact(t, prog, h, t.worldBounds(), 55, 2000), "after undoing");
}

TEST(CacheSet, NestedCachesKeepSamplesExact) {
  // The body's cache evaluates its samples through the caches of its planned children;
  // sharing its lattice they return exact samples, so the body's samples stay exact.
  const Tree& t = sceneTree("gremlin");
  const double cell = 0.08;
  CacheSet caches(t, cell);
  NodeId body = byName(t, "body");
  const FieldCache* bc = caches.find(body);
  ASSERT_NE(bc, nullptr);
  EXPECT_LT(bc->program().stats().nodes, exactProgram(t, body).stats().nodes);
  Program exact = exactProgram(t, body);
  Points near = bandPoints(exact, exact.bounds(), 61, 1500, 0.05f, 0.95f);
  Points lattice;
  for (std::size_t i = 0; i < near.size(); ++i)
    lattice.add({bc->latticeCoord(std::llround(near.x[i] / bc->voxel())),
                 bc->latticeCoord(std::llround(near.y[i] / bc->voxel())),
                 bc->latticeCoord(std::llround(near.z[i] / bc->voxel()))});
  Field c = evalSource(*bc, lattice), e = evalProgram(exact, lattice);
  std::size_t bitEqual = 0;
  for (std::size_t i = 0; i < lattice.size(); ++i) {
    ASSERT_NEAR(c.v[i], e.v[i], 2e-6) << i;
    bitEqual += c.v[i] == e.v[i];
  }
  EXPECT_EQ(bitEqual, lattice.size());
  // And the whole tree through the caches agrees with the exact program.
  Program prog = Program::compile(t, caches.options());
  EXPECT_LT(prog.stats().nodes, Program::compile(t).stats().nodes);
  expectAgrees(compareWithExact(t, prog, cell / 2, t.worldBounds(), 62, 3000), "gremlin through nested caches");
}

// ---- Placement -----------------------------------------------------------------------------

bool belowDeformation(const Tree& t, NodeId id) {
  for (NodeId a = t.parentOf(id); a != kNoNode; a = t.parentOf(a)) {
    NodeType ty = t.node(a).type;
    if (ty == NodeType::Twist || ty == NodeType::Taper || ty == NodeType::Bend) return true;
  }
  return false;
}

TEST(Placement, RulesHoldOnEveryBundledScene) {
  std::size_t scenes = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::string(BLOT_SOURCE_DIR) + "/scenes")) {
    if (e.path().extension() != ".json") continue;
    ++scenes;
    const Tree& t = sceneTree(e.path().stem().string());
    for (int maxDepth : {2, 8}) {
      CachePlan plan = planCaches(t, 0.06, {0.5, 1, maxDepth});
      for (NodeId id : t.subtree(t.root())) {
        const Node& n = t.node(id);
        const int d = compositionDepth(t, id);
        bool composite = std::any_of(n.children.begin(), n.children.end(),
                                     [&](NodeId c) { return isCompositeChild(t, c); });
        bool expected = id != t.root() && nodeClass(n.type) == NodeClass::Operator && d >= 1 &&
                        d <= maxDepth && !belowDeformation(t, id) && composite;
        EXPECT_EQ(plan.contains(id), expected) << e.path().filename() << " node " << n.name;
        if (plan.contains(id)) {
          EXPECT_NE(id, t.root());
          EXPECT_TRUE(Program::canReplace(t, id));
          EXPECT_DOUBLE_EQ(plan.voxel.at(id), 0.03);
        }
      }
    }
  }
  EXPECT_GE(scenes, 10u);
}

TEST(Placement, Gremlin) {
  const Tree& t = sceneTree("gremlin");
  auto names = [&](const CachePlan& p) {
    std::set<std::string> s;
    for (const auto& [id, v] : p.voxel) s.insert(t.node(id).name);
    return s;
  };
  // Depth 1: the body and the head (through its transform node); depth 2: their operator
  // children with operator or deformation children.
  EXPECT_EQ(names(planCaches(t, 0.1)), (std::set<std::string>{"body", "horned head", "torso and legs", "left wrist",
                                                                 "right wrist", "head and ears"}));
  EXPECT_EQ(compositionDepth(t, byName(t, "horned head")), 1);
  EXPECT_EQ(compositionDepth(t, byName(t, "head and ears")), 2);
  EXPECT_EQ(compositionDepth(t, t.root()), 0);
  // Deeper plans never go below the tail's bend and twist or the ears' tapers.
  CachePlan deep = planCaches(t, 0.1, {0.5, 1, 10});
  for (const char* name : {"tail", "tail spade", "left ear", "right ear", "left ear flap"})
    EXPECT_FALSE(deep.contains(byName(t, name))) << name;
  for (const char* name : {"left foot", "left ankle", "face", "eyes and teeth"})
    EXPECT_TRUE(deep.contains(byName(t, name))) << name;
  // The jug: only the solid (its other operators have primitive children only).
  const Tree& jug = sceneTree("jug");
  std::set<std::string> j;
  for (const auto& [id, v] : planCaches(jug, 0.1).voxel) j.insert(jug.node(id).name);
  EXPECT_EQ(j, (std::set<std::string>{"solid jug"}));
}

TEST(Placement, AboveDeformationsNeverBelow) {
  // root blend -> { twist -> blend A -> {blend, point}, blend B -> {twist -> point, point} }
  Tree t;
  auto add = [&](NodeType type, std::vector<NodeId> kids) {
    Node n = makeNode(type);
    n.id = t.allocateId();
    n.children = std::move(kids);
    if (type == NodeType::Twist) n.rate = 0.5;
    t.put(n);
    return n.id;
  };
  NodeId p1 = add(NodeType::Point, {}), p2 = add(NodeType::Point, {}), p3 = add(NodeType::Point, {}),
         p4 = add(NodeType::Point, {}), p5 = add(NodeType::Point, {});
  NodeId inner = add(NodeType::Blend, {p1, p2});
  NodeId a = add(NodeType::Blend, {inner, p3});
  NodeId twistA = add(NodeType::Twist, {a});
  NodeId twistB = add(NodeType::Twist, {p4});
  NodeId b = add(NodeType::Blend, {twistB, p5});
  NodeId root = add(NodeType::Blend, {twistA, b});
  t.setRoot(root);
  t.relink();
  t.checkInvariants();
  CachePlan plan = planCaches(t, 0.1);
  EXPECT_FALSE(plan.contains(root));
  EXPECT_FALSE(plan.contains(a)) << "below a twist";
  EXPECT_FALSE(plan.contains(inner)) << "below a twist";
  EXPECT_TRUE(plan.contains(b)) << "above a twist";
  EXPECT_EQ(plan.size(), 1u);
  // The cache above the twist reproduces the field.
  CacheSet caches(t, plan);
  Program prog = Program::compile(t, caches.options());
  expectAgrees(compareWithExact(t, prog, 0.05, t.worldBounds(), 71, 2000), "a cache above a twist");
}

}  // namespace
