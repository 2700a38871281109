// Relief height fields: the Poisson problem of RegionSketch (Liu, Hou, Hao & Qin) on the boundary's
// template grid. See blot/blobtree/relief.h for the model and the conventions.
#include "blot/blobtree/relief.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <map>
#include <string>

#include "blot/blobtree/curve2d.h"
#include "blot/blobtree/error.h"
#include "blot/blobtree/poisson2d.h"
#include "blot/blobtree/relief_detail.h"
#include "derived.h"
#include "grid_interp.h"
#include "sketch_primitive.h"

namespace blot::blobtree {

namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

using detail::ReliefDomain;

// The boundary's template (the node's, from its derived data) and a new factorisation of the
// Laplacian on its inside nodes.
std::shared_ptr<const ReliefDomain> buildDomain(const Node& n) {
  detail::derivedCounters().factorisations++;
  auto t0 = Clock::now();
  auto tpl = detail::sketchTemplate(n);
  const double tms = msSince(t0);
  t0 = Clock::now();
  // Ω = {s < 0} on the template's nodes; the boundary sits where s crosses zero.
  PoissonGrid grid(tpl->nx(), tpl->ny(), tpl->cellSize(), tpl->nodeValues());
  return std::make_shared<const ReliefDomain>(ReliefDomain{tpl, std::move(grid), tms, msSince(t0)});
}

// The node's factorisation: kept in its derived data (built there on first use) unless a
// fresh one is asked for. `reused` says whether it was there already.
std::shared_ptr<const ReliefDomain> domainOf(const Node& n, bool fresh, bool& reused) {
  reused = false;
  if (!fresh)
    if (const detail::ShapeSlot* slot = detail::shapeSlot(n)) {
      bool built = false;
      auto d = slot->domain.get([&] { return buildDomain(n); }, &built);
      reused = !built;
      return d;
    }
  return buildDomain(n);
}

// A detail that cannot be used: the error names its list's key.
NodeError detailError(const char* list, const std::string& message) { return NodeError(message, list); }

// Distance from p to a polyline (closed: also the segment from the last point to the first).
double polylineDistance(const std::vector<Vec2>& pts, bool closed, const Vec2& p) {
  double best = INFINITY;
  const std::size_t m = closed ? pts.size() : pts.size() - 1;
  for (std::size_t i = 0; i < m; ++i) {
    const Vec2 a = pts[i], b = pts[(i + 1) % pts.size()], ab = b - a;
    const double L2 = dot(ab, ab);
    const double t = L2 > 0 ? std::clamp(dot(p - a, ab) / L2, 0.0, 1.0) : 0.0;
    best = std::min(best, length(p - (a + ab * t)));
  }
  return best;
}

// The point of an open polyline nearest to a node: its distance, its arc length from the
// first point, and whether it is one of the two end points (the node lies beyond an end).
struct LineFoot {
  double distance = INFINITY, arc = 0;
  bool atEnd = false;
};

Box2 boxOf(const std::vector<Vec2>& pts) {
  Box2 b;
  for (const auto& q : pts) b.extend(q);
  return b;
}

}  // namespace

