#include "blot/sketch/gestures.h"

#include <algorithm>
#include <cmath>

namespace blot::sketch {

namespace {

struct Pt {
  double x, y;
};

double pathLength(const std::vector<StrokeSample>& s) {
  double path = 0;
  for (std::size_t i = 1; i < s.size(); ++i) path += std::hypot(s[i].x - s[i - 1].x, s[i].y - s[i - 1].y);
  return path;
}

// The stroke resampled every `step` px of arc length (hand jitter below a step is gone).
std::vector<Pt> resample(const std::vector<StrokeSample>& s, double step) {
  std::vector<Pt> out;
  if (s.empty()) return out;
  out.push_back({s[0].x, s[0].y});
  double carry = 0;  // arc length since the last output point
  for (std::size_t i = 1; i < s.size(); ++i) {
    Pt a{s[i - 1].x, s[i - 1].y}, b{s[i].x, s[i].y};
    double len = std::hypot(b.x - a.x, b.y - a.y), at = step - carry;
    for (; at <= len; at += step) out.push_back({a.x + (b.x - a.x) * at / len, a.y + (b.y - a.y) * at / len});
    carry = len - (at - step);
  }
  return out;
}

}  // namespace

bool isTap(const std::vector<StrokeSample>& s) {
  if (s.empty()) return true;
  return pathLength(s) < 6 && s.back().t_ms - s.front().t_ms < 300;
}

int countReversals(const std::vector<StrokeSample>& s) {
  // 1. Resample every 6 px; a turn is measured between the 12 px before and after a point,
  //    so a sharp corner drawn over a few samples still reads as one turn.
  std::vector<Pt> q = resample(s, 6);
  constexpr std::size_t k = 2;
  if (q.size() < 2 * k + 1) return 0;
  // 2. A reversal: the direction turns by more than 120 degrees (cos < -0.5). After one,
  //    skip ahead so that one corner is not counted at its neighbouring points too.
  int reversals = 0;
  for (std::size_t i = k; i + k < q.size();) {
    double ix = q[i].x - q[i - k].x, iy = q[i].y - q[i - k].y;
    double ox = q[i + k].x - q[i].x, oy = q[i + k].y - q[i].y;
    double n = std::hypot(ix, iy) * std::hypot(ox, oy);
    if (n > 0 && (ix * ox + iy * oy) / n < -0.5) {
      ++reversals;
      i += 2 * k;
    } else {
      ++i;
    }
  }
  return reversals;
}

bool isScribble(const std::vector<StrokeSample>& s) {
  if (s.size() < 2) return false;
  double x0 = s[0].x, x1 = x0, y0 = s[0].y, y1 = y0;
  for (const auto& p : s) x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
  const double diagonal = std::hypot(x1 - x0, y1 - y0);
  return diagonal > 0 && pathLength(s) > 3 * diagonal && countReversals(s) >= 4;
}

}  // namespace blot::sketch
