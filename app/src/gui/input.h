// Pointer input: one pointer (mouse, pen or finger: no buttons but the primary one, no
// modifier keys), as events in window pixels (origin top left, y down) with a time stamp.
// Live GLFW callbacks and the session replay feed the same queue, and the same splitter
// cuts it into frames, so a replayed session goes through exactly the live input path.
#pragma once

#include <cstdint>
#include <deque>
#include <vector>

namespace blot::app::gui {

struct PointerEvent {
  enum class Kind : std::uint8_t { Press, Move, Release, Wheel };
  Kind kind = Kind::Move;
  double x = 0, y = 0;  // window pixels
  double t_ms = 0;      // since the session started (replay: the recorded time)
  double wheel = 0;     // Wheel: notches, positive away from the user (zoom in)
};

// The events of one frame: either a run of moves and wheel notches, or one press or one
// release at the pointer's current position (Dear ImGui 1.86 samples the button once per
// frame, and a widget must see the pointer hover before it is pressed).
struct FrameInput {
  std::vector<PointerEvent> events;
  bool pointerKnown = false;
  double x = 0, y = 0;  // the pointer after these events
  bool down = false;    // the button after these events
};

class InputQueue {
 public:
  void push(const PointerEvent& e) { queue_.push_back(e); }
  bool empty() const { return queue_.empty(); }
  std::size_t size() const { return queue_.size(); }

  // Takes the next frame's events (see FrameInput). A press or release away from the
  // pointer's position is preceded by a frame that moves the pointer there.
  FrameInput nextFrame();

  bool down() const { return down_; }

 private:
  std::deque<PointerEvent> queue_;
  bool known_ = false, down_ = false;
  double x_ = 0, y_ = 0;
};

}  // namespace blot::app::gui
