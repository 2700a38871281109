// The BlobTree: a tree of skeletal implicit primitives joined by blend, CSG and warp nodes
// (Wyvill, Guy & Galin, "Extending the CSG Tree", CGF 18(2) 1999). The tree is also the
// construction history that the modeler edits.
//
// Field convention (DESIGN.md): every node maps a point to [0, 1]; the surface is f = 0.5 and
// the inside is f > 0.5; every field is 0 outside the node's bounding box.
//
// A node's field is its raw field (primitive or operator) seen through its own optional
// transform: f(p) = raw(T^-1 p), where T maps the node's local space into its parent's.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "blot/blobtree/error.h"
#include "blot/blobtree/math.h"
#include "blot/blobtree/vec2.h"

namespace blot::blobtree {

namespace detail {
struct NodeDerived;  // blobtree/src/derived.h
}  // namespace detail

using NodeId = std::uint64_t;  // stable, positive; 0 means "none"
inline constexpr NodeId kNoNode = 0;

// Node kinds. The numeric values are stable and never reused (they may appear in saved
// edit logs); the scene file uses the names of nodeTypeName().
enum class NodeType : std::uint8_t {
  Point = 1,
  Segment = 2,
  Disc = 3,
  Ring = 4,
  Polyline = 5,
  Inflation = 6,   // sketch primitives: a 2D curve in a plane made into a volume
  Sweep = 7,
  Revolution = 8,
  Relief = 9,      // a Poisson height field over a sketched region (seed 000), as a thin shell
  Patch = 10,      // a bicubic B-spline surface fitted to 3D strokes (seed 001), as a thin shell
  Blend = 20,
  Union = 21,
  Intersection = 22,
  Difference = 23,
  Ricci = 24,
  BoundedBlend = 25,
  Transform = 40,
  Twist = 41,
  Taper = 42,
  Bend = 43,
  Mirror = 44,     // symmetry: the child and its reflection in a plane, blended or united
};

enum class Kernel : std::uint8_t {
  Wyvill = 0,      // g(t) = (1 - t^2)^3; iso 0.5 at t = 0.4542
  SoftObject = 1,  // Wyvill, McPheeters & Wyvill 1986; iso 0.5 at t = 0.5
};

// End caps of a sweep: creased rims, or rims rounded with radius about t0 R.
enum class Caps : std::uint8_t { Sharp = 0, Round = 1 };

enum class NodeClass : std::uint8_t { Primitive, Operator, Warp };

std::string_view nodeTypeName(NodeType t);
std::optional<NodeType> nodeTypeFromName(std::string_view name);
NodeClass nodeClass(NodeType t);
inline bool isPrimitive(NodeType t) { return nodeClass(t) == NodeClass::Primitive; }
std::string_view kernelName(Kernel k);
std::optional<Kernel> kernelFromName(std::string_view name);
std::string_view capsName(Caps c);
std::optional<Caps> capsFromName(std::string_view name);
inline bool isSketchPrimitive(NodeType t) {
  return t == NodeType::Inflation || t == NodeType::Sweep || t == NodeType::Revolution;
}
// Primitives defined by closed contours in a plane (curve, origin, x_axis, y_axis, grid).
inline bool isPlanarPrimitive(NodeType t) { return isSketchPrimitive(t) || t == NodeType::Relief; }
// Primitives whose field is a built object kept in the node's derived data (planar
// primitives and patches): sketch_primitive.h's PlanarField.
inline bool hasBuiltField(NodeType t) { return isPlanarPrimitive(t) || t == NodeType::Patch; }

// One detail stroke of a relief (seed 000, RegionSketch), in the relief plane's 2D frame.
// Which fields apply depends on the list it is in (see Node::soft_bumps ... Node::refine).
struct ReliefFeature {
  std::vector<Vec2> points;  // bump: a closed contour; line: an open polyline; refine: (u, h);
                             // align: boundary points (x, y) in the plane
  double value = 0;          // soft bump: f; hard bump: q; feature line: p
  double width = 0;          // hard bump: band width; feature line: gamma (fractions of the size)
  Vec2 axis{1, 0};           // refine: the in-plane direction u is measured along
  std::vector<Vec2> select = {};  // refine, align: a closed selection curve in the plane; only the
                             // boundary inside it takes the entry (empty: no restriction)
  std::vector<double> heights = {};  // align: the boundary's height at each point (world units)
  bool operator==(const ReliefFeature&) const = default;
};
using ReliefFeatures = std::vector<ReliefFeature>;

// Distance along t = d/R at which an isolated primitive's field is 0.5.
double kernelIsoRadius(Kernel k);
// max |g'(t)| over t in [0, 1]: the Lipschitz constant of g(d/R) times R.
double kernelLipschitz(Kernel k);

// A node's own placement: p_parent = translate + Rot(axis, angle) * (scale ⊙ p_local).
struct Transform {
  Vec3 translate{0, 0, 0};
  Vec3 axis{0, 0, 1};     // rotation axis (normalised on use)
  double angle = 0;       // degrees
  Vec3 scale{1, 1, 1};    // non-zero per axis

