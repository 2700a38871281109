#include "blot/blobtree/node.h"

#include <algorithm>
#include <cstdio>
#include <functional>
#include <unordered_map>
#include <numbers>

#include "blot/blobtree/error.h"
#include "blot/blobtree/json.h"
#include "box_tree.h"
#include "derived.h"
#include "field_math.h"
#include "blot/blobtree/relief.h"
#include "sketch_primitive.h"

namespace blot::blobtree {

namespace {

// Coordinates and lengths beyond this are rejected: they are typing mistakes, and float
// evaluation loses all precision there.
constexpr double kMaxCoord = 1e6;

// Operators with at most this many children sum the overlaps of their children's boxes pair
// by pair; larger ones use a box tree.
constexpr std::size_t kDirectOverlapSums = 64;

struct TypeName {
  NodeType type;
  const char* name;
  NodeClass cls;
};
constexpr TypeName kTypes[] = {
    {NodeType::Point, "point", NodeClass::Primitive},
    {NodeType::Segment, "segment", NodeClass::Primitive},
    {NodeType::Disc, "disc", NodeClass::Primitive},
    {NodeType::Ring, "ring", NodeClass::Primitive},
    {NodeType::Polyline, "polyline", NodeClass::Primitive},
    {NodeType::Inflation, "inflation", NodeClass::Primitive},
    {NodeType::Sweep, "sweep", NodeClass::Primitive},
    {NodeType::Revolution, "revolution", NodeClass::Primitive},
    {NodeType::Relief, "relief", NodeClass::Primitive},
    {NodeType::Patch, "patch", NodeClass::Primitive},
    {NodeType::Blend, "blend", NodeClass::Operator},
    {NodeType::Union, "union", NodeClass::Operator},
    {NodeType::Intersection, "intersection", NodeClass::Operator},
    {NodeType::Difference, "difference", NodeClass::Operator},
    {NodeType::Ricci, "ricci", NodeClass::Operator},
    {NodeType::BoundedBlend, "bounded_blend", NodeClass::Operator},
    {NodeType::Transform, "transform", NodeClass::Warp},
    {NodeType::Twist, "twist", NodeClass::Warp},
    {NodeType::Taper, "taper", NodeClass::Warp},
    {NodeType::Bend, "bend", NodeClass::Warp},
    {NodeType::Mirror, "mirror", NodeClass::Warp},
};

ParamSpec num(const char* key, double Node::*m, bool req, double lo, double hi, bool loOpen,
              bool hiOpen, double def, const char* doc) {
  return {key, ParamKind::Number, m, req, lo, hi, loOpen, hiOpen, def, doc};
}
ParamSpec vec(const char* key, Vec3 Node::*m, bool req, Vec3 def, const char* doc) {
  return {key, ParamKind::Vector, m, req, -kMaxCoord, kMaxCoord, false, false, def, doc};
}

std::vector<ParamSpec> primitiveCommon() {
  return {num("radius", &Node::radius, false, 0, kMaxCoord, true, false, 1.0,
              "support radius R: the field is 0 farther than R from the skeleton"),
          {"kernel", ParamKind::KernelName, &Node::kernel, false, 0, 0, false, false,
           Kernel::Wyvill, "falloff: \"wyvill\" (1-t^2)^3 or \"soft\" (soft objects)"}};
}

std::map<NodeType, std::vector<ParamSpec>> buildSpecs() {
  std::map<NodeType, std::vector<ParamSpec>> s;
  for (const auto& t : kTypes) s[t.type] = {};
  auto prim = [&](NodeType t, std::vector<ParamSpec> extra) {
    auto v = primitiveCommon();
    v.insert(v.end(), extra.begin(), extra.end());
    s[t] = v;
  };
  prim(NodeType::Point, {vec("center", &Node::center, false, {0, 0, 0}, "the skeleton point")});
  prim(NodeType::Segment, {vec("a", &Node::a, true, {0, 0, 0}, "first end point"),
                           vec("b", &Node::b, true, {1, 0, 0}, "second end point")});
  prim(NodeType::Disc,
       {vec("center", &Node::center, false, {0, 0, 0}, "centre of the disc"),
        vec("normal", &Node::normal, false, {0, 0, 1}, "normal of the disc's plane (non-zero)"),
        num("disc_radius", &Node::disc_radius, true, 0, kMaxCoord, true, false, 0.5,
            "radius of the skeletal disc")});
  prim(NodeType::Ring,
       {vec("center", &Node::center, false, {0, 0, 0}, "centre of the ring"),
        vec("normal", &Node::normal, false, {0, 0, 1}, "normal of the ring's plane (non-zero)"),
        num("ring_radius", &Node::ring_radius, true, 0, kMaxCoord, true, false, 0.5,
            "radius of the skeletal circle")});
  prim(NodeType::Polyline,
       {{"points", ParamKind::PointList, &Node::points, true, -kMaxCoord, kMaxCoord, false, false,
         std::vector<Vec3>{}, "the tube's centre line, at least 2 points"},
        {"radii", ParamKind::NumberList, &Node::radii, false, 0, kMaxCoord, true, false, std::vector<double>{},
         "optional: the support radius at each point (one per point), interpolated along each segment "
         "(a tapered tube); replaces radius"}});
  // Sketch primitives: the curve and its plane, then the kind's own parameters.
  auto sketch = [&](NodeType t, std::vector<ParamSpec> extra) {
    std::vector<ParamSpec> v = {
        {"curve", ParamKind::Contours, &Node::curve, true, -kMaxCoord, kMaxCoord, false, false,
         Contours{}, "closed contours [[[x, y], ...], ...] in the plane's frame; nested ones are holes"},
        vec("origin", &Node::center, false, {0, 0, 0}, "a point of the sketch plane, the frame's origin"),
        vec("x_axis", &Node::plane_x, false, {1, 0, 0}, "the plane's x direction (the view's right)"),
        vec("y_axis", &Node::plane_y, false, {0, 1, 0}, "the plane's y direction (the view's up)"),
        num("grid", &Node::grid, false, 16, 1024, false, false, 128,
            "template grid nodes along its longer side (128 interactive, 256 for export)")};
    v.insert(v.end(), extra.begin(), extra.end());
    prim(t, v);
  };
  sketch(NodeType::Inflation,
         {num("width", &Node::width, false, 0, 100, true, false, 1.0,
              "thickness scale: 1 inflates a circle into a sphere")});
  sketch(NodeType::Sweep,
         {num("length", &Node::length, false, 0, kMaxCoord, true, false, 1.0,
              "extent along the plane's normal, centred on the plane"),
          {"caps", ParamKind::CapsName, &Node::caps, false, 0, 0, false, false, Caps::Round,
           "end caps: \"round\" or \"sharp\" (creased rims)"}});
  sketch(NodeType::Revolution, {});
  auto features = [](const char* key, ReliefFeatures Node::*m, const char* doc) {
    return ParamSpec{key, ParamKind::Features, m, false, 0, 0, false, false, ReliefFeatures{}, doc};
  };
  sketch(NodeType::Relief,
         {num("laplacian", &Node::laplacian, false, -100, 100, false, false, 1.0,
              "f = -Δφ over the region, in units of its size S: > 0 bulges towards the viewer "
              "(a disc of radius S rises S f / 4), < 0 dents"),
          num("thickness", &Node::thickness, false, 0, 1, true, false, 0.05,
              "the shell's thickness, a fraction of S (solid: the base's depth below the region's plane)"),
          num("solid", &Node::relief_solid, false, 0, 1, false, false, 0,
              "1: a solid from the height field down to a base plane thickness S below the region's plane (a "
              "plaque, a medal, a tile); 0: the thin shell"),
          features("soft_bumps", &Node::soft_bumps,
                   "[{\"curve\": [[x, y], ...], \"f\": F}, ...]: sub-regions with their own f"),
          features("hard_bumps", &Node::hard_bumps,
                   "[{\"curve\": [[x, y], ...], \"q\": Q, \"band\": 0.04}, ...]: sub-regions raised (q > 0) or "
                   "sunk with a sharp rim; band is the rim's width (fraction of S)"),
          features("feature_lines", &Node::feature_lines,
                   "[{\"points\": [[x, y], ...], \"p\": P, \"gamma\": 0.05}, ...]: creases, a ridge for p > 0 "
                   "and a valley for p < 0, gamma wide on each side (fraction of S)"),
          features("refine", &Node::refine,
                   "[{\"axis\": [ax, ay], \"profile\": [[u, h], ...], \"select\": [[x, y], ...]}, ...]: boundary "
                   "heights h(u), u along axis (world units, u monotonic), on the boundary inside the optional closed "
                   "selection curve"),
          features("align", &Node::align,
                   "[{\"points\": [[x, y, h], ...]}, ...]: boundary heights h at boundary points (world units), "
                   "interpolated along the polyline for the boundary within three grid cells of it; after refine "
                   "(an align curve's result)")});
  prim(NodeType::Patch,
       {{"control", ParamKind::PointList, &Node::points, true, -kMaxCoord, kMaxCoord, false, false,
         std::vector<Vec3>{}, "the B-spline control net, rows x cols points [x, y, z], row by row (a row along u)"},
        num("rows", &Node::patch_rows, true, 4, 64, false, false, 4, "control points along v (a whole number)"),
        num("cols", &Node::patch_cols, true, 4, 64, false, false, 4, "control points along u (a whole number)"),
        num("span_u", &Node::span_u, false, 0, kMaxCoord, true, false, 1.0,
            "the knot spacing along u: u runs over [0, (cols - 3) span_u]"),
        num("span_v", &Node::span_v, false, 0, kMaxCoord, true, false, 1.0,
            "the knot spacing along v: v runs over [0, (rows - 3) span_v]"),
        {"trim", ParamKind::Contours, &Node::curve, true, -kMaxCoord, kMaxCoord, false, false, Contours{},
         "closed contours [[[u, v], ...], ...] in the surface's parameters: the part of the surface kept "
         "(nested ones are holes)"},
        num("thickness", &Node::thickness, false, 0, kMaxCoord, true, false, 0.05,
            "the shell's thickness, in world units"),
        {"strokes", ParamKind::PointLists, &Node::strokes, false, -kMaxCoord, kMaxCoord, false, false, PointLists{},
         "optional: the 3D strokes [[[x, y, z], ...], ...] the surface was fitted to, kept to fit it again "
         "(they do not change the field)"}});
  s[NodeType::Ricci] = {num("n", &Node::n, false, 1, 64, false, false, 2.0,
                            "exponent: 1 is the sum, large n approaches union")};
  s[NodeType::BoundedBlend] = {num("angle", &Node::angle, false, 0, 45, true, false, 25.0,
                                   "blend angle in degrees: small is a wide blend, 45 a union")};
  s[NodeType::Twist] = {
      vec("axis", &Node::axis, false, {0, 0, 1}, "twist axis through the local origin"),
      num("rate", &Node::rate, true, -1e3, 1e3, false, false, 0.0,
          "twist in radians per unit length along the axis")};
  s[NodeType::Taper] = {
      vec("axis", &Node::axis, false, {0, 0, 1}, "taper axis through the local origin"),
      num("rate", &Node::rate, true, -1e3, 1e3, false, false, 0.0,
          "the cross-section at height h is scaled by 1/(1 + rate*h)")};
  s[NodeType::Mirror] = {
      vec("point", &Node::center, false, {0, 0, 0}, "a point of the mirror plane"),
      vec("normal", &Node::normal, false, {1, 0, 0}, "the mirror plane's normal (non-zero)"),
      num("blend", &Node::mirror_blend, false, 0, 1, false, false, 1.0,
          "1: the child and its reflection blend (a smooth join where they meet); 0: they unite")};
  s[NodeType::Bend] = {
      vec("axis", &Node::axis, false, {0, 1, 0}, "the axis that is bent"),
      vec("direction", &Node::direction, false, {0, 0, 1},
          "the direction the axis curves towards (not parallel to axis)"),
      num("rate", &Node::rate, true, -1e3, 1e3, false, false, 0.0,
          "curvature in radians per unit length (1/radius of the bend)"),
      {"range", ParamKind::Range, std::monostate{}, false, -kMaxCoord, kMaxCoord, false, false,
       std::pair<double, double>{-1.0, 1.0},
       "[lo, hi] along the axis that bends; beyond it the shape follows rigidly"}};
  return s;
}

const std::map<NodeType, std::vector<ParamSpec>>& specs() {
  static const auto s = buildSpecs();
  return s;
}

// The scene-file key at the start of a parameter path ("transform.scale" -> "transform",
// "hard_bumps[2].band" -> "hard_bumps").
std::string topKey(std::string_view path) { return std::string(path.substr(0, path.find_first_of(" .["))); }

[[noreturn]] void fail(const Node& n, const std::string& key, const std::string& what) { detail::failNode(n, key, what); }

// A node's closed contours under scene key `key` (a sketch primitive's curve, a patch's trim):
// at least one, each of 3 points or more, at most 20000 points in all (the fit subsamples
// beyond a few hundred anyway; this bounds the crossing checks and the file's size), and
// simple and apart or nested (a check of the points, not a fit): a curve that crosses itself
// has no inside.
void checkClosedContours(const Node& n, const std::string& key, const Contours& curve) {
  if (curve.empty()) fail(n, key, key + " needs at least one closed contour");
  std::size_t total = 0;
  for (const auto& c : curve) total += c.size();
  if (total > 20000) fail(n, key, key + " has " + std::to_string(total) + " points; at most 20000 are accepted");
  for (std::size_t i = 0; i < curve.size(); ++i)
    if (curve[i].size() < 3)
      fail(n, key, key + " contour " + std::to_string(i) + " has " + std::to_string(curve[i].size()) +
                       " points; a closed contour needs at least 3");
  try {
    detail::checkContours(curve, key);
  } catch (const Error& e) {
    fail(n, key, e.what());
  }
}

std::string fmt(double v) { return json::formatNumber(v); }

void checkNumber(const Node& n, const char* key, double v, double lo, double hi, bool loOpen,
                 bool hiOpen) {
  if (!std::isfinite(v)) fail(n, topKey(key), std::string(key) + " must be a finite number");
  bool bad = loOpen ? v <= lo : v < lo;
  bad = bad || (hiOpen ? v >= hi : v > hi);
  if (bad)
    fail(n, topKey(key), std::string(key) + " = " + fmt(v) + " is out of range " + (loOpen ? "(" : "[") +
                fmt(lo) + ", " + fmt(hi) + (hiOpen ? ")" : "]"));
}

void checkVec(const Node& n, const char* key, const Vec3& v) {
  for (int i = 0; i < 3; ++i) checkNumber(n, key, v[i], -kMaxCoord, kMaxCoord, false, false);
}

// The relief feature lists (node.h ReliefFeatureKeys).
const ReliefFeatureKeys kSoftBumps{"curve", "f", nullptr, 0, false, 3, -100, 100, false, false};
const ReliefFeatureKeys kHardBumps{"curve", "q", "band", 0.04, false, 3, -100, 100, false, false};
const ReliefFeatureKeys kFeatureLines{"points", "p", "gamma", 0.05, false, 2, -100, 100, false, false};
const ReliefFeatureKeys kRefine{"profile", nullptr, nullptr, 0, true, 2, 0, 0, true, false};
const ReliefFeatureKeys kAlign{"points", nullptr, nullptr, 0, false, 2, 0, 0, true, true};

void checkFeatures(const Node& n, const char* key, const ReliefFeatures& list) {
  const ReliefFeatureKeys& k = reliefFeatureKeys(key);
  if (list.size() > 256) fail(n, key, std::string(key) + " has " + std::to_string(list.size()) + " entries; at most 256");
  std::size_t total = 0;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const ReliefFeature& f = list[i];
    const std::string at = std::string(key) + "[" + std::to_string(i) + "]";
    const std::string pk = at + "." + k.points;
    if (f.points.size() < k.min_points)
      fail(n, key, pk + " has " + std::to_string(f.points.size()) + " points; it needs at least " +
                  std::to_string(k.min_points));
    total += f.points.size();
    for (const auto& q : f.points) {
      checkNumber(n, pk.c_str(), q.x, -kMaxCoord, kMaxCoord, false, false);
      checkNumber(n, pk.c_str(), q.y, -kMaxCoord, kMaxCoord, false, false);
    }
    if (k.heights) {
      if (f.heights.size() != f.points.size())
        fail(n, key, pk + " has " + std::to_string(f.points.size()) + " points and " + std::to_string(f.heights.size()) +
                         " heights; each point is [x, y, h]");
      for (double hv : f.heights) checkNumber(n, pk.c_str(), hv, -kMaxCoord, kMaxCoord, false, false);
    } else if (!f.heights.empty()) {
      fail(n, key, at + " takes no heights");
    }
    if (!f.select.empty()) {
      if (!k.select) fail(n, key, at + " takes no select curve");
      if (f.select.size() < 3)
        fail(n, key, at + ".select has " + std::to_string(f.select.size()) + " points; a closed curve needs at least 3");
      total += f.select.size();
      for (const auto& q : f.select) {
        checkNumber(n, (at + ".select").c_str(), q.x, -kMaxCoord, kMaxCoord, false, false);
        checkNumber(n, (at + ".select").c_str(), q.y, -kMaxCoord, kMaxCoord, false, false);
      }
    }
    if (k.value) checkNumber(n, (at + "." + k.value).c_str(), f.value, k.value_lo, k.value_hi, false, false);
    if (k.width) checkNumber(n, (at + "." + k.width).c_str(), f.width, 0, 1, true, false);
    if (k.axis) {
      checkNumber(n, (at + ".axis").c_str(), f.axis.x, -kMaxCoord, kMaxCoord, false, false);
      checkNumber(n, (at + ".axis").c_str(), f.axis.y, -kMaxCoord, kMaxCoord, false, false);
      if (length(f.axis) < 1e-12) fail(n, key, at + ".axis must be non-zero");
      // u strictly increasing or strictly decreasing: the profile is a function h(u).
      const double dir = f.points.back().x - f.points.front().x;
      for (std::size_t j = 1; j < f.points.size(); ++j)
        if ((f.points[j].x - f.points[j - 1].x) * dir <= 0)
          fail(n, key, pk + " must be monotonic in u (point " + std::to_string(j) + " goes back)");
    }
  }
  if (total > 20000) fail(n, key, std::string(key) + " has " + std::to_string(total) + " points; at most 20000");
}

}  // namespace

