// Stroke files (DESIGN.md "Stroke files"; docs/stroke-format.md): a recorded sketching
// session, the strokes in window pixels with the view they were drawn in and the action the
// person chose for each. `blot sketch` and the app's replay play them through Sketcher.
//
//   {"format": "blot-strokes", "version": 1,
//    "view": {"width": 1280, "height": 800, "camera": {...as in scenes...}},
//    "strokes": [{"points": [[x, y, t_ms], ...], "action": "inflate", ...options}]}
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "blot/blobtree/error.h"
#include "blot/blobtree/json_reader.h"
#include "blot/blobtree/node.h"
#include "blot/sketch/stroke.h"
#include "blot/view/view.h"

namespace blot::sketch {

using blobtree::Box3;
using blobtree::Camera;
using blobtree::Vec2;
using blobtree::Vec3;
// The camera types of the view layer, as the sketcher names them.
using view::Ray;
using view::View;
using view::ViewRays;

enum class Action : std::uint8_t {
  Inflate,  // a blobby inflation, united with the model
  Sweep,    // a linear sweep along the view direction, united with the model
  Revolve,  // a surface of revolution about an axis in the view plane, united with the model
  Blend,    // a new primitive (`primitive`) blended with the part under the stroke
  Cut,      // a sweep through the part under the stroke, subtracted from it
  Contour,  // another contour of the previous stroke's primitive (a hole or a second piece)
  // Relief regions (seed 000; blobtree/relief.h), on the current relief (the last one made):
  ReliefBoundary,  // a boundary curve: a new relief, or a hole or piece of the current one
  SoftBump,        // a closed sub-region with its own Laplacian f
  HardBump,        // a closed sub-region raised (q > 0) or sunk with a sharp rim
  FeatureLine,     // an open stroke: a crease (p > 0 ridge, p < 0 valley)
  Refine,          // an open stroke in a side view: the boundary's heights along it
  SelectBoundary,  // a closed stroke around part of the relief's boundary: what refine and align apply to
  Align,           // an open stroke on another part: the selected boundary moves onto its surface
  // An open stroke from and to a sketched part's contour (ShapeShop §4): it replaces that
  // stretch of the contour (sketch primitives and reliefs).
  Oversketch,
  // A scribble over a part (gestures.h): the part (the primitive most of its samples land on)
  // is removed.
  Erase,
  // A straight open stroke after a revolve: the revolution's axis is redrawn along it, the
  // profile kept where it was drawn (a profile beside the axis makes a ring, one across it a
  // solid).
  Axis,
  // An open stroke over the model: surface detail along it with a brush (ShapeShop §4, "any
  // BlobTree primitive can be used to add surface detail").
  Surface,
  // 3D strokes (seed 001; patch_fit.h): an open or closed stroke on the model's surface or on
  // the drawing board. Near a patch or a tube it joins it, and the two or more strokes are
  // fitted into a patch (fitted again with each further stroke); elsewhere it is a tube.
  PatchStroke,
};
// Whether a stroke of the action may be drawn on a drawing board (`board`): those that make
// a primitive in a plane of their own, and 3D strokes.
inline bool takesBoard(Action a) {
  return a == Action::Inflate || a == Action::Sweep || a == Action::Revolve || a == Action::Blend || a == Action::Cut ||
         a == Action::ReliefBoundary || a == Action::PatchStroke;
}
// Whether an action edits or makes a relief (these take relief-boundary's plane and frame).
inline bool isReliefAction(Action a) {
  return a == Action::ReliefBoundary || a == Action::SoftBump || a == Action::HardBump ||
         a == Action::FeatureLine || a == Action::Refine || a == Action::SelectBoundary || a == Action::Align;
}
std::string_view actionName(Action a);
std::optional<Action> actionFromName(std::string_view name);

// The surface brushes: what a surface stroke lays along the surface.
enum class Brush : std::uint8_t {
  Tube,    // a tube blended onto the model
  Groove,  // a tube subtracted from it: an engraved crease
  Beads,   // a row of point blobs (beads, rivets), blended on
  Ribbon,  // a flat stripe of discs lying on the surface, blended on
};
std::string_view brushName(Brush b);
std::optional<Brush> brushFromName(std::string_view name);

// Which plane a stroke is drawn on (all face the viewer).
enum class Placement : std::uint8_t {
  Auto,     // the surface under the stroke, else the plane through the origin; cut: Middle
  Surface,  // the depth of the surface under the stroke (an error over empty space)
  Middle,   // the middle depth of the part under the stroke (an error over empty space)
  Origin,   // the plane through the world origin
};
std::string_view placementName(Placement p);
std::optional<Placement> placementFromName(std::string_view name);

// A drawing board (RegionSketch's, seed 000 §5): a plane through `point` with normal
// `normal`, on which 3D strokes are drawn where there is no surface to draw on.
struct DrawingBoard {
  blobtree::Vec3 point{0, 0, 0}, normal{0, 0, 1};
  bool operator==(const DrawingBoard&) const = default;
};

// One stroke and its options; unset options take the defaults of docs/stroke-format.md.
struct SketchStroke {
  std::vector<StrokeSample> points;
  Action action = Action::Inflate;
  Action primitive = Action::Inflate;    // blend: which primitive to blend in
  std::optional<double> width;           // inflation thickness scale
  std::optional<double> length;          // sweep length (world units)
  std::optional<blobtree::Caps> caps;    // sweep caps
  std::optional<double> radius;          // field falloff R (world units)
  std::optional<std::pair<Vec2, Vec2>> axis;  // revolve: two window points on the axis
  std::optional<blobtree::Color> color;
  Placement place = Placement::Auto;
  // Overrides `place`: the view plane at this signed distance from the world origin along
  // the view direction (positive is away from the viewer).
  std::optional<double> depth;
  // cut only: a blind cut, from the surface under the stroke into the part by this much
  // (world units), instead of right through it.
  std::optional<double> cutDepth;
  // The view camera from this stroke on (the person orbited before drawing it).
  std::optional<blobtree::Camera> camera;
  // Relief strokes' parameters (docs/stroke-format.md), each for one action only.
  std::optional<double> laplacian, thickness;  // relief-boundary (a new relief)
  std::optional<double> f;                     // soft-bump
  std::optional<double> q, band;               // hard-bump
  std::optional<double> p, gamma;              // feature-line
  // Drawn on this plane (takesBoard): a primitive's plane, or a 3D stroke's points.
  std::optional<DrawingBoard> board;
  // Symmetric sketching (takesBoard actions but patch-stroke): the primitive made is also
  // mirrored in this plane (a mirror node, its reflection united with it).
  std::optional<DrawingBoard> mirror;
  std::optional<Brush> brush;  // surface only (default: tube)
  std::string name;
  FileLoc where;                         // the stroke object in the file
};

struct StrokeFile {
  View view;
  std::vector<SketchStroke> strokes;
};

inline constexpr int kStrokeFileVersion = 1;
inline constexpr std::uintmax_t kMaxStrokeFileBytes = 64ull << 20;
// At most this many samples in one stroke (a minute of 1 kHz pen input).
inline constexpr std::size_t kMaxStrokeSamples = 100000;

// Parses stroke-file text; `file` names it in errors. Throws blot::Error at the location of
// the first problem (unknown keys, wrong types, non-finite numbers, bad actions).
StrokeFile parseStrokeFile(std::string_view text, const std::string& file = "<strokes>");
StrokeFile loadStrokeFile(const std::string& path);

// Reads a "view" object ({"width", "height", "camera"}), with errors at their location; shared
// with the modeler's session files.
View readView(const json::Reader& r, const json::Value& v);

// Writes a stroke file (for recording sessions); reads back equal.
std::string writeStrokeFile(const StrokeFile& f);

}  // namespace blot::sketch
