// Variational implicit curves: the zero set against analytic shapes, holes and disjoint
// pieces, merged centres, gradients and the errors (ALGORITHMS.md §2.1 steps 2-4).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>

#include "blot/blobtree/error.h"
#include "blot/blobtree/curve2d.h"
#include "blot/sketch/stroke.h"
#include "isa_helpers.h"
#include "thin_plate.h"

using namespace blot::blobtree;
using namespace blot::sketch;

namespace {

constexpr double kPi = std::numbers::pi;

// A circle in window pixels (y down), counter-clockwise on screen unless cw.
std::vector<StrokeSample> circleStroke(Vec2 c, double r, int n, bool cw = false, double jitter = 0,
                                       unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-jitter, jitter);
  std::vector<StrokeSample> s;
  for (int i = 0; i < n; ++i) {
    double a = 2 * kPi * i / n;
    s.push_back(
        {c.x + r * std::cos(a) + u(rng), c.y + (cw ? 1 : -1) * r * std::sin(a) + u(rng), 8.0 * i});
  }
  return s;
}

// Distance from c along the unit direction d to the zero crossing of h, by bisection between
// radii lo (h > 0) and hi (h < 0).
double zeroAlongRay(const VariationalCurve& h, Vec2 c, Vec2 d, double lo, double hi) {
  EXPECT_GT(h.value(c + d * lo), 0);
  EXPECT_LT(h.value(c + d * hi), 0);
  for (int it = 0; it < 60; ++it) {
    double mid = 0.5 * (lo + hi);
    (h.value(c + d * mid) > 0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

VariationalCurve fitStrokes(const std::vector<std::vector<StrokeSample>>& strokes) {
  std::vector<FilteredStroke> f = filterStrokes(strokes);
  return fitCurve(f);
}

}  // namespace

TEST(Curve, JitteredCircleZeroSetIsTheCircle) {
  // 300 samples, +-1 px jitter, radius 100 px; the sketch-frame centre is (400, -300).
  VariationalCurve h = fitStrokes({circleStroke({400, 300}, 100, 300, false, 1.0, 3)});
  const Vec2 c{400, -300};
  double worst = 0;
  for (int k = 0; k < 360; ++k) {
    double a = 2 * kPi * k / 360;
    double r = zeroAlongRay(h, c, {std::cos(a), std::sin(a)}, 50, 150);
    worst = std::max(worst, std::abs(r - 100));
  }
  std::printf("circle r = 100 px, jitter +-1 px: max radial error %.3f px (%zu centres)\n", worst,
              h.centreCount());
  EXPECT_LT(worst, 1.0);
  EXPECT_GT(h.value(c), 0);
  EXPECT_LT(h.value(c + Vec2{300, 0}), 0);
}

TEST(Curve, ClockwiseStrokeGivesTheSameInside) {
  VariationalCurve h = fitStrokes({circleStroke({400, 300}, 100, 200, true)});
  EXPECT_GT(h.value({400, -300}), 0);
  EXPECT_LT(h.value({400, -450}), 0);
  EXPECT_NEAR(zeroAlongRay(h, {400, -300}, {0, 1}, 50, 150), 100, 0.5);
}

TEST(Curve, SquareHasRoundedCornersAndStraightSides) {
  // A 200 px square drawn with 1 px samples.
  std::vector<StrokeSample> s;
  const Vec2 corner[4] = {{100, 100}, {300, 100}, {300, 300}, {100, 300}};
  for (int e = 0; e < 4; ++e)
    for (int k = 0; k < 200; ++k) {
      Vec2 p = corner[e] + (corner[(e + 1) % 4] - corner[e]) * (k / 200.0);
      s.push_back({p.x, p.y, 1.0 * (e * 200 + k)});
    }
  VariationalCurve h = fitStrokes({s});
  const Vec2 c{200, -200};
  // Sides: along the middle half of each side the zero set is within 1.5 px of the side.
  double worst_side = 0;
  for (int e = 0; e < 4; ++e) {
    Vec2 n{std::cos(e * kPi / 2), std::sin(e * kPi / 2)}, t = perpLeft(n);
    for (double u = -50; u <= 50; u += 5) {
      Vec2 d = normalize(n * 100 + t * u);
      double r = zeroAlongRay(h, c, d, 50, 200);
      double dist_to_side = dot(d * r, n) - 100;
      worst_side = std::max(worst_side, std::abs(dist_to_side));
    }
  }
  std::printf("square 200 px: max side deviation %.3f px\n", worst_side);
  EXPECT_LT(worst_side, 1.5);
  // Corners: rounded, so the crossing along a diagonal falls short of the corner (141.4 px)
  // but not by much.
  for (int e = 0; e < 4; ++e) {
    double a = kPi / 4 + e * kPi / 2;
    double r = zeroAlongRay(h, c, {std::cos(a), std::sin(a)}, 50, 200);
    EXPECT_LT(r, 100 * std::sqrt(2.0) - 0.5);
    EXPECT_GT(r, 100 * std::sqrt(2.0) - 20);
  }
}

TEST(Curve, GradientMatchesCentralDifferencesAndPointsInward) {
  VariationalCurve h = fitStrokes({circleStroke({0, 0}, 80, 160)});
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-150, 150);
  for (int k = 0; k < 200; ++k) {
    Vec2 p{u(rng), u(rng)}, g;
    h.valueAndGradient(p, g);
    const double e = 1e-4;
    Vec2 fd{(h.value(p + Vec2{e, 0}) - h.value(p - Vec2{e, 0})) / (2 * e),
            (h.value(p + Vec2{0, e}) - h.value(p - Vec2{0, e})) / (2 * e)};
    EXPECT_LT(length(g - fd), 1e-5 * std::max(1.0, length(g))) << p.x << " " << p.y;
  }
  for (int k = 0; k < 36; ++k) {
    Vec2 d{std::cos(k * kPi / 18), std::sin(k * kPi / 18)};
    EXPECT_LT(dot(h.gradient(d * 80), d), 0);  // grows inward
  }
}

// The thin-plate kernel's logarithm agrees with the C library's to 2 ulp from the smallest
// normal double to the largest, around 1 (where log is near 0) and across exponent steps.
TEST(Curve, ThinPlateLogarithmWithinTwoUlp) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> e(-1021, 1023), f(0.999, 1.001);
  std::vector<double> xs{std::numeric_limits<double>::min(), std::numeric_limits<double>::max(), 1.0,
                         std::nextafter(1.0, 0.0), std::nextafter(1.0, 2.0), 2.0, 0.5, std::sqrt(2.0),
                         std::nextafter(std::sqrt(2.0), 2.0), std::sqrt(0.5)};
  for (int i = 0; i < 100000; ++i) xs.push_back(std::exp2(e(rng)));
  for (int i = 0; i < 20000; ++i) xs.push_back(f(rng));
  for (double x : xs) {
    const double want = std::log(x), got = detail::logNormal(x);
    const double ulp = std::abs(std::nextafter(want, INFINITY) - want);
    ASSERT_LE(std::abs(got - want), 2 * ulp) << "x = " << x;
  }
  EXPECT_EQ(detail::phiSq(0.0), 0.0);
  EXPECT_EQ(detail::phiSq(1e-320), 0.0);  // subnormal squared distances count as 0
  EXPECT_NEAR(detail::phiSq(std::exp(2.0)), 0.5 * std::exp(2.0) * 2.0, 1e-14);
}

