#include "nav_widgets.h"

#include <imgui.h>

#include <cmath>

namespace blot::app::gui {

void NavWidgets::layout(double width, double top, double bottom) {
  const double x0 = width - kColumn, pad = 12, w = kColumn - 2 * pad;
  column_ = {x0, top, width, bottom};
  double y = top + 10;
  orbitRadius_ = 0.5 * w;
  orbitCenter_ = {x0 + kColumn / 2, y + orbitRadius_};
  y += 2 * orbitRadius_ + 14;
  zoom_ = {x0 + pad, y, x0 + pad + w, y + 48};
  y += 48 + 10;
  pan_ = {x0 + pad, y, x0 + pad + w, y + 96};
  y += 96 + 14;
  const double half = 0.5 * (w - 8);
  front_ = {x0 + pad, y, x0 + pad + half, y + 44};
  side_ = {x0 + pad + half + 8, y, x0 + pad + w, y + 44};
  y += 44 + 8;
  top_ = {x0 + pad, y, x0 + pad + half, y + 44};
  fit_ = {x0 + pad + half + 8, y, x0 + pad + w, y + 44};
  y += 44 + 14;
  undo_ = {x0 + pad, y, x0 + pad + half, y + 48};
  redo_ = {x0 + pad + half + 8, y, x0 + pad + w, y + 48};
}

NavPart NavWidgets::hit(P2 p) const {
  if (!column_.contains(p)) return NavPart::None;
  if (distance(p, orbitCenter_) <= orbitRadius_) return NavPart::Orbit;
  const std::pair<const Rect*, NavPart> parts[] = {{&zoom_, NavPart::Zoom}, {&pan_, NavPart::Pan},
                                                   {&front_, NavPart::Front}, {&side_, NavPart::Side},
                                                   {&top_, NavPart::Top},   {&fit_, NavPart::Fit},
                                                   {&undo_, NavPart::Undo}, {&redo_, NavPart::Redo}};
  for (const auto& [r, part] : parts)
    if (r->contains(p)) return part;
  return NavPart::None;
}

NavWidgets::Drag NavWidgets::move(P2 p) {
  Drag d;
  if (active_ == NavPart::Orbit || active_ == NavPart::Zoom || active_ == NavPart::Pan) {
    d.part = active_;
    d.dx = p.x - last_.x, d.dy = p.y - last_.y;
  }
  last_ = p;
  return d;
}

NavPart NavWidgets::release(P2 p) {
  NavPart a = active_;
  active_ = NavPart::None;
  // Buttons fire when the pointer is lifted over the button it went down on.
  if (a == NavPart::Orbit || a == NavPart::Zoom || a == NavPart::Pan || hit(p) != a) return NavPart::None;
  return a;
}

namespace {

void button(ImDrawList* dl, const Rect& r, const char* label, bool hot, bool enabled) {
  const ImVec2 a(float(r.x0), float(r.y0)), b(float(r.x1), float(r.y1));
  dl->AddRectFilled(a, b, hot && enabled ? IM_COL32(255, 250, 235, 240) : IM_COL32(245, 246, 250, enabled ? 225 : 120), 7);
  dl->AddRect(a, b, IM_COL32(60, 70, 90, enabled ? 190 : 80), 7, 0, 1.5f);
  ImVec2 ts = ImGui::CalcTextSize(label);
  dl->AddText(ImVec2(0.5f * (a.x + b.x - ts.x), 0.5f * (a.y + b.y - ts.y)),
              enabled ? IM_COL32(25, 30, 40, 255) : IM_COL32(25, 30, 40, 110), label);
}

// A closed polyline through 48 points of an axis-aligned ellipse.
void ellipse(ImDrawList* dl, ImVec2 c, float rx, float ry, ImU32 col) {
  ImVec2 pts[48];
  for (int i = 0; i < 48; ++i) {
    const float a = float(i) * 6.2831853f / 48.f;
    pts[i] = ImVec2(c.x + rx * std::cos(a), c.y + ry * std::sin(a));
  }
  dl->AddPolyline(pts, 48, col, ImDrawFlags_Closed, 1.5f);
}

}  // namespace

void NavWidgets::draw(ImDrawList* dl, P2 pointer, bool canUndo, bool canRedo) const {
  const NavPart hot = active_ != NavPart::None ? active_ : hit(pointer);
  dl->AddRectFilled(ImVec2(float(column_.x0), float(column_.y0)), ImVec2(float(column_.x1), float(column_.y1)),
                    IM_COL32(40, 46, 58, 70));
  // Orbit disc: a ring with its axes, brighter while in use.
  const ImVec2 c(float(orbitCenter_.x), float(orbitCenter_.y));
  const float r = float(orbitRadius_);
  dl->AddCircleFilled(c, r, hot == NavPart::Orbit ? IM_COL32(255, 250, 235, 200) : IM_COL32(245, 246, 250, 150), 48);
  dl->AddCircle(c, r, IM_COL32(60, 70, 90, 200), 48, 2.f);
  ellipse(dl, c, r * 0.98f, r * 0.35f, IM_COL32(60, 70, 90, 110));
  ellipse(dl, c, r * 0.35f, r * 0.98f, IM_COL32(60, 70, 90, 110));
  const char* orbit = "orbit";
  ImVec2 ts = ImGui::CalcTextSize(orbit);
  dl->AddText(ImVec2(c.x - ts.x / 2, c.y - ts.y / 2), IM_COL32(25, 30, 40, 230), orbit);
  // Zoom bar: "-" at the left, "+" at the right.
  button(dl, zoom_, "-   zoom   +", hot == NavPart::Zoom, true);
  // Pan pad with arrows at its edges.
  button(dl, pan_, "pan", hot == NavPart::Pan, true);
  const ImVec2 pc(float(pan_.center().x), float(pan_.center().y));
  const float hx = float(pan_.width() / 2 - 10), hy = float(pan_.height() / 2 - 8);
  const ImU32 ac = IM_COL32(60, 70, 90, 150);
  dl->AddTriangleFilled(ImVec2(pc.x - hx, pc.y), ImVec2(pc.x - hx + 10, pc.y - 7), ImVec2(pc.x - hx + 10, pc.y + 7), ac);
  dl->AddTriangleFilled(ImVec2(pc.x + hx, pc.y), ImVec2(pc.x + hx - 10, pc.y + 7), ImVec2(pc.x + hx - 10, pc.y - 7), ac);
  dl->AddTriangleFilled(ImVec2(pc.x, pc.y - hy), ImVec2(pc.x + 7, pc.y - hy + 10), ImVec2(pc.x - 7, pc.y - hy + 10), ac);
  dl->AddTriangleFilled(ImVec2(pc.x, pc.y + hy), ImVec2(pc.x - 7, pc.y + hy - 10), ImVec2(pc.x + 7, pc.y + hy - 10), ac);
  button(dl, front_, "Front", hot == NavPart::Front, true);
  button(dl, side_, "Side", hot == NavPart::Side, true);
  button(dl, top_, "Top", hot == NavPart::Top, true);
  button(dl, fit_, "Fit", hot == NavPart::Fit, true);
  button(dl, undo_, "Undo", hot == NavPart::Undo, canUndo);
  button(dl, redo_, "Redo", hot == NavPart::Redo, canRedo);
}

}  // namespace blot::app::gui
