#include "document.h"

namespace blot::app::gui {

Document::Document() = default;

void Document::open(const std::string& path) {
  // A scene file (throws before anything changes).
  reset(blobtree::loadScene(path), path);
}

void Document::openScript(blobtree::Scene scene, const std::string& script) {
  // A script's scene has no file of its own: Save asks for a .json path.
  reset(std::move(scene), "");
  script_ = script;
}

void Document::reset(blobtree::Scene scene, std::string path) {
  scene_ = std::move(scene);  // the history keeps referring to scene_.tree
  history_.clear();
  sketcher_.reset();
  last_ = blobtree::kNoNode;
  path_ = std::move(path);
  script_.clear();
  ++revision_;
  savedRevision_ = revision_;
  dirty_ = Box3{};
  full_ = true;
}

void Document::save(const std::string& path, const blobtree::Camera& camera) {
  blobtree::Scene s = scene_;
  s.camera = camera;
  blobtree::saveScene(s, path);
  scene_.camera = camera;
  path_ = path;
  savedRevision_ = revision_;
}

sketch::SketchResult Document::sketch(sketch::SketchStroke stroke, std::size_t index, int width, int height,
                                      const blobtree::Camera& camera, NodeId selected) {
  // One sketcher per scene (it keeps the previous primitive for contours and the current
  // relief for details); a resized window only changes its view, and the camera goes with
  // each stroke, as a stroke file's per-stroke camera does.
  if (!sketcher_) {
    sketcher_ = std::make_unique<sketch::Sketcher>(history_, view::View{width, height, camera});
  } else if (width != sketchWidth_ || height != sketchHeight_) {
    sketcher_->setView(view::View{width, height, camera});
  }
  sketchWidth_ = width, sketchHeight_ = height;
  stroke.camera = camera;
  if (selected != blobtree::kNoNode && scene_.tree.contains(selected) && scene_.tree.node(selected).type == blobtree::NodeType::Relief)
    sketcher_->setCurrentRelief(selected);
  sketcher_->setSelected(selected);
  sketch::SketchResult r = sketcher_->apply(stroke, index);
  if (r.primitive != blobtree::kNoNode) last_ = r.primitive;  // (a boundary piece makes none yet)
  changed(r.dirty);
  return r;
}

bool Document::hasRelief() const {
  if (sketcher_ && sketcher_->currentRelief() != blobtree::kNoNode) return true;
  const blobtree::Tree& t = scene_.tree;
  if (t.empty()) return false;
  for (NodeId id : t.subtree(t.root()))
    if (t.node(id).type == blobtree::NodeType::Relief) return true;
  return false;
}

NodeId Document::lastPrimitive() const {
  return last_ != blobtree::kNoNode && scene_.tree.contains(last_) && sketcher_ ? last_ : blobtree::kNoNode;
}

Box3 Document::undo() {
  Box3 d = history_.undo().dirty;
  changed(d);
  return d;
}

Box3 Document::redo() {
  Box3 d = history_.redo().dirty;
  changed(d);
  return d;
}

void Document::changed(const Box3& dirty) {
  dirty_.extend(dirty);
  ++revision_;
}

Box3 Document::takeDirty(bool& full) {
  full = full_;
  Box3 d = dirty_;
  dirty_ = Box3{}, full_ = false;
  return d;
}

}  // namespace blot::app::gui
