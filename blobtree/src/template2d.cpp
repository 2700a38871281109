#include "blot/blobtree/template2d.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>

#include "blot/blobtree/error.h"
#include "blot/blobtree/json.h"
#include "blot/blobtree/isa.h"
#include "grid_interp.h"
#include "isa_dispatch.h"

namespace blot::blobtree {

namespace {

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

// Fine cells per coarse cell of the h lattice, and per distance bucket, along each axis.
constexpr int kCoarse = 8;
constexpr int kBucket = 6;
// A coarse cell away from the curve's samples is searched in full when the smallest |h| at its
// corners is under this many times the steepest slope of h on the coarse lattice around it
// times half the cell diagonal (every point of the cell is that close to a corner): a small
// loop of the zero set could then hide inside it.
constexpr double kSlopeSafety = 2.0;

// The node lattice: node (i, j) at lo + (i, j) * cell, row-major storage.
struct Lattice {
  Vec2 lo;
  double cell = 1;
  int nx = 0, ny = 0;
  Vec2 node(int i, int j) const { return lo + Vec2{i * cell, j * cell}; }
  std::size_t at(int i, int j) const { return static_cast<std::size_t>(j) * nx + i; }
  std::size_t size() const { return static_cast<std::size_t>(nx) * ny; }
};

// A contour segment, with the squared distance from a point computed in one way for both the
// brute-force and the bucketed search (so that they agree to the last bit).
struct Segment {
  Vec2 a, ab;
  double inv_ll = 0;  // 1 / |ab|^2, 0 for a point
};

inline double segmentDistance2(double px, double py, double ax, double ay, double abx, double aby,
                               double inv_ll) {
  const double apx = px - ax, apy = py - ay;
  double u = (apx * abx + apy * aby) * inv_ll;
  u = u < 0 ? 0 : (u > 1 ? 1 : u);
  const double dx = apx - abx * u, dy = apy - aby * u;
  return dx * dx + dy * dy;
}

inline double segmentDistance2(const Vec2& p, const Segment& s) {
  return segmentDistance2(p.x, p.y, s.a.x, s.a.y, s.ab.x, s.ab.y, s.inv_ll);
}

// Sample the variational function (or its mirror union) at the nodes; see step 1 of build().
std::vector<double> sampleVariational(const VariationalCurve& curve, const Lattice& g,
                                      bool mirror, bool exhaustive) {
  const int nx = g.nx, ny = g.ny;
  std::vector<double> h(g.size(), 0.0);
  // have[n]: node n is evaluated (or queued). With mirror_x only nodes with i >= nx - 1 - i
  // are evaluated; the mirror node (exactly -x, as the lattice is symmetric) is a copy.
  std::vector<char> have(g.size(), 0);
  auto hAt = [&](const Vec2& p) {
    double v = curve.value(p);
    return mirror ? std::max(v, curve.value({-p.x, p.y})) : v;
  };
  std::vector<std::size_t> queue;
  auto want = [&](int i, int j) {
    if (mirror) i = std::max(i, nx - 1 - i);
    std::size_t n = g.at(i, j);
    if (!have[n]) {
      have[n] = 1;
      queue.push_back(n);
    }
  };
  // Evaluate the queued nodes in parallel (each node is independent), then copy mirrors.
  auto evaluateQueue = [&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, queue.size(), 32),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t q = r.begin(); q < r.end(); ++q) {
                          std::size_t n = queue[q];
                          int j = static_cast<int>(n / static_cast<std::size_t>(nx));
                          int i = static_cast<int>(n % static_cast<std::size_t>(nx));
                          h[n] = hAt(g.node(i, j));
                        }
                      });
    if (mirror)
      for (std::size_t n : queue) {
        int j = static_cast<int>(n / static_cast<std::size_t>(nx));
        int i = static_cast<int>(n % static_cast<std::size_t>(nx));
        h[g.at(nx - 1 - i, j)] = h[n];
        have[g.at(nx - 1 - i, j)] = 1;
      }
    queue.clear();
  };

  if (exhaustive) {
    // The reference: every node.
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) want(i, j);
    evaluateQueue();
    return h;
  }

  // 1a. The coarse lattice: every kCoarse-th node and the last one along each axis, so that
  // coarse cell (a, b) spans nodes ci(a)..ci(a + 1) by cj(b)..cj(b + 1).
  const int kx = (nx - 1 + kCoarse - 1) / kCoarse, ky = (ny - 1 + kCoarse - 1) / kCoarse;
  auto ci = [&](int a) { return std::min(a * kCoarse, nx - 1); };
  auto cj = [&](int b) { return std::min(b * kCoarse, ny - 1); };
  for (int b = 0; b <= ky; ++b)
    for (int a = 0; a <= kx; ++a) want(ci(a), cj(b));
  evaluateQueue();
  auto hc = [&](int a, int b) { return h[g.at(ci(a), cj(b))]; };

  // Fine cells (i, j), corners (i, j)..(i + 1, j + 1), that will be traced: seen[] marks the
  // ones already listed.
  const int cx = nx - 1, cy = ny - 1;
  std::vector<char> seen(static_cast<std::size_t>(cx) * cy, 0);
  std::vector<int> wave;
  auto seed = [&](int i, int j) {
    if (i < 0 || j < 0 || i >= cx || j >= cy) return;
    std::size_t c = static_cast<std::size_t>(j) * cx + i;
    if (!seen[c]) {
      seen[c] = 1;
      wave.push_back(static_cast<int>(c));
    }
  };
  auto seedBlock = [&](int i0, int j0, int i1, int j1) {
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) seed(i, j);
  };

  // 1b. Seeds on the polyline through the curve's samples (and its mirror): h = 0 at each
  // sample, so every piece of the zero set through them is cut by some of these cells. Each
  // point along the polyline (steps of half a cell) seeds its cell.
  std::vector<char> near(static_cast<std::size_t>(kx) * ky, 0);  // coarse cells seeded so
  const double step = 0.5 * g.cell;
  auto seedPoint = [&](const Vec2& p) {
    const double fi = std::floor((p.x - g.lo.x) / g.cell), fj = std::floor((p.y - g.lo.y) / g.cell);
    const int i = static_cast<int>(std::clamp(fi, 0.0, cx - 1.0));
    const int j = static_cast<int>(std::clamp(fj, 0.0, cy - 1.0));
    seed(i, j);
    near[static_cast<std::size_t>(std::min(j / kCoarse, ky - 1)) * kx +
         std::min(i / kCoarse, kx - 1)] = 1;
  };
  for (const auto& poly : curve.contours())
    for (std::size_t k = 0; k < poly.size(); ++k) {
      const Vec2 p = poly[k], q = poly[(k + 1) % poly.size()];
      const int n = 1 + static_cast<int>(std::ceil(length(q - p) / step));
      for (int s = 0; s < n; ++s) {
        const Vec2 x = p + (q - p) * (static_cast<double>(s) / n);
        seedPoint(x);
        if (mirror) seedPoint({-x.x, x.y});
      }
    }

  // 1c. Seeds where the zero set crosses a coarse edge (ends in different states; inside is
  // h > 0): bisect the edge down to one fine edge that crosses, and seed the cells on both
  // sides of it. This finds pieces of the zero set away from the samples (spurious loops of
  // the variational function) that reach a coarse edge.
  auto inside = [](double v) { return v > 0; };
  struct Span {
    int i0, j0, i1, j1;  // fine nodes at the ends, one of the axes constant
  };
  std::vector<Span> spans;
  for (int b = 0; b <= ky; ++b)
    for (int a = 0; a <= kx; ++a) {
      if (a < kx && inside(hc(a, b)) != inside(hc(a + 1, b)))
        spans.push_back({ci(a), cj(b), ci(a + 1), cj(b)});
      if (b < ky && inside(hc(a, b)) != inside(hc(a, b + 1)))
        spans.push_back({ci(a), cj(b), ci(a), cj(b + 1)});
    }
  while (!spans.empty()) {
    for (const Span& e : spans)
      if (e.i1 - e.i0 + e.j1 - e.j0 > 1) want((e.i0 + e.i1) / 2, (e.j0 + e.j1) / 2);
    evaluateQueue();
    std::size_t kept = 0;
    for (const Span& e : spans) {
      if (e.i1 - e.i0 + e.j1 - e.j0 == 1) {
        // One fine edge: seed the cells on both sides.
        if (e.j0 == e.j1) seed(e.i0, e.j0 - 1), seed(e.i0, e.j0);
        else seed(e.i0 - 1, e.j0), seed(e.i0, e.j0);
        continue;
      }
      const int im = (e.i0 + e.i1) / 2, jm = (e.j0 + e.j1) / 2;
      const bool left = inside(h[g.at(e.i0, e.j0)]) != inside(h[g.at(im, jm)]);
      spans[kept++] = left ? Span{e.i0, e.j0, im, jm} : Span{im, jm, e.i1, e.j1};
    }
    spans.resize(kept);
  }

  // 1d. Whole coarse cells away from the samples whose corners share a state but whose
  // smallest |h| is under kSlopeSafety x (the steepest coarse slope around) x half the
  // diagonal: a loop of the zero set small enough to miss every coarse edge could hide there.
  for (int b = 0; b < ky; ++b)
    for (int a = 0; a < kx; ++a) {
      bool by_samples = false;
      double slope = 0;
      for (int bb = std::max(b - 1, 0); bb <= std::min(b + 1, ky - 1); ++bb)
        for (int aa = std::max(a - 1, 0); aa <= std::min(a + 1, kx - 1); ++aa) {
          by_samples = by_samples || near[static_cast<std::size_t>(bb) * kx + aa];
          const double wx = (ci(aa + 1) - ci(aa)) * g.cell, wy = (cj(bb + 1) - cj(bb)) * g.cell;
          slope = std::max({slope, std::abs(hc(aa + 1, bb) - hc(aa, bb)) / wx,
                            std::abs(hc(aa, bb + 1) - hc(aa, bb)) / wy,
                            std::abs(hc(aa + 1, bb + 1) - hc(aa + 1, bb)) / wy,
                            std::abs(hc(aa + 1, bb + 1) - hc(aa, bb + 1)) / wx});
        }
      if (by_samples) continue;  // the traced contour covers it
      const double v[4] = {hc(a, b), hc(a + 1, b), hc(a + 1, b + 1), hc(a, b + 1)};
      double smallest = std::numeric_limits<double>::infinity();
      bool any_in = false, any_out = false;
      for (double x : v) {
        smallest = std::min(smallest, std::abs(x));
        (inside(x) ? any_in : any_out) = true;
      }
      if (any_in && any_out) continue;  // seeded by 1c
      const double diag = g.cell * std::hypot(ci(a + 1) - ci(a), cj(b + 1) - cj(b));
      if (smallest <= kSlopeSafety * slope * 0.5 * diag)
        seedBlock(ci(a), cj(b), ci(a + 1) - 1, cj(b + 1) - 1);
    }

  // 1e. Trace: evaluate the corners of every listed cell; a cell whose corners differ is one
  // that marching squares will cut, and so is the neighbour across each of its edges whose
  // ends differ (the contour goes on through that edge), so list it too. Repeat until no
  // cell is added: every piece of the contour through a seeded cell is then fully evaluated.
  std::vector<int> next_wave;
  auto trace = [&] {
    while (!wave.empty()) {
      for (int c : wave) {
        const int i = c % cx, j = c / cx;
        want(i, j), want(i + 1, j), want(i, j + 1), want(i + 1, j + 1);
      }
      evaluateQueue();
      next_wave.clear();
      std::swap(wave, next_wave);  // wave is empty for seed(); next_wave holds this one
      for (int c : next_wave) {
        const int i = c % cx, j = c / cx;
        const bool s00 = inside(h[g.at(i, j)]), s10 = inside(h[g.at(i + 1, j)]);
        const bool s01 = inside(h[g.at(i, j + 1)]), s11 = inside(h[g.at(i + 1, j + 1)]);
        if (s00 != s10) seed(i, j - 1);  // bottom edge
        if (s01 != s11) seed(i, j + 1);  // top edge
        if (s00 != s01) seed(i - 1, j);  // left edge
        if (s10 != s11) seed(i + 1, j);  // right edge
      }
    }
  };
  for (;;) {
    trace();
    // 1f. Every node not evaluated belongs to no cell that marching squares cuts (if each
    // piece of the contour was seeded and so traced whole), so every edge at it has both
    // ends in one state: copy the state from the left neighbour (or the one below at the
    // start of a row; node (0, 0) is a coarse node). Only the sign of these values is used.
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        if (!have[g.at(i, j)]) h[g.at(i, j)] = i > 0 ? h[g.at(i - 1, j)] : h[g.at(i, j - 1)];
    // 1g. Check: a cell whose corners differ but are not all evaluated means that a copied
    // state crossed a piece of the zero set that no seed reached (a small loop with an
    // evaluated node inside it). Seed those cells, trace on and fill again, so that the
    // copies never make a contour of their own; each round evaluates new nodes, so it ends.
    for (int j = 0; j < cy; ++j)
      for (int i = 0; i < cx; ++i) {
        const std::size_t n00 = g.at(i, j), n10 = n00 + 1, n01 = n00 + nx, n11 = n01 + 1;
        if (have[n00] && have[n10] && have[n01] && have[n11]) continue;
        const bool s = inside(h[n00]);
        if (inside(h[n10]) != s || inside(h[n01]) != s || inside(h[n11]) != s) seed(i, j);
      }
    if (wave.empty()) break;
  }
  return h;
}

