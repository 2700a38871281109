#include "patch_primitive.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "blot/blobtree/error.h"
#include "blot/blobtree/json.h"
#include "field_math.h"
#include "relief_primitive.h"

namespace blot::blobtree::detail {

namespace {

constexpr float kNoGuess = std::numeric_limits<float>::quiet_NaN();
// At most this many guess-grid nodes and surface samples: a patch's field costs a few MB.
// (The samples are capped too: each is splatted into about 9^3 grid nodes, so a patch whose
// surface is long beside its shell's reach gets coarser cells, not seconds of building.)
constexpr double kMaxGridNodes = 4e6, kMaxSamplesPerSide = 1500, kMaxSamples = 250000;
// Guess-grid cells along an occupancy cell's side.
constexpr int kOccupancyCells = 4;

// sup |dS/du| and sup |dS/dv| from the net (a B-spline's derivative is the B-spline of the
// control differences, so it stays in their hull).
void speedBounds(const BSplineSurface& s, double& su, double& sv) {
  su = sv = 0;
  for (int r = 0; r < s.rows(); ++r)
    for (int c = 0; c < s.cols(); ++c) {
      if (c + 1 < s.cols()) su = std::max(su, length(s.at(r, c + 1) - s.at(r, c)) / s.spanU());
      if (r + 1 < s.rows()) sv = std::max(sv, length(s.at(r + 1, c) - s.at(r, c)) / s.spanV());
    }
}

}  // namespace

PatchPrimitive::PatchPrimitive(const Node& n) : surf_(BSplineSurface::of(n)), trim_(n.curve), kernel_(n.kernel) {
  R_ = n.radius;
  t0_ = kernelIsoRadius(n.kernel);
  half_ = 0.5 * n.thickness;
  reach_ = half_ + (1 - t0_) * R_;
  margin_ = (1 - t0_) * R_ + 2 * half_;
  // 1. Where the field can be non-zero in (u, v): s < (1 - t0) R, inside the trim region's
  //    box grown by (1 - t0) R and inside the domain.
  const Box2 D = surf_.domain();
  Box2 trimBox;
  for (const auto& c : trim_)
    for (const Vec2& q : c) trimBox.extend(q);
  Box2 P = trimBox.grown((1 - t0_) * R_);
  P.lo = {std::max(P.lo.x, D.lo.x), std::max(P.lo.y, D.lo.y)};
  P.hi = {std::min(P.hi.x, D.hi.x), std::min(P.hi.y, D.hi.y)};
  if (P.empty() || trimBox.empty() || contourSignedDistance(trim_, trimBox.center()) > trimBox.diagonal())
    throw Error("the patch's trim region lies outside its surface's domain [0, " + json::formatNumber(D.hi.x) +
                "] x [0, " + json::formatNumber(D.hi.y) + "]");
  // 2. Bounds: the surface over those spans lies in the box of their control points (the
  //    convex hull property); the shell reaches `reach` beyond it.
  double tu, tv;
  const int i0 = BSplineSurface::spanOf(P.lo.x, surf_.spanU(), surf_.cols() - 3, tu);
  const int i1 = BSplineSurface::spanOf(P.hi.x, surf_.spanU(), surf_.cols() - 3, tu);
  const int j0 = BSplineSurface::spanOf(P.lo.y, surf_.spanV(), surf_.rows() - 3, tv);
  const int j1 = BSplineSurface::spanOf(P.hi.y, surf_.spanV(), surf_.rows() - 3, tv);
  for (int r = j0; r <= j1 + 3; ++r)
    for (int c = i0; c <= i1 + 3; ++c) bounds_.extend(surf_.at(r, c));
  bounds_ = bounds_.grown(reach_);
  // 3. Samples of the surface over P, about a grid cell apart, so that every surface point
  //    there is within `gap` of one.
  const Vec3 ext = bounds_.hi - bounds_.lo;
  double speedU, speedV;
  speedBounds(surf_, speedU, speedV);
  cell_ = std::max(length(ext) / 128, 0.5 * reach_);
  const double area = (P.hi.x - P.lo.x) * speedU * (P.hi.y - P.lo.y) * speedV;  // >= the samples' span, squared
  while ((ext.x / cell_ + 2) * (ext.y / cell_ + 2) * (ext.z / cell_ + 2) > kMaxGridNodes ||
         (area / (cell_ * cell_) + (P.hi.x - P.lo.x) * speedU / cell_ + (P.hi.y - P.lo.y) * speedV / cell_) > kMaxSamples)
    cell_ *= 1.25;
  const int nu = int(std::clamp(std::ceil((P.hi.x - P.lo.x) * speedU / cell_), 1.0, kMaxSamplesPerSide));
  const int nv = int(std::clamp(std::ceil((P.hi.y - P.lo.y) * speedV / cell_), 1.0, kMaxSamplesPerSide));
  const double du = (P.hi.x - P.lo.x) / nu, dv = (P.hi.y - P.lo.y) / nv;
  const double gap = 0.5 * std::hypot(du * speedU, dv * speedV);
  // 4. The guess grid: each node within rho of a sample takes the nearest sample's (u, v).
  //    A point within `reach` of the surface is within rho of a sample from its grid node,
  //    so a node without a guess means the shell does not reach the point. The occupancy
  //    grid, four guess cells to a cell, marks the cells within reach + gap of a sample:
  //    the shell lies in the marked cells.
  const double rho = reach_ + 0.5 * std::sqrt(3.0) * cell_ + gap;
  glo_ = bounds_.lo;
  for (int a = 0; a < 3; ++a) gn_[a] = int(std::ceil(ext[a] / cell_)) + 1;
  for (int a = 0; a < 3; ++a) on_[a] = int(std::ceil(ext[a] / (kOccupancyCells * cell_))) + 1;
  const std::size_t nodes = std::size_t(gn_[0]) * gn_[1] * gn_[2];
  gu_.assign(nodes, kNoGuess);
  gv_.assign(nodes, kNoGuess);
  occupied_.assign(std::size_t(on_[0]) * on_[1] * on_[2], 0);
  std::vector<float> best(nodes, std::numeric_limits<float>::infinity());
  Box3 sampled;
  const int reachCells = int(std::ceil(rho / cell_));
  const double oc = kOccupancyCells * cell_, near = reach_ + gap;
  for (int b = 0; b <= nv; ++b)
    for (int a = 0; a <= nu; ++a) {
      const Vec2 uv{P.lo.x + a * du, P.lo.y + b * dv};
      const Vec3 s = surf_.point(uv);
      sampled.extend(s);
      int c[3], o0[3], o1[3];
      for (int k = 0; k < 3; ++k) {
        c[k] = int(std::lround((s[k] - glo_[k]) / cell_));
        o0[k] = std::clamp(int(std::floor((s[k] - near - glo_[k]) / oc)), 0, on_[k] - 1);
        o1[k] = std::clamp(int(std::floor((s[k] + near - glo_[k]) / oc)), 0, on_[k] - 1);
      }
      for (int z = o0[2]; z <= o1[2]; ++z)
        for (int y = o0[1]; y <= o1[1]; ++y)
          for (int x = o0[0]; x <= o1[0]; ++x) occupied_[(std::size_t(z) * on_[1] + y) * on_[0] + x] = 1;
      for (int z = std::max(0, c[2] - reachCells); z <= std::min(gn_[2] - 1, c[2] + reachCells); ++z)
        for (int y = std::max(0, c[1] - reachCells); y <= std::min(gn_[1] - 1, c[1] + reachCells); ++y)
          for (int x = std::max(0, c[0] - reachCells); x <= std::min(gn_[0] - 1, c[0] + reachCells); ++x) {
            const Vec3 node = glo_ + Vec3{double(x), double(y), double(z)} * cell_;
            const double d2 = dot(node - s, node - s);
            const std::size_t k = (std::size_t(z) * gn_[1] + y) * gn_[0] + x;
            if (d2 <= rho * rho && d2 < best[k]) best[k] = float(d2), gu_[k] = float(uv.x), gv_[k] = float(uv.y);
          }
    }
  // The surface over P lies within `gap` of the samples: their box bounds the shell more
  //    tightly than the control points (whose spans reach past the trim region).
  const Box3 tight = sampled.grown(gap + reach_);
  bounds_ = Box3{cwiseMax(bounds_.lo, tight.lo), cwiseMin(bounds_.hi, tight.hi)};
  // 5. Lipschitz: |grad d| <= sqrt(1 + J^2), with J >= |d(u*, v*)/dp| = |H^-1 [Su Sv]^T|,
  //    H = G - e II (first and second fundamental forms, |e| <= reach): J <= sqrt(lmax(G)) /
  //    (lmin(G) - reach |II|). Taken over a dense sampling of P, with a margin of 25 %.
  double lmaxG = 0, lminG = std::numeric_limits<double>::infinity(), ii = 0;
  const int su = std::max(8, 6 * (i1 - i0 + 1)), sv = std::max(8, 6 * (j1 - j0 + 1));
  for (int b = 0; b <= sv; ++b)
    for (int a = 0; a <= su; ++a) {
      const SurfaceJet j = surf_.jet({P.lo.x + (P.hi.x - P.lo.x) * a / su, P.lo.y + (P.hi.y - P.lo.y) * b / sv});
      const double E = dot(j.du, j.du), F = dot(j.du, j.dv), G = dot(j.dv, j.dv);
      const double tr = 0.5 * (E + G), dis = std::sqrt(std::max(0.0, 0.25 * (E - G) * (E - G) + F * F));
      lmaxG = std::max(lmaxG, tr + dis), lminG = std::min(lminG, tr - dis);
      const Vec3 nn = normalize(cross(j.du, j.dv));
      const double L = dot(nn, j.duu), M = dot(nn, j.duv), N = dot(nn, j.dvv);
      ii = std::max(ii, std::sqrt(L * L + 2 * M * M + N * N));
    }
  if (!(lminG > 0)) throw Error("the patch's surface is degenerate (its tangents are parallel somewhere)");
  const double denom = std::max(lminG - reach_ * ii, 0.05 * lminG);
  const double J = std::sqrt(lmaxG) / denom;
  lipschitz_ = 1.25 * kernelLipschitz(n.kernel) / R_ * std::sqrt(1 + J * J);
}

bool PatchPrimitive::guess(const Vec3& p, Vec2& uv) const {
  int c[3];
  for (int k = 0; k < 3; ++k) {
    const double x = (p[k] - glo_[k]) / cell_;
    if (!(x > -0.5 && x < gn_[k] - 0.5)) return false;
    c[k] = int(std::lround(x));
  }
  const std::size_t k = (std::size_t(c[2]) * gn_[1] + c[1]) * gn_[0] + c[0];
  if (std::isnan(gu_[k])) return false;
  uv = {gu_[k], gv_[k]};
  return true;
}

double PatchPrimitive::trimDistance(const Vec2& uv, Vec2* grad) const {
  Vec2 g;
  double s = contourSignedDistance(trim_, uv, &g);
  // Near the domain's border the region closes as if trimmed there, margin_ inside it.
  const Box2 D = surf_.domain();
  const double toBorder[4] = {uv.x - D.lo.x, D.hi.x - uv.x, uv.y - D.lo.y, D.hi.y - uv.y};
  const Vec2 inward[4] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
  const int k = int(std::min_element(toBorder, toBorder + 4) - toBorder);
  if (margin_ - toBorder[k] > s) s = margin_ - toBorder[k], g = -inward[k];
  if (grad) *grad = g;
  return s;
}

double PatchPrimitive::value(const Vec3& p, Vec3* grad) const {
  if (grad) *grad = Vec3{0, 0, 0};
  Vec2 start;
  if (!bounds_.contains(p) || !guess(p, start)) return 0;
  // 1. The foot of p on the surface, and p's signed distance along the normal there.
  const SurfaceClosest c = surf_.closest(p, start);
  const SurfaceJet& j = c.jet;
  const Vec3 nrm = normalize(cross(j.du, j.dv));
  const double e = dot(p - j.p, nrm);
  // 2. The trim region's distance at the foot.
  Vec2 gs;
  const double s = trimDistance(c.uv, &gs);
  if (s >= (1 - t0_) * R_) return 0;
  // 3. The shell with its rounded rim, as the relief's.
  const ShellField sh = shellField(kernel_, t0_, R_, half_, s, e);
  if (grad && (sh.ds != 0 || sh.de != 0)) {
    // grad e = n at the foot; grad s = [Su Sv] H^-1 grad_uv s, with H = G - e II the
    // Hessian of |S - p|^2 / 2 there (the derivative of the foot's parameters is
    // H^-1 [Su Sv]^T).
    const double h00 = dot(j.du, j.du) - e * dot(nrm, j.duu), h01 = dot(j.du, j.dv) - e * dot(nrm, j.duv),
                 h11 = dot(j.dv, j.dv) - e * dot(nrm, j.dvv);
    const double det = h00 * h11 - h01 * h01;
    Vec3 gradS{0, 0, 0};
    if (det > 0) {
      const double w0 = (h11 * gs.x - h01 * gs.y) / det, w1 = (h00 * gs.y - h01 * gs.x) / det;
      gradS = j.du * w0 + j.dv * w1;
    }
    *grad = gradS * sh.ds + nrm * sh.de;
  }
  return sh.f;
}

void PatchPrimitive::evaluateBatch(const double* A, const double* b, const PlanarBatch& q) const {
  for (std::size_t i = 0; i < q.m; ++i) {
    const Vec3 x{q.origin[0] + double(q.x[i]), q.origin[1] + double(q.y[i]), q.origin[2] + double(q.z[i])};
    const Vec3 local{A[0] * x.x + A[1] * x.y + A[2] * x.z + b[0], A[3] * x.x + A[4] * x.y + A[5] * x.z + b[1],
                     A[6] * x.x + A[7] * x.y + A[8] * x.z + b[2]};
    Vec3 g;
    q.v[i] = float(value(local, q.gx ? &g : nullptr));
    if (q.gx) {
      // The gradient taken back to the batch's frame: A^T g.
      q.gx[i] = float(A[0] * g.x + A[3] * g.y + A[6] * g.z);
      q.gy[i] = float(A[1] * g.x + A[4] * g.y + A[7] * g.z);
      q.gz[i] = float(A[2] * g.x + A[5] * g.y + A[8] * g.z);
    }
  }
}

void PatchPrimitive::range(const double* A, const double* b, const Box3& box, double& lo, double& hi) const {
  PlanarField::range(A, b, box, lo, hi);
  // The local image of the box.
  Vec3 c, h;
  localBox(A, b, box, c, h);
  const Box3 image{c - h, c + h};
  if (!image.overlaps(bounds_)) {
    lo = hi = 0;
    return;
  }
  // Outside every occupied cell the shell does not reach.
  const double oc = kOccupancyCells * cell_;
  int o0[3], o1[3];
  double cells = 1;
  for (int k = 0; k < 3; ++k) {
    o0[k] = std::clamp(int(std::floor((image.lo[k] - glo_[k]) / oc)), 0, on_[k] - 1);
    o1[k] = std::clamp(int(std::floor((image.hi[k] - glo_[k]) / oc)), 0, on_[k] - 1);
    cells *= o1[k] - o0[k] + 1;
  }
  if (cells > 4096) return;
  for (int z = o0[2]; z <= o1[2]; ++z)
    for (int y = o0[1]; y <= o1[1]; ++y)
      for (int x = o0[0]; x <= o1[0]; ++x)
        if (occupied_[(std::size_t(z) * on_[1] + y) * on_[0] + x]) return;
  lo = hi = 0;
}

}  // namespace blot::blobtree::detail
