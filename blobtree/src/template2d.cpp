#include "blot/blobtree/template2d.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <array>
#include <chrono>
#include <string>

#include "blot/blobtree/error.h"

namespace blot::blobtree {

namespace {

// Catmull-Rom weights for the nodes at -1, 0, 1, 2 and their derivatives, u in [0, 1].
inline void catmullRom(double u, std::array<double, 4>& w, std::array<double, 4>& dw) {
  double u2 = u * u, u3 = u2 * u;
  w = {0.5 * (-u3 + 2 * u2 - u), 0.5 * (3 * u3 - 5 * u2 + 2), 0.5 * (-3 * u3 + 4 * u2 + u),
       0.5 * (u3 - u2)};
  dw = {0.5 * (-3 * u2 + 4 * u - 1), 0.5 * (9 * u2 - 10 * u), 0.5 * (-9 * u2 + 8 * u + 1),
        0.5 * (3 * u2 - 2 * u)};
}

// Link marching-squares segments (pairs of crossing-point indices) into polylines.
std::vector<ContourPolyline> linkSegments(const std::vector<Vec2>& pts,
                                          const std::vector<std::array<int, 2>>& segs) {
  std::vector<std::array<int, 2>> adj(pts.size(), {-1, -1});
  for (std::size_t s = 0; s < segs.size(); ++s)
    for (int e = 0; e < 2; ++e) {
      auto& a = adj[static_cast<std::size_t>(segs[s][static_cast<std::size_t>(e)])];
      (a[0] < 0 ? a[0] : a[1]) = static_cast<int>(s);
    }
  std::vector<char> used(segs.size(), 0);
  std::vector<ContourPolyline> out;
  auto walk = [&](int start_point, int first_seg, ContourPolyline& poly) {
    int p = start_point, s = first_seg;
    poly.points.push_back(pts[static_cast<std::size_t>(p)]);
    while (s >= 0 && !used[static_cast<std::size_t>(s)]) {
      used[static_cast<std::size_t>(s)] = 1;
      const auto& sg = segs[static_cast<std::size_t>(s)];
      int q = sg[0] == p ? sg[1] : sg[0];
      if (q == start_point) {
        poly.closed = true;
        break;
      }
      poly.points.push_back(pts[static_cast<std::size_t>(q)]);
      const auto& a = adj[static_cast<std::size_t>(q)];
      s = a[0] == s ? a[1] : a[0];
      p = q;
    }
  };
  // Open chains first (they start at a point with one segment), then the closed loops.
  for (std::size_t p = 0; p < pts.size(); ++p)
    if (adj[p][0] >= 0 && adj[p][1] < 0 && !used[static_cast<std::size_t>(adj[p][0])]) {
      ContourPolyline poly;
      walk(static_cast<int>(p), adj[p][0], poly);
      out.push_back(std::move(poly));
    }
  for (std::size_t s = 0; s < segs.size(); ++s)
    if (!used[s]) {
      ContourPolyline poly;
      walk(segs[s][0], static_cast<int>(s), poly);
      out.push_back(std::move(poly));
    }
  return out;
}

}  // namespace

Template2D Template2D::build(const VariationalCurve& curve, const TemplateOptions& opt) {
  if (curve.empty()) throw Error("cannot build a template from an empty curve");
  auto t_start = std::chrono::steady_clock::now();
  Template2D t;

  // Grid over the curve's bounds plus the support margin (1 - t0) R and a few spare cells,
  // with square cells: h (res - 1) = S + 2 (1 - t0) R + 2 * spare * h.
  const Box2 cb = curve.bounds();
  const double side = std::max(cb.size().x, cb.size().y);
  t.radius_ = opt.radius > 0 ? opt.radius : 0.15 * side;
  const int res = std::max(opt.resolution, 16);
  const double spare = 4.0 + std::ceil(3.0 * std::max(opt.blur_cells, 0.0)) * 0.5;
  const double reach = (1.0 - t0()) * t.radius_;
  t.cell_ = (side + 2 * reach) / (res - 1 - 2 * spare);
  const double margin = reach + spare * t.cell_;
  t.box_.lo = cb.lo - Vec2{margin, margin};
  t.nx_ = static_cast<int>(std::ceil((cb.size().x + 2 * margin) / t.cell_)) + 1;
  t.ny_ = static_cast<int>(std::ceil((cb.size().y + 2 * margin) / t.cell_)) + 1;
  t.box_.hi = t.box_.lo + Vec2{(t.nx_ - 1) * t.cell_, (t.ny_ - 1) * t.cell_};
  const int nx = t.nx_, ny = t.ny_;
  auto node = [&](int i, int j) { return t.box_.lo + Vec2{i * t.cell_, j * t.cell_}; };
  auto at = [nx](int i, int j) { return static_cast<std::size_t>(j) * nx + i; };

  // 1. Sample the variational function at the nodes.
  std::vector<double> h(static_cast<std::size_t>(nx) * ny);
  tbb::parallel_for(tbb::blocked_range<int>(0, ny, 4), [&](const tbb::blocked_range<int>& r) {
    for (int j = r.begin(); j < r.end(); ++j)
      for (int i = 0; i < nx; ++i) h[at(i, j)] = curve.value(node(i, j));
  });

  // 2. Marching squares: a crossing point on each edge whose ends differ in sign (inside is
  // h > 0), one or two segments per cell; saddles are split by the cell-centre average.
  std::vector<int> edge_point(2 * h.size(), -1);  // 2 * node + 0 (x edge) or + 1 (y edge)
  std::vector<Vec2> cpts;
  std::vector<std::array<int, 2>> segs;
  auto crossing = [&](int i, int j, int axis) {
    std::size_t id = 2 * at(i, j) + static_cast<std::size_t>(axis);
    if (edge_point[id] >= 0) return edge_point[id];
    int i1 = i + (axis == 0), j1 = j + (axis == 1);
    double a = h[at(i, j)], b = h[at(i1, j1)];
    double u = std::clamp(a / (a - b), 0.0, 1.0);
    cpts.push_back(node(i, j) + (node(i1, j1) - node(i, j)) * u);
    edge_point[id] = static_cast<int>(cpts.size() - 1);
    return edge_point[id];
  };
  for (int j = 0; j + 1 < ny; ++j)
    for (int i = 0; i + 1 < nx; ++i) {
      // Corners c0 (i,j), c1 (i+1,j), c2 (i+1,j+1), c3 (i,j+1); edges e0 bottom, e1 right,
      // e2 top, e3 left; corner k lies between edges k-1 and k.
      const std::array<double, 4> v{h[at(i, j)], h[at(i + 1, j)], h[at(i + 1, j + 1)],
                                    h[at(i, j + 1)]};
      std::array<bool, 4> in{};
      int count = 0;
      for (int k = 0; k < 4; ++k)
        count += (in[static_cast<std::size_t>(k)] = v[static_cast<std::size_t>(k)] > 0);
      if (count == 0 || count == 4) continue;
      auto edge = [&](int e) {
        switch (e) {
          case 0:
            return crossing(i, j, 0);
          case 1:
            return crossing(i + 1, j, 1);
          case 2:
            return crossing(i, j + 1, 0);
          default:
            return crossing(i, j, 1);
        }
      };
      bool saddle = count == 2 && in[0] == in[2];
      if (saddle) {
        bool centre_in = (v[0] + v[1] + v[2] + v[3]) > 0;
        // Cut off the two corners whose state differs from the centre.
        for (int k = 0; k < 4; ++k)
          if (in[static_cast<std::size_t>(k)] != centre_in)
            segs.push_back({edge((k + 3) % 4), edge(k)});
        continue;
      }
      int ends[2], n = 0;
      for (int e = 0; e < 4; ++e)
        if (in[static_cast<std::size_t>(e)] != in[static_cast<std::size_t>((e + 1) % 4)])
          ends[n++] = edge(e);
      segs.push_back({ends[0], ends[1]});
    }
  if (segs.empty())
    throw Error("the curve's zero set does not cross the template grid; the fit is degenerate");
  t.contours_ = linkSegments(cpts, segs);
  Box2 zb;
  for (const Vec2& p : cpts) zb.extend(p);
  t.support_ = zb.grown(reach);

  // 3. Exact distance from each node to the contour segments, signed by h (negative inside).
  std::vector<std::array<Vec2, 2>> seg_xy(segs.size());
  for (std::size_t s = 0; s < segs.size(); ++s)
    seg_xy[s] = {cpts[static_cast<std::size_t>(segs[s][0])],
                 cpts[static_cast<std::size_t>(segs[s][1])]};
  std::vector<double> dist(h.size());
  tbb::parallel_for(tbb::blocked_range<int>(0, ny, 2), [&](const tbb::blocked_range<int>& r) {
    for (int j = r.begin(); j < r.end(); ++j)
      for (int i = 0; i < nx; ++i) {
        Vec2 p = node(i, j);
        double best = std::numeric_limits<double>::infinity();
        for (const auto& sg : seg_xy) {
          // Skip segments (at most a cell diagonal long) whose first end is too far to matter.
          Vec2 a = sg[0] - p;
          if (a.x * a.x + a.y * a.y > (best + 1.5 * t.cell_) * (best + 1.5 * t.cell_)) continue;
          best = std::min(best, pointSegmentDistance(p, sg[0], sg[1]));
        }
        dist[at(i, j)] = h[at(i, j)] > 0 ? -best : best;
      }
  });
  for (double d : dist) t.max_inside_ = std::max(t.max_inside_, -d);

  // 4. Separable Gaussian blur (clamped edges) to round the medial-axis ridge.
  if (opt.blur_cells > 0) {
    int rad = static_cast<int>(std::ceil(3 * opt.blur_cells));
    std::vector<double> k(static_cast<std::size_t>(2 * rad + 1));
    double sum = 0;
    for (int q = -rad; q <= rad; ++q)
      sum += k[static_cast<std::size_t>(q + rad)] =
          std::exp(-0.5 * q * q / (opt.blur_cells * opt.blur_cells));
    for (double& x : k) x /= sum;
    std::vector<double> tmp(dist.size()), blurred(dist.size());
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        double acc = 0;
        for (int q = -rad; q <= rad; ++q)
          acc += k[static_cast<std::size_t>(q + rad)] * dist[at(std::clamp(i + q, 0, nx - 1), j)];
        tmp[at(i, j)] = acc;
      }
    // The blur also moves the zero level by about sigma^2 / 2 times the curvature, so near
    // the contour fade back to the exact distance: weight smoothstep(|s| / 3 sigma). The
    // medial-axis ridge lies deeper than that except in parts under ~6 sigma wide.
    const double band = 3 * opt.blur_cells * t.cell_;
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        double acc = 0;
        for (int q = -rad; q <= rad; ++q)
          acc += k[static_cast<std::size_t>(q + rad)] * tmp[at(i, std::clamp(j + q, 0, ny - 1))];
        double exact = dist[at(i, j)];
        double u = std::clamp(std::abs(exact) / band, 0.0, 1.0), w = u * u * (3 - 2 * u);
        blurred[at(i, j)] = exact + w * (acc - exact);
      }
    dist.swap(blurred);
  }
  t.s_ = std::move(dist);
  t.build_ms_ =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_start).count();
  return t;
}

