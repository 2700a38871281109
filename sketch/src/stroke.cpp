#include "blot/sketch/stroke.h"

#include <cstdio>
#include <numbers>
#include <string>

#include "blot/blobtree/error.h"

namespace blot::sketch {

namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

std::string strokeLabel(std::size_t stroke) { return "stroke " + std::to_string(stroke); }

// Proper crossing of segments [a, b] and [c, d] (touching and collinear overlaps excluded).
bool segmentsCross(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d, Vec2& x) {
  double d1 = cross(b - a, c - a), d2 = cross(b - a, d - a);
  double d3 = cross(d - c, a - c), d4 = cross(d - c, b - c);
  if (!((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0))) return false;
  if (!((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) return false;
  x = c + (d - c) * (d1 / (d1 - d2));
  return true;
}

double polylineLength(const std::vector<Vec2>& p, bool closed) {
  double len = 0;
  for (std::size_t i = 1; i < p.size(); ++i) len += length(p[i] - p[i - 1]);
  if (closed && p.size() > 1) len += length(p.front() - p.back());
  return len;
}

// Resample a polyline at n equal arc-length steps. Closed: n points on the loop. Open: n + 1
// points from the first to the last.
std::vector<Vec2> resample(const std::vector<Vec2>& p, bool closed, std::size_t n) {
  std::vector<Vec2> path = p;
  if (closed) path.push_back(p.front());
  double total = polylineLength(path, false);
  double step = total / static_cast<double>(n);
  std::vector<Vec2> out;
  out.reserve(n + 1);
  out.push_back(path.front());
  std::size_t seg = 0;
  double seg_start = 0;  // arc length at path[seg]
  std::size_t count = closed ? n : n + 1;
  for (std::size_t k = 1; k < count; ++k) {
    double target = step * static_cast<double>(k);
    while (seg + 1 < path.size() - 1 && seg_start + length(path[seg + 1] - path[seg]) < target) {
      seg_start += length(path[seg + 1] - path[seg]);
      ++seg;
    }
    double seg_len = length(path[seg + 1] - path[seg]);
    double u = seg_len > 0 ? std::clamp((target - seg_start) / seg_len, 0.0, 1.0) : 0.0;
    out.push_back(path[seg] + (path[seg + 1] - path[seg]) * u);
  }
  if (!closed) out.back() = path.back();
  return out;
}

// Closed-loop test shared by the overshoot and the gap rule: a loop must enclose an area
// that is not negligible against its length (isoperimetric ratio 4 pi A / L^2 over 0.05:
// 1 = disc, 0.05 = a 1:60 rectangle),
// so an out-and-back scribble stays open.
bool enclosesArea(const std::vector<Vec2>& loop) {
  double len = polylineLength(loop, true);
  if (len <= 0) return false;
  return 4 * std::numbers::pi * std::abs(signedArea(loop)) / (len * len) > 0.05;
}

}  // namespace


std::vector<SelfIntersection> findSelfIntersections(std::span<const Vec2> points, bool closed,
                                                    std::size_t max_reported) {
  std::vector<SelfIntersection> out;
  std::size_t n = points.size();
  std::size_t segs = closed ? n : (n > 0 ? n - 1 : 0);
  if (segs < 3) return out;
  auto at = [&](std::size_t i) { return points[i % n]; };
  for (std::size_t i = 0; i < segs && out.size() < max_reported; ++i) {
    for (std::size_t j = i + 2; j < segs && out.size() < max_reported; ++j) {
      if (closed && i == 0 && j == segs - 1) continue;  // adjacent through the wrap
      Vec2 x;
      if (segmentsCross(at(i), at(i + 1), at(j), at(j + 1), x)) out.push_back({i, j, x});
    }
  }
  return out;
}

FilteredStroke filterStroke(std::span<const StrokeSample> samples, const StrokeFilterOptions& opt,
                            std::size_t stroke_index) {
  const std::string who = strokeLabel(stroke_index);
  FilteredStroke r;

  // Validate the raw samples: finite, within the coordinate limit.
  if (samples.empty())
    throw Error(who + " has no samples; draw a stroke of at least two distinct points");
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const StrokeSample& s = samples[i];
    if (!std::isfinite(s.x) || !std::isfinite(s.y) || !std::isfinite(s.t_ms))
      throw Error(who + ", sample " + std::to_string(i) +
                  ": coordinate is not finite (x = " + num(s.x) + ", y = " + num(s.y) +
                  ", t = " + num(s.t_ms) + " ms); the input device sent a bad sample, drop it");
    double m = std::max(std::abs(s.x), std::abs(s.y));
    if (m > opt.max_coordinate_px)
      throw Error(who + ", sample " + std::to_string(i) + ": coordinate " + num(m) +
                  " px is beyond the " + num(opt.max_coordinate_px) +
                  " px limit for window coordinates");
  }
  if (samples.size() == 1)
    throw Error(who + " has a single sample; a stroke needs at least two distinct points");

  // Reflect to the y-up sketch frame and drop near-duplicate samples.
  const double ysign = opt.window_y_down ? -1.0 : 1.0;
  std::vector<Vec2> raw;
  raw.reserve(samples.size());
  for (const StrokeSample& s : samples) {
    Vec2 p{s.x, ysign * s.y};
    if (!raw.empty() && length(p - raw.back()) < opt.duplicate_px) {
      ++r.duplicates_dropped;
      continue;
    }
    raw.push_back(p);
  }
  if (raw.size() < 2)
    throw Error(who + " has zero length: all " + std::to_string(samples.size()) +
                " samples lie within " + num(opt.duplicate_px) + " px of sample 0");
  double len = polylineLength(raw, false);
  if (len < opt.min_length_px)
    throw Error(who + " is too short (" + num(len) + " px of arc length; at least " +
                num(opt.min_length_px) + " px is needed)");
  Box2 box;
  for (const Vec2& p : raw) box.extend(p);
  const double diag = box.diagonal();

  // Closure, part 1: an end that overshoots the start crosses the first part of the stroke
  // (both within 10 % of the length from their end);
  // cut both tails at the crossing and close the loop there.
  {
    std::vector<double> arc(raw.size(), 0.0);
    for (std::size_t i = 1; i < raw.size(); ++i) arc[i] = arc[i - 1] + length(raw[i] - raw[i - 1]);
    bool found = false;
    for (std::size_t i = 0; i + 1 < raw.size() && arc[i + 1] <= 0.1 * len && !found; ++i) {
      for (std::size_t j = raw.size() - 2; j > i + 1 && arc[j] >= 0.9 * len; --j) {
        Vec2 x;
        if (!segmentsCross(raw[i], raw[i + 1], raw[j], raw[j + 1], x)) continue;
        std::vector<Vec2> loop{x};
        for (std::size_t k = i + 1; k <= j; ++k)
          if (length(raw[k] - loop.back()) >= opt.duplicate_px) loop.push_back(raw[k]);
        if (loop.size() >= 3 && enclosesArea(loop)) {
          raw = std::move(loop);
          r.closed = true;
          r.overshoot_trimmed = true;
          found = true;
        }
        break;
      }
    }
  }

  // Closure, part 2: a small end gap (absolute or relative to the length) closes the stroke,
  // provided the gap is small against the stroke's extent and the loop has an area.
  if (!r.closed && raw.size() >= 3) {
    double gap = length(raw.back() - raw.front());
    bool small = gap < opt.close_gap_px || gap < opt.close_gap_fraction * len;
    if (small && gap < 0.5 * diag && enclosesArea(raw)) {
      r.closed = true;
      // An end that runs on along the start without crossing it (a retrace, as scripted or
      // very steady strokes do) is cut where the tail comes closest to the start point.
      double arcFromEnd = 0, best = gap;
      std::size_t cut = raw.size() - 1;
      for (std::size_t j = raw.size() - 1; j > 2 && arcFromEnd <= 0.1 * len; --j) {
        double d = length(raw[j] - raw.front());
        if (d < best) best = d, cut = j;
        arcFromEnd += length(raw[j] - raw[j - 1]);
      }
      if (cut + 1 < raw.size()) {
        raw.resize(cut + 1);
        r.overshoot_trimmed = true;
      }
      if (best < opt.duplicate_px) raw.pop_back();
    }
  }

  // Resample by arc length at the clamped spacing.
  double total = polylineLength(raw, r.closed);
  double spacing = std::clamp(opt.spacing_fraction * diag, opt.min_spacing_px, opt.max_spacing_px);
  std::size_t max_samples = std::max<std::size_t>(opt.max_samples, 8);
  if (total / spacing > static_cast<double>(max_samples))
    spacing = total / static_cast<double>(max_samples);
  auto n = static_cast<std::size_t>(std::max(1.0, std::round(total / spacing)));
  if (r.closed) n = std::max<std::size_t>(n, 6);
  std::vector<Vec2> pts = resample(raw, r.closed, n);

  // Light Laplacian smoothing (closed: all points; open: the end points stay put).
  std::vector<Vec2> tmp(pts.size());
  const std::size_t m = pts.size();
  for (int it = 0; it < opt.smoothing_iterations && m >= 3; ++it) {
    for (std::size_t i = 0; i < m; ++i) {
      if (!r.closed && (i == 0 || i + 1 == m)) {
        tmp[i] = pts[i];
        continue;
      }
      const Vec2& a = pts[(i + m - 1) % m];
      const Vec2& b = pts[(i + 1) % m];
      tmp[i] = pts[i] + ((a + b) * 0.5 - pts[i]) * opt.smoothing_weight;
    }
    pts.swap(tmp);
  }

  // Orientation by signed area: closed strokes become counter-clockwise in the y-up frame.
  r.signed_area = signedArea(pts);
  if (r.closed && r.signed_area < 0) {
    std::reverse(pts.begin() + 1, pts.end());
    r.signed_area = -r.signed_area;
    r.reversed = true;
  }

  // Self-intersections of the filtered polyline (reported, not repaired).
  r.self_intersections = findSelfIntersections(pts, r.closed);
  r.length = polylineLength(pts, r.closed);
  std::size_t segs = r.closed ? pts.size() : pts.size() - 1;
  r.spacing = r.length / static_cast<double>(std::max<std::size_t>(segs, 1));
  r.points = std::move(pts);
  return r;
}

std::vector<FilteredStroke> filterStrokes(std::span<const std::vector<StrokeSample>> strokes,
                                          const StrokeFilterOptions& options) {
  std::vector<FilteredStroke> out;
  out.reserve(strokes.size());
  for (std::size_t i = 0; i < strokes.size(); ++i)
    out.push_back(filterStroke(strokes[i], options, i));
  return out;
}

void requireClosedContour(const FilteredStroke& s, std::size_t i) {
  // Crossings first: a figure eight encloses no net area, so closure calls it open, but
  // what the person needs to hear is that it crosses itself.
  if (s.selfIntersecting()) {
    const SelfIntersection& x = s.self_intersections.front();
    // The sketch frame is y-up; report window pixels (y down), where the person drew.
    throw Error("stroke " + std::to_string(i) + " crosses itself (segments " +
                std::to_string(x.segment_a) + " and " + std::to_string(x.segment_b) +
                " near window x = " + num(x.point.x) + ", y = " + num(-x.point.y) +
                "); draw a contour that does not cross itself");
  }
  if (!s.closed)
    throw Error("stroke " + std::to_string(i) +
                " is open; a curve needs a closed contour (end the stroke near its start)");
}

VariationalCurve fitCurve(std::span<const FilteredStroke> strokes, const CurveFitOptions& options) {
  // Check that every stroke is a simple closed contour.
  if (strokes.empty()) throw Error("no strokes to fit a curve to; draw a closed stroke");
  std::vector<std::vector<Vec2>> contours;
  for (std::size_t i = 0; i < strokes.size(); ++i) {
    requireClosedContour(strokes[i], i);
    contours.push_back(strokes[i].points);
  }
  return VariationalCurve::fitContours(contours, options);
}

}  // namespace blot::sketch
