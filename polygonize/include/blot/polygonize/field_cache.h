// Hierarchical spatial caching of BlobTree fields (Schmidt, Wyvill & Galin, "Interactive
// Implicit Modeling with Hierarchical Spatial Caching", SMI 2005; ALGORITHMS.md §2.6).
//
// A FieldCache stands in for one subtree of the BlobTree: it stores exact samples of the
// subtree's world-space field at the vertices of a uniform lattice (points i*h, h the voxel
// size) and reconstructs the field between them, so that a query costs O(1) instead of the
// O(subtree size) of the exact program. The samples are filled lazily, one sparse brick of
// 8^3 voxels at a time, the first time a query reaches the brick. Program::compile takes the
// cache as a FieldSource for the subtree's node (CompileOptions::sources).
//
// Reconstruction:
//   values     trilinear on the voxel's 8 corners (C0; interpolating: at a lattice point,
//              float(i * h), the query returns the exact program's sample bit for bit);
//   gradients  the derivative of the tri-quadratic uniform B-spline on the 3^3 stencil of
//              the nearest lattice point (the "half-cell shift"): per axis, with t in [0, 1)
//              the offset from the stencil's first half-cell, weights ((1-t)^2/2,
//              1/2 + t - t^2, t^2/2) and derivative weights (t-1, 1-2t, t)/h. The spline is
//              C1, so the gradient is continuous (C0); it approximates rather than
//              interpolates, so creases soften. Unlike the public port of Schmidt's code, the
//              derivative is divided by h and the result is (gx, gy, gz).
//   Optionally (Options::values = TriQuadratic) values come from the same B-spline, which
//   makes the gradient the exact derivative of the value (C1 values, not interpolating).
//
// Reconstruction error (tests/test_field_cache.cpp measures it). Let L_local be the largest
// exact gradient norm over a voxel (measured at its 27 corner, edge, face and centre points).
//   * Guaranteed, for both value filters: |cached - exact| <= (sqrt(3)/2) L h, with L a
//     Lipschitz bound of the field on the stencil (both filters are convex combinations of
//     samples whose weighted mean squared distance to the point is at most 3h^2/4). With
//     L = lipschitz() it is a global bound, but Tree::lipschitz is loose (about 400 for the
//     gremlin's body), so the measured figures below are the useful ones.
//   * Measured, trilinear (gremlin body and head, jug solid and cavity; h = 0.025 and 0.05;
//     points with field in [0.05, 0.95]): |cached - exact| <= 0.09 L_local h where the field
//     is smooth over the stencil, <= 0.38 L_local h next to CSG creases and clamps; the mean
//     is 0.005-0.02 L_local h. Tri-quadratic values: 0.07 smooth, 0.25 at creases. All are
//     well inside "half a voxel's worth of field change", L_local h / 2, the rule of §2.6:
//     keep the voxel finer than the mesher's cell (planCaches uses half of it). The tests
//     hold the cache to 0.15 L_local h (smooth) and 0.5 L_local h (anywhere).
//   * Gradients, away from creases: |grad cached - grad exact| <= 0.025 L_local (mean 0.003;
//     normals within 3 degrees); the tests allow 0.05 L_local. The error is O(h^2): 4.4 h^2
//     for a point primitive of radius 1.1. At a crease the B-spline rounds the gradient's
//     jump over the 3h-wide stencil, so there the error is O(|grad f|).
//
// Storage and threading: a brick holds 11^3 float samples, the 9^3 vertices of its voxels
// plus a one-sample apron on each side, so that every stencil of a point in the brick reads
// that brick alone. Bricks live in a tbb::concurrent_hash_map keyed by brick coordinates. A
// brick is filled once, in one batch of the exact program specialised to the brick, while
// its map entry is locked for writing: a second thread that reaches it waits for the first
// and then reads the published brick. In front of the map, a dense grid of atomic pointers
// over the bounds' bricks (up to 2^21 of them) gives lock-free reads of published bricks.
// Bricks whose samples are all equal (typically 0: space inside the bounds that no primitive
// reaches, found by interval arithmetic without sampling) are stored as one value. Points
// outside the subtree's bounds return 0 and fill nothing. Queries run in two passes per 256
// points (locate and prefetch, then reconstruct), since warm queries are memory-bound.
//
// Speed (bench/bench_field_cache.cpp, one thread, warm caches, voxel 0.025): the gremlin
// through its 6 planned caches runs 2.0x (values) and 2.2x (values and gradients) faster
// than the uncached program on a mesher's grid of cell 0.05 near the surface, and 1.0-1.1x
// on random points near the surface, where the queries are memory-bound (few queries per
// 5 KiB brick). The compiled program already prunes each batch to the few primitives near
// it, so the cache pays where that remainder is expensive: on the 64-blob shape, which the
// program evaluates in about 13 ns a sample, the cache is 2-3x slower. Filling costs about
// 46 us a brick (1331 exact samples), 0.8 s for the gremlin's band from cold: a cache pays
// off over repeated queries of the same region (re-meshing after edits elsewhere, particles).
//
// CachePlan, planCaches and CacheSet implement the automatic placement of §2.6 and own the
// caches of a tree.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <vector>

