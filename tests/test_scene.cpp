// Scene files (blobtree/src/scene.cpp): the loader's error table (every kind of bad input
// throws blot::Error naming the problem at its line and column), load/save round trips, atomic
// saving, id assignment, and a fixed-seed mutation fuzz loop.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "blot/blobtree/error.h"
#include "error_helpers.h"
#include "test_files.h"
#include "blot/blobtree/json.h"
#include "blot/blobtree/node.h"
#include "blot/blobtree/scene.h"

using namespace blot::blobtree;
using blot::Error;
namespace fs = std::filesystem;

namespace {

using blot::test::listDir;
using blot::test::readFile;
using blot::test::TempDir;
using blot::test::writeFile;

// ---- helpers ---------------------------------------------------------------------------
using blot::test::errorOf;
using blot::test::mark;
using blot::test::Marked;

// parseScene(text) throws blot::Error at the '@' with a message containing every keyword.
void expectSceneError(const std::string& withMarker, std::vector<std::string> keywords) {
  Marked m = mark(withMarker);
  SCOPED_TRACE(m.text);
  auto e = errorOf([&] { parseScene(m.text, "bad.json"); });
  if (!e) return;
  for (const auto& k : keywords)
    EXPECT_NE(e->message().find(k), std::string::npos) << "\"" << k << "\" not in: " << e->what();
  EXPECT_EQ(e->location().file, "bad.json");
  EXPECT_EQ(e->location().line, m.line) << e->what();
  EXPECT_EQ(e->location().column, m.column) << e->what();
  std::string prefix = "bad.json:" + std::to_string(m.line) + ":" + std::to_string(m.column) + ": ";
  EXPECT_EQ(std::string(e->what()).rfind(prefix, 0), 0u) << e->what();
}

// The first line of every test scene; the node under test follows on the next lines.
const std::string K = "{\"format\": \"blot-scene\", \"version\": 1,\n";


const Node* byName(const Tree& t, const std::string& name) {
  for (NodeId id : t.subtree(t.root()))
    if (t.node(id).name == name) return &t.node(id);
  return nullptr;
}

std::string paramText(const ParamValue& v) {
  return std::visit(
      [](const auto& x) -> std::string {
        using V = std::decay_t<decltype(x)>;
        std::ostringstream os;
        os.precision(17);
        if constexpr (std::is_same_v<V, double>) os << x;
        else if constexpr (std::is_same_v<V, Vec3>) os << x.x << "," << x.y << "," << x.z;
        else if constexpr (std::is_same_v<V, std::vector<Vec3>>) os << x.size() << " points";
        else if constexpr (std::is_same_v<V, Kernel>) os << kernelName(x);
        else if constexpr (std::is_same_v<V, Caps>) os << capsName(x);
        else if constexpr (std::is_same_v<V, Contours>) os << x.size() << " contours";
        else if constexpr (std::is_same_v<V, std::vector<double>>) os << x.size() << " numbers";
        else if constexpr (std::is_same_v<V, ReliefFeatures>) os << x.size() << " features";
        else if constexpr (std::is_same_v<V, PointLists>) os << x.size() << " polylines";
        else os << x.first << ".." << x.second;
        return os.str();
      },
      v);
}

// Field-by-field comparison (for readable failures), then the full structural comparison.
void expectSameScene(const Scene& a, const Scene& b) {
  EXPECT_TRUE(a.camera == b.camera) << "camera differs";
  EXPECT_TRUE(a.style == b.style) << "style differs";
  EXPECT_TRUE(a.lights == b.lights) << "lights differ";
  EXPECT_EQ(a.tree.root(), b.tree.root());
  EXPECT_EQ(a.tree.size(), b.tree.size());
  for (NodeId id : a.tree.subtree(a.tree.root())) {
    const Node& x = a.tree.node(id);
    const Node* y = b.tree.find(id);
    ASSERT_NE(y, nullptr) << "node id " << id << " is missing after the round trip";
    SCOPED_TRACE("node id " + std::to_string(id) + " (" + x.name + ")");
    EXPECT_EQ(x.type, y->type);
    EXPECT_EQ(x.name, y->name);
    EXPECT_EQ(x.color, y->color);
    EXPECT_EQ(x.transform.has_value(), y->transform.has_value());
    if (x.transform && y->transform) {
      EXPECT_TRUE(*x.transform == *y->transform) << "transform";
    }
    EXPECT_EQ(x.children, y->children);
    if (x.type != y->type) continue;
    for (const auto& p : paramSpecs(x.type))
      EXPECT_TRUE(getParam(x, p) == getParam(*y, p))
          << p.key << ": " << paramText(getParam(x, p)) << " vs " << paramText(getParam(*y, p));
  }
  EXPECT_TRUE(a == b);
}

// Save to a file, load it back, compare; also the text form is stable.
void expectRoundTrip(const Scene& s) {
  TempDir dir;
  std::string path = dir / "round.json";
  saveScene(s, path);
  Scene back = loadScene(path);
  back.tree.checkInvariants();
  expectSameScene(s, back);
  EXPECT_EQ(writeScene(back), writeScene(s));
  EXPECT_EQ(listDir(dir.path()), std::vector<std::string>{"round.json"});
}

std::vector<NodeType> allNodeTypes() {
  std::vector<NodeType> types;
  for (int t = 0; t < 256; ++t)
    if (nodeTypeName(NodeType(t)) != "unknown") types.push_back(NodeType(t));
  return types;
}

// A scene with every node type, every parameter away from its default, names (with quotes,
// escapes and non-ASCII), colours, transforms, an orthographic camera, style and lights.
Scene richScene() {
  Scene s;
  Tree& t = s.tree;
  auto add = [&](NodeType type, NodeId id, std::string name, std::vector<NodeId> children) -> Node& {
    Node n = makeNode(type);
    n.id = id;
    n.name = std::move(name);
    n.children = std::move(children);
    t.put(n);
    return t.mutableNode(id);
  };
  auto prim = [&](NodeType type, NodeId id, std::string name) -> Node& {
    Node& n = add(type, id, std::move(name), {});
    n.radius = 0.75 + 0.01 * double(id);
    n.kernel = Kernel::SoftObject;
    n.color = Color{0.1 * double(id % 10), 0.3, 1.0 / 3.0};
    return n;
  };
  Node& bend = add(NodeType::Bend, 1, "bend", {2});
  bend.axis = {1, 0, 0};
  bend.direction = {0, 1, 0};
  bend.rate = 0.5;
  bend.range_lo = -2, bend.range_hi = 2.5;
  Node& twist = add(NodeType::Twist, 2, "twist \"quoted\"", {3});
  twist.axis = {0, 1, 0};
  twist.rate = 0.3;
  Node& taper = add(NodeType::Taper, 3, "taper\tescaped\n", {4});
  taper.axis = {1, 0, 0};
  taper.rate = -0.2;
  Node& xf = add(NodeType::Transform, 4, "transform caf\xC3\xA9", {5});
  xf.transform = Transform{{0.1, 0.2, 0.3}, {1, 1, 0}, 33.3, {2, 2, 2}};
  add(NodeType::Blend, 5, "blend", {6, 9, 12, 15, 17, 20, 26});
  Node& mirror = add(NodeType::Mirror, 26, "mirror", {27});
  mirror.center = {0.2, 0, 0};
  mirror.normal = {1, 0.5, 0};
  mirror.mirror_blend = 0;
  prim(NodeType::Point, 27, "mirrored point").center = {0.8, 0.3, 0};
  Node& uni = add(NodeType::Union, 6, "union", {7, 8});
  uni.color = Color{0, 0, 1};
  Node& point = prim(NodeType::Point, 7, "point");
  point.center = {0.1, -0.2, 0.1 + 0.2};
  point.transform = Transform{{1, 0, 0}, {0, 0, 1}, -90, {1, 2, 3}};
  Node& seg = prim(NodeType::Segment, 8, "segment");
  seg.a = {-1, 0.5, 0};
  seg.b = {1, 0.25, 1e-3};
  add(NodeType::Intersection, 9, "intersection", {10, 11});
  Node& disc = prim(NodeType::Disc, 10, "disc");
  disc.center = {0, 0, 0.5};
  disc.normal = {0, 1, 1};
  disc.disc_radius = 0.3;
  Node& ring = prim(NodeType::Ring, 11, "ring");
  ring.center = {0.5, 0, 0};
  ring.normal = {1, 0, 0};
  ring.ring_radius = 0.7;
  ring.transform = Transform{};  // an identity transform that is present
  add(NodeType::Difference, 12, "difference", {13, 14});
  Node& poly = prim(NodeType::Polyline, 13, "polyline");
  poly.points = {{0, 0, 0}, {1, 1, 0}, {2, 0, 0.5}, {3, -1e-7, 123456.789}};
  poly.radii = {1.5, 0.25, 1e-3, 2};
  Node& p14 = prim(NodeType::Point, 14, "");
  p14.center = {1, 1, 1};
  Node& ricci = add(NodeType::Ricci, 15, "ricci", {16});
  ricci.n = 3.5;
  Node& p16 = prim(NodeType::Point, 16, "p16");
  p16.center = {-1, -1, -1};
  Node& bb = add(NodeType::BoundedBlend, 17, "bounded_blend", {18, 19});
  bb.angle = 30;
  Node& p18 = prim(NodeType::Point, 18, "p18");
  p18.center = {0, 2, 0};
  prim(NodeType::Point, 19, "p19").center = {0, 2.5, 0};
  // The sketch primitives: a square with a square hole (two contours), off-axis for the
  // revolution (a torus-like solid), in a tilted plane.
  add(NodeType::Union, 20, "sketches", {21, 22, 23, 24, 25});
  auto sketch = [&](NodeType type, NodeId id, const char* name) -> Node& {
    Node& n = prim(type, id, name);
    n.curve = {{{1, 0}, {2, 0}, {2, 1}, {1, 1}}, {{1.25, 0.25}, {1.25, 0.75}, {1.75, 0.75}, {1.75, 0.25}}};
    n.center = {0, 0, -1};
    n.plane_x = {1, 0, 1e-3};
    n.plane_y = {0, 1, 1};
    n.grid = 64;
    return n;
  };
  sketch(NodeType::Inflation, 21, "inflation").width = 0.5;
  Node& sweep = sketch(NodeType::Sweep, 22, "sweep");
  sweep.length = 2.5;
  sweep.caps = Caps::Sharp;
  sketch(NodeType::Revolution, 23, "revolution");
  Node& relief = sketch(NodeType::Relief, 24, "relief");
  relief.laplacian = -0.75;
  relief.thickness = 0.1;
  relief.relief_solid = 1;
  relief.soft_bumps = {{{{1.05, 0.05}, {1.2, 0.05}, {1.2, 0.2}}, 2.5, 0, {1, 0}}};
  relief.hard_bumps = {{{{1.77, 0.05}, {1.98, 0.05}, {1.98, 0.95}, {1.77, 0.95}}, -1.5, 0.05, {1, 0}}};
  relief.feature_lines = {{{{1.1, 0.9}, {1.5, 0.95}, {1.9, 0.9}}, 0.3, 0.1, {1, 0}}};
  relief.refine = {{{{0, 0}, {0.5, 0.25}, {3, 0.5}}, 0, 0, {0.6, 0.8}, {{-1, -1}, {4, -1}, {4, 4}}}};
  relief.align = {{{{0, 0}, {0.5, 0.1}}, 0, 0, {1, 0}, {}, {0.125, -0.25}}};
  // A patch: a 5 x 6 net over [0, 2.25] x [0, 1], a saddle, trimmed to a triangle.
  Node& patch = prim(NodeType::Patch, 25, "patch");
  patch.patch_rows = 5, patch.patch_cols = 6, patch.span_u = 0.75, patch.span_v = 0.5;
  for (int r = 0; r < 5; ++r)
    for (int c = 0; c < 6; ++c) patch.points.push_back({0.5 * c, 0.4 * r, 0.1 * (c - 2) * (r - 1.5)});
  patch.curve = {{{0.2, 0.1}, {1.3, 0.15}, {0.7, 0.45}}};
  patch.thickness = 0.04;
  patch.radius = 0.3;
  patch.strokes = {{{0.1, 0.2, 0}, {1, 0.3, 0.05}}, {{0.5, 0, 0}, {0.6, 0.9, 0.02}, {0.7, 1.0, 0}}};
  t.setRoot(1);
  t.relink();
  t.checkInvariants();
  s.camera.eye = {1, 2, 3};
  s.camera.target = {0.5, 0, 0};
  s.camera.up = {0, 0, 1};
  s.camera.projection = Camera::Projection::Orthographic;
  s.camera.fov = 50;
  s.camera.height = 7.25;
  s.style = blot::json::parse(R"({"pen": 0.35, "hatch": ["cross", 2], "nested": {"a": null}})", "s");
  s.lights = blot::json::parse(R"([{"direction": [1, 1, 1], "intensity": 0.8}])", "l");
  return s;
}

}  // namespace

