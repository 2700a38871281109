// The compiled field program: the tree flattened into an array of nodes with integer links,
// evaluated for batches of points in structure-of-arrays form (no virtual call per sample;
// libfive's array evaluator is the model). Before a batch runs, the program is specialised
// to the batch's bounding box: subtrees whose world-space bounds miss the box are dropped,
// so with compact support a batch touches only the few primitives near it. Points given in
// any order are first binned into cells of a grid (a counting sort) so that batches are
// spatially coherent.
//
// Affine transforms that are similarities (rotation, uniform scale, translation) are folded
// into the primitives' skeletons at compile time; other transforms and the warps push a new
// coordinate frame for their subtree.
//
// Precision: float, against the double-precision ReferenceEvaluator; the conformance suite
// checks agreement within float tolerance, also for models a million units from the origin.
// Two things keep it there: skeleton positions are stored as a float pair (high part and
// rounding remainder), so a point's offset from a skeleton is formed without cancellation;
// and points may be given relative to an origin in double (PointsSoA::origin), so that
// points far out are not rounded to float's coarse spacing there (0.0625 at 1e6). Surface
// colours come from colorsInBox().
#pragma once

#include <cstddef>
#include <map>
#include <memory>

#include "blot/blobtree/eval_reference.h"
#include "blot/blobtree/node.h"

namespace blot::blobtree {

inline constexpr std::size_t kBatchSize = 256;

// Points in structure-of-arrays form: point i is origin + (x[i], y[i], z[i]) in world space.
// Far from the world's origin, give an origin near the points (a brick corner, a tile's
// eye) so that the float offsets stay small and exact.
struct PointsSoA {
  const float* x = nullptr;
  const float* y = nullptr;
  const float* z = nullptr;
  std::size_t n = 0;
  Vec3 origin{};
};

// Outputs: value always; the gradient when gx, gy and gz are all set.
struct FieldSoA {
  float* value = nullptr;
  float* gx = nullptr;
  float* gy = nullptr;
  float* gz = nullptr;
  bool wantsGradient() const { return gx && gy && gz; }
};

// Per-thread scratch memory for evaluation; reuse one per thread to avoid allocation.
class Workspace {
 public:
  Workspace();
  ~Workspace();
  Workspace(Workspace&&) noexcept;
  Workspace& operator=(Workspace&&) noexcept;
  struct Impl;

 private:
  friend class Program;
  std::unique_ptr<Impl> impl_;
};

// A field computed elsewhere that the program can call for a whole subtree (the field cache
// of polygonize/ is one). It is called once per batch, never per point, and must be
// thread-safe. Points are in world coordinates, rounded to float.
class FieldSource {
 public:
  virtual ~FieldSource() = default;
  // Values (and gradients when gx is not null) at n points.
  virtual void evaluate(const float* x, const float* y, const float* z, std::size_t n, float* v,
                        float* gx, float* gy, float* gz) const = 0;
};

// Compile-time options: subtrees to take from external sources instead of compiling them.
struct CompileOptions {
  // Node id -> source. The source replaces the node's whole field as seen in world space
  // (Tree::worldSubtree(id)'s field): it receives world coordinates. Only nodes with no warp
  // (other than transforms) above them may be replaced (Program::canReplace).
  std::map<NodeId, const FieldSource*> sources;
};

// Counters for tests and the stats panel.
struct ProgramStats {
  std::size_t nodes = 0;        // compiled nodes
  std::size_t primitives = 0;   // compiled primitive nodes (a polyline counts its segments)
  std::size_t framePushes = 0;  // warps and non-similarity transforms
};

class Program {
 public:
  // Compiles a snapshot of the tree; the program does not refer to the tree afterwards and
  // is immutable, so one program can be shared by any number of threads.
  static Program compile(const Tree& tree, const CompileOptions& options = {});
  // Whether a FieldSource may replace node `id` (no twist, taper or bend above it, so the
  // program's coordinates there are world coordinates).
  static bool canReplace(const Tree& tree, NodeId id);

  Program();
  ~Program();
  Program(const Program&);
  Program& operator=(const Program&);
  Program(Program&&) noexcept;
  Program& operator=(Program&&) noexcept;

  // Evaluates n points in any order on the calling thread, using `ws` for scratch.
  void evaluate(const PointsSoA& pts, const FieldSoA& out, Workspace& ws) const;
  // The same, split across TBB's worker threads. Results do not depend on the thread count.
  void evaluateParallel(const PointsSoA& pts, const FieldSoA& out) const;

  // Evaluates points that all lie in `box` (world space): the program is specialised to the
  // box once and the points run in batches, without binning. Points outside the box get
  // wrong answers. For spatially coherent work such as meshing a brick.
  void evaluateInBox(const PointsSoA& pts, const FieldSoA& out, const Box3& box, Workspace& ws) const;

  // The same in two steps, for many calls on one box: prepareBox() specialises the program
  // to the box and keeps the result in `ws`; the *Prepared calls then skip that step. Any
  // other evaluation on `ws` discards the prepared box.
  void prepareBox(const Box3& box, Workspace& ws) const;
  void evaluatePrepared(const PointsSoA& pts, const FieldSoA& out, Workspace& ws) const;
  void colorsPrepared(const PointsSoA& pts, float* r, float* g, float* b, Workspace& ws) const;

  // Surface colours (linear RGB) at points that all lie in `box`, by the rules of
  // ReferenceEvaluator::color: blends mix by field contribution, CSG takes the deciding
  // child's colour, an operator's own colour overrides its subtree.
  void colorsInBox(const PointsSoA& pts, float* r, float* g, float* b, const Box3& box, Workspace& ws) const;

  // A conservative range [lo, hi] of the field over a world-space box, by interval
  // arithmetic on the specialised program (Lipschitz-free; exact for bounds, loose for sums).
  // Used to skip empty and full space when meshing.
  std::pair<float, float> interval(const Box3& box, Workspace& ws) const;

  // One point (uses a thread-local workspace); convenient, not fast. The point is the batch's
  // origin, so it is not rounded to float.
  FieldSample sample(const Vec3& p) const;
  double value(const Vec3& p) const { return sample(p).value; }

  Box3 bounds() const;       // world box outside which the field is 0
  double lipschitz() const;  // Lipschitz bound of the whole field
  ProgramStats stats() const;

  struct Impl;

 private:
  std::shared_ptr<const Impl> impl_;
};

}  // namespace blot::blobtree