// The innermost loop of step 3b: the squared distance from each of n nodes to each candidate
// segment, the least kept in best; built per instruction set (isa_dispatch.h).
struct NearestOfCandidates {
  static void run(const double* __restrict px, const double* __restrict py, int n, const Segment* segs,
                  const int* cand, std::size_t nc, double* __restrict best) {
    for (std::size_t c = 0; c < nc; ++c) {
      const Segment& s = segs[static_cast<std::size_t>(cand[c])];
      const double ax = s.a.x, ay = s.a.y, abx = s.ab.x, aby = s.ab.y, il = s.inv_ll;
      for (int q = 0; q < n; ++q) {
        const double d2 = segmentDistance2(px[q], py[q], ax, ay, abx, aby, il);
        best[q] = d2 < best[q] ? d2 : best[q];
      }
    }
  }
};

// Unsigned distance from every node to the nearest segment, by brute force (the reference)
// or through a bucket grid; see step 3 of build().
std::vector<double> nodeDistances(const Lattice& g, const std::vector<Segment>& segs,
                                  bool exhaustive) {
  std::vector<double> dist(g.size());
  if (exhaustive) {
    tbb::parallel_for(tbb::blocked_range<int>(0, g.ny, 2), [&](const tbb::blocked_range<int>& r) {
      for (int j = r.begin(); j < r.end(); ++j)
        for (int i = 0; i < g.nx; ++i) {
          const Vec2 p = g.node(i, j);
          double best = std::numeric_limits<double>::infinity();
          for (const Segment& s : segs) best = std::min(best, segmentDistance2(p, s));
          dist[g.at(i, j)] = std::sqrt(best);
        }
    });
    return dist;
  }

  // 3a. Buckets of kBucket x kBucket cells; each segment is listed (by index) in every
  // bucket that its bounding box touches (1 to 4: a segment lies within one cell), in
  // compressed rows.
  const double w = kBucket * g.cell;
  const int bx = (g.nx - 1 + kBucket - 1) / kBucket, by = (g.ny - 1 + kBucket - 1) / kBucket;
  auto bucketX = [&](double x) {
    return static_cast<int>(std::clamp(std::floor((x - g.lo.x) / w), 0.0, bx - 1.0));
  };
  auto bucketY = [&](double y) {
    return static_cast<int>(std::clamp(std::floor((y - g.lo.y) / w), 0.0, by - 1.0));
  };
  const std::size_t nb = static_cast<std::size_t>(bx) * by;
  std::vector<Box2> sbox(segs.size());
  for (std::size_t k = 0; k < segs.size(); ++k) {
    sbox[k].extend(segs[k].a);
    sbox[k].extend(segs[k].a + segs[k].ab);
  }
  std::vector<int> start(nb + 1, 0);
  auto forBuckets = [&](std::size_t k, auto&& f) {
    const int x0 = bucketX(sbox[k].lo.x), x1 = bucketX(sbox[k].hi.x);
    const int y0 = bucketY(sbox[k].lo.y), y1 = bucketY(sbox[k].hi.y);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) f(static_cast<std::size_t>(y) * bx + x);
  };
  for (std::size_t k = 0; k < segs.size(); ++k) forBuckets(k, [&](std::size_t b) { ++start[b + 1]; });
  for (std::size_t b = 0; b < nb; ++b) start[b + 1] += start[b];
  std::vector<int> listed(static_cast<std::size_t>(start[nb]));
  {
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (std::size_t k = 0; k < segs.size(); ++k)
      forBuckets(k, [&](std::size_t b) { listed[static_cast<std::size_t>(fill[b]++)] = static_cast<int>(k); });
  }
  // next[y * (bx + 1) + x]: the first non-empty bucket at or after x in row y (bx if none),
  // so that a row scan skips empty runs.
  std::vector<int> next(static_cast<std::size_t>(bx + 1) * by);
  for (int y = 0; y < by; ++y) {
    int* row = &next[static_cast<std::size_t>(y) * (bx + 1)];
    row[bx] = bx;
    for (int x = bx - 1; x >= 0; --x) {
      std::size_t b = static_cast<std::size_t>(y) * bx + x;
      row[x] = start[b + 1] > start[b] ? x : row[x + 1];
    }
  }
  // Visit the non-empty buckets whose box lies within distance r of the box [lo, hi] (which
  // may be a point), rows outward from the box's own; r() is re-read, so it may shrink.
  const double slack = 1e-9 * g.cell;  // rounding allowance: never skip a bucket on a tie
  auto scanBuckets = [&](const Vec2& lo, const Vec2& hi, auto&& r, auto&& visit) {
    auto scanRow = [&](int y) {
      const double y_lo = g.lo.y + y * w, y_hi = y_lo + w;
      const double gy = std::max({0.0, y_lo - hi.y, lo.y - y_hi}) - slack;
      const double gy2 = gy > 0 ? gy * gy : 0.0;
      const double rr = r();
      if (gy2 > rr * rr) return false;  // this row and those beyond it are out of reach
      const double rx = std::sqrt(rr * rr - gy2) + slack;
      const int x1 = bucketX(hi.x + rx);
      const int* row = &next[static_cast<std::size_t>(y) * (bx + 1)];
      for (int x = row[bucketX(lo.x - rx)]; x <= x1; x = row[x + 1]) {
        const double x_lo = g.lo.x + x * w, x_hi = x_lo + w;
        const double gx = std::max({0.0, x_lo - hi.x, lo.x - x_hi}) - slack;
        const double rn = r();
        if ((gx > 0 ? gx * gx : 0.0) + gy2 > rn * rn) continue;
        const std::size_t b = static_cast<std::size_t>(y) * bx + x;
        for (int k = start[b]; k < start[b + 1]; ++k) visit(listed[static_cast<std::size_t>(k)]);
      }
      return true;
    };
    const int y0 = bucketY(0.5 * (lo.y + hi.y));
    for (int y = y0; y < by && scanRow(y); ++y) {
    }
    for (int y = y0 - 1; y >= 0 && scanRow(y); --y) {
    }
  };

  // 3b. For each bucket of nodes (its box B spans its nodes):
  //   - the exact distance d_c from B's centre c, by a disc search: start from the previous
  //     bucket's nearest segment (an upper bound, usually tight) and visit the buckets that
  //     overlap the disc of the best distance so far, which shrinks as segments are found;
  //   - every node p of B has d(p) <= d_c + |p - c| <= U = d_c + (half B's diagonal);
  //   - so p's nearest segment has a bounding box within U of B: gather those candidates
  //     once for the bucket, then test each node against each candidate (a loop over the
  //     nodes with the segment fixed, with selects rather than branches).
  // Every segment that can be nearest for some node is a candidate, so the minimum is exact.
  tbb::parallel_for(tbb::blocked_range<int>(0, by), [&](const tbb::blocked_range<int>& range) {
    std::vector<int> stamp(segs.size(), -1), cand;
    constexpr int kMax = (kBucket + 1) * (kBucket + 1);
    double px[kMax], py[kMax], best[kMax];
    int hint = 0;
    for (int y = range.begin(); y < range.end(); ++y)
      for (int x = 0; x < bx; ++x) {
        const int i0 = x * kBucket, i1 = x + 1 == bx ? g.nx - 1 : i0 + kBucket - 1;
        const int j0 = y * kBucket, j1 = y + 1 == by ? g.ny - 1 : j0 + kBucket - 1;
        const Vec2 lo = g.node(i0, j0), hi = g.node(i1, j1), c = (lo + hi) * 0.5;
        // The centre's distance.
        double dc2 = segmentDistance2(c, segs[static_cast<std::size_t>(hint)]);
        double dc = std::sqrt(dc2);
        scanBuckets(c, c, [&] { return dc; }, [&](int k) {
          const double d2 = segmentDistance2(c, segs[static_cast<std::size_t>(k)]);
          if (d2 < dc2) dc2 = d2, dc = std::sqrt(d2), hint = k;
        });
        // The candidates.
        const double u = dc + 0.5 * length(hi - lo) + slack;
        const int tag = y * bx + x;
        cand.clear();
        scanBuckets(lo, hi, [&] { return u; }, [&](int k) {
          if (stamp[static_cast<std::size_t>(k)] == tag) return;
          stamp[static_cast<std::size_t>(k)] = tag;
          const Box2& sb = sbox[static_cast<std::size_t>(k)];
          const double gx = std::max({0.0, sb.lo.x - hi.x, lo.x - sb.hi.x});
          const double gy = std::max({0.0, sb.lo.y - hi.y, lo.y - sb.hi.y});
          if (gx * gx + gy * gy <= u * u) cand.push_back(k);
        });
        // The nodes against the candidates.
        int n = 0;
        for (int j = j0; j <= j1; ++j)
          for (int i = i0; i <= i1; ++i, ++n) {
            const Vec2 p = g.node(i, j);
            px[n] = p.x, py[n] = p.y, best[n] = std::numeric_limits<double>::infinity();
          }
        detail::runFor<NearestOfCandidates>(activeIsa(), px, py, n, segs.data(), cand.data(), cand.size(), best);
        n = 0;
        for (int j = j0; j <= j1; ++j)
          for (int i = i0; i <= i1; ++i, ++n) dist[g.at(i, j)] = std::sqrt(best[n]);
      }
  });
  return dist;
}

}  // namespace

