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

#include <functional>
#include <optional>

#include "blot/blobtree/edit.h"
#include "blot/blobtree/relief_detail.h"
#include "blot/blobtree/scene.h"
#include "blot/sketch/stroke_file.h"
#include "blot/view/view.h"

namespace blot::sketch {

namespace detail {
struct WorldPlane;  // plane_frame.h
}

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
  std::string note;                                // patch-stroke: what became of the stroke, for a status line
  std::optional<blobtree::ReliefDetailRef> detail; // a detail stroke: the detail it added to the relief
};

class Sketcher {
 public:
  // Edits `tree` through `history` (which must edit the same tree).
  Sketcher(blobtree::EditHistory& history, const View& view, SketchOptions options = {});

  // Runs one stroke with its action. `index` labels errors.
  SketchResult apply(const SketchStroke& stroke, std::size_t index);

  const ViewRays& rays() const { return rays_; }
  // The window and camera later strokes are drawn in (a resized window): what the sketcher
  // keeps for later strokes (the previous primitive, the current relief) stays.
  void setView(const View& view) { rays_ = ViewRays(view); }
  // The relief that detail strokes edit when they are not drawn over one (the last one made,
  // detailed or chosen), or kNoNode.
  blobtree::NodeId currentRelief() const {
    return relief_ != blobtree::kNoNode && history_.tree().contains(relief_) ? relief_ : blobtree::kNoNode;
  }
  // Makes a relief of the tree the current one (the person selected it); throws for a node
  // that is not a relief.
  void setCurrentRelief(blobtree::NodeId id);
  // A relief boundary drawn in several open strokes (RegionSketch's boundary curves): an open
  // relief-boundary stroke is a piece of it, kept here; the next piece starts or ends within
  // the closing tolerance (StrokeFilterOptions::close_gap_px) of an end of the pieces so far
  // and is joined there; when the joined ends meet, the closed boundary is made as if drawn
  // in one stroke, with the options of the piece that closed it. A piece that meets neither
  // end, or one drawn after the view changed, starts a new boundary.
  std::size_t openBoundaryPieces() const { return open_ ? open_->pieces : 0; }
  // The boundary a select-boundary stroke picked (RegionSketch's purple curve, Fig. 5), while its
  // relief is in the tree: the relief, the selection curve and the selected boundary points
  // (the relief's curve points inside it), both in the relief's plane frame. A refine drawn
  // next on that relief applies to the boundary inside the curve only; an align stroke moves
  // those points onto the surface it is drawn on, and ends the selection.
  struct BoundarySelection {
    blobtree::NodeId relief = blobtree::kNoNode;
    std::vector<Vec2> curve;
    std::vector<Vec2> points;
  };
  std::optional<BoundarySelection> boundarySelection() const;
  // The part an oversketch stroke edits first (the modeler's selection), or kNoNode; without
  // it (or when the stroke is not on its contour), the previous primitive, then any part.
  void setSelected(blobtree::NodeId id) { selected_ = id; }
  // Whether an open stroke (window pixels, drawn with `camera`) starts or ends at an end of
  // the open boundary, so that it continues it.
  bool continuesOpenBoundary(const std::vector<StrokeSample>& samples, const blobtree::Camera& camera) const;

