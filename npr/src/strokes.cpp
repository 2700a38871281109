#include "blot/npr/strokes.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "blot/blobtree/json.h"

namespace blot::npr {

void orderForPlotting(std::vector<Stroke>& strokes) {
  std::vector<Stroke> out;
  out.reserve(strokes.size());
  std::vector<bool> used(strokes.size(), false);
  Vec2 pen{0, 0};
  for (std::size_t n = 0; n < strokes.size(); ++n) {
    // The unused stroke whose start (or, reversed, whose end) is nearest the pen.
    std::size_t best = 0;
    bool reverse = false;
    double bestD = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < strokes.size(); ++i) {
      if (used[i] || strokes[i].points.empty()) continue;
      double a = blobtree::length(strokes[i].points.front() - pen);
      double b = strokes[i].closed ? a : blobtree::length(strokes[i].points.back() - pen);
      if (a < bestD) bestD = a, best = i, reverse = false;
      if (b < bestD) bestD = b, best = i, reverse = true;
    }
    if (!(bestD < std::numeric_limits<double>::infinity())) break;
    used[best] = true;
    Stroke s = std::move(strokes[best]);
    if (reverse) std::reverse(s.points.begin(), s.points.end());
    pen = s.closed ? s.points.front() : s.points.back();
    out.push_back(std::move(s));
  }
  for (std::size_t i = 0; i < strokes.size(); ++i)
    if (!used[i]) out.push_back(std::move(strokes[i]));  // empty strokes, kept at the end
  strokes = std::move(out);
}

double penUpTravel(const std::vector<Stroke>& strokes) {
  Vec2 pen{0, 0};
  double d = 0;
  for (const Stroke& s : strokes) {
    if (s.points.empty()) continue;
    d += blobtree::length(s.points.front() - pen);
    pen = s.closed ? s.points.front() : s.points.back();
  }
  return d;
}

namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  std::string s = buf;
  // Trim trailing zeros: "12.50" -> "12.5", "3.00" -> "3".
  while (!s.empty() && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s == "-0" ? "0" : s;
}

}  // namespace

std::string toSvg(const std::vector<Stroke>& strokes, int width, int height) {
  std::string out;
  out += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  out += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + std::to_string(width) + "\" height=\"" +
         std::to_string(height) + "\" viewBox=\"0 0 " + std::to_string(width) + " " + std::to_string(height) + "\">\n";
  out += "  <rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  out += "  <g fill=\"none\" stroke=\"black\" stroke-linecap=\"round\" stroke-linejoin=\"round\">\n";
  for (const Stroke& s : strokes) {
    if (s.points.size() < 2) continue;
    out += std::string("    <") + (s.closed ? "polygon" : "polyline") + " class=\"" + s.kind + "\" stroke-width=\"" +
           num(s.width) + "\" points=\"";
    for (std::size_t i = 0; i < s.points.size(); ++i)
      out += (i ? " " : "") + num(s.points[i].x) + "," + num(s.points[i].y);
    out += "\"/>\n";
  }
  out += "  </g>\n</svg>\n";
  return out;
}

render::Image rasterize(const std::vector<Stroke>& strokes, int width, int height) {
  // Ink coverage per pixel, then white minus ink.
  std::vector<float> ink(std::size_t(width) * std::size_t(height), 0.f);
  auto segment = [&](Vec2 a, Vec2 b, double w) {
    const double r = 0.5 * w;
    const int x0 = std::max(0, int(std::floor(std::min(a.x, b.x) - r - 1)));
    const int x1 = std::min(width - 1, int(std::ceil(std::max(a.x, b.x) + r + 1)));
    const int y0 = std::max(0, int(std::floor(std::min(a.y, b.y) - r - 1)));
    const int y1 = std::min(height - 1, int(std::ceil(std::max(a.y, b.y) + r + 1)));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const Vec2 p{x + 0.5, y + 0.5};
        const double d = blobtree::pointSegmentDistance(p, a, b);
        // A one-pixel linear ramp at the edge of the pen's disc.
        const float c = float(std::clamp(r + 0.5 - d, 0.0, 1.0));
        float& v = ink[std::size_t(y) * std::size_t(width) + std::size_t(x)];
        v = std::max(v, c);
      }
  };
  for (const Stroke& s : strokes) {
    for (std::size_t i = 0; i + 1 < s.points.size(); ++i) segment(s.points[i], s.points[i + 1], s.width);
    if (s.closed && s.points.size() > 2) segment(s.points.back(), s.points.front(), s.width);
  }
  render::Image img(width, height);
  for (std::size_t i = 0; i < ink.size(); ++i) img.rgb[3 * i] = img.rgb[3 * i + 1] = img.rgb[3 * i + 2] = 1.f - ink[i];
  return img;
}

}  // namespace blot::npr