  Affine matrix() const;  // local -> parent
  bool operator==(const Transform&) const = default;
};

using Color = Vec3;  // linear RGB in [0, 1]
inline constexpr Color kDefaultColor{0.8, 0.8, 0.8};

// What is derived from one revision of a node: a planar primitive's built object (curve fit
// and template, a relief's factorisation and height field) and the node's bounds and
// Lipschitz bound. Immutable and held through a shared pointer, so copies of a node (and of a
// tree) share it; Tree gives a node a new one whenever the node or its subtree changes,
// keeping the built objects whose inputs did not change. Each part is built on first use,
// once, by the first thread that asks (the others wait): safe for concurrent readers. It is
// no parameter of the node: equality ignores it.
struct DerivedData {
  std::shared_ptr<const detail::NodeDerived> ptr;  // null until the node enters a tree
  const detail::NodeDerived* get() const { return ptr.get(); }
  bool operator==(const DerivedData&) const { return true; }
};

// One node of the tree. All parameters of all kinds live here; the ParamSpec table says
// which apply to which kind, their scene-file names, defaults and valid ranges.
struct Node {
  NodeId id = kNoNode;
  NodeType type = NodeType::Point;
  std::string name;
  std::optional<Color> color;          // unset: inherit (primitives: kDefaultColor)
  std::optional<Transform> transform;  // unset: identity
  std::vector<NodeId> children;        // operators: >= 1; warps: exactly 1; primitives: none

  // Primitives: support radius R (field is 0 farther than R from the skeleton) and kernel.
  double radius = 1.0;
  Kernel kernel = Kernel::Wyvill;
  Vec3 center{0, 0, 0};            // point, disc, ring
  Vec3 a{0, 0, 0}, b{1, 0, 0};     // segment end points
  Vec3 normal{0, 0, 1};            // disc, ring
  double disc_radius = 0.5;        // disc
  double ring_radius = 0.5;        // ring
  std::vector<Vec3> points;        // polyline (>= 2 points)
  // Polyline: the support radius at each point (one per point), interpolated linearly
  // along each segment: a tapered tube. Empty: `radius` everywhere.
  std::vector<double> radii;

  // Sketch primitives (inflation, sweep, revolution): closed contours in a plane, given in
  // the plane's 2D frame (world units): the plane passes through `center` (scene key
  // "origin") and is spanned by plane_x and plane_y (orthonormalised on use; the third axis
  // plane_x x plane_y points towards the viewer who drew it). Contours nested at odd depth
  // are holes. For a revolution the axis is the plane's y axis through the origin.
  std::vector<std::vector<Vec2>> curve;
  Vec3 plane_x{1, 0, 0}, plane_y{0, 1, 0};
  double width = 1.0;              // inflation: thickness scale (1 turns a disc into a sphere)
  double length = 1.0;             // sweep: extent along the plane normal, centred on the plane
  Caps caps = Caps::Round;         // sweep end caps
  double grid = 128;               // template grid nodes along its longer side

  // Relief (also uses curve, origin, x_axis, y_axis, grid): -Δφ = f over the region (its
  // size S = half the larger side of the curve's box is the unit of f, gamma, band and
  // thickness), φ = 0 on the boundary unless refined; the solid is the shell |z - φ| <= t/2.
  double laplacian = 1.0;          // f over the region: > 0 bulges towards the viewer
  double thickness = 0.05;         // shell thickness, a fraction of S
  double relief_solid = 0;         // 1: the solid between φ and a base plane t S below the region's plane
  ReliefFeatures soft_bumps;       // sub-regions with their own f
  ReliefFeatures hard_bumps;       // sub-regions raised by q with a sharp rim (zero net f)
  ReliefFeatures feature_lines;    // creases: p on the line, -p/2 at distance gamma
  ReliefFeatures refine;           // boundary heights h(u) along an axis (Dirichlet data)
  ReliefFeatures align;            // boundary heights at boundary points (Dirichlet data), after refine

  // Patch (also uses thickness, in world units): a uniform bicubic B-spline surface
  // (patch.h) with patch_rows x patch_cols control points (scene key "control", stored in
  // `points`, row-major, a row along u), knot spans span_u and span_v, trimmed to the
  // region of closed contours in (u, v) (scene key "trim", stored in `curve`).
  double patch_rows = 4, patch_cols = 4;
  double span_u = 1.0, span_v = 1.0;
  // The 3D strokes the surface was fitted to (scene key "strokes"), kept so that a further
  // stroke can fit it again; they do not change the field.
  std::vector<std::vector<Vec3>> strokes;

