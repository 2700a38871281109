// Fitting patches to 3D strokes, with a data generator after seed 001 §4.3: random smooth
// control nets, strokes sampled along random iso-curves and free curves of the known
// surface, with and without noise.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "blot/blobtree/eval_reference.h"
#include "blot/blobtree/patch.h"
#include "blot/sketch/patch_fit.h"
#include "tree_helpers.h"

using namespace blot::blobtree;
using namespace blot::sketch;

namespace {

// A known surface: a 6 x 6 net over [0, 3]^2 (spans 1) lifted by a random smooth height,
// tilted and moved, so its principal plane is not a coordinate plane.
struct Known {
  BSplineSurface surface;
  double size = 0;
};

Known knownSurface(std::mt19937& rng, double bumps = 0.25) {
  std::uniform_real_distribution<double> z(-bumps, bumps);
  const Affine place{Mat3::rotation(normalize(Vec3{0.3, 1, 0.2}), 0.6), {0.4, -1, 2}};
  std::vector<Vec3> net;
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 6; ++c) net.push_back(place.apply({0.8 * c, 0.7 * r, z(rng)}));
  Known k{BSplineSurface(6, 6, 1, 1, std::move(net)), 0};
  k.size = length(k.surface.point({3, 3}) - k.surface.point({0, 0}));
  return k;
}

// Strokes on the surface: iso-curves u = const and v = const, and free curves (a random
// sinusoid through the domain), `n` points each, over the middle of the domain.
std::vector<std::vector<Vec3>> strokesOn(const BSplineSurface& s, std::mt19937& rng, int count, int n, double noise,
                                         std::vector<Vec2>* params = nullptr) {
  std::uniform_real_distribution<double> at(0.4, 2.6), ph(0, 6.28);
  std::normal_distribution<double> eps(0, noise > 0 ? noise : 1);
  std::vector<std::vector<Vec3>> out;
  for (int k = 0; k < count; ++k) {
    const int kind = k % 3;
    const double a = at(rng), phase = ph(rng);
    std::vector<Vec3> st;
    for (int i = 0; i < n; ++i) {
      const double t = 0.3 + 2.4 * i / (n - 1);
      Vec2 uv = kind == 0 ? Vec2{a, t} : kind == 1 ? Vec2{t, a} : Vec2{t, 1.5 + 0.9 * std::sin(1.7 * t + phase)};
      if (params) params->push_back(uv);
      Vec3 p = s.point(uv);
      if (noise > 0) p += Vec3{eps(rng), eps(rng), eps(rng)} * noise;
      st.push_back(p);
    }
    out.push_back(std::move(st));
  }
  return out;
}

// The largest distance from the known surface, over the strokes' parameter hull, to the fit.
double deviation(const BSplineSurface& known, const std::vector<Vec2>& knownParams, const PatchFit& fit) {
  const std::vector<Vec2> hull = convexHull(knownParams);
  double worst = 0;
  for (double u = 0.3; u <= 2.7; u += 0.1)
    for (double v = 0.3; v <= 2.7; v += 0.1) {
      if (contourSignedDistance({hull}, {u, v}) > -0.05) continue;
      const Vec3 p = known.point({u, v});
      // Start from the parameters of the fit's nearest sample.
      double best = 1e300;
      Vec2 g;
      for (std::size_t k = 0; k < fit.params.size(); k += 3) {
        const double d = length(fit.surface.point(fit.params[k]) - p);
        if (d < best) best = d, g = fit.params[k];
      }
      worst = std::max(worst, std::sqrt(fit.surface.closest(p, g).dist2));
    }
  return worst;
}

}  // namespace

TEST(PatchFit, ReproducesAKnownBicubicSurface) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    std::mt19937 rng(seed);
    const Known k = knownSurface(rng);
    std::vector<Vec2> params;
    const auto strokes = strokesOn(k.surface, rng, 12, 120, 0, &params);
    std::string why;
    const auto fit = fitPatch(strokes, {}, &why);
    ASSERT_TRUE(fit) << why;
    EXPECT_LE(fit->maxError, 0.005 * k.size * 1.0001) << "seed " << seed << ": the fit meets its tolerance";
    EXPECT_LT(deviation(k.surface, params, *fit), 0.01 * k.size) << "seed " << seed;
    // Every sample lies within the reported error of the surface.
    std::size_t s = 0;
    for (const auto& st : strokes)
      for (const Vec3& p : st) {
        const Vec2 uv = fit->params[s++];
        ASSERT_LE(length(fit->surface.point(uv) - p), fit->maxError * (1 + 1e-9) + 1e-12);
      }
  }
}

