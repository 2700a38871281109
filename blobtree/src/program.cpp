#include "blot/blobtree/program.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <cstdint>
#include <functional>
#include <numbers>

#include "blot/blobtree/isa.h"
#include "box_tree.h"
#include "field_math.h"
#include "isa_dispatch.h"
#include "sketch_primitive.h"

namespace blot::blobtree {

namespace {

constexpr std::size_t kB = kBatchSize;

// Operators with more children than this get a box tree over them, so that specialising to
// a batch visits only the children whose boxes meet it.
constexpr std::uint32_t kIndexedChildren = 16;

enum class Op : std::uint8_t {
  Point, Segment, Disc, Ring, Sketch, Cone,                    // primitives (Cone: a tapered segment)
  Blend, Union, Intersection, Difference, Ricci, Bounded,      // n-ary operators
  Frame,                                                       // coordinate push/pop
  External,                                                    // a FieldSource
};

enum class Warp : std::uint8_t { None, Twist, Taper, Bend };

// One compiled node. Children are kids[first .. first + count).
struct CNode {
  Op op = Op::Point;
  Kernel kernel = Kernel::Wyvill;
  Warp warp = Warp::None;
  std::uint32_t first = 0, count = 0;
  std::int32_t index = -1;  // operators with many children: their box tree in Impl::indexes
  float lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};  // world-space bounds, for pruning
  // Primitives: p0 = centre or end a, p1 = b - a or the unit normal; invR2 = 1/R^2;
  // aux = 1/|b - a|^2 (segment) or the disc/ring radius. Operators: aux = n or tan(angle).
  // p0 is the float nearest the double position and p0lo the remainder, so that a point's
  // offset (x - p0) - p0lo keeps float precision even a million units out.
  float p0[3] = {0, 0, 0}, p0lo[3] = {0, 0, 0}, p1[3] = {0, 0, 0};
  float invR2 = 1, aux = 0;
  // Cone (a tapered polyline segment): the support radius r0 + t dr at parameter t along it;
  // invR2 is then 1 / min(R)^2 and rmax the larger end radius (for intervals).
  float r0 = 0, dr = 0, rmax = 0;
  // Frame: child = F^T warp(F (A p + b)), in double for accuracy of large bend radii.
  double A[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, b[3] = {0, 0, 0};
  double F[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  double FA[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, Fb[3] = {0, 0, 0};  // F A and F b, precomputed
  double k = 0;
  detail::BendConsts<double> bend;
  const FieldSource* source = nullptr;  // External
  // Sketch: the primitive (owned by Program::Impl), fed local = A p + b.
  const detail::PlanarField* sketch = nullptr;  // sketch primitives and reliefs
  // Colour: a primitive's own (or the default); an operator's override when hasColor.
  float color[3] = {0.8f, 0.8f, 0.8f};
  bool hasColor = false;
};

enum class StepKind : std::uint8_t { Exec, Push, Pop };
struct Step {
  const CNode* node;
  StepKind kind;
  std::uint32_t nargs;
};

struct alignas(64) Slot {
  float v[kB], gx[kB], gy[kB], gz[kB];
};
struct alignas(64) ColorSlot {
  float r[kB], g[kB], b[kB];
};
struct alignas(64) Frame {
  float x[kB], y[kB], z[kB];
  float J[9][kB];  // d(child coords)/d(parent coords), row-major, per point
};

// A double as the nearest float and the remainder. The rounded value goes through a volatile:
// this file is built with -fno-trapping-math, under which GCC 12 takes double(float(x)) for
// x itself and the remainder comes out as 0.
inline void splitFloat(double x, float& hi, float& lo) {
  volatile float rounded = float(x);
  hi = rounded;
  lo = float(x - double(hi));
}

// The origin that a batch's world-frame points are relative to: in double, and as a float
// pair (the nearest float and the remainder) for the primitives' offsets. Frames pushed
// below the world's have their own coordinates and the zero origin.
struct BatchOrigin {
  double d[3] = {0, 0, 0};
  float hi[3] = {0, 0, 0}, lo[3] = {0, 0, 0};
  bool zero = true;
  void set(const Vec3& o) {
    zero = o == Vec3{};
    for (int a = 0; a < 3; ++a) d[a] = o[a], splitFloat(o[a], hi[a], lo[a]);
  }
};
constexpr BatchOrigin kNoOrigin{};

}  // namespace

struct Program::Impl {
  std::vector<CNode> nodes;
  std::vector<std::uint32_t> kids;
  std::int64_t root = -1;
  std::vector<detail::BoxTree<float>> indexes;
  Box3 bounds;
  double lipschitz = 0;
  ProgramStats stats;
  std::vector<std::shared_ptr<const detail::PlanarField>> sketches;
};

struct Workspace::Impl {
  std::vector<Slot> slots;
  std::vector<ColorSlot> colors;
  std::vector<Frame> frames;
  std::vector<Step> tape;
  std::vector<std::uint32_t> hits;   // specialisation scratch: children found in box trees
  std::vector<std::uint32_t> group;  // point indices of a batch being split (evaluateGroup)
  std::vector<std::uint32_t> start;  // binning scratch
  std::shared_ptr<void> bins;        // the Bins of evaluate() (defined with the binning code)
  BatchOrigin origin;                // of the points in frames[0]
  alignas(64) float bx[kB], by[kB], bz[kB], bv[kB], bgx[kB], bgy[kB], bgz[kB];
};

Workspace::Workspace() : impl_(std::make_unique<Impl>()) {}
Workspace::~Workspace() = default;
Workspace::Workspace(Workspace&&) noexcept = default;
Workspace& Workspace::operator=(Workspace&&) noexcept = default;

Program::Program() : impl_(std::make_shared<Impl>()) {}
Program::~Program() = default;
Program::Program(const Program&) = default;
Program& Program::operator=(const Program&) = default;
Program::Program(Program&&) noexcept = default;
Program& Program::operator=(Program&&) noexcept = default;

// ---- Compilation ---------------------------------------------------------------------------

namespace {

// Whether an affine map is a similarity s*R + t; returns s.
bool similarityScale(const Affine& a, double& s) {
  const Mat3& m = a.linear;
  Mat3 mtm = m.transposed() * m;
  double s2 = mtm(0, 0);
  if (!(s2 > 0)) return false;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (std::abs(mtm(i, j) - (i == j ? s2 : 0.0)) > 1e-9 * s2) return false;
  s = std::sqrt(s2);
  return true;
}

class Compiler {
 public:
  Compiler(const Tree& t, const CompileOptions& o, Program::Impl& out) : tree_(t), opt_(o), out_(out) {}

  void run() {
    if (tree_.empty()) return;
    out_.root = compile(tree_.root(), Affine{}, {});
    out_.bounds = tree_.worldBounds();
    out_.lipschitz = tree_.lipschitz(tree_.root());
    out_.stats.nodes = out_.nodes.size();
  }

 private:
  // Ancestors from the nearest up, for mapping a box into world space.
  using Chain = std::vector<const Node*>;

  static Box3 toWorld(Box3 b, const Chain& chain) {
    for (const Node* n : chain) {
      if (b.isEmpty()) break;
      if (nodeClass(n->type) == NodeClass::Warp) b = detail::warpForwardBox(*n, b);
      if (n->transform) b = transformBox(n->transform->matrix(), b);
    }
    return b;
  }

  std::uint32_t emit(CNode c, const Box3& world, const std::vector<std::uint32_t>& children) {
    for (int i = 0; i < 3; ++i) {
      // Round the pruning box outwards so float rounding never prunes a contributing node.
      c.lo[i] = std::nextafter(float(world.lo[i]), -INFINITY);
      c.hi[i] = std::nextafter(float(world.hi[i]), INFINITY);
    }
    if (world.isEmpty()) c.lo[0] = 1, c.hi[0] = -1;  // never overlaps
    c.first = std::uint32_t(out_.kids.size());
    c.count = std::uint32_t(children.size());
    out_.kids.insert(out_.kids.end(), children.begin(), children.end());
    out_.nodes.push_back(c);
    return std::uint32_t(out_.nodes.size() - 1);
  }

  static void set3(float* d, const Vec3& v) { d[0] = float(v.x), d[1] = float(v.y), d[2] = float(v.z); }
  // A position as a float and its remainder.
  static void setSplit(CNode& c, const Vec3& v) {
    for (int i = 0; i < 3; ++i) splitFloat(v[i], c.p0[i], c.p0lo[i]);
  }

  // A frame push: child coordinates = F^T warp(F (A p + b)).
  std::uint32_t emitFrame(const Affine& acc, const Node* warpNode, std::uint32_t child,
                          const Box3& world) {
    CNode c;
    c.op = Op::Frame;
    for (int i = 0; i < 9; ++i) c.A[i] = acc.linear.m[i];
    for (int i = 0; i < 3; ++i) c.b[i] = acc.offset[i];
    if (warpNode) {
      detail::WarpSetup w = detail::warpSetup(*warpNode);
      c.warp = warpNode->type == NodeType::Twist ? Warp::Twist
               : warpNode->type == NodeType::Taper ? Warp::Taper : Warp::Bend;
      const Vec3 rows[3] = {w.frame.e0, w.frame.e1, w.frame.e2};
      for (int r = 0; r < 3; ++r)
        for (int k = 0; k < 3; ++k) c.F[r * 3 + k] = rows[r][k];
      c.k = w.k;
      if (c.warp == Warp::Bend) c.bend = detail::BendConsts<double>(w.k, w.lo, w.hi);
      for (int r = 0; r < 3; ++r) {
        for (int col = 0; col < 3; ++col)
          c.FA[r * 3 + col] = c.F[r * 3] * c.A[col] + c.F[r * 3 + 1] * c.A[3 + col] + c.F[r * 3 + 2] * c.A[6 + col];
        c.Fb[r] = c.F[r * 3] * c.b[0] + c.F[r * 3 + 1] * c.b[1] + c.F[r * 3 + 2] * c.b[2];
      }
    }
    out_.stats.framePushes++;
    return emit(c, world, {child});
  }

  // Compiles one primitive given in the node-local space `local` seen from the current
  // coordinate frame through `localFromCur`.
  // `ra`, `rb` > 0: a segment whose support radius goes from ra at pa to rb at pb (a cone).
  std::uint32_t primitive(const Node& n, NodeType type, const Vec3& pa, const Vec3& pb,
                          const Affine& localFromCur, const Box3& world, double ra = 0, double rb = 0) {
    double s = 1;
    bool folded = similarityScale(localFromCur, s);
    // Folded: bake the skeleton into current coordinates (radius R/s). Otherwise the
    // primitive keeps local coordinates, taken relative to its anchor (so they stay small
    // however far out it sits), and a frame push feeds it.
    const Vec3 anchor = type == NodeType::Disc || type == NodeType::Ring ? n.center : pa;
    const Affine toAnchor{Mat3::identity(), -anchor};
    Affine curFromLocal = folded ? localFromCur.inverse() : toAnchor;
    double scale = folded ? s : 1;
    CNode c;
    c.kernel = n.kernel;
    set3(c.color, n.color.value_or(kDefaultColor));
    c.hasColor = true;
    double R = n.radius / scale;
    c.invR2 = float(1 / (R * R));
    switch (type) {
      case NodeType::Point:
        c.op = Op::Point;
        setSplit(c, curFromLocal.apply(pa));
        break;
      case NodeType::Segment: {
        c.op = Op::Segment;
        Vec3 a = curFromLocal.apply(pa), ab = curFromLocal.linear * (pb - pa);
        setSplit(c, a);
        set3(c.p1, ab);
        double l2 = dot(ab, ab);
        c.aux = l2 > 0 ? float(1 / l2) : 0.f;
        if (ra > 0) {
          // A tapered segment: the end radii in current coordinates.
          c.op = Op::Cone;
          c.r0 = float(ra / scale), c.dr = float((rb - ra) / scale), c.rmax = float(std::max(ra, rb) / scale);
          const double rmin = std::min(ra, rb) / scale;
          c.invR2 = float(1 / (rmin * rmin));
        }
        break;
      }
      case NodeType::Disc:
      case NodeType::Ring: {
        c.op = type == NodeType::Disc ? Op::Disc : Op::Ring;
        setSplit(c, curFromLocal.apply(n.center));
        set3(c.p1, normalize(curFromLocal.linear * normalize(n.normal)));
        c.aux = float((type == NodeType::Disc ? n.disc_radius : n.ring_radius) / scale);
        break;
      }
      default: break;
    }
    out_.stats.primitives++;
    std::uint32_t id = emit(c, world, {});
    if (!folded) id = emitFrame(toAnchor * localFromCur, nullptr, id, world);
    return id;
  }

  std::uint32_t compile(NodeId id, const Affine& acc, const Chain& chain) {
    const Node& n = tree_.node(id);
    Affine localFromCur = n.transform ? n.transform->matrix().inverse() * acc : acc;
    Box3 world = toWorld(tree_.bounds(id), chain);
    Chain inner{&n};
    inner.insert(inner.end(), chain.begin(), chain.end());
    if (auto it = opt_.sources.find(id); it != opt_.sources.end() && Program::canReplace(tree_, id)) {
      CNode c;
      c.op = Op::External;
      c.source = it->second;
      out_.stats.primitives++;  // takes a stack slot like a primitive
      return emit(c, world, {});
    }
    switch (n.type) {
      case NodeType::Point:
      case NodeType::Segment:
      case NodeType::Disc:
      case NodeType::Ring:
        return primitive(n, n.type, n.type == NodeType::Point ? n.center : n.a, n.b,
                         localFromCur, world);
      case NodeType::Inflation:
      case NodeType::Sweep:
      case NodeType::Revolution:
      case NodeType::Relief:
      case NodeType::Patch: {
        // Evaluated in double by the primitive itself, through the full affine map from
        // the current frame to node-local coordinates (no frame push needed).
        CNode c;
        c.op = Op::Sketch;
        c.kernel = n.kernel;
        set3(c.color, n.color.value_or(kDefaultColor));
        c.hasColor = true;
        for (int i = 0; i < 9; ++i) c.A[i] = localFromCur.linear.m[i];
        for (int i = 0; i < 3; ++i) c.b[i] = localFromCur.offset[i];
        auto sp = detail::planarField(n);
        c.sketch = sp.get();
        out_.sketches.push_back(std::move(sp));
        out_.stats.primitives++;
        return emit(c, world, {});
      }
      case NodeType::Polyline: {
        // A tube along a polyline is the union of its segments' fields (same kernel and
        // radius), so joints don't bulge and each segment is pruned on its own.
        std::vector<std::uint32_t> segs;
        Chain self{&n};
        self.insert(self.end(), chain.begin(), chain.end());
        // With radii, each segment is a cone between its end radii.
        for (std::size_t i = 0; i + 1 < n.points.size(); ++i) {
          const double ra = polylineRadius(n, i), rb = polylineRadius(n, i + 1);
          Box3 sb = Box3::of(n.points[i], n.points[i + 1]).grown(std::max(ra, rb));
          if (n.transform) sb = transformBox(n.transform->matrix(), sb);
          segs.push_back(primitive(n, NodeType::Segment, n.points[i], n.points[i + 1], localFromCur, toWorld(sb, chain),
                                   n.radii.empty() ? 0.0 : ra, n.radii.empty() ? 0.0 : rb));
        }
        if (segs.size() == 1) return segs[0];
        CNode u;
        u.op = Op::Union;
        return emit(u, world, segs);
      }
      case NodeType::Blend:
      case NodeType::Union:
      case NodeType::Intersection:
      case NodeType::Difference:
      case NodeType::Ricci:
      case NodeType::BoundedBlend: {
        std::vector<std::uint32_t> ch;
        for (NodeId c : n.children) ch.push_back(compile(c, localFromCur, inner));
        CNode c;
        c.op = n.type == NodeType::Blend          ? Op::Blend
               : n.type == NodeType::Union        ? Op::Union
               : n.type == NodeType::Intersection ? Op::Intersection
               : n.type == NodeType::Difference   ? Op::Difference
               : n.type == NodeType::Ricci        ? Op::Ricci
                                                  : Op::Bounded;
        if (n.color) set3(c.color, *n.color), c.hasColor = true;
        if (c.op == Op::Ricci) c.aux = float(n.n);
        if (c.op == Op::Bounded) c.aux = float(std::tan(n.angle * std::numbers::pi / 180.0));
        if (ch.size() > kIndexedChildren) {
          std::vector<detail::BoxTree<float>::Box> boxes(ch.size());
          for (std::size_t i = 0; i < ch.size(); ++i)
            for (int a = 0; a < 3; ++a) boxes[i].lo[a] = out_.nodes[ch[i]].lo[a], boxes[i].hi[a] = out_.nodes[ch[i]].hi[a];
          c.index = std::int32_t(out_.indexes.size());
          out_.indexes.emplace_back().build(boxes);
        }
        return emit(c, world, ch);
      }
      case NodeType::Transform: return compile(n.children[0], localFromCur, inner);
      case NodeType::Mirror: {
        // The child twice, the second time through the reflection (folded into its
        // primitives like a transform), blended or united.
        std::vector<std::uint32_t> ch{compile(n.children[0], localFromCur, inner),
                                      compile(n.children[0], detail::mirrorMap(n) * localFromCur, inner)};
        CNode c;
        c.op = n.mirror_blend != 0 ? Op::Blend : Op::Union;
        if (n.color) set3(c.color, *n.color), c.hasColor = true;
        return emit(c, world, ch);
      }
      case NodeType::Twist:
      case NodeType::Taper:
      case NodeType::Bend: {
        if (detail::warpSetup(n).identity) return compile(n.children[0], localFromCur, inner);
        std::uint32_t child = compile(n.children[0], Affine{}, inner);
        return emitFrame(localFromCur, &n, child, world);
      }
    }
    return 0;
  }

  const Tree& tree_;
  const CompileOptions& opt_;
  Program::Impl& out_;
};

}  // namespace

Program Program::compile(const Tree& tree, const CompileOptions& options) {
  auto impl = std::make_shared<Impl>();
  Compiler(tree, options, *impl).run();
  Program p;
  p.impl_ = std::move(impl);
  return p;
}

bool Program::canReplace(const Tree& tree, NodeId id) {
  // Transforms above a node never start a frame for an operator (they are folded into its
  // primitives, or pushed just above each one), so without warps the frame is the world's.
  for (NodeId a = tree.parentOf(id); a != kNoNode; a = tree.parentOf(a)) {
    const Node& n = tree.node(a);
    if (nodeClass(n.type) == NodeClass::Warp && n.type != NodeType::Transform &&
        !detail::warpSetup(n).identity)
      return false;
  }
  return true;
}

Box3 Program::bounds() const { return impl_->bounds; }
double Program::lipschitz() const { return impl_->lipschitz; }
ProgramStats Program::stats() const { return impl_->stats; }

// ---- Specialisation ------------------------------------------------------------------------

namespace {

struct BatchBox {
  float lo[3], hi[3];
};

inline bool overlaps(const CNode& n, const BatchBox& b) {
  return n.lo[0] <= b.hi[0] && n.hi[0] >= b.lo[0] && n.lo[1] <= b.hi[1] && n.hi[1] >= b.lo[1] &&
         n.lo[2] <= b.hi[2] && n.hi[2] >= b.lo[2];
}

// Where specialisation writes: the tape, scratch for the children found in box trees (left
// as it was found), and a budget: past `limit` steps it gives up and sets `over`.
struct SpecOut {
  std::vector<Step>& tape;
  std::vector<std::uint32_t>& hits;
  std::size_t limit = SIZE_MAX;
  bool over = false;
  Box3 frame;  // the batch box in the current frame's coordinates (kept when pruneZero)
  // Whether to drop primitives whose interval over the box is 0 (worth its interval tests for
  // batches of many points; intervals and small batches skip it).
  bool pruneZero = true;
};

// A field's range over a box.
struct Iv {
  float lo = 0, hi = 0;
};
Iv primitiveInterval(const CNode& n, const Box3& b);
Box3 pushBox(const CNode& n, const Box3& b);

// Appends the steps of node `ni` restricted to the batch box; false if the node's field is
// identically 0 there (nothing appended), or when over budget (out.over; the tape is then
// incomplete).
bool specialise(const Program::Impl& p, std::uint32_t ni, const BatchBox& box, SpecOut& out) {
  std::vector<Step>& tape = out.tape;
  std::vector<std::uint32_t>& hits = out.hits;
  const CNode& n = p.nodes[ni];
  if (out.over || tape.size() > out.limit) return out.over = true, false;
  if (!overlaps(n, box)) return false;
  std::size_t mark = tape.size();
  switch (n.op) {
    case Op::Point:
    case Op::Segment:
    case Op::Cone:
    case Op::Disc:
    case Op::Ring:
    case Op::Sketch:
      // A primitive whose box meets the batch's may still be 0 all over it (the corners of
      // a sphere's box, a sketch primitive's support inside its box).
      if (out.pruneZero && primitiveInterval(n, out.frame).hi <= 0.f) return false;
      [[fallthrough]];
    case Op::External: tape.push_back({&n, StepKind::Exec, 0}); return true;
    case Op::Frame: {
      tape.push_back({&n, StepKind::Push, 0});
      const Box3 outer = out.frame;
      if (out.pruneZero) out.frame = pushBox(n, outer);  // only the zero tests read it
      const bool live = specialise(p, p.kids[n.first], box, out);
      out.frame = outer;
      if (!live) {
        tape.resize(mark);
        return false;
      }
      tape.push_back({&n, StepKind::Pop, 0});
      return true;
    }
    default: break;
  }
  std::uint32_t active = 0;
  if (n.index >= 0) {
    // The children whose boxes meet the batch, in their order (the others are 0 there and
    // would specialise to nothing).
    const std::size_t from = hits.size();
    const detail::BoxTree<float>::Box q{{box.lo[0], box.lo[1], box.lo[2]}, {box.hi[0], box.hi[1], box.hi[2]}};
    const std::size_t budget = out.limit - std::min(out.limit, tape.size());
    if (!p.indexes[std::size_t(n.index)].forEachOverlapping(q, [&](std::uint32_t i) {
          hits.push_back(i);
          return hits.size() - from <= budget;
        })) {
      hits.resize(from);
      return out.over = true, false;
    }
    const std::size_t found = hits.size() - from;
    std::sort(hits.begin() + std::ptrdiff_t(from), hits.end());
    // min(..., 0, ...) = 0, and A - B is 0 where A is.
    bool dead = (n.op == Op::Intersection && found < n.count) || (n.op == Op::Difference && (found == 0 || hits[from] != 0));
    for (std::size_t h = from; h < from + found && !dead; ++h) {
      const std::uint32_t i = hits[h];
      if (specialise(p, p.kids[n.first + i], box, out)) ++active;
      else if (n.op == Op::Intersection || (n.op == Op::Difference && i == 0)) dead = true;
    }
    hits.resize(from);
    if (dead) {
      tape.resize(mark);
      return false;
    }
  } else {
    for (std::uint32_t i = 0; i < n.count; ++i) {
      bool live = specialise(p, p.kids[n.first + i], box, out);
      if (live) {
        ++active;
      } else if (n.op == Op::Intersection || (n.op == Op::Difference && i == 0)) {
        // min(..., 0, ...) = 0, and A - B is 0 where A is.
        tape.resize(mark);
        return false;
      }
    }
  }
  if (active == 0) return false;
  // One live child: every operator reduces to that child (sum, max, min, l_n norm and the
  // bounded blend of a single field are the field itself, which is already in [0, 1]).
  // An operator with its own colour stays, even over one child, to paint its subtree.
  if (active > 1 || n.hasColor) tape.push_back({&n, StepKind::Exec, active});
  return true;
}

// ---- Batch kernels ---------------------------------------------------------------------------

template <bool G, Kernel K>
inline void finishPrimitive(Slot& s, std::size_t i, float d2, float dx, float dy, float dz, float invR2) {
  float dg;
  s.v[i] = K == Kernel::Wyvill ? detail::wyvillKernel(d2 * invR2, dg) : detail::softKernel(d2 * invR2, dg);
  if constexpr (G) {
    float f = 2 * dg * invR2;
    s.gx[i] = f * dx, s.gy[i] = f * dy, s.gz[i] = f * dz;
  }
}

// Height h along the normal and radial offset r; the disc's distance is 0 radially inside
// its radius, the ring's is |r - rho| (rho on its axis, where the radial part is 0).
// The skeleton's anchor p0 relative to the batch's origin, as a float pair: the offset of a
// point x is (x - hi) - lo, exact in its first step for points near the anchor (Sterbenz).
struct Anchor {
  float hx, hy, hz, lx, ly, lz;
  Anchor(const CNode& n, const BatchOrigin& o)
      : hx(n.p0[0] - o.hi[0]), hy(n.p0[1] - o.hi[1]), hz(n.p0[2] - o.hi[2]),
        lx(n.p0lo[0] - o.lo[0]), ly(n.p0lo[1] - o.lo[1]), lz(n.p0lo[2] - o.lo[2]) {}
};

template <bool G, Kernel K, bool Disc>
void discOrRing(const CNode& n, const Anchor& c, const float* __restrict X, const float* __restrict Y,
                const float* __restrict Z, Slot& s, std::size_t m) {
  const float bx = n.p1[0], by = n.p1[1], bz = n.p1[2];
  const float invR2 = n.invR2, rho = n.aux;
  for (std::size_t i = 0; i < m; ++i) {
    float wx = (X[i] - c.hx) - c.lx, wy = (Y[i] - c.hy) - c.ly, wz = (Z[i] - c.hz) - c.lz;
    float h = wx * bx + wy * by + wz * bz;
    float rx = wx - h * bx, ry = wy - h * by, rz = wz - h * bz;
    float r = std::sqrt(rx * rx + ry * ry + rz * rz);
    float e = r - rho;
    if constexpr (Disc) e = e > 0.f ? e : 0.f;
    float rs = r > 1e-20f ? r : 1e-20f;  // where r is 0 so is the radial part: q * 0 = 0
    float q = e / rs;
    finishPrimitive<G, K>(s, i, h * h + e * e, h * bx + q * rx, h * by + q * ry, h * bz + q * rz, invR2);
  }
}

template <bool G, Kernel K>
void runPrimitive(const CNode& n, const Frame& fr, const BatchOrigin& o, Slot& s, std::size_t m) {
  const float* __restrict X = fr.x;
  const float* __restrict Y = fr.y;
  const float* __restrict Z = fr.z;
  const Anchor c(n, o);
  const float ax = c.hx, ay = c.hy, az = c.hz, alx = c.lx, aly = c.ly, alz = c.lz;
  const float bx = n.p1[0], by = n.p1[1], bz = n.p1[2];
  const float invR2 = n.invR2, aux = n.aux;
  switch (n.op) {
    case Op::Point:
      for (std::size_t i = 0; i < m; ++i) {
        float dx = (X[i] - ax) - alx, dy = (Y[i] - ay) - aly, dz = (Z[i] - az) - alz;
        finishPrimitive<G, K>(s, i, dx * dx + dy * dy + dz * dz, dx, dy, dz, invR2);
      }
      break;
    case Op::Segment:
      for (std::size_t i = 0; i < m; ++i) {
        float px = (X[i] - ax) - alx, py = (Y[i] - ay) - aly, pz = (Z[i] - az) - alz;
        float t = std::min(1.f, std::max(0.f, (px * bx + py * by + pz * bz) * aux));
        float dx = px - t * bx, dy = py - t * by, dz = pz - t * bz;
        finishPrimitive<G, K>(s, i, dx * dx + dy * dy + dz * dz, dx, dy, dz, invR2);
      }
      break;
    case Op::Cone:
      // f = g(d^2 / R^2), R = r0 + t dr at the nearest point's parameter t; the gradient
      // adds -2 g' d^2 / R^3 grad R, grad R = dr (b - a) / |b - a|^2 inside the segment.
      for (std::size_t i = 0; i < m; ++i) {
        float px = (X[i] - ax) - alx, py = (Y[i] - ay) - aly, pz = (Z[i] - az) - alz;
        float t = std::min(1.f, std::max(0.f, (px * bx + py * by + pz * bz) * aux));
        float dx = px - t * bx, dy = py - t * by, dz = pz - t * bz;
        float R = n.r0 + t * n.dr, ir2 = 1 / (R * R), d2 = dx * dx + dy * dy + dz * dz, dg;
        s.v[i] = K == Kernel::Wyvill ? detail::wyvillKernel(d2 * ir2, dg) : detail::softKernel(d2 * ir2, dg);
        if constexpr (G) {
          float f = 2 * dg * ir2;
          float k = t > 0.f && t < 1.f ? -f * d2 / R * n.dr * aux : 0.f;
          s.gx[i] = f * dx + k * bx, s.gy[i] = f * dy + k * by, s.gz[i] = f * dz + k * bz;
        }
      }
      break;
    case Op::Disc: discOrRing<G, K, true>(n, c, X, Y, Z, s, m); break;
    case Op::Ring: discOrRing<G, K, false>(n, c, X, Y, Z, s, m); break;
    default: break;
  }
}

// A sketch primitive or relief: one call for the batch, which maps the points to node-local
// coordinates and evaluates them (in float, vectorised, for the sketch primitives).
template <bool G>
void runSketch(const CNode& n, const Frame& fr, const BatchOrigin& o, Slot& s, std::size_t m) {
  static_assert(kB <= detail::kPlanarBatch);
  n.sketch->evaluateBatch(n.A, n.b, {fr.x, fr.y, fr.z, o.d, m, s.v, G ? s.gx : nullptr, s.gy, s.gz});
}

template <bool G>
void runOperator(const CNode& n, Slot* base, std::uint32_t nargs, std::size_t m) {
  Slot& d = base[0];
  switch (n.op) {
    case Op::Blend:
      for (std::uint32_t j = 1; j < nargs; ++j) {
        const Slot& s = base[j];
        for (std::size_t i = 0; i < m; ++i) d.v[i] += s.v[i];
        if constexpr (G)
          for (std::size_t i = 0; i < m; ++i) d.gx[i] += s.gx[i], d.gy[i] += s.gy[i], d.gz[i] += s.gz[i];
      }
      // Clamp the sum to 1 (the gradient vanishes where it saturates).
      for (std::size_t i = 0; i < m; ++i) {
        bool sat = d.v[i] >= 1.f;
        d.v[i] = sat ? 1.f : d.v[i];
        if constexpr (G)
          if (sat) d.gx[i] = d.gy[i] = d.gz[i] = 0.f;
      }
      break;
    case Op::Union:
    case Op::Intersection: {
      const bool un = n.op == Op::Union;
      for (std::uint32_t j = 1; j < nargs; ++j) {
        const Slot& s = base[j];
        for (std::size_t i = 0; i < m; ++i) {
          bool take = un ? s.v[i] > d.v[i] : s.v[i] < d.v[i];
          d.v[i] = take ? s.v[i] : d.v[i];
          if constexpr (G) {
            d.gx[i] = take ? s.gx[i] : d.gx[i];
            d.gy[i] = take ? s.gy[i] : d.gy[i];
            d.gz[i] = take ? s.gz[i] : d.gz[i];
          }
        }
      }
      break;
    }
    case Op::Difference:
      for (std::uint32_t j = 1; j < nargs; ++j) {
        const Slot& s = base[j];
        for (std::size_t i = 0; i < m; ++i) {
          float c = 1.f - s.v[i];
          bool take = c < d.v[i];
          d.v[i] = take ? c : d.v[i];
          if constexpr (G) {
            d.gx[i] = take ? -s.gx[i] : d.gx[i];
            d.gy[i] = take ? -s.gy[i] : d.gy[i];
            d.gz[i] = take ? -s.gz[i] : d.gz[i];
          }
        }
      }
      break;
    case Op::Ricci: {
      // (sum f^n)^(1/n), clamped to 1.
      const float e = n.aux;
      for (std::size_t i = 0; i < m; ++i) {
        float sum = 0, gx = 0, gy = 0, gz = 0;
        // One positive child: the result is that child exactly, as when the others are pruned.
        std::uint32_t positive = 0, last = 0;
        for (std::uint32_t j = 0; j < nargs; ++j)
          if (base[j].v[i] > 0.f) ++positive, last = j;
        if (positive <= 1) {
          d.v[i] = positive ? base[last].v[i] : 0.f;
          if constexpr (G) {
            d.gx[i] = positive ? base[last].gx[i] : 0.f;
            d.gy[i] = positive ? base[last].gy[i] : 0.f;
            d.gz[i] = positive ? base[last].gz[i] : 0.f;
          }
          continue;
        }
        for (std::uint32_t j = 0; j < nargs; ++j) {
          float f = base[j].v[i];
          if (f <= 0.f) continue;
          float fe1 = std::pow(f, e - 1.f);
          sum += fe1 * f;
          if constexpr (G) gx += fe1 * base[j].gx[i], gy += fe1 * base[j].gy[i], gz += fe1 * base[j].gz[i];
        }
        float v = sum > 0.f ? std::pow(sum, 1.f / e) : 0.f;
        if constexpr (G) {
          float scale = (sum > 0.f && v < 1.f) ? v / sum : 0.f;  // sum^(1/n - 1)
          d.gx[i] = gx * scale, d.gy[i] = gy * scale, d.gz[i] = gz * scale;
        }
        d.v[i] = std::min(v, 1.f);
      }
      break;
    }
    case Op::Bounded: {
      const float k = n.aux;
      for (std::uint32_t j = 1; j < nargs; ++j) {
        const Slot& s = base[j];
        for (std::size_t i = 0; i < m; ++i) {
          float d1, d2;
          float c = detail::boundedBlend(k, d.v[i], s.v[i], d1, d2);
          d.v[i] = c;
          if constexpr (G) {
            d.gx[i] = d1 * d.gx[i] + d2 * s.gx[i];
            d.gy[i] = d1 * d.gy[i] + d2 * s.gy[i];
            d.gz[i] = d1 * d.gz[i] + d2 * s.gz[i];
          }
        }
      }
      break;
    }
    default: break;
  }
}

// Child coordinates (and the Jacobian) of a frame push: child = F^T w(FA p + Fb), with the
// frame rotation F folded into the affine part at compile time. Coordinates are computed in
// double (large translations, large bend radii) with float trigonometry, the same way for
// values and gradients so both give identical coordinates.
template <bool G, Warp W>
void runPushWarp(const CNode& n, const Frame& in, const BatchOrigin& o, Frame& out, std::size_t m) {
  const double* A = n.A;
  const double* F = n.F;
  const double* FA = n.FA;
  for (std::size_t i = 0; i < m; ++i) {
    double px = in.x[i] + o.d[0], py = in.y[i] + o.d[1], pz = in.z[i] + o.d[2];
    if constexpr (W == Warp::None) {
      // Affine only: a = A p + b.
      out.x[i] = float(A[0] * px + A[1] * py + A[2] * pz + n.b[0]);
      out.y[i] = float(A[3] * px + A[4] * py + A[5] * pz + n.b[1]);
      out.z[i] = float(A[6] * px + A[7] * py + A[8] * pz + n.b[2]);
      if constexpr (G)
        for (int r = 0; r < 9; ++r) out.J[r][i] = float(A[r]);
    } else {
      // Warp in its frame: f = F (A p + b), q = w(f), child = F^T q.
      double f0 = FA[0] * px + FA[1] * py + FA[2] * pz + n.Fb[0];
      double f1 = FA[3] * px + FA[4] * py + FA[5] * pz + n.Fb[1];
      double f2 = FA[6] * px + FA[7] * py + FA[8] * pz + n.Fb[2];
      double q0, q1, q2, Jw[9];
      double* J = G ? Jw : nullptr;
      if constexpr (W == Warp::Twist) detail::twistInverse<double, float>(n.k, f0, f1, f2, q0, q1, q2, J);
      else if constexpr (W == Warp::Taper) detail::taperInverse(n.k, f0, f1, f2, q0, q1, q2, J);
      else detail::bendInverse<double, float>(n.bend, f0, f1, f2, q0, q1, q2, J);
      out.x[i] = float(F[0] * q0 + F[3] * q1 + F[6] * q2);
      out.y[i] = float(F[1] * q0 + F[4] * q1 + F[7] * q2);
      out.z[i] = float(F[2] * q0 + F[5] * q1 + F[8] * q2);
      if constexpr (G) {
        // Total Jacobian F^T Jw (F A).
        double T1[9];
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) T1[r * 3 + c] = Jw[r * 3] * FA[c] + Jw[r * 3 + 1] * FA[3 + c] + Jw[r * 3 + 2] * FA[6 + c];
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) out.J[r * 3 + c][i] = float(F[r] * T1[c] + F[3 + r] * T1[3 + c] + F[6 + r] * T1[6 + c]);
      }
    }
  }
}

template <bool G>
void runPush(const CNode& n, const Frame& in, const BatchOrigin& o, Frame& out, std::size_t m) {
  switch (n.warp) {
    case Warp::None: runPushWarp<G, Warp::None>(n, in, o, out, m); break;
    case Warp::Twist: runPushWarp<G, Warp::Twist>(n, in, o, out, m); break;
    case Warp::Taper: runPushWarp<G, Warp::Taper>(n, in, o, out, m); break;
    case Warp::Bend: runPushWarp<G, Warp::Bend>(n, in, o, out, m); break;
  }
}

// The origin of frame fp's points: the batch's in the world frame, none below it.
inline const BatchOrigin& originOf(const Workspace::Impl& ws, std::size_t fp) { return fp == 0 ? ws.origin : kNoOrigin; }

// A field source at frame fp's points (world points: sources only replace subtrees in the
// world frame), rounded to float as sources take them.
void runExternal(const CNode& n, Workspace::Impl& ws, std::size_t fp, Slot& out, std::size_t m, bool grad) {
  const Frame& f = ws.frames[fp];
  const float *x = f.x, *y = f.y, *z = f.z;
  const BatchOrigin& o = originOf(ws, fp);
  if (!o.zero) {
    for (std::size_t i = 0; i < m; ++i)
      ws.bx[i] = float(f.x[i] + o.d[0]), ws.by[i] = float(f.y[i] + o.d[1]), ws.bz[i] = float(f.z[i] + o.d[2]);
    x = ws.bx, y = ws.by, z = ws.bz;
  }
  n.source->evaluate(x, y, z, m, out.v, grad ? out.gx : nullptr, out.gy, out.gz);
}

// Pulls the gradient back through a frame: grad_parent = J^T grad_child.
void runPop(const Frame& fr, Slot& s, std::size_t m) {
  for (std::size_t i = 0; i < m; ++i) {
    float gx = s.gx[i], gy = s.gy[i], gz = s.gz[i];
    s.gx[i] = fr.J[0][i] * gx + fr.J[3][i] * gy + fr.J[6][i] * gz;
    s.gy[i] = fr.J[1][i] * gx + fr.J[4][i] * gy + fr.J[7][i] * gz;
    s.gz[i] = fr.J[2][i] * gx + fr.J[5][i] * gy + fr.J[8][i] * gz;
  }
}

template <bool G>
void runTape(const std::vector<Step>& tape, Workspace::Impl& ws, std::size_t m) {
  std::size_t sp = 0, fp = 0;
  for (const Step& st : tape) {
    const CNode& n = *st.node;
    switch (st.kind) {
      case StepKind::Push: runPush<G>(n, ws.frames[fp], originOf(ws, fp), ws.frames[fp + 1], m); ++fp; break;
      case StepKind::Pop:
        if constexpr (G) runPop(ws.frames[fp], ws.slots[sp - 1], m);
        --fp;
        break;
      case StepKind::Exec:
        if (n.op == Op::External) {
          runExternal(n, ws, fp, ws.slots[sp++], m, G);
        } else if (n.op == Op::Sketch) {
          runSketch<G>(n, ws.frames[fp], originOf(ws, fp), ws.slots[sp], m);
          ++sp;
        } else if (st.nargs == 0) {
          if (n.kernel == Kernel::Wyvill) runPrimitive<G, Kernel::Wyvill>(n, ws.frames[fp], originOf(ws, fp), ws.slots[sp], m);
          else runPrimitive<G, Kernel::SoftObject>(n, ws.frames[fp], originOf(ws, fp), ws.slots[sp], m);
          ++sp;
        } else {
          sp -= st.nargs;
          runOperator<G>(n, &ws.slots[sp], st.nargs, m);
          ++sp;
        }
        break;
    }
  }
}

// The colour at each point, alongside the values: primitives carry their colour, blends mix
// their children's colours weighted by the children's values, CSG operators take the colour
// of the child that decides the value, and an operator's own colour overrides its subtree
// (the same rules as ReferenceEvaluator::color).
void runColorTape(const std::vector<Step>& tape, Workspace::Impl& ws, std::size_t m) {
  std::size_t sp = 0, fp = 0;
  if (ws.colors.size() < ws.slots.size()) ws.colors.resize(ws.slots.size());
  for (const Step& st : tape) {
    const CNode& n = *st.node;
    switch (st.kind) {
      case StepKind::Push: runPush<false>(n, ws.frames[fp], originOf(ws, fp), ws.frames[fp + 1], m); ++fp; break;
      case StepKind::Pop: --fp; break;
      case StepKind::Exec: {
        if (n.op == Op::External || st.nargs == 0) {
          ColorSlot& c = ws.colors[sp];
          if (n.op == Op::External) {
            runExternal(n, ws, fp, ws.slots[sp], m, false);
          } else if (n.op == Op::Sketch) {
            runSketch<false>(n, ws.frames[fp], originOf(ws, fp), ws.slots[sp], m);
          } else if (n.kernel == Kernel::Wyvill) {
            runPrimitive<false, Kernel::Wyvill>(n, ws.frames[fp], originOf(ws, fp), ws.slots[sp], m);
          } else {
            runPrimitive<false, Kernel::SoftObject>(n, ws.frames[fp], originOf(ws, fp), ws.slots[sp], m);
          }
          for (std::size_t i = 0; i < m; ++i) c.r[i] = n.color[0], c.g[i] = n.color[1], c.b[i] = n.color[2];
          ++sp;
          break;
        }
        sp -= st.nargs;
        const Slot* v = &ws.slots[sp];
        ColorSlot* c = &ws.colors[sp];
        const std::uint32_t k = st.nargs;
        if (n.op == Op::Blend || n.op == Op::Ricci || n.op == Op::Bounded) {
          for (std::size_t i = 0; i < m; ++i) {
            float w = 0, r = 0, g = 0, b = 0;
            for (std::uint32_t j = 0; j < k; ++j) {
              float f = v[j].v[i];
              w += f, r += f * c[j].r[i], g += f * c[j].g[i], b += f * c[j].b[i];
            }
            if (w > 0) c[0].r[i] = r / w, c[0].g[i] = g / w, c[0].b[i] = b / w;
          }
        } else {
          for (std::size_t i = 0; i < m; ++i) {
            float best = v[0].v[i];
            for (std::uint32_t j = 1; j < k; ++j) {
              float key = n.op == Op::Difference ? 1.f - v[j].v[i] : v[j].v[i];
              bool take = n.op == Op::Union ? key > best : key < best;
              if (take) best = key, c[0].r[i] = c[j].r[i], c[0].g[i] = c[j].g[i], c[0].b[i] = c[j].b[i];
            }
          }
        }
        if (n.hasColor)
          for (std::size_t i = 0; i < m; ++i) c[0].r[i] = n.color[0], c[0].g[i] = n.color[1], c[0].b[i] = n.color[2];
        runOperator<false>(n, &ws.slots[sp], st.nargs, m);
        ++sp;
        break;
      }
    }
  }
}

// The tape runners, built per instruction set (isa_dispatch.h).
template <bool G>
struct TapeRunner {
  static void run(const std::vector<Step>& tape, Workspace::Impl& ws, std::size_t m) { runTape<G>(tape, ws, m); }
};
struct ColorTapeRunner {
  static void run(const std::vector<Step>& tape, Workspace::Impl& ws, std::size_t m) { runColorTape(tape, ws, m); }
};
// Values (and gradients when G) or colours, with the kernels built for `isa`.
template <bool G>
void runTapeFor(Isa isa, const std::vector<Step>& tape, Workspace::Impl& ws, std::size_t m) {
  detail::runFor<TapeRunner<G>>(isa, tape, ws, m);
}
void runColorTapeFor(Isa isa, const std::vector<Step>& tape, Workspace::Impl& ws, std::size_t m) {
  detail::runFor<ColorTapeRunner>(isa, tape, ws, m);
}

// The input frame, for points copied in before a tape exists.
void ensureCapacity(Workspace::Impl& ws) {
  if (ws.slots.empty()) ws.slots.resize(1);
  if (ws.frames.empty()) ws.frames.resize(1);
}

// Specialises the program to a box into ws.tape and sizes the stacks for that tape (its
// deepest value and frame stacks, not the whole program's: a batch near a few of many
// thousand primitives needs a few slots). False if the field is 0 in the box, or if the tape
// would be longer than `limit` (then *over is set and the tape is empty). `points` is how
// many points the tape is for (0: an interval); primitives that are 0 over the box are only
// dropped for batches of at least kPruneBatch points. Values do not depend on it: a dropped
// primitive is exactly 0 at every point of the box.
constexpr std::size_t kPruneBatch = 32;
bool specialiseRoot(const Program::Impl& p, const BatchBox& box, Workspace::Impl& ws, std::size_t points,
                    std::size_t limit = SIZE_MAX, bool* over = nullptr) {
  ws.tape.clear();
  ensureCapacity(ws);
  SpecOut out{ws.tape, ws.hits, limit, false, Box3{{box.lo[0], box.lo[1], box.lo[2]}, {box.hi[0], box.hi[1], box.hi[2]}},
              points >= kPruneBatch};
  const bool live = p.root >= 0 && specialise(p, std::uint32_t(p.root), box, out);
  if (over) *over = out.over;
  if (out.over) ws.tape.clear();
  if (!live || out.over) return false;
  std::size_t sp = 0, fp = 0, maxSp = 1, maxFp = 0;
  for (const Step& st : ws.tape) {
    if (st.kind == StepKind::Push) maxFp = std::max(maxFp, ++fp);
    else if (st.kind == StepKind::Pop) --fp;
    else sp = sp + 1 - st.nargs, maxSp = std::max(maxSp, sp);
  }
  if (ws.slots.size() < maxSp) ws.slots.resize(maxSp);
  if (ws.frames.size() < maxFp + 1) ws.frames.resize(maxFp + 1);
  return true;
}

// Evaluates m <= kB points already in ws.frames[0] with the current tape; writes outputs.
void runBatch(Workspace::Impl& ws, std::size_t m, bool grad, float* v, float* gx, float* gy, float* gz) {
  if (ws.tape.empty()) {
    for (std::size_t i = 0; i < m; ++i) v[i] = 0;
    if (grad)
      for (std::size_t i = 0; i < m; ++i) gx[i] = gy[i] = gz[i] = 0;
    return;
  }
  const Isa isa = activeIsa();
  if (grad) runTapeFor<true>(isa, ws.tape, ws, m);
  else runTapeFor<false>(isa, ws.tape, ws, m);
  const Slot& s = ws.slots[0];
  for (std::size_t i = 0; i < m; ++i) v[i] = s.v[i];
  if (grad)
    for (std::size_t i = 0; i < m; ++i) gx[i] = s.gx[i], gy[i] = s.gy[i], gz[i] = s.gz[i];
}

}  // namespace

// ---- Evaluation entry points ---------------------------------------------------------------

namespace {

// A box of points relative to the batch's origin, as a world box for pruning (rounded
// outwards), and a compiled node's world box relative to the origin.
BatchBox worldBox(const BatchBox& rel, const BatchOrigin& o) {
  if (o.zero) return rel;
  BatchBox w;
  for (int a = 0; a < 3; ++a) {
    w.lo[a] = std::nextafter(float(double(rel.lo[a]) + o.d[a]), -INFINITY);
    w.hi[a] = std::nextafter(float(double(rel.hi[a]) + o.d[a]), INFINITY);
  }
  return w;
}
BatchBox relativeBox(const CNode& n, const BatchOrigin& o) {
  BatchBox r;
  for (int a = 0; a < 3; ++a) {
    r.lo[a] = o.zero ? n.lo[a] : std::nextafter(float(double(n.lo[a]) - o.d[a]), -INFINITY);
    r.hi[a] = o.zero ? n.hi[a] : std::nextafter(float(double(n.hi[a]) - o.d[a]), INFINITY);
  }
  return r;
}

// Points binned into a grid of cells over the bounding box of the points that lie in the
// root's box (a counting sort), so that each batch is spatially coherent and prunes well.
// Cell `total` collects the points outside the root's box, whose field is 0.
struct Bins {
  std::uint32_t G[3] = {1, 1, 1}, total = 1;
  float lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  float rootLo[3] = {0, 0, 0}, rootHi[3] = {0, 0, 0};
  double ext[3] = {1, 1, 1};
  float invH[3] = {1, 1, 1};
  std::vector<std::uint32_t> start;  // total + 2 entries: cell c is order[start[c] .. start[c+1])
  std::vector<std::uint32_t> order;  // point indices in cell order
  std::vector<std::uint32_t> cell;   // cell of each point

