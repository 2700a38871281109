// 2D template fields: 0.5 on the contour, C1 across cells, monotone inward, 0 outside the
// support, gradient against differences, holes, and no spine crease (ALGORITHMS.md §2.2).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <string>

#include "blot/blobtree/error.h"
#include "blot/blobtree/template2d.h"

using namespace blot::blobtree;

namespace {

constexpr double kPi = std::numbers::pi;

std::vector<Vec2> ellipse(Vec2 c, double a, double b, int n) {
  std::vector<Vec2> p;
  for (int i = 0; i < n; ++i)
    p.push_back(c + Vec2{a * std::cos(2 * kPi * i / n), b * std::sin(2 * kPi * i / n)});
  return p;
}

VariationalCurve fit(std::vector<std::vector<Vec2>> contours) {
  return VariationalCurve::fitContours(contours);
}

const Template2D& circleTemplate() {
  static const Template2D t = [] {
    TemplateOptions o;
    o.radius = 30;
    return Template2D::build(fit({ellipse({0, 0}, 100, 100, 120)}), o);
  }();
  return t;
}

}  // namespace

TEST(Template, HalfOnTheContour) {
  const Template2D& t = circleTemplate();
  std::printf("template %dx%d, cell %.3f px, build %.2f ms\n", t.nx(), t.ny(), t.cellSize(),
              t.buildMilliseconds());
  ASSERT_EQ(t.contours().size(), 1u);
  EXPECT_TRUE(t.contours()[0].closed);
  double worst = 0;
  for (const Vec2& p : t.contours()[0].points) {
    worst = std::max(worst, std::abs(t.value(p) - 0.5));
    EXPECT_NEAR(length(p), 100, 0.5);  // the extracted contour is the circle
  }
  std::printf("max |f - 0.5| on the extracted contour: %.2e\n", worst);
  EXPECT_LT(worst, 0.01);
  EXPECT_DOUBLE_EQ(t.value({0, 0}), 1.0);  // deeper than t0 R inside
}

TEST(Template, ContinuouslyDifferentiableAcrossCells) {
  const Template2D& t = circleTemplate();
  const double h = t.cellSize(), e = 1e-4 * h;
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> cell(2, t.nx() - 3);
  std::uniform_real_distribution<double> frac(0.05, 0.95);
  double worst_jump = 0, max_grad = 0;
  int tested = 0;
  for (int k = 0; k < 400; ++k) {
    // A point on a vertical cell line (x = node), moving across it in x; and likewise in y.
    int i = cell(rng);
    double y = t.gridBox().lo.y + (cell(rng) + frac(rng)) * h;
    Vec2 p{t.gridBox().lo.x + i * h, y};
    double f = t.value(p);
    if (f <= 0 || f >= 1) continue;
    double right = (t.value(p + Vec2{e, 0}) - f) / e, left = (f - t.value(p - Vec2{e, 0})) / e;
    worst_jump = std::max(worst_jump, std::abs(right - left));
    Vec2 q{p.y, p.x};  // the transposed point lies on a horizontal cell line for the circle
    q = {t.gridBox().lo.x + (cell(rng) + frac(rng)) * h, t.gridBox().lo.y + i * h};
    double fq = t.value(q);
    double up = (t.value(q + Vec2{0, e}) - fq) / e, down = (fq - t.value(q - Vec2{0, e})) / e;
    worst_jump = std::max(worst_jump, std::abs(up - down));
    max_grad = std::max(max_grad, length(t.gradient(p)));
    ++tested;
  }
  ASSERT_GT(tested, 50);
  // A C0-only reconstruction jumps by about h |f''| ~ 1e-2 here; C1 leaves O(e |f''|).
  EXPECT_LT(worst_jump, 1e-3 * max_grad) << worst_jump << " vs gradient " << max_grad;
}

TEST(Template, MonotoneAlongInwardNormals) {
  const Template2D& t = circleTemplate();
  for (const Vec2& p : t.contours()[0].points) {
    Vec2 n = normalize(t.gradient(p));
    ASSERT_GT(length(t.gradient(p)), 0);
    EXPECT_LT(length(n + normalize(p)), 0.05);  // inward = towards the centre
    double prev = -1;
    for (double d = -0.5 * t.radius(); d <= 0.5 * t.radius(); d += 0.05 * t.radius()) {
      double f = t.value(p + n * d);
      EXPECT_GE(f, prev - 1e-12);
      prev = f;
    }
  }
}

