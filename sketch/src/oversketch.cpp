// Oversketching, and redrawing a revolution's axis (ShapeShop, Schmidt, Wyvill, Sousa &
// Jorge, SBIM 2005, §4: "oversketch a contour to edit it"): an open stroke that starts and ends
// near a contour of a sketched part replaces the stretch of contour between its ends; the curve is set as one
// undoable edit and the part's template is rebuilt from it. The stroke is laid on the part's
// plane where the part now is (its transforms and its ancestors'), so a moved or rotated part
// is oversketched in its own frame.
#include <algorithm>
#include <cmath>

#include "blot/blobtree/error.h"
#include "blot/blobtree/relief_detail.h"
#include "blot/sketch/sketcher.h"
#include "plane_frame.h"

namespace blot::sketch {

std::optional<OversketchSpan> findOversketch(const blobtree::Tree& tree, const ViewRays& rays,
                                             const std::vector<StrokeSample>& samples,
                                             const std::vector<blobtree::NodeId>& candidates, double snapPx) {
  if (samples.size() < 2) return std::nullopt;
  for (const blobtree::NodeId id : candidates) {
    if (!tree.contains(id)) continue;
    const blobtree::Node& n = tree.node(id);
    if (!blobtree::isPlanarPrimitive(n.type) || n.curve.empty()) continue;
    const auto plane = detail::WorldPlane::of(tree, id);
    if (!plane) continue;
    // The contour point nearest to each end of the stroke, on screen.
    auto nearest = [&](const StrokeSample& p, std::size_t& contour, std::size_t& index) {
      double best = INFINITY;
      for (std::size_t k = 0; k < n.curve.size(); ++k)
        for (std::size_t j = 0; j < n.curve[k].size(); ++j) {
          const Vec2 q = rays.project(plane->point(n.curve[k][j]));
          const double d = std::hypot(p.x - q.x, p.y - q.y);
          if (d < best) best = d, contour = k, index = j;
        }
      return best;
    };
    OversketchSpan span{id, 0, 0, 0};
    std::size_t k1 = 0;
    if (nearest(samples.front(), span.contour, span.first) <= snapPx && nearest(samples.back(), k1, span.last) <= snapPx &&
        k1 == span.contour && span.first != span.last)
      return span;
  }
  return std::nullopt;
}

SketchResult Sketcher::oversketch(const SketchStroke& s) {
  const blobtree::Tree& tree = history_.tree();
  // 1. The part: the selected one, the previous primitive, then any sketched part whose
  //    contour the stroke's ends lie on.
  std::vector<blobtree::NodeId> candidates;
  for (const blobtree::NodeId id : {selected_, last_})
    if (id != blobtree::kNoNode) candidates.push_back(id);
  if (!tree.empty())
    for (const blobtree::NodeId id : tree.subtree(tree.root())) candidates.push_back(id);
  const std::optional<OversketchSpan> span = findOversketch(tree, rays_, s.points, candidates);
  if (!span)
    throw Error("an oversketch stroke starts and ends within " + std::to_string(int(kOversketchSnapPx)) +
                " px of one contour of a sketched part, and this one's ends are not on one");
  const blobtree::Node& n = tree.node(span->node);
  // 2. The stroke as drawn (its first sample at the first end) on the part's plane, in its
  //    own frame.
  std::vector<Vec2> px;
  for (const StrokeSample& q : s.points) px.push_back({q.x, q.y});
  std::vector<Vec2> line;
  for (const Vec2& q : ontoPlaneOf(tree, span->node, px, "the oversketched part"))
    if (line.empty() || blobtree::length(q - line.back()) > 1e-9) line.push_back(q);
  // 3. Replace the shorter stretch between the ends: following the contour forwards from the
  //    first end to the last, or backwards (the stroke then runs against the contour).
  const std::vector<Vec2>& c = n.curve[span->contour];
  const std::size_t m = c.size(), i0 = span->first, i1 = span->last;
  const std::size_t forward = (i1 + m - i0) % m;  // contour steps from i0 to i1
  std::vector<Vec2> out;
  if (forward <= m - forward) {
    // The stroke goes i0 -> i1 in the contour's direction; keep i1 .. i0 (exclusive).
    out = line;
    for (std::size_t j = (i1 + 1) % m; j != i0; j = (j + 1) % m) out.push_back(c[j]);
  } else {
    // The stroke replaces i1 -> i0; keep i0 .. i1 (exclusive), then the stroke reversed.
    for (std::size_t j = (i0 + 1) % m; j != i1; j = (j + 1) % m) out.push_back(c[j]);
    out.insert(out.end(), line.rbegin(), line.rend());
  }
  if (out.size() < 3) throw Error("the oversketched contour would have fewer than 3 points");
  blobtree::Contours curve = n.curve;
  curve[span->contour] = std::move(out);
  detail::roundCurve(curve);
  // 4. One undo step (the stroke's group); a relief's details keep their world shapes if its
  //    size changes.
  const blobtree::NodeId id = span->node;
  if (n.type == blobtree::NodeType::Relief) blobtree::setReliefCurve(history_, id, curve);
  else history_.setParam(id, "curve", curve);
  SketchResult r;
  r.primitive = id;
  r.note = "the contour of #" + std::to_string(id) + " oversketched";
  return r;
}

SketchResult Sketcher::redrawAxis(const SketchStroke& s) {
  const blobtree::Tree& tree = history_.tree();
  // 1. The revolution: the selected one, else the previous stroke's primitive.
  blobtree::NodeId id = blobtree::kNoNode;
  for (const blobtree::NodeId c : {selected_, last_})
    if (id == blobtree::kNoNode && c != blobtree::kNoNode && tree.contains(c) && tree.node(c).type == blobtree::NodeType::Revolution)
      id = c;
  if (id == blobtree::kNoNode)
    throw Error("an axis stroke redraws the axis of the revolution just drawn (or selected), and there is none; draw "
                "a revolve stroke first");
  if (s.points.size() < 2) throw Error("an axis stroke needs two ends");
  // 2. Its ends on the revolution's plane, in its own frame: the new axis runs through them,
  //    pointing up the screen (as a revolve stroke's default axis does).
  std::vector<Vec2> px{{s.points.front().x, s.points.front().y}, {s.points.back().x, s.points.back().y}};
  if (std::hypot(px[1].x - px[0].x, px[1].y - px[0].y) < 8) throw Error("an axis stroke must be at least 8 px long");
  if (px[1].y > px[0].y) std::swap(px[0], px[1]);  // from the lower end up the screen
  const std::vector<Vec2> ends = ontoPlaneOf(tree, id, px, "the revolution");
  const blobtree::Node& n = tree.node(id);
  const detail::PlaneFrame old = detail::PlaneFrame::of(n);
  const Vec2 d2 = ends[1] - ends[0];
  const Vec3 dir = blobtree::normalize(old.x * d2.x + old.y * d2.y);  // the new y axis, in the node's own space
  const Vec3 a = old.point(ends[0]);
  // 3. The new frame: y along the axis, x in the plane across it (x, y, normal right-handed
  //    as before), its origin the axis point nearest the old origin; the profile's points
  //    are written again in it, so the profile stays where it was drawn.
  const Vec3 normal = old.normal();
  const Vec3 x = blobtree::cross(dir, normal);
  const Vec3 origin = a + dir * blobtree::dot(old.origin - a, dir);
  const detail::PlaneFrame frame{origin, x, dir};
  blobtree::Contours curve = n.curve;
  for (auto& c : curve)
    for (Vec2& p : c) p = frame.coords(old.point(p));
  detail::roundCurve(curve);
  history_.setParam(id, "origin", origin);
  history_.setParam(id, "x_axis", x);
  history_.setParam(id, "y_axis", dir);
  history_.setParam(id, "curve", curve);
  bool crosses = false;
  for (const auto& c : curve) {
    bool neg = false, pos = false;
    for (const Vec2& p : c) neg |= p.x < 0, pos |= p.x > 0;
    crosses |= neg && pos;
  }
  SketchResult r;
  r.primitive = id;
  r.note = crosses ? "the axis crosses the profile: a solid of revolution" : "the profile beside the axis: a ring";
  return r;
}

}  // namespace blot::sketch