namespace detail {

[[noreturn]] void failNode(const Node& n, const std::string& key, const std::string& what) {
  std::string who = std::string(nodeTypeName(n.type));
  if (!n.name.empty()) who += " \"" + n.name + "\"";
  if (n.id != kNoNode) who += " (id " + std::to_string(n.id) + ")";
  throw NodeError(who + ": " + what, key);
}

}  // namespace detail

const ReliefFeatureKeys& reliefFeatureKeys(std::string_view list_key) {
  if (list_key == "soft_bumps") return kSoftBumps;
  if (list_key == "hard_bumps") return kHardBumps;
  if (list_key == "feature_lines") return kFeatureLines;
  if (list_key == "refine") return kRefine;
  if (list_key == "align") return kAlign;
  throw Error("not a relief feature list: " + std::string(list_key));
}

std::string_view nodeTypeName(NodeType t) {
  for (const auto& e : kTypes)
    if (e.type == t) return e.name;
  return "unknown";
}

std::optional<NodeType> nodeTypeFromName(std::string_view name) {
  for (const auto& e : kTypes)
    if (name == e.name) return e.type;
  return std::nullopt;
}

NodeClass nodeClass(NodeType t) {
  for (const auto& e : kTypes)
    if (e.type == t) return e.cls;
  return NodeClass::Operator;
}

