#include "blot/sketch/patch_fit.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "blot/blobtree/json.h"
#include "blot/sketch/strokes3d.h"

namespace blot::sketch {

using blobtree::BSplineSurface;
using blobtree::Vec2;
using blobtree::Vec3;

namespace {

constexpr std::size_t kMaxPointsPerStroke = 400;

// The least-squares surface for samples P at parameters uv over the domain [0, W] x [0, H]
// with mu x mv spans: min (1/N) sum |S(uv_k) - P_k|^2 + lambda E(net), E the thin-plate
// energy of the control net (squared second differences per unit length, weighted by cell
// area over the domain's area).
BSplineSurface solve(const std::vector<Vec3>& P, const std::vector<Vec2>& uv, double W, double H, int mu, int mv,
                     double lambda) {
  const int cols = mu + 3, rows = mv + 3, K = rows * cols;
  const double hu = W / mu, hv = H / mv;
  Eigen::MatrixXd N = Eigen::MatrixXd::Zero(K, K);
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(K, 3);
  // 1. The data term: each sample's 16 basis weights.
  const double wData = 1.0 / double(P.size());
  for (std::size_t k = 0; k < P.size(); ++k) {
    double tu, tv, bu[4], du[4], ddu[4], bv[4], dv[4], ddv[4];
    const int i = BSplineSurface::spanOf(uv[k].x, hu, mu, tu), j = BSplineSurface::spanOf(uv[k].y, hv, mv, tv);
    BSplineSurface::basis(tu, bu, du, ddu);
    BSplineSurface::basis(tv, bv, dv, ddv);
    int idx[16];
    double w[16];
    for (int b = 0; b < 4; ++b)
      for (int a = 0; a < 4; ++a) idx[4 * b + a] = (j + b) * cols + (i + a), w[4 * b + a] = bu[a] * bv[b];
    for (int x = 0; x < 16; ++x) {
      for (int y = 0; y < 16; ++y) N(idx[x], idx[y]) += wData * w[x] * w[y];
      for (int c = 0; c < 3; ++c) rhs(idx[x], c) += wData * w[x] * P[k][c];
    }
  }
  // 2. The smoothness term: second differences along u, along v and across (twice), each
  //    a discrete second derivative, squared and weighted by its cell's share of the area.
  const double area = W * H, cell = hu * hv / area;
  auto add = [&](const int* ids, const double* coef, int n, double weight) {
    for (int x = 0; x < n; ++x)
      for (int y = 0; y < n; ++y) N(ids[x], ids[y]) += lambda * weight * coef[x] * coef[y];
  };
  const double c3[3] = {1, -2, 1}, c4[4] = {1, -1, -1, 1};
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      if (c + 2 < cols) {
        const int ids[3] = {r * cols + c, r * cols + c + 1, r * cols + c + 2};
        add(ids, c3, 3, cell / (hu * hu * hu * hu));
      }
      if (r + 2 < rows) {
        const int ids[3] = {r * cols + c, (r + 1) * cols + c, (r + 2) * cols + c};
        add(ids, c3, 3, cell / (hv * hv * hv * hv));
      }
      if (r + 1 < rows && c + 1 < cols) {
        const int ids[4] = {r * cols + c, r * cols + c + 1, (r + 1) * cols + c, (r + 1) * cols + c + 1};
        add(ids, c4, 4, 2 * cell / (hu * hu * hv * hv));
      }
    }
  // 3. The normal equations are symmetric positive definite (the smoothness term fixes the
  //    net where no sample is).
  const Eigen::MatrixXd X = N.ldlt().solve(rhs);
  std::vector<Vec3> net(static_cast<std::size_t>(K));
  for (int k = 0; k < K; ++k) net[std::size_t(k)] = {X(k, 0), X(k, 1), X(k, 2)};
  return BSplineSurface(rows, cols, hu, hv, std::move(net));
}

// Re-projects every sample to its closest point on the surface, from its current parameters;
// returns the largest distance and sets the mean square.
double correct(const BSplineSurface& s, const std::vector<Vec3>& P, std::vector<Vec2>& uv, double& meanSquare) {
  double worst = 0, sum = 0;
  for (std::size_t k = 0; k < P.size(); ++k) {
    const blobtree::SurfaceClosest c = s.closest(P[k], uv[k], 6);
    uv[k] = c.uv;
    worst = std::max(worst, c.dist2), sum += c.dist2;
  }
  meanSquare = sum / double(P.size());
  return std::sqrt(worst);
}

}  // namespace

