// Editing on the canvas (issue 7; ShapeShop's gestures, Schmidt et al., SBIM 2005, §4):
// a tap selects the primitive under it, the selection's move handle drags it in the view
// plane (one undo step per drag), and a scribble over a part erases it.
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "blot/blobtree/error.h"
#include "blot/blobtree/program.h"
#include "blot/view/surface_query.h"
#include "modeler.h"

namespace blot::app::gui {

namespace {

constexpr double kHandleRadius = 16;  // px; the parts are hit 6 px beyond their edges (finger-sized, §5)
constexpr double kKnobRadius = 10;    // the rotate and scale knobs
constexpr double kKnobOffset = 54;    // their distance from the centre
constexpr double kPi = 3.14159265358979323846;

Vec3 centre(const Box3& b) { return (b.lo + b.hi) * 0.5; }

// The axis and angle (degrees) of a rotation matrix, as Transform keeps them.
void axisAngle(const blobtree::Mat3& r, Vec3& axis, double& angleDeg) {
  const double c = std::clamp((r(0, 0) + r(1, 1) + r(2, 2) - 1) / 2, -1.0, 1.0);
  const double angle = std::acos(c);
  if (angle < 1e-9) {
    axis = {0, 0, 1}, angleDeg = 0;
    return;
  }
  Vec3 v{r(2, 1) - r(1, 2), r(0, 2) - r(2, 0), r(1, 0) - r(0, 1)};
  if (blobtree::length(v) < 1e-6) {
    // Near a half turn: the axis from the diagonal, signs from the off-diagonal terms.
    Vec3 d{std::sqrt(std::max(0.0, (r(0, 0) + 1) / 2)), std::sqrt(std::max(0.0, (r(1, 1) + 1) / 2)),
           std::sqrt(std::max(0.0, (r(2, 2) + 1) / 2))};
    if (d.x >= d.y && d.x >= d.z) d.y = std::copysign(d.y, r(0, 1)), d.z = std::copysign(d.z, r(0, 2));
    else if (d.y >= d.z) d.x = std::copysign(d.x, r(0, 1)), d.z = std::copysign(d.z, r(1, 2));
    else d.x = std::copysign(d.x, r(0, 2)), d.y = std::copysign(d.y, r(1, 2));
    v = d;
  }
  axis = blobtree::normalize(v), angleDeg = angle * 180 / kPi;
}

}  // namespace

view::View Modeler::view() const { return view::View{window_.width(), window_.height(), camera_.camera()}; }

const view::SurfaceQuery& Modeler::surface() const {
  // Every edit gives the root new derived data, so its identity names the tree's revision.
  const blobtree::Tree& t = doc_.tree();
  std::shared_ptr<const void> key;
  if (!t.empty()) key = t.node(t.root()).derived.ptr;
  if (!surface_ || key != surfaceOf_ || (!key && !t.empty())) {
    surface_.reset();  // it refers to the tree: never keep one built for another revision
    surface_ = std::make_unique<view::SurfaceQuery>(t);
    surfaceOf_ = key;
  }
  return *surface_;
}

std::vector<NodeId> Modeler::pickAt(const std::vector<P2>& pixels) const {
  // The first surface hit along each pixel's ray (one batch) and the primitive that
  // contributes most there.
  std::vector<NodeId> out;
  if (doc_.tree().empty()) return out;
  const view::ViewRays rays(view());
  std::vector<view::Ray> r;
  for (const P2& p : pixels) r.push_back(rays.ray(p.x, p.y));
  for (const view::TraceHit& h : surface().cast(r)) {
    if (!h.hit) continue;
    const NodeId id = view::primitiveAt(doc_.tree(), h.point);
    if (id != blobtree::kNoNode) out.push_back(id);
  }
  return out;
}

NodeId Modeler::cutterAt(P2 p, double hitDistance) const {
  // A hole is the material a difference's cutters removed from its first child. The ray
  // through the tap "looks into" a hole when, before it meets the model (or just at the
  // hit, which is then on the hole's wall), it passes where the first child is solid
  // (f >= 0.5) and a cutter is solid too (f >= 0.5 - kWall): that material is not there
  // because of the cutter. Of several such cutters, the one met first along the ray wins.
  constexpr double kWall = 0.01;  // field slack at the wall, where the cutter's f is 0.5
  const blobtree::Tree& t = doc_.tree();
  if (t.empty()) return blobtree::kNoNode;
  const view::Ray ray = view::ViewRays(view()).ray(p.x, p.y);
  NodeId best = blobtree::kNoNode;
  double bestT = INFINITY;
  for (NodeId d : t.subtree(t.root())) {
    const blobtree::Node& dn = t.node(d);
    if (dn.type != blobtree::NodeType::Difference || dn.children.size() < 2) continue;
    for (std::size_t i = 1; i < dn.children.size(); ++i) {
      const NodeId cutter = dn.children[i];
      try {
        // 1. Where both the first child and this cutter are solid: the difference in world
        //    space, made the intersection of those two children.
        blobtree::Tree probe = t.worldSubtree(d);  // node ids kept; transforms above folded in
        for (std::size_t k = 1; k < dn.children.size(); ++k)
          if (k != i)
            for (NodeId gone : probe.subtree(dn.children[k])) probe.erase(gone);
        blobtree::Node& both = probe.mutableNode(d);
        both.type = blobtree::NodeType::Intersection;
        both.children = {dn.children[0], cutter};
        probe.relink();
        // 2. The first point along the ray, up to a little past the model's hit (a tap on
        //    the hole's wall), where that intersection reaches the wall's slack: where the
        //    ray enters the hole.
        const view::SurfaceQuery q(probe, 0.5 - kWall);
        if (q.bounds().isEmpty()) continue;
        const double slack = 1e-3 * blobtree::length(q.bounds().hi - q.bounds().lo);
        const double tmax = std::min(hitDistance + slack, bestT);
        const view::TraceHit h = q.cast(std::vector<view::TraceRay>{{ray.origin, ray.dir, 0, tmax}})[0];
        if (h.hit && h.t < bestT) bestT = h.t, best = cutter;
      } catch (const Error&) {
        continue;  // a difference under a bending warp: its holes are picked as before
      }
    }
  }
  if (best == blobtree::kNoNode || isPrimitive(t.node(best).type)) return best;
  // 3. A cutter that is itself an operator: its primitive that contributes most where the
  //    ray enters the hole.
  return view::primitiveAt(t, ray.at(bestT), 0, best);
}

void Modeler::tapSelect(P2 p) {
  // The model's hit under the tap, and the primitive that contributes most there; a tap
  // into a hole picks the hole's cutter instead, which the field of the model never shows.
  std::vector<NodeId> hit;
  double hitDistance = INFINITY;
  if (!doc_.tree().empty()) {
    const view::Ray ray = view::ViewRays(view()).ray(p.x, p.y);
    if (std::optional<double> t = surface().cast(ray)) {
      hitDistance = *t;
      if (NodeId id = view::primitiveAt(doc_.tree(), ray.at(*t)); id != blobtree::kNoNode) hit.push_back(id);
    }
  }
  bool hole = false;
  if (NodeId c = cutterAt(p, hitDistance); c != blobtree::kNoNode) hit = {c}, hole = true;
  if (hit.empty()) {
    tree_.select(blobtree::kNoNode);
    setStatus("Nothing under the tap: the selection is cleared.");
    return;
  }
  tree_.select(hit[0]);
  handleHiddenFor_ = blobtree::kNoNode;
  const blobtree::Node& n = doc_.tree().node(hit[0]);
  setStatus("Selected " + std::string(hole ? "the hole's cutter, " : "") + std::string(blobtree::nodeTypeName(n.type)) + " #" +
            std::to_string(n.id) + (n.name.empty() ? "" : " (" + n.name + ")") +
            ": drag the handle to move it, scribble over it to delete it.");
}

bool Modeler::scribbleDelete(const std::vector<sketch::StrokeSample>& samples) {
  // The sketcher's erase action removes the part most of the scribble lands on (16 of its
  // samples vote); a scribble over nothing is only explained.
  std::vector<P2> px;
  const std::size_t step = std::max<std::size_t>(1, samples.size() / 16);
  for (std::size_t i = 0; i < samples.size(); i += step) px.push_back({samples[i].x, samples[i].y});
  if (pickAt(px).empty()) {
    setStatus("Scribble over a part of the model to delete it.");
    return false;
  }
  pending_ = samples;
  fire(sketch::Action::Erase);
  return true;
}

std::optional<P2> Modeler::handlePos() const {
  const NodeId id = tree_.selected();
  if (id == blobtree::kNoNode || id == handleHiddenFor_ || !doc_.tree().contains(id)) return std::nullopt;
  Box3 b = doc_.tree().worldBounds(id);
  if (b.isEmpty()) return std::nullopt;
  view::ViewRays rays(view());
  blobtree::Vec2 q = rays.project(centre(b));
  if (!std::isfinite(q.x) || !std::isfinite(q.y)) return std::nullopt;
  return P2{q.x, q.y};
}

Modeler::HandlePart Modeler::handleHit(P2 p) const {
  // The move ring at the centre, the rotate knob above it, the scale knob at its lower right.
  for (const ParamBar& b : paramBars())
    if (b.box.contains(p)) return HandlePart::Bar;
  std::optional<P2> h = handlePos();
  if (!h) return HandlePart::None;
  if (distance({h->x, h->y - kKnobOffset}, p) <= kKnobRadius + 6) return HandlePart::Rotate;
  if (distance({h->x + kKnobOffset * 0.7071, h->y + kKnobOffset * 0.7071}, p) <= kKnobRadius + 6) return HandlePart::Scale;
  if (distance(*h, p) <= kHandleRadius + 6) return HandlePart::Move;
  return HandlePart::None;
}

void Modeler::beginDrag(P2 p, HandlePart part) {
  drag_ = Drag{};
  drag_.part = part;
  drag_.node = tree_.selected();
  drag_.start = p;
  drag_.centrePx = handlePos().value_or(p);
  drag_.anchor = centre(doc_.tree().worldBounds(drag_.node));
  drag_.t0 = doc_.tree().node(drag_.node).transform.value_or(blobtree::Transform{});
  if (part == HandlePart::Bar)
    for (const ParamBar& b : paramBars())
      if (b.box.contains(p)) drag_.bar = b;
  // World deltas become deltas of the node's own transform, which lives in its parent's
  // frame: undo the ancestors' transforms (warps above are not undone).
  blobtree::Affine toWorld;
  for (NodeId a = doc_.tree().parentOf(drag_.node); a != blobtree::kNoNode; a = doc_.tree().parentOf(a))
    if (const auto& t = doc_.tree().node(a).transform) toWorld = t->matrix() * toWorld;
  const blobtree::Affine toParent = toWorld.inverse();
  drag_.worldToParent = toParent.linear;
  drag_.anchorParent = toParent.apply(drag_.anchor);
  // The view axis towards the viewer, in the parent's frame: rotations turn about it.
  view::ViewRays rays(view());
  drag_.viewAxisParent = blobtree::normalize(toParent.linear * (rays.forward() * -1.0));
}

blobtree::Transform Modeler::dragTransform(P2 p) const {
  blobtree::Transform t = drag_.t0;
  const Vec3 c = drag_.anchorParent;
  if (drag_.part == HandlePart::Move) {
    // View-plane translation: the anchor follows the pointer on the plane through it that
    // faces the viewer.
    view::ViewRays rays(view());
    Vec3 d = rays.onViewPlane(p.x, p.y, drag_.anchor) - rays.onViewPlane(drag_.start.x, drag_.start.y, drag_.anchor);
    t.translate = t.translate + drag_.worldToParent * d;
  } else if (drag_.part == HandlePart::Rotate) {
    // Turn about the view axis through the centre by the angle the pointer swept around the
    // centre on screen (counter-clockwise on screen is positive about the axis towards the
    // viewer): p' = c + Rd (t + R S p - c), so t' = c + Rd (t - c) and R' = Rd R.
    const double a0 = std::atan2(-(drag_.start.y - drag_.centrePx.y), drag_.start.x - drag_.centrePx.x);
    const double a1 = std::atan2(-(p.y - drag_.centrePx.y), p.x - drag_.centrePx.x);
    const blobtree::Mat3 rd = blobtree::Mat3::rotation(drag_.viewAxisParent, a1 - a0);
    const blobtree::Mat3 r = rd * (t.angle == 0 ? blobtree::Mat3::identity()
                                                : blobtree::Mat3::rotation(blobtree::normalize(t.axis), t.angle * kPi / 180));
    axisAngle(r, t.axis, t.angle);
    t.translate = c + rd * (t.translate - c);
  } else if (drag_.part == HandlePart::Scale) {
    // Uniform scale about the centre by the ratio of the pointer's distances from it:
    // t' = c + k (t - c), S' = k S (a uniform k commutes with R).
    const double d0 = std::max(1.0, distance(drag_.start, drag_.centrePx));
    const double k = std::clamp(distance(p, drag_.centrePx) / d0, 0.05, 20.0);
    t.scale = t.scale * k;
    t.translate = c + (t.translate - c) * k;
  }
  return t;
}

void Modeler::moveDrag(P2 p) {
  // The drag's edits are one undo group, opened at its first move.
  if (drag_.part == HandlePart::Bar) return dragBar(p);
  if (drag_.failed || !doc_.tree().contains(drag_.node) || distance(p, drag_.start) == 0) return;
  try {
    if (!drag_.open) doc_.history().beginGroup("handle"), drag_.open = true;
    doc_.changed(doc_.history().setTransform(drag_.node, dragTransform(p)).dirty);
    drag_.moved = true;
  } catch (const Error& e) {
    abandonDrag(e);
  }
}

void Modeler::abandonDrag(const Error& e) {
  // A failed edit may have rolled the whole group back already (EditHistory's guard, which
  // also closes it); otherwise the group is cancelled here. Either way nothing of the drag
  // stays, and nothing is left open for endDrag().
  const Box3 before = doc_.tree().worldBounds();
  if (drag_.open) {
    try {
      doc_.history().cancelGroup();
    } catch (const Error&) {
    }
  }
  Box3 dirty = before;
  dirty.extend(doc_.tree().worldBounds());
  doc_.changed(dirty);
  drag_.open = false, drag_.failed = true;
  report(std::string(e.what()) + " (the drag is taken back)");
}

void Modeler::endDrag(const std::vector<sketch::StrokeSample>& gesture) {
  if (drag_.open) {
    doc_.history().endGroup();
    const char* verb = drag_.part == HandlePart::Rotate ? "Turned" : drag_.part == HandlePart::Scale ? "Scaled" : "Moved";
    if (drag_.part == HandlePart::Bar)
      setStatus("Set " + drag_.bar.key + " of #" + std::to_string(drag_.bar.node) + " (one undo step).");
    else
      setStatus(std::string(verb) + " #" + std::to_string(drag_.node) + " (one undo step).");
  }
  // A press and release on the handle without a drag is a tap on the model.
  if (!drag_.moved && sketch::isTap(gesture)) tapSelect(drag_.start);
  drag_ = Drag{};
}

void Modeler::drawHandle(ImDrawList* dl) const {
  // The handle: a ring with four arrowheads (move), a round knob above it on a stem
  // (rotate) and a square knob at its lower right (scale).
  drawParamBars(dl);  // a selected detail's bars show without the handle
  std::optional<P2> h = handlePos();
  if (!h) return;
  const ImVec2 c(float(h->x), float(h->y));
  const float r = float(kHandleRadius), k = float(kKnobRadius), off = float(kKnobOffset);
  auto colour = [&](HandlePart part) {
    return owner_ == Owner::Handle && drag_.part == part ? IM_COL32(230, 120, 30, 255) : IM_COL32(40, 90, 200, 235);
  };
  const ImU32 fill = IM_COL32(255, 255, 255, 150);
  dl->AddCircleFilled(c, r, fill);
  dl->AddCircle(c, r, colour(HandlePart::Move), 32, 2.5f);
  for (int i = 0; i < 4; ++i) {
    const float dx = i == 0 ? 1.f : i == 1 ? -1.f : 0.f, dy = i == 2 ? 1.f : i == 3 ? -1.f : 0.f;
    const ImVec2 tip(c.x + dx * (r + 9), c.y + dy * (r + 9));
    const ImVec2 a(c.x + dx * (r + 2) - dy * 5, c.y + dy * (r + 2) + dx * 5), b(c.x + dx * (r + 2) + dy * 5, c.y + dy * (r + 2) - dx * 5);
    dl->AddTriangleFilled(tip, a, b, colour(HandlePart::Move));
  }
  const ImVec2 rk(c.x, c.y - off);
  dl->AddLine(ImVec2(c.x, c.y - r - 10), ImVec2(rk.x, rk.y + k), colour(HandlePart::Rotate), 2.f);
  dl->AddCircleFilled(rk, k, fill);
  dl->AddCircle(rk, k, colour(HandlePart::Rotate), 24, 2.5f);
  dl->PathArcTo(rk, k * 0.55f, 0.6f, 5.0f, 16);
  dl->PathStroke(colour(HandlePart::Rotate), ImDrawFlags_None, 2.f);
  const float d = off * 0.7071f;
  const ImVec2 sk(c.x + d, c.y + d);
  dl->AddLine(ImVec2(c.x + (r + 4) * 0.7071f, c.y + (r + 4) * 0.7071f), ImVec2(sk.x - k, sk.y - k), colour(HandlePart::Scale), 2.f);
  dl->AddRectFilled(ImVec2(sk.x - k, sk.y - k), ImVec2(sk.x + k, sk.y + k), fill);
  dl->AddRect(ImVec2(sk.x - k, sk.y - k), ImVec2(sk.x + k, sk.y + k), colour(HandlePart::Scale), 0, 0, 2.5f);
}

}  // namespace blot::app::gui
