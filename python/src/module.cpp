// The `blot` Python module. Nodes are values: each holds its JSON object (docs/scene-format.md)
// and shares its children with the nodes it was built from; every constructor checks the node
// as the scene loader would, so a script gets the loader's messages (as blot.Error, a
// ValueError) at the line that built the bad node. Scenes hold the loaded tree; evaluation, meshing, rendering and drawing run in C++
// on whole NumPy arrays, with the GIL released.
#include "module.h"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <optional>

#include "blot/blobtree/error.h"
#include "blot/blobtree/eval_reference.h"
#include "blot/blobtree/program.h"
#include "blot/blobtree/scene.h"
#include "blot/npr/ink.h"
#include "blot/polygonize/export.h"
#include "blot/polygonize/mesher.h"
#include "blot/render/image.h"
#include "blot/render/renderer.h"
#include "blot/sketch/patch_fit.h"
#include "blot/sketch/sketcher.h"
#include "blot/sketch/stroke_file.h"
#include "blot/sketch/strokes3d.h"
#include "convert.h"

namespace blot::python {

namespace {

using blobtree::Vec3;
using json::Value;

const char* const kWhere = "<python>";

// ---- nodes ---------------------------------------------------------------------------------

// A node value is immutable and shares its children with the values it was made from, so
// that `n = n + part` in a loop costs O(1) per step and not a copy of the chain. The children
// are a persistent list: full chunks of kChunk nodes linked backwards (shared, never changed)
// and a short tail of the newest ones (copied on append). New objects only ever point to
// older ones, so the structure has no cycles.
struct NodeRep;
using NodePtr = std::shared_ptr<const NodeRep>;

constexpr std::size_t kChunk = 32;

struct Chunk {
  std::shared_ptr<const Chunk> prev;  // the earlier children
  std::vector<NodePtr> items;         // kChunk children