std::vector<Vec2> convexHull(std::vector<Vec2> p) {
  // Andrew's monotone chain.
  std::sort(p.begin(), p.end(), [](const Vec2& a, const Vec2& b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) return p;
  std::vector<Vec2> h(2 * p.size());
  std::size_t k = 0;
  auto turn = [](const Vec2& o, const Vec2& a, const Vec2& b) { return blobtree::cross(a - o, b - o); };
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && turn(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && turn(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  h.resize(k - 1);
  return h;
}

std::vector<Vec2> grownConvex(const std::vector<Vec2>& hull, double r) {
  if (hull.size() < 3 || !(r > 0)) return hull;
  // Each corner becomes an arc of radius r between its two edges' outward normals.
  std::vector<Vec2> out;
  const std::size_t n = hull.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 &prev = hull[(i + n - 1) % n], &cur = hull[i], &next = hull[(i + 1) % n];
    const Vec2 n0 = -blobtree::perpLeft(blobtree::normalize(cur - prev)), n1 = -blobtree::perpLeft(blobtree::normalize(next - cur));
    double a0 = std::atan2(n0.y, n0.x), a1 = std::atan2(n1.y, n1.x);
    if (a1 < a0) a1 += 2 * std::numbers::pi;
    // The arc's points at r / cos(half a step), so that its chords (and the edges between
    // corners) stay at least r away from the hull.
    const int steps = std::max(1, int(std::ceil((a1 - a0) / (std::numbers::pi / 12))));
    const double rr = r / std::cos(0.5 * (a1 - a0) / steps);
    for (int k = 0; k <= steps; ++k) {
      const double a = a0 + (a1 - a0) * k / steps;
      out.push_back(cur + Vec2{std::cos(a), std::sin(a)} * rr);
    }
  }
  return out;
}

std::optional<PatchFit> fitPatch(const std::vector<std::vector<Vec3>>& strokes, const PatchFitOptions& o, std::string* why) {
  auto refuse = [&](const std::string& reason) -> std::optional<PatchFit> {
    if (why) *why = reason;
    return std::nullopt;
  };
  if (strokes.size() < 2) return refuse("a single stroke stays a tube");
  // 1. The samples: every stroke's points, long strokes evenly subsampled.
  std::vector<Vec3> P;
  for (const auto& s : strokes) {
    if (s.size() <= kMaxPointsPerStroke) {
      P.insert(P.end(), s.begin(), s.end());
      continue;
    }
    double len = 0;
    for (std::size_t i = 1; i < s.size(); ++i) len += blobtree::length(s[i] - s[i - 1]);
    const auto r = resample3D(s, len / double(kMaxPointsPerStroke - 1));
    P.insert(P.end(), r.begin(), r.end());
  }
  if (P.size() < 16) return refuse("too few samples for a surface (" + std::to_string(P.size()) + ")");
  // 2. The principal plane: the covariance's two largest axes.
  Vec3 c{};
  for (const Vec3& p : P) c += p;
  c = c / double(P.size());
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (const Vec3& p : P) {
    const Eigen::Vector3d d(p.x - c.x, p.y - c.y, p.z - c.z);
    C += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(C);  // ascending eigenvalues
  const Vec3 e0{eig.eigenvectors()(0, 2), eig.eigenvectors()(1, 2), eig.eigenvectors()(2, 2)};
  const Vec3 e1{eig.eigenvectors()(0, 1), eig.eigenvectors()(1, 1), eig.eigenvectors()(2, 1)};
  // A group along a line has no surface: every sample within `degenerate` of the main axis.
  double offLine = 0;
  for (const Vec3& p : P) {
    const Vec3 d = p - c;
    offLine = std::max(offLine, blobtree::length(d - e0 * dot(d, e0)));
  }
  if (offLine <= std::max(o.degenerate, 1e-9 * (1 + blobtree::length(c))))
    return refuse("the strokes lie along a line (all within " + json::formatNumber(std::max(o.degenerate, 0.0)) +
                  " of it)");
  // 3. Initial parameters on the plane, and the domain: their box with room for the trim's
  //    growth, the shell's reach and a little more.
  std::vector<Vec2> uv(P.size());
  blobtree::Box2 box;
  for (std::size_t k = 0; k < P.size(); ++k) {
    const Vec3 d = P[k] - c;
    uv[k] = {dot(d, e0), dot(d, e1)};
    box.extend(uv[k]);
  }
  const double size = box.diagonal();
  const double room = o.trimGrowth + o.border + 0.05 * size;
  for (Vec2& q : uv) q = q - box.lo + Vec2{room, room};
  const double W = box.size().x + 2 * room, H = box.size().y + 2 * room;
  const double tol = o.tolerance > 0 ? o.tolerance : 0.005 * size;
  const double lambda = o.smoothness * std::pow(std::max(W, H), 4);
  // 4. Adaptive: from about two spans along the longer side, grow the network by half
  //    until the fit (with one correction round) is within tolerance.
  const double h0 = std::max(W, H) / 2;
  int mu = std::clamp(int(std::lround(W / h0)), 1, o.maxSpans), mv = std::clamp(int(std::lround(H / h0)), 1, o.maxSpans);
  BSplineSurface s;
  double worst = 0, ms = 0;
  for (;;) {
    s = solve(P, uv, W, H, mu, mv, lambda);
    worst = correct(s, P, uv, ms);
    if (worst <= tol || (mu >= o.maxSpans && mv >= o.maxSpans)) break;
    mu = std::min(o.maxSpans, std::max(mu + 1, int(std::ceil(mu * 1.5))));
    mv = std::min(o.maxSpans, std::max(mv + 1, int(std::ceil(mv * 1.5))));
  }
  // 5. Parameter correction at the final network: refit, re-project.
  for (int r = 0; r < o.corrections; ++r) {
    s = solve(P, uv, W, H, mu, mv, lambda);
    worst = correct(s, P, uv, ms);
  }
  PatchFit fit;
  fit.strokes = strokes;
  fit.surface = std::move(s);
  fit.params = uv;
  fit.maxError = worst;
  fit.rmsError = std::sqrt(ms);
  fit.spansU = mu, fit.spansV = mv;
  fit.trim = grownConvex(convexHull(uv), o.trimGrowth);
  if (fit.trim.size() < 3) return refuse("the strokes' parameters span no area");
  return fit;
}

PatchFitOptions shellFitOptions(double thickness, double radius, double buffer, blobtree::Kernel k) {
  PatchFitOptions o;
  o.trimGrowth = buffer;
  // The shell closes (1 - t0) R + t inside the domain's border (patch_primitive.h).
  o.border = (1 - blobtree::kernelIsoRadius(k)) * radius + thickness + buffer;
  o.degenerate = buffer;
  return o;
}

blobtree::Node patchNode(const PatchFit& fit, double thickness, double radius) {
  blobtree::Node n = blobtree::makeNode(blobtree::NodeType::Patch);
  n.patch_rows = fit.surface.rows();
  n.patch_cols = fit.surface.cols();
  n.span_u = fit.surface.spanU();
  n.span_v = fit.surface.spanV();
  n.points = fit.surface.control();
  n.curve = {fit.trim};
  n.thickness = thickness;
  n.radius = radius;
  n.strokes = fit.strokes;
  return n;
}

}  // namespace blot::sketch
