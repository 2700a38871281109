#include "blot/blobtree/scene.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <optional>
#include <set>
#include <sstream>

#include <tbb/parallel_for.h>

#include "derived.h"

namespace blot::blobtree {

namespace {

using json::Reader;
using json::Type;
using json::Value;

// Ids are written as JSON numbers (doubles), exact up to 2^53.
constexpr double kMaxFileId = 9007199254740992.0;

// A parsed node before ids are final: explicit ids are kept, the rest assigned afterwards.
struct Pending {
  Node node;
  std::vector<Pending> children;
  const Value* where = nullptr;
};

Transform readTransform(const Reader& r, const Value& v) {
  r.expectType(v, Type::Object, "transform");
  r.onlyKeys(v, {"translate", "rotate", "scale"}, "transform");
  Transform t;
  if (const Value* x = v.find("translate")) t.translate = r.vec3(*x, "transform.translate");
  if (const Value* x = v.find("rotate")) {
    r.expectType(*x, Type::Object, "transform.rotate");
    r.onlyKeys(*x, {"axis", "angle"}, "transform.rotate");
    t.axis = r.vec3(r.require(*x, "axis", "transform.rotate"), "transform.rotate.axis");
    t.angle = r.number(r.require(*x, "angle", "transform.rotate"), "transform.rotate.angle");
  }
  if (const Value* x = v.find("scale")) {
    if (x->type == Type::Number) t.scale = {x->number, x->number, x->number};
    else t.scale = r.vec3(*x, "transform.scale");
  }
  return t;
}

// [[x, y], ...]: a list of 2D points.
std::vector<Vec2> readPoints2(const Reader& r, const Value& c, const std::string& what) {
  r.expectType(c, Type::Array, what);
  std::vector<Vec2> pts;
  for (std::size_t j = 0; j < c.array.size(); ++j) {
    const Value& q = c.array[j];
    std::string wq = what + "[" + std::to_string(j) + "]";
    if (q.type != Type::Array || q.array.size() != 2) r.fail(q, wq + " must be a 2D point [x, y]");
    pts.push_back({r.number(q.array[0], wq + "[0]"), r.number(q.array[1], wq + "[1]")});
  }
  return pts;
}

// [[x, y, z], ...]: 3D points, each reported at its own place.
std::vector<Vec3> readPoints3(const Reader& r, const Value& v, const std::string& what) {
  r.expectType(v, Type::Array, what);
  std::vector<Vec3> pts;
  for (std::size_t i = 0; i < v.array.size(); ++i) pts.push_back(r.vec3(v.array[i], what + "[" + std::to_string(i) + "]"));
  return pts;
}

void readParam(const Reader& r, Node& n, const ParamSpec& p, const Value& v) {
  std::string what = std::string(p.key);
  switch (p.kind) {
    case ParamKind::Number: n.*std::get<double Node::*>(p.member) = r.number(v, what); break;
    case ParamKind::Vector: n.*std::get<Vec3 Node::*>(p.member) = r.vec3(v, what); break;
    case ParamKind::PointList: n.*std::get<std::vector<Vec3> Node::*>(p.member) = readPoints3(r, v, what); break;
    case ParamKind::PointLists: {
      // [[[x, y, z], ...], ...]: a list of 3D polylines.
      r.expectType(v, Type::Array, what);
      auto& ls = n.*std::get<PointLists Node::*>(p.member);
      ls.clear();
      for (std::size_t i = 0; i < v.array.size(); ++i) ls.push_back(readPoints3(r, v.array[i], what + "[" + std::to_string(i) + "]"));
      break;
    }
    case ParamKind::NumberList: {
      // [r0, r1, ...]: each element a number, reported at its own place.
      r.expectType(v, Type::Array, what);
      auto& xs = n.*std::get<std::vector<double> Node::*>(p.member);
      xs.clear();
      for (std::size_t i = 0; i < v.array.size(); ++i) {
        const std::string wi = what + "[" + std::to_string(i) + "]";
        const double x = r.number(v.array[i], wi);
        // Range checks here too, so that the error points at the element itself.
        const bool bad = !std::isfinite(x) || (p.minOpen ? x <= p.min : x < p.min) || (p.maxOpen ? x >= p.max : x > p.max);
        if (bad)
          r.fail(v.array[i], wi + " = " + json::formatNumber(x) + " is out of range " + (p.minOpen ? "(" : "[") +
                                 json::formatNumber(p.min) + ", " + json::formatNumber(p.max) + (p.maxOpen ? ")" : "]"));
        xs.push_back(x);
      }
      break;
    }
    case ParamKind::Contours: {
      // [[[x, y], ...], ...]: a list of contours, each a list of 2D points.
      r.expectType(v, Type::Array, what);
      auto& cs = n.*std::get<Contours Node::*>(p.member);
      cs.clear();
      for (std::size_t i = 0; i < v.array.size(); ++i) {
        cs.push_back(readPoints2(r, v.array[i], what + "[" + std::to_string(i) + "]"));
      }
      break;
    }
    case ParamKind::Features: {
      // [{"curve" | "points" | "profile": [[x, y], ...], <value>: number, <width>: number,
      //   "axis": [x, y]}, ...] with the keys of the list (node.h ReliefFeatureKeys).
      const ReliefFeatureKeys& k = reliefFeatureKeys(p.key);
      r.expectType(v, Type::Array, what);
      auto& list = n.*std::get<ReliefFeatures Node::*>(p.member);
      list.clear();
      std::set<std::string> keys{k.points};
      if (k.value) keys.insert(k.value);
      if (k.width) keys.insert(k.width);
      if (k.axis) keys.insert("axis");
      if (k.select) keys.insert("select");
      for (std::size_t i = 0; i < v.array.size(); ++i) {
        const Value& e = v.array[i];
        const std::string we = what + "[" + std::to_string(i) + "]";
        r.expectType(e, Type::Object, we);
        r.onlyKeys(e, keys, we);
        ReliefFeature f;
        if (k.heights) {
          // [[x, y, h], ...]: boundary points with their heights.
          const Value& pts = r.require(e, k.points, we);
          const std::string wp = we + "." + k.points;
          r.expectType(pts, Type::Array, wp);
          for (std::size_t j = 0; j < pts.array.size(); ++j) {
            const Value& q = pts.array[j];
            const std::string wq = wp + "[" + std::to_string(j) + "]";
            if (q.type != Type::Array || q.array.size() != 3) r.fail(q, wq + " must be [x, y, h]");
            f.points.push_back({r.number(q.array[0], wq), r.number(q.array[1], wq)});
            f.heights.push_back(r.number(q.array[2], wq));
          }
        } else {
          f.points = readPoints2(r, r.require(e, k.points, we), we + "." + k.points);
        }
        if (k.select)
          if (const Value* x = e.find("select")) f.select = readPoints2(r, *x, we + ".select");
        if (k.value) f.value = r.number(r.require(e, k.value, we), we + "." + k.value);
        if (k.width) {
          const Value* x = e.find(k.width);
          f.width = x ? r.number(*x, we + "." + k.width) : k.width_default;
        }
        if (k.axis)
          if (const Value* x = e.find("axis")) {
            if (x->type != Type::Array || x->array.size() != 2) r.fail(*x, we + ".axis must be a 2D vector [x, y]");
            f.axis = {r.number(x->array[0], we + ".axis[0]"), r.number(x->array[1], we + ".axis[1]")};
          }
        list.push_back(std::move(f));
      }
      break;
    }
    case ParamKind::CapsName: {
      auto c = capsFromName(r.str(v, what));
      if (!c) r.fail(v, "caps must be \"round\" or \"sharp\"");
      n.*std::get<Caps Node::*>(p.member) = *c;
      break;
    }
    case ParamKind::KernelName: {
      auto k = kernelFromName(r.str(v, what));
      if (!k) r.fail(v, "kernel must be \"wyvill\" or \"soft\"");
      n.*std::get<Kernel Node::*>(p.member) = *k;
      break;
    }
    case ParamKind::Range:
      if (v.type != Type::Array || v.array.size() != 2)
        r.fail(v, what + " must be an array of 2 numbers [lo, hi]");
      n.range_lo = r.number(v.array[0], what + "[0]");
      n.range_hi = r.number(v.array[1], what + "[1]");
      break;
  }
}

// The keys a node of type t may have, built once per type.
const std::set<std::string>& allowedKeys(NodeType t) {
  static const std::map<NodeType, std::set<std::string>> keys = [] {
    std::map<NodeType, std::set<std::string>> m;
    for (int i = 0; i < 256; ++i) {
      const NodeType type = NodeType(i);
      if (nodeTypeName(type) == "unknown") continue;
      std::set<std::string> k{"type", "name", "id", "transform", "color"};
      if (nodeClass(type) != NodeClass::Primitive) k.insert("children");
      for (const auto& p : paramSpecs(type)) k.insert(p.key);
      m[type] = std::move(k);
    }
    return m;
  }();
  return keys.at(t);
}

// Whether the loader builds what is derived from each node's parameters (a planar node's
// template and height field) once the tree is read (buildAll), so that a curve without
// interior or an unusable relief detail is reported at its node; the built objects stay with
// the node. A scene read back only to check it (saveScene) and a lone node checked for Python
// skip it.
enum class Build : bool { No, Yes };

// A node's error at the offending key's value, or at the node for rules that involve
// several keys.
[[noreturn]] void failAtKey(const Reader& r, const Value& v, const NodeError& e) {
  const Value* x = e.key().empty() ? nullptr : v.find(e.key());
  r.fail(x ? *x : v, e.message());
}

Pending readNode(const Reader& r, const Value& v, int depth, Build build) {
  if (depth > Tree::kMaxDepth)
    r.fail(v, "the tree is deeper than " + std::to_string(Tree::kMaxDepth) + " levels");
  r.expectType(v, Type::Object, "a node");
  const Value& typeV = r.require(v, "type", "a node");
  std::string typeName = r.str(typeV, "type");
  auto type = nodeTypeFromName(typeName);
  if (!type) {
    std::string known;
    for (int t = 0; t < 64; ++t)
      if (auto nm = nodeTypeName(NodeType(t)); nm != "unknown") known += (known.empty() ? "" : ", ") + std::string(nm);
    r.fail(typeV, "unknown node type \"" + typeName + "\" (known types: " + known + ")");
  }
  Pending out;
  out.where = &v;
  Node& n = out.node;
  n = makeNode(*type);
  NodeClass cls = nodeClass(*type);

  r.onlyKeys(v, allowedKeys(*type), "a " + typeName + " node");

  if (const Value* x = v.find("name")) {
    n.name = r.str(*x, "name");
    // Names reach C strings, SVG/glTF files and the UI, where a NUL would cut them short.
    if (n.name.find('\0') != std::string::npos) r.fail(*x, "name must not contain \\u0000 (a NUL character)");
  }
  if (const Value* x = v.find("id")) {
    double id = r.number(*x, "id");
    if (!(id >= 1 && id <= kMaxFileId && std::floor(id) == id))
      r.fail(*x, "id must be a positive integer (at most 2^53)");
    n.id = NodeId(id);
  }
  if (const Value* x = v.find("transform")) n.transform = readTransform(r, *x);
  if (const Value* x = v.find("color")) n.color = r.vec3(*x, "color");
  for (const auto& p : paramSpecs(*type)) {
    const Value* x = v.find(p.key);
    if (!x) {
      if (p.required)
        r.fail(v, "a " + typeName + " node is missing the required key \"" + p.key + "\"");
      continue;
    }
    readParam(r, n, p, *x);
  }
  if (cls != NodeClass::Primitive) {
    const Value* ch = v.find("children");
    if (!ch) r.fail(v, "a " + typeName + " node is missing the required key \"children\"");
    r.expectType(*ch, Type::Array, "children");
    if (ch->array.empty()) r.fail(*ch, "a " + typeName + " node needs at least one child");
    if (cls == NodeClass::Warp && ch->array.size() != 1)
      r.fail(*ch, "a " + typeName + " node takes exactly one child (got " +
                      std::to_string(ch->array.size()) + "); put several under a blend");
    for (const auto& c : ch->array) out.children.push_back(readNode(r, c, depth + 1, build));
  }
  try {
    validateNode(n);  // its own keys: the children are in out.children
    if (build == Build::Yes) detail::renewDerived(n, nullptr);
  } catch (const NodeError& e) {
    failAtKey(r, v, e);
  }
  return out;
}

// Builds the derived data of every planar node read (curve fits, templates, relief height
// fields), in parallel: they are independent, and each takes milliseconds to tenths of a
// second. The first failure in file order is reported, at its node.
void buildAll(const Reader& r, Pending& root) {
  std::vector<Pending*> planar;
  std::vector<Pending*> todo{&root};
  while (!todo.empty()) {
    Pending* p = todo.back();
    todo.pop_back();
    if (hasBuiltField(p->node.type)) planar.push_back(p);
    for (auto it = p->children.rbegin(); it != p->children.rend(); ++it) todo.push_back(&*it);
  }
  std::vector<std::optional<NodeError>> errors(planar.size());
  tbb::parallel_for(std::size_t(0), planar.size(), [&](std::size_t i) {
    try {
      detail::buildDerived(planar[i]->node);
    } catch (const NodeError& e) {
      errors[i] = e;
    }
  });
  for (std::size_t i = 0; i < planar.size(); ++i)
    if (errors[i]) failAtKey(r, *planar[i]->where, *errors[i]);
}

void collectIds(const Reader& r, const Pending& p, std::set<NodeId>& ids, std::size_t& missing) {
  if (p.node.id == kNoNode) ++missing;
  else if (!ids.insert(p.node.id).second)
    r.fail(*p.where->find("id"), "duplicate node id " + std::to_string(p.node.id));
  for (const auto& c : p.children) collectIds(r, c, ids, missing);
}

const Pending* findId(const Pending& p, NodeId id) {
  if (p.node.id == id) return &p;
  for (const auto& c : p.children)
    if (const Pending* f = findId(c, id)) return f;
  return nullptr;
}

NodeId flatten(Pending& p, Tree& tree) {
  if (p.node.id == kNoNode) p.node.id = tree.allocateId();
  else tree.reserveId(p.node.id);
  Node n = std::move(p.node);
  n.children.clear();
  for (auto& c : p.children) n.children.push_back(flatten(c, tree));
  NodeId id = n.id;
  tree.put(std::move(n));
  return id;
}

// Assign fresh ids only after every explicit id is known, so none collides.
void reserveAll(const Pending& p, Tree& tree) {
  if (p.node.id != kNoNode) tree.reserveId(p.node.id);
  for (const auto& c : p.children) reserveAll(c, tree);
}

}  // namespace

Camera readCamera(const json::Reader& r, const json::Value& v) {
  r.expectType(v, Type::Object, "camera");
  r.onlyKeys(v, {"eye", "target", "up", "projection", "fov", "height"}, "camera");
  Camera c;
  if (const Value* x = v.find("eye")) c.eye = r.vec3(*x, "camera.eye");
  if (const Value* x = v.find("target")) c.target = r.vec3(*x, "camera.target");
  if (const Value* x = v.find("up")) c.up = r.vec3(*x, "camera.up");
  if (const Value* x = v.find("projection")) {
    std::string p = r.str(*x, "camera.projection");
    if (p == "perspective") c.projection = Camera::Projection::Perspective;
    else if (p == "orthographic") c.projection = Camera::Projection::Orthographic;
    else r.fail(*x, "camera.projection must be \"perspective\" or \"orthographic\"");
  }
  if (const Value* x = v.find("fov")) {
    c.fov = r.number(*x, "camera.fov");
    if (!(c.fov > 0 && c.fov < 180)) r.fail(*x, "camera.fov must be in (0, 180) degrees");
  }
  if (const Value* x = v.find("height")) {
    c.height = r.number(*x, "camera.height");
    if (!(c.height > 0)) r.fail(*x, "camera.height must be positive");
  }
  for (const Vec3* p : {&c.eye, &c.target, &c.up})
    for (int i = 0; i < 3; ++i)
      if (!(std::abs((*p)[i]) <= kMaxCameraCoordinate)) r.fail(v, "camera coordinates must be within [-1e9, 1e9]");
  if (length(c.eye - c.target) <= 0) r.fail(v, "camera.eye and camera.target must differ");
  if (length(cross(c.up, c.target - c.eye)) <= 1e-12 * length(c.eye - c.target))
    r.fail(v, "camera.up must not be parallel to the view direction (or zero)");
  return c;
}

Camera clampCamera(Camera c) {
  const double lim = kMaxCameraCoordinate;
  for (int i = 0; i < 3; ++i) c.target[i] = std::clamp(c.target[i], -0.5 * lim, 0.5 * lim);
  // The largest t <= 1 that keeps target + t (eye - target) inside the range: the view
  // direction is kept, the eye only comes closer.
  const Vec3 off = c.eye - c.target;
  double t = 1;
  for (int i = 0; i < 3; ++i)
    if (off[i] != 0) t = std::min(t, ((off[i] > 0 ? lim : -lim) - c.target[i]) / off[i]);
  if (t < 1) c.eye = c.target + off * t;
  if (double u = length(c.up); u > 0 && std::isfinite(u)) c.up = c.up * (1 / u);
  return c;
}

namespace {

// [[x, y], ...] of 2D points.
Value points2Json(const std::vector<Vec2>& pts) {
  Value a = Value::makeArray();
  for (const auto& q : pts) {
    Value pj = Value::makeArray();
    pj.push(Value::makeNumber(q.x));
    pj.push(Value::makeNumber(q.y));
    a.push(std::move(pj));
  }
  return a;
}

Value vecJson(const Vec3& v) {
  Value a = Value::makeArray();
  for (int i = 0; i < 3; ++i) a.push(Value::makeNumber(v[i]));
  return a;
}

Value nodeJson(const Tree& tree, NodeId id) {
  const Node& n = tree.node(id);
  Value o = Value::makeObject();
  o.set("type", Value::makeString(std::string(nodeTypeName(n.type))));
  o.set("id", Value::makeNumber(double(n.id)));
  if (!n.name.empty()) o.set("name", Value::makeString(n.name));
  if (n.color) o.set("color", vecJson(*n.color));
  if (n.transform) {
    const Transform& t = *n.transform;
    Value tj = Value::makeObject();
    if (t.translate != Vec3{}) tj.set("translate", vecJson(t.translate));
    if (t.angle != 0 || t.axis != Transform{}.axis) {
      Value rj = Value::makeObject();
      rj.set("axis", vecJson(t.axis));
      rj.set("angle", Value::makeNumber(t.angle));
      tj.set("rotate", std::move(rj));
    }
    if (t.scale != Vec3{1, 1, 1}) {
      if (t.scale.x == t.scale.y && t.scale.y == t.scale.z) tj.set("scale", Value::makeNumber(t.scale.x));
      else tj.set("scale", vecJson(t.scale));
    }
    o.set("transform", std::move(tj));
  }
  // Parameters: required ones always, the rest where they differ from the default.
  Node defaults = makeNode(n.type);
  for (const auto& p : paramSpecs(n.type)) {
    ParamValue v = getParam(n, p);
    if (!p.required && v == getParam(defaults, p)) continue;
    Value x;
    std::visit(
        [&](const auto& val) {
          using V = std::decay_t<decltype(val)>;
          if constexpr (std::is_same_v<V, double>) x = Value::makeNumber(val);
          else if constexpr (std::is_same_v<V, Vec3>) x = vecJson(val);
          else if constexpr (std::is_same_v<V, std::vector<Vec3>>) {
            x = Value::makeArray();
            for (const auto& q : val) x.push(vecJson(q));
          } else if constexpr (std::is_same_v<V, Kernel>) {
            x = Value::makeString(std::string(kernelName(val)));
          } else if constexpr (std::is_same_v<V, Caps>) {
            x = Value::makeString(std::string(capsName(val)));
          } else if constexpr (std::is_same_v<V, std::vector<double>>) {
            x = Value::makeArray();
            for (double q : val) x.push(Value::makeNumber(q));
          } else if constexpr (std::is_same_v<V, Contours>) {
            x = Value::makeArray();
            for (const auto& c : val) x.push(points2Json(c));
          } else if constexpr (std::is_same_v<V, PointLists>) {
            x = Value::makeArray();
            for (const auto& c : val) {
              Value cj = Value::makeArray();
              for (const auto& q : c) cj.push(vecJson(q));
              x.push(std::move(cj));
            }
          } else if constexpr (std::is_same_v<V, ReliefFeatures>) {
            const ReliefFeatureKeys& k = reliefFeatureKeys(p.key);
            x = Value::makeArray();
            for (const auto& f : val) {
              Value fj = Value::makeObject();
              if (k.heights) {
                Value pts = Value::makeArray();
                for (std::size_t j = 0; j < f.points.size(); ++j) {
                  Value q = Value::makeArray();
                  q.push(Value::makeNumber(f.points[j].x)), q.push(Value::makeNumber(f.points[j].y));
                  q.push(Value::makeNumber(j < f.heights.size() ? f.heights[j] : 0.0));
                  pts.push(std::move(q));
                }
                fj.set(k.points, std::move(pts));
              } else {
                fj.set(k.points, points2Json(f.points));
              }
              if (k.select && !f.select.empty()) fj.set("select", points2Json(f.select));
              if (k.value) fj.set(k.value, Value::makeNumber(f.value));
              if (k.width) fj.set(k.width, Value::makeNumber(f.width));
              if (k.axis) fj.set("axis", points2Json({f.axis}).array[0]);
              x.push(std::move(fj));
            }
          } else {
            x = Value::makeArray();
            x.push(Value::makeNumber(val.first));
            x.push(Value::makeNumber(val.second));
          }
        },
        v);
    o.set(p.key, std::move(x));
  }
  if (!isPrimitive(n.type)) {
    Value ch = Value::makeArray();
    for (NodeId c : n.children) ch.push(nodeJson(tree, c));
    o.set("children", std::move(ch));
  }
  return o;
}

}  // namespace

Scene parseScene(std::string_view text, const std::string& file) {
  // A UTF-8 byte-order mark (some editors write one) is not part of the JSON.
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  return sceneFromJson(json::parse(text, file), file);
}

void checkNodeJson(const json::Value& node, const std::string& file) {
  Reader r(file);
  (void)readNode(r, node, 1, Build::No);
}

namespace {

Scene sceneFrom(const json::Value& doc, const std::string& file, Build build) {
  Reader r(file);
  r.expectType(doc, Type::Object, "a scene file");
  // The format first, so that another kind of file is named as such.
  const Value& format = r.require(doc, "format", "the scene");
  if (r.str(format, "format") != "blot-scene")
    r.fail(format, "format must be \"blot-scene\" (is this a stroke file?)");
  r.onlyKeys(doc, {"format", "version", "camera", "root", "style", "lights"}, "the scene");
  const Value& version = r.require(doc, "version", "the scene");
  double ver = r.number(version, "version");
  if (ver != kSceneVersion) {
    if (ver > kSceneVersion && std::floor(ver) == ver)
      r.fail(version, "scene version " + json::formatNumber(ver) +
                          " was written by a newer Blot; this one reads version 1");
    r.fail(version, "version must be 1");
  }
  Scene scene;
  if (const Value* c = doc.find("camera")) scene.camera = readCamera(r, *c);
  for (const char* k : {"style", "lights"}) {
    if (const Value* x = doc.find(k)) {
      if (std::string(k) == "style") r.expectType(*x, Type::Object, k);
      else if (x->type != Type::Array && x->type != Type::Object)
        r.fail(*x, "lights must be an array or an object");
      (std::string(k) == "style" ? scene.style : scene.lights) = *x;
    }
  }
  const Value& rootV = r.require(doc, "root", "the scene");
  if (rootV.isNull()) return scene;  // "root": null is an empty scene
  Pending root = readNode(r, rootV, 1, build);
  if (build == Build::Yes) buildAll(r, root);
  std::set<NodeId> ids;
  std::size_t missing = 0;
  collectIds(r, root, ids, missing);
  // Fresh ids follow the largest explicit one; they too must be written exactly.
  if (missing > 0 && !ids.empty() && *ids.rbegin() + missing > NodeId(kMaxFileId))
    r.fail(*findId(root, *ids.rbegin())->where->find("id"),
           "id " + std::to_string(*ids.rbegin()) + " leaves no room for the ids of the " +
               std::to_string(missing) + " nodes without one (ids go up to 2^53); use smaller ids");
  reserveAll(root, scene.tree);
  scene.tree.setRoot(flatten(root, scene.tree));
  scene.tree.relink();
  try {
    scene.tree.checkInvariants();
  } catch (const Error& e) {
    r.fail(rootV, e.message());
  }
  return scene;
}

}  // namespace

Scene sceneFromJson(const json::Value& doc, const std::string& file) { return sceneFrom(doc, file, Build::Yes); }

std::string readTextFile(const std::string& path, std::uintmax_t maxBytes) {
  if (path.empty()) throw Error("cannot open '': the file name is empty");
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    int err = errno;
    throw Error(err == ENOENT ? std::string("cannot open: no such file") : std::string("cannot open: ") + std::strerror(err),
                FileLoc{path});
  }
  const char* kind = S_ISDIR(st.st_mode)   ? "is a directory"
                     : S_ISCHR(st.st_mode) ? "is a character device, not a file"
                     : S_ISBLK(st.st_mode) ? "is a block device, not a file"
                     : S_ISSOCK(st.st_mode) ? "is a socket, not a file"
                                            : nullptr;
  if (kind) throw Error(std::string("cannot open: ") + kind, FileLoc{path});
  if (S_ISREG(st.st_mode) && std::uintmax_t(st.st_size) > maxBytes)
    throw Error("file is too large (" + std::to_string(std::uintmax_t(st.st_size) >> 20) + " MiB; the limit is " +
                    std::to_string(maxBytes >> 20) + " MiB)",
                FileLoc{path});
  int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw Error(std::string("cannot open: ") + std::strerror(errno), FileLoc{path});
  // Read to the end rather than to the size stat reports: pipes (process substitution's
  // /dev/fd/N) have none, and /proc files report 0.
  std::string text;
  if (S_ISREG(st.st_mode)) text.reserve(std::size_t(st.st_size));
  char buf[65536];
  for (;;) {
    ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      int err = errno;
      ::close(fd);
      throw Error(std::string("cannot read: ") + std::strerror(err), FileLoc{path});
    }
    if (n == 0) break;
    text.append(buf, std::size_t(n));
    if (text.size() > maxBytes) {
      ::close(fd);
      throw Error("file is too large (more than the limit of " + std::to_string(maxBytes >> 20) + " MiB)",
                  FileLoc{path});
    }
  }
  ::close(fd);
  return text;
}