TEST(Template, ZeroOutsideTheSupport) {
  const Template2D& t = circleTemplate();
  const Box2 g = t.gridBox(), s = t.support();
  EXPECT_TRUE(g.contains(s.lo) && g.contains(s.hi));
  // The support reaches (1 - t0) R beyond the curve.
  EXPECT_NEAR(s.hi.x, 100 + (1 - Template2D::t0()) * t.radius(), 1.0);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(g.lo.x - 50, g.hi.x + 50);
  int outside = 0;
  for (int k = 0; k < 2000; ++k) {
    Vec2 p{u(rng), u(rng)};
    // Outside the support box, or beyond the support radius of the circle.
    if (!s.contains(p) || length(p) > 100 + (1 - Template2D::t0()) * t.radius() + 0.5) {
      EXPECT_EQ(t.value(p), 0.0) << p.x << " " << p.y;
      EXPECT_EQ(length(t.gradient(p)), 0.0);
      ++outside;
    }
    double f = t.value(p);
    EXPECT_GE(f, 0.0);
    EXPECT_LE(f, 1.0);
  }
  EXPECT_GT(outside, 500);
  // Along the grid's border the field is already 0 (so returning 0 outside is continuous).
  for (int i = 0; i < t.nx(); ++i) {
    EXPECT_EQ(t.value({g.lo.x + i * t.cellSize(), g.lo.y}), 0.0);
    EXPECT_EQ(t.value({g.lo.x + i * t.cellSize(), g.hi.y}), 0.0);
  }
}

TEST(Template, GradientMatchesCentralDifferences) {
  const Template2D& t = circleTemplate();
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> u(-130, 130);
  for (int k = 0; k < 500; ++k) {
    Vec2 p{u(rng), u(rng)}, g;
    t.valueAndGradient(p, g);
    const double e = 1e-5 * t.cellSize();
    Vec2 fd{(t.value(p + Vec2{e, 0}) - t.value(p - Vec2{e, 0})) / (2 * e),
            (t.value(p + Vec2{0, e}) - t.value(p - Vec2{0, e})) / (2 * e)};
    EXPECT_LT(length(g - fd), 1e-6 + 1e-4 * length(g)) << p.x << " " << p.y;
  }
}

TEST(Template, AnnulusHasAHoleAndDisjointPiecesStaySeparate) {
  TemplateOptions o;
  o.radius = 20;
  Template2D ring =
      Template2D::build(fit({ellipse({0, 0}, 120, 120, 200), ellipse({0, 0}, 50, 50, 90)}), o);
  EXPECT_EQ(ring.contours().size(), 2u);
  EXPECT_EQ(ring.value({0, 0}), 0.0);
  EXPECT_NEAR(ring.value({85, 0}), 1.0, 1e-9);
  for (const ContourPolyline& c : ring.contours())
    for (const Vec2& p : c.points) EXPECT_NEAR(ring.value(p), 0.5, 0.01);

  Template2D two =
      Template2D::build(fit({ellipse({0, 0}, 60, 60, 100), ellipse({200, 0}, 50, 50, 90)}), o);
  EXPECT_EQ(two.contours().size(), 2u);
  EXPECT_GT(two.value({0, 0}), 0.5);
  EXPECT_GT(two.value({200, 0}), 0.5);
  EXPECT_EQ(two.value({105, 0}), 0.0);
}

TEST(Template, BlurRemovesTheSpineCrease) {
  // A long ellipse: the medial axis runs along y = 0 in x in (-80, 80). Unblurred, the
  // distance has a crease (a gradient jump) there; the blur rounds it.
  VariationalCurve h = fit({ellipse({0, 0}, 120, 40, 160)});
  TemplateOptions sharp, smooth;
  sharp.blur_cells = 0;
  smooth.blur_cells = 1.5;
  Template2D a = Template2D::build(h, sharp), b = Template2D::build(h, smooth);
  auto maxCurvature = [](const Template2D& t) {
    double worst = 0, e = 0.05 * t.cellSize();
    for (double x = -40; x <= 40; x += 7.3)
      for (double y = -5 * t.cellSize(); y <= 5 * t.cellSize(); y += e) {
        double d2 = (t.signedDistance({x, y + e}) - 2 * t.signedDistance({x, y}) +
                     t.signedDistance({x, y - e})) /
                    (e * e);
        worst = std::max(worst, std::abs(d2) * t.cellSize());
      }
    return worst;
  };
  double ca = maxCurvature(a), cb = maxCurvature(b);
  std::printf("spine |s''| * cell: unblurred %.3f, blurred %.3f\n", ca, cb);
  EXPECT_LT(cb, 0.5 * ca);
  // The blur keeps the contour in place: 0.5 on the extracted contour.
  for (const Vec2& p : b.contours()[0].points) EXPECT_NEAR(b.value(p), 0.5, 0.01);
}

