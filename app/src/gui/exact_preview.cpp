#include "exact_preview.h"

#include <chrono>
#include <utility>

#include "blot/blobtree/error.h"
#include "blot/render/renderer.h"

namespace blot::app::gui {

ExactPreview::~ExactPreview() {
  if (cancel_) *cancel_ = true;
  if (running_.valid()) running_.wait();
}

void ExactPreview::update(const blobtree::Scene& scene, const Key& key) {
  cancelUnless(key);  // superseded: stop it, start afresh after
  if (running_.valid()) return;
  if (shown_ && *shown_ == key && full_) return;
  // Coarse first (a quarter of each side), the full size once the coarse one is shown.
  const bool full = shown_ && *shown_ == key;
  runningKey_ = key, runningFull_ = full;
  cancel_ = std::make_shared<std::atomic<bool>>(false);
  blobtree::Scene s = scene;
  s.camera = key.camera;
  running_ = std::async(std::launch::async, [s = std::move(s), key, full, cancel = cancel_] {
    Result r;
    const auto start = std::chrono::steady_clock::now();
    try {
      render::RenderOptions o;
      o.exact = true;
      o.width = full ? key.width : std::max(1, key.width / 4);
      o.height = full ? key.height : std::max(1, key.height / 4);
      o.progress = [cancel](double) { return !*cancel; };
      r.image = render::renderScene(s, o);
    } catch (const std::exception& e) {
      if (*cancel) r.cancelled = true;
      else r.error = e.what();
    }
    r.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return r;
  });
}

void ExactPreview::cancelUnless(const std::optional<Key>& key) {
  if (running_.valid() && !(key && runningKey_ == *key)) *cancel_ = true;
}

std::string ExactPreview::poll() {
  if (!running_.valid() || running_.wait_for(std::chrono::seconds(0)) != std::future_status::ready) return {};
  Result r = running_.get();
  if (r.cancelled) return {};
  // A failed render counts as shown (no image), so it is not retried until something changes.
  shown_ = runningKey_;
  full_ = runningFull_ || !r.error.empty();
  image_ = std::move(r.image);
  fresh_ = true;
  ms_ = r.ms;
  return r.error;
}

const render::Image* ExactPreview::imageFor(const Key& key) const {
  return shown_ && *shown_ == key && image_.width > 0 ? &image_ : nullptr;
}

}  // namespace blot::app::gui