  // Operators.
  double n = 2.0;                  // ricci exponent, >= 1
  double angle = 25.0;             // bounded_blend angle in degrees, (0, 45]

  // Warps (twist, taper, bend); their axes pass through the node's local origin.
  Vec3 axis{0, 0, 1};              // twist/taper axis; bend: the long axis being bent
  Vec3 direction{0, 0, 1};         // bend: the direction the axis curves towards
  double rate = 0.0;               // twist: rad/unit; taper: 1/unit; bend: curvature (rad/unit)
  double range_lo = -1.0, range_hi = 1.0;  // bend: extent along the axis that bends
  // Mirror (also uses center, scene key "point", and normal: the plane): 1 blends the child
  // with its reflection (their fields add), 0 unites them (the larger).
  double mirror_blend = 1.0;

  DerivedData derived;  // not a parameter (see DerivedData)

  bool operator==(const Node&) const = default;
};

// Scene-file parameter descriptions, one table per node type. The loader, the saver, edit
// transactions (setParam) and the documentation all use this table.
enum class ParamKind : std::uint8_t { Number, Vector, PointList, KernelName, Range, Contours, CapsName, NumberList, Features, PointLists };
using Contours = std::vector<std::vector<Vec2>>;
using PointLists = std::vector<std::vector<Vec3>>;
// A parameter's value: numbers, vectors, point lists, kernel names, [lo, hi] ranges, 2D
// contour lists, cap styles, number lists (a polyline's radii), relief feature lists and
// lists of 3D polylines (a patch's strokes).
using ParamValue = std::variant<double, Vec3, std::vector<Vec3>, Kernel, std::pair<double, double>,
                                Contours, Caps, std::vector<double>, ReliefFeatures, PointLists>;
struct ParamSpec {
  const char* key;
  ParamKind kind;
  std::variant<double Node::*, Vec3 Node::*, std::vector<Vec3> Node::*, Kernel Node::*,
               std::monostate, Contours Node::*, Caps Node::*, std::vector<double> Node::*,
               ReliefFeatures Node::*, PointLists Node::*>
      member;           // monostate: Range (range_lo/range_hi)
  bool required;
  double min, max;      // Number, NumberList: valid range (inclusive unless minOpen/maxOpen)
  bool minOpen, maxOpen;
  ParamValue def;       // default when the key is absent (ignored when required)
  const char* doc;
};
// Parameters specific to a type (not type/name/id/color/transform/children).
const std::vector<ParamSpec>& paramSpecs(NodeType t);
const ParamSpec* findParam(NodeType t, std::string_view key);

ParamValue getParam(const Node& n, const ParamSpec& spec);
// Sets a parameter after validating it; throws blot::Error with the reason.
void setParam(Node& n, const ParamSpec& spec, const ParamValue& v);

// How one relief feature list (a Features parameter) is written and checked: the key of its
// points, of its number and of its width (nullptr where the list has none), whether its
// points are a closed contour, and the valid ranges.
struct ReliefFeatureKeys {
  const char* points;      // "curve", "points" or "profile"
  const char* value;       // "f", "q", "p" or nullptr
  const char* width;       // "band", "gamma" or nullptr
  double width_default;
  bool axis;               // has "axis" (refine)
  std::size_t min_points;  // 3 for a contour, 2 for a line or profile
  double value_lo, value_hi;
  bool select;             // takes an optional "select" curve (refine, align)
  bool heights;            // its points are [x, y, h] (align: heights)
};
// Throws blot::Error for a key that is not a Features parameter.
const ReliefFeatureKeys& reliefFeatureKeys(std::string_view list_key);

// A node of the given type with every parameter at its default.
Node makeNode(NodeType t);

// A polyline's support radius at point i: radii[i], or radius without radii.
inline double polylineRadius(const Node& n, std::size_t i) { return n.radii.empty() ? n.radius : n.radii[i]; }

// A node that breaks a rule of its parameters: the message names the node and the rule, and
// key() is the scene-file key of the offending value ("radius", "transform", "curve",
// "hard_bumps"; empty for rules about the node as a whole), so a loader can point at it.
class NodeError : public Error {
 public:
  NodeError(std::string message, std::string key) : Error(std::move(message)), key_(std::move(key)) {}
  const std::string& key() const { return key_; }

