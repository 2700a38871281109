// On-screen navigation for one pointer (no modifier keys, no right button), in the style of
// ShapeShop's and CrossY's large widgets: a column at the right edge with an orbit disc
// (drag in it to turn the model), a zoom bar (drag right to come closer), a pan pad (drag to
// slide the view), and buttons for the front, side and top views, framing, undo and redo.
// The mouse wheel and keys are accelerators for the same operations.
#pragma once

#include <optional>
#include <string>

#include "geometry.h"

struct ImDrawList;

namespace blot::app::gui {

enum class NavPart { None, Orbit, Zoom, Pan, Front, Side, Top, Fit, Undo, Redo };

class NavWidgets {
 public:
  static constexpr double kColumn = 170;  // width of the column at the right edge

  // Lays the column out at the right edge of a window, between `top` and `bottom`.
  void layout(double width, double top, double bottom);
  NavPart hit(P2 p) const;
  // The free canvas left of the column.
  double left() const { return column_.x0; }

  // Pointer gestures: press on a part, drag, release. A drag returns its camera motion;
  // a release on the button it was pressed on returns that button.
  void press(NavPart part, P2 p) { active_ = part, last_ = p, start_ = p; }
  struct Drag {
    NavPart part = NavPart::None;
    double dx = 0, dy = 0;  // pixels since the last event
  };
  Drag move(P2 p);
  NavPart release(P2 p);
  NavPart active() const { return active_; }

  // Draws the column; `canUndo`/`canRedo` dim the buttons.
  void draw(ImDrawList* dl, P2 pointer, bool canUndo, bool canRedo) const;

 private:
  Rect column_, zoom_, pan_, front_, side_, top_, fit_, undo_, redo_;
  P2 orbitCenter_;
  double orbitRadius_ = 70;
  NavPart active_ = NavPart::None;
  P2 last_, start_;
};

}  // namespace blot::app::gui