#include "blot/blobtree/node.h"
#include "blot/blobtree/program.h"

namespace blot::polygonize {

using blobtree::Box3;
using blobtree::CompileOptions;
using blobtree::FieldSource;
using blobtree::NodeId;
using blobtree::Program;
using blobtree::Tree;

// Which reconstruction gives values; gradients always come from the tri-quadratic B-spline.
enum class ValueFilter : std::uint8_t {
  Trilinear,     // C0, interpolating (exact at lattice points); the default
  TriQuadratic,  // C1, approximating; the gradient is its exact derivative
};

// Integer coordinates of a brick: it covers voxels [8b, 8b + 8) along each axis.
struct BrickCoord {
  std::int32_t x = 0, y = 0, z = 0;
  bool operator==(const BrickCoord&) const = default;
};

struct FieldCacheStats {
  std::size_t bricks = 0;         // bricks held now
  std::size_t uniformBricks = 0;  // of which stored as one value (all samples equal)
  std::size_t bytes = 0;          // memory held by the bricks, their map entries and the index
  std::size_t fills = 0;          // bricks filled since construction (refills included)
  std::size_t exactSamples = 0;   // exact field samples computed by those fills
};

struct FieldCacheOptions {
  ValueFilter values = ValueFilter::Trilinear;
  // Sources for the exact program of the subtree (Program::compile of worldSubtree(id)):
  // caches of nodes strictly inside the subtree. Trilinear caches of this cache's voxel
  // size share its lattice and return their exact samples at its lattice points, so the
  // samples stay exact; CacheSet nests only such caches.
  CompileOptions inner;
};

class FieldCache final : public FieldSource {
 public:
  static constexpr int kBrickCells = 8;                  // voxels per brick edge
  static constexpr int kBrickSamples = kBrickCells + 3;  // samples per edge: -1 .. 9

  using Options = FieldCacheOptions;

  // Caches node `id` of `tree` (its world-space field, Tree::worldSubtree) with voxel size
  // `voxel` (world units, > 0). Throws blot::Error if the node is not in the tree, may not be
  // replaced by a source (Program::canReplace: a twist, taper or bend lies above it), or the
  // voxel is not a positive finite number coarse enough for the lattice coordinates of the
  // subtree's bounds to stay below 2^28 voxels from the origin.
  FieldCache(const Tree& tree, NodeId id, double voxel, Options options = {});
  ~FieldCache() override;
  // Programs hold the cache's address: it neither copies nor moves.
  FieldCache(const FieldCache&) = delete;
  FieldCache& operator=(const FieldCache&) = delete;

