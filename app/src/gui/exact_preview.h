// The progressive exact render: while it is on, the canvas shows the exact field ray traced
// (render::Renderer's exact path) from the current view, first at a quarter of the window's
// size (a sixteenth of the pixels), then at full size. Renders run on a thread of their own
// from a copy of the scene, one at a time; a change of the model or the view cancels the one
// in progress (through the renderer's progress hook) and the next starts again coarse.
#pragma once

#include <atomic>
#include <future>
#include <memory>
#include <optional>
#include <string>

#include "blot/blobtree/scene.h"
#include "blot/render/image.h"
#include "ink_preview.h"

namespace blot::app::gui {

class ExactPreview {
 public:
  using Key = InkPreview::Key;  // the document's revision, the camera and the window size
  ~ExactPreview();              // cancels a render in progress and waits for it

  // Starts the next stage for `key` (coarse, then full) unless one is running; a running one
  // for another key is cancelled.
  void update(const blobtree::Scene& scene, const Key& key);
  // Cancels a running render that is not for `key` (or any, without a key): the model or the
  // view moved on, or the exact render was turned off.
  void cancelUnless(const std::optional<Key>& key);
  // Picks up a finished stage; returns an error message if it failed ("" otherwise).
  std::string poll();
  bool busy() const { return running_.valid(); }
  // The sharpest finished image for `key`, else nothing; whether it is the full-size one.
  const render::Image* imageFor(const Key& key) const;
  // The full-size render (or its failure) for `key` is in: nothing more will come for it.
  bool settledFor(const Key& key) const { return shown_ && *shown_ == key && full_ && !running_.valid(); }
  // A new image since the last call (the canvas uploads it once).
  bool takeNew() { return std::exchange(fresh_, false); }
  double milliseconds() const { return ms_; }

 private:
  struct Result {
    render::Image image;
    std::string error;
    bool cancelled = false;
    double ms = 0;
  };
  std::future<Result> running_;
  std::shared_ptr<std::atomic<bool>> cancel_;
  Key runningKey_;
  bool runningFull_ = false;
  std::optional<Key> shown_;
  bool full_ = false, fresh_ = false;
  render::Image image_;
  double ms_ = 0;
};

}  // namespace blot::app::gui
