// Boundary selection and align curves on reliefs (RegionSketch, Liu, Hou, Hao & Qin, §4, Figs. 5 and 6):
// a closed select-boundary stroke picks the stretch of a relief's boundary that a refine or
// an align applies to; an align stroke, drawn on another part's surface, moves that stretch
// onto it. The paper moves the selected mesh vertices and solves its shape-keeping Laplacian
// system (Eq. 3); here the relief is a height field over its plane, so the same move is two
// edits of the relief's own data: the stretch's points move in the plane to the targets'
// feet, and an align entry gives those boundary points the targets' heights. The Poisson
// solve then bends the surface to the new edge harmonically, keeping every detail's part of
// φ (φ is linear in the boundary data).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "blot/blobtree/curve2d.h"
#include "blot/blobtree/error.h"
#include "blot/blobtree/relief.h"
#include "blot/blobtree/relief_detail.h"
#include "blot/sketch/sketcher.h"
#include "blot/view/surface_query.h"
#include "plane_frame.h"

namespace blot::sketch {

namespace {

using blobtree::Node;
using blobtree::NodeId;
using blobtree::NodeType;
using blobtree::Tree;
using blobtree::Vec3;

bool inside(const std::vector<Vec2>& poly, const Vec2& p) { return blobtree::pointInPolygon(p, poly); }

// The longest run of consecutive points of a closed contour (cyclically) inside the
// selection curve: its first index and length (the whole contour when all are inside).
std::pair<std::size_t, std::size_t> longestRun(const std::vector<Vec2>& contour, const std::vector<Vec2>& sel) {
  const std::size_t n = contour.size();
  std::vector<char> in(n);
  std::size_t count = 0;
  for (std::size_t i = 0; i < n; ++i) count += (in[i] = inside(sel, contour[i]));
  if (count == n) return {0, n};
  std::pair<std::size_t, std::size_t> best{0, 0};
  for (std::size_t i = 0; i < n; ++i) {
    if (!in[i] || in[(i + n - 1) % n]) continue;  // runs start after an outside point
    std::size_t len = 0;
    while (len < n && in[(i + len) % n]) ++len;
    if (len > best.second) best = {i, len};
  }
  return best;
}

// Normalised arc-length parameters of a polyline's points, 0 to 1.
template <class P>
std::vector<double> arcParams(const std::vector<P>& pts) {
  std::vector<double> s(pts.size(), 0.0);
  for (std::size_t i = 1; i < pts.size(); ++i) s[i] = s[i - 1] + blobtree::length(pts[i] - pts[i - 1]);
  if (s.back() > 0)
    for (double& x : s) x /= s.back();
  return s;
}

// The point at normalised arc length t of a 3D polyline with parameters s.
Vec3 at(const std::vector<Vec3>& pts, const std::vector<double>& s, double t) {
  auto it = std::lower_bound(s.begin(), s.end(), t);
  if (it == s.begin()) return pts.front();
  if (it == s.end()) return pts.back();
  const std::size_t i = std::size_t(it - s.begin());
  const double w = s[i] > s[i - 1] ? (t - s[i - 1]) / (s[i] - s[i - 1]) : 0;
  return pts[i - 1] + (pts[i] - pts[i - 1]) * w;
}

}  // namespace

std::optional<Sketcher::BoundarySelection> Sketcher::boundarySelection() const {
  if (!selection_ || !history_.tree().contains(selection_->relief) ||
      history_.tree().node(selection_->relief).type != NodeType::Relief)
    return std::nullopt;
  BoundarySelection sel = *selection_;
  sel.points.clear();
  for (const auto& c : history_.tree().node(sel.relief).curve)
    for (const Vec2& p : c)
      if (inside(sel.curve, p)) sel.points.push_back(p);
  return sel;
}

SketchResult Sketcher::selectBoundary(const std::vector<Vec2>& px) {
  const Tree& tree = history_.tree();
  // The relief whose boundary the curve holds most points of: the current one or the one
  // under the stroke (a curve drawn across an edge lies half over what is behind it).
  std::vector<NodeId> candidates;
  if (relief_ != blobtree::kNoNode && tree.contains(relief_)) candidates.push_back(relief_);
  if (const NodeId under = reliefUnder(px); under != blobtree::kNoNode && under != relief_) candidates.push_back(under);
  if (candidates.empty())
    throw Error("a select-boundary stroke selects part of a relief's boundary, and there is no relief; draw a "
                "relief-boundary first");
  std::optional<BoundarySelection> best;
  std::size_t most = 0;
  for (const NodeId id : candidates) {
    BoundarySelection sel{id, {}, {}};
    try {
      sel.curve = ontoPlaneOf(tree, id, px, "the relief");
    } catch (const Error&) {
      continue;  // moved, or edge-on to this view
    }
    std::size_t n = 0;
    for (const auto& c : tree.node(id).curve)
      for (const Vec2& p : c) n += inside(sel.curve, p);
    if (n > most) most = n, best = std::move(sel);
  }
  if (!best) throw Error("the selection curve encloses none of the relief's boundary; draw it across the edge to select");
  selection_ = best;
  relief_ = best->relief;
  SketchResult r;
  r.primitive = relief_;
  r.note = std::to_string(most) + " boundary point" + (most == 1 ? "" : "s") + " selected (a refine or align applies to them)";
  return r;
}

SketchResult Sketcher::align(const std::vector<Vec2>& px) {
  const Tree& tree = history_.tree();
  const std::optional<BoundarySelection> sel = boundarySelection();
  if (!sel)
    throw Error("an align stroke moves the selected relief boundary onto the surface it is drawn on, and no boundary "
                "is selected; draw a select-boundary stroke around it first");
  const NodeId id = sel->relief;
  // The relief's plane where it now is; targets are taken into its own coordinates.
  const detail::WorldPlane plane = planeOf(tree, id, "the selected relief");
  const Node rn = tree.node(id);  // a copy: the edits below change the tree
  // 1. The align curve: where each sample's ray first meets the model, on another part than
  //    the relief itself.
  const view::SurfaceQuery surface(tree);
  const double slack = 1e-6 * (1 + blobtree::length(surface.bounds().hi - surface.bounds().lo));
  std::vector<Ray> rays;
  for (const Vec2& p : px) rays.push_back(rays_.ray(p.x, p.y));
  std::vector<Vec3> target;
  for (const view::TraceHit& h : surface.cast(rays))
    if (h.hit && view::primitiveAt(tree, h.point, slack) != id) target.push_back(h.point);
  if (target.size() < 2)
    throw Error("an align stroke is drawn on the surface of another part, where the relief's edge should meet it; "
                "this one lies over no other part");
  // 2. The selected stretch: the longest run of boundary points inside the selection curve,
  //    on the contour that holds it.
  std::size_t ci = 0;
  std::pair<std::size_t, std::size_t> run{0, 0};
  for (std::size_t c = 0; c < rn.curve.size(); ++c)
    if (auto r = longestRun(rn.curve[c], sel->curve); r.second > run.second) run = r, ci = c;
  if (run.second < 2)
    throw Error("the selection holds fewer than two consecutive boundary points; select a longer stretch of the edge");
  const std::vector<Vec2>& contour = rn.curve[ci];
  std::vector<Vec3> stretch;  // the selected boundary points in world space, in contour order
  for (std::size_t i = 0; i < run.second; ++i) stretch.push_back(plane.point(contour[(run.first + i) % contour.size()]));
  // 3. Pair them with the align curve by arc length, the curve turned the way that puts its
  //    ends nearer the stretch's.
  if (blobtree::length(stretch.front() - target.back()) + blobtree::length(stretch.back() - target.front()) <
      blobtree::length(stretch.front() - target.front()) + blobtree::length(stretch.back() - target.back()))
    std::reverse(target.begin(), target.end());
  const std::vector<double> ss = arcParams(stretch), ts = arcParams(target);
  // 4. Each point moves to its target: in the plane to the target's foot, and its height
  //    (along the relief's normal) becomes the target's. The boundary beyond the stretch's
  //    ends follows part of the way, its move and height change fading with the arc length
  //    from the end (a raised cosine over the stretch's own length), as the free vertices of
  //    the paper's Laplacian deformation follow the moved ones; without it the edge would step
  //    where the selection ends.
  const std::size_t n = contour.size(), m = run.second;
  const auto phi = blobtree::ReliefSurface::of(rn);  // the boundary's heights before (its g)
  const Vec3 nz = plane.local.normal();
  std::vector<Vec2> foot(m);
  std::vector<double> height(m);
  double moved = 0, stretchLength = 0;
  for (std::size_t i = 0; i < m; ++i) {
    const Vec3 t = at(target, ts, ss[i]);
    foot[i] = plane.coords(t);
    height[i] = blobtree::dot(plane.toLocal.apply(t) - plane.local.origin, nz);
    moved = std::max(moved, blobtree::length(t - stretch[i]));
    if (i > 0) stretchLength += blobtree::length(contour[(run.first + i) % n] - contour[(run.first + i - 1) % n]);
  }
  // The feathered neighbours on each side: within the stretch's length, at most half of the
  // rest of the contour each.
  auto idx = [&](long k) { return std::size_t(((k % long(n)) + long(n)) % long(n)); };
  const std::size_t spare = (n - m) / 2;
  auto featherSide = [&](int dir, std::vector<std::pair<std::size_t, double>>& out) {
    const long endIndex = dir < 0 ? long(run.first) : long(run.first + m - 1);
    double arc = 0;
    for (std::size_t k = 1; k <= spare; ++k) {
      arc += blobtree::length(contour[idx(endIndex + dir * long(k))] - contour[idx(endIndex + dir * long(k - 1))]);
      if (arc >= stretchLength) break;
      out.push_back({idx(endIndex + dir * long(k)), 0.5 * (1 + std::cos(std::numbers::pi * arc / stretchLength))});
    }
  };
  std::vector<std::pair<std::size_t, double>> before, after;  // (index, weight), outwards from each end
  if (m < n) featherSide(-1, before), featherSide(+1, after);
  blobtree::Contours curve = rn.curve;
  blobtree::ReliefFeature entry;
  // The entry runs along the contour: the feathered points before the stretch (outermost
  // first), the stretch, the feathered points after it.
  auto follow = [&](std::size_t j, double w, std::size_t end) {
    const std::size_t e = idx(long(run.first + end));
    const Vec2 p = contour[j];
    const Vec2 q = p + (foot[end] - contour[e]) * w;
    curve[ci][j] = q;
    entry.points.push_back(q);
    entry.heights.push_back(phi->height(p) + w * (height[end] - phi->height(contour[e])));
  };
  for (auto it = before.rbegin(); it != before.rend(); ++it) follow(it->first, it->second, 0);
  for (std::size_t i = 0; i < m; ++i) {
    curve[ci][idx(long(run.first + i))] = foot[i];
    entry.points.push_back(foot[i]);
    entry.heights.push_back(height[i]);
  }
  for (const auto& [j, w] : after) follow(j, w, m - 1);
  // Rounded as the curve is saved; the entry keeps the rounded positions.
  detail::roundCurve(curve);
  {
    std::size_t k = 0;
    for (auto it = before.rbegin(); it != before.rend(); ++it) entry.points[k++] = curve[ci][it->first];
    for (std::size_t i = 0; i < m; ++i) entry.points[k++] = curve[ci][idx(long(run.first + i))];
    for (const auto& jw : after) entry.points[k++] = curve[ci][jw.first];
  }
  // 5. The edits, one undo step (the stroke's group): the new boundary, the details rescaled
  //    so their shapes stay the same in world units although the region's size S (their
  //    unit) changed, and the align entry.
  blobtree::ReliefFeatures list = rn.align;
  list.push_back(std::move(entry));
  blobtree::setReliefCurve(history_, id, curve);
  history_.setParam(id, "align", list);
  selection_.reset();
  SketchResult r;
  r.primitive = id;
  r.detail = blobtree::ReliefDetailRef{id, "align", list.size() - 1};
  char buf[96];
  std::snprintf(buf, sizeof buf, "%zu boundary points aligned (moved by up to %.3g), %zu following", m, moved,
                before.size() + after.size());
  r.note = buf;
  return r;
}

}  // namespace blot::sketch
