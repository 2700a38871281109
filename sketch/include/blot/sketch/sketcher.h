// From strokes to BlobTree edits: the sketch pipeline of ShapeShop (Schmidt, Wyvill, Sousa &
// Jorge, SBIM 2005, §4). A closed stroke drawn in a view is filtered (stroke.h), placed on a
// plane facing the viewer, and becomes an inflation, sweep or revolution primitive whose
// curve is the stroke in that plane's frame; the action decides how it joins the model.
//
// Placement: a stroke over empty space lands on the view plane through the world origin; a
// stroke over the model lands at the depth of the surface under it, found by casting rays
// against the field (the ray through the centre of the stroke's bounding box, else the
// median depth of the rays through its samples that hit).
//
// Every stroke is one undoable group of edits in the EditHistory; a stroke that fails
// (degenerate, open, self-crossing, a blend or cut over nothing) changes nothing and throws
// blot::Error at the stroke's location.
#pragma once

#include "blot/blobtree/edit.h"
#include "blot/blobtree/scene.h"
#include "blot/sketch/stroke_file.h"
#include "blot/sketch/view.h"

namespace blot::sketch {

struct SketchOptions {
  // Template grid of new primitives (nodes along the longer side).
  int grid = 128;
  // Default falloff radius R: this fraction of the larger side of the curve's bounds.
  double radius_fraction = 0.15;
};

struct SketchResult {
  blobtree::NodeId primitive = blobtree::kNoNode;  // the node made (or edited, for contour)
  blobtree::Box3 dirty;                            // world box whose field changed
  bool overSurface = false;                        // placed at a surface depth
};

class Sketcher {
 public:
  // Edits `tree` through `history` (which must edit the same tree).
  Sketcher(blobtree::EditHistory& history, const View& view, SketchOptions options = {});

  // Runs one stroke with its action. `index` labels errors.
  SketchResult apply(const SketchStroke& stroke, std::size_t index);

  const ViewRays& rays() const { return rays_; }

 private:
  SketchResult run(const SketchStroke& stroke, std::size_t index);

  blobtree::EditHistory& history_;
  ViewRays rays_;
  SketchOptions options_;
  blobtree::NodeId last_ = blobtree::kNoNode;  // the previous stroke's primitive
};

// Plays a whole stroke file onto a scene (its camera becomes the file's view camera).
// Throws at the first failing stroke; the scene is then unchanged.
void playStrokes(const StrokeFile& file, blobtree::Scene& scene, SketchOptions options = {});

}  // namespace blot::sketch