  Chunk() = default;
  Chunk(const Chunk&) = delete;
  Chunk& operator=(const Chunk&) = delete;
  // Unlinks a long chain iteratively (a recursive release would overflow the stack).
  ~Chunk() {
    std::shared_ptr<const Chunk> p = std::move(prev);
    while (p && p.use_count() == 1) {
      std::shared_ptr<const Chunk> next = std::move(const_cast<Chunk&>(*p).prev);
      p = std::move(next);
    }
  }
};

struct NodeRep {
  Value own;  // the node's object; its "children" key, when it has one, holds null here
  std::shared_ptr<const Chunk> chunks;  // children [0, count - tail.size())
  std::vector<NodePtr> tail;            // the last children, fewer than kChunk
  std::size_t count = 0;                // number of children
  int depth = 1;                        // levels of the subtree (a primitive is 1)
  bool ids = false;                     // an explicit "id" somewhere in the subtree
};

struct PyNode {
  NodePtr rep;
};

// The children in order.
std::vector<NodePtr> childrenOf(const NodeRep& n) {
  std::vector<NodePtr> out(n.count);
  std::size_t k = n.count;
  for (auto it = n.tail.rbegin(); it != n.tail.rend(); ++it) out[--k] = *it;
  for (const Chunk* c = n.chunks.get(); c; c = c->prev.get())
    for (auto it = c->items.rbegin(); it != c->items.rend(); ++it) out[--k] = *it;
  return out;
}

// Appends a child to a node's list (the list of `n`, which stays as it was).
void appendChild(NodeRep& n, NodePtr c) {
  n.tail.push_back(std::move(c));
  n.count++;
  if (n.tail.size() == kChunk) {
    auto full = std::make_shared<Chunk>();
    full->prev = std::move(n.chunks);
    full->items = std::move(n.tail);
    n.chunks = std::move(full);
    n.tail.clear();
  }
}

// The node's whole JSON object, children included.
Value jsonOf(const NodeRep& n) {
  Value o = n.own;
  for (auto& [k, v] : o.object)
    if (k == "children") {
      v = Value::makeArray();
      v.array.reserve(n.count);
      for (const NodePtr& c : childrenOf(n)) v.push(jsonOf(*c));
    }
  return o;
}

NodePtr repOf(const Value& json) {
  auto n = std::make_shared<NodeRep>();
  n->own = json;
  n->ids = json.find("id") != nullptr;
  for (auto& [k, v] : n->own.object)
    if (k == "children") {
      for (const Value& c : v.array) {
        NodePtr r = repOf(c);
        n->depth = std::max(n->depth, r->depth + 1);
        n->ids = n->ids || r->ids;
        appendChild(*n, std::move(r));
      }
      v = Value{};
    }
  return n;
}

// Structural equality, as of the JSON documents (shared parts compare by address).
bool sameNode(const NodeRep& a, const NodeRep& b) {
  if (&a == &b) return true;
  if (a.count != b.count || !(a.own == b.own)) return false;
  const std::vector<NodePtr> ca = childrenOf(a), cb = childrenOf(b);
  for (std::size_t i = 0; i < ca.size(); ++i)
    if (!sameNode(*ca[i], *cb[i])) return false;
  return true;
}

const Value* key(const PyNode& n, std::string_view k) { return n.rep->own.find(k); }

// The scene document around a root node.
Value documentFor(const Value* root) {
  Value doc = Value::makeObject();
  doc.set("format", Value::makeString("blot-scene"));
  doc.set("version", Value::makeNumber(blobtree::kSceneVersion));
  doc.set("root", root ? *root : Value{});
  return doc;
}

// Checks a node (and its subtree) with the scene loader; its message, without the location
// in the generated document, becomes a blot.Error.
void checkJson(const Value& node) {
  const Value doc = documentFor(&node);
  try {
    (void)blobtree::sceneFromJson(doc, kWhere);
  } catch (const Error& e) {
    throw Error(e.message());
  }
}

// Checks a node whose children are valid nodes (every node value is), as the loader would
// check the whole subtree, in time independent of the subtree's size: the node's own keys
// are checked over stand-in children (one or two points: the loader's messages about a node's
// keys do not depend on its children), and the subtree's depth is known. Explicit ids
// (which must be unique across the subtree) and every failure go through the loader with the
// whole subtree, so that the message is the loader's own.
void checkNode(const NodeRep& n) {
  if (n.ids || n.depth > blobtree::Tree::kMaxDepth) return checkJson(jsonOf(n));
  Value probe = n.own;
  for (auto& [k, v] : probe.object)
    if (k == "children") {
      v = Value::makeArray();
      for (std::size_t i = 0; i < std::min<std::size_t>(n.count, 2); ++i) {
        Value p = Value::makeObject();
        p.set("type", Value::makeString("point"));
        v.push(std::move(p));
      }
    }
  try {
    blobtree::checkNodeJson(probe, kWhere);
  } catch (const Error&) {
    checkJson(jsonOf(n));
  }
}

// A node from its own keys and children: fills in depth and ids, checks it.
PyNode finish(std::shared_ptr<NodeRep> n) {
  n->ids = n->own.find("id") != nullptr;
  n->depth = 1;
  for (const NodePtr& c : childrenOf(*n)) n->depth = std::max(n->depth, c->depth + 1), n->ids = n->ids || c->ids;
  checkNode(*n);
  return PyNode{std::move(n)};
}

// A copy of n's record with one key set (children shared), checked.
PyNode withKey(const PyNode& n, const std::string& k, Value v, bool check = true) {
  auto o = std::make_shared<NodeRep>(*n.rep);
  o->own.set(k, std::move(v));
  if (k == "id") o->ids = true;
  if (check) checkNode(*o);
  return PyNode{std::move(o)};
}

PyNode makeNode(const std::string& type, const std::vector<PyNode>& children, const py::dict& params) {
  auto n = std::make_shared<NodeRep>();
  n->own = Value::makeObject();
  n->own.set("type", Value::makeString(type));
  for (auto [k, v] : params) {
    const std::string key = k.cast<std::string>();
    if (v.is_none()) continue;  // None: the default
    if (key == "children" || key == "type") throw py::type_error(type + "() does not take '" + key + "'");
    n->own.set(key, toJson(v, type + "." + key));
  }
  if (!children.empty() || blobtree::nodeClass(*blobtree::nodeTypeFromName(type)) != blobtree::NodeClass::Primitive) {
    n->own.set("children", Value{});
    for (const PyNode& c : children) appendChild(*n, c.rep);
  }
  return finish(std::move(n));
}

// Positional parameters: their names in order for each node type.
py::dict bindPositional(const std::string& type, const std::vector<const char*>& names, const py::args& args,
                        const py::kwargs& kw) {
  if (args.size() > names.size())
    throw py::type_error(type + "() takes at most " + std::to_string(names.size()) + " positional arguments (" +
                         std::to_string(args.size()) + " given)");
  py::dict d;
  for (std::size_t i = 0; i < args.size(); ++i) d[py::str(names[i])] = args[i];
  for (auto [k, v] : kw) {
    if (d.contains(k)) throw py::type_error(type + "() got multiple values for '" + k.cast<std::string>() + "'");
    d[k] = v;
  }
  return d;
}

std::vector<PyNode> nodesOf(const py::args& args, const std::string& what) {
  std::vector<PyNode> out;
  for (py::handle a : args) {
    // A list or tuple of nodes counts as its nodes: blot.union(*parts) and blot.union(parts).
    if (py::isinstance<py::list>(a) || py::isinstance<py::tuple>(a)) {
      for (py::handle x : a) out.push_back(x.cast<PyNode>());
      continue;
    }
    if (!py::isinstance<PyNode>(a)) throw py::type_error(what + "(): children must be blot nodes");
    out.push_back(a.cast<PyNode>());
  }
  return out;
}

// ---- transforms on nodes (the node's own "transform" key, composed) -----------------------

struct Quat {
  double w = 1, x = 0, y = 0, z = 0;
};

Quat quatOf(const Vec3& axis, double degrees) {
  const double l = blobtree::length(axis);
  if (degrees == 0 || !(l > 0)) return {};
  const double h = 0.5 * degrees * std::numbers::pi / 180, s = std::sin(h) / l;
  return {std::cos(h), axis.x * s, axis.y * s, axis.z * s};
}

Quat operator*(const Quat& a, const Quat& b) {
  return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z, a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
          a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x, a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}

Vec3 rotate(const Quat& q, const Vec3& v) {
  const Vec3 u{q.x, q.y, q.z};
  const Vec3 t = blobtree::cross(u, v) * 2;
  return v + t * q.w + blobtree::cross(u, t);
}

struct Placement {
  Vec3 translate{0, 0, 0};
  Quat rotation;
  Vec3 scale{1, 1, 1};
};

Vec3 vec3Of(const Value& v, const std::string& what) {
  if (v.type != json::Type::Array || v.array.size() != 3) throw Error(what + " must be [x, y, z]");
  for (const Value& c : v.array)
    if (c.type != json::Type::Number) throw Error(what + " must be [x, y, z]");
  return {v.array[0].number, v.array[1].number, v.array[2].number};
}

Value vecJson(const Vec3& v) {
  Value a = Value::makeArray();
  for (int i = 0; i < 3; ++i) a.push(Value::makeNumber(std::abs(v[i]) < 1e-15 ? 0.0 : v[i]));
  return a;
}

Placement placementOf(const Value& node) {
  Placement p;
  const Value* t = node.find("transform");
  if (!t) return p;
  if (const Value* x = t->find("translate")) p.translate = vec3Of(*x, "translate");
  if (const Value* r = t->find("rotate")) p.rotation = quatOf(vec3Of(*r->find("axis"), "axis"), r->find("angle")->number);
  if (const Value* s = t->find("scale"))
    p.scale = s->type == json::Type::Number ? Vec3{s->number, s->number, s->number} : vec3Of(*s, "scale");
  return p;
}

Value placementJson(const Placement& p) {
  Value t = Value::makeObject();
  if (!(p.translate == Vec3{0, 0, 0})) t.set("translate", vecJson(p.translate));
  const double s = std::sqrt(p.rotation.x * p.rotation.x + p.rotation.y * p.rotation.y + p.rotation.z * p.rotation.z);
  if (s > 1e-15) {
    const double angle = 2 * std::atan2(s, p.rotation.w) * 180 / std::numbers::pi;
    Value r = Value::makeObject();
    r.set("axis", vecJson(Vec3{p.rotation.x, p.rotation.y, p.rotation.z} / s));
    r.set("angle", Value::makeNumber(angle));
    t.set("rotate", std::move(r));
  }
  if (!(p.scale == Vec3{1, 1, 1})) {
    if (p.scale.x == p.scale.y && p.scale.y == p.scale.z) t.set("scale", Value::makeNumber(p.scale.x));
    else t.set("scale", vecJson(p.scale));
  }
  return t;
}

PyNode withPlacement(const PyNode& n, const Placement& p) { return withKey(n, "transform", placementJson(p)); }

// A transform node around n (for a placement the node's own key cannot express).
PyNode wrapped(const PyNode& n, const Placement& p) {
  auto out = std::make_shared<NodeRep>();
  out->own = Value::makeObject();
  out->own.set("type", Value::makeString("transform"));
  out->own.set("transform", placementJson(p));
  out->own.set("children", Value{});
  appendChild(*out, n.rep);
  return finish(std::move(out));
}

Vec3 vecArg(py::handle o, const std::string& what) {
  const Value v = toJson(o, what);
  if (v.type == json::Type::Number) return {v.number, v.number, v.number};
  return vec3Of(v, what);
}

PyNode translated(const PyNode& n, py::handle t) {
  // t + (tr + R s p) = (t + tr) + R s p.
  Placement p = placementOf(n.rep->own);
  p.translate = p.translate + vecArg(t, "translate");
  return withPlacement(n, p);
}

PyNode rotated(const PyNode& n, py::handle axis, double degrees) {
  // R2 (tr + R s p) = R2 tr + (R2 R) s p.
  if (!std::isfinite(degrees)) throw py::value_error("rotate: the angle must be a finite number of degrees (got " + py::str(py::float_(degrees)).cast<std::string>() + ")");
  const Quat q = quatOf(vecArg(axis, "axis"), degrees);
  Placement p = placementOf(n.rep->own);
  p.translate = rotate(q, p.translate);
  p.rotation = q * p.rotation;
  return withPlacement(n, p);
}

PyNode scaled(const PyNode& n, py::handle factor) {
  const Vec3 k = vecArg(factor, "scale");
  Placement p = placementOf(n.rep->own);
  const bool uniform = k.x == k.y && k.y == k.z;
  const bool rotatedAlready = !(p.rotation.x == 0 && p.rotation.y == 0 && p.rotation.z == 0);
  // k (tr + R s p) = k tr + R (k s) p when k is uniform or there is no rotation; otherwise a
  // transform node scales the placed node.
  if (!uniform && rotatedAlready) {
    Placement s;
    s.scale = k;
    return wrapped(n, s);
  }
  p.translate = {k.x * p.translate.x, k.y * p.translate.y, k.z * p.translate.z};
  p.scale = {k.x * p.scale.x, k.y * p.scale.y, k.z * p.scale.z};
  return withPlacement(n, p);
}

// a OP b, flattening a left operand that is a plain node of the same operator (all four are
// associative in this form: min(1, min(1, a + b) + c) = min(1, a + b + c) for fields >= 0).
// The flattened node shares a's children and appends b: O(1), whatever the chain's length.
PyNode combine(const std::string& type, const PyNode& a, const PyNode& b) {
  const Value* t = key(a, "type");
  const bool plain = t && t->string == type && !key(a, "name") && !key(a, "transform") && !key(a, "color") &&
                     !key(a, "id");
  auto n = std::make_shared<NodeRep>();
  if (plain) {
    *n = *a.rep;
    appendChild(*n, b.rep);
    n->depth = std::max(a.rep->depth, b.rep->depth + 1);
    n->ids = a.rep->ids || b.rep->ids;
  } else {
    n->own = Value::makeObject();
    n->own.set("type", Value::makeString(type));
    n->own.set("children", Value{});
    appendChild(*n, a.rep);
    appendChild(*n, b.rep);
    n->depth = std::max(a.rep->depth, b.rep->depth) + 1;
    n->ids = a.rep->ids || b.rep->ids;
  }
  // A plain operator over valid children has no keys of its own to check: only the depth and
  // explicit ids can make it invalid (checkNode checks those through the loader).
  if (n->ids || n->depth > blobtree::Tree::kMaxDepth) checkNode(*n);
  return PyNode{std::move(n)};
}

// ---- scenes --------------------------------------------------------------------------------

struct PyScene {
  std::shared_ptr<blobtree::Scene> scene;
  std::shared_ptr<blobtree::Program> program;  // compiled on first evaluation