 private:
  std::string key_;
};

// Checks every parameter of a node against its table and the kind-specific rules (non-zero
// normals and axes, polyline length, bend range, simple contours...). Throws NodeError naming
// the parameter. Builds nothing (no curve fit, template or Poisson solve): what only a build
// can find (a curve without interior, a relief detail outside its region) is reported by the
// loader and the edit transactions, which build the node's derived data. A segment with
// a == b is allowed: it is a point.
void validateNode(const Node& n);

class Tree;

// Precomputed data for many region-restricted Lipschitz queries on one tree (sphere tracing
// asks one per part of every batch of rays): the world bounds of every node, and box trees
// over the children of operators with many children, so that a query visits only the
// children whose bounds meet its region. Built in O(n log n); it describes the tree as it was
// when built (build a new one after an edit). Immutable; thread-safe.
class LipschitzIndex {
 public:
  explicit LipschitzIndex(const Tree& tree);
  struct Impl;

 private:
  friend class Tree;
  std::shared_ptr<const Impl> impl_;
};

// The tree: nodes by id, one root, parent links. Structural invariants (checked by the loader
// and kept by every edit): operators have >= 1 child, warps exactly 1, primitives none; no
// cycles; every node reachable from the root.
class Tree {
 public:
  static constexpr int kMaxDepth = 256;

  bool empty() const { return root_ == kNoNode; }
  NodeId root() const { return root_; }
  std::size_t size() const { return nodes_.size(); }
  const Node* find(NodeId id) const;
  const Node& node(NodeId id) const;  // throws blot::Error for an unknown id
  NodeId parentOf(NodeId id) const;   // kNoNode for the root or an unknown id
  bool contains(NodeId id) const { return nodes_.count(id) != 0; }
  // Ids of a subtree in pre-order (node first, children in order).
  std::vector<NodeId> subtree(NodeId id) const;
  int depth() const;  // levels from the root (a lone primitive is 1)
  NodeId nextId() const { return next_id_; }

  // Bounds and Lipschitz bounds are computed once per revision of the node's subtree and kept
  // in its derived data (shared with copies of the tree); edits through put(), erase(),
  // mutableNode() and relink() drop them for the node and its ancestors.

  // Bounds of a node's field in its parent's space (its own transform applied); empty when
  // the field is 0 everywhere.
  Box3 bounds(NodeId id) const;
  // The same before the node's own transform, in the node's local space.
  Box3 localBounds(NodeId id) const;
  // Bounds in world space: bounds() mapped through every ancestor's warp and transform.
  Box3 worldBounds(NodeId id) const;
  Box3 worldBounds() const { return empty() ? Box3{} : bounds(root_); }
  // A Lipschitz bound of the node's field in its parent's space (|f(p)-f(q)| <= L|p-q|).
  double lipschitz(NodeId id) const;
  // The same bound for the field restricted to a world-space region: subtrees whose world
  // bounds miss the region are left out (sphere tracing uses it per tile).
  double lipschitz(NodeId id, const Box3& worldRegion) const;
  // The same through an index built from this tree: the same value, found in time that grows
  // with the children near the region rather than with all of them.
  double lipschitz(NodeId id, const Box3& worldRegion, const LipschitzIndex& index) const;

  // Low-level structure changes used by the loader and the edit transactions. They keep ids
  // and parent links consistent but do not check the operator arity invariants. put() gives
  // the node new derived data, keeping the built objects of the record it replaces (or that
  // the node carries) whose inputs are unchanged; mutableNode() drops the node's bounds and
  // those of its ancestors (its built objects are checked against its parameters on use).
  NodeId allocateId() { return next_id_++; }
  void reserveId(NodeId id) { if (id >= next_id_) next_id_ = id + 1; }
  void put(Node n);                  // insert or replace by n.id (children must exist later)
  void erase(NodeId id);             // removes one node record (not its children)
  void setRoot(NodeId id) { root_ = id; }
  void relink();                     // recomputes parent links from children lists
  Node& mutableNode(NodeId id);

  bool operator==(const Tree& o) const { return root_ == o.root_ && nodes_ == o.nodes_; }

  // A tree whose field is node `id`'s contribution seen in world space: a copy of the subtree
  // (same ids) under transform nodes that repeat the transforms of id's ancestors (fresh ids
  // above nextId()). Throws blot::Error if a warp other than a transform lies above id.
  Tree worldSubtree(NodeId id) const;

  // Throws blot::Error if an invariant is broken (used after loading and in tests).
  void checkInvariants() const;

 private:
  double lipschitzIn(NodeId id, const Box3* region, const LipschitzIndex::Impl* index) const;
  Box3 computeLocalBounds(NodeId id) const;
  double computeLipschitz(NodeId id) const;
  // Drops the bounds and Lipschitz bounds of id and of its ancestors (new derived data that
  // keeps their built objects).
  void dropBoundsFrom(NodeId id);

  std::map<NodeId, Node> nodes_;
  std::map<NodeId, NodeId> parent_;
  NodeId root_ = kNoNode;
  NodeId next_id_ = 1;
};

}  // namespace blot::blobtree
