// Witkin-Heckbert surface particles (npr/particles.h): on a sphere (a point primitive) they lie
// on the analytic surface with outward normals, their count is near the target, their
// nearest-neighbour spacing is even and matches the hexagonal packing the target implies, and
// they cover the whole sphere; the same seed gives the same particles with one or two
// threads; rings, blends and the gremlin are sampled on their surfaces; bad options and
// empty fields are errors.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "blot/blobtree/error.h"
#include "blot/blobtree/scene.h"
#include "blot/npr/field.h"
#include "blot/npr/particles.h"
#include "error_helpers.h"
#include "tree_gen.h"

using namespace blot::blobtree;
using blot::npr::Field;
using blot::npr::Particle;
using blot::npr::ParticleOptions;
using blot::npr::ParticleStats;
using blot::npr::sampleSurface;
using blot::test::combineNodes;

namespace {

constexpr double kPi = std::numbers::pi;

Node point(const Vec3& c, double R) {
  Node n = makeNode(NodeType::Point);
  n.center = c;
  n.radius = R;
  return n;
}

Tree sphereTree(const Vec3& c, double R) { return combineNodes(NodeType::Blend, {point(c, R)}); }

// Nearest-neighbour distance of every particle (brute force).
std::vector<double> nearestDistances(const std::vector<Particle>& ps) {
  std::vector<double> d(ps.size(), INFINITY);
  for (std::size_t i = 0; i < ps.size(); ++i)
    for (std::size_t j = i + 1; j < ps.size(); ++j) {
      const double l = length(ps[i].position - ps[j].position);
      d[i] = std::min(d[i], l), d[j] = std::min(d[j], l);
    }
  return d;
}

struct MeanCv {
  double mean = 0, cv = 0;
};
MeanCv meanCv(const std::vector<double>& v) {
  double s = 0, s2 = 0;
  for (double x : v) s += x, s2 += x * x;
  const double n = double(v.size()), mean = s / n;
  return {mean, std::sqrt(std::max(0.0, s2 / n - mean * mean)) / mean};
}

// Spacing of a hexagonal packing of n points on area A.
double hexSpacing(double area, double n) { return std::sqrt(2 * area / (std::sqrt(3.0) * n)); }

void expectSame(const std::vector<Particle>& a, const std::vector<Particle>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].position, b[i].position) << i;
    ASSERT_EQ(a[i].normal, b[i].normal) << i;
    ASSERT_EQ(a[i].sigma, b[i].sigma) << i;
  }
}

// Every particle on the iso-surface, with the outward unit normal -grad/|grad|.
void expectOnSurface(const Field& field, const std::vector<Particle>& ps) {
  for (const Particle& p : ps) {
    Vec3 g;
    const double f = field.valueAndGradient(p.position, g);
    ASSERT_LT(std::abs(f - 0.5), 1e-3);
    ASSERT_NEAR(length(p.normal), 1, 1e-9);
    ASSERT_GT(dot(p.normal, normalize(-g)), 1 - 1e-9);
    ASSERT_GT(p.sigma, 0);
  }
}

}  // namespace

TEST(Particles, HexConstantsAndRelation) {
  // At the hexagonal spacing a particle's six neighbours give the target energy 0.8 alpha
  // (tapered Gaussian), and the next ring (sqrt 3 further) lies beyond the 3 sigma cut.
  const double c = blot::npr::kHexSpacing;
  EXPECT_NEAR(6 * std::exp(-c * c / 2) * (1 - c * c / 9), 0.8, 1e-4);
  EXPECT_GT(std::sqrt(3.0) * c, 3);
  // Count and radius are inverses, and the count is the hexagonal packing's.
  for (double n : {100.0, 2000.0, 1e5}) {
    const double s = blot::npr::sigmaFor(7.5, n);
    EXPECT_NEAR(blot::npr::particleCountFor(7.5, s), n, 1e-9 * n);
    EXPECT_NEAR(c * s, hexSpacing(7.5, n), 1e-12);
  }
}

