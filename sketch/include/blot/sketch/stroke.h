// Stroke filtering for the sketch module: raw pen or mouse samples in window pixels become
// clean, evenly spaced, oriented polylines ready for a variational curve fit (ALGORITHMS.md
// §2.1 step 1). The sketch pipeline follows ShapeShop (Schmidt, Wyvill, Sousa & Jorge,
// SBIM 2005), which fits Turk & O'Brien's variational implicit curves (SIGGRAPH 1999) to
// strokes as in Karpenko, Hughes & Raskar (CGF 2002).
//
// Frames: input samples are window pixels with y pointing DOWN (x right, origin top-left).
// Output points are in the sketch frame: x right, y UP, pixel units, obtained by the pure
// reflection (x, y) -> (x, -y) (set StrokeFilterOptions::window_y_down = false to keep y).
// A closed stroke is oriented counter-clockwise in that y-up frame (positive signed area),
// which is counter-clockwise as seen on the screen; the interior is then on the left.
//
// Thread-safety: the functions are pure; call them from any thread.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "blot/blobtree/curve2d.h"
#include "blot/blobtree/vec2.h"

namespace blot::sketch {

using blobtree::Box2;
using blobtree::Vec2;
using blobtree::VariationalCurve;
using blobtree::CurveFitOptions;

// One raw input sample: window pixels and a time stamp in milliseconds.
struct StrokeSample {
  double x = 0, y = 0;
  double t_ms = 0;
  double pressure = -1;  // a pen's pressure in [0, 1]; -1 when the device gives none
};

struct StrokeFilterOptions {
  // Input y axis points down (window pixels); the output is reflected to y-up.
  bool window_y_down = true;
  // Samples closer than this (pixels) to the previous kept sample are dropped.
  double duplicate_px = 0.5;
  // Arc-length resampling spacing: this fraction of the bounding-box diagonal, clamped to
  // [min_spacing_px, max_spacing_px] and raised if the stroke would exceed max_samples.
  double spacing_fraction = 0.025;
  double min_spacing_px = 2.0;
  double max_spacing_px = 10.0;
  std::size_t max_samples = 1000;
  // Laplacian smoothing: iterations of p += weight * (mean of neighbours - p).
  int smoothing_iterations = 2;
  double smoothing_weight = 0.5;
  // Closure: the end gap is under close_gap_px or under close_gap_fraction of the length
  // (and the closed loop encloses a non-trivial area).
  double close_gap_px = 18.0;
  double close_gap_fraction = 0.10;
  // Shortest accepted stroke (pixels of arc length after duplicate removal).
  double min_length_px = 3.0;
  // Coordinates beyond this magnitude (pixels) are rejected: no screen is that large, and
  // squared distances of such values lose all precision.
  double max_coordinate_px = 1e7;
};

// A crossing of two non-adjacent segments of the filtered polyline: segment i runs from
// points[i] to points[i + 1] (wrapping for a closed stroke).
struct SelfIntersection {
  std::size_t segment_a = 0, segment_b = 0;
  Vec2 point;
};

struct FilteredStroke {
  // Evenly spaced points in the sketch frame (y up, pixels). A closed stroke does not
  // repeat its first point at the end.
  std::vector<Vec2> points;
  bool closed = false;
  // True when the drawn direction was reversed to make a closed stroke counter-clockwise.
  bool reversed = false;
  // Signed area (pixels^2) of the polygon (closed by its chord if open), after orientation.
  double signed_area = 0;
  // Arc length of the filtered polyline (including the closing segment when closed).
  double length = 0;
  // Spacing between consecutive points (pixels).
  double spacing = 0;
  // Samples dropped as near-duplicates, and whether an overshoot past the start was trimmed.
  std::size_t duplicates_dropped = 0;
  bool overshoot_trimmed = false;
  // Crossings of the filtered polyline with itself (at most 64 are listed).
  std::vector<SelfIntersection> self_intersections;
  bool selfIntersecting() const { return !self_intersections.empty(); }
};

// Filter one stroke. stroke_index only labels error messages. Throws blot::Error for an
// empty stroke, a non-finite or huge coordinate (naming the sample index), a single
// distinct point, zero length or a stroke shorter than min_length_px.
FilteredStroke filterStroke(std::span<const StrokeSample> samples,
                            const StrokeFilterOptions& options = {}, std::size_t stroke_index = 0);

// Filter several strokes (one result each, same order). Errors name the stroke index.
std::vector<FilteredStroke> filterStrokes(std::span<const std::vector<StrokeSample>> strokes,
                                          const StrokeFilterOptions& options = {});

using blobtree::signedArea;

// Crossings of non-adjacent segments of a polyline (closed: the last point joins the first).
// At most max_reported are returned.
std::vector<SelfIntersection> findSelfIntersections(std::span<const Vec2> points, bool closed,
                                                    std::size_t max_reported = 64);

// Throws blot::Error naming stroke `index` if it is open or crosses itself.
void requireClosedContour(const FilteredStroke& stroke, std::size_t index);

// Fits a variational curve to filtered strokes, all of which must be closed and not cross
// themselves. Throws blot::Error (naming the stroke) for an open or self-crossing stroke, for
// no strokes, and when the linear system cannot be solved.
VariationalCurve fitCurve(std::span<const FilteredStroke> strokes,
                          const CurveFitOptions& options = {});

}  // namespace blot::sketch