struct ReliefBuilder {
  static std::shared_ptr<const ReliefSurface> build(const Node& n, bool fresh) {
    detail::derivedCounters().surfaces++;
    bool reused = false;
    auto dom = domainOf(n, fresh, reused);
    const Template2D& tpl = *dom->tpl;
    const int nx = tpl.nx(), ny = tpl.ny();
    const std::size_t N = std::size_t(nx) * std::size_t(ny);
    const double h = tpl.cellSize();
    const Box2 gb = tpl.gridBox();
    const std::vector<double>& s = tpl.nodeValues();
    auto pos = [&](std::size_t k) {
      return Vec2{gb.lo.x + double(k % std::size_t(nx)) * h, gb.lo.y + double(k / std::size_t(nx)) * h};
    };
    // The nodes whose grid position falls in a box (clamped), visited in order.
    auto forBox = [&](const Box2& b, auto&& fn) {
      const int i0 = std::max(0, int(std::floor((b.lo.x - gb.lo.x) / h))), i1 = std::min(nx - 1, int(std::ceil((b.hi.x - gb.lo.x) / h)));
      const int j0 = std::max(0, int(std::floor((b.lo.y - gb.lo.y) / h))), j1 = std::min(ny - 1, int(std::ceil((b.hi.y - gb.lo.y) / h)));
      for (int j = j0; j <= j1; ++j)
        for (int i = i0; i <= i1; ++i) fn(std::size_t(j) * std::size_t(nx) + std::size_t(i));
    };

    auto out = std::make_shared<ReliefSurface>();
    ReliefSurface& r = *out;
    r.tpl_ = dom->tpl;
    r.stats_.template_ms = dom->template_ms;
    r.stats_.factor_ms = dom->factor_ms;
    r.stats_.unknowns = dom->grid.unknowns();
    r.stats_.factor_reused = reused;
    r.stats_.nx = nx, r.stats_.ny = ny;
    const double S = reliefSize(n);
    r.size_ = S;

    // 1. The right-hand side f (in units of S; see relief.h), inside Ω only.
    auto t0 = Clock::now();
    std::vector<double> f(N, 0.0);
    std::size_t regionNodes = 0;
    for (std::size_t k = 0; k < N; ++k)
      if (s[k] < 0) f[k] = n.laplacian, ++regionNodes;
    // Whether a detail's points all lie outside the region (it would silently do nothing).
    auto outsideRegion = [&](const std::vector<Vec2>& pts) {
      for (const Vec2& p : pts)
        if (tpl.signedDistance(p) < 0) return false;
      return true;
    };
    auto outsideError = [](const char* list, const std::string& what, const char* inside) {
      return detailError(list, what + " lies outside the relief's region (no grid node of the region is " + inside +
                                   " it); draw it inside the region");
    };
    // Bump contours must be simple: a self-crossing one has no consistent inside.
    try {
      for (std::size_t bi = 0; bi < n.soft_bumps.size(); ++bi)
        detail::checkContours({n.soft_bumps[bi].points}, "soft_bumps[" + std::to_string(bi) + "].curve");
    } catch (const Error& e) {
      throw detailError("soft_bumps", e.message());
    }
    try {
      for (std::size_t bi = 0; bi < n.hard_bumps.size(); ++bi)
        detail::checkContours({n.hard_bumps[bi].points}, "hard_bumps[" + std::to_string(bi) + "].curve");
    } catch (const Error& e) {
      throw detailError("hard_bumps", e.message());
    }
    // Soft bump regions: their own f inside their contour (later ones over earlier ones). A
    // bump with no node of the region inside it would silently do nothing: an error.
    for (std::size_t bi = 0; bi < n.soft_bumps.size(); ++bi) {
      const ReliefFeature& b = n.soft_bumps[bi];
      std::size_t hit = 0;
      forBox(boxOf(b.points), [&](std::size_t k) {
        if (s[k] < 0 && pointInPolygon(pos(k), b.points)) f[k] = b.value, ++hit;
      });
      const std::string what = "soft_bumps[" + std::to_string(bi) + "].curve";
      if (hit == 0 && outsideRegion(b.points)) throw outsideError("soft_bumps", what, "inside");
      if (hit == 0)
        throw detailError("soft_bumps", what + " encloses no grid node of the region; draw it larger or raise grid");
    }
    // Hard bump regions: q in the inner part Ω2, and in the rim band Ω1 (the nodes within
    // `band` of the contour, at least a cell) the constant that makes the sum over the
    // region's nodes zero: f1 |Ω1| + f2 |Ω2| = 0 on the grid, so the bump's Laplacian has no
    // net charge and the surface outside it stays where it was.
    for (std::size_t bi = 0; bi < n.hard_bumps.size(); ++bi) {
      const ReliefFeature& b = n.hard_bumps[bi];
      const double band = std::max(b.width * S, h);
      std::vector<std::size_t> rim, inner;
      forBox(boxOf(b.points), [&](std::size_t k) {
        const Vec2 p = pos(k);
        if (s[k] >= 0 || !pointInPolygon(p, b.points)) return;
        (polylineDistance(b.points, true, p) <= band ? rim : inner).push_back(k);
      });
      if (rim.empty() && inner.empty() && outsideRegion(b.points))
        throw outsideError("hard_bumps", "hard_bumps[" + std::to_string(bi) + "].curve", "inside");
      if (rim.size() + inner.size() == regionNodes)
        throw detailError("hard_bumps", "hard_bumps[" + std::to_string(bi) +
                    "].curve is larger than the relief's region (it encloses all of it); a hard bump must lie inside "
                    "the region, with room for its rim band");
      if (rim.empty() || inner.empty())
        throw detailError("hard_bumps", "hard_bumps[" + std::to_string(bi) + "].curve encloses " + std::to_string(inner.size()) +
                    " grid nodes inside its rim band in the region; draw it larger (inside the region) or raise grid");
      const double f2 = b.value, f1 = -f2 * double(inner.size()) / double(rim.size());
      for (std::size_t k : inner) f[k] += f2;
      for (std::size_t k : rim) f[k] += f1;
    }
    // Feature lines: p per unit length on the line (a band w of 1.5 cells), the opposite on the nodes at
    // distance gamma on both sides (the paper's -0.5 f on the ROI boundary). The balance is
    // made exact per stretch of the line (bins about gamma long, by the arc length of each
    // node's nearest line point), so every cross-section has zero net Laplacian: across the
    // line the solution is then a tent of slope change p and height p gamma / 2 that ends at
    // distance gamma (a crease: a ridge for p > 0, a valley for p < 0), and the surface
    // beyond is left alone. Nodes beyond the line's ends (nearest point an end point) are not
    // in the ring, so the crease simply ends.
    std::vector<LineFoot> feet(n.feature_lines.empty() ? 0 : N);
    for (const auto& l : n.feature_lines) {
      const double w = 1.5 * h, gamma = std::max(l.width * S, 2 * h);
      double total = 0;
      for (std::size_t i = 0; i + 1 < l.points.size(); ++i) total += length(l.points[i + 1] - l.points[i]);
      const std::size_t bins = std::max<std::size_t>(1, std::size_t(std::lround(total / gamma)));
      // The bins that hold nodes only (a line running far outside the grid has many bins and
      // few nodes).
      std::map<std::size_t, std::vector<std::size_t>> on, ring;
      // Each node's nearest line point, stamped segment by segment over the nodes within
      // reach of that segment (so a long line costs its area, not nodes x segments); ties go
      // to the earlier segment.
      std::vector<std::size_t> touched;
      double arc = 0;
      const double reachL = gamma + w;
      for (std::size_t i = 0; i + 1 < l.points.size(); ++i) {
        const Vec2 a = l.points[i], ab = l.points[i + 1] - a;
        const double L2 = dot(ab, ab), L = std::sqrt(L2);
        Box2 sb = boxOf({a, l.points[i + 1]});
        sb.lo = sb.lo - Vec2{reachL, reachL}, sb.hi = sb.hi + Vec2{reachL, reachL};
        forBox(sb, [&](std::size_t k) {
          if (s[k] >= 0) return;
          const Vec2 p = pos(k);
          const double t = L2 > 0 ? std::clamp(dot(p - a, ab) / L2, 0.0, 1.0) : 0.0;
          const double d = length(p - (a + ab * t));
          if (!(d < feet[k].distance)) return;
          if (!std::isfinite(feet[k].distance)) touched.push_back(k);
          feet[k] = {d, arc + t * L, (i == 0 && t <= 0) || (i + 2 == l.points.size() && t >= 1)};
        });
        arc += L;
      }
      std::sort(touched.begin(), touched.end());
      for (std::size_t k : touched) {
        const LineFoot foot = feet[k];
        feet[k] = LineFoot{};
        const std::size_t bin = std::min(bins - 1, std::size_t(foot.arc / std::max(total, 1e-300) * double(bins)));
        if (foot.distance <= 0.5 * w) on[bin].push_back(k);
        else if (!foot.atEnd && std::abs(foot.distance - gamma) <= 0.5 * w) ring[bin].push_back(k);
      }
      std::size_t onRegion = 0;
      for (const auto& o : on) onRegion += o.second.size();
      if (onRegion == 0 && outsideRegion(l.points))
        throw outsideError("feature_lines", "feature_lines[" + std::to_string(std::size_t(&l - n.feature_lines.data())) + "]", "on");
      for (auto& [i, onBin] : on) {
        auto rb = ring.find(i);
        if (onBin.empty() || rb == ring.end() || rb->second.empty()) continue;  // this stretch lies outside the region
        const std::vector<std::size_t>& ringBin = rb->second;
        // The line's Laplacian integrates to p per unit length across it, whatever the
        // number of grid rows the band happens to hold: p L_bin over the bin's on-line nodes
        // (each h² of area), in units of S.
        const double fon = l.value * (total / double(bins)) / (double(onBin.size()) * h * h) * S;
        const double fring = -fon * double(onBin.size()) / double(ringBin.size());
        for (std::size_t k : onBin) f[k] += fon;
        for (std::size_t k : ringBin) f[k] += fring;
      }
    }
    // 2. Boundary heights g (world units): 0, or a refine profile h(u), u along its axis,
    // for the boundary nodes whose u it spans (later refines over earlier ones).
    std::vector<double> g(N, 0.0);
    for (const auto& rf : n.refine) {
      const Vec2 ax = rf.axis / length(rf.axis);
      std::vector<Vec2> prof = rf.points;  // (u, h), monotonic in u (validated)
      if (prof.front().x > prof.back().x) std::reverse(prof.begin(), prof.end());
      const double margin = 3 * h;
      for (std::size_t k = 0; k < N; ++k) {
        if (s[k] < 0) continue;
        // A selection curve (RegionSketch's purple curve, Liu et al., Fig. 5) restricts it to
        // the boundary inside it.
        if (!rf.select.empty() && !pointInPolygon(pos(k), rf.select)) continue;
        // The ends hold their heights a little beyond the profile (the Dirichlet nodes lie
        // up to a cell outside the boundary the person drew the profile to).
        const double u = dot(pos(k), ax);
        if (u < prof.front().x - margin || u > prof.back().x + margin) continue;
        if (u <= prof.front().x) { g[k] = prof.front().y; continue; }
        if (u >= prof.back().x) { g[k] = prof.back().y; continue; }
        auto it = std::lower_bound(prof.begin(), prof.end(), u, [](const Vec2& a, double x) { return a.x < x; });
        if (it == prof.begin()) { g[k] = it->y; continue; }
        const Vec2 a = *(it - 1), c = *it;
        g[k] = a.y + (c.y - a.y) * (u - a.x) / (c.x - a.x);
      }
    }
    // 2b. Align curves' boundary heights (after the refines): each boundary node within three
    // cells of an entry's polyline (and inside its selection curve, if any) takes the height
    // at its nearest polyline point, interpolated along the segment. The solve then carries
    // the change into Ω harmonically: φ is linear in g, so the details' own shapes (the part of
    // φ their f makes) are kept, and the surface bends smoothly to meet its new edge (the
    // effect of RegionSketch's shape-keeping Laplacian deformation, Liu et al. Eq. 3, on the
    // height field).
    for (const auto& al : n.align) {
      const double reach = 3 * h;
      Box2 ab = boxOf(al.points);
      ab.lo = ab.lo - Vec2{reach, reach}, ab.hi = ab.hi + Vec2{reach, reach};
      forBox(ab, [&](std::size_t k) {
        if (s[k] < 0) return;
        const Vec2 p = pos(k);
        if (!al.select.empty() && !pointInPolygon(p, al.select)) return;
        double best = reach, hv = 0;
        bool found = false;
        for (std::size_t i = 0; i + 1 < al.points.size(); ++i) {
          const Vec2 a = al.points[i], ab2 = al.points[i + 1] - a;
          const double L2 = dot(ab2, ab2);
          const double t = L2 > 0 ? std::clamp(dot(p - a, ab2) / L2, 0.0, 1.0) : 0.0;
          const double d = length(p - (a + ab2 * t));
          if (d <= best) best = d, hv = al.heights[i] + (al.heights[i + 1] - al.heights[i]) * t, found = true;
        }
        if (found) g[k] = hv;
      });
    }
    r.stats_.rhs_ms = msSince(t0);

    // 3. Solve -Δφ = f / S in world units (the grid's Δ_h φ = -f / S).
    t0 = Clock::now();
    std::vector<double> rhs(N);
    for (std::size_t k = 0; k < N; ++k) rhs[k] = -f[k] / S;
    std::vector<double> phi = dom->grid.solve(rhs, g);
    // 4. Continue φ beyond Ω so the shell meets its wall smoothly: the nodes next to Ω take
    // the ghost value of the boundary stencil, φ_P + (g - φ_P) / θ (θ at least 1/4, so a
    // boundary that almost touches a node does not amplify rounding); the farther nodes the
    // mean of their already-set neighbours, layer by layer (a constant extension).
    std::vector<char> known(N, 0);
    for (std::size_t k = 0; k < N; ++k) known[k] = s[k] < 0;
    std::vector<double> acc(N, 0.0);
    std::vector<int> cnt(N, 0);
    const long off[4] = {1, -1, nx, -nx};
    auto neighbour = [&](std::size_t k, int d, std::size_t& w) {
      const long i = long(k % std::size_t(nx)), j = long(k / std::size_t(nx));
      if ((d == 0 && i + 1 >= nx) || (d == 1 && i == 0) || (d == 2 && j + 1 >= ny) || (d == 3 && j == 0)) return false;
      w = std::size_t(long(k) + off[d]);
      return true;
    };
    std::vector<std::size_t> layer;
    std::vector<char> ghost(N, 0);
    for (std::size_t k = 0; k < N; ++k) {
      if (!known[k]) continue;
      for (int d = 0; d < 4; ++d) {
        std::size_t w;
        if (!neighbour(k, d, w) || known[w]) continue;
        const double theta = std::max(0.25, s[k] / (s[k] - s[w]));
        if (cnt[w] == 0) layer.push_back(w);
        acc[w] += phi[k] + (g[w] - phi[k]) / theta, cnt[w]++, ghost[w] = 1;
      }
    }
    while (!layer.empty()) {
      for (std::size_t w : layer) phi[w] = acc[w] / cnt[w], known[w] = 1;
      std::vector<std::size_t> next;
      for (std::size_t w : layer)
        for (int d = 0; d < 4; ++d) {
          std::size_t v;
          if (!neighbour(w, d, v) || known[v]) continue;
          if (cnt[v] == 0) next.push_back(v);
          acc[v] += phi[w], cnt[v]++;
        }
      layer.swap(next);
    }
    // 4b. Smooth the continuation where the field reads it (the support band just outside
    // the wall): Jacobi sweeps of the Laplacian with Ω and the ghost layer held fixed take out
    // the kinks where extension fronts from different sides meet.
    const double reach = (1 - kernelIsoRadius(n.kernel)) * n.radius + 3 * h;
    std::vector<std::size_t> band;
    for (std::size_t k = 0; k < N; ++k)
      if (s[k] >= 0 && s[k] < reach && !ghost[k]) band.push_back(k);
    std::vector<double> next(band.size());
    for (int it = 0; it < 30; ++it) {
      for (std::size_t b = 0; b < band.size(); ++b) {
        double sum = 0;
        int m = 0;
        for (int d = 0; d < 4; ++d) {
          std::size_t w;
          if (neighbour(band[b], d, w)) sum += phi[w], ++m;
        }
        next[b] = sum / m;
      }
      for (std::size_t b = 0; b < band.size(); ++b) phi[band[b]] = next[b];
    }
    r.stats_.solve_ms = msSince(t0);

    // 5. Range, slope and curvature bounds from the nodes (finite differences), with room for
    // the Catmull-Rom overshoot between nodes (a quarter for slopes, a half for curvature).
    // Only where the field reads φ: Ω and the band within reach of the wall.
    r.lo_ = INFINITY, r.hi_ = -INFINITY;
    for (std::size_t k = 0; k < N; ++k)
      if (s[k] < reach) r.lo_ = std::min(r.lo_, phi[k]), r.hi_ = std::max(r.hi_, phi[k]);
    double slope = 0, curv = 0;
    for (int j = 1; j + 1 < ny; ++j)
      for (int i = 1; i + 1 < nx; ++i) {
        const std::size_t k = std::size_t(j) * std::size_t(nx) + std::size_t(i);
        if (s[k] >= reach + 2 * h) continue;
        const double gx = std::max(std::abs(phi[k + 1] - phi[k]), std::abs(phi[k] - phi[k - 1])) / h;
        const double gy = std::max(std::abs(phi[k + std::size_t(nx)] - phi[k]), std::abs(phi[k] - phi[k - std::size_t(nx)])) / h;
        const double hxx = (phi[k + 1] - 2 * phi[k] + phi[k - 1]) / (h * h);
        const double hyy = (phi[k + std::size_t(nx)] - 2 * phi[k] + phi[k - std::size_t(nx)]) / (h * h);
        const double hxy = (phi[k + 1 + std::size_t(nx)] - phi[k + 1 - std::size_t(nx)] - phi[k - 1 + std::size_t(nx)] +
                            phi[k - 1 - std::size_t(nx)]) / (4 * h * h);
        slope = std::max(slope, std::hypot(gx, gy));
        curv = std::max(curv, std::abs(hxx) + std::abs(hyy) + 2 * std::abs(hxy));
      }
    // The Catmull-Rom slope is a combination of the node differences around it with total
    // weight at most 1.25 (tested against sampled gradients in test_relief.cpp).
    r.slope_ = 1.25 * slope;
    r.curv_ = 1.5 * curv;
    r.phi_ = std::move(phi);
    r.f_ = std::move(f);
    for (double v : r.phi_)
      if (!std::isfinite(v)) throw Error("the relief's height field is not finite (check its parameters)");
    return out;
  }
};