TEST(Particles, SphereOnSurfaceWithOutwardNormals) {
  const double R = 1.3;
  const Vec3 c{0.2, -0.1, 0.3};
  const Tree t = sphereTree(c, R);
  const Field field(t);
  const double a = kernelIsoRadius(Kernel::Wyvill) * R;
  ParticleOptions o;
  o.target = 1000;
  ParticleStats st;
  const std::vector<Particle> ps = sampleSurface(field, o, &st);
  ASSERT_FALSE(ps.empty());
  for (const Particle& p : ps) {
    ASSERT_NEAR(length(p.position - c), a, 1e-6 * R);
    ASSERT_GT(dot(p.normal, normalize(p.position - c)), 1 - 1e-9);
  }
  expectOnSurface(field, ps);
  EXPECT_EQ(st.iterations, 60);
  EXPECT_GT(st.seconds, 0);
  // The Crofton estimate of the area from the initial lines (>= 2000 crossings: a few %).
  EXPECT_NEAR(st.area / (4 * kPi * a * a), 1, 0.08);
  EXPECT_DOUBLE_EQ(st.sigmaHat, blot::npr::sigmaFor(st.area, 1000));
}

// Count, spacing and coverage for several targets. Tolerances: count within 15 % of the
// target; coefficient of variation of nearest-neighbour distances below 0.12 (a Poisson
// scatter has about 0.52; the relaxed particles about 0.04); mean nearest-neighbour distance
// between 0.80 and 1.05 of the hexagonal spacing sqrt(2 A / (sqrt(3) N)) on the sphere's area
// (a relaxed but imperfect packing, with the count's and the area estimate's errors, has its
// nearest neighbours about 10 % closer than the perfect lattice's); every one of 200 random
// directions has a particle within 2.5 mean spacings.
TEST(Particles, SphereCountSpacingAndCoverage) {
  const double R = 1;
  const Tree t = sphereTree({0, 0, 0}, R);
  const Field field(t);
  const double a = kernelIsoRadius(Kernel::Wyvill) * R, area = 4 * kPi * a * a;
  for (std::size_t target : {200u, 1000u, 5000u}) {
    SCOPED_TRACE("target " + std::to_string(target));
    ParticleOptions o;
    o.target = target;
    o.seed = 7;
    const std::vector<Particle> ps = sampleSurface(field, o);
    EXPECT_NEAR(double(ps.size()) / double(target), 1, 0.15);
    for (const Particle& p : ps) ASSERT_NEAR(length(p.position), a, 1e-3 * R);
    const MeanCv nn = meanCv(nearestDistances(ps));
    const double hex = hexSpacing(area, double(target));
    EXPECT_LT(nn.cv, 0.12);
    EXPECT_GT(nn.mean, 0.80 * hex);
    EXPECT_LT(nn.mean, 1.05 * hex);
    std::mt19937 rng{unsigned(target)};
    std::normal_distribution<double> gauss;
    double worst = 0;
    for (int k = 0; k < 200; ++k) {
      const Vec3 q = normalize(Vec3{gauss(rng), gauss(rng), gauss(rng)}) * a;
      double best = INFINITY;
      for (const Particle& p : ps) best = std::min(best, length(p.position - q));
      worst = std::max(worst, best);
    }
    EXPECT_LT(worst, 2.5 * nn.mean);
  }
}

TEST(Particles, SigmaHatOptionSetsTheDensity) {
  const Tree t = sphereTree({0, 0, 0}, 2);
  const Field field(t);
  const double a = kernelIsoRadius(Kernel::Wyvill) * 2, area = 4 * kPi * a * a;
  ParticleOptions o;
  o.sigmaHat = 0.04;
  ParticleStats st;
  const std::vector<Particle> ps = sampleSurface(field, o, &st);
  EXPECT_DOUBLE_EQ(st.sigmaHat, 0.04);
  const double expected = blot::npr::particleCountFor(area, 0.04);  // about 1260
  EXPECT_NEAR(double(ps.size()) / expected, 1, 0.15);
  const MeanCv nn = meanCv(nearestDistances(ps));
  EXPECT_LT(nn.cv, 0.12);
  EXPECT_GT(nn.mean, 0.80 * blot::npr::kHexSpacing * 0.04);
  EXPECT_LT(nn.mean, 1.05 * blot::npr::kHexSpacing * 0.04);
}

TEST(Particles, DeterministicWhateverTheThreadCount) {
  const Tree t = combineNodes(NodeType::Blend, {point({-0.4, 0, 0}, 1), point({0.5, 0.1, 0}, 0.9)});
  const Field field(t);
  ParticleOptions o;
  o.target = 2000;
  o.seed = 42;
  std::vector<Particle> one, two, again;
  {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 1);
    one = sampleSurface(field, o);
  }
  {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 2);
    two = sampleSurface(field, o);
    again = sampleSurface(field, o);
  }
  expectSame(one, two);
  expectSame(two, again);
  o.seed = 43;
  const std::vector<Particle> other = sampleSurface(field, o);
  bool differs = other.size() != one.size();
  for (std::size_t i = 0; !differs && i < one.size(); ++i) differs = !(other[i].position == one[i].position);
  EXPECT_TRUE(differs);
}