  static constexpr double kPointsPerCell = 192;

  void setup(const BatchBox& root, const float lo_[3], const float hi_[3], std::size_t inside) {
    double vol = 1;
    for (int a = 0; a < 3; ++a) {
      lo[a] = lo_[a], hi[a] = hi_[a];
      rootLo[a] = root.lo[a], rootHi[a] = root.hi[a];
      ext[a] = std::max(double(hi[a]) - double(lo[a]), 1e-6);
      vol *= ext[a];
    }
    double h = std::cbrt(vol / std::max(1.0, double(inside) / kPointsPerCell));
    for (int a = 0; a < 3; ++a) {
      G[a] = std::uint32_t(std::clamp(std::ceil(ext[a] / h), 1.0, 32.0));
      invH[a] = float(G[a] / ext[a]);
    }
    total = G[0] * G[1] * G[2];
  }

  // The cell's box, rounded outwards.
  BatchBox box(std::uint32_t c) const {
    const std::uint32_t cix[3] = {c % G[0], (c / G[0]) % G[1], c / (G[0] * G[1])};
    BatchBox b;
    for (int a = 0; a < 3; ++a) {
      double l = lo[a] + ext[a] * cix[a] / G[a], u = lo[a] + ext[a] * (cix[a] + 1) / G[a];
      b.lo[a] = std::nextafter(float(l), -INFINITY);
      b.hi[a] = std::nextafter(float(u), INFINITY);
      // Edge cells also hold the points clamped into them: extend them to the root's box.
      if (cix[a] == 0) b.lo[a] = std::min(b.lo[a], rootLo[a]);
      if (cix[a] + 1 == G[a]) b.hi[a] = std::max(b.hi[a], rootHi[a]);
    }
    return b;
  }
};

// Approximate bounding box of the points in [b, e), from about 4096 of them, clipped to the
// root's box. Points outside it are clamped into the edge cells, whose boxes reach the root's
// box, so an approximate box only costs pruning, never correctness. Boxes here are relative
// to the points' origin.
void pointBounds(const BatchBox& root, const PointsSoA& pts, std::size_t b, std::size_t e, float lo[3],
                 float hi[3]) {
  const std::size_t stride = std::max<std::size_t>(1, (e - b) / 4096);
  const float* P[3] = {pts.x, pts.y, pts.z};
  for (int a = 0; a < 3; ++a) {
    float l = lo[a], h = hi[a];
    for (std::size_t i = b; i < e; i += stride) l = std::min(l, P[a][i]), h = std::max(h, P[a][i]);
    lo[a] = std::max(l, root.lo[a]);
    hi[a] = std::min(h, root.hi[a]);
  }
}

// Cell index of each point in [b, e) (branch-free); `total` marks points outside the root.
void cellsOf(const Bins& bins, const BatchBox& root, const PointsSoA& pts, std::size_t b, std::size_t e,
             std::uint32_t* __restrict cell) {
  const float* __restrict X = pts.x;
  const float* __restrict Y = pts.y;
  const float* __restrict Z = pts.z;
  const float lx = bins.lo[0], ly = bins.lo[1], lz = bins.lo[2];
  const float sx = bins.invH[0], sy = bins.invH[1], sz = bins.invH[2];
  const float mx = float(bins.G[0] - 1), my = float(bins.G[1] - 1), mz = float(bins.G[2] - 1);
  const std::uint32_t g0 = bins.G[0], g01 = bins.G[0] * bins.G[1], total = bins.total;
  for (std::size_t i = b; i < e; ++i) {
    float x = X[i], y = Y[i], z = Z[i];
    bool in = (x >= root.lo[0]) & (x <= root.hi[0]) & (y >= root.lo[1]) & (y <= root.hi[1]) &
              (z >= root.lo[2]) & (z <= root.hi[2]);
    float fx = (x - lx) * sx, fy = (y - ly) * sy, fz = (z - lz) * sz;
    fx = fx < 0.f ? 0.f : (fx > mx ? mx : fx);
    fy = fy < 0.f ? 0.f : (fy > my ? my : fy);
    fz = fz < 0.f ? 0.f : (fz > mz ? mz : fz);
    std::uint32_t c = std::uint32_t(int(fz)) * g01 + std::uint32_t(int(fy)) * g0 + std::uint32_t(int(fx));
    cell[i] = in ? c : total;
  }
}

void zeroOut(const FieldSoA& out, std::size_t k, bool grad) {
  out.value[k] = 0;
  if (grad) out.gx[k] = out.gy[k] = out.gz[k] = 0;
}

// Evaluates the points of one cell, in batches of kB, with one specialised tape.
// A batch whose tape is longer than this is split in two when that shortens the halves'
// tapes: points spread over a scene of many primitives (a tile's rays, a sparse query) would
// otherwise each run every primitive near any of them.
constexpr std::size_t kSplitSteps = 32;
// A batch of several points whose tape would be longer than this is split before its tape is
// finished.
constexpr std::size_t kMaxSteps = 1024;

BatchBox boxOf(const PointsSoA& pts, const std::uint32_t* idx, std::size_t m) {
  BatchBox box{{INFINITY, INFINITY, INFINITY}, {-INFINITY, -INFINITY, -INFINITY}};
  for (std::size_t i = 0; i < m; ++i) {
    const float q[3] = {pts.x[idx[i]], pts.y[idx[i]], pts.z[idx[i]]};
    for (int a = 0; a < 3; ++a) box.lo[a] = std::min(box.lo[a], q[a]), box.hi[a] = std::max(box.hi[a], q[a]);
  }
  return box;
}

// Evaluates the points idx[0 .. m), m <= kB, with the program specialised to their box:
// while the tape is long and halving the points (at the median of the box's longest side)
// gives clearly shorter tapes, each half on its own. Results do not depend on the split:
// pruned children are exactly 0 at the points.
void evaluateGroup(const Program::Impl& p, const PointsSoA& pts, std::uint32_t* idx, std::size_t m,
                   const FieldSoA& out, Workspace::Impl& ws) {
  const bool grad = out.wantsGradient();
  const BatchBox box = boxOf(pts, idx, m);
  // Points spread over much of a large scene: split without building the long tape.
  bool over = false;
  specialiseRoot(p, worldBox(box, ws.origin), ws, m, m > 1 ? kMaxSteps : SIZE_MAX, &over);
  if (over || (m > 1 && ws.tape.size() > kSplitSteps)) {
    const std::size_t steps = over ? SIZE_MAX : ws.tape.size();
    int axis = 0;
    for (int a = 1; a < 3; ++a)
      if (box.hi[a] - box.lo[a] > box.hi[axis] - box.lo[axis]) axis = a;
    const float* P = axis == 0 ? pts.x : axis == 1 ? pts.y : pts.z;
    const std::size_t half = m / 2;
    std::nth_element(idx, idx + half, idx + m, [&](std::uint32_t a, std::uint32_t b) { return P[a] < P[b]; });
    if (over) {
      evaluateGroup(p, pts, idx, half, out, ws);
      evaluateGroup(p, pts, idx + half, m - half, out, ws);
      return;
    }
    specialiseRoot(p, worldBox(boxOf(pts, idx, half), ws.origin), ws, half);
    const std::size_t left = ws.tape.size();
    specialiseRoot(p, worldBox(boxOf(pts, idx + half, m - half), ws.origin), ws, m - half);
    if (4 * std::max(left, ws.tape.size()) < 3 * steps) {
      evaluateGroup(p, pts, idx, half, out, ws);
      evaluateGroup(p, pts, idx + half, m - half, out, ws);
      return;
    }
    specialiseRoot(p, worldBox(box, ws.origin), ws, m);
  }
  for (std::size_t i = 0; i < m; ++i) {
    const std::uint32_t k = idx[i];
    ws.frames[0].x[i] = pts.x[k], ws.frames[0].y[i] = pts.y[k], ws.frames[0].z[i] = pts.z[k];
  }
  runBatch(ws, m, grad, ws.bv, ws.bgx, ws.bgy, ws.bgz);
  for (std::size_t i = 0; i < m; ++i) {
    const std::uint32_t k = idx[i];
    out.value[k] = ws.bv[i];
    if (grad) out.gx[k] = ws.bgx[i], out.gy[k] = ws.bgy[i], out.gz[k] = ws.bgz[i];
  }
}

void evaluateCell(const Program::Impl& p, const Bins& bins, std::uint32_t c, const PointsSoA& pts,
                  const FieldSoA& out, Workspace::Impl& ws) {
  const bool grad = out.wantsGradient();
  std::uint32_t b = bins.start[c], e = bins.start[c + 1];
  if (b == e) return;
  bool over = false;
  specialiseRoot(p, worldBox(bins.box(c), ws.origin), ws, e - b, kMaxSteps, &over);
  if (over || ws.tape.size() > kSplitSteps) {
    // A long tape for the cell: each batch over its own box, split further where that helps.
    for (std::uint32_t s = b; s < e; s += std::uint32_t(kB)) {
      const std::size_t m = std::min<std::size_t>(kB, e - s);
      ws.group.assign(bins.order.begin() + s, bins.order.begin() + std::ptrdiff_t(s + m));
      evaluateGroup(p, pts, ws.group.data(), m, out, ws);
    }
    return;
  }
  for (std::uint32_t s = b; s < e; s += std::uint32_t(kB)) {
    std::size_t m = std::min<std::size_t>(kB, e - s);
    for (std::size_t i = 0; i < m; ++i) {
      std::uint32_t k = bins.order[s + i];
      ws.frames[0].x[i] = pts.x[k], ws.frames[0].y[i] = pts.y[k], ws.frames[0].z[i] = pts.z[k];
    }
    runBatch(ws, m, grad, ws.bv, ws.bgx, ws.bgy, ws.bgz);
    for (std::size_t i = 0; i < m; ++i) {
      std::uint32_t k = bins.order[s + i];
      out.value[k] = ws.bv[i];
      if (grad) out.gx[k] = ws.bgx[i], out.gy[k] = ws.bgy[i], out.gz[k] = ws.bgz[i];
    }
  }
}

tbb::enumerable_thread_specific<Workspace>& threadWorkspaces() {
  static tbb::enumerable_thread_specific<Workspace> ws;
  return ws;
}

}  // namespace

void Program::evaluate(const PointsSoA& pts, const FieldSoA& out, Workspace& wsOuter) const {
  const Impl& p = *impl_;
  Workspace::Impl& ws = *wsOuter.impl_;
  const bool grad = out.wantsGradient();
  const std::size_t n = pts.n;
  if (n == 0) return;
  if (p.root < 0) {
    for (std::size_t i = 0; i < n; ++i) zeroOut(out, i, grad);
    return;
  }
  ensureCapacity(ws);
  ws.origin.set(pts.origin);

  // Small inputs: one batch over their own bounding box (split where its tape is long).
  if (n <= kB) {
    BatchBox box{{INFINITY, INFINITY, INFINITY}, {-INFINITY, -INFINITY, -INFINITY}};
    for (std::size_t i = 0; i < n; ++i) {
      const float q[3] = {pts.x[i], pts.y[i], pts.z[i]};
      for (int a = 0; a < 3; ++a) box.lo[a] = std::min(box.lo[a], q[a]), box.hi[a] = std::max(box.hi[a], q[a]);
      ws.frames[0].x[i] = q[0], ws.frames[0].y[i] = q[1], ws.frames[0].z[i] = q[2];
    }
    bool over = false;
    specialiseRoot(p, worldBox(box, ws.origin), ws, n, n > 1 ? kMaxSteps : SIZE_MAX, &over);
    if (over || (n > 1 && ws.tape.size() > kSplitSteps)) {
      ws.group.resize(n);
      for (std::size_t i = 0; i < n; ++i) ws.group[i] = std::uint32_t(i);
      evaluateGroup(p, pts, ws.group.data(), n, out, ws);
      return;
    }
    runBatch(ws, n, grad, out.value, out.gx, out.gy, out.gz);
    return;
  }

  const BatchBox root = relativeBox(p.nodes[std::size_t(p.root)], ws.origin);
  // Per workspace, not per thread: a FieldSource may evaluate another program re-entrantly.
  if (!ws.bins) ws.bins = std::make_shared<Bins>();
  Bins& bins = *static_cast<Bins*>(ws.bins.get());
  float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  pointBounds(root, pts, 0, n, lo, hi);
  bins.setup(root, lo, hi, n);
  // Counting sort of the points by cell.
  bins.cell.resize(n);
  bins.order.resize(n);
  bins.start.assign(bins.total + 2, 0);
  cellsOf(bins, root, pts, 0, n, bins.cell.data());
  for (std::size_t i = 0; i < n; ++i) bins.start[bins.cell[i] + 1]++;
  for (std::uint32_t c = 0; c <= bins.total; ++c) bins.start[c + 1] += bins.start[c];
  std::vector<std::uint32_t>& next = ws.start;
  next.assign(bins.start.begin(), bins.start.end());
  for (std::size_t i = 0; i < n; ++i) bins.order[next[bins.cell[i]]++] = std::uint32_t(i);

  for (std::uint32_t i = bins.start[bins.total]; i < bins.start[bins.total + 1]; ++i) zeroOut(out, bins.order[i], grad);
  for (std::uint32_t c = 0; c < bins.total; ++c) evaluateCell(p, bins, c, pts, out, ws);
}

void Program::evaluateParallel(const PointsSoA& pts, const FieldSoA& out) const {
  const Impl& p = *impl_;
  const std::size_t n = pts.n;
  const bool grad = out.wantsGradient();
  if (n <= 4 * kB || p.root < 0) {
    evaluate(pts, out, threadWorkspaces().local());
    return;
  }
  BatchOrigin origin;
  origin.set(pts.origin);
  const BatchBox root = relativeBox(p.nodes[std::size_t(p.root)], origin);
  // The same binning as evaluate(), built in parallel over a fixed number of chunks (so the
  // work split, though not the results, which are exact regardless, is thread-independent).
  constexpr std::size_t kChunks = 16;
  const std::size_t chunk = (n + kChunks - 1) / kChunks;
  auto chunkRange = [&](std::size_t k) { return std::pair{k * chunk, std::min(n, (k + 1) * chunk)}; };

  float clo[kChunks][3], chi[kChunks][3];
  tbb::parallel_for(std::size_t(0), kChunks, [&](std::size_t k) {
    for (int a = 0; a < 3; ++a) clo[k][a] = INFINITY, chi[k][a] = -INFINITY;
    auto [b, e] = chunkRange(k);
    pointBounds(root, pts, b, e, clo[k], chi[k]);
  });
  float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (std::size_t k = 0; k < kChunks; ++k)
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], clo[k][a]), hi[a] = std::max(hi[a], chi[k][a]);
  const std::size_t inside = n;  // an estimate is enough to size the cells
  // Scratch reused across calls from a per-thread stack indexed by nesting depth: TBB may
  // run a nested evaluation on this thread while it waits (e.g. through a FieldSource), and
  // each level needs its own buffers.
  struct Scratch {
    Bins bins;
    std::vector<std::uint32_t> hist;
  };
  thread_local std::vector<std::unique_ptr<Scratch>> pool;
  thread_local std::size_t depth = 0;
  if (pool.size() <= depth) pool.push_back(std::make_unique<Scratch>());
  Scratch& scratch = *pool[depth];
  struct DepthGuard {
    std::size_t& d;
    explicit DepthGuard(std::size_t& x) : d(++x) {}
    ~DepthGuard() { --d; }
  } guard(depth);
  Bins& bins = scratch.bins;
  std::vector<std::uint32_t>& hist = scratch.hist;
  bins.setup(root, lo, hi, inside);
  const std::uint32_t cells = bins.total + 1;
  bins.cell.resize(n);
  bins.order.resize(n);
  hist.assign(kChunks * cells, 0);
  // Cell of every point and per-chunk histograms.
  tbb::parallel_for(std::size_t(0), kChunks, [&](std::size_t k) {
    auto [b, e] = chunkRange(k);
    std::uint32_t* h = hist.data() + k * cells;
    cellsOf(bins, root, pts, b, e, bins.cell.data());
    for (std::size_t i = b; i < e; ++i) h[bins.cell[i]]++;
  });
  // Exclusive prefix over (cell, chunk): each chunk writes its points of a cell after the
  // earlier chunks' points of that cell.
  bins.start.assign(cells + 1, 0);
  std::uint32_t run = 0;
  for (std::uint32_t c = 0; c < cells; ++c) {
    bins.start[c] = run;
    for (std::size_t k = 0; k < kChunks; ++k) {
      std::uint32_t cnt = hist[k * cells + c];
      hist[k * cells + c] = run;
      run += cnt;
    }
  }
  bins.start[cells] = run;
  tbb::parallel_for(std::size_t(0), kChunks, [&](std::size_t k) {
    auto [b, e] = chunkRange(k);
    std::uint32_t* h = hist.data() + k * cells;
    for (std::size_t i = b; i < e; ++i) bins.order[h[bins.cell[i]]++] = std::uint32_t(i);
  });
  for (std::uint32_t i = bins.start[bins.total]; i < bins.start[bins.total + 1]; ++i) zeroOut(out, bins.order[i], grad);
  tbb::parallel_for(tbb::blocked_range<std::uint32_t>(0, bins.total, 16), [&](const tbb::blocked_range<std::uint32_t>& r) {
    Workspace& w = threadWorkspaces().local();
    ensureCapacity(*w.impl_);
    w.impl_->origin = origin;
    for (std::uint32_t c = r.begin(); c != r.end(); ++c) evaluateCell(p, bins, c, pts, out, *w.impl_);
  });
}