 private:
  SketchResult run(const SketchStroke& stroke, std::size_t index);
  // An open relief-boundary stroke: a piece of the open boundary (above).
  SketchResult boundaryPiece(const SketchStroke& stroke, std::size_t index);
  // select-boundary and align strokes (relief_align.cpp).
  SketchResult selectBoundary(const std::vector<Vec2>& px);
  SketchResult align(const std::vector<Vec2>& px);
  // oversketch strokes (oversketch.cpp).
  SketchResult oversketch(const SketchStroke& stroke);
  // erase strokes: the part under a scribble removed.
  SketchResult erase(const SketchStroke& stroke);
  // axis strokes (oversketch.cpp): the previous (or selected) revolution's axis redrawn.
  SketchResult redrawAxis(const SketchStroke& stroke);
  // surface strokes (surface_stroke.cpp).
  SketchResult surfaceStroke(const SketchStroke& stroke, std::size_t index);
  // soft-bump, hard-bump, feature-line and refine strokes: a detail of the current relief.
  SketchResult reliefDetail(const SketchStroke& stroke, std::size_t index, const FilteredStroke& f);
  // The relief most of the stroke's rays first meet (what is under the pen), or kNoNode.
  blobtree::NodeId reliefUnder(const std::vector<Vec2>& px) const;
  // What is under the pen: the primitive that `accept` takes which most of up to maxRays of
  // the window points' rays meet first, or kNoNode.
  blobtree::NodeId primitiveUnder(const std::vector<Vec2>& px, std::size_t maxRays,
                                  const std::function<bool(const blobtree::Node&)>& accept) const;
  // patch-stroke strokes (patch_stroke.cpp): a 3D stroke joining the patch or tube it lies
  // near, or a new tube.
  SketchResult patchStroke(const SketchStroke& stroke, const FilteredStroke& f);
  // Node `id`'s sketch plane where the node now is (through its transforms and its
  // ancestors'); throws, naming the node as `what`, under a twist, taper or bend.
  detail::WorldPlane planeOf(const blobtree::Tree& tree, blobtree::NodeId id, const std::string& what) const;
  // Window points laid on the plane of node `id` (its frame's 2D coordinates, in the node's
  // own units); throws as planeOf, and when the plane is edge-on. `what` names the node in
  // errors.
  std::vector<Vec2> ontoPlaneOf(const blobtree::Tree& tree, blobtree::NodeId id, const std::vector<Vec2>& px,
                                const std::string& what) const;

  blobtree::EditHistory& history_;
  ViewRays rays_;
  SketchOptions options_;
  blobtree::NodeId last_ = blobtree::kNoNode;  // the previous stroke's primitive
  blobtree::NodeId relief_ = blobtree::kNoNode;  // the current relief (the last one made)
  struct OpenBoundary {
    std::vector<StrokeSample> samples;  // the pieces joined end to end, window pixels
    std::size_t pieces = 0;
    View view;                          // the window and camera they were drawn in
  };
  // Whether the open boundary was drawn in view v (its pieces join in window pixels).
  bool sameView(const View& v) const {
    return open_ && open_->view.camera == v.camera && open_->view.width == v.width && open_->view.height == v.height;
  }
  std::optional<OpenBoundary> open_;
  std::optional<BoundarySelection> selection_;
  blobtree::NodeId selected_ = blobtree::kNoNode;
};

// A surface stroke's samples: one every 6 px of the stroke (and its last), the points whose
// rays meet the model along the centre line. A stroke is a surface stroke when at least two
// of those rays, and at least half, hit the model (surfaceStrokeOnModel, from their hits).
std::vector<StrokeSample> surfaceStrokeSamples(const std::vector<StrokeSample>& points);
inline bool surfaceStrokeOnModel(std::size_t hits, std::size_t rays) { return hits >= 2 && 2 * hits >= rays; }

// Where an open stroke (window pixels) oversketches a sketched part (ShapeShop §4): the first
// of `candidates` (planar primitives and reliefs, seen through their transforms) one of whose
// contours has a point within snapPx of each of the stroke's ends, two different points: the
// part, the contour and the two points' indices. Nothing when none does.
struct OversketchSpan {
  blobtree::NodeId node = blobtree::kNoNode;
  std::size_t contour = 0, first = 0, last = 0;
};
inline constexpr double kOversketchSnapPx = 24;
std::optional<OversketchSpan> findOversketch(const blobtree::Tree& tree, const ViewRays& rays,
                                             const std::vector<StrokeSample>& samples,
                                             const std::vector<blobtree::NodeId>& candidates,
                                             double snapPx = kOversketchSnapPx);

// The map from node `id`'s own coordinates to world space (its transforms and its
// ancestors'), or nothing under a twist, taper or bend, which bend space.
std::optional<blobtree::Affine> localToWorld(const blobtree::Tree& tree, blobtree::NodeId id);

// Whether a patch stroke can join node n (a tube, or a patch that kept its strokes).
inline bool isPatchStrokeTarget(const blobtree::Node& n) {
  return n.type == blobtree::NodeType::Polyline || (n.type == blobtree::NodeType::Patch && n.strokes.size() >= 2);
}

// Plays a whole stroke file onto a scene (its camera becomes the file's view camera).
// Throws at the first failing stroke, or when the file ends with a relief boundary whose
// open pieces never closed; the scene is then unchanged.
void playStrokes(const StrokeFile& file, blobtree::Scene& scene, SketchOptions options = {});

}  // namespace blot::sketch