TEST(Template, EmptyCurveIsAnError) {
  EXPECT_THROW(Template2D::build(VariationalCurve{}), blot::Error);
}

namespace {

// The fast build (coarse-to-fine h, bucketed distances) against the exhaustive reference:
// the same grid, the same contour, the same node distances and the same f_C.
void expectSameAsExhaustive(const VariationalCurve& h, TemplateOptions o, const char* what) {
  SCOPED_TRACE(what);
  o.exhaustive = true;
  const Template2D ref = Template2D::build(h, o);
  o.exhaustive = false;
  const Template2D fast = Template2D::build(h, o);
  std::printf("%s: %dx%d, %zu contour(s), build %.2f ms (exhaustive %.2f ms)\n", what, fast.nx(),
              fast.ny(), fast.contours().size(), fast.buildMilliseconds(),
              ref.buildMilliseconds());
  ASSERT_EQ(fast.nx(), ref.nx());
  ASSERT_EQ(fast.ny(), ref.ny());
  EXPECT_EQ(fast.gridBox().lo, ref.gridBox().lo);
  EXPECT_EQ(fast.support().lo, ref.support().lo);
  EXPECT_EQ(fast.support().hi, ref.support().hi);
  // Marching squares sees the same values in every cell the contour crosses.
  ASSERT_EQ(fast.contours().size(), ref.contours().size());
  for (std::size_t c = 0; c < ref.contours().size(); ++c) {
    const ContourPolyline &a = fast.contours()[c], &b = ref.contours()[c];
    EXPECT_EQ(a.closed, b.closed);
    ASSERT_EQ(a.points.size(), b.points.size());
    for (std::size_t k = 0; k < a.points.size(); ++k) EXPECT_EQ(a.points[k], b.points[k]);
  }
  // Catmull-Rom interpolates, so at the nodes signedDistance() is the stored grid value.
  const double scale = std::max(1.0, ref.maxInteriorDistance());
  EXPECT_NEAR(fast.maxInteriorDistance(), ref.maxInteriorDistance(), 1e-9 * scale);
  double worst = 0;
  for (int j = 0; j < ref.ny(); ++j)
    for (int i = 0; i < ref.nx(); ++i) {
      const Vec2 p = ref.gridBox().lo + Vec2{i * ref.cellSize(), j * ref.cellSize()};
      const double a = fast.signedDistance(p), b = ref.signedDistance(p);
      worst = std::max(worst, std::abs(a - b) / std::max(1.0, std::abs(b)));
    }
  EXPECT_LE(worst, 1e-9);
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> ux(ref.gridBox().lo.x, ref.gridBox().hi.x),
      uy(ref.gridBox().lo.y, ref.gridBox().hi.y);
  for (int k = 0; k < 2000; ++k) {
    const Vec2 p{ux(rng), uy(rng)};
    ASSERT_NEAR(fast.value(p), ref.value(p), 1e-9) << p.x << " " << p.y;
  }
}

}  // namespace

TEST(Template, FastBuildMatchesExhaustive) {
  TemplateOptions o;
  expectSameAsExhaustive(fit({ellipse({0, 0}, 100, 100, 120)}), o, "circle");
  // A contour with a hole, and two disjoint pieces.
  o.radius = 20;
  expectSameAsExhaustive(fit({ellipse({0, 0}, 120, 120, 200), ellipse({10, 5}, 50, 40, 90)}), o,
                         "annulus");
  expectSameAsExhaustive(fit({ellipse({0, 0}, 60, 60, 100), ellipse({200, 0}, 50, 50, 90)}), o,
                         "two pieces");
  o.radius = 0;
  // A lobed, jittered contour, unblurred (the raw distances) and at 256^2.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> jitter(-1.5, 1.5);
  std::vector<Vec2> lobed;
  for (int i = 0; i < 150; ++i) {
    double a = 2 * kPi * i / 150, r = 150 * (1 + 0.25 * std::sin(3 * a));
    lobed.push_back({r * std::cos(a) + jitter(rng), r * std::sin(a) + jitter(rng)});
  }
  VariationalCurve lob = fit({lobed});
  expectSameAsExhaustive(lob, o, "lobed");
  o.blur_cells = 0;
  expectSameAsExhaustive(lob, o, "lobed, unblurred");
  o.blur_cells = 1.5;
  o.resolution = 256;
  expectSameAsExhaustive(lob, o, "lobed, 256^2");
}

