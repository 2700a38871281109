#include "ink_preview.h"

#include <chrono>

#include "blot/blobtree/error.h"
#include "blot/npr/ink.h"

namespace blot::app::gui {

InkPreview::~InkPreview() {
  if (running_.valid()) running_.wait();
}

void InkPreview::update(const blobtree::Scene& scene, const std::string& file, const Key& key, int meshResolution,
                        std::shared_ptr<const polygonize::Mesh> mesh) {
  if (running_.valid() || (shown_ && *shown_ == key)) return;
  runningKey_ = key;
  // The drawing's own copy of the scene, seen from the current camera.
  blobtree::Scene s = scene;
  s.camera = key.camera;
  running_ = std::async(std::launch::async, [s = std::move(s), file, key, meshResolution, mesh = std::move(mesh),
                                             session = session_] {
    Result r;
    const auto start = std::chrono::steady_clock::now();
    try {
      npr::InkOptions o;
      o.width = key.width, o.height = key.height;
      o.meshResolution = meshResolution;
      npr::applyStyle(s.style, o, file);
      if (!s.tree.empty()) r.strokes = session->draw(s, o, mesh).strokes;
      r.keptModel = session->keptModel();
    } catch (const std::exception& e) {
      r.error = e.what();
    }
    r.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return r;
  });
}

std::string InkPreview::poll() {
  if (!running_.valid() || running_.wait_for(std::chrono::seconds(0)) != std::future_status::ready) return {};
  Result r = running_.get();
  // A failed drawing counts as shown (empty), so it is not retried until something changes.
  shown_ = runningKey_;
  strokes_ = std::move(r.strokes);
  ms_ = r.ms;
  keptModel_ = r.keptModel;
  return r.error;
}

const std::vector<npr::Stroke>* InkPreview::strokesFor(const Key& key) const {
  return shown_ && *shown_ == key ? &strokes_ : nullptr;
}

}  // namespace blot::app::gui