namespace {

BatchBox toBatchBox(const Box3& b) {
  BatchBox r;
  for (int a = 0; a < 3; ++a) {
    r.lo[a] = std::nextafter(float(b.lo[a]), -INFINITY);
    r.hi[a] = std::nextafter(float(b.hi[a]), INFINITY);
  }
  return r;
}

// ---- Interval arithmetic over boxes --------------------------------------------------------

// Range of a kernel over a range of squared distances (kernels decrease with distance).
Iv kernelRange(Kernel k, double d2lo, double d2hi, double invR2) {
  double dg;
  double a = detail::kernel(k, d2hi * invR2, dg), b = detail::kernel(k, d2lo * invR2, dg);
  // Round outwards: the batch kernels run in float. Past the support (d2lo, already rounded
  // down, at least R^2) they give exactly 0.
  return {std::max(0.f, float(a) - 1e-6f), b > 0 ? std::min(1.f, float(b) + 1e-6f) : 0.f};
}

double boxDist2(const Box3& b, const Vec3& p) {
  double s = 0;
  for (int a = 0; a < 3; ++a) {
    double d = std::max({b.lo[a] - p[a], 0.0, p[a] - b.hi[a]});
    s += d * d;
  }
  return s;
}

double boxBoxDist2(const Box3& a, const Box3& b) {
  double s = 0;
  for (int i = 0; i < 3; ++i) {
    double d = std::max({a.lo[i] - b.hi[i], 0.0, b.lo[i] - a.hi[i]});
    s += d * d;
  }
  return s;
}

Vec3 v3(const float* f) { return {f[0], f[1], f[2]}; }
// A primitive's anchor in double, from its float pair.
Vec3 anchorOf(const CNode& n) {
  return {double(n.p0[0]) + n.p0lo[0], double(n.p0[1]) + n.p0lo[1], double(n.p0[2]) + n.p0lo[2]};
}

Iv primitiveInterval(const CNode& n, const Box3& b) {
  if (n.op == Op::Sketch) {
    double lo, hi;
    n.sketch->range(n.A, n.b, b, lo, hi);
    return {float(lo), float(hi)};
  }
  Vec3 a = anchorOf(n), d = v3(n.p1);
  double lo2 = 0, hi2 = 0;
  switch (n.op) {
    case Op::Point:
      lo2 = boxDist2(b, a);
      for (int c = 0; c < 8; ++c) hi2 = std::max(hi2, dot(b.corner(c) - a, b.corner(c) - a));
      break;
    case Op::Segment:
    case Op::Cone: {
      // Lower: distance between the box and the segment's box. Upper: the distance to a
      // convex set is convex, so its maximum over the box is at a corner.
      lo2 = boxBoxDist2(b, Box3::of(a, a + d));
      double inv = n.aux;
      for (int c = 0; c < 8; ++c) {
        Vec3 q = b.corner(c) - a;
        double t = std::clamp(dot(q, d) * inv, 0.0, 1.0);
        Vec3 e = q - d * t;
        hi2 = std::max(hi2, dot(e, e));
      }
      break;
    }
    case Op::Disc:
    case Op::Ring: {
      double rho = n.aux;
      Vec3 e;
      for (int i = 0; i < 3; ++i) e[i] = rho * std::sqrt(std::max(0.0, 1 - d[i] * d[i]));
      lo2 = boxBoxDist2(b, Box3{a - e, a + e});
      // Upper bound: |p - closest| <= |p - c| + rho for both (the ring is not convex).
      for (int c = 0; c < 8; ++c) {
        double r = length(b.corner(c) - a) + rho;
        hi2 = std::max(hi2, r * r);
      }
      break;
    }
    default: return {0, 1};
  }
  // A cone's radius lies in [rmin, rmax]: d^2 / R^2 lies in [lo2 / rmax^2, hi2 / rmin^2],
  // and invR2 is 1 / rmin^2.
  if (n.op == Op::Cone) lo2 /= double(n.rmax) * n.rmax * n.invR2;  // rmax^2 / rmin^2 >= 1
  return kernelRange(n.kernel, lo2 * (1 - 1e-6), hi2 * (1 + 1e-6), n.invR2);
}

// The box of child coordinates reached from the box `b` through a frame push.
Box3 pushBox(const CNode& n, const Box3& b) {
  Affine A;
  for (int i = 0; i < 9; ++i) A.linear.m[i] = n.A[i];
  A.offset = {n.b[0], n.b[1], n.b[2]};
  Box3 a = transformBox(A, b);
  if (n.warp == Warp::None) return a.grown(1e-6 * (1 + length(a.size())));
  detail::WarpFrame f{{n.F[0], n.F[1], n.F[2]}, {n.F[3], n.F[4], n.F[5]}, {n.F[6], n.F[7], n.F[8]}};
  Box3 out;
  if (n.warp == Warp::Twist) {
    out = detail::twistForwardBox(f, -n.k, a);  // the inverse of a twist is the opposite twist
  } else if (n.warp == Warp::Taper) {
    // q = (x s, y s, z) with s = max(1 + k z, smin) monotone in z.
    Box3 fb = detail::toFrame(f, a);
    double smin = detail::kTaperMinScale();
    double s0 = std::max(1 + n.k * fb.lo.z, smin), s1 = std::max(1 + n.k * fb.hi.z, smin);
    Box3 q;
    q.lo.z = fb.lo.z, q.hi.z = fb.hi.z;
    for (int i = 0; i < 2; ++i) {
      double c[4] = {fb.lo[i] * s0, fb.lo[i] * s1, fb.hi[i] * s0, fb.hi[i] * s1};
      q.lo[i] = *std::min_element(c, c + 4), q.hi[i] = *std::max_element(c, c + 4);
    }
    out = detail::fromFrame(f, q);
  } else {
    // Bend: the union of the three pieces' inverses applied to the whole box (each point
    // uses one of them). Rigid pieces are rotations; the bent piece maps polar coordinates
    // about the bend centre (0, 1/k) to (theta / k, 1/k - rho).
    const detail::BendConsts<double>& c = n.bend;
    Box3 fb = detail::toFrame(f, a);
    Box3 q;
    for (int corner = 0; corner < 8; ++corner) {
      Vec3 p = fb.corner(corner);
      double dY = p.y, dZ = p.z - c.invk;
      q.extend(Vec3{p.x, c.hi + dY * c.cmax + dZ * c.smax, c.invk - dY * c.smax + dZ * c.cmax});
      q.extend(Vec3{p.x, c.lo + dY * c.cmin + dZ * c.smin, c.invk - dY * c.smin + dZ * c.cmin});
    }
    // Bent piece: theta is clamped to the bent range, rho spans the box's distances from the
    // centre's axis line.
    Box3 yz = Box3::of({0, fb.lo.y, fb.lo.z - c.invk}, {0, fb.hi.y, fb.hi.z - c.invk});
    double rmin = std::sqrt(boxDist2(yz, {0, 0, 0})), rmax = 0;
    for (int corner = 0; corner < 8; ++corner) rmax = std::max(rmax, length(yz.corner(corner)));
    q.extend(Vec3{fb.lo.x, c.lo, c.invk - rmax});
    q.extend(Vec3{fb.hi.x, c.hi, c.invk - rmin});
    out = detail::fromFrame(f, q);
  }
  return out.grown(1e-6 * (1 + length(out.size())));
}

Iv opInterval(const CNode& n, const Iv* args, std::uint32_t k) {
  Iv r = args[0];
  switch (n.op) {
    case Op::Blend:
      for (std::uint32_t j = 1; j < k; ++j) r.lo += args[j].lo, r.hi += args[j].hi;
      r.lo = std::min(r.lo, 1.f), r.hi = std::min(r.hi, 1.f);
      break;
    case Op::Union:
      for (std::uint32_t j = 1; j < k; ++j) r.lo = std::max(r.lo, args[j].lo), r.hi = std::max(r.hi, args[j].hi);
      break;
    case Op::Intersection:
      for (std::uint32_t j = 1; j < k; ++j) r.lo = std::min(r.lo, args[j].lo), r.hi = std::min(r.hi, args[j].hi);
      break;
    case Op::Difference:
      for (std::uint32_t j = 1; j < k; ++j)
        r.lo = std::min(r.lo, 1.f - args[j].hi), r.hi = std::min(r.hi, 1.f - args[j].lo);
      break;
    case Op::Ricci:
    case Op::Bounded: {
      // Both are non-decreasing in every argument: evaluate at the low and high ends.
      auto at = [&](bool high) {
        float v = high ? args[0].hi : args[0].lo;
        if (n.op == Op::Ricci) {
          float sum = 0;
          for (std::uint32_t j = 0; j < k; ++j) {
            float f = high ? args[j].hi : args[j].lo;
            if (f > 0) sum += std::pow(f, n.aux);
          }
          return sum > 0 ? std::min(1.f, std::pow(sum, 1.f / n.aux)) : 0.f;
        }
        for (std::uint32_t j = 1; j < k; ++j) {
          float d1, d2;
          v = detail::boundedBlend(n.aux, v, high ? args[j].hi : args[j].lo, d1, d2);
        }
        return v;
      };
      r = {std::max(0.f, at(false) - 1e-6f), std::min(1.f, at(true) + 1e-6f)};
      break;
    }
    default: break;
  }
  return r;
}

}  // namespace