TEST(Particles, RingAndBlendOnTheirSurfaces) {
  {
    // A torus: a ring of radius 0.6 with support 0.5 (tube radius 0.227).
    Node ring = makeNode(NodeType::Ring);
    ring.center = {0.1, 0, 0};
    ring.normal = normalize(Vec3{0, 1, 1});
    ring.ring_radius = 0.6;
    ring.radius = 0.5;
    const Tree t = combineNodes(NodeType::Blend, {ring});
    const Field field(t);
    ParticleOptions o;
    o.target = 1500;
    const std::vector<Particle> ps = sampleSurface(field, o);
    EXPECT_NEAR(double(ps.size()) / 1500, 1, 0.15);
    expectOnSurface(field, ps);
    const double tube = kernelIsoRadius(Kernel::Wyvill) * 0.5;
    int inner = 0;
    for (const Particle& p : ps) {
      const Vec3 w = p.position - ring.center;
      const Vec3 radial = w - ring.normal * dot(w, ring.normal);
      const Vec3 onCircle = ring.center + normalize(radial) * 0.6;
      ASSERT_NEAR(length(p.position - onCircle), tube, 1e-3 * 0.5);
      ASSERT_GT(dot(p.normal, normalize(p.position - onCircle)), 0.999);
      inner += length(radial) < 0.6 ? 1 : 0;
    }
    // The hole's side is sampled too: its share of the area is 1/2 - r / (pi R).
    const double innerShare = double(inner) / double(ps.size());
    EXPECT_NEAR(innerShare, 0.5 - tube / (kPi * 0.6), 0.05);
    EXPECT_LT(meanCv(nearestDistances(ps)).cv, 0.12);
  }
  {
    // Two blended points: both lobes sampled, in proportion to their size.
    const Tree t = combineNodes(NodeType::Blend, {point({-0.7, 0, 0}, 1), point({0.7, 0, 0}, 1)});
    const Field field(t);
    ParticleOptions o;
    o.target = 1000;
    const std::vector<Particle> ps = sampleSurface(field, o);
    EXPECT_NEAR(double(ps.size()) / 1000, 1, 0.15);
    expectOnSurface(field, ps);
    int left = 0;
    for (const Particle& p : ps) left += p.position.x < 0 ? 1 : 0;
    EXPECT_NEAR(double(left) / double(ps.size()), 0.5, 0.05);
    EXPECT_LT(meanCv(nearestDistances(ps)).cv, 0.15);
  }
}

TEST(Particles, GremlinOnItsSurface) {
  const Scene scene = loadScene(std::string(BLOT_SOURCE_DIR) + "/scenes/gremlin.json");
  const Field field(scene.tree);
  ParticleOptions o;
  o.target = 3000;
  ParticleStats st;
  const std::vector<Particle> ps = sampleSurface(field, o, &st);
  EXPECT_NEAR(double(ps.size()) / 3000, 1, 0.15);
  expectOnSurface(field, ps);
  EXPECT_EQ(st.initial, 3000u);
}

