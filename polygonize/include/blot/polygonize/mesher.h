// Surface-bound marching cubes over a BlobTree's compiled field, kept per brick so that edits
// re-mesh only what they change.
//
// The lattice is fixed in world space (points i*h, i integer) and cut into bricks of 8^3
// cells. Bricks that can hold surface are found by recursive subdivision of the scene's box
// with interval bounds of the field (Program::interval), so the work grows with the surface's
// area, not the volume. Each brick samples its 9^3 corners in one batch, extracts triangles
// with a generated, face-consistent case table (mc_table.h), places every vertex on its edge
// by Illinois steps on the true field, and takes normals from the field gradient and colours
// from the field's colour. Bricks are meshed in parallel with TBB; assembly welds the vertices
// shared between bricks by the lattice edge they lie on, in brick order, so the mesh is the
// same for any thread count and for any sequence of incremental updates.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>

#include "blot/blobtree/node.h"
#include "blot/blobtree/program.h"
#include "blot/polygonize/field_cache.h"
#include "blot/polygonize/mesh.h"

namespace blot::polygonize {

struct MeshOptions {
  int resolution = 128;       // cells along the longest side of the scene's bounds
  double cellSize = 0;        // if > 0, overrides resolution (world units)
  int refineSteps = 8;        // Illinois steps per vertex on the true field
  bool normals = true;        // per-vertex normals from the gradient
  bool colors = true;         // per-vertex colours from the field
  // Evaluate the tree through field caches (field_cache.h, automatic placement, voxels half
  // a cell) that persist across update() calls, so re-meshing after an edit re-samples only
  // the cached bricks the edit touched. Vertices are then refined on the cached field, which
  // is within a small fraction of a voxel of the true one. Off by default: filling a cache
  // costs more than it saves for a single mesh (docs/performance.md).
  bool cache = false;
  // Called with the fraction done (0..1); returning false cancels (blot::Error "cancelled").
  std::function<bool(double)> progress;
};

struct MesherStats {
  std::size_t bricks = 0;          // bricks holding surface
  std::size_t bricksMeshed = 0;    // bricks (re)meshed by the last call
  std::size_t regionsTested = 0;   // interval tests in the last discovery
  std::size_t seamMisses = 0;      // shared vertices whose owner brick lacked them (should be 0)
};

// The mesh resolutions (cells along the scene's longest side) that every front end accepts:
// blot mesh and render, the modeler and Python. A cell size given instead must give a
// resolution in the same range.
inline constexpr int kMinResolution = 2;
inline constexpr int kMaxResolution = 4096;
// Throws blot::Error "OPTION must be between 2 and 4096 cells along the longest side (got N)".
void checkResolution(long long resolution, const std::string& option);

class Mesher {
 public:
  static constexpr int kBrick = 8;       // cells per brick side
  static constexpr int kMaxCells = kMaxResolution;  // cells along the longest side, at most

  // Fixes the lattice from the tree's bounds and the options; call remesh() to build.
  Mesher(const blobtree::Tree& tree, const MeshOptions& options = {});
  ~Mesher();

  // The lattice origin is a multiple of this many cells: the one nearest the scene's centre.
  static constexpr double kOriginSpan = 8192;

  double cellSize() const { return h_; }
  const blobtree::Vec3& origin() const { return origin_; }  // the meshes' origin (Mesh::origin)
  const Mesh& mesh() const { return mesh_; }
  const MesherStats& stats() const { return stats_; }

  // Meshes everything from scratch.
  const Mesh& remesh(const blobtree::Tree& tree);
  // After an edit: re-meshes only the bricks that meet `dirty` (world space, e.g.
  // EditResult::dirty) and re-assembles. The result equals remesh(tree).
  const Mesh& update(const blobtree::Tree& tree, const blobtree::Box3& dirty);

  struct BrickMesh;
  using BrickKey = std::array<std::int32_t, 3>;  // brick index from the lattice's origin

  // The mesh brick by brick, for viewers that keep it in per-brick ranges (the modeler's GPU
  // buffers) and update only what changed. A brick's piece is its triangles with every vertex
  // they use (its own and its upper neighbours' seam vertices, with the assembled mesh's
  // values), indexed from 0; the pieces together are the mesh, seams shared bit for bit.
  Mesh piece(const BrickKey& key) const;  // empty if the brick holds no surface
  std::vector<BrickKey> bricks() const;   // the bricks holding surface, in order
  // What the last remesh() or update() changed: the bricks whose pieces differ from before
  // (re-meshed or new) and those no longer holding surface. After remesh() every brick counts
  // as changed (`all`).
  struct Changes {
    bool all = false;
    std::vector<BrickKey> changed, removed;
  };
  const Changes& changes() const { return changes_; }

 private:
  void compile(const blobtree::Tree& tree);
  std::vector<BrickKey> discover(const BrickKey& lo, const BrickKey& hi);
  void meshBricks(const std::vector<BrickKey>& keys);
  void assemble();
  void noteChanges();

  MeshOptions opt_;
  double h_ = 0;
  blobtree::Vec3 origin_{};
  blobtree::Program program_;
  std::unique_ptr<CacheSet> caches_;
  std::map<BrickKey, std::shared_ptr<const BrickMesh>> bricks_;
  std::map<BrickKey, std::shared_ptr<const BrickMesh>> assembled_;  // what mesh_ was assembled from
  Changes changes_;
  Mesh mesh_;
  MesherStats stats_;
};

// One call: meshes the whole tree.
Mesh polygonize(const blobtree::Tree& tree, const MeshOptions& options = {});

}  // namespace blot::polygonize
