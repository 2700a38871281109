// Stroke filtering: resampling, smoothing, closure, orientation, self-intersections and the
// errors for degenerate input (ALGORITHMS.md §2.1 step 1).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "blot/blobtree/error.h"
#include "blot/sketch/stroke.h"

using namespace blot::sketch;

namespace {

constexpr double kPi = std::numbers::pi;

// A circle in window pixels (y down). ccw_on_screen: counter-clockwise as the user sees it.
std::vector<StrokeSample> circleStroke(Vec2 c, double r, int n, double sweep_deg = 360,
                                       bool ccw_on_screen = true, double jitter = 0,
                                       unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-jitter, jitter);
  std::vector<StrokeSample> s;
  for (int i = 0; i < n; ++i) {
    double a = sweep_deg * kPi / 180 * i / (sweep_deg >= 360 ? n : n - 1);
    double sy = ccw_on_screen ? -1 : 1;
    s.push_back({c.x + r * std::cos(a) + u(rng), c.y + sy * r * std::sin(a) + u(rng), 8.0 * i});
  }
  return s;
}

std::string errorOf(const std::vector<StrokeSample>& s) {
  try {
    filterStroke(s);
  } catch (const blot::Error& e) {
    return e.message();
  }
  return "";
}

}  // namespace

TEST(Stroke, CircleIsClosedCounterClockwiseAndEvenlySpaced) {
  FilteredStroke f = filterStroke(circleStroke({400, 300}, 100, 200));
  EXPECT_TRUE(f.closed);
  EXPECT_FALSE(f.reversed);
  EXPECT_FALSE(f.selfIntersecting());
  EXPECT_NEAR(f.signed_area, kPi * 100 * 100, 0.02 * kPi * 100 * 100);
  // Spacing: 2.5 % of the bounding-box diagonal (283 px), inside the clamp.
  EXPECT_NEAR(f.spacing, 0.025 * 200 * std::sqrt(2.0), 0.5);
  double lo = 1e300, hi = 0;
  for (std::size_t i = 0; i < f.points.size(); ++i) {
    ASSERT_TRUE(isFinite(f.points[i]));
    double d = length(f.points[(i + 1) % f.points.size()] - f.points[i]);
    lo = std::min(lo, d);
    hi = std::max(hi, d);
    // Sketch frame is y-up: the reflected centre is (400, -300).
    EXPECT_NEAR(length(f.points[i] - Vec2{400, -300}), 100, 0.5);
  }
  EXPECT_LT(hi / lo, 1.2);
}

TEST(Stroke, ClockwiseInputIsReversed) {
  FilteredStroke ccw = filterStroke(circleStroke({400, 300}, 100, 200, 360, true));
  FilteredStroke cw = filterStroke(circleStroke({400, 300}, 100, 200, 360, false));
  EXPECT_FALSE(ccw.reversed);
  EXPECT_TRUE(cw.reversed);
  EXPECT_GT(cw.signed_area, 0);
  EXPECT_GT(signedArea(cw.points), 0);
  // With a y-up input the same numbers mean the mirror image: clockwise becomes ccw.
  StrokeFilterOptions yup;
  yup.window_y_down = false;
  EXPECT_TRUE(filterStroke(circleStroke({400, 300}, 100, 200, 360, true), yup).reversed);
  EXPECT_FALSE(filterStroke(circleStroke({400, 300}, 100, 200, 360, false), yup).reversed);
}

TEST(Stroke, ClosureDetection) {
  EXPECT_FALSE(filterStroke(circleStroke({0, 0}, 100, 150, 270)).closed);  // gap 141 px
  EXPECT_TRUE(filterStroke(circleStroke({0, 0}, 100, 150, 345)).closed);   // gap 26 px < 10 %
  EXPECT_TRUE(filterStroke(circleStroke({0, 0}, 30, 80, 330)).closed);     // gap 16 px < 18 px
  // A straight line and an out-and-back scribble have a small or zero gap but no area.
  std::vector<StrokeSample> line{{0, 0, 0}, {5, 0, 1}, {10, 0, 2}};
  EXPECT_FALSE(filterStroke(line).closed);
  std::vector<StrokeSample> back{{0, 0, 0}, {100, 0, 1}, {100, 1, 2}, {0, 1, 3}};
  EXPECT_FALSE(filterStroke(back).closed);
  // An overshoot past the start is trimmed at the crossing and closes the loop.
  FilteredStroke over = filterStroke(circleStroke({0, 0}, 100, 220, 390));
  EXPECT_TRUE(over.closed);
  EXPECT_TRUE(over.overshoot_trimmed);
  EXPECT_FALSE(over.selfIntersecting());
  EXPECT_NEAR(over.signed_area, kPi * 1e4, 0.03 * kPi * 1e4);
}

TEST(Stroke, JitterIsSmoothed) {
  FilteredStroke f = filterStroke(circleStroke({500, 500}, 120, 600, 360, true, 1.5, 7));
  ASSERT_TRUE(f.closed);
  double rms = 0;
  for (const Vec2& p : f.points) rms += std::pow(length(p - Vec2{500, -500}) - 120, 2);
  rms = std::sqrt(rms / static_cast<double>(f.points.size()));
  EXPECT_LT(rms, 0.6);  // uniform +-1.5 px jitter has an rms of 0.87 px per axis
  EXPECT_FALSE(f.selfIntersecting());
}