  const blobtree::Program& compiled() {
    if (!program) program = std::make_shared<blobtree::Program>(blobtree::Program::compile(scene->tree));
    return *program;
  }
};

PyScene sceneOf(blobtree::Scene s) {
  PyScene p;
  p.scene = std::make_shared<blobtree::Scene>(std::move(s));
  return p;
}

PyScene makeScene(const std::optional<PyNode>& root, py::handle camera, py::handle style, py::handle lights) {
  Value doc = documentFor(nullptr);
  if (root) doc.set("root", jsonOf(*root->rep));
  if (!camera.is_none()) doc.set("camera", toJson(camera, "camera"));
  if (!style.is_none()) doc.set("style", toJson(style, "style"));
  if (!lights.is_none()) doc.set("lights", toJson(lights, "lights"));
  try {
    return sceneOf(blobtree::sceneFromJson(doc, kWhere));
  } catch (const Error& e) {
    throw Error("Scene: " + e.message());
  }
}

// (N, 3) points from any array-like; a single point (3,) is one row.
py::array_t<double> pointsArg(const py::handle& obj) {
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  if (!a) throw py::type_error("points must be an array of shape (N, 3)");
  if (a.ndim() == 1 && a.shape(0) == 3) a = a.reshape({py::ssize_t(1), py::ssize_t(3)});
  if (a.ndim() != 2 || a.shape(1) != 3) throw py::value_error("points must be an array of shape (N, 3)");
  // As the CLI's eval: a field value at NaN or infinity is no answer.
  const double* d = a.data();
  for (py::ssize_t i = 0; i < 3 * a.shape(0); ++i)
    if (!std::isfinite(d[i]))
      throw py::value_error("points must be finite (point " + std::to_string(i / 3) + " is not)");
  return a;
}

// Values (and gradients) at the points: the compiled program in float, or with exact=True
// the reference evaluator in double.
std::pair<py::array_t<double>, py::array_t<double>> evaluate(PyScene& s, py::handle points, bool exact, bool grad) {
  auto p = pointsArg(points);
  const std::size_t n = std::size_t(p.shape(0));
  py::array_t<double> values{py::ssize_t(n)};
  py::array_t<double> gradients({py::ssize_t(grad ? n : 0), py::ssize_t(3)});
  const double* in = p.data();
  double* v = values.mutable_data();
  double* g = grad ? gradients.mutable_data() : nullptr;
  if (s.scene->tree.empty()) {
    std::fill(v, v + n, 0.0);
    if (g) std::fill(g, g + 3 * n, 0.0);
    return {values, gradients};
  }
  const blobtree::Program& prog = s.compiled();
  py::gil_scoped_release release;
  if (exact) {
    const blobtree::ReferenceEvaluator ref(s.scene->tree);
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 q{in[3 * i], in[3 * i + 1], in[3 * i + 2]};
      if (g) {
        const blobtree::FieldSample fs = ref.sample(q);
        v[i] = fs.value;
        g[3 * i] = fs.gradient.x, g[3 * i + 1] = fs.gradient.y, g[3 * i + 2] = fs.gradient.z;
      } else {
        v[i] = ref.value(q);
      }
    }
    return {values, gradients};
  }
  std::vector<float> x(n), y(n), z(n), fv(n), gx(g ? n : 0), gy(g ? n : 0), gz(g ? n : 0);
  for (std::size_t i = 0; i < n; ++i) x[i] = float(in[3 * i]), y[i] = float(in[3 * i + 1]), z[i] = float(in[3 * i + 2]);
  blobtree::FieldSoA out{fv.data(), g ? gx.data() : nullptr, g ? gy.data() : nullptr, g ? gz.data() : nullptr};
  prog.evaluateParallel({x.data(), y.data(), z.data(), n}, out);
  for (std::size_t i = 0; i < n; ++i) {
    v[i] = fv[i];
    if (g) g[3 * i] = gx[i], g[3 * i + 1] = gy[i], g[3 * i + 2] = gz[i];
  }
  return {values, gradients};
}

struct PyMesh {
  polygonize::Mesh mesh;
};

py::array_t<float> table(const std::vector<polygonize::Vec3f>& rows) {
  py::array_t<float> a({py::ssize_t(rows.size()), py::ssize_t(3)});
  float* d = a.mutable_data();
  for (std::size_t i = 0; i < rows.size(); ++i) d[3 * i] = rows[i].x, d[3 * i + 1] = rows[i].y, d[3 * i + 2] = rows[i].z;
  return a;
}

// World positions as floats (coarse far out, where origin + offsets keeps the precision).
std::vector<polygonize::Vec3f> worldPositions(const polygonize::Mesh& m) {
  std::vector<polygonize::Vec3f> w = m.positions;
  if (m.origin == blobtree::Vec3{}) return w;
  for (auto& p : w) p = {float(m.origin.x + p.x), float(m.origin.y + p.y), float(m.origin.z + p.z)};
  return w;
}

py::array_t<std::uint32_t> table(const std::vector<std::array<std::uint32_t, 3>>& rows) {
  py::array_t<std::uint32_t> a({py::ssize_t(rows.size()), py::ssize_t(3)});
  std::uint32_t* d = a.mutable_data();
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (std::size_t k = 0; k < 3; ++k) d[3 * i + k] = rows[i][k];
  return a;
}

std::string withSuffix(const std::string& path, const char* a, const char* b) {
  auto ends = [&](const char* s) {
    const std::string x(s);
    return path.size() >= x.size() && path.compare(path.size() - x.size(), x.size(), x) == 0;
  };
  if (ends(a)) return a;
  if (ends(b)) return b;
  return "";
}

}  // namespace