std::string_view kernelName(Kernel k) { return k == Kernel::Wyvill ? "wyvill" : "soft"; }

std::optional<Kernel> kernelFromName(std::string_view name) {
  if (name == "wyvill") return Kernel::Wyvill;
  if (name == "soft") return Kernel::SoftObject;
  return std::nullopt;
}

std::string_view capsName(Caps c) { return c == Caps::Round ? "round" : "sharp"; }

std::optional<Caps> capsFromName(std::string_view name) {
  if (name == "round") return Caps::Round;
  if (name == "sharp") return Caps::Sharp;
  return std::nullopt;
}

double kernelIsoRadius(Kernel k) {
  return k == Kernel::Wyvill ? std::sqrt(1 - std::pow(2.0, -1.0 / 3.0)) : 0.5;
}

double kernelLipschitz(Kernel k) {
  // max |g'(t)|: Wyvill 6t(1-t^2)^2 peaks at t = 1/sqrt(5) (1.7173); the soft-object
  // polynomial's derivative peaks at 1.58343 (found numerically, rounded up).
  return k == Kernel::Wyvill ? 1.7174 : 1.5835;
}

Affine Transform::matrix() const {
  Mat3 r = angle == 0 ? Mat3::identity()
                      : Mat3::rotation(axis, angle * std::numbers::pi / 180.0);
  return {r * Mat3::diagonal(scale), translate};
}