// ---- the error table -------------------------------------------------------------------

TEST(SceneErrors, NotJsonAtAll) {
  expectSceneError("@this is not a scene", {"expected a value"});
  expectSceneError("@<scene><point/></scene>", {"expected a value"});
  expectSceneError("@", {"end of file"});
  expectSceneError("@[1, 2, 3]", {"scene file must be an object", "array"});
  expectSceneError(R"({"format": @"blot-strokes", "version": 1, "strokes": []})", {"blot-scene"});
  expectSceneError(R"({"format": "blot-scene", "version": @2, "root": {"type": "point"}})",
                   {"newer"});
  expectSceneError(R"({"format": "blot-scene", "version": @0.5, "root": {"type": "point"}})",
                   {"version must be 1"});
}

TEST(SceneErrors, TruncatedFile) {
  expectSceneError(K + " \"root\": {\"type\": \"point\", \"radius\": 1,@", {"unexpected end of file"});
  expectSceneError(K + " \"root\": {\"type\": \"point\", \"center\": [0, 0@", {"unexpected end of file"});
  // Every truncation of a real scene file fails with a located blot::Error.
  std::string text = readFile(fs::path(BLOT_SOURCE_DIR) / "scenes" / "sphere.json");
  ASSERT_GT(text.size(), 50u);
  ASSERT_NO_THROW(parseScene(text));
  std::size_t end = text.find_last_not_of(" \n\r\t");
  for (std::size_t n = 0; n <= end; ++n) {
    SCOPED_TRACE(n);
    auto e = errorOf([&] { parseScene(text.substr(0, n), "cut.json"); });
    if (!e) continue;
    EXPECT_GT(e->location().line, 0) << e->what();
    EXPECT_GT(e->location().column, 0) << e->what();
  }
}

