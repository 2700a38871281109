#include "crossing_menu.h"

#include <imgui.h>

#include <algorithm>

namespace blot::app::gui {

using sketch::Action;

std::string actionLabel(Action a) {
  switch (a) {
    case Action::Inflate: return "Inflate";
    case Action::Sweep: return "Sweep";
    case Action::Revolve: return "Revolve";
    case Action::Blend: return "Blend on";
    case Action::Cut: return "Cut";
    case Action::Contour: return "Hole / piece";
    case Action::ReliefBoundary: return "Relief";
    case Action::SoftBump: return "Soft bump";
    case Action::HardBump: return "Hard bump";
    case Action::FeatureLine: return "Crease";
    case Action::Refine: return "Refine";
    case Action::SelectBoundary: return "Select edge";
    case Action::Align: return "Align";
    case Action::Oversketch: return "Oversketch";
    case Action::Surface: return "Surface";
    case Action::Axis: return "Axis";
    case Action::Erase: return "Erase";
    case Action::PatchStroke: return "Surface patch";
  }
  return "?";
}

namespace {

std::string actionHint(Action a) {
  switch (a) {
    case Action::Inflate: return "blobby volume";
    case Action::Sweep: return "extrude into the view";
    case Action::Revolve: return "turn about the vertical";
    case Action::Blend: return "smoothly onto the part";
    case Action::Cut: return "remove from the part";
    case Action::Contour: return "of the last shape";
    case Action::ReliefBoundary: return "height field (or its hole)";
    case Action::SoftBump: return "rounder inside the relief";
    case Action::HardBump: return "raised with a sharp rim";
    case Action::FeatureLine: return "a ridge line on the relief";
    case Action::Refine: return "relief edge heights";
    case Action::SelectBoundary: return "for refine or align";
    case Action::Align: return "selected edge onto this";
    case Action::Oversketch: return "redraw the contour";
    case Action::Surface: return "detail along the surface";
    case Action::Axis: return "turn the profile about this";
    case Action::Erase: return "remove the part";
    case Action::PatchStroke: return "fit with the strokes near it";
  }
  return "";
}

}  // namespace

void CrossingMenu::open(const std::vector<Action>& actions, const Rect& strokeBox, const Rect& area, bool tube) {
  targets_.clear();
  if (actions.empty() && !tube) return;
  // The relief actions (seed 000) go in a second column on the stroke's other side, so the
  // first column's layout does not depend on them and no drag to one column crosses the other.
  std::vector<Action> primary, relief;
  for (Action a : actions) (sketch::isReliefAction(a) ? relief : primary).push_back(a);
  if (primary.empty() && !tube) primary.swap(relief);
  // 1. Beside the stroke: to its right if the column fits, else to its left; the space
  //    before the target lines stays free so a drag can start there.
  auto column = [&](const std::vector<Action>& list, double x) {
    const std::size_t count = list.size() + (tube && &list == &primary ? 1 : 0);
    const double total = double(count) * kHeight + double(count - 1) * kGap;
    double y = strokeBox.center().y - 0.5 * total;
    y = std::clamp(y, area.y0 + 8, std::max(area.y0 + 8, area.y1 - total - 8));
    // 2. One target per action, stacked (an exclusive option box).
    if (tube && &list == &primary) {
      MenuTarget t;
      t.tube = true;
      t.label = "Tube";
      t.hint = "along the surface";
      t.box = {x, y, x + kWidth, y + kHeight};
      t.lineA = {x, y}, t.lineB = {x, y + kHeight};
      targets_.push_back(t);
      y += kHeight + kGap;
    }
    for (Action a : list) {
      MenuTarget t;
      t.action = a;
      t.label = actionLabel(a);
      t.hint = actionHint(a);
      t.box = {x, y, x + kWidth, y + kHeight};
      t.lineA = {x, y}, t.lineB = {x, y + kHeight};
      targets_.push_back(t);
      y += kHeight + kGap;
    }
  };
  double x = strokeBox.x1 + kOffset;
  const bool right = x + kWidth <= area.x1;
  if (!right) x = strokeBox.x0 - kOffset - kWidth;
  x = std::clamp(x, area.x0 + kOffset + 16, std::max(area.x0 + kOffset + 16, area.x1 - kWidth));
  column(primary, x);
  if (!relief.empty()) {
    double xr = right ? strokeBox.x0 - kOffset - kWidth : strokeBox.x1 + kOffset;
    xr = std::clamp(xr, area.x0 + kOffset + 16, std::max(area.x0 + kOffset + 16, area.x1 - kWidth));
    column(relief, xr);
  }
}

const MenuTarget* CrossingMenu::crossed(P2 a, P2 b) const {
  for (const MenuTarget& t : targets_)
    if (segmentsCross(a, b, t.lineA, t.lineB)) return &t;
  return nullptr;
}

const MenuTarget* CrossingMenu::at(P2 p) const {
  for (const MenuTarget& t : targets_)
    if (t.box.contains(p)) return &t;
  return nullptr;
}

const MenuTarget* CrossingMenu::find(Action a) const {
  for (const MenuTarget& t : targets_)
    if (t.action == a) return &t;
  return nullptr;
}

void CrossingMenu::draw(ImDrawList* dl, ImFont* font, P2 pointer) const {
  for (const MenuTarget& t : targets_) {
    const bool hot = t.box.contains(pointer);
    const ImVec2 a(float(t.box.x0), float(t.box.y0)), b(float(t.box.x1), float(t.box.y1));
    dl->AddRectFilled(ImVec2(a.x + 3, a.y + 4), ImVec2(b.x + 3, b.y + 4), IM_COL32(0, 0, 0, 40), 8);
    dl->AddRectFilled(a, b, hot ? IM_COL32(255, 250, 235, 250) : IM_COL32(250, 250, 252, 235), 8);
    dl->AddRect(a, b, IM_COL32(60, 70, 90, 200), 8, 0, 1.5f);
    // The target line, thick and coloured, with an arrow showing the crossing direction.
    dl->AddLine(ImVec2(a.x, a.y + 4), ImVec2(a.x, b.y - 4), IM_COL32(220, 110, 40, 255), 7);
    const float my = 0.5f * (a.y + b.y);
    dl->AddTriangleFilled(ImVec2(a.x - 26, my - 7), ImVec2(a.x - 12, my), ImVec2(a.x - 26, my + 7),
                          IM_COL32(220, 110, 40, 160));
    const float big = font ? font->FontSize : 20.f;
    dl->AddText(font, big, ImVec2(a.x + 16, a.y + 4), IM_COL32(25, 30, 40, 255), t.label.c_str());
    dl->AddText(nullptr, ImGui::GetFontSize() * 0.85f, ImVec2(a.x + 16, a.y + 6 + big),
                IM_COL32(90, 95, 110, 255), t.hint.c_str());
  }
}

}  // namespace blot::app::gui