void Program::prepareBox(const Box3& box, Workspace& wsOuter) const {
  const Impl& p = *impl_;
  Workspace::Impl& ws = *wsOuter.impl_;
  ws.tape.clear();
  if (p.root < 0) return;
  specialiseRoot(p, toBatchBox(box), ws, SIZE_MAX);  // prepared for many points
}

void Program::evaluatePrepared(const PointsSoA& pts, const FieldSoA& out, Workspace& wsOuter) const {
  Workspace::Impl& ws = *wsOuter.impl_;
  const bool grad = out.wantsGradient();
  ws.origin.set(pts.origin);
  for (std::size_t s = 0; s < pts.n; s += kB) {
    std::size_t m = std::min(kB, pts.n - s);
    if (!ws.tape.empty()) {
      std::copy_n(pts.x + s, m, ws.frames[0].x);
      std::copy_n(pts.y + s, m, ws.frames[0].y);
      std::copy_n(pts.z + s, m, ws.frames[0].z);
    }
    runBatch(ws, m, grad, out.value + s, grad ? out.gx + s : nullptr, grad ? out.gy + s : nullptr,
             grad ? out.gz + s : nullptr);
  }
}

void Program::evaluateInBox(const PointsSoA& pts, const FieldSoA& out, const Box3& box, Workspace& ws) const {
  // prepareBox for this many points.
  ws.impl_->tape.clear();
  if (impl_->root >= 0) specialiseRoot(*impl_, toBatchBox(box), *ws.impl_, pts.n);
  evaluatePrepared(pts, out, ws);
}