  // FieldSource: values in [0, 1] (and gradients, per world unit, when gx is not null; gy
  // and gz must then be set too) at n world-space points; 0 outside bounds().
  // Thread-safe: any number of threads may evaluate at once, filling bricks as they go.
  // Deterministic: the result at a point depends only on the point and the field, not on
  // the order or the threads in which bricks were filled.
  void evaluate(const float* x, const float* y, const float* z, std::size_t n, float* v, float* gx,
                float* gy, float* gz) const override;

  // The functions below change the cache: call them only while no thread evaluates it (nor
  // a program that uses it), as between an edit and the next frame.

  // Drops the bricks whose samples meet the world box (closed); they refill on demand.
  void invalidate(const Box3& worldBox);
  // Drops every brick.
  void clear();
  // After an edit of `tree` whose field changed only inside `dirty` (EditResult::dirty):
  // recompiles the exact program of the node's subtree (picking up parameter edits, edits
  // of the subtree's structure and of the transforms above it), drops the bricks that meet
  // `dirty` and those that no longer meet the subtree's bounds. The node must still exist
  // and satisfy Program::canReplace (throws blot::Error otherwise; the cache is unchanged).
  void update(const Tree& tree, const Box3& dirty, const CompileOptions& inner = {});

  NodeId node() const { return id_; }
  double voxel() const { return h_; }
  ValueFilter valueFilter() const { return filter_; }
  // World box outside which the cached field is 0 (the subtree's bounds).
  Box3 bounds() const;
  // Lipschitz bound of the subtree's field (world units^-1).
  double lipschitz() const;
  // The exact program of the subtree that fills the bricks.
  const Program& program() const { return program_; }

  // World coordinate of lattice line i along an axis: float(i * h). Every sample lies at
  // such coordinates, and a query there reproduces the sample.
  float latticeCoord(std::int64_t i) const { return float(double(i) * h_); }
  // World box spanned by the samples of a brick (its voxels plus the apron).
  Box3 brickBounds(const BrickCoord& b) const;
  // Coordinates of the bricks held now, in no particular order (not while evaluating).
  std::vector<BrickCoord> brickCoords() const;

  std::size_t brickCount() const;
  std::size_t bytes() const;
  FieldCacheStats stats() const;

  struct Brick;
  struct Impl;

 private:
  const Brick* acquire(const BrickCoord& key) const;
  void fill(Brick& b, const BrickCoord& key) const;
  void dropIf(const Box3& dirty, bool alsoOutsideBounds);
  void compileProgram(const Tree& tree, const CompileOptions& inner);
  void rebuildIndex();