TEST(SceneErrors, UnknownNodeType) {
  expectSceneError(K + " \"root\": {\"type\": @\"sphere\", \"radius\": 1}}",
                   {"unknown node type \"sphere\"", "point", "bounded_blend"});
  expectSceneError(K + " \"root\": {\"type\": \"blend\", \"children\": [\n   {\"type\": @\"Point\"}]}}",
                   {"unknown node type \"Point\""});
  expectSceneError(K + " \"root\": {\"type\": @3}}", {"type must be a string"});
}

TEST(SceneErrors, UnknownKey) {
  expectSceneError(K + " \"root\": {\"type\": \"point\", \"colour\": @[1, 0, 0]}}",
                   {"unknown key \"colour\"", "color"});
  expectSceneError(K + " \"root\": {\"type\": \"point\"}, \"rooot\": @{}}", {"unknown key \"rooot\""});
  expectSceneError(K + " \"camera\": {\"eye\": [0, 0, 6], \"fvo\": @30},\n \"root\": {\"type\": \"point\"}}",
                   {"unknown key \"fvo\"", "camera"});
  expectSceneError(K + " \"root\": {\"type\": \"point\", \"transform\": {\"rotation\": @{}}}}",
                   {"unknown key \"rotation\"", "transform"});
  // A primitive has no children; a point has no segment end points.
  expectSceneError(K + " \"root\": {\"type\": \"point\", \"children\": @[]}}", {"unknown key \"children\""});
  expectSceneError(K + " \"root\": {\"type\": \"point\", \"a\": @[0, 0, 0]}}", {"unknown key \"a\"", "point"});
}

