// Small 2D helpers for the on-screen widgets (window pixels, y down).
#pragma once

#include <cmath>

namespace blot::app::gui {

struct P2 {
  double x = 0, y = 0;
};

struct Rect {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool contains(P2 p) const { return p.x >= x0 && p.x <= x1 && p.y >= y0 && p.y <= y1; }
  double width() const { return x1 - x0; }
  double height() const { return y1 - y0; }
  P2 center() const { return {0.5 * (x0 + x1), 0.5 * (y0 + y1)}; }
};

inline double distance(P2 a, P2 b) { return std::hypot(a.x - b.x, a.y - b.y); }

// Whether the segments a-b and c-d cross (a proper crossing or a touch at an end). The
// sign of the cross product gives the side of each end (CrossY's crossing test).
inline bool segmentsCross(P2 a, P2 b, P2 c, P2 d) {
  auto orient = [](P2 p, P2 q, P2 r) { return (q.x - p.x) * (r.y - p.y) - (q.y - p.y) * (r.x - p.x); };
  double d1 = orient(c, d, a), d2 = orient(c, d, b), d3 = orient(a, b, c), d4 = orient(a, b, d);
  return ((d1 > 0 && d2 <= 0) || (d1 < 0 && d2 >= 0) || (d1 == 0 && d2 != 0)) &&
         ((d3 > 0 && d4 <= 0) || (d3 < 0 && d4 >= 0) || (d3 == 0 && d4 != 0));
}

}  // namespace blot::app::gui
