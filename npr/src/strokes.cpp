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

void taper(Stroke& s, double fraction, double minRatio) {
  if (s.closed || !(fraction > 0) || s.points.size() < 2) return;
  // Arc length along the stroke, then w(s) = w0 min(1, s / Lt, (L - s) / Lt), floored.
  std::vector<double> arc(s.points.size(), 0.0);
  for (std::size_t i = 1; i < s.points.size(); ++i) arc[i] = arc[i - 1] + blobtree::length(s.points[i] - s.points[i - 1]);
  const double L = arc.back(), Lt = std::min(0.5, fraction) * L;
  if (!(Lt > 0)) return;
  if (s.widths.empty()) s.widths.assign(s.points.size(), s.width);
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    const double k = std::min({1.0, arc[i] / Lt, (L - arc[i]) / Lt});
    s.widths[i] *= std::max(minRatio, k);
  }
}

std::vector<std::vector<Vec2>> strokeOutline(const Stroke& s) {
  // Drop repeated points: a zero-length segment has no normal.
  std::vector<Vec2> p;
  std::vector<double> w;
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    if (!p.empty() && blobtree::length(s.points[i] - p.back()) < 1e-9) continue;
    p.push_back(s.points[i]);
    w.push_back(s.widthAt(i));
  }
  if (s.closed && p.size() > 2 && blobtree::length(p.front() - p.back()) < 1e-9) p.pop_back(), w.pop_back();
  const std::size_t n = p.size();
  if (n < 2 || (s.closed && n < 3)) return {};
  // Left normal of segment k (from p_k to p_k+1; closed strokes wrap).
  const std::size_t segs = s.closed ? n : n - 1;
  std::vector<Vec2> nrm(segs);
  for (std::size_t k = 0; k < segs; ++k) {
    Vec2 d = p[(k + 1) % n] - p[k];
    d = d / blobtree::length(d);
    nrm[k] = {-d.y, d.x};
  }
  std::vector<Vec2> left(n), right(n);
  for (std::size_t i = 0; i < n; ++i) {
    // The angled bisector b of the normals meeting at point i, offset so the stroke keeps its
    // width across the joint: (w / 2) / max(b . n, 0.5) along b (mitre clamped).
    const bool first = i == 0 && !s.closed, last = i == n - 1 && !s.closed;
    const Vec2 nIn = first ? nrm[0] : nrm[(i + segs - 1) % segs];
    const Vec2 nOut = last ? nrm[segs - 1] : nrm[i % segs];
    Vec2 b = nIn + nOut;
    const double bl = blobtree::length(b);
    b = bl > 1e-9 ? b / bl : nOut;
    const double off = 0.5 * w[i] / std::max(blobtree::dot(b, nOut), 0.5);
    left[i] = p[i] + b * off, right[i] = p[i] - b * off;
  }
  if (s.closed) {
    std::reverse(right.begin(), right.end());
    return {left, right};
  }
  std::vector<Vec2> ring = left;
  ring.insert(ring.end(), right.rbegin(), right.rend());
  return {ring};
}

std::string toSvg(const std::vector<Stroke>& strokes, int width, int height) {
  std::string out;
  out += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  out += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + std::to_string(width) + "\" height=\"" +
         std::to_string(height) + "\" viewBox=\"0 0 " + std::to_string(width) + " " + std::to_string(height) + "\">\n";
  out += "  <rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  out += "  <g fill=\"none\" stroke=\"black\" stroke-linecap=\"round\" stroke-linejoin=\"round\">\n";
  for (const Stroke& s : strokes) {
    if (s.points.size() < 2) continue;
    if (!s.widths.empty()) {
      // A width-varying stroke: its filled outline (a dot is a round pen's footprint).
      std::vector<std::vector<Vec2>> rings = strokeOutline(s);
      if (rings.empty()) {
        out += "    <circle class=\"" + s.kind + "\" cx=\"" + num(s.points[0].x) + "\" cy=\"" + num(s.points[0].y) +
               "\" r=\"" + num(0.5 * s.widthAt(0)) + "\" fill=\"black\" stroke=\"none\"/>\n";
        continue;
      }
      out += "    <path class=\"" + s.kind + "\" fill=\"black\" stroke=\"none\" d=\"";
      for (const auto& ring : rings) {
        for (std::size_t i = 0; i < ring.size(); ++i)
          out += std::string(i ? " L" : (&ring == &rings.front() ? "M" : " M")) + num(ring[i].x) + "," + num(ring[i].y);
        out += " Z";
      }
      out += "\"/>\n";
      continue;
    }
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
  // A segment drawn by a round pen whose width goes linearly from wa to wb.
  auto segment = [&](Vec2 a, Vec2 b, double wa, double wb) {
    const double r = 0.5 * std::max(wa, wb);
    const int x0 = std::max(0, int(std::floor(std::min(a.x, b.x) - r - 1)));
    const int x1 = std::min(width - 1, int(std::ceil(std::max(a.x, b.x) + r + 1)));
    const int y0 = std::max(0, int(std::floor(std::min(a.y, b.y) - r - 1)));
    const int y1 = std::min(height - 1, int(std::ceil(std::max(a.y, b.y) + r + 1)));
    const Vec2 ab = b - a;
    const double len2 = blobtree::dot(ab, ab);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const Vec2 p{x + 0.5, y + 0.5};
        const double t = len2 > 0 ? std::clamp(blobtree::dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
        const double d = blobtree::length(p - (a + ab * t));
        const double rt = 0.5 * (wa + (wb - wa) * t);
        // A one-pixel linear ramp at the edge of the pen's disc.
        const float c = float(std::clamp(rt + 0.5 - d, 0.0, 1.0));
        float& v = ink[std::size_t(y) * std::size_t(width) + std::size_t(x)];
        v = std::max(v, c);
      }
  };
  for (const Stroke& s : strokes) {
    for (std::size_t i = 0; i + 1 < s.points.size(); ++i)
      segment(s.points[i], s.points[i + 1], s.widthAt(i), s.widthAt(i + 1));
    if (s.closed && s.points.size() > 2)
      segment(s.points.back(), s.points.front(), s.widthAt(s.points.size() - 1), s.widthAt(0));
  }
  render::Image img(width, height);
  for (std::size_t i = 0; i < ink.size(); ++i) img.rgb[3 * i] = img.rgb[3 * i + 1] = img.rgb[3 * i + 2] = 1.f - ink[i];
  return img;
}

}  // namespace blot::npr
