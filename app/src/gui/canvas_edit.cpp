// Editing on the canvas (issue 7; ShapeShop's gestures, Schmidt et al., SBIM 2005, §4):
// a tap selects the primitive under it, the selection's move handle drags it in the view
// plane (one undo step per drag), and a scribble over a part erases it.
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "blot/blobtree/error.h"
#include "blot/render/renderer.h"
#include "modeler.h"

namespace blot::app::gui {

namespace {

constexpr double kHandleRadius = 16;  // px; it is hit within 22 px (finger-sized, §5)

Vec3 centre(const Box3& b) { return (b.lo + b.hi) * 0.5; }

}  // namespace

sketch::View Modeler::view() const { return sketch::View{window_.width(), window_.height(), camera_.camera()}; }

std::vector<NodeId> Modeler::pickAt(const std::vector<P2>& pixels) const {
  // The renderer's pick on the exact field: the first surface hit along each pixel's ray and
  // the primitive that contributes most there (the same rays the sketcher casts).
  std::vector<NodeId> out;
  if (doc_.tree().empty()) return out;
  render::RenderOptions ro;
  ro.exact = true;
  render::Renderer r(doc_.tree(), ro);
  for (const P2& p : pixels) {
    render::Pick k = r.pick(view(), p.x, p.y);
    if (k.hit && k.primitive != blobtree::kNoNode) out.push_back(k.primitive);
  }
  return out;
}

void Modeler::tapSelect(P2 p) {
  std::vector<NodeId> hit = pickAt({p});
  if (hit.empty()) {
    tree_.select(blobtree::kNoNode);
    setStatus("Nothing under the tap: the selection is cleared.");
    return;
  }
  tree_.select(hit[0]);
  handleHiddenFor_ = blobtree::kNoNode;
  const blobtree::Node& n = doc_.tree().node(hit[0]);
  setStatus("Selected " + std::string(blobtree::nodeTypeName(n.type)) + " #" + std::to_string(n.id) +
            (n.name.empty() ? "" : " (" + n.name + ")") + ": drag the handle to move it, scribble over it to delete it.");
}

bool Modeler::scribbleDelete(const std::vector<sketch::StrokeSample>& samples) {
  // The part to erase: the primitive most of the scribble's samples land on (16 rays).
  std::vector<P2> px;
  const std::size_t step = std::max<std::size_t>(1, samples.size() / 16);
  for (std::size_t i = 0; i < samples.size(); i += step) px.push_back({samples[i].x, samples[i].y});
  std::map<NodeId, int> votes;
  for (NodeId id : pickAt(px)) ++votes[id];
  if (votes.empty()) {
    setStatus("Scribble over a part of the model to delete it.");
    return false;
  }
  NodeId target = std::max_element(votes.begin(), votes.end(), [](auto& a, auto& b) { return a.second < b.second; })->first;
  const std::string what = std::string(blobtree::nodeTypeName(doc_.tree().node(target).type)) + " #" + std::to_string(target);
  try {
    doc_.changed(doc_.history().remove(target).dirty);  // one undo step
  } catch (const Error& e) {
    report(e.what());
    return false;
  }
  if (!doc_.tree().contains(tree_.selected())) tree_.select(blobtree::kNoNode);
  setStatus("Deleted " + what + " (Undo brings it back).");
  return true;
}

std::optional<P2> Modeler::handlePos() const {
  const NodeId id = tree_.selected();
  if (id == blobtree::kNoNode || id == handleHiddenFor_ || !doc_.tree().contains(id)) return std::nullopt;
  Box3 b = doc_.tree().worldBounds(id);
  if (b.isEmpty()) return std::nullopt;
  sketch::ViewRays rays(view());
  blobtree::Vec2 q = rays.project(centre(b));
  if (!std::isfinite(q.x) || !std::isfinite(q.y)) return std::nullopt;
  return P2{q.x, q.y};
}

bool Modeler::handleHit(P2 p) const {
  std::optional<P2> h = handlePos();
  return h && distance(*h, p) <= kHandleRadius + 6;
}

void Modeler::beginDrag(P2 p) {
  drag_ = Drag{};
  drag_.node = tree_.selected();
  drag_.start = p;
  drag_.anchor = centre(doc_.tree().worldBounds(drag_.node));
  drag_.t0 = doc_.tree().node(drag_.node).transform.value_or(blobtree::Transform{});
  // World deltas become deltas of the node's own translation, which lives in its parent's
  // frame: undo the linear parts of the ancestors' transforms (warps above are not undone).
  blobtree::Affine toWorld;
  for (NodeId a = doc_.tree().parentOf(drag_.node); a != blobtree::kNoNode; a = doc_.tree().parentOf(a))
    if (const auto& t = doc_.tree().node(a).transform) toWorld = t->matrix() * toWorld;
  drag_.worldToParent = toWorld.linear.inverse();
}

void Modeler::moveDrag(P2 p) {
  // View-plane translation: the anchor follows the pointer on the plane through it that
  // faces the viewer. The drag's edits are one undo group, opened at its first move.
  if (!doc_.tree().contains(drag_.node)) return;
  sketch::ViewRays rays(view());
  Vec3 d = rays.onViewPlane(p.x, p.y, drag_.anchor) - rays.onViewPlane(drag_.start.x, drag_.start.y, drag_.anchor);
  blobtree::Transform t = drag_.t0;
  t.translate = t.translate + drag_.worldToParent * d;
  try {
    if (!drag_.open) doc_.history().beginGroup("move"), drag_.open = true;
    doc_.changed(doc_.history().setTransform(drag_.node, t).dirty);
    drag_.moved = true;
  } catch (const Error& e) {
    report(e.what());
  }
}

void Modeler::endDrag(const std::vector<sketch::StrokeSample>& gesture) {
  if (drag_.open) {
    doc_.history().endGroup();
    setStatus("Moved #" + std::to_string(drag_.node) + " (one undo step).");
  }
  // A press and release on the handle without a drag is a tap on the model.
  if (!drag_.moved && isTap(gesture)) tapSelect(drag_.start);
  drag_ = Drag{};
}

void Modeler::drawHandle(ImDrawList* dl) const {
  // The move handle: a ring with four arrowheads at the selection's centre.
  std::optional<P2> h = handlePos();
  if (!h) return;
  const ImVec2 c(float(h->x), float(h->y));
  const float r = float(kHandleRadius);
  const ImU32 col = owner_ == Owner::Handle ? IM_COL32(230, 120, 30, 255) : IM_COL32(40, 90, 200, 235);
  dl->AddCircleFilled(c, r, IM_COL32(255, 255, 255, 150));
  dl->AddCircle(c, r, col, 32, 2.5f);
  for (int i = 0; i < 4; ++i) {
    const float dx = i == 0 ? 1.f : i == 1 ? -1.f : 0.f, dy = i == 2 ? 1.f : i == 3 ? -1.f : 0.f;
    const ImVec2 tip(c.x + dx * (r + 9), c.y + dy * (r + 9));
    const ImVec2 a(c.x + dx * (r + 2) - dy * 5, c.y + dy * (r + 2) + dx * 5), b(c.x + dx * (r + 2) + dy * 5, c.y + dy * (r + 2) - dx * 5);
    dl->AddTriangleFilled(tip, a, b, col);
  }
}

}  // namespace blot::app::gui