TEST(SceneErrors, MissingKey) {
  expectSceneError(K + " \"root\": @{\"type\": \"segment\", \"a\": [0, 0, 0], \"radius\": 1}}",
                   {"missing the required key \"b\"", "segment"});
  expectSceneError("@" + K + " \"camera\": {\"fov\": 40}}", {"missing the required key \"root\""});
  expectSceneError("@{\"version\": 1, \"root\": {\"type\": \"point\"}}", {"\"format\""});
  expectSceneError("@{\"format\": \"blot-scene\", \"root\": {\"type\": \"point\"}}", {"\"version\""});
  expectSceneError(K + " \"root\": {\"type\": \"blend\", \"children\": [@{\"radius\": 1}]}}",
                   {"missing the required key \"type\""});
  expectSceneError(K + " \"root\": {\"type\": \"point\", \"transform\": {\"rotate\": @{\"axis\": [0, 0, 1]}}}}",
                   {"\"angle\""});
  expectSceneError(K + " \"root\": @{\"type\": \"disc\"}}", {"\"disc_radius\""});
  expectSceneError(K + " \"root\": @{\"type\": \"twist\", \"children\": [{\"type\": \"point\"}]}}",
                   {"\"rate\""});
}

TEST(SceneErrors, WrongType) {
  expectSceneError(K + " \"root\": {\"type\": \"point\", \"radius\": @\"1.5\"}}",
                   {"radius must be a number, not a string"});
  expectSceneError(K + " \"root\": {\"type\": \"point\", \"center\": @[0, 0]}}",
                   {"center must be an array of 3 numbers"});
  expectSceneError(K + " \"root\": {\"type\": \"point\", \"center\": @[0, 0, 0, 0]}}",
                   {"center must be an array of 3 numbers"});
  expectSceneError(K + " \"root\": {\"type\": \"point\", \"center\": [0, @null, 0]}}",
                   {"center[1] must be a number, not null"});
  expectSceneError(K + " \"root\": {\"type\": \"point\", \"name\": @5}}", {"name must be a string"});
  expectSceneError(K + " \"root\": {\"type\": \"point\", \"kernel\": @\"gauss\"}}", {"kernel"});
  expectSceneError(K + " \"root\": {\"type\": \"blend\", \"children\": @{}}}", {"children must be an array"});
  expectSceneError(K + " \"root\": @[{\"type\": \"point\"}]}", {"a node must be an object"});
  expectSceneError(K + " \"root\": {\"type\": \"polyline\", \"points\": [[0, 0, 0], @1]}}",
                   {"points[1]", "3 numbers"});
  // A tapered tube's radii: numbers, positive, one per point.
  expectSceneError(K + " \"root\": {\"type\": \"polyline\", \"points\": [[0, 0, 0], [1, 0, 0]], \"radii\": @0.5}}",
                   {"radii must be an array"});
  expectSceneError(K + " \"root\": {\"type\": \"polyline\", \"points\": [[0, 0, 0], [1, 0, 0]], \"radii\": [1, @\"2\"]}}",
                   {"radii[1] must be a number"});
  expectSceneError(K + " \"root\": {\"type\": \"polyline\", \"points\": [[0, 0, 0], [1, 0, 0]], \"radii\": [1, @0]}}",
                   {"radii[1] = 0 is out of range (0,"});
  expectSceneError(K + " \"root\": {\"type\": \"polyline\", \"points\": [[0, 0, 0], [1, 0, 0]], \"radii\": @[1, 2, 3]}}",
                   {"radii has 3 values for 2 points"});
  expectSceneError(K + " \"root\": {\"type\": \"bend\", \"rate\": 0.1, \"range\": @[1],\n"
                       "   \"children\": [{\"type\": \"point\"}]}}",
                   {"range must be an array of 2 numbers"});
  expectSceneError(K + " \"camera\": {\"projection\": @\"fisheye\"},\n \"root\": {\"type\": \"point\"}}",
                   {"perspective"});
  expectSceneError(K + " \"camera\": @[0, 0, 6],\n \"root\": {\"type\": \"point\"}}",
                   {"camera must be an object"});
  expectSceneError(K + " \"style\": @3,\n \"root\": {\"type\": \"point\"}}", {"style must be an object"});
  expectSceneError("{\"format\": \"blot-scene\", \"version\": @\"1\", \"root\": {\"type\": \"point\"}}",
                   {"version must be a number"});
}

TEST(SceneErrors, NonFiniteNumbers) {
  expectSceneError(K + " \"root\": {\"type\": \"point\", \"radius\": @NaN}}", {"NaN"});
  expectSceneError(K + " \"root\": {\"type\": \"point\", \"radius\": @Infinity}}", {"Infinity"});
  expectSceneError(K + " \"root\": {\"type\": \"point\", \"center\": [0, @-Infinity, 0]}}", {"Infinity"});
  expectSceneError(K + " \"root\": {\"type\": \"point\", \"center\": [0, @1e999, 0]}}", {"not finite"});
  expectSceneError(K + " \"camera\": {\"fov\": @-1e400},\n \"root\": {\"type\": \"point\"}}", {"not finite"});
}