double Template2D::sample(int i, int j) const {
  i = std::clamp(i, 0, nx_ - 1);
  j = std::clamp(j, 0, ny_ - 1);
  return s_[static_cast<std::size_t>(j) * nx_ + i];
}

double Template2D::signedDistanceAndGradient(const Vec2& p, Vec2& grad) const {
  grad = {0, 0};
  if (s_.empty()) return std::numeric_limits<double>::infinity();
  // 5. Catmull-Rom bicubic reconstruction over the 4x4 nodes around p.
  double gx = (p.x - box_.lo.x) / cell_, gy = (p.y - box_.lo.y) / cell_;
  bool inside = gx >= 0 && gy >= 0 && gx <= nx_ - 1 && gy <= ny_ - 1;
  gx = std::clamp(gx, 0.0, static_cast<double>(nx_ - 1));
  gy = std::clamp(gy, 0.0, static_cast<double>(ny_ - 1));
  int i = std::min(static_cast<int>(gx), nx_ - 2), j = std::min(static_cast<int>(gy), ny_ - 2);
  std::array<double, 4> wx, dwx, wy, dwy;
  catmullRom(gx - i, wx, dwx);
  catmullRom(gy - j, wy, dwy);
  double v = 0, dx = 0, dy = 0;
  for (int b = 0; b < 4; ++b) {
    double row = 0, drow = 0;
    for (int a = 0; a < 4; ++a) {
      double s = sample(i - 1 + a, j - 1 + b);
      row += wx[static_cast<std::size_t>(a)] * s;
      drow += dwx[static_cast<std::size_t>(a)] * s;
    }
    v += wy[static_cast<std::size_t>(b)] * row;
    dx += wy[static_cast<std::size_t>(b)] * drow;
    dy += dwy[static_cast<std::size_t>(b)] * row;
  }
  if (inside) grad = Vec2{dx, dy} / cell_;
  return v;
}

double Template2D::signedDistance(const Vec2& p) const {
  Vec2 g;
  return signedDistanceAndGradient(p, g);
}

double Template2D::valueAndGradient(const Vec2& p, Vec2& grad) const {
  grad = {0, 0};
  if (s_.empty() || !box_.contains(p)) return 0;
  // 6. Bounded Wyvill field of the contour inset by t0 R.
  Vec2 gs;
  double s = signedDistanceAndGradient(p, gs);
  double t = (s + t0() * radius_) / radius_;
  if (t >= 1) return 0;
  if (t <= 0) return 1;
  double q = 1 - t * t;
  grad = gs * (-6 * t * q * q / radius_);
  return q * q * q;
}

double Template2D::value(const Vec2& p) const {
  Vec2 g;
  return valueAndGradient(p, g);
}

Vec2 Template2D::gradient(const Vec2& p) const {
  Vec2 g;
  valueAndGradient(p, g);
  return g;
}

}  // namespace blot::blobtree