const std::vector<ParamSpec>& paramSpecs(NodeType t) { return specs().at(t); }

const ParamSpec* findParam(NodeType t, std::string_view key) {
  for (const auto& p : paramSpecs(t))
    if (key == p.key) return &p;
  return nullptr;
}

ParamValue getParam(const Node& n, const ParamSpec& spec) {
  return std::visit(
      [&](auto m) -> ParamValue {
        if constexpr (std::is_same_v<decltype(m), std::monostate>)
          return std::pair<double, double>{n.range_lo, n.range_hi};
        else
          return n.*m;
      },
      spec.member);
}

void setParam(Node& n, const ParamSpec& spec, const ParamValue& v) {
  Node next = n;
  std::visit(
      [&](auto m) {
        using M = decltype(m);
        if constexpr (std::is_same_v<M, std::monostate>) {
          auto* r = std::get_if<std::pair<double, double>>(&v);
          if (!r) fail(n, spec.key, std::string(spec.key) + " expects [lo, hi]");
          next.range_lo = r->first, next.range_hi = r->second;
        } else {
          using V = std::remove_reference_t<decltype(next.*m)>;
          auto* x = std::get_if<V>(&v);
          if (!x) fail(n, spec.key, std::string(spec.key) + " has the wrong kind of value");
          next.*m = *x;
        }
      },
      spec.member);
  validateNode(next);
  n = std::move(next);
}

Node makeNode(NodeType t) {
  Node n;
  n.type = t;
  for (const auto& p : paramSpecs(t)) {
    std::visit(
        [&](auto m) {
          using M = decltype(m);
          if constexpr (std::is_same_v<M, std::monostate>) {
            auto r = std::get<std::pair<double, double>>(p.def);
            n.range_lo = r.first, n.range_hi = r.second;
          } else {
            using V = std::remove_reference_t<decltype(n.*m)>;
            n.*m = std::get<V>(p.def);
          }
        },
        p.member);
  }
  return n;
}

