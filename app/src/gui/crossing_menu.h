// The suggestion menu that appears when a closed stroke is released (ShapeShop's suggestive
// interface, seed paper §4): what the contour can become — inflate, sweep, revolve, and
// blend or cut when it was drawn over the model, or another contour of the last primitive.
//
// It is a CrossY option box (Apitz & Guimbretière, UIST 2004; ALGORITHMS.md §5): targets
// stacked vertically, each a large labelled box whose left edge is a target line. A pointer
// stroke that crosses a target line fires it (each pen segment is intersected with each
// line; the sign of the cross product tells the sides), so one drag chooses without aiming
// at a point; a tap inside a box works too. Targets are 48 px tall (about 12 mm at 100 dpi).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "blot/sketch/stroke_file.h"
#include "geometry.h"

struct ImDrawList;
struct ImFont;

namespace blot::app::gui {

struct MenuTarget {
  sketch::Action action = sketch::Action::Inflate;
  bool tube = false;  // the "Tube" target of an open stroke (surface_tube.cpp), not an action
  std::string label, hint;
  Rect box;
  P2 lineA, lineB;  // the target line (the box's left edge)
};

class CrossingMenu {
 public:
  static constexpr double kWidth = 190, kHeight = 48, kGap = 10, kOffset = 44;

  // Opens next to the stroke's box, inside `area` (the free part of the window).
  // With `tube`, the first column is one "Tube" target (an open stroke on a relief: a crease,
  // a refine curve, or a tube along the surface).
  void open(const std::vector<sketch::Action>& actions, const Rect& strokeBox, const Rect& area, bool tube = false);
  void close() { targets_.clear(); }
  bool isOpen() const { return !targets_.empty(); }

  // The target crossed by the pointer segment a-b, if any.
  const MenuTarget* crossed(P2 a, P2 b) const;
  // The target whose box holds p.
  const MenuTarget* at(P2 p) const;
  const MenuTarget* find(sketch::Action a) const;
  const std::vector<MenuTarget>& targets() const { return targets_; }

  void draw(ImDrawList* dl, ImFont* font, P2 pointer) const;

 private:
  std::vector<MenuTarget> targets_;
};

// Label and one-line hint of an action as the menu shows it.
std::string actionLabel(sketch::Action a);

}  // namespace blot::app::gui