Scene loadScene(const std::string& path) {
  return parseScene(readTextFile(path, kMaxSceneBytes), path);
}

json::Value sceneToJson(const Scene& scene) {
  Value doc = Value::makeObject();
  doc.set("format", Value::makeString("blot-scene"));
  doc.set("version", Value::makeNumber(kSceneVersion));
  const Camera& c = scene.camera;
  Value cam = Value::makeObject();
  cam.set("eye", vecJson(c.eye));
  cam.set("target", vecJson(c.target));
  cam.set("up", vecJson(c.up));
  bool persp = c.projection == Camera::Projection::Perspective;
  cam.set("projection", Value::makeString(persp ? "perspective" : "orthographic"));
  cam.set("fov", Value::makeNumber(c.fov));
  cam.set("height", Value::makeNumber(c.height));
  doc.set("camera", std::move(cam));
  if (!scene.style.isNull()) doc.set("style", scene.style);
  if (!scene.lights.isNull()) doc.set("lights", scene.lights);
  doc.set("root", scene.tree.empty() ? Value{} : nodeJson(scene.tree, scene.tree.root()));
  return doc;
}

std::string writeScene(const Scene& scene) { return json::write(sceneToJson(scene)); }

void saveScene(const Scene& scene, const std::string& path) {
  std::string text = writeScene(scene);
  // Never save what cannot be loaded: the text is read back with the loader's own checks
  // (limits on the camera, sizes, names) before the file is touched.
  try {
    std::string_view body = text;
    (void)sceneFrom(json::parse(body, path), path, Build::No);
    // What only a build finds, from the scene's own nodes (their derived data holds it).
    if (!scene.tree.empty())
      for (NodeId id : scene.tree.subtree(scene.tree.root())) detail::buildDerived(scene.tree.node(id));
  } catch (const Error& e) {
    throw Error("not saved, because the scene would not load back: " + e.message(), FileLoc{path});
  }
  writeFileAtomic(path, text);
}

}  // namespace blot::blobtree