void validateNode(const Node& n) {
  // Generic checks from the table.
  for (const auto& p : paramSpecs(n.type)) {
    switch (p.kind) {
      case ParamKind::Number:
        checkNumber(n, p.key, n.*std::get<double Node::*>(p.member), p.min, p.max, p.minOpen,
                    p.maxOpen);
        break;
      case ParamKind::Vector: checkVec(n, p.key, n.*std::get<Vec3 Node::*>(p.member)); break;
      case ParamKind::PointList:
        for (const auto& q : n.*std::get<std::vector<Vec3> Node::*>(p.member)) checkVec(n, p.key, q);
        break;
      case ParamKind::PointLists: {
        std::size_t total = 0;
        for (const auto& c : n.*std::get<PointLists Node::*>(p.member)) {
          total += c.size();
          for (const auto& q : c) checkVec(n, p.key, q);
        }
        if (total > 200000)
          fail(n, p.key, std::string(p.key) + " has " + std::to_string(total) + " points; at most 200000 are accepted");
        break;
      }
      case ParamKind::Contours:
        for (const auto& c : n.*std::get<Contours Node::*>(p.member))
          for (const auto& q : c) {
            checkNumber(n, p.key, q.x, -kMaxCoord, kMaxCoord, false, false);
            checkNumber(n, p.key, q.y, -kMaxCoord, kMaxCoord, false, false);
          }
        break;
      case ParamKind::NumberList: {
        const auto& xs = n.*std::get<std::vector<double> Node::*>(p.member);
        for (std::size_t i = 0; i < xs.size(); ++i)
          checkNumber(n, (std::string(p.key) + "[" + std::to_string(i) + "]").c_str(), xs[i], p.min, p.max, p.minOpen,
                      p.maxOpen);
        break;
      }
      case ParamKind::Features: checkFeatures(n, p.key, n.*std::get<ReliefFeatures Node::*>(p.member)); break;
      case ParamKind::KernelName:
      case ParamKind::CapsName: break;
      case ParamKind::Range:
        checkNumber(n, "range", n.range_lo, -kMaxCoord, kMaxCoord, false, false);
        checkNumber(n, "range", n.range_hi, -kMaxCoord, kMaxCoord, false, false);
        break;
    }
  }
  if (n.color) {
    for (int i = 0; i < 3; ++i) checkNumber(n, "color", (*n.color)[i], 0, 1, false, false);
  }
  if (n.transform) {
    const Transform& t = *n.transform;
    checkVec(n, "transform.translate", t.translate);
    checkVec(n, "transform.rotate axis", t.axis);
    checkNumber(n, "transform.rotate angle", t.angle, -1e6, 1e6, false, false);
    checkVec(n, "transform.scale", t.scale);
    for (int i = 0; i < 3; ++i)
      if (std::abs(t.scale[i]) < 1e-6) fail(n, "transform", "transform.scale must be non-zero on every axis");
    if (t.angle != 0 && length(t.axis) < 1e-12) fail(n, "transform", "transform.rotate axis must be non-zero");
  }
  // Kind-specific rules.
  switch (n.type) {
    case NodeType::Disc:
    case NodeType::Ring:
      if (length(n.normal) < 1e-12) fail(n, "normal", "normal must be non-zero");
      break;
    case NodeType::Polyline:
      if (n.points.size() < 2) fail(n, "points", "points needs at least 2 points");
      if (!n.radii.empty() && n.radii.size() != n.points.size())
        fail(n, "radii", "radii has " + std::to_string(n.radii.size()) + " values for " + std::to_string(n.points.size()) +
                    " points (give one radius per point, or none)");
      break;
    case NodeType::Twist:
    case NodeType::Taper:
      if (length(n.axis) < 1e-12) fail(n, "axis", "axis must be non-zero");
      break;
    case NodeType::Mirror:
      if (length(n.normal) < 1e-12) fail(n, "normal", "normal must be non-zero");
      if (n.mirror_blend != 0 && n.mirror_blend != 1)
        fail(n, "blend", "blend = " + fmt(n.mirror_blend) + " must be 1 (blend) or 0 (union)");
      break;
    case NodeType::Inflation:
    case NodeType::Sweep:
    case NodeType::Revolution:
    case NodeType::Relief: {
      checkClosedContours(n, "curve", n.curve);
      if (length(n.plane_x) < 1e-12 || length(n.plane_y) < 1e-12)
        fail(n, "x_axis", "x_axis and y_axis must be non-zero");
      Vec3 ex = normalize(n.plane_x);
      if (length(n.plane_y - ex * dot(n.plane_y, ex)) < 1e-6 * length(n.plane_y))
        fail(n, "y_axis", "y_axis must not be parallel to x_axis");
      if (n.grid != std::floor(n.grid)) fail(n, "grid", "grid = " + fmt(n.grid) + " must be a whole number");
      if (n.type == NodeType::Relief) {
        if (n.relief_solid != 0 && n.relief_solid != 1)
          fail(n, "solid", "solid = " + fmt(n.relief_solid) + " must be 1 (a solid) or 0 (a thin shell)");
        // The Poisson factorisation grows faster than grid²: 0.6 s at 512, 4 s at 1024.
        if (n.grid > 512) fail(n, "grid", "grid = " + fmt(n.grid) + " is out of range [16, 512] for a relief");
        // Bump contours too: a self-crossing one has no consistent inside.
        for (const char* key : {"soft_bumps", "hard_bumps"}) {
          const ReliefFeatures& list = n.*std::get<ReliefFeatures Node::*>(findParam(n.type, key)->member);
          for (std::size_t i = 0; i < list.size(); ++i) {
            try {
              detail::checkContours({list[i].points}, std::string(key) + "[" + std::to_string(i) + "].curve");
            } catch (const Error& e) {
              fail(n, key, e.what());
            }
          }
        }
      }
      break;
    }
    case NodeType::Patch: {
      for (const char* key : {"rows", "cols"}) {
        const double v = n.*std::get<double Node::*>(findParam(n.type, key)->member);
        if (v != std::floor(v)) fail(n, key, std::string(key) + " = " + fmt(v) + " must be a whole number");
      }
      const std::size_t want = std::size_t(n.patch_rows) * std::size_t(n.patch_cols);
      if (n.points.size() != want)
        fail(n, "control", "control has " + std::to_string(n.points.size()) + " points; rows x cols = " +
                               std::to_string(want));
      checkClosedContours(n, "trim", n.curve);
      break;
    }
    case NodeType::Bend: {
      if (length(n.axis) < 1e-12) fail(n, "axis", "axis must be non-zero");
      Vec3 a = normalize(n.axis);
      if (length(n.direction - a * dot(n.direction, a)) < 1e-6)
        fail(n, "direction", "direction must not be parallel to axis");
      if (!(n.range_lo < n.range_hi)) fail(n, "range", "range must be [lo, hi] with lo < hi");
      if (std::abs(n.rate) * (n.range_hi - n.range_lo) > std::numbers::pi + 1e-9)
        fail(n, "", "|rate| * (hi - lo) = " + fmt(std::abs(n.rate) * (n.range_hi - n.range_lo)) +
                    " bends more than half a turn (pi); shorten the range or lower the rate");
      break;
    }
    default: break;
  }
  if (isPrimitive(n.type) && !n.children.empty()) fail(n, "", "a primitive has no children");
}

