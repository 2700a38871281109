// The modeler's window: GLFW with an OpenGL 3.3 core context and Dear ImGui (its GLFW and
// OpenGL3 backends). Pointer callbacks feed the InputQueue (input.h) instead of ImGui; each
// frame the queue's pointer state is handed to ImGui, so live and replayed input take one
// path. Keyboard and text go to ImGui through its backend.
#pragma once

#include <string>

#include "blot/blobtree/error.h"
#include "input.h"

struct GLFWwindow;
struct ImFont;

namespace blot::app::gui {

// No window could be opened (no display, no OpenGL 3.3).
struct NoWindow : Error {
  using Error::Error;
};

class Window {
 public:
  // Opens a window of `width` x `height` screen pixels. Throws NoWindow when GLFW or the
  // context cannot be had (the caller falls back to the headless output).
  // `vsync` waits for the display's refresh at each swap (off for replays at full speed).
  Window(int width, int height, const std::string& title, InputQueue& queue, bool vsync = true);
  ~Window();
  Window(const Window&) = delete;
  Window& operator=(const Window&) = delete;

  bool shouldClose() const;
  void requestClose();
  void setTitle(const std::string& title);
  void poll(bool wait);  // processes window events; `wait` sleeps until one (or 50 ms)
  // Ends a poll(true) that is waiting, from any thread (while a window exists).
  static void wake();
  // Starts an ImGui frame with the pointer state of `in`.
  void beginFrame(const FrameInput& in, bool imguiGetsButton, double wheel);
  void endFrame();  // renders ImGui's draw data (call before swap)
  void swap();

  int width() const { return width_; }    // window (event) pixels
  int height() const { return height_; }
  int fbWidth() const { return fbWidth_; }  // framebuffer pixels
  int fbHeight() const { return fbHeight_; }
  double time() const;  // seconds since the window opened

  ImFont* largeFont() const { return large_; }
  GLFWwindow* handle() const { return window_; }

 private:
  friend struct WindowCallbacks;
  GLFWwindow* window_ = nullptr;
  InputQueue& queue_;
  int width_ = 0, height_ = 0, fbWidth_ = 0, fbHeight_ = 0;
  double t0_ = 0;
  ImFont* large_ = nullptr;
  bool imgui_ = false;
};

}  // namespace blot::app::gui