// A curve's value is the same, bit for bit, with every instruction set, and value() agrees
// with valueAndGradient() (two summation orders) to rounding.
TEST(Curve, ValueIsTheSameWithEveryInstructionSet) {
  VariationalCurve h = fitStrokes({circleStroke({400, 300}, 100, 150, false, 1.5, 9)});
  ASSERT_GT(h.centreCount(), 8u);
  std::vector<Vec2> pts;
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> u(-2, 2);
  for (int i = 0; i < 500; ++i) pts.push_back({u(rng), u(rng)});
  std::vector<double> first;
  blot::test::forEachIsa([&](const std::string& isa) {
    std::vector<double> v;
    for (const Vec2& p : pts) {
      v.push_back(h.value(p));
      Vec2 g;
      ASSERT_NEAR(h.valueAndGradient(p, g), v.back(), 1e-12 * (1 + std::abs(v.back()))) << isa;
    }
    if (first.empty()) first = v;
    EXPECT_EQ(v, first) << isa;
  });
}

TEST(Curve, TwoDisjointCirclesGiveTwoPieces) {
  VariationalCurve h =
      fitStrokes({circleStroke({200, 300}, 80, 150), circleStroke({500, 300}, 60, 120, true)});
  ASSERT_EQ(h.depths().size(), 2u);
  EXPECT_EQ(h.depths()[0], 0);
  EXPECT_EQ(h.depths()[1], 0);
  EXPECT_GT(h.value({200, -300}), 0);
  EXPECT_GT(h.value({500, -300}), 0);
  EXPECT_LT(h.value({360, -300}), 0);  // between the two
  EXPECT_NEAR(zeroAlongRay(h, {200, -300}, {-1, 0}, 20, 120), 80, 0.5);
  EXPECT_NEAR(zeroAlongRay(h, {500, -300}, {1, 0}, 20, 120), 60, 0.5);
  // Along the line between the centres the sign changes exactly four times.
  int changes = 0;
  double prev = h.value({100, -300});
  for (double x = 101; x <= 600; x += 1) {
    double v = h.value({x, -300});
    changes += (v > 0) != (prev > 0);
    prev = v;
  }
  EXPECT_EQ(changes, 4);
}