TEST(SceneErrors, OutOfRangeValuesPointAtTheValue) {
  expectSceneError(K + " \"root\": {\"type\": \"point\", \"radius\": @-1}}", {"radius", "out of range"});
  expectSceneError(K + " \"root\": {\"type\": \"point\", \"name\": \"ball\",\n   \"radius\": @0}}",
                   {"radius", "out of range", "ball"});
  expectSceneError(K + " \"root\": {\"type\": \"blend\", \"children\": [\n"
                       "   {\"type\": \"point\"},\n   {\"type\": \"segment\", \"a\": [0, 0, 0], \"b\": [1, 0, 0], \"radius\": @-0.5}]}}",
                   {"radius", "out of range"});
  expectSceneError(K + " \"root\": {\"type\": \"disc\", \"disc_radius\": @0}}", {"disc_radius"});
  expectSceneError(K + " \"root\": {\"type\": \"point\", \"color\": @[1.5, 0, 0]}}", {"color"});
  expectSceneError(K + " \"root\": {\"type\": \"point\", \"center\": @[2e6, 0, 0]}}", {"center"});
  expectSceneError(K + " \"root\": {\"type\": \"ricci\", \"n\": @0.5, \"children\": [{\"type\": \"point\"}]}}",
                   {"n = 0.5", "out of range"});
  expectSceneError(K + " \"root\": {\"type\": \"bounded_blend\", \"angle\": @90,\n"
                       "   \"children\": [{\"type\": \"point\"}]}}",
                   {"angle"});
  expectSceneError(K + " \"root\": {\"type\": \"ring\", \"ring_radius\": 1, \"normal\": @[0, 0, 0]}}",
                   {"normal must be non-zero"});
  expectSceneError(K + " \"root\": {\"type\": \"polyline\", \"points\": @[[0, 0, 0]]}}", {"at least 2 points"});
  expectSceneError(K + " \"root\": {\"type\": \"point\", \"transform\": @{\"scale\": 0}}}",
                   {"transform.scale"});
  expectSceneError(K + " \"root\": {\"type\": \"bend\", \"rate\": 0.1, \"range\": @[1, -1],\n"
                       "   \"children\": [{\"type\": \"point\"}]}}",
                   {"range"});
  expectSceneError(K + " \"camera\": {\"fov\": @180},\n \"root\": {\"type\": \"point\"}}", {"camera.fov"});
  expectSceneError(K + " \"camera\": {\"projection\": \"orthographic\", \"height\": @0},\n"
                       " \"root\": {\"type\": \"point\"}}",
                   {"camera.height"});
  expectSceneError(K + " \"camera\": @{\"eye\": [1, 1, 1], \"target\": [1, 1, 1]},\n \"root\": {\"type\": \"point\"}}",
                   {"differ"});
  // A rule about two parameters together is reported at the node.
  expectSceneError(K + " \"root\": @{\"type\": \"bend\", \"rate\": 3, \"range\": [-1, 1],\n"
                       "   \"children\": [{\"type\": \"point\"}]}}",
                   {"half a turn"});
}

TEST(SceneErrors, OperatorWithoutChildren) {
  expectSceneError(K + " \"root\": {\"type\": \"blend\", \"children\": @[]}}", {"at least one child"});
  expectSceneError(K + " \"root\": {\"type\": \"union\", \"children\": [\n   {\"type\": \"difference\", \"children\": @[]}]}}",
                   {"difference", "at least one child"});
  expectSceneError(K + " \"root\": @{\"type\": \"intersection\"}}", {"\"children\""});
}

TEST(SceneErrors, WarpWithTwoChildren) {
  expectSceneError(K + " \"root\": {\"type\": \"twist\", \"rate\": 1,\n"
                       "   \"children\": @[{\"type\": \"point\"}, {\"type\": \"point\"}]}}",
                   {"exactly one child", "got 2"});
  expectSceneError(K + " \"root\": {\"type\": \"transform\", \"children\": @[]}}", {"child"});
}

TEST(SceneErrors, DuplicateIds) {
  expectSceneError(K + " \"root\": {\"type\": \"blend\", \"children\": [\n"
                       "   {\"type\": \"point\", \"id\": 4},\n   {\"type\": \"point\", \"id\": @4}]}}",
                   {"duplicate node id 4"});
  expectSceneError(K + " \"root\": {\"type\": \"blend\", \"id\": 9, \"children\": [\n"
                       "   {\"type\": \"twist\", \"rate\": 1, \"children\": [{\"type\": \"point\", \"id\": @9}]}]}}",
                   {"duplicate node id 9"});
  // Ids must be positive integers.
  for (const char* bad : {"0", "-3", "2.5", "\"4\"", "1e300", "true"}) {
    expectSceneError(K + " \"root\": {\"type\": \"point\", \"id\": @" + bad + "}}", {"id must be"});
  }
}

TEST(SceneErrors, TenThousandLevelsFailFast) {
  const std::string level = "{\"type\": \"blend\", \"children\": [";
  std::string text = K + "\"root\": ";
  for (int i = 0; i < 10000; ++i) text += level + "\n";
  text += "{\"type\": \"point\"}";
  for (int i = 0; i < 10000; ++i) text += "]}";
  text += "}";
  auto e = errorOf([&] { parseScene(text, "deep.json"); });
  ASSERT_TRUE(e);
  EXPECT_NE(e->message().find("nesting is deeper than"), std::string::npos) << e->what();
  // JSON level 1024 is the children array of the 512th node, on line 2 + 511.
  EXPECT_EQ(e->location().line, 2 + 511);
  EXPECT_EQ(e->location().column, int(level.size()));
}