// ---- Tree --------------------------------------------------------------------------------

const Node* Tree::find(NodeId id) const {
  auto it = nodes_.find(id);
  return it == nodes_.end() ? nullptr : &it->second;
}

const Node& Tree::node(NodeId id) const {
  const Node* n = find(id);
  if (!n) throw Error("no node with id " + std::to_string(id));
  return *n;
}

Node& Tree::mutableNode(NodeId id) {
  auto it = nodes_.find(id);
  if (it == nodes_.end()) throw Error("no node with id " + std::to_string(id));
  // The caller may change anything: the bounds of the node and its ancestors are dropped now
  // (its built objects are checked against its parameters whenever they are used).
  dropBoundsFrom(id);
  return it->second;
}

NodeId Tree::parentOf(NodeId id) const {
  auto it = parent_.find(id);
  return it == parent_.end() ? kNoNode : it->second;
}

void Tree::dropBoundsFrom(NodeId id) {
  // Up the parent links, at most once per node (a guard against a cycle left half-way
  // through a sequence of low-level changes).
  std::size_t steps = 0;
  for (NodeId p = id; p != kNoNode && steps <= nodes_.size(); p = parentOf(p), ++steps) {
    auto it = nodes_.find(p);
    if (it == nodes_.end()) break;
    it->second.derived.ptr = detail::withFreshBounds(it->second.derived.get());
  }
}

void Tree::put(Node n) {
  reserveId(n.id);
  NodeId id = n.id;
  auto old = nodes_.find(id);
  if (old != nodes_.end() && old->second == n) {
    // The same revision again (an undo step that restores an unchanged record): the record
    // and everything derived from it stay.
    return;
  }
  // New derived data: the built objects of the replaced record (or of the revision n was
  // copied from) that n's parameters still match are kept; the bounds of n and of its
  // ancestors are recomputed on use.
  detail::renewDerived(n, old == nodes_.end() ? nullptr : &old->second);
  dropBoundsFrom(parentOf(id));
  // Keep parent links of the (new) children list current.
  if (old != nodes_.end())
    for (NodeId c : old->second.children)
      if (parentOf(c) == id) parent_.erase(c);
  for (NodeId c : n.children) parent_[c] = id;
  nodes_[id] = std::move(n);
}

void Tree::erase(NodeId id) {
  auto it = nodes_.find(id);
  if (it == nodes_.end()) return;
  dropBoundsFrom(parentOf(id));
  for (NodeId c : it->second.children)
    if (parentOf(c) == id) parent_.erase(c);
  nodes_.erase(it);
  parent_.erase(id);
  if (root_ == id) root_ = kNoNode;
}

void Tree::relink() {
  std::map<NodeId, NodeId> before = std::move(parent_);
  parent_.clear();
  for (const auto& [id, n] : nodes_)
    for (NodeId c : n.children) parent_[c] = id;
  // A node whose parent changed changes its new ancestors' subtrees (and its old ones', when
  // they are still here): drop their bounds.
  for (const auto& [c, p] : parent_)
    if (auto it = before.find(c); it == before.end() || it->second != p) dropBoundsFrom(p);
  for (const auto& [c, p] : before)
    if (auto it = parent_.find(c); it == parent_.end() || it->second != p) dropBoundsFrom(p);
}

std::vector<NodeId> Tree::subtree(NodeId id) const {
  std::vector<NodeId> out, stack{id};
  while (!stack.empty()) {
    NodeId cur = stack.back();
    stack.pop_back();
    const Node* n = find(cur);
    if (!n) continue;
    out.push_back(cur);
    for (auto it = n->children.rbegin(); it != n->children.rend(); ++it) stack.push_back(*it);
  }
  return out;
}

int Tree::depth() const {
  if (empty()) return 0;
  std::function<int(NodeId)> rec = [&](NodeId id) {
    int d = 0;
    for (NodeId c : node(id).children) d = std::max(d, rec(c));
    return d + 1;
  };
  return rec(root_);
}

Box3 Tree::bounds(NodeId id) const {
  const Node& n = node(id);
  auto compute = [&] {
    Box3 raw = localBounds(id);
    if (n.transform && !raw.isEmpty()) raw = transformBox(n.transform->matrix(), raw);
    return raw;
  };
  // Once per revision of the subtree, kept in the node's derived data.
  if (const detail::NodeDerived* d = n.derived.get()) return d->bounds.get(compute);
  return compute();
}

Box3 Tree::localBounds(NodeId id) const {
  const Node& n = node(id);
  if (const detail::NodeDerived* d = n.derived.get()) return d->localBounds.get([&] { return computeLocalBounds(id); });
  return computeLocalBounds(id);
}

Box3 Tree::computeLocalBounds(NodeId id) const {
  detail::derivedCounters().bounds++;
  const Node& n = node(id);
  Box3 raw;
  switch (n.type) {
    case NodeType::Point: raw = Box3::of(n.center, n.center).grown(n.radius); break;
    case NodeType::Segment: raw = Box3::of(n.a, n.b).grown(n.radius); break;
    case NodeType::Disc:
    case NodeType::Ring: {
      // A circle of radius rho with unit normal m spans rho*sqrt(1 - m_i^2) along axis i.
      double rho = n.type == NodeType::Disc ? n.disc_radius : n.ring_radius;
      Vec3 m = normalize(n.normal), e;
      for (int i = 0; i < 3; ++i) e[i] = rho * std::sqrt(std::max(0.0, 1 - m[i] * m[i]));
      raw = Box3{n.center - e, n.center + e}.grown(n.radius);
      break;
    }
    case NodeType::Polyline: {
      // Each segment's box grown by the larger of its end radii.
      for (std::size_t i = 0; i + 1 < n.points.size(); ++i)
        raw.extend(Box3::of(n.points[i], n.points[i + 1]).grown(std::max(polylineRadius(n, i), polylineRadius(n, i + 1))));
      break;
    }
    case NodeType::Inflation:
    case NodeType::Sweep:
    case NodeType::Revolution:
    case NodeType::Relief:
    case NodeType::Patch: raw = detail::planarField(n)->bounds(); break;
    case NodeType::Blend:
    case NodeType::Union:
    case NodeType::Ricci:
    case NodeType::BoundedBlend:
      for (NodeId c : n.children) raw.extend(bounds(c));
      break;
    case NodeType::Intersection:
      for (std::size_t i = 0; i < n.children.size(); ++i)
        raw = i == 0 ? bounds(n.children[i]) : raw.intersected(bounds(n.children[i]));
      break;
    case NodeType::Difference:
    case NodeType::Transform:
      if (!n.children.empty()) raw = bounds(n.children[0]);
      break;
    case NodeType::Twist:
    case NodeType::Taper:
    case NodeType::Bend:
    case NodeType::Mirror:
      if (!n.children.empty()) raw = detail::warpForwardBox(n, bounds(n.children[0]));
      break;
  }
  return raw;
}

