#include "blot/polygonize/field_cache.h"

#include <tbb/concurrent_hash_map.h>
#include <tbb/enumerable_thread_specific.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "blot/blobtree/error.h"

namespace blot::polygonize {

using blobtree::FieldSoA;
using blobtree::Node;
using blobtree::NodeClass;
using blobtree::NodeType;
using blobtree::PointsSoA;
using blobtree::Workspace;

namespace {

constexpr int kS = FieldCache::kBrickSamples;           // 11 samples per brick edge
constexpr int kRow = kS, kSlab = kS * kS;               // index strides along y and z
constexpr std::size_t kSamples = std::size_t(kS) * kS * kS;  // 1331
// Lattice coordinates stay below 2^28 voxels from the origin, so brick coordinates fit in
// 32 bits with room to spare and float(i * h) keeps distinct lattice lines apart.
constexpr double kMaxLattice = double(1 << 28);

struct KeyHashCompare {
  static std::size_t hash(const BrickCoord& k) {
    // A multiplicative mix of the three coordinates (neighbouring bricks spread apart).
    std::uint64_t h = std::uint64_t(std::uint32_t(k.x)) * 0x9E3779B97F4A7C15ull;
    h ^= std::uint64_t(std::uint32_t(k.y)) * 0xC2B2AE3D27D4EB4Full;
    h ^= std::uint64_t(std::uint32_t(k.z)) * 0x165667B19E3779F9ull;
    return std::size_t(h ^ (h >> 29));
  }
  static bool equal(const BrickCoord& a, const BrickCoord& b) { return a == b; }
};

// Per-thread scratch of a brick fill: the 11^3 sample points and their values.
struct FillScratch {
  Workspace ws;
  std::vector<float> x = std::vector<float>(kSamples), y = std::vector<float>(kSamples),
                     z = std::vector<float>(kSamples), v = std::vector<float>(kSamples);
};

// Cell index i and fraction a in [0, 1] of coordinate x on the lattice float(i * h), so that
// x = float(i * h) gives a = 0 exactly (the sample is reproduced bit for bit). The fraction
// is (x - x_i) / h rather than over the float cell width x_{i+1} - x_i, which differs from h
// by the coordinates' rounding (a relative 2^-24 |x| / h): no division, and a at the cell's
// far end is 1 up to that rounding.
inline void locate(float x, double h, double invH, std::int64_t& i, float& a) {
  std::int64_t k = std::int64_t(std::floor(double(x) * invH));
  float x0 = float(double(k) * h);
  // The product may land one cell off the float lattice; step to the right cell.
  while (x < x0) --k, x0 = float(double(k) * h);
  float x1 = float(double(k + 1) * h);
  while (x >= x1) ++k, x0 = x1, x1 = float(double(k + 1) * h);
  i = k;
  a = std::min(1.f, float((double(x) - double(x0)) * invH));
}

// Four floats operated on together (GCC and Clang vector extension; SSE on x86-64).
typedef float V4 __attribute__((vector_size(16)));

// Tri-quadratic B-spline weights on the stencil of the nearest lattice point (the half-cell
// shift): with cell fraction a, the nearest lattice point is the cell's lower corner plus c
// (0 or 1), the stencil is that point -1, 0, +1, and t = a - c + 1/2 lies in [0, 1).
struct Quad {
  int c;             // offset of the stencil's centre from the cell's lower corner
  float w[3], d[3];  // weights and derivative weights (per lattice unit, not yet over h)
};
inline Quad quadWeights(float a) {
  Quad q;
  float t;
  if (a < 0.5f) q.c = 0, t = a + 0.5f;
  else q.c = 1, t = a - 0.5f;
  float s = 1 - t;
  q.w[0] = 0.5f * s * s, q.w[1] = 0.5f + t - t * t, q.w[2] = 0.5f * t * t;
  q.d[0] = t - 1, q.d[1] = 1 - 2 * t, q.d[2] = t;
  return q;
}

}  // namespace

struct FieldCache::Brick {
  std::unique_ptr<float[]> samples;  // kSamples values, x fastest; null when uniform
  float uniform = 0;                 // the value of every sample when samples is null
};

struct FieldCache::Impl {
  using Map = tbb::concurrent_hash_map<BrickCoord, Brick, KeyHashCompare>;
  Map map;  // owns the bricks; its entry locks make each fill happen once
  tbb::enumerable_thread_specific<FillScratch> scratch;