TEST(Stroke, DuplicateSamplesAreDropped) {
  std::vector<StrokeSample> s = circleStroke({0, 0}, 80, 120), d;
  for (const StrokeSample& x : s)
    for (int k = 0; k < 3; ++k) d.push_back(x);
  FilteredStroke a = filterStroke(s), b = filterStroke(d);
  EXPECT_EQ(b.duplicates_dropped, 2 * s.size());
  ASSERT_EQ(a.points.size(), b.points.size());
  for (std::size_t i = 0; i < a.points.size(); ++i)
    EXPECT_LT(length(a.points[i] - b.points[i]), 1e-9);
}

TEST(Stroke, DegenerateInputGivesClearErrors) {
  EXPECT_NE(errorOf({}).find("no samples"), std::string::npos);
  EXPECT_NE(errorOf({{10, 10, 0}}).find("single sample"), std::string::npos);
  EXPECT_NE(errorOf({{10, 10, 0}, {10, 10, 5}}).find("zero length"), std::string::npos);
  EXPECT_NE(errorOf({{10, 10, 0}, {10.1, 10, 5}, {10, 10.2, 9}}).find("zero length"),
            std::string::npos);
  EXPECT_NE(errorOf({{10, 10, 0}, {11.5, 10, 5}}).find("too short"), std::string::npos);

  std::vector<StrokeSample> s = circleStroke({0, 0}, 50, 40);
  s[3].x = std::nan("");
  std::string m = errorOf(s);
  EXPECT_NE(m.find("sample 3"), std::string::npos) << m;
  EXPECT_NE(m.find("not finite"), std::string::npos) << m;
  s = circleStroke({0, 0}, 50, 40);
  s[5].y = -std::numeric_limits<double>::infinity();
  EXPECT_NE(errorOf(s).find("sample 5"), std::string::npos);
  s = circleStroke({0, 0}, 50, 40);
  s[2].x = 1e12;
  m = errorOf(s);
  EXPECT_NE(m.find("sample 2"), std::string::npos) << m;
  EXPECT_NE(m.find("beyond"), std::string::npos) << m;
  // A whole stroke at 1e12 px is rejected at its first sample.
  EXPECT_NE(errorOf(circleStroke({1e12, 1e12}, 50, 40)).find("sample 0"), std::string::npos);

  // Several strokes: the error names the stroke.
  std::vector<std::vector<StrokeSample>> many{circleStroke({0, 0}, 50, 40), {{1, 1, 0}}};
  try {
    filterStrokes(many);
    FAIL() << "no error";
  } catch (const blot::Error& e) {
    EXPECT_NE(std::string(e.message()).find("stroke 1"), std::string::npos) << e.message();
  }
}

TEST(Stroke, FarFromTheOriginStillAccurate) {
  // 5e6 px is within the limit; the area is computed about the first point.
  FilteredStroke f = filterStroke(circleStroke({5e6, 5e6}, 100, 200));
  EXPECT_TRUE(f.closed);
  EXPECT_NEAR(f.signed_area, kPi * 1e4, 0.02 * kPi * 1e4);
}

TEST(Stroke, SelfIntersectionIsReported) {
  // A figure eight: closed end-to-start but crossing itself in the middle.
  std::vector<StrokeSample> s;
  for (int i = 0; i <= 200; ++i) {
    double a = kPi / 2 + 2 * kPi * i / 200;  // start at the right tip, cross at the centre
    s.push_back({300 + 150 * std::sin(a), 300 + 80 * std::sin(2 * a), 1.0 * i});
  }
  FilteredStroke f = filterStroke(s);
  ASSERT_TRUE(f.selfIntersecting());
  EXPECT_LT(length(f.self_intersections.front().point - Vec2{300, -300}), 5);
  // An open curl (a prolate cycloid loop) crosses itself where sin a / a = 1/3, a = 2.279.
  std::vector<StrokeSample> curl;
  for (int i = 0; i <= 300; ++i) {
    double a = -kPi + 2 * kPi * i / 300;
    curl.push_back({300 + 20 * a - 60 * std::sin(a), 300 - 60 * std::cos(a), 1.0 * i});
  }
  FilteredStroke c = filterStroke(curl);
  EXPECT_FALSE(c.closed);
  ASSERT_EQ(c.self_intersections.size(), 1u);
  EXPECT_LT(length(c.self_intersections[0].point - Vec2{300, -(300 - 60 * std::cos(2.2789))}), 3);
  EXPECT_FALSE(filterStroke(circleStroke({0, 0}, 100, 200)).selfIntersecting());
}

TEST(Stroke, SeveralStrokesReportClosure) {
  std::vector<std::vector<StrokeSample>> strokes{circleStroke({200, 200}, 80, 100),
                                                 circleStroke({500, 200}, 80, 100, 200),
                                                 circleStroke({800, 200}, 60, 100, 360, false)};
  std::vector<FilteredStroke> f = filterStrokes(strokes);
  ASSERT_EQ(f.size(), 3u);
  EXPECT_TRUE(f[0].closed);
  EXPECT_FALSE(f[1].closed);
  EXPECT_TRUE(f[2].closed);
  EXPECT_TRUE(f[2].reversed);
}

TEST(Stroke, LongStrokeIsCappedAtMaxSamples) {
  StrokeFilterOptions o;
  o.max_samples = 300;
  FilteredStroke f = filterStroke(circleStroke({0, 0}, 5000, 2000), o);
  EXPECT_LE(f.points.size(), 300u);
  EXPECT_GE(f.points.size(), 290u);
}