Box3 Tree::worldBounds(NodeId id) const {
  Box3 b = bounds(id);
  for (NodeId p = parentOf(id); p != kNoNode && !b.isEmpty(); p = parentOf(p)) {
    const Node& n = node(p);
    if (nodeClass(n.type) == NodeClass::Warp) b = detail::warpForwardBox(n, b);
    if (n.transform) b = transformBox(n.transform->matrix(), b);
  }
  return b;
}

// The world bounds of every node, and for operators with many children a box tree over the
// children's world bounds (the children a region can meet).
struct LipschitzIndex::Impl {
  std::unordered_map<NodeId, Box3> world;
  std::unordered_map<NodeId, detail::BoxTree<double>> children;
};

LipschitzIndex::LipschitzIndex(const Tree& tree) {
  auto built = std::make_shared<Impl>();
  impl_ = built;
  if (tree.empty()) return;
  Impl& ix = *built;
  for (NodeId id : tree.subtree(tree.root())) ix.world[id] = tree.worldBounds(id);
  for (const auto& [id, box] : ix.world) {
    const Node& n = tree.node(id);
    if (nodeClass(n.type) != NodeClass::Operator || n.type == NodeType::BoundedBlend ||
        n.children.size() <= kDirectOverlapSums)
      continue;
    std::vector<detail::BoxTree<double>::Box> boxes(n.children.size());
    for (std::size_t i = 0; i < n.children.size(); ++i) {
      const Box3& w = ix.world.at(n.children[i]);
      for (int a = 0; a < 3; ++a) boxes[i].lo[a] = w.lo[a], boxes[i].hi[a] = w.hi[a];
    }
    ix.children[id].build(boxes);
  }
}

double Tree::lipschitz(NodeId id) const {
  // Once per revision of the subtree, kept in the node's derived data.
  if (const detail::NodeDerived* d = node(id).derived.get()) return d->lipschitz.get([&] { return computeLipschitz(id); });
  return computeLipschitz(id);
}

double Tree::computeLipschitz(NodeId id) const {
  detail::derivedCounters().lipschitz++;
  return lipschitzIn(id, nullptr, nullptr);
}

double Tree::lipschitz(NodeId id, const Box3& worldRegion) const { return lipschitzIn(id, &worldRegion, nullptr); }

double Tree::lipschitz(NodeId id, const Box3& worldRegion, const LipschitzIndex& index) const {
  return lipschitzIn(id, &worldRegion, index.impl_.get());
}

namespace {

// A world region expressed in the local space of node `id` (where a warp of the node acts,
// before the node's own transform): the region through the inverses of the transforms from
// the root down to the node. False when a warp above the node bends space, whose inverse
// image of a box is not kept here.
bool regionInLocalSpace(const Tree& t, NodeId id, const Box3& world, Box3& local) {
  Affine toWorld{Mat3::identity(), Vec3{}};
  for (NodeId a = id; a != kNoNode; a = t.parentOf(a)) {
    const Node& an = t.node(a);
    if (a != id && nodeClass(an.type) == NodeClass::Warp && an.type != NodeType::Transform &&
        !detail::warpSetup(an).identity)
      return false;
    if (an.transform) toWorld = an.transform->matrix() * toWorld;
  }
  local = transformBox(toWorld.inverse(), world);
  return true;
}

}  // namespace