  // A lock-free read path in front of the map: a dense grid of pointers to the published
  // bricks over the brick range of the subtree's bounds (when that grid is small enough).
  // A fill stores its brick's pointer with release order while it still holds the entry's
  // lock; a reader that loads a non-null pointer with acquire order sees the whole brick.
  std::unique_ptr<std::atomic<const Brick*>[]> index;
  std::int64_t lo[3] = {0, 0, 0};  // brick coordinates of the grid's first cell
  std::int64_t dim[3] = {0, 0, 0};
  std::size_t indexSize = 0;

  // Grid slot of a brick, or -1 outside the grid (or without a grid).
  std::int64_t slot(const BrickCoord& k) const {
    const std::int64_t c[3] = {std::int64_t(k.x) - lo[0], std::int64_t(k.y) - lo[1], std::int64_t(k.z) - lo[2]};
    if (!index || c[0] < 0 || c[1] < 0 || c[2] < 0 || c[0] >= dim[0] || c[1] >= dim[1] || c[2] >= dim[2]) return -1;
    return (c[2] * dim[1] + c[1]) * dim[0] + c[0];
  }
};

namespace {
// Approximate bytes of one map entry besides the samples: the node (key, value, lock, link)
// and its share of the bucket array.
constexpr std::size_t kEntryBytes = sizeof(BrickCoord) + sizeof(void*) * 2 + 32;
// The dense read index is used up to this many slots (8 bytes each: 16 MiB).
constexpr std::int64_t kMaxIndexSlots = std::int64_t(1) << 21;
}  // namespace

// ---- Construction and compilation -----------------------------------------------------------

FieldCache::FieldCache(const Tree& tree, NodeId id, double voxel, Options options)
    : id_(id), filter_(options.values), impl_(std::make_unique<Impl>()) {
  if (!(voxel > 0) || !std::isfinite(voxel))
    throw Error("field cache: the voxel size must be a positive finite number (got " +
                std::to_string(voxel) + ")");
  h_ = voxel;
  invH_ = 1 / voxel;
  compileProgram(tree, options.inner);
}

FieldCache::~FieldCache() = default;

void FieldCache::compileProgram(const Tree& tree, const CompileOptions& inner) {
  if (!tree.contains(id_))
    throw Error("field cache: node " + std::to_string(id_) + " is not in the tree");
  if (!Program::canReplace(tree, id_))
    throw Error("field cache: node " + std::to_string(id_) +
                " lies under a twist, taper or bend and cannot be cached; cache a node above "
                "the deformation instead");
  // The exact program of the subtree in world space; nested caches (never this one) may
  // stand in for nodes inside it.
  CompileOptions opts = inner;
  opts.sources.erase(id_);
  Program prog = Program::compile(tree.worldSubtree(id_), opts);
  Box3 b = prog.bounds();
  if (!b.isEmpty())
    for (int a = 0; a < 3; ++a)
      if (!(std::abs(b.lo[a]) * invH_ < kMaxLattice && std::abs(b.hi[a]) * invH_ < kMaxLattice))
        throw Error("field cache: voxel size " + std::to_string(h_) +
                    " is too small for the bounds of node " + std::to_string(id_) +
                    " (more than 2^28 voxels from the origin); use a coarser voxel");
  program_ = std::move(prog);
  bounds_ = b;
  rebuildIndex();
}

void FieldCache::rebuildIndex() {
  Impl& m = *impl_;
  m.index.reset();
  m.indexSize = 0;
  if (bounds_.isEmpty()) return;
  // Bricks reached by points in the bounds, with one brick of margin for the rounding of
  // the lattice coordinates.
  std::int64_t total = 1;
  for (int a = 0; a < 3; ++a) {
    std::int64_t c0 = std::int64_t(std::floor(bounds_.lo[a] * invH_)) - 1;
    std::int64_t c1 = std::int64_t(std::floor(bounds_.hi[a] * invH_)) + 1;
    m.lo[a] = (c0 >> 3) - 1;
    m.dim[a] = (c1 >> 3) + 1 - m.lo[a] + 1;
    total *= m.dim[a];
    if (total > kMaxIndexSlots) return;  // too fine a lattice for a dense index: map only
  }
  m.indexSize = std::size_t(total);
  m.index = std::make_unique<std::atomic<const Brick*>[]>(m.indexSize);
  for (std::size_t i = 0; i < m.indexSize; ++i) m.index[i].store(nullptr, std::memory_order_relaxed);
  // Publish the bricks already held.
  for (auto it = m.map.begin(); it != m.map.end(); ++it)
    if (std::int64_t s = m.slot(it->first); s >= 0) m.index[s].store(&it->second, std::memory_order_relaxed);
}

void FieldCache::update(const Tree& tree, const Box3& dirty, const CompileOptions& inner) {
  compileProgram(tree, inner);
  dropIf(dirty, true);
}

Box3 FieldCache::bounds() const { return bounds_; }
double FieldCache::lipschitz() const { return program_.lipschitz(); }

// ---- Bricks ---------------------------------------------------------------------------------

Box3 FieldCache::brickBounds(const BrickCoord& b) const {
  const std::int64_t c[3] = {b.x, b.y, b.z};
  Box3 r;
  for (int a = 0; a < 3; ++a) {
    r.lo[a] = latticeCoord(c[a] * kBrickCells - 1);
    r.hi[a] = latticeCoord(c[a] * kBrickCells + kBrickCells + 1);
  }
  return r;
}

const FieldCache::Brick* FieldCache::acquire(const BrickCoord& key) const {
  Impl& m = *impl_;
  // Fastest path: the lock-free index.
  const std::int64_t s = m.slot(key);
  if (s >= 0)
    if (const Brick* b = m.index[s].load(std::memory_order_acquire)) return b;
  // Fast path: a published brick. find() waits while another thread holds the entry for
  // writing, that is until its fill is complete.
  {
    Impl::Map::const_accessor ca;
    if (impl_->map.find(ca, key)) return &ca->second;
  }
  // Slow path: insert the entry locked for writing and fill it once; a thread that raced us
  // here waits on the lock and finds the brick filled. Entries stay at their address until
  // erased, and erasing needs exclusive access, so the pointer outlives the accessor.
  Impl::Map::accessor wa;
  if (impl_->map.insert(wa, key)) {
    try {
      fill(wa->second, key);
    } catch (...) {
      impl_->map.erase(wa);
      throw;
    }
    if (s >= 0) m.index[s].store(&wa->second, std::memory_order_release);
  }
  return &wa->second;
}

void FieldCache::fill(Brick& brick, const BrickCoord& key) const {
  FillScratch& s = impl_->scratch.local();
  const Box3 box = brickBounds(key);
  fills_.fetch_add(1, std::memory_order_relaxed);
  // Skip space the subtree cannot reach: the interval bound is 0 only when no primitive
  // survives specialisation to the brick, where the exact samples would all be 0.
  if (program_.interval(box, s.ws).second <= 0.f) {
    brick.uniform = 0;
    uniform_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  // The brick's lattice points -1 .. 9 along each axis, x fastest.
  const std::int64_t base[3] = {std::int64_t(key.x) * kBrickCells - 1,
                                std::int64_t(key.y) * kBrickCells - 1,
                                std::int64_t(key.z) * kBrickCells - 1};
  float cx[kS], cy[kS], cz[kS];
  for (int i = 0; i < kS; ++i) {
    cx[i] = latticeCoord(base[0] + i);
    cy[i] = latticeCoord(base[1] + i);
    cz[i] = latticeCoord(base[2] + i);
  }
  std::size_t q = 0;
  for (int k = 0; k < kS; ++k)
    for (int j = 0; j < kS; ++j)
      for (int i = 0; i < kS; ++i, ++q) s.x[q] = cx[i], s.y[q] = cy[j], s.z[q] = cz[k];
  // Exact samples in one batch run specialised to the brick.
  program_.evaluateInBox(PointsSoA{s.x.data(), s.y.data(), s.z.data(), kSamples}, FieldSoA{s.v.data()},
                         box, s.ws);
  exactSamples_.fetch_add(kSamples, std::memory_order_relaxed);
  // Publish: one value if all samples are equal, else the samples.
  const float first = s.v[0];
  if (std::all_of(s.v.begin(), s.v.end(), [&](float f) { return f == first; })) {
    brick.uniform = first;
    uniform_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  brick.samples = std::make_unique<float[]>(kSamples);
  std::copy(s.v.begin(), s.v.end(), brick.samples.get());
}

void FieldCache::dropIf(const Box3& dirty, bool alsoOutsideBounds) {
  std::vector<BrickCoord> drop;
  std::size_t uniformDropped = 0;
  for (auto it = impl_->map.begin(); it != impl_->map.end(); ++it) {
    Box3 bb = brickBounds(it->first);
    bool meets = !dirty.isEmpty() && bb.overlaps(dirty);
    bool outside = alsoOutsideBounds && (bounds_.isEmpty() || !bb.overlaps(bounds_));
    if (meets || outside) {
      drop.push_back(it->first);
      if (!it->second.samples) ++uniformDropped;
    }
  }
  for (const BrickCoord& k : drop) {
    if (std::int64_t s = impl_->slot(k); s >= 0) impl_->index[s].store(nullptr, std::memory_order_relaxed);
    impl_->map.erase(k);
  }
  uniform_.fetch_sub(uniformDropped, std::memory_order_relaxed);
}

void FieldCache::invalidate(const Box3& worldBox) {
  if (worldBox.isEmpty()) return;
  dropIf(worldBox, false);
}

void FieldCache::clear() {
  for (std::size_t i = 0; i < impl_->indexSize; ++i) impl_->index[i].store(nullptr, std::memory_order_relaxed);
  impl_->map.clear();
  uniform_.store(0, std::memory_order_relaxed);
}

std::vector<BrickCoord> FieldCache::brickCoords() const {
  std::vector<BrickCoord> out;
  out.reserve(impl_->map.size());
  for (auto it = impl_->map.begin(); it != impl_->map.end(); ++it) out.push_back(it->first);
  return out;
}

std::size_t FieldCache::brickCount() const { return impl_->map.size(); }

std::size_t FieldCache::bytes() const {
  std::size_t n = impl_->map.size(), u = std::min(n, uniform_.load(std::memory_order_relaxed));
  return (n - u) * kSamples * sizeof(float) + n * (sizeof(Brick) + kEntryBytes) +
         impl_->indexSize * sizeof(std::atomic<const Brick*>);
}

FieldCacheStats FieldCache::stats() const {
  FieldCacheStats st;
  st.bricks = brickCount();
  st.uniformBricks = std::min(st.bricks, uniform_.load(std::memory_order_relaxed));
  st.bytes = bytes();
  st.fills = fills_.load(std::memory_order_relaxed);
  st.exactSamples = exactSamples_.load(std::memory_order_relaxed);
  return st;
}

// ---- Evaluation -----------------------------------------------------------------------------

void FieldCache::evaluate(const float* x, const float* y, const float* z, std::size_t n, float* v,
                          float* gx, float* gy, float* gz) const {
  const bool grad = gx != nullptr;
  const bool quadValues = filter_ == ValueFilter::TriQuadratic;
  const bool stencil = grad || quadValues;
  const float invH = float(invH_);
  const Box3& B = bounds_;
  const Impl& m = *impl_;
  BrickCoord lastKey;
  const Brick* last = nullptr;

  // Points run in chunks of up to 256 in two passes: the first finds each point's cell and
  // brick and prefetches the samples it will read, the second reconstructs. Warm queries
  // are bound by memory latency, and the split lets many sample loads be in flight at once.
  constexpr std::size_t kChunk = 256;
  const float* cell[kChunk];  // the cell's lower corner sample; null: use konst
  float konst[kChunk], fx[kChunk], fy[kChunk], fz[kChunk];

  for (std::size_t b = 0; b < n; b += kChunk) {
    const std::size_t e = std::min(n, b + kChunk);

    // Pass 1: cells, bricks, prefetches.
    for (std::size_t p = b; p < e; ++p) {
      const std::size_t q = p - b;
      const float px = x[p], py = y[p], pz = z[p];
      cell[q] = nullptr, konst[q] = 0;
      // Outside the subtree's bounds (or not a number) the field is 0: no brick is touched.
      if (!(px >= B.lo.x && px <= B.hi.x && py >= B.lo.y && py <= B.hi.y && pz >= B.lo.z && pz <= B.hi.z)) continue;
      // Cell and fraction per axis on the lattice float(i * h).
      std::int64_t ix, iy, iz;
      locate(px, h_, invH_, ix, fx[q]);
      locate(py, h_, invH_, iy, fy[q]);
      locate(pz, h_, invH_, iz, fz[q]);
      // The brick holding the cell (arithmetic shifts round towards -infinity): the previous
      // point's, else the lock-free index, else the map (which fills it if need be).
      const BrickCoord key{std::int32_t(ix >> 3), std::int32_t(iy >> 3), std::int32_t(iz >> 3)};
      if (!last || !(key == lastKey)) {
        const std::int64_t slot = m.slot(key);
        last = slot >= 0 ? m.index[slot].load(std::memory_order_acquire) : nullptr;
        if (!last) last = acquire(key);
        lastKey = key;
      }
      if (!last->samples) {
        konst[q] = last->uniform;
        continue;
      }
      // Cell's lower corner inside the brick, shifted by the one-sample apron.
      const int lx = int(ix & 7) + 1, ly = int(iy & 7) + 1, lz = int(iz & 7) + 1;
      const float* c = last->samples.get() + (lz * kSlab + ly * kRow + lx);
      cell[q] = c;
      if (stencil) {
        // The 3 x 3 rows of the B-spline stencil span the cell's rows -1 .. +2.
        for (int k = -1; k <= 2; ++k)
          for (int j = -1; j <= 2; ++j) __builtin_prefetch(c + k * kSlab + j * kRow - 1);
      } else {
        __builtin_prefetch(c), __builtin_prefetch(c + kRow);
        __builtin_prefetch(c + kSlab), __builtin_prefetch(c + kSlab + kRow);
      }
    }

    // Pass 2: reconstruction.
    for (std::size_t p = b; p < e; ++p) {
      const std::size_t q = p - b;
      const float* c = cell[q];
      if (!c) {
        // Outside the bounds or a uniform brick: constant, zero gradient.
        v[p] = konst[q];
        if (grad) gx[p] = gy[p] = gz[p] = 0;
        continue;
      }
      const float ax = fx[q], ay = fy[q], az = fz[q];
      // Values: trilinear on the cell's 8 corners (lerps exact at a = 0).
      if (!quadValues) {
        auto lerp = [](float a0, float a1, float t) { return a0 + t * (a1 - a0); };
        float c00 = lerp(c[0], c[1], ax), c10 = lerp(c[kRow], c[kRow + 1], ax);
        float c01 = lerp(c[kSlab], c[kSlab + 1], ax), c11 = lerp(c[kSlab + kRow], c[kSlab + kRow + 1], ax);
        v[p] = lerp(lerp(c00, c10, ay), lerp(c01, c11, ay), az);
      }
      if (!stencil) continue;

      // Tri-quadratic B-spline on the 3^3 stencil of the nearest lattice point: its first
      // sample is the cell's corner + (c - 1) along each axis. The four sums (value, d/dx,
      // d/dy, d/dz) run as the lanes of one 4-vector: sample (i, j, k) weighs
      // X_i * Y_j * Z_k, with X_i = (wx_i, dx_i, wx_i, wx_i), Y_j = (wy_j, wy_j, dy_j, wy_j)
      // and Z_k = (wz_k, wz_k, wz_k, dz_k), summed as sum_k Z_k sum_j Y_j sum_i X_i s_ijk.
      const Quad qx = quadWeights(ax), qy = quadWeights(ay), qz = quadWeights(az);
      const float* st = c + ((qz.c - 1) * kSlab + (qy.c - 1) * kRow + (qx.c - 1));
      const V4 X[3] = {{qx.w[0], qx.d[0], qx.w[0], qx.w[0]}, {qx.w[1], qx.d[1], qx.w[1], qx.w[1]},
                       {qx.w[2], qx.d[2], qx.w[2], qx.w[2]}};
      V4 acc = {0, 0, 0, 0};
      for (int k = 0; k < 3; ++k) {
        V4 sk = {0, 0, 0, 0};
        for (int j = 0; j < 3; ++j) {
          const float* r = st + k * kSlab + j * kRow;
          const V4 row = X[0] * r[0] + X[1] * r[1] + X[2] * r[2];
          const V4 Y = {qy.w[j], qy.w[j], qy.d[j], qy.w[j]};
          sk += Y * row;
        }
        const V4 Z = {qz.w[k], qz.w[k], qz.w[k], qz.d[k]};
        acc += Z * sk;
      }
      if (quadValues) v[p] = acc[0];
      if (grad) {
        // Derivative weights are per lattice unit: divide by h for world units.
        gx[p] = acc[1] * invH;
        gy[p] = acc[2] * invH;
        gz[p] = acc[3] * invH;
      }
    }
  }
}

// ---- Placement ------------------------------------------------------------------------------

int compositionDepth(const Tree& tree, NodeId id) {
  int d = 0;
  for (NodeId a = tree.parentOf(id); a != blobtree::kNoNode; a = tree.parentOf(a))
    if (tree.node(a).type != NodeType::Transform) ++d;
  return d;
}

bool isCompositeChild(const Tree& tree, NodeId child) {
  const Node* n = &tree.node(child);
  while (n->type == NodeType::Transform && !n->children.empty()) n = &tree.node(n->children[0]);
  return blobtree::nodeClass(n->type) == NodeClass::Operator || n->type == NodeType::Twist ||
         n->type == NodeType::Taper || n->type == NodeType::Bend || n->type == NodeType::Mirror;
}

CachePlan planCaches(const Tree& tree, double meshCellSize, const PlanOptions& options) {
  if (!(meshCellSize > 0) || !std::isfinite(meshCellSize))
    throw Error("cache placement: the mesh cell size must be a positive finite number");
  if (!(options.voxelFraction > 0) || !std::isfinite(options.voxelFraction))
    throw Error("cache placement: the voxel fraction must be a positive finite number");
  CachePlan plan;
  if (tree.empty()) return plan;
  const double voxel = options.voxelFraction * meshCellSize;
  for (NodeId id : tree.subtree(tree.root())) {
    // Never the root: new primitives are added there, so its cache would always be dirty.
    if (id == tree.root()) continue;
    const Node& n = tree.node(id);
    // Composition nodes only, at the planned depths.
    if (blobtree::nodeClass(n.type) != NodeClass::Operator) continue;
    const int d = compositionDepth(tree, id);
    if (d < std::max(1, options.minDepth) || d > options.maxDepth) continue;
    // Above deformations, never below one (the program's coordinates there are not world
    // coordinates).
    if (!Program::canReplace(tree, id)) continue;
    // Worth it only over more than a handful of primitives: a composite child.
    if (std::none_of(n.children.begin(), n.children.end(),
                     [&](NodeId c) { return isCompositeChild(tree, c); }))
      continue;
    plan.voxel[id] = voxel;
  }
  return plan;
}

// ---- CacheSet -------------------------------------------------------------------------------

CacheSet::CacheSet(const Tree& tree, double meshCellSize, const PlanOptions& options, ValueFilter values)
    : automatic_(true), meshCell_(meshCellSize), planOptions_(options), values_(values) {
  build(tree, planCaches(tree, meshCellSize, options), Box3{}, nullptr);
}

CacheSet::CacheSet(const Tree& tree, const CachePlan& plan, ValueFilter values) : values_(values) {
  build(tree, plan, Box3{}, nullptr);
}

CacheSet::CacheSet(CacheSet&&) noexcept = default;
CacheSet& CacheSet::operator=(CacheSet&&) noexcept = default;
CacheSet::~CacheSet() = default;

namespace {
bool isStrictDescendant(const Tree& tree, NodeId node, NodeId ancestor) {
  for (NodeId a = tree.parentOf(node); a != blobtree::kNoNode; a = tree.parentOf(a))
    if (a == ancestor) return true;
  return false;
}
int treeDepth(const Tree& tree, NodeId id) {
  int d = 0;
  for (NodeId a = tree.parentOf(id); a != blobtree::kNoNode; a = tree.parentOf(a)) ++d;
  return d;
}
}  // namespace

void CacheSet::build(const Tree& tree, const CachePlan& plan, const Box3& dirty, CacheUpdate* report) {
  try {
    // Inner caches first, so that every cache can name the caches nested in it.
    std::vector<std::pair<int, NodeId>> order;
    for (const auto& [id, voxel] : plan.voxel) order.push_back({-treeDepth(tree, id), id});
    std::sort(order.begin(), order.end());

    std::map<NodeId, std::unique_ptr<FieldCache>> next;
    for (const auto& [negDepth, id] : order) {
      const double voxel = plan.voxel.at(id);
      // Nested sources: planned trilinear caches of the same voxel strictly inside id.
      FieldCache::Options opts;
      opts.values = values_;
      if (values_ == ValueFilter::Trilinear)
        for (const auto& [q, cache] : next)
          if (cache->voxel() == voxel && isStrictDescendant(tree, q, id)) opts.inner.sources[q] = cache.get();
      auto old = caches_.find(id);
      if (old != caches_.end() && old->second->voxel() == voxel && old->second->valueFilter() == values_) {
        // Kept: recompile from the edited tree and drop the bricks the edit touched.
        old->second->update(tree, dirty, opts.inner);
        next[id] = std::move(old->second);
        caches_.erase(old);
        if (report) ++report->kept;
      } else {
        next[id] = std::make_unique<FieldCache>(tree, id, voxel, opts);
        if (report) ++report->created;
      }
    }
    // What is left of the old set is no longer planned; no kept cache refers to it now.
    if (report) report->dropped = caches_.size();
    caches_ = std::move(next);
    plan_ = plan;
    options_.sources.clear();
    for (const auto& [id, cache] : caches_) options_.sources[id] = cache.get();
  } catch (...) {
    // Kept caches may have been recompiled against caches about to be destroyed: start over.
    caches_.clear();
    plan_ = {};
    options_.sources.clear();
    throw;
  }
}

CacheUpdate CacheSet::update(const Tree& tree, const Box3& dirty) {
  CachePlan plan;
  if (automatic_) {
    plan = planCaches(tree, meshCell_, planOptions_);
  } else {
    for (const auto& [id, voxel] : plan_.voxel)
      if (tree.contains(id) && Program::canReplace(tree, id)) plan.voxel[id] = voxel;
  }
  CacheUpdate report;
  build(tree, plan, dirty, &report);
  return report;
}

void CacheSet::invalidate(const Box3& worldBox) {
  for (auto& [id, cache] : caches_) cache->invalidate(worldBox);
}

void CacheSet::clear() {
  for (auto& [id, cache] : caches_) cache->clear();
}

const FieldCache* CacheSet::find(NodeId id) const {
  auto it = caches_.find(id);
  return it == caches_.end() ? nullptr : it->second.get();
}

std::vector<NodeId> CacheSet::nodes() const {
  std::vector<NodeId> out;
  for (const auto& [id, cache] : caches_) out.push_back(id);
  return out;
}

FieldCacheStats CacheSet::stats() const {
  FieldCacheStats sum;
  for (const auto& [id, cache] : caches_) {
    FieldCacheStats s = cache->stats();
    sum.bricks += s.bricks, sum.uniformBricks += s.uniformBricks, sum.bytes += s.bytes;
    sum.fills += s.fills, sum.exactSamples += s.exactSamples;
  }
  return sum;
}

}  // namespace blot::polygonize