std::shared_ptr<const ReliefSurface> ReliefSurface::of(const Node& n) {
  // Solved once per revision of the node's detail and kept in its derived data; a node without
  // derived data for its current parameters gets its own.
  if (const detail::SurfaceSlot* slot = detail::surfaceSlot(n))
    return slot->surface.get([&] { return ReliefBuilder::build(n, false); });
  return ReliefBuilder::build(n, false);
}

std::shared_ptr<const ReliefSurface> ReliefSurface::build(const Node& n, bool fresh_factor) {
  return ReliefBuilder::build(n, fresh_factor);
}

double ReliefSurface::height(const Vec2& p, Vec2* grad, double* hessian) const {
  const Box2& gb = tpl_->gridBox();
  const double c = tpl_->cellSize();
  double v, dx, dy, hh[3];
  const bool in = detail::bicubic2(phi_.data(), tpl_->nx(), tpl_->ny(), (p.x - gb.lo.x) / c, (p.y - gb.lo.y) / c, v, dx,
                                   dy, hh);
  if (grad) *grad = in ? Vec2{dx / c, dy / c} : Vec2{0, 0};
  if (hessian)
    for (int i = 0; i < 3; ++i) hessian[i] = in ? hh[i] / (c * c) : 0;
  return v;
}

}  // namespace blot::blobtree