void Program::colorsPrepared(const PointsSoA& pts, float* r, float* g, float* b, Workspace& wsOuter) const {
  Workspace::Impl& ws = *wsOuter.impl_;
  const Color d = kDefaultColor;
  ws.origin.set(pts.origin);
  for (std::size_t s = 0; s < pts.n; s += kB) {
    std::size_t m = std::min(kB, pts.n - s);
    if (ws.tape.empty()) {
      std::fill_n(r + s, m, float(d.x)), std::fill_n(g + s, m, float(d.y)), std::fill_n(b + s, m, float(d.z));
      continue;
    }
    std::copy_n(pts.x + s, m, ws.frames[0].x);
    std::copy_n(pts.y + s, m, ws.frames[0].y);
    std::copy_n(pts.z + s, m, ws.frames[0].z);
    runColorTapeFor(activeIsa(), ws.tape, ws, m);
    std::copy_n(ws.colors[0].r, m, r + s), std::copy_n(ws.colors[0].g, m, g + s), std::copy_n(ws.colors[0].b, m, b + s);
  }
}

void Program::colorsInBox(const PointsSoA& pts, float* r, float* g, float* b, const Box3& box,
                          Workspace& ws) const {
  prepareBox(box, ws);
  colorsPrepared(pts, r, g, b, ws);
}