TEST(PatchFit, NoisyStrokesFitWithinTheNoise) {
  for (unsigned seed = 11; seed <= 14; ++seed) {
    std::mt19937 rng(seed);
    const Known k = knownSurface(rng);
    const double sigma = 0.005 * k.size;
    std::vector<Vec2> params;
    const auto strokes = strokesOn(k.surface, rng, 15, 150, sigma, &params);
    PatchFitOptions o;
    o.tolerance = 3 * sigma;
    const auto fit = fitPatch(strokes, o);
    ASSERT_TRUE(fit);
    EXPECT_LT(fit->rmsError, 1.5 * sigma) << "seed " << seed;
    EXPECT_LT(deviation(k.surface, params, *fit), 0.01 * k.size + 2 * sigma) << "seed " << seed;
  }
}

TEST(PatchFit, TheTrimRegionCoversTheStrokesAndNoMore) {
  std::mt19937 rng(21);
  const Known k = knownSurface(rng);
  const auto strokes = strokesOn(k.surface, rng, 9, 100, 0);
  PatchFitOptions o;
  o.trimGrowth = 0.1;
  o.border = 0.2;
  const auto fit = fitPatch(strokes, o);
  ASSERT_TRUE(fit);
  // Every sample is inside the trim region by at least the growth (less rounding), and the
  // region stays inside the domain with the border's room.
  for (const Vec2& uv : fit->params) EXPECT_LT(contourSignedDistance({fit->trim}, uv), -0.1 + 1e-6);
  const Box2 D = fit->surface.domain();
  for (const Vec2& q : fit->trim) {
    EXPECT_GE(q.x - D.lo.x, 0.2);
    EXPECT_GE(D.hi.x - q.x, 0.2);
    EXPECT_GE(q.y - D.lo.y, 0.2);
    EXPECT_GE(D.hi.y - q.y, 0.2);
  }
  // A leaf is a leaf: the corners of the domain are outside the region.
  EXPECT_GT(contourSignedDistance({fit->trim}, D.lo), 0);
  EXPECT_GT(contourSignedDistance({fit->trim}, D.hi), 0);
  // The node is valid and its shell's field is above the iso-value at every sample.
  const Node n = patchNode(*fit, 0.04, 0.1);
  validateNode(n);
  const Tree t = blot::test::single(n);
  ReferenceEvaluator ev(t);
  for (const auto& st : strokes)
    for (std::size_t i = 0; i < st.size(); i += 5) EXPECT_GT(ev.value(st[i]), 0.5);
}

TEST(PatchFit, DegenerateGroupsStayTubesAndSaySo) {
  std::string why;
  const std::vector<Vec3> line{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}, {4, 0, 0}, {5, 0, 0}, {6, 0, 0}, {7, 0, 0},
                               {8, 0, 0}, {9, 0, 0}};
  EXPECT_FALSE(fitPatch({line}, {}, &why));
  EXPECT_NE(why.find("single stroke"), std::string::npos) << why;
  // Two strokes along the same line, a hair apart: within the buffer of a line.
  std::vector<Vec3> beside = line;
  for (Vec3& p : beside) p.y += 0.01;
  PatchFitOptions o;
  o.degenerate = 0.05;
  EXPECT_FALSE(fitPatch({line, beside}, o, &why));
  EXPECT_NE(why.find("along a line"), std::string::npos) << why;
  // Too few samples.
  EXPECT_FALSE(fitPatch({{{0, 0, 0}, {1, 0, 0}}, {{0, 1, 0}, {1, 1, 0}}}, {}, &why));
  EXPECT_NE(why.find("too few samples"), std::string::npos) << why;
}