std::optional<blobtree::Scene> sceneOfObject(py::handle obj) {
  if (!py::isinstance<PyScene>(obj)) return std::nullopt;
  return *obj.cast<const PyScene&>().scene;
}

void defineModule(py::module_& m) {
  m.doc() =
      "Blot: sketch-based implicit modelling. Build BlobTree scenes from primitives, operators and\n"
      "warps; evaluate their fields on NumPy arrays; mesh, render and draw them in pen and ink.\n"
      "See docs/python.md.";
  // blot::Error (bad input, with its location when it has one) becomes blot.Error, a ValueError.
  py::register_exception<Error>(m, "Error", PyExc_ValueError);
  m.attr("frame") = 0;

  py::class_<PyNode>(m, "Node",
                     "A BlobTree node: a primitive, an operator or a warp, with its subtree. Nodes are values:\n"
                     "methods return new nodes and children are copied into their parents.")
      .def_property_readonly("type", [](const PyNode& n) { return key(n, "type")->string; })
      .def_property_readonly("name", [](const PyNode& n) -> py::object {
        const Value* v = key(n, "name");
        return v ? py::object(py::str(v->string)) : py::object(py::none());
      })
      .def_property_readonly("children", [](const PyNode& n) {
        std::vector<PyNode> out;
        for (NodePtr& c : childrenOf(*n.rep)) out.push_back(PyNode{std::move(c)});
        return out;
      }, "The child nodes (copies).")
      .def_property_readonly("params", [](const PyNode& n) {
        py::dict d = fromJson(n.rep->own);
        if (d.contains("children")) PyDict_DelItemString(d.ptr(), "children");
        return d;
      }, "The node's keys as in a scene file, without its children.")
      .def("translate", &translated, py::arg("offset"), "This node moved by offset [x, y, z].")
      .def("rotate", &rotated, py::arg("axis"), py::arg("degrees"),
           "This node rotated about axis (through the parent's origin) by degrees, right-handed.")
      .def("scale", &scaled, py::arg("factor"), "This node scaled by a number or [sx, sy, sz] about the parent's origin.")
      .def("named", [](const PyNode& n, const std::string& name) {
        return withKey(n, "name", Value::makeString(name), /*check=*/false);
      }, py::arg("name"), "This node with a name.")
      .def("colored", [](const PyNode& n, py::handle rgb) {
        return withKey(n, "color", toJson(rgb, "color"));
      }, py::arg("rgb"), "This node with a colour (linear RGB, each in [0, 1]).")
      .def("to_json", [](const PyNode& n) { return json::write(jsonOf(*n.rep)); }, "The node as scene-file JSON.")
      .def("_blot_json", [](const PyNode& n) { return fromJson(jsonOf(*n.rep)); })
      .def("__or__", [](const PyNode& a, const PyNode& b) { return combine("union", a, b); })
      .def("__and__", [](const PyNode& a, const PyNode& b) { return combine("intersection", a, b); })
      .def("__sub__", [](const PyNode& a, const PyNode& b) { return combine("difference", a, b); })
      .def("__add__", [](const PyNode& a, const PyNode& b) { return combine("blend", a, b); })
      .def("__eq__", [](const PyNode& a, const PyNode& b) { return sameNode(*a.rep, *b.rep); })
      .def("__repr__", [](const PyNode& n) {
        const Value* nm = key(n, "name");
        const Value* c = key(n, "children");
        return "<blot." + key(n, "type")->string + (nm ? " '" + nm->string + "'" : std::string()) +
               (c ? " with " + std::to_string(n.rep->count) + " children" : std::string()) + ">";
      });

  // Primitives: positional parameters first, then keywords (scene-file names).
  struct Prim {
    const char* type;
    std::vector<const char*> positional;
    const char* doc;
  };
  const Prim prims[] = {
      {"point", {"center", "radius"}, "point(center=[0, 0, 0], radius=1, *, kernel='wyvill', name, color, transform): a sphere."},
      {"segment", {"a", "b", "radius"}, "segment(a, b, radius=1, *, kernel, name, color, transform): a capsule."},
      {"disc", {"disc_radius", "center", "normal", "radius"},
       "disc(disc_radius, center=[0, 0, 0], normal=[0, 0, 1], radius=1, ...): a rounded slab (coin)."},
      {"ring", {"ring_radius", "center", "normal", "radius"},
       "ring(ring_radius, center=[0, 0, 0], normal=[0, 0, 1], radius=1, ...): a torus."},
      {"polyline", {"points", "radius"}, "polyline(points, radius=1, *, radii, ...): a tube along [[x, y, z], ...]; radii=[r, ...] (one per point) tapers it."},
      {"inflation", {"curve", "width"},
       "inflation(curve, width=1, *, origin, x_axis, y_axis, grid, radius, ...): a blobby solid whose outline is "
       "the closed 2D curve [[[x, y], ...], ...] in the plane (origin, x_axis, y_axis)."},
      {"sweep", {"curve", "length"},
       "sweep(curve, length=1, *, caps='round', origin, x_axis, y_axis, grid, ...): the curve's region extruded "
       "along the plane's normal, centred on the plane."},
      {"revolution", {"curve"},
       "revolution(curve, *, origin, x_axis, y_axis, grid, ...): the curve's region revolved about the plane's "
       "y axis."},
      {"patch", {"control", "rows", "cols", "trim"},
       "patch(control, rows, cols, trim, *, span_u=1, span_v=1, thickness=0.05, radius, ...): the uniform bicubic "
       "B-spline surface of the rows x cols net [[x, y, z], ...] (row by row), trimmed to the closed contours "
       "[[[u, v], ...], ...], as a thin shell; fit_patch() makes one from 3D strokes."},
      {"relief", {"curve", "laplacian"},
       "relief(curve, laplacian=1, *, thickness=0.05, solid=0, soft_bumps, hard_bumps, feature_lines, refine, align, origin, x_axis, "
       "y_axis, grid, ...): the Poisson height field -Δφ = laplacian over the curve's region (holes allowed) as a "
       "thin shell; detail lists as in the scene format, e.g. hard_bumps=[{'curve': [[x, y], ...], 'q': 2}]."},
  };
  for (const Prim& p : prims) {
    const std::string type = p.type;
    const std::vector<const char*> names = p.positional;
    m.def(p.type, [type, names](py::args args, py::kwargs kw) {
      return makeNode(type, {}, bindPositional(type, names, args, kw));
    }, p.doc);
  }
  // Operators: children positional (nodes, or lists of nodes), parameters as keywords.
  for (const char* t : {"blend", "union", "intersection", "difference", "ricci", "bounded_blend"}) {
    const std::string type = t;
    m.def(t, [type](py::args args, py::kwargs kw) { return makeNode(type, nodesOf(args, type), kw); },
          (type + "(*children, **keys): the " + type +
           " operator (ricci: n=2; bounded_blend: angle=25). Keys: name, color, transform.")
              .c_str());
  }
  // Warps: one child, then parameters.
  struct Warp {
    const char* type;
    std::vector<const char*> positional;
    const char* doc;
  };
  const Warp warps[] = {
      {"twist", {"rate", "axis"}, "twist(child, rate, axis=[0, 0, 1], ...): rotates cross-sections by rate radians per unit."},
      {"taper", {"rate", "axis"}, "taper(child, rate, axis=[0, 0, 1], ...): scales cross-sections by 1 / (1 + rate h)."},
      {"mirror", {"normal", "point"},
       "mirror(child, normal=[1, 0, 0], point=[0, 0, 0], *, blend=1, ...): the child and its reflection in the plane "
       "(blend=1 blends them, 0 unites them): symmetric ears, wings, legs."},
      {"bend", {"rate", "axis", "direction", "range"},
       "bend(child, rate, axis=[0, 1, 0], direction=[0, 0, 1], range=[-1, 1], ...): Barr's bend."},
  };
  for (const Warp& w : warps) {
    const std::string type = w.type;
    const std::vector<const char*> names = w.positional;
    m.def(w.type, [type, names](const PyNode& child, py::args args, py::kwargs kw) {
      return makeNode(type, {child}, bindPositional(type, names, args, kw));
    }, py::arg("child"), w.doc);
  }
  m.def("transform", [](const PyNode& child, py::handle translate, py::handle rotate, py::handle scale, py::kwargs kw) {
    py::dict t;
    if (!translate.is_none()) t["translate"] = translate;
    if (!rotate.is_none()) {
      // (axis, degrees) or {"axis": ..., "angle": ...}
      if (py::isinstance<py::dict>(rotate)) {
        t["rotate"] = rotate;
      } else {
        py::sequence r = py::reinterpret_borrow<py::sequence>(rotate);
        if (r.size() != 2) throw py::value_error("transform: rotate must be (axis, degrees)");
        py::dict rd;
        rd["axis"] = r[0];
        rd["angle"] = r[1];
        t["rotate"] = rd;
      }
    }
    if (!scale.is_none()) t["scale"] = scale;
    py::dict params = kw;
    if (py::len(t) > 0) params["transform"] = t;
    return makeNode("transform", {child}, params);
  }, py::arg("child"), py::arg("translate") = py::none(), py::arg("rotate") = py::none(), py::arg("scale") = py::none(),
     "transform(child, translate=None, rotate=(axis, degrees), scale=None, *, name): a transform node (a group "
     "placement).");

  py::class_<blobtree::Camera>(m, "Camera", "The view: eye, target, up, projection, fov (degrees), height (orthographic).")
      .def(py::init([](py::handle eye, py::handle target, py::handle up, const std::string& projection, double fov,
                       double height) {
             Value v = Value::makeObject();
             v.set("eye", toJson(eye, "eye"));
             v.set("target", toJson(target, "target"));
             v.set("up", toJson(up, "up"));
             v.set("projection", Value::makeString(projection));
             v.set("fov", Value::makeNumber(fov));
             v.set("height", Value::makeNumber(height));
             return blobtree::readCamera(json::Reader("Camera"), v);
           }),
           py::arg("eye") = std::vector<double>{0, 0, 6}, py::arg("target") = std::vector<double>{0, 0, 0},
           py::arg("up") = std::vector<double>{0, 1, 0}, py::arg("projection") = "perspective", py::arg("fov") = 35.0,
           py::arg("height") = 4.0)
      .def_property_readonly("eye", [](const blobtree::Camera& c) { return std::vector<double>{c.eye.x, c.eye.y, c.eye.z}; })
      .def_property_readonly("target", [](const blobtree::Camera& c) {
        return std::vector<double>{c.target.x, c.target.y, c.target.z};
      })
      .def_property_readonly("fov", [](const blobtree::Camera& c) { return c.fov; })
      .def("_blot_json", [](const blobtree::Camera& c) {
        blobtree::Scene s;
        s.camera = c;
        return fromJson(*blobtree::sceneToJson(s).find("camera"));
      });

  py::class_<PyMesh>(m, "Mesh", "A triangle mesh: vertices (N, 3), triangles (M, 3), normals and colours (N, 3).")
      .def_property_readonly("vertices", [](const PyMesh& x) { return table(worldPositions(x.mesh)); })
      .def_property_readonly("origin", [](const PyMesh& x) { return py::make_tuple(x.mesh.origin.x, x.mesh.origin.y, x.mesh.origin.z); })
      .def_property_readonly("offsets", [](const PyMesh& x) { return table(x.mesh.positions); })
      .def_property_readonly("normals", [](const PyMesh& x) { return table(x.mesh.normals); })
      .def_property_readonly("colors", [](const PyMesh& x) { return table(x.mesh.colors); })
      .def_property_readonly("triangles", [](const PyMesh& x) { return table(x.mesh.triangles); })
      .def("save", [](const PyMesh& x, const std::string& path) { polygonize::writeMesh(x.mesh, path); },
           py::arg("path"), "Writes .obj, .ply, .stl or .glb (by extension), atomically.")
      .def("__len__", [](const PyMesh& x) { return x.mesh.triangleCount(); });

  py::class_<PyScene>(m, "Scene", "A scene: a root node, a camera, a pen-and-ink style and lights.")
      .def(py::init([](std::optional<PyNode> root, py::handle camera, py::handle style, py::handle lights) {
             return makeScene(root, camera, style, lights);
           }),
           py::arg("root") = py::none(), py::arg("camera") = py::none(), py::arg("style") = py::none(),
           py::arg("lights") = py::none())
      .def_property_readonly("root", [](const PyScene& s) -> py::object {
        const Value doc = blobtree::sceneToJson(*s.scene);
        const Value* r = doc.find("root");
        return r && !r->isNull() ? py::cast(PyNode{repOf(*r)}) : py::object(py::none());
      })
      .def_property_readonly("camera", [](const PyScene& s) { return s.scene->camera; })
      .def_property_readonly("style", [](const PyScene& s) { return fromJson(s.scene->style); })
      .def_property_readonly("node_count", [](const PyScene& s) { return s.scene->tree.size(); })
      .def_property_readonly("bounds", [](const PyScene& s) -> py::object {
        const blobtree::Box3 b = s.scene->tree.worldBounds();
        if (s.scene->tree.empty() || b.isEmpty()) return py::none();
        return py::make_tuple(std::vector<double>{b.lo.x, b.lo.y, b.lo.z}, std::vector<double>{b.hi.x, b.hi.y, b.hi.z});
      }, "((xmin, ymin, zmin), (xmax, ymax, zmax)) outside which the field is 0, or None when empty.")
      .def("value", [](PyScene& s, py::handle p, bool exact) { return evaluate(s, p, exact, false).first; },
           py::arg("points"), py::arg("exact") = false,
           "Field values at points (N, 3): float precision through the compiled program, or double with exact=True.")
      .def("gradient", [](PyScene& s, py::handle p, bool exact) { return evaluate(s, p, exact, true).second; },
           py::arg("points"), py::arg("exact") = false, "Field gradients (N, 3) at points (N, 3) (they point inwards).")
      .def("evaluate", [](PyScene& s, py::handle p, bool exact) { return evaluate(s, p, exact, true); },
           py::arg("points"), py::arg("exact") = false, "(values, gradients) at points (N, 3).")
      .def("mesh", [](PyScene& s, int resolution) {
        polygonize::MeshOptions o;
        o.resolution = resolution;
        polygonize::checkResolution(resolution, "the mesh resolution");
        PyMesh out;
        py::gil_scoped_release release;
        out.mesh = polygonize::polygonize(s.scene->tree, o);
        return out;
      }, py::arg("resolution") = 128, "The marching-cubes mesh, with resolution cells along the longest side.")
      .def("render", [](PyScene& s, const std::string& path, int width, int height, bool exact, int resolution,
                        int supersample, bool transparent, std::optional<std::array<double, 3>> background) {
        if (withSuffix(path, ".png", ".png").empty()) throw Error("render: the output must be a .png file");
        polygonize::checkResolution(resolution, "the mesh resolution");
        render::RenderOptions o;
        o.width = width, o.height = height, o.exact = exact, o.meshResolution = resolution, o.supersample = supersample;
        o.transparent = transparent;
        if (background) {
          // As it shows in the image (sRGB-encoded), each in [0, 1].
          for (double c : *background)
            if (!(c >= 0 && c <= 1)) throw Error("render: background components must be between 0 and 1");
          o.backgroundTop = o.backgroundBottom = render::linearFromSrgb({(*background)[0], (*background)[1], (*background)[2]});
        }
        py::gil_scoped_release release;
        render::writePng(render::renderScene(*s.scene, o, nullptr, kWhere), path);
      }, py::arg("path"), py::arg("width") = 800, py::arg("height") = 600, py::arg("exact") = false,
         py::arg("resolution") = 192, py::arg("supersample") = 1, py::arg("transparent") = false,
         py::arg("background") = py::none(),
         "Ray-traces the scene from its camera into a PNG (transparent: RGBA with the model's coverage as alpha; "
         "background: a flat (r, g, b), each 0..1 as shown).")
      .def("ink", [](PyScene& s, const std::string& path, int width, int height, py::kwargs style) {
        const std::string kind = withSuffix(path, ".svg", ".png");
        if (kind.empty()) throw Error("ink: the output must be a .svg or .png file");
        npr::InkOptions o;
        npr::applyStyle(s.scene->style, o, "style");
        if (py::len(style) > 0) npr::applyStyle(toJson(style, "style"), o, "ink()");
        o.width = width, o.height = height;
        py::gil_scoped_release release;
        npr::InkDrawing d = npr::drawInk(*s.scene, o);
        if (kind == ".svg") blobtree::writeFileAtomic(path, npr::toSvg(d.strokes, d.width, d.height));
        else render::writePng(npr::rasterize(d.strokes, d.width, d.height), path);
        return d.strokes.size();
      }, py::arg("path"), py::arg("width") = 800, py::arg("height") = 600,
         "Draws the scene in pen and ink (.svg or .png); keywords are style keys (docs/scene-format.md) over the "
         "scene's style. Returns the number of strokes.")
      .def("save", [](const PyScene& s, const std::string& path) { blobtree::saveScene(*s.scene, path); },
           py::arg("path"), "Writes the scene file atomically.")
      .def("to_json", [](const PyScene& s) { return blobtree::writeScene(*s.scene); })
      .def("__eq__", [](const PyScene& a, const PyScene& b) { return *a.scene == *b.scene; })
      .def("__repr__", [](const PyScene& s) { return "<blot.Scene with " + std::to_string(s.scene->tree.size()) + " nodes>"; });

  m.def("fit_patch", [](py::sequence strokes, double thickness, double radius, double tolerance, double buffer) {
    std::vector<std::vector<Vec3>> pts;
    for (py::handle st : strokes) {
      std::vector<Vec3>& line = pts.emplace_back();
      for (py::handle q : py::reinterpret_borrow<py::sequence>(st)) {
        const auto c = q.cast<std::vector<double>>();
        if (c.size() != 3) throw Error("fit_patch: every stroke point must be [x, y, z]");
        line.push_back({c[0], c[1], c[2]});
      }
    }
    if (!(thickness > 0 && radius > 0)) throw Error("fit_patch: thickness and radius must be positive");
    sketch::PatchFitOptions o = sketch::shellFitOptions(thickness, radius, buffer);
    o.tolerance = tolerance;
    std::string why;
    const auto fit = sketch::fitPatch(pts, o, &why);
    if (!fit) throw Error("fit_patch: " + why);
    blobtree::Node n = sketch::patchNode(*fit, thickness, radius);
    blobtree::Scene one;
    n.id = 1;
    one.tree.put(n);
    one.tree.setRoot(1);
    one.tree.relink();
    Value json = *blobtree::sceneToJson(one).find("root");
    json.object.erase(std::remove_if(json.object.begin(), json.object.end(), [](const auto& kv) { return kv.first == "id"; }),
                      json.object.end());
    return PyNode{repOf(json)};
  }, py::arg("strokes"), py::kw_only(), py::arg("thickness") = 0.05, py::arg("radius") = 0.1, py::arg("tolerance") = 0.0,
        py::arg("buffer") = 0.0,
        "A patch node fitted to 3D strokes [[[x, y, z], ...], ...] (seed 001): a bicubic B-spline surface by least "
        "squares with parameter correction, refined until every sample is within tolerance (0: 0.5 % of the "
        "strokes' size), trimmed to the strokes' hull grown by buffer. Raises blot.Error for strokes with no "
        "surface (one stroke, strokes along a line).");
  m.def("strokes3d", [](const std::string& path, const std::string& fit, double minVotes) {
    if (fit != "tubes" && fit != "patches") throw Error("strokes3d: fit must be 'tubes' or 'patches', not '" + fit + "'");
    sketch::GroupingOptions go;
    go.minVotes = minVotes;
    go.fit = fit == "patches" ? sketch::StrokeFit::Patches : sketch::StrokeFit::Tubes;
    return sceneOf(sketch::strokesScene(sketch::loadStrokes3D(path), nullptr, go).scene);
  }, py::arg("path"), py::arg("fit") = "tubes", py::arg("min_votes") = 0.2,
        "The scene of a 3D stroke file (docs/strokes3d-format.md), as blot strokes3d makes it: groups of tubes, or "
        "with fit='patches' a fitted surface patch per group of two or more strokes.");
  m.def("sketch", [](const std::string& path, const std::string& base, int grid) {
    if (grid < 16 || grid > 1024) throw Error("sketch: grid must be between 16 and 1024 template nodes (got " + std::to_string(grid) + ")");
    blobtree::Scene scene;
    if (!base.empty()) scene = blobtree::loadScene(base);
    sketch::SketchOptions o;
    o.grid = grid;
    sketch::playStrokes(sketch::loadStrokeFile(path), scene, o);
    return sceneOf(std::move(scene));
  }, py::arg("path"), py::arg("base") = "", py::arg("grid") = 128,
        "The scene a stroke file (docs/stroke-format.md) makes, as blot sketch plays it: shapes, reliefs and their "
        "details, boundaries of open strokes, boundary selections and align curves, patch strokes; onto the scene "
        "file `base` if given.");
  m.def("load", [](const std::string& path) { return sceneOf(blobtree::loadScene(path)); }, py::arg("path"),
        "Loads a scene file (.json).");
  m.def("loads", [](const std::string& text) { return sceneOf(blobtree::parseScene(text, "<string>")); },
        py::arg("text"), "Parses scene-file text.");
}

}  // namespace blot::python
