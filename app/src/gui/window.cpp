#include "window.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_opengl3.h>

#include <filesystem>

#include "blot/blobtree/error.h"

namespace blot::app::gui {

namespace {

std::string glfwError;

Window* self(GLFWwindow* w) { return static_cast<Window*>(glfwGetWindowUserPointer(w)); }

}  // namespace

struct WindowCallbacks {
  // Pointer callbacks: window pixels and the window's clock into the input queue.
  static void cursor(GLFWwindow* w, double x, double y) {
    Window* s = self(w);
    s->queue_.push({PointerEvent::Kind::Move, x, y, 1000 * s->time(), 0});
  }
  static void button(GLFWwindow* w, int button, int action, int) {
    if (button != GLFW_MOUSE_BUTTON_LEFT) return;  // one pointer: the primary button only
    Window* s = self(w);
    double x = 0, y = 0;
    glfwGetCursorPos(w, &x, &y);
    s->queue_.push({action == GLFW_PRESS ? PointerEvent::Kind::Press : PointerEvent::Kind::Release, x, y,
                    1000 * s->time(), 0});
  }
  static void scroll(GLFWwindow* w, double, double dy) {
    Window* s = self(w);
    double x = 0, y = 0;
    glfwGetCursorPos(w, &x, &y);
    s->queue_.push({PointerEvent::Kind::Wheel, x, y, 1000 * s->time(), dy});
  }
};

Window::Window(int width, int height, const std::string& title, InputQueue& queue, bool vsync) : queue_(queue) {
  glfwSetErrorCallback([](int, const char* msg) { glfwError = msg ? msg : "unknown error"; });
  if (!glfwInit()) throw NoWindow("cannot open a window: " + glfwError);
  // 1. An OpenGL 3.3 core context (Mesa's llvmpipe gives one under Xvfb).
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  window_ = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
  if (!window_) {
    glfwTerminate();
    throw NoWindow("cannot open an OpenGL 3.3 window: " + glfwError);
  }
  glfwMakeContextCurrent(window_);
  glfwSwapInterval(vsync ? 1 : 0);
  glfwSetWindowUserPointer(window_, this);
  glfwGetWindowSize(window_, &width_, &height_);
  glfwGetFramebufferSize(window_, &fbWidth_, &fbHeight_);
  t0_ = glfwGetTime();
  // 2. Dear ImGui with its backends; then the pointer callbacks are taken over (the
  //    backend keeps the keyboard and text callbacks).
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;  // the layout is fixed; nothing to remember
  ImGui::StyleColorsLight();
  ImGuiStyle& st = ImGui::GetStyle();
  st.WindowRounding = 6, st.FrameRounding = 4, st.GrabRounding = 4, st.WindowBorderSize = 1;
  st.FramePadding = ImVec2(6, 4), st.ItemSpacing = ImVec2(8, 6);
  const char* sans = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
  std::error_code ec;
  if (std::filesystem::exists(sans, ec)) {
    io.Fonts->AddFontFromFileTTF(sans, 16.f);
    large_ = io.Fonts->AddFontFromFileTTF(sans, 22.f);
  } else {
    io.Fonts->AddFontDefault();
  }
  ImGui_ImplGlfw_InitForOpenGL(window_, true);
  ImGui_ImplOpenGL3_Init("#version 330 core");
  imgui_ = true;
  glfwSetCursorPosCallback(window_, WindowCallbacks::cursor);
  glfwSetMouseButtonCallback(window_, WindowCallbacks::button);
  glfwSetScrollCallback(window_, WindowCallbacks::scroll);
}

Window::~Window() {
  if (imgui_) {
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
  }
  if (window_) glfwDestroyWindow(window_);
  glfwTerminate();
}

bool Window::shouldClose() const { return glfwWindowShouldClose(window_); }
void Window::requestClose() { glfwSetWindowShouldClose(window_, GLFW_TRUE); }
void Window::setTitle(const std::string& title) { glfwSetWindowTitle(window_, title.c_str()); }
double Window::time() const { return glfwGetTime() - t0_; }
void Window::swap() { glfwSwapBuffers(window_); }

void Window::wake() { glfwPostEmptyEvent(); }

void Window::poll(bool wait) {
  if (wait) glfwWaitEventsTimeout(0.05);
  else glfwPollEvents();
  glfwGetWindowSize(window_, &width_, &height_);
  glfwGetFramebufferSize(window_, &fbWidth_, &fbHeight_);
}

void Window::beginFrame(const FrameInput& in, bool imguiGetsButton, double wheel) {
  ImGui_ImplOpenGL3_NewFrame();
  ImGui_ImplGlfw_NewFrame();
  // The backend polled the OS pointer; the queue's state replaces it (live and replay alike).
  ImGuiIO& io = ImGui::GetIO();
  io.MousePos = in.pointerKnown ? ImVec2(float(in.x), float(in.y)) : ImVec2(-FLT_MAX, -FLT_MAX);
  for (bool& d : io.MouseDown) d = false;
  io.MouseDown[0] = imguiGetsButton && in.down;
  io.MouseWheel = float(wheel);
  io.MouseWheelH = 0;
  ImGui::NewFrame();
}

void Window::endFrame() {
  ImGui::Render();
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
}

}  // namespace blot::app::gui
