// A one-line progress bar on stderr, shown only when stderr is a terminal (DESIGN.md: long
// commands show progress on a terminal and stay quiet otherwise).
#pragma once

#include <unistd.h>

#include <cstdio>
#include <string>

namespace blot::app {

class ProgressBar {
 public:
  ProgressBar(std::string label, bool enabled)
      : label_(std::move(label)), enabled_(enabled && ::isatty(STDERR_FILENO)) {}
  ~ProgressBar() { finish(); }

  void update(double fraction) {
    if (!enabled_) return;
    int filled = int(fraction * kWidth + 0.5);
    if (filled == last_) return;
    last_ = filled;
    std::fprintf(stderr, "\r%s [%s%s] %3d%%", label_.c_str(), std::string(std::size_t(filled), '#').c_str(),
                 std::string(std::size_t(kWidth - filled), ' ').c_str(), int(fraction * 100 + 0.5));
    std::fflush(stderr);
    shown_ = true;
  }
  void finish() {
    if (shown_) std::fprintf(stderr, "\r%*s\r", kWidth + int(label_.size()) + 8, "");
    shown_ = false;
  }

 private:
  static constexpr int kWidth = 40;
  std::string label_;
  bool enabled_;
  bool shown_ = false;
  int last_ = -1;
};

}  // namespace blot::app