TEST(Template, FastBuildMatchesExhaustiveOnThinShapes) {
  // Parts thinner than a coarse cell (4 cells): every coarse corner near them is outside.
  TemplateOptions o;
  VariationalCurve thin = fit({ellipse({0, 0}, 150, 4, 150)});
  for (int res : {32, 64, 128}) {
    o.resolution = res;
    const Template2D t = Template2D::build(thin, o);
    EXPECT_GT(4 * t.cellSize(), 8.0);  // a coarse cell is wider than the ellipse
    ASSERT_EQ(t.contours().size(), 1u) << res;
    EXPECT_TRUE(t.contours()[0].closed);
    expectSameAsExhaustive(thin, o, ("thin ellipse, " + std::to_string(res) + "^2").c_str());
  }
  // A dumbbell: two discs joined by a thin neck.
  std::vector<Vec2> bell;
  for (int i = 0; i < 240; ++i) {
    double a = 2 * kPi * i / 240;
    double x = 140 * std::cos(a), y = 60 * std::sin(a) * (0.1 + 0.9 * std::pow(std::cos(a), 2));
    bell.push_back({x, y});
  }
  o.resolution = 128;
  expectSameAsExhaustive(fit({bell}), o, "dumbbell");
}

TEST(Template, MirrorXGivesTheEvenUnion) {
  // A circle of radius 50 centred at (20, 0) and its mirror image: one region, even in x.
  TemplateOptions o;
  o.mirror_x = true;
  o.radius = 20;
  VariationalCurve h = fit({ellipse({20, 0}, 50, 50, 100)});
  const Template2D t = Template2D::build(h, o);
  // The grid is symmetric about x = 0, with a node column on the axis.
  EXPECT_EQ(t.nx() % 2, 1);
  EXPECT_NEAR(t.gridBox().lo.x, -t.gridBox().hi.x, 1e-9);
  EXPECT_NEAR(t.gridBox().lo.x + (t.nx() / 2) * t.cellSize(), 0.0, 1e-9);
  EXPECT_LE(t.gridBox().lo.x, -70 - (1 - Template2D::t0()) * t.radius());
  EXPECT_NEAR(t.support().lo.x, -t.support().hi.x, 1e-9);
  EXPECT_NEAR(t.support().hi.x, 70 + (1 - Template2D::t0()) * t.radius(), 1.0);
  // The zero contour is the boundary of the union of the two circles.
  ASSERT_EQ(t.contours().size(), 1u);
  EXPECT_TRUE(t.contours()[0].closed);
  double lo = 1e9, hi = -1e9;
  for (const Vec2& p : t.contours()[0].points) {
    const double d = std::min(length(p - Vec2{20, 0}), length(p + Vec2{20, 0}));
    EXPECT_NEAR(d, 50, 0.5) << p.x << " " << p.y;
    EXPECT_NEAR(t.value(p), 0.5, 0.01);
    lo = std::min(lo, p.x);
    hi = std::max(hi, p.x);
  }
  EXPECT_NEAR(lo, -70, 0.5);
  EXPECT_NEAR(hi, 70, 0.5);
  EXPECT_GT(t.value({-45, 0}), 0.5);  // inside the mirror circle only
  EXPECT_EQ(t.value({-45, 60}), 0.0);
  // Even in x after the blur, and so no x gradient on the axis.
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> ux(0, t.gridBox().hi.x),
      uy(t.gridBox().lo.y, t.gridBox().hi.y);
  for (int k = 0; k < 2000; ++k) {
    const double x = ux(rng), y = uy(rng);
    ASSERT_NEAR(t.value({x, y}), t.value({-x, y}), 1e-9) << x << " " << y;
    ASSERT_NEAR(t.signedDistance({x, y}), t.signedDistance({-x, y}), 1e-9) << x << " " << y;
  }
  double worst = 0, typical = 0;
  for (double y = t.gridBox().lo.y; y <= t.gridBox().hi.y; y += 0.37) {
    Vec2 g;
    t.signedDistanceAndGradient({0, y}, g);
    worst = std::max(worst, std::abs(g.x));
    typical = std::max(typical, std::abs(g.y));
    EXPECT_LT(std::abs(t.gradient({0, y}).x), 1e-9) << y;
  }
  std::printf("mirror: max |ds/dx| on the axis %.2e (max |ds/dy| %.2f)\n", worst, typical);
  EXPECT_LT(worst, 1e-9);
  EXPECT_GT(typical, 0.5);
  expectSameAsExhaustive(h, o, "mirrored circle");
  // Without the mirror the template is the circle alone.
  o.mirror_x = false;
  const Template2D plain = Template2D::build(h, o);
  EXPECT_EQ(plain.value({-45, 0}), 0.0);
  EXPECT_GT(plain.value({45, 0}), 0.5);
}
