// OpenVDB export: the field of a BlobTree as a narrow-band level set in a .vdb file, the
// output of `blot vdb SCENE -o OUT.vdb [--resolution N]`.
//
// What the file holds: one openvdb::FloatGrid named "surface" (VdbOptions::gridName), grid
// class GRID_LEVEL_SET, the level-set convention that Houdini, Blender, OpenVDB's own tools
// (volumeToMesh with iso 0, LevelSetFilter, rayIntersector, ...) expect:
//   - a voxel's value is a signed distance-like quantity in world units, negative inside;
//     Blot stores the first-order distance estimate
//         d(p) = (0.5 - f(p)) / |grad f(p)|
//     (exact to first order at the surface: the zero crossing is the iso-surface f = 0.5;
//     its sign is that of 0.5 - f everywhere, so inside (f > 0.5) is negative);
//   - only voxels with |d| < background are active: a band of kVdbHalfWidth (3) voxels on
//     each side of the surface; background = 3 * voxelSize (rounded up to a float);
//   - inactive voxels and tiles hold -background inside and +background outside (leaf
//     values from the field's sign, tiles from OpenVDB's signed flood fill); where
//     grad f = 0 (outside the support, saturated interiors, skeleton centres) d is
//     clamped to +-background;
//   - voxel (i, j, k) is centred at world (i, j, k) * voxelSize: a linear transform with no
//     offset, so grids of the same voxel size line up;
//   - voxelSize = (longest side of the scene's bounds) / resolution.
// Grid metadata, besides OpenVDB's standard "name", "class" and "creator" ("blot VERSION"):
// "blot_version", "source_scene" (VdbOptions::sourceScene), "iso_value" (0.0f, the
// surface in stored values), "field_iso" (0.5, the surface in Blot's field), "field_convention"
// (a sentence repeating the above), "resolution" (N), "band_half_width" (voxels),
// "bounds_min", "bounds_max" (the scene's world bounds, vec3d).
//
// How the band is found (never a dense sample of the bounds): the index box of the bounds is
// tiled with 128^3-voxel blocks, refined as an octree down to 8^3 bricks (OpenVDB's leaf
// nodes). A block is dropped when Program::interval over the box of its voxel centres grown
// by the band's half width excludes 0.5: no surface passes within the half width of any of
// its voxels. Only the bricks that pass are sampled at full resolution (value and gradient,
// one batched Program::evaluateInBox per brick, TBB parallel); within them a voxel is active
// when |d| < background, so the band is "|d| < 3 voxels, in bricks the surface comes within 3
// voxels of". Bricks with an active voxel become leaves. The output is deterministic for a
// given tree and options, independent of the thread count.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "blot/blobtree/node.h"

namespace blot::polygonize {

inline constexpr int kVdbMinResolution = 8;
inline constexpr int kVdbMaxResolution = 2048;
inline constexpr int kVdbDefaultResolution = 128;
inline constexpr int kVdbHalfWidth = 3;  // narrow-band half width in voxels (OpenVDB's default)

struct VdbOptions {
  // Voxels along the longest side of the scene's bounds, in [kVdbMinResolution,
  // kVdbMaxResolution].
  int resolution = kVdbDefaultResolution;
  std::string gridName = "surface";
  // Stored as "source_scene" metadata (the scene's path); may be empty.
  std::string sourceScene;
  // Called on the calling thread with a fraction in [0, 1] that never decreases; returning
  // false cancels: the call throws blot::Error("cancelled") and writes nothing.
  std::function<bool(double fraction)> progress;
  // Testing: skip the octree and give every brick of the bounds the brick-level test. The
  // result must be the same grid; this is how the tests check the hierarchical culling.
  bool exhaustive = false;
};

// What building the grid did, for the CLI summary, tests and benchmarks.
struct VdbStats {
  int resolution = 0;
  double voxelSize = 0;
  double background = 0;                      // kVdbHalfWidth * voxelSize
  blobtree::Box3 bounds;                      // the scene's world bounds
  std::array<int, 3> indexMin{}, indexMax{};  // inclusive voxel index box of the bounds
  std::uint64_t denseVoxels = 0;              // voxels in that box (what a dense sample would take)
  std::uint64_t activeVoxels = 0;             // voxels in the narrow band
  std::uint64_t leaves = 0;                   // 8^3 leaf nodes in the grid
  std::uint64_t bricksSampled = 0;            // bricks evaluated at full resolution
  std::uint64_t intervalTests = 0;            // Program::interval calls of the culling octree
  std::uint64_t samples = 0;                  // field values (with gradient) taken: 512 per brick
};

// A built grid (OpenVDB stays behind this opaque handle so that no header includes it).
class VdbGrid {
 public:
  VdbGrid();
  ~VdbGrid();
  VdbGrid(VdbGrid&&) noexcept;
  VdbGrid& operator=(VdbGrid&&) noexcept;

  const VdbStats& stats() const;
  // The grid itself, an openvdb::FloatGrid, for code that includes OpenVDB (tests,
  // benchmarks, later tools): std::static_pointer_cast<const openvdb::FloatGrid>(g.openvdbGrid()).
  // Null for a moved-from handle.
  std::shared_ptr<const void> openvdbGrid() const;
  // Writes the grid to `path` atomically (a temporary file in the same folder, renamed over
  // the target). Throws blot::Error naming the path on failure; nothing is left at `path`
  // (an existing file there is untouched).
  void write(const std::string& path) const;

  struct Impl;

 private:
  friend VdbGrid buildVdbGrid(const blobtree::Tree&, const VdbOptions&);
  std::unique_ptr<Impl> impl_;
};

// Builds the level set of `tree` in memory. Throws blot::Error for a resolution out of range,
// an empty scene (no bounds: no voxel size), or cancellation ("cancelled").
VdbGrid buildVdbGrid(const blobtree::Tree& tree, const VdbOptions& opt);

// buildVdbGrid + VdbGrid::write. The progress callback sees building as [0, 0.95]; it is
// called once more with 1 after the file is in place (that call's result is ignored).
void writeVdb(const blobtree::Tree& tree, const std::string& path, const VdbOptions& opt);

// True when `path` ends in ".vdb" (any case).
bool hasVdbExtension(const std::string& path);

}  // namespace blot::polygonize