Template2D Template2D::build(const VariationalCurve& curve, const TemplateOptions& opt) {
  if (curve.empty()) throw Error("cannot build a template from an empty curve");
  auto t_start = std::chrono::steady_clock::now();
  Template2D t;

  // Grid over the curve's bounds plus the support margin (1 - t0) R and a few spare cells,
  // with square cells: h (res - 1) = S + 2 (1 - t0) R + 2 * spare * h. With mirror_x the
  // bounds are those of the union with the mirror image, and the grid is symmetric about
  // x = 0: 2 half + 1 node columns, the middle one on the axis.
  const bool mirror = opt.mirror_x;
  Box2 cb = curve.bounds();
  if (mirror) {
    const double xm = std::max(std::abs(cb.lo.x), std::abs(cb.hi.x));
    cb.lo.x = -xm;
    cb.hi.x = xm;
  }
  const double side = std::max(cb.size().x, cb.size().y);
  t.radius_ = opt.radius > 0 ? opt.radius : 0.15 * side;
  const int res = std::max(opt.resolution, 16);
  const double spare = 4.0 + std::ceil(3.0 * std::max(opt.blur_cells, 0.0)) * 0.5;
  const double reach = (1.0 - t0()) * t.radius_;
  t.cell_ = (side + 2 * reach) / (res - 1 - 2 * spare);
  // The grid spans the curve and the field's reach: a radius far larger than the curve leaves
  // too few cells across the curve to sample its shape (a speck meshed as a ring). Refuse it,
  // with the largest radius this grid would take.
  constexpr double kMinCellsAcross = 4;
  if (!(side >= kMinCellsAcross * t.cell_)) {
    const double maxReach = 0.5 * (side * (res - 1 - 2 * spare) / kMinCellsAcross - side);
    throw Error("the radius " + json::formatNumber(t.radius_) + " is too large for a curve of size " +
                json::formatNumber(side) + ": the " + std::to_string(res) + "-node template would have " +
                json::formatNumber(side / t.cell_) + " cells across the curve (at least 4 are needed); use a radius of at most " +
                json::formatNumber(std::max(0.0, maxReach / (1.0 - t0()))) + ", or a larger grid");
  }
  const double margin = reach + spare * t.cell_;
  t.box_.lo = cb.lo - Vec2{margin, margin};
  t.nx_ = static_cast<int>(std::ceil((cb.size().x + 2 * margin) / t.cell_)) + 1;
  t.ny_ = static_cast<int>(std::ceil((cb.size().y + 2 * margin) / t.cell_)) + 1;
  if (mirror) {
    const int half = static_cast<int>(std::ceil((cb.hi.x + margin) / t.cell_));
    t.nx_ = 2 * half + 1;
    t.box_.lo.x = -half * t.cell_;
  }
  t.box_.hi = t.box_.lo + Vec2{(t.nx_ - 1) * t.cell_, (t.ny_ - 1) * t.cell_};
  const Lattice g{t.box_.lo, t.cell_, t.nx_, t.ny_};
  const int nx = t.nx_, ny = t.ny_;
  auto at = [&g](int i, int j) { return g.at(i, j); };
  auto node = [&g](int i, int j) { return g.node(i, j); };

  // 1. Sample the variational function at the nodes (coarse to fine unless exhaustive).
  const std::vector<double> h = sampleVariational(curve, g, mirror, opt.exhaustive);

  // 2. Marching squares: a crossing point on each edge whose ends differ in sign (inside is
  // h > 0), one or two segments per cell; saddles are split by the cell-centre average.
  // Cells whose corners share a state produce nothing, so only the band cells matter.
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
  std::vector<Segment> seg_xy(segs.size());
  for (std::size_t s = 0; s < segs.size(); ++s) {
    const Vec2 a = cpts[static_cast<std::size_t>(segs[s][0])];
    const Vec2 ab = cpts[static_cast<std::size_t>(segs[s][1])] - a;
    const double ll = dot(ab, ab);
    seg_xy[s] = {a, ab, ll > 0 ? 1.0 / ll : 0.0};
  }
  std::vector<double> dist = nodeDistances(g, seg_xy, opt.exhaustive);
  for (std::size_t n = 0; n < dist.size(); ++n)
    if (h[n] > 0) dist[n] = -dist[n];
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

double Template2D::signedDistanceAndGradient(const Vec2& p, Vec2& grad) const {
  grad = {0, 0};
  if (s_.empty()) return std::numeric_limits<double>::infinity();
  // 5. Catmull-Rom bicubic reconstruction over the 4x4 nodes around p.
  double v, dx, dy;
  if (detail::bicubic(s_.data(), nx_, ny_, (p.x - box_.lo.x) / cell_, (p.y - box_.lo.y) / cell_, v, dx, dy))
    grad = Vec2{dx, dy} / cell_;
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
