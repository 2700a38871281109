// The document the modeler edits: a scene (tree, camera, style, lights), its undo history
// (the tree's EditHistory transactions) and the sketcher that turns strokes into edits, as
// `blot sketch` does (sketch::Sketcher::apply, one undo group per stroke).
//
// Every change reports the world box whose field changed, which the mesh worker re-meshes;
// `revision` counts changes, for autosave and the title's "modified" mark.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "blot/blobtree/edit.h"
#include "blot/blobtree/scene.h"
#include "blot/sketch/sketcher.h"

namespace blot::app::gui {

using blobtree::Box3;
using blobtree::NodeId;

class Document {
 public:
  Document();
  Document(const Document&) = delete;
  Document& operator=(const Document&) = delete;

  const blobtree::Scene& scene() const { return scene_; }
  const blobtree::Tree& tree() const { return scene_.tree; }
  const std::string& path() const { return path_; }  // the scene file (empty: none yet)
  // The Python scene script the document was made by (empty for a scene file or a new
  // scene). A script is not a scene file: the document has no path to save back to.
  const std::string& script() const { return script_; }
  std::uint64_t revision() const { return revision_; }
  bool modified() const { return revision_ != savedRevision_; }

  // Replaces the document with a scene file (a failed load throws blot::Error and changes
  // nothing).
  void open(const std::string& path);
  // Replaces the document with the scene a Python scene script made (the modeler runs the
  // script off the UI thread, script_job.h); the document then has no path, and script()
  // names the script.
  void openScript(blobtree::Scene scene, const std::string& script);
  void reset(blobtree::Scene scene, std::string path);
  // Atomic save with `camera` as the scene's camera; sets the path. Throws blot::Error.
  void save(const std::string& path, const blobtree::Camera& camera);

  // Runs one stroke with its action through the sketcher, drawn in a window of the given
  // size with `camera`; `index` names the stroke in errors. One undo group; throws blot::Error (the tree is then unchanged).
  // `selected`: the node selected in the modeler; a selected relief is the one detail
  // strokes not drawn over a relief go to.
  sketch::SketchResult sketch(sketch::SketchStroke stroke, std::size_t index, int width, int height,
                              const blobtree::Camera& camera, NodeId selected = blobtree::kNoNode);
  // The primitive the last stroke made, if it is still in the tree (a contour adds to it).
  NodeId lastPrimitive() const;
  // Whether there is a relief to detail (for the bump and crease actions): the sketcher's
  // current one, or any relief of the scene (a reopened one, drawn over or selected).
  bool hasRelief() const;
  // A relief boundary being drawn in open strokes (sketcher.h): its pieces so far, and
  // whether an open stroke drawn with `camera` continues it.
  // The relief boundary a select-boundary stroke picked (sketcher.h), if any.
  std::optional<sketch::Sketcher::BoundarySelection> boundarySelection() const {
    return sketcher_ ? sketcher_->boundarySelection() : std::nullopt;
  }
  std::size_t openBoundaryPieces() const { return sketcher_ ? sketcher_->openBoundaryPieces() : 0; }
  bool continuesOpenBoundary(const std::vector<sketch::StrokeSample>& samples, const blobtree::Camera& camera) const {
    return sketcher_ && sketcher_->continuesOpenBoundary(samples, camera);
  }

  bool canUndo() const { return history_.canUndo(); }
  bool canRedo() const { return history_.canRedo(); }
  Box3 undo();  // throws blot::Error when there is nothing to undo
  Box3 redo();

  // Parameter edits from the tree panel, each one undoable step (or part of an open group).
  blobtree::EditHistory& history() { return history_; }
  void changed(const Box3& dirty);  // after an edit made through history()

  // The world box changed since the last call (and whether everything changed).
  Box3 takeDirty(bool& full);

 private:
  blobtree::Scene scene_;
  blobtree::EditHistory history_{scene_.tree};
  std::unique_ptr<sketch::Sketcher> sketcher_;
  int sketchWidth_ = 0, sketchHeight_ = 0;
  NodeId last_ = blobtree::kNoNode;
  std::string path_, script_;
  std::uint64_t revision_ = 0, savedRevision_ = 0;
  Box3 dirty_;
  bool full_ = true;
};

}  // namespace blot::app::gui