double Tree::lipschitzIn(NodeId id, const Box3* region, const LipschitzIndex::Impl* index) const {
  const Node& n = node(id);
  // A child's bound: for the whole field the one kept with the child (computed once per
  // revision of its subtree), else restricted to the region.
  auto childL = [&](NodeId c) { return region ? lipschitzIn(c, region, index) : lipschitz(c); };
  // Restricted to a world region: a node whose field is 0 throughout the region adds nothing.
  if (region && !(index ? index->world.at(id) : worldBounds(id)).overlaps(*region)) return 0;
  // With an index, the children that can meet the region (the others' bounds are 0 there):
  // all children, or those the operator's box tree finds.
  std::vector<std::size_t> meet;
  bool pruned = false;
  if (region && index) {
    if (auto it = index->children.find(id); it != index->children.end()) {
      const detail::BoxTree<double>::Box q{{region->lo.x, region->lo.y, region->lo.z}, {region->hi.x, region->hi.y, region->hi.z}};
      it->second.forEachOverlapping(q, [&](std::uint32_t i) { return meet.push_back(i), true; });
      std::sort(meet.begin(), meet.end());
      pruned = true;
    }
  }
  if (!pruned)
    for (std::size_t i = 0; i < n.children.size(); ++i) meet.push_back(i);
  double L = 0;
  switch (n.type) {
    case NodeType::Point:
    case NodeType::Segment:
    case NodeType::Disc:
    case NodeType::Ring: L = kernelLipschitz(n.kernel) / n.radius; break;
    case NodeType::Polyline:
      // f = g(d / R(s)) along each segment, R linear from r0 to r1 over its length l:
      // |grad (d / R)| <= 1 / R + (d / R) |r1 - r0| / (l R), and d / R <= 1 where f > 0.
      for (std::size_t i = 0; i + 1 < n.points.size(); ++i) {
        const double r0 = polylineRadius(n, i), r1 = polylineRadius(n, i + 1), l = length(n.points[i + 1] - n.points[i]);
        const double rmin = std::min(r0, r1), slope = l > 1e-12 ? std::abs(r1 - r0) / l : 0.0;
        L = std::max(L, kernelLipschitz(n.kernel) * (1 + slope) / rmin);
      }
      break;
    case NodeType::Inflation:
    case NodeType::Sweep:
    case NodeType::Revolution:
    case NodeType::Relief:
    case NodeType::Patch: L = detail::planarField(n)->lipschitz(); break;
    case NodeType::Blend:
    case NodeType::Ricci: {
      // Sum: sum of the bounds. Ricci: an l_n norm of the children, bounded by the l_1 sum.
      // Only the children whose support contains a point change the sum near it, and those
      // supports' boxes all overlap the box of any one of them; so the bound is the largest,
      // over children i, of the sum of L_j over the children j whose boxes meet i's.
      std::vector<Box3> boxes;
      std::vector<double> Ls;
      for (std::size_t i : meet) boxes.push_back(bounds(n.children[i])), Ls.push_back(childL(n.children[i]));
      if (!pruned && boxes.size() <= kDirectOverlapSums) {
        for (std::size_t i = 0; i < boxes.size(); ++i) {
          double sum = 0;
          for (std::size_t j = 0; j < boxes.size(); ++j)
            if (i == j || boxes[i].overlaps(boxes[j])) sum += Ls[j];
          L = std::max(L, sum);
        }
        break;
      }
      // Many children: the overlap sums from a box tree. Only children with L_i > 0 can hold
      // a point of the region in their support, so only their sums are needed.
      std::vector<detail::BoxTree<double>::Box> tb(boxes.size());
      for (std::size_t i = 0; i < boxes.size(); ++i)
        for (int a = 0; a < 3; ++a) tb[i].lo[a] = boxes[i].lo[a], tb[i].hi[a] = boxes[i].hi[a];
      detail::BoxTree<double> overlaps;
      overlaps.build(tb, Ls);
      for (std::size_t i = 0; i < boxes.size(); ++i)
        if (Ls[i] > 0) L = std::max(L, boxes[i].isEmpty() ? Ls[i] : overlaps.sumOverlapping(tb[i]));
      break;
    }
    case NodeType::Union:
    case NodeType::Intersection:
    case NodeType::Difference:
      for (std::size_t i : meet) L = std::max(L, childL(n.children[i]));
      break;
    case NodeType::BoundedBlend:
      // |dC/df1| + |dC/df2| <= sqrt(2) on the blend wedge (1 on its edges); 1.5 with margin.
      for (std::size_t i = 0; i < n.children.size(); ++i) {
        double Lc = childL(n.children[i]);
        L = i == 0 ? Lc : 1.5 * std::max(L, Lc);
      }
      break;
    case NodeType::Transform:
      if (!n.children.empty()) L = childL(n.children[0]);
      break;
    case NodeType::Mirror:
      // max(f, f∘R) has the child's bound; f + f∘R twice it where the child's box meets its
      // reflection (R is an isometry).
      if (!n.children.empty()) {
        const Box3 c = bounds(n.children[0]);
        const bool overlap = n.mirror_blend != 0 && c.overlaps(transformBox(detail::mirrorMap(n), c));
        L = childL(n.children[0]) * (overlap ? 2 : 1);
      }
      break;
    case NodeType::Twist:
    case NodeType::Taper:
    case NodeType::Bend:
      if (!n.children.empty()) {
        // Restricted to a region, the warp's stretch is needed only over the region's part of
        // its output space.
        Box3 out;
        const bool local = region && regionInLocalSpace(*this, id, *region, out);
        L = childL(n.children[0]) * detail::warpLipschitzFactor(n, bounds(n.children[0]), local ? &out : nullptr);
      }
      break;
  }
  if (n.transform) {
    // f(T^-1 p) with T = R S: |T^-1| = 1 / min |s_i|.
    const Vec3& s = n.transform->scale;
    L /= std::min({std::abs(s.x), std::abs(s.y), std::abs(s.z)});
  }
  return L;
}

Tree Tree::worldSubtree(NodeId id) const {
  Tree out;
  for (NodeId n : subtree(id)) out.put(node(n));
  out.reserveId(next_id_);
  NodeId top = id;
  for (NodeId a = parentOf(id); a != kNoNode; a = parentOf(a)) {
    const Node& an = node(a);
    if (nodeClass(an.type) == NodeClass::Warp && an.type != NodeType::Transform &&
        !detail::warpSetup(an).identity)
      throw Error("worldSubtree: node " + std::to_string(id) + " lies under a " +
                  std::string(nodeTypeName(an.type)));
    if (!an.transform) continue;
    Node t = makeNode(NodeType::Transform);
    t.id = out.allocateId();
    t.transform = an.transform;
    t.children = {top};
    out.put(t);
    top = t.id;
  }
  out.setRoot(top);
  out.relink();
  return out;
}

void Tree::checkInvariants() const {
  if (root_ == kNoNode) {
    if (!nodes_.empty()) throw Error("tree has nodes but no root");
    return;
  }
  if (!find(root_)) throw Error("root id " + std::to_string(root_) + " is not a node");
  std::map<NodeId, int> seen;
  std::function<void(NodeId, int)> visit = [&](NodeId id, int depth) {
    const Node* n = find(id);
    if (!n) throw Error("child id " + std::to_string(id) + " is not a node");
    if (depth > kMaxDepth)
      throw Error("tree is deeper than " + std::to_string(kMaxDepth) + " levels");
    if (seen[id]++) throw Error("node id " + std::to_string(id) + " appears twice in the tree");
    if (n->id != id) throw Error("node record id mismatch");
    NodeClass c = nodeClass(n->type);
    if (c == NodeClass::Operator && n->children.empty()) fail(*n, "", "an operator needs at least one child");
    if (c == NodeClass::Warp && n->children.size() != 1) fail(*n, "", "needs exactly one child");
    validateNode(*n);
    for (NodeId ch : n->children) {
      if (parentOf(ch) != id) throw Error("parent link of node " + std::to_string(ch) + " is stale");
      visit(ch, depth + 1);
    }
  };
  visit(root_, 1);
  if (seen.size() != nodes_.size()) throw Error("tree has nodes that the root does not reach");
}

}  // namespace blot::blobtree