  NodeId id_ = blobtree::kNoNode;
  double h_ = 0, invH_ = 0;
  ValueFilter filter_ = ValueFilter::Trilinear;
  Program program_;
  Box3 bounds_;
  std::unique_ptr<Impl> impl_;
  mutable std::atomic<std::size_t> fills_{0}, exactSamples_{0}, uniform_{0};
};

// ---- Automatic placement (ALGORITHMS.md §2.6) ---------------------------------------------

struct CachePlan {
  std::map<NodeId, double> voxel;  // node to cache -> voxel size (world units)
  bool contains(NodeId id) const { return voxel.count(id) != 0; }
  std::size_t size() const { return voxel.size(); }
};

struct PlanOptions {
  double voxelFraction = 0.5;  // voxel size as a fraction of the mesher's cell (<= 1)
  int minDepth = 1;            // composition depths that may be cached (the root is 0 and
  int maxDepth = 2;            // never cached)
};

// Composition depth of a node: the number of its ancestors that are not pure placement
// (Transform) nodes. The root has depth 0, its children 1, and a node reached through a
// transform node has the depth of the transform.
int compositionDepth(const Tree& tree, NodeId id);

// Whether a child subtree is worth caching over: seen through Transform nodes, it is an
// operator or a deformation (twist, taper, bend), not a lone primitive.
bool isCompositeChild(const Tree& tree, NodeId child);

// The placement of §2.6: every operator node with composition depth in [minDepth, maxDepth]
// (never the root) that has a composite child and that Program::canReplace allows (no
// twist, taper or bend above it: a cached node may contain deformations, and so sits above
// them). Each gets voxel = voxelFraction * meshCellSize, finer than the mesher's cell since
// the reconstruction error grows with the voxel. Nested nodes (a depth-1 and a depth-2 node
// below it) are both planned: CacheSet evaluates the outer one's exact samples through the
// inner one, so an edit elsewhere in the outer subtree refills only the outer bricks.
// Throws blot::Error unless meshCellSize > 0 and 0 < voxelFraction.
CachePlan planCaches(const Tree& tree, double meshCellSize, const PlanOptions& options = {});

struct CacheUpdate {
  std::size_t kept = 0;     // caches kept (recompiled; bricks outside `dirty` kept)
  std::size_t created = 0;  // caches new in the plan
  std::size_t dropped = 0;  // caches no longer in the plan (or whose voxel changed)
};

// The caches of a tree: builds a FieldCache per planned node and gives the CompileOptions
// that route the planned subtrees through them. Caches of equal voxel size nest: a cache's
// exact program evaluates the planned nodes inside its subtree through their caches.
//
// Usage:  CacheSet caches(tree, meshCell);
//         Program prog = Program::compile(tree, caches.options());
//         ... edit: EditResult r = history.setParam(...);
//         caches.update(tree, r.dirty);
//         prog = Program::compile(tree, caches.options());   // always recompile after edits
//
// Thread-safety: evaluation through the caches is thread-safe; the constructors, update(),
// invalidate() and clear() need exclusive access (no evaluation in flight).
class CacheSet {
 public:
  CacheSet() = default;
  // Automatic placement: planCaches(tree, meshCellSize, options); update() replans.
  CacheSet(const Tree& tree, double meshCellSize, const PlanOptions& options = {},
           ValueFilter values = ValueFilter::Trilinear);
  // An explicit plan; update() keeps the planned nodes that still exist and may be
  // replaced. Throws blot::Error for a node that is not in the tree or may not be replaced.
  CacheSet(const Tree& tree, const CachePlan& plan, ValueFilter values = ValueFilter::Trilinear);
  CacheSet(CacheSet&&) noexcept;
  CacheSet& operator=(CacheSet&&) noexcept;
  ~CacheSet();

  // Sources for Program::compile(tree, options()); valid until the next update() or
  // destruction of the set.
  const CompileOptions& options() const { return options_; }
  const CachePlan& plan() const { return plan_; }

  // After an edit of `tree` (structural or not) whose field changed only inside `dirty`:
  //  1. replan (automatic mode) or filter the explicit plan by what still exists and may be
  //     replaced;
  //  2. caches whose node left the plan, or whose voxel changed, are dropped;
  //  3. new planned nodes get fresh caches;
  //  4. every kept cache recompiles its exact program from the edited tree (parameter and
  //     structural edits inside its subtree, transforms above it, nested caches that came or
  //     went) and drops only its bricks that meet `dirty` — outside `dirty` the field, and so
  //     every sample there, is unchanged.
  // Inner caches are updated before the caches that contain them. Recompile the programs
  // that use options() afterwards: the previous options() may name dropped caches.
  CacheUpdate update(const Tree& tree, const Box3& dirty);

  // Forwards to every cache (for a dirty box of a field change the caller recompiles for).
  void invalidate(const Box3& worldBox);
  void clear();

  std::size_t size() const { return caches_.size(); }
  const FieldCache* find(NodeId id) const;
  std::vector<NodeId> nodes() const;
  FieldCacheStats stats() const;  // summed over the caches

 private:
  void build(const Tree& tree, const CachePlan& plan, const Box3& dirty, CacheUpdate* report);

  std::map<NodeId, std::unique_ptr<FieldCache>> caches_;
  CompileOptions options_;
  CachePlan plan_;
  bool automatic_ = false;
  double meshCell_ = 0;
  PlanOptions planOptions_;
  ValueFilter values_ = ValueFilter::Trilinear;
};

}  // namespace blot::polygonize