TEST(SceneErrors, TreeDeeperThanTheLimit) {
  auto chain = [](int levels) {
    std::string s = K + "\"root\": ";
    for (int i = 1; i < levels; ++i) s += "{\"type\": \"union\", \"children\": [\n";
    s += "{\"type\": \"point\"}";
    for (int i = 1; i < levels; ++i) s += "]}";
    return s + "}";
  };
  Scene ok = parseScene(chain(Tree::kMaxDepth));
  EXPECT_EQ(ok.tree.depth(), Tree::kMaxDepth);
  EXPECT_EQ(ok.tree.size(), std::size_t(Tree::kMaxDepth));
  auto e = errorOf([&] { parseScene(chain(300), "deep.json"); });
  ASSERT_TRUE(e);
  EXPECT_NE(e->message().find("deeper than 256 levels"), std::string::npos) << e->what();
  EXPECT_EQ(e->location().line, 2 + Tree::kMaxDepth);  // the node at level 257
  EXPECT_EQ(e->location().column, 1);
}

TEST(SceneErrors, HundredMegabyteFileHitsTheSizeLimit) {
  TempDir dir;
  std::string path = dir / "huge.json";
  writeFile(path, K);
  fs::resize_file(path, 100u << 20);  // sparse: instant
  ASSERT_EQ(fs::file_size(path), 100u << 20);
  auto e = errorOf([&] { loadScene(path); });
  ASSERT_TRUE(e);
  EXPECT_NE(e->message().find("too large"), std::string::npos) << e->what();
  EXPECT_NE(e->message().find("64 MiB"), std::string::npos) << e->what();
  EXPECT_EQ(e->location().file, path);
  EXPECT_EQ(std::string(e->what()).rfind(path + ": ", 0), 0u) << e->what();
}

TEST(SceneErrors, MissingFileAndDirectory) {
  TempDir dir;
  std::string missing = dir / "no-such-scene.json";
  auto e = errorOf([&] { loadScene(missing); });
  ASSERT_TRUE(e);
  EXPECT_NE(e->message().find("no such file"), std::string::npos) << e->what();
  EXPECT_EQ(e->location().file, missing);
  EXPECT_EQ(std::string(e->what()).rfind(missing + ": ", 0), 0u) << e->what();

  auto d = errorOf([&] { loadScene(dir.path().string()); });
  ASSERT_TRUE(d);
  EXPECT_NE(d->message().find("directory"), std::string::npos) << d->what();
  EXPECT_EQ(d->location().file, dir.path().string());

  auto empty = errorOf([&] { loadScene(""); });
  ASSERT_TRUE(empty);
}

TEST(SceneErrors, FilesThatAreNotRegularFiles) {
  // Devices are no scene files: the message says what they are. (Pipes, such as the shell's
  // process substitution /dev/fd/N, are read as streams with the size limit: cli_test.sh.)
  for (const char* dev : {"/dev/null", "/dev/zero"}) {
    auto e = errorOf([&] { loadScene(dev); });
    ASSERT_TRUE(e);
    EXPECT_NE(e->message().find("is a character device, not a file"), std::string::npos) << e->what();
    EXPECT_EQ(e->location().file, dev);
  }
}

TEST(SceneErrors, LocationsUseTheFileName) {
  TempDir dir;
  std::string path = dir / "bad.json";
  writeFile(path, K + " \"root\": {\"type\": \"point\", \"radius\": \"x\"}}");
  auto e = errorOf([&] { loadScene(path); });
  ASSERT_TRUE(e);
  EXPECT_EQ(std::string(e->what()), path + ":2:38: radius must be a number, not a string");
}

// ---- round trips -----------------------------------------------------------------------

TEST(SceneRoundTrip, EveryBundledScene) {
  int scenes = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(BLOT_SOURCE_DIR) / "scenes")) {
    if (entry.path().extension() != ".json") continue;
    std::string text = readFile(entry.path());
    blot::json::Value doc = blot::json::parse(text, entry.path().string());
    const blot::json::Value* format = doc.find("format");
    if (!format || format->string != "blot-scene") continue;  // stroke files live here too
    SCOPED_TRACE(entry.path().string());
    ++scenes;
    Scene s = loadScene(entry.path().string());
    s.tree.checkInvariants();
    EXPECT_FALSE(s.tree.empty());
    expectRoundTrip(s);
  }
  EXPECT_GE(scenes, 1);
}

TEST(SceneRoundTrip, SphereSceneContents) {
  Scene s = loadScene(std::string(BLOT_SOURCE_DIR) + "/scenes/sphere.json");
  ASSERT_EQ(s.tree.size(), 1u);
  const Node& n = s.tree.node(s.tree.root());
  EXPECT_EQ(n.type, NodeType::Point);
  EXPECT_EQ(n.name, "ball");
  EXPECT_EQ(n.radius, 2.0);
  EXPECT_EQ(n.color, (Color{0.8, 0.3, 0.2}));
  EXPECT_EQ(s.camera.fov, 35);
}

TEST(SceneRoundTrip, EveryNodeTypeWithNonDefaultParameters) {
  Scene s = richScene();
  // The scene really covers every node type and moves every parameter off its default, so
  // the saver cannot get away with skipping one.
  std::set<NodeType> present;
  for (NodeId id : s.tree.subtree(s.tree.root())) {
    const Node& n = s.tree.node(id);
    present.insert(n.type);
    Node def = makeNode(n.type);
    for (const auto& p : paramSpecs(n.type))
      EXPECT_FALSE(getParam(n, p) == getParam(def, p)) << nodeTypeName(n.type) << "." << p.key << " is default";
  }
  for (NodeType t : allNodeTypes())
    EXPECT_TRUE(present.count(t)) << "add a " << nodeTypeName(t) << " node to richScene()";
  expectRoundTrip(s);
  // Through the text form as well, and the reloaded tree keeps its structure.
  Scene back = parseScene(writeScene(s), "text");
  expectSameScene(s, back);
  EXPECT_EQ(back.tree.parentOf(7), 6u);
  EXPECT_EQ(back.tree.depth(), s.tree.depth());
}