TEST(Curve, AnnulusHasAHole) {
  // Outer and inner contour, both drawn counter-clockwise: nesting makes the inner a hole.
  VariationalCurve h =
      fitStrokes({circleStroke({300, 300}, 120, 240), circleStroke({300, 300}, 50, 100)});
  ASSERT_EQ(h.depths().size(), 2u);
  EXPECT_EQ(h.depths()[0], 0);
  EXPECT_EQ(h.depths()[1], 1);
  EXPECT_LT(signedArea(h.contours()[1]), 0);
  const Vec2 c{300, -300};
  EXPECT_LT(h.value(c), 0);  // the centre is outside
  for (int k = 0; k < 36; ++k) {
    Vec2 d{std::cos(k * kPi / 18), std::sin(k * kPi / 18)};
    EXPECT_GT(h.value(c + d * 85), 0);
    EXPECT_LT(h.value(c + d * 25), 0);
    EXPECT_LT(h.value(c + d * 160), 0);
    // Zero crossings near both radii.
    double lo = 0, hi = 0;
    {
      double a = 25, b = 85;  // h(a) < 0 < h(b)
      for (int it = 0; it < 50; ++it) {
        double m = 0.5 * (a + b);
        (h.value(c + d * m) > 0 ? b : a) = m;
      }
      lo = 0.5 * (a + b);
    }
    hi = zeroAlongRay(h, c, d, 85, 160);
    EXPECT_NEAR(lo, 50, 0.75);
    EXPECT_NEAR(hi, 120, 0.75);
  }
}

TEST(Curve, DuplicateSamplesAreMerged) {
  // Raw contour points, each given twice and a few three times: coincident centres would
  // make the matrix singular.
  std::vector<Vec2> pts;
  for (int i = 0; i < 100; ++i) {
    Vec2 p{100 * std::cos(2 * kPi * i / 100), 100 * std::sin(2 * kPi * i / 100)};
    pts.push_back(p);
    pts.push_back(p);
    if (i % 10 == 0) pts.push_back(p);
  }
  std::vector<std::vector<Vec2>> contours{pts};
  VariationalCurve h = VariationalCurve::fitContours(contours);
  EXPECT_GE(h.mergedCount(), 110u);
  EXPECT_LE(h.centreCount(), 200u);
  for (int i = 0; i < 100; ++i) {
    Vec2 p{100 * std::cos(2 * kPi * i / 100), 100 * std::sin(2 * kPi * i / 100)};
    double v = h.value(p);
    ASSERT_TRUE(std::isfinite(v));
    EXPECT_LT(std::abs(v), 1e-6);
  }
  EXPECT_GT(h.value({0, 0}), 0);
}

TEST(Curve, ErrorsForUnusableStrokes) {
  auto message = [](auto&& f) {
    try {
      f();
    } catch (const blot::Error& e) {
      return std::string(e.message());
    }
    return std::string();
  };
  std::vector<FilteredStroke> none;
  EXPECT_NE(message([&] { fitCurve(none); }).find("no strokes"), std::string::npos);
  // An open arc.
  std::vector<StrokeSample> arc;
  for (int i = 0; i < 50; ++i)
    arc.push_back({100 * std::cos(i * 0.05), 100 * std::sin(i * 0.05), 1.0 * i});
  std::vector<FilteredStroke> open{filterStroke(arc)};
  EXPECT_NE(message([&] { fitCurve(open); }).find("stroke 0 is open"),
            std::string::npos);
  // A self-crossing closed contour.
  FilteredStroke bow = filterStroke(circleStroke({0, 0}, 100, 100));
  std::swap(bow.points[5], bow.points[30]);
  bow.self_intersections = findSelfIntersections(bow.points, true);
  std::vector<FilteredStroke> bad{bow};
  EXPECT_NE(message([&] { fitCurve(bad); }).find("crosses itself"), std::string::npos);
  // A collinear contour.
  std::vector<std::vector<Vec2>> flat{{{0, 0}, {1, 0}, {2, 0}, {3, 0}}};
  EXPECT_NE(message([&] { VariationalCurve::fitContours(flat); }).find("encloses no area"),
            std::string::npos);
}

TEST(Curve, SolveTimes) {
  // Not a timed test: report the fit and solve times for a few sizes.
  for (int n : {50, 100, 200, 400}) {
    std::vector<Vec2> pts;
    for (int i = 0; i < n; ++i)
      pts.push_back({100 * std::cos(2 * kPi * i / n), 60 * std::sin(2 * kPi * i / n)});
    std::vector<std::vector<Vec2>> contours{pts};
    auto t0 = std::chrono::steady_clock::now();
    VariationalCurve h = VariationalCurve::fitContours(contours);
    double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    std::printf("N = %d samples (%zu centres): fit %.2f ms, of which LU solve %.2f ms\n", n,
                h.centreCount(), ms, h.solveMilliseconds());
    EXPECT_GT(h.value({0, 0}), 0);
  }
}