std::pair<float, float> Program::interval(const Box3& box, Workspace& wsOuter) const {
  const Impl& p = *impl_;
  Workspace::Impl& ws = *wsOuter.impl_;
  if (p.root < 0 || box.isEmpty()) return {0.f, 0.f};
  if (!specialiseRoot(p, toBatchBox(box), ws, 0)) return {0.f, 0.f};
  // Run the tape on intervals: a stack of field ranges and a stack of coordinate boxes.
  thread_local std::vector<Iv> stack;
  thread_local std::vector<Box3> frames;
  stack.clear();
  frames.assign(1, box);
  for (const Step& st : ws.tape) {
    const CNode& n = *st.node;
    switch (st.kind) {
      case StepKind::Push: frames.push_back(pushBox(n, frames.back())); break;
      case StepKind::Pop: frames.pop_back(); break;
      case StepKind::Exec:
        if (n.op == Op::External) {
          stack.push_back({0.f, 1.f});  // unknown: never prunes
        } else if (st.nargs == 0) {
          stack.push_back(primitiveInterval(n, frames.back()));
        } else {
          Iv r = opInterval(n, &stack[stack.size() - st.nargs], st.nargs);
          stack.resize(stack.size() - st.nargs);
          stack.push_back(r);
        }
        break;
    }
  }
  return {stack.back().lo, stack.back().hi};
}

FieldSample Program::sample(const Vec3& p) const {
  thread_local Workspace ws;
  float x = 0, y = 0, z = 0, v, gx, gy, gz;
  evaluate({&x, &y, &z, 1, p}, {&v, &gx, &gy, &gz}, ws);
  return {v, {gx, gy, gz}};
}

}  // namespace blot::blobtree