TEST(SceneRoundTrip, TransformsThatOnlyLookLikeIdentity) {
  // A rotation axis with angle 0, a uniform scale written as a vector, a transform with
  // nothing in it: each must come back exactly as it was loaded.
  Scene s = parseScene(K + R"( "root": {"type": "blend", "children": [
    {"type": "point", "name": "axis", "transform": {"rotate": {"axis": [1, 0, 0], "angle": 0}}},
    {"type": "point", "name": "uniform", "transform": {"scale": [2, 2, 2]}},
    {"type": "point", "name": "empty", "transform": {}},
    {"type": "point", "name": "none"}]}})");
  EXPECT_EQ(byName(s.tree, "axis")->transform->axis, (Vec3{1, 0, 0}));
  EXPECT_EQ(byName(s.tree, "uniform")->transform->scale, (Vec3{2, 2, 2}));
  EXPECT_TRUE(byName(s.tree, "empty")->transform.has_value());
  EXPECT_FALSE(byName(s.tree, "none")->transform.has_value());
  expectRoundTrip(s);
}

TEST(SceneRoundTrip, CameraAndDefaults) {
  Scene s = parseScene(K + R"( "camera": {"eye": [0.1, 0.2, 9], "projection": "orthographic", "height": 3},
   "root": {"type": "point"}})");
  EXPECT_EQ(s.camera.projection, Camera::Projection::Orthographic);
  EXPECT_EQ(s.camera.height, 3);
  EXPECT_EQ(s.camera.eye, (Vec3{0.1, 0.2, 9}));
  EXPECT_EQ(s.camera.fov, Camera{}.fov);
  EXPECT_TRUE(s.style.isNull());
  expectRoundTrip(s);
  Scene d = parseScene(K + R"( "root": {"type": "point"}})");
  EXPECT_TRUE(d.camera == Camera{});
  expectRoundTrip(d);
}

// ---- ids -------------------------------------------------------------------------------

TEST(SceneIds, ExplicitIdsKeptAndFreshIdsDoNotCollide) {
  Scene s = parseScene(K + R"( "root": {"type": "blend", "name": "r", "children": [
    {"type": "point", "name": "a"},
    {"type": "point", "name": "b", "id": 1},
    {"type": "point", "name": "c", "id": 7},
    {"type": "twist", "name": "w", "rate": 1, "children": [{"type": "point", "name": "d", "id": 2}]},
    {"type": "point", "name": "e"}]}})");
  s.tree.checkInvariants();
  EXPECT_EQ(byName(s.tree, "b")->id, 1u);
  EXPECT_EQ(byName(s.tree, "c")->id, 7u);
  EXPECT_EQ(byName(s.tree, "d")->id, 2u);
  std::set<NodeId> ids;
  NodeId maxId = 0;
  for (const char* n : {"r", "a", "b", "c", "w", "d", "e"}) {
    const Node* node = byName(s.tree, n);
    ASSERT_NE(node, nullptr) << n;
    EXPECT_NE(node->id, kNoNode) << n;
    EXPECT_TRUE(ids.insert(node->id).second) << n << " got the taken id " << node->id;
    maxId = std::max(maxId, node->id);
  }
  EXPECT_EQ(ids.size(), 7u);
  EXPECT_GT(s.tree.nextId(), maxId);
  // Saved ids are the loaded ids.
  Scene back = parseScene(writeScene(s));
  for (const char* n : {"r", "a", "b", "c", "w", "d", "e"})
    EXPECT_EQ(byName(back.tree, n)->id, byName(s.tree, n)->id) << n;
  expectRoundTrip(s);
}

TEST(SceneIds, LargeIdsSurviveTheRoundTrip) {
  // Ids are written as JSON numbers (doubles): every id the loader accepts, and every fresh
  // id allocated after it, must still be exact when written.
  Scene s = parseScene(K + R"( "root": {"type": "blend", "id": 4503599627370496, "children": [
    {"type": "point"}, {"type": "point"}]}})");
  EXPECT_EQ(s.tree.root(), 4503599627370496u);
  expectRoundTrip(s);
  // The largest exact id is accepted when no fresh id has to follow it...
  Scene top = parseScene(K + R"( "root": {"type": "blend", "id": 9007199254740992, "children": [
    {"type": "point", "id": 1}]}})");
  EXPECT_EQ(top.tree.root(), 9007199254740992u);
  expectRoundTrip(top);
  // ...but not when the fresh ids after it would not be exact.
  for (const char* big : {"9007199254740992", "9007199254740991"})
    expectSceneError(K + " \"root\": {\"type\": \"blend\", \"children\": [{\"type\": \"point\"}, {\"type\": \"point\"}],\n"
                         "   \"id\": @" + big + "}}",
                     {"leaves no room"});
  // 2^53 + 1 reads as 2^53 + 2 (the nearest double): beyond the range.
  expectSceneError(K + " \"root\": {\"type\": \"point\", \"id\": @9007199254740995}}", {"id must be"});
}

// ---- saving ----------------------------------------------------------------------------

