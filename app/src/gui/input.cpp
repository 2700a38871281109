#include "input.h"

namespace blot::app::gui {

FrameInput InputQueue::nextFrame() {
  FrameInput f;
  using K = PointerEvent::Kind;
  while (!queue_.empty()) {
    PointerEvent e = queue_.front();
    const bool transition = e.kind == K::Press || e.kind == K::Release;
    if (transition) {
      // A press or release is a frame of its own...
      if (!f.events.empty()) break;
      // ...after one that brings the pointer to where it happens.
      if (!known_ || e.x != x_ || e.y != y_) {
        PointerEvent m = e;
        m.kind = K::Move;
        m.t_ms = e.t_ms;
        f.events.push_back(m);
        x_ = e.x, y_ = e.y, known_ = true;
        break;
      }
      // A press while down (or a release while up) is dropped: one pointer, one button.
      queue_.pop_front();
      if ((e.kind == K::Press) == down_) continue;
      down_ = e.kind == K::Press;
      f.events.push_back(e);
      break;
    }
    queue_.pop_front();
    if (e.kind == K::Move) x_ = e.x, y_ = e.y, known_ = true;
    f.events.push_back(e);
  }
  f.pointerKnown = known_;
  f.x = x_, f.y = y_;
  f.down = down_;
  return f;
}

}  // namespace blot::app::gui