// After moving one part of the gremlin, resampling keeps every particle away from the change
// exactly, puts the new ones on the new surface, and leaves a sampling with a fresh one's
// density (count within 10 %) and spacing, also after a sequence of moves; bad radii are errors.
TEST(Particles, ResamplingAfterAnEditKeepsTheRestAndTheDensity) {
  Scene scene = loadScene(std::string(BLOT_SOURCE_DIR) + "/scenes/gremlin.json");
  ParticleOptions o;
  o.target = 2000;
  ParticleStats st;
  std::vector<Particle> ps;
  {
    const Field field(scene.tree);
    ps = sampleSurface(field, o, &st);
  }
  const double sigmaHat = st.sigmaHat;
  NodeId part = kNoNode;
  for (NodeId id : scene.tree.subtree(scene.tree.root()))
    if (scene.tree.node(id).type == NodeType::Point) part = id;
  for (int move = 0; move < 4; ++move) {
    SCOPED_TRACE("move " + std::to_string(move));
    // Move the part; the change is its bounds before and after.
    Box3 changed = scene.tree.worldBounds(part);
    Node& n = scene.tree.mutableNode(part);
    n.center.x += move % 2 ? -0.05 : 0.08;
    changed.extend(scene.tree.worldBounds(part));
    const Field field(scene.tree);
    ParticleStats rs;
    const std::vector<Particle> after = blot::npr::resampleSurface(field, ps, changed, sigmaHat, o, &rs);
    expectOnSurface(field, after);
    // Away from the change (beyond the zone and the halo) every particle is kept as it was.
    double sMax = 0;
    for (const Particle& p : ps) sMax = std::max(sMax, p.sigma);
    const Box3 halo = changed.grown(2 * sigmaHat + 6 * sMax);
    std::size_t away = 0, keptAway = 0;
    for (const Particle& p : ps) {
      if (halo.contains(p.position)) continue;
      ++away;
      keptAway += std::any_of(after.begin(), after.end(), [&](const Particle& q) {
        return q.position.x == p.position.x && q.position.y == p.position.y && q.position.z == p.position.z;
      });
    }
    EXPECT_GT(away, ps.size() / 2);
    EXPECT_EQ(keptAway, away);
    EXPECT_GT(rs.initial, 0u);
    // The density of a fresh sampling of the moved model.
    const std::vector<Particle> fresh = sampleSurface(field, o);
    EXPECT_NEAR(double(after.size()), double(fresh.size()), 0.1 * double(fresh.size()));
    const MeanCv a = meanCv(nearestDistances(after)), f = meanCv(nearestDistances(fresh));
    EXPECT_NEAR(a.mean, f.mean, 0.1 * f.mean);
    // The same inputs give the same particles.
    const std::vector<Particle> again = blot::npr::resampleSurface(field, ps, changed, sigmaHat, o);
    ASSERT_EQ(again.size(), after.size());
    for (std::size_t i = 0; i < after.size(); ++i) ASSERT_EQ(again[i].position.x, after[i].position.x);
    ps = after;
  }
  const Field field(scene.tree);
  for (double bad : {0.0, -1.0, double(NAN), double(INFINITY)})
    EXPECT_TRUE(blot::test::errorOf([&] { blot::npr::resampleSurface(field, ps, Box3{}, bad, o); })) << bad;
}

TEST(Particles, Errors) {
  const Tree sphere = sphereTree({0, 0, 0}, 1);
  const Field field(sphere);
  for (std::size_t bad : {std::size_t(0), std::size_t(99), std::size_t(100001), std::size_t(200000)}) {
    ParticleOptions o;
    o.target = bad;
    auto e = blot::test::errorOf([&] { sampleSurface(field, o); });
    ASSERT_TRUE(e);
    EXPECT_NE(e->message().find("out of range"), std::string::npos) << e->message();
  }
  {
    ParticleOptions o;
    o.iterations = -1;
    EXPECT_TRUE(blot::test::errorOf([&] { sampleSurface(field, o); }));
    o.iterations = 60;
    o.sigmaHat = -1;
    EXPECT_TRUE(blot::test::errorOf([&] { sampleSurface(field, o); }));
    o.sigmaHat = NAN;
    EXPECT_TRUE(blot::test::errorOf([&] { sampleSurface(field, o); }));
  }
  // The edge values are fine, and no iterations leaves the initial particles on the surface.
  {
    ParticleOptions o;
    o.target = 100;
    o.iterations = 0;
    ParticleStats st;
    const std::vector<Particle> ps = sampleSurface(field, o, &st);
    EXPECT_EQ(ps.size(), 100u);
    EXPECT_EQ(st.iterations, 0);
    expectOnSurface(field, ps);
  }
  // An empty tree, and a field that never reaches the iso-value (the intersection of two
  // points whose supports overlap, but not their surfaces).
  {
    const Tree empty;
    const Field emptyField(empty);
    auto e = blot::test::errorOf([&] { sampleSurface(emptyField, ParticleOptions{}); });
    ASSERT_TRUE(e);
    EXPECT_NE(e->message().find("empty"), std::string::npos) << e->message();
  }
  {
    const Tree t = combineNodes(NodeType::Intersection, {point({0, 0, 0}, 1), point({1.5, 0, 0}, 1)});
    const Field f(t);
    ASSERT_FALSE(f.bounds().isEmpty());
    auto e = blot::test::errorOf([&] { sampleSurface(f, ParticleOptions{}); });
    ASSERT_TRUE(e);
    EXPECT_NE(e->message().find("no surface"), std::string::npos) << e->message();
  }
}