TEST(SceneSave, AtomicAndLeavesNoTemporaryFiles) {
  TempDir dir;
  std::string path = dir / "scene.json";
  Scene a = richScene();
  saveScene(a, path);
  EXPECT_TRUE(loadScene(path) == a);
  EXPECT_EQ(listDir(dir.path()), std::vector<std::string>{"scene.json"});
  // Overwriting replaces the content completely.
  Scene b = parseScene(K + R"( "root": {"type": "point", "name": "small"}})");
  saveScene(b, path);
  EXPECT_TRUE(loadScene(path) == b);
  EXPECT_EQ(readFile(path), writeScene(b));
  EXPECT_EQ(listDir(dir.path()), std::vector<std::string>{"scene.json"});
}

TEST(SceneSave, IntoAMissingFolderThrowsAndCreatesNothing) {
  TempDir dir;
  std::string path = (dir.path() / "not-there" / "scene.json").string();
  auto e = errorOf([&] { saveScene(richScene(), path); });
  ASSERT_TRUE(e);
  EXPECT_EQ(e->location().file, path);
  EXPECT_FALSE(fs::exists(dir.path() / "not-there"));
  EXPECT_TRUE(listDir(dir.path()).empty());
}

TEST(SceneSave, OverADirectoryThrowsAndChangesNothing) {
  TempDir dir;
  fs::create_directory(dir.path() / "target.json");
  writeFile(dir.path() / "target.json" / "inside.txt", "keep me");
  auto e = errorOf([&] { saveScene(richScene(), dir / "target.json"); });
  ASSERT_TRUE(e);
  EXPECT_TRUE(fs::is_directory(dir.path() / "target.json"));
  EXPECT_EQ(readFile(dir.path() / "target.json" / "inside.txt"), "keep me");
  EXPECT_EQ(listDir(dir.path()), std::vector<std::string>{"target.json"});
}

TEST(SceneSave, FailedWriteLeavesTheExistingFileUnchanged) {
  // Provoke a write failure reliably (also as root): a file size limit of 1 KiB makes write()
  // fail with EFBIG part-way through the temporary file.
  TempDir dir;
  std::string path = dir / "scene.json";
  const std::string original = writeScene(parseScene(K + R"( "root": {"type": "point"}})"));
  ASSERT_LT(original.size(), 1024u);
  writeFile(path, original);
  Scene big = richScene();
  ASSERT_GT(writeScene(big).size(), 2048u);

  rlimit old{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old), 0);
  auto oldHandler = std::signal(SIGXFSZ, SIG_IGN);
  rlimit small = old;
  small.rlim_cur = 1024;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  std::optional<Error> e;
  try {
    saveScene(big, path);
  } catch (const Error& err) {
    e = err;
  } catch (...) {
  }
  ::setrlimit(RLIMIT_FSIZE, &old);
  std::signal(SIGXFSZ, oldHandler);

  ASSERT_TRUE(e) << "the save did not fail";
  EXPECT_NE(e->message().find("cannot write"), std::string::npos) << e->what();
  EXPECT_EQ(e->location().file, path);
  EXPECT_EQ(readFile(path), original);
  EXPECT_EQ(listDir(dir.path()), std::vector<std::string>{"scene.json"});
}

TEST(SceneSave, RelativePathInTheCurrentFolder) {
  TempDir dir;
  auto cwd = fs::current_path();
  fs::current_path(dir.path());
  Scene s = richScene();
  std::optional<Scene> back;
  try {
    saveScene(s, "relative.json");
    back = loadScene("relative.json");
  } catch (...) {
  }
  fs::current_path(cwd);
  ASSERT_TRUE(back);
  EXPECT_TRUE(*back == s);
  EXPECT_EQ(listDir(dir.path()), std::vector<std::string>{"relative.json"});
}

// ---- robustness ------------------------------------------------------------------------

TEST(SceneFuzz, MutatedScenesLoadOrThrowBlotError) {
  const std::string base = writeScene(richScene());
  ASSERT_NO_THROW(parseScene(base));
  std::mt19937 rng(12345u);
  const std::string alphabet = "{}[]\":,0123456789.-+eE tnfrua\\/@\n";
  auto pick = [&](std::size_t n) { return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng); };
  int loaded = 0, rejected = 0;
  for (int attempt = 0; attempt < 2000; ++attempt) {
    std::string text = base;
    int edits = 1 + int(pick(3));
    for (int k = 0; k < edits && !text.empty(); ++k) {
      std::size_t at = pick(text.size());
      char c = pick(2) ? alphabet[pick(alphabet.size())] : char(pick(256));
      switch (pick(3)) {
        case 0: text[at] = c; break;
        case 1: text.erase(at, 1); break;
        default: text.insert(at, 1, c); break;
      }
    }
    try {
      Scene s = parseScene(text, "fuzz.json");
      ++loaded;
      ASSERT_NO_THROW(s.tree.checkInvariants()) << text;
      Scene back = parseScene(writeScene(s), "saved.json");
      ASSERT_TRUE(back == s) << "round trip differs for:\n" << text;
    } catch (const Error& e) {
      ++rejected;
      EXPECT_FALSE(e.message().empty());
      EXPECT_EQ(e.location().file, "fuzz.json") << e.what();
    } catch (const std::exception& e) {
      FAIL() << "non-blot exception " << e.what() << " for:\n" << text;
    }
  }
  std::printf("%d mutated scenes loaded, %d rejected\n", loaded, rejected);
  // Both outcomes happen, so both paths were exercised.
  EXPECT_GT(loaded, 100);
  EXPECT_GT(rejected, 100);
}
