// The live pen-and-ink preview: while it is on, the canvas shows the model as `blot ink`
// draws it (npr::drawInk with the scene's style) from the current view. Drawings are made on
// a thread of their own from a copy of the scene, one at a time, through one npr::InkSession,
// so that a view change redraws only what depends on the view (the model's mesh, particles
// and creases are kept); the visibility rays are cast against the mesh worker's mesh when it
// is given. When the model or the view changed since the last drawing, the next is started as
// soon as the running one is done, and meanwhile the shaded mesh is shown (a drawing from
// another view would not fit).
#pragma once

#include <cstdint>
#include <future>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "blot/blobtree/scene.h"
#include "blot/npr/ink.h"
#include "blot/npr/strokes.h"
#include "blot/polygonize/mesh.h"

namespace blot::app::gui {

class InkPreview {
 public:
  ~InkPreview();  // waits for a drawing in progress

  // What a drawing depends on: the document's revision, the camera and the window size.
  struct Key {
    std::uint64_t revision = 0;
    blobtree::Camera camera;
    int width = 0, height = 0;
    bool operator==(const Key&) const = default;
  };

  // Starts a drawing for `key` unless one is running or the shown one is for `key`.
  // `mesh`, when given, is a mesh of this scene's tree at `meshResolution`.
  void update(const blobtree::Scene& scene, const std::string& file, const Key& key, int meshResolution,
              std::shared_ptr<const polygonize::Mesh> mesh = nullptr);
  // Whether the last finished drawing kept the model's stages from the one before.
  bool keptModel() const { return keptModel_; }
  // Picks up a finished drawing; returns an error message if it failed ("" otherwise).
  std::string poll();
  bool busy() const { return running_.valid(); }
  // The strokes of the drawing shown when it is for `key`, else nothing.
  const std::vector<npr::Stroke>* strokesFor(const Key& key) const;
  std::size_t strokeCount() const { return strokes_.size(); }
  double milliseconds() const { return ms_; }

 private:
  struct Result {
    std::vector<npr::Stroke> strokes;
    std::string error;
    double ms = 0;
    bool keptModel = false;
  };
  std::shared_ptr<npr::InkSession> session_ = std::make_shared<npr::InkSession>();  // used by one drawing at a time
  bool keptModel_ = false;
  std::future<Result> running_;
  Key runningKey_;
  std::optional<Key> shown_;
  std::vector<npr::Stroke> strokes_;
  double ms_ = 0;
};

}  // namespace blot::app::gui
