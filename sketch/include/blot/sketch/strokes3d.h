// 3D strokes (seed 001, "From Sketches to 3D Models", §5 the stroke-patch association
// problem): strokes drawn in space, as VR drawing tools export them, become polyline tube
// primitives, and each new stroke is assigned to a group by voting over a spatial grid.
//
// File format (docs/strokes3d-format.md):
//   {"format": "blot-strokes3d", "version": 1, "radius": 0.05, "buffer": 0.1,
//    "strokes": [{"points": [[x, y, z], ...], "radius": 0.04, "color": [r, g, b], "name": "..."}]}
// `radius` is the tube's radius (the surface's), per stroke or for the file; `buffer` is the
// buffer zone around a group within which a new stroke counts as touching it.
//
// Association: a uniform grid whose cells (of the buffer's size) record which groups' node
// bounds — each tube segment's box, grown by the buffer zone, or a patch's surface grown by
// it — cover them. A new stroke,
// resampled evenly along its length, lets each sample vote for the groups whose cells hold it;
// the group with the most votes takes the stroke (blended under that group's blend node, so it
// joins smoothly) when at least `minVotes` of the samples voted for it, otherwise the stroke
// starts a new group. Groups are joined by a union, so separate groups do not melt together.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "blot/blobtree/node.h"
#include "blot/blobtree/scene.h"

namespace blot::sketch {

struct Stroke3D {
  std::vector<blobtree::Vec3> points;  // in order, world units
  double radius = 0;                   // tube radius; 0: the file's
  std::optional<blobtree::Vec3> color;
  std::string name;
};

struct Strokes3DFile {
  double radius = 0.05;  // default tube radius
  double buffer = 0;     // buffer zone; 0: twice the stroke's radius
  std::vector<Stroke3D> strokes;
};

inline constexpr std::size_t kMaxStrokes3D = 10000, kMaxStrokePoints3D = 100000;

// Parses a 3D stroke file; errors at their line and column. Throws blot::Error.
Strokes3DFile parseStrokes3D(std::string_view text, const std::string& file = "<strokes3d>");
Strokes3DFile loadStrokes3D(const std::string& path);
std::string writeStrokes3D(const Strokes3DFile& f);

// What a group of strokes becomes: blended tubes, or one surface patch fitted to them
// (patch_fit.h; a group that has no surface, such as one stroke or strokes along a line,
// stays tubes).
enum class StrokeFit : std::uint8_t { Tubes, Patches };

struct GroupingOptions {
  double minVotes = 0.2;  // fraction of a stroke's samples that must vote for a group
  StrokeFit fit = StrokeFit::Tubes;
};

// One group as the grouper made it: its blend node, and with patches its strokes' samples,
// its patch node (kNoNode while it stays tubes) and why it stays tubes.
struct StrokeGroup {
  blobtree::NodeId blend = blobtree::kNoNode;
  std::vector<std::vector<blobtree::Vec3>> strokes;  // centre lines of the strokes added here
  std::vector<blobtree::NodeId> tubes;               // their tubes, while the group has no patch
  blobtree::NodeId patch = blobtree::kNoNode;
  double radius = 0;                                 // the first stroke's tube radius
  double fitError = -1;                              // the patch's largest sample distance (-1: not fitted here)
  std::string tubesBecause;                          // empty once a patch fits
};

// Builds a scene's tree from 3D strokes, group by group. Keeps the state of the grid, so
// strokes can be added one at a time (the app) or all at once (blot strokes3d).
class StrokeGrouper {
 public:
  // Starts from `base` (its root union's children are the existing groups, or its root is
  // one group; empty: no groups).
  explicit StrokeGrouper(const blobtree::Tree& base = {}, GroupingOptions options = {});

  // Adds a stroke with the file's defaults; returns the index of the group it joined or
  // started. Throws blot::Error for a degenerate stroke (fewer than 2 distinct points, a
  // non-positive radius), and changes nothing then.
  std::size_t add(const Stroke3D& stroke, double defaultRadius, double buffer);

  std::size_t groupCount() const { return groups_.size(); }
  const StrokeGroup& group(std::size_t i) const { return groups_.at(i); }
  const blobtree::Tree& tree() const { return tree_; }

 private:
  using Cell = std::array<std::int64_t, 3>;
  void registerBounds(std::size_t group, const blobtree::Box3& box);
  void unregister(std::size_t group);
  Cell cellOf(const blobtree::Vec3& p) const;
  // With patches: fits the group's strokes and puts the patch in place of its tubes (or of
  // its previous patch); false when the group stays tubes.
  bool refit(std::size_t group, double buffer, const std::optional<blobtree::Vec3>& color);
  // With patches: group g's patch, whose surface samples are given, is blended with every
  // other group's patch it overlaps (their group blends moved under one blend of the root
  // union), so adjacent patches fuse smoothly instead of meeting at a crease.
  void blendOverlapping(std::size_t g, const std::vector<blobtree::Vec3>& samples);

  GroupingOptions options_;
  blobtree::Tree tree_;
  std::vector<StrokeGroup> groups_;
  blobtree::NodeId root_ = blobtree::kNoNode;
  double cell_ = 0;  // grid cell size (set by the first stroke's buffer)
  std::map<Cell, std::vector<std::size_t>> grid_;  // cell -> groups covering it
  std::vector<std::pair<blobtree::Box3, std::size_t>> pending_;  // bounds kept until the grid exists
};

// The scene of a 3D stroke file: its strokes grouped onto `base` (a copy; null for none)
// and, without a base, a camera that frames them, with the groups as the grouper made them.
// Throws blot::Error naming the stroke ("stroke 3: ...") for a degenerate one.
struct StrokesScene {
  blobtree::Scene scene;
  std::vector<StrokeGroup> groups;
};
StrokesScene strokesScene(const Strokes3DFile& file, const blobtree::Scene* base, GroupingOptions options = {});

// Resamples a polyline evenly, `spacing` apart (ends kept), after dropping repeated points.
std::vector<blobtree::Vec3> resample3D(const std::vector<blobtree::Vec3>& points, double spacing);

}  // namespace blot::sketch
