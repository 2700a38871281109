#include "blot/sketch/stroke_file.h"

#include <cmath>

#include "blot/blobtree/json_reader.h"
#include "blot/blobtree/scene.h"

namespace blot::sketch {

namespace {

using json::Reader;
using json::Type;
using json::Value;

constexpr struct {
  Action action;
  const char* name;
} kActions[] = {{Action::Inflate, "inflate"}, {Action::Sweep, "sweep"},
                {Action::Revolve, "revolve"}, {Action::Blend, "blend"},
                {Action::Cut, "cut"},         {Action::Contour, "contour"},
                {Action::ReliefBoundary, "relief-boundary"}, {Action::SoftBump, "soft-bump"},
                {Action::HardBump, "hard-bump"}, {Action::FeatureLine, "feature-line"},
                {Action::Refine, "refine"}, {Action::SelectBoundary, "select-boundary"},
                {Action::Align, "align"}, {Action::Oversketch, "oversketch"}, {Action::Surface, "surface"}, {Action::Axis, "axis"}, {Action::Erase, "erase"},
                {Action::PatchStroke, "patch-stroke"}};

constexpr struct {
  Brush brush;
  const char* name;
} kBrushes[] = {{Brush::Tube, "tube"}, {Brush::Groove, "groove"}, {Brush::Beads, "beads"}, {Brush::Ribbon, "ribbon"}};

// The relief strokes' number options: key, the action it belongs to, its range, the member.
struct ReliefKey {
  const char* key;
  Action action;
  double lo, hi;
  bool loOpen;
  std::optional<double> SketchStroke::*member;
};
const ReliefKey kReliefKeys[] = {
    {"laplacian", Action::ReliefBoundary, -100, 100, false, &SketchStroke::laplacian},
    {"thickness", Action::ReliefBoundary, 0, 1, true, &SketchStroke::thickness},
    {"f", Action::SoftBump, -100, 100, false, &SketchStroke::f},
    {"q", Action::HardBump, -100, 100, false, &SketchStroke::q},
    {"band", Action::HardBump, 0, 1, true, &SketchStroke::band},
    {"p", Action::FeatureLine, -100, 100, false, &SketchStroke::p},
    {"gamma", Action::FeatureLine, 0, 1, true, &SketchStroke::gamma},
};

constexpr struct {
  Placement place;
  const char* name;
} kPlacements[] = {{Placement::Auto, "auto"}, {Placement::Surface, "surface"},
                   {Placement::Middle, "middle"}, {Placement::Origin, "origin"}};

std::string actionList() {
  std::string s;
  for (const auto& a : kActions) s += std::string(s.empty() ? "" : ", ") + "\"" + a.name + "\"";
  return s;
}

double positive(const Reader& r, const Value& v, const std::string& what, double max) {
  double x = r.number(v, what);
  if (!(x > 0 && x <= max)) r.fail(v, what + " must be in (0, " + json::formatNumber(max) + "]");
  return x;
}

Vec2 point2(const Reader& r, const Value& v, const std::string& what) {
  if (v.type != Type::Array || v.array.size() != 2) r.fail(v, what + " must be a window point [x, y]");
  return {r.number(v.array[0], what + "[0]"), r.number(v.array[1], what + "[1]")};
}

SketchStroke readStroke(const Reader& r, const Value& v, std::size_t index) {
  const std::string what = "stroke " + std::to_string(index);
  r.expectType(v, Type::Object, what);
  r.onlyKeys(v, {"points", "action", "primitive", "width", "length", "caps", "radius", "axis", "color", "name",
                 "place", "depth", "cut_depth", "camera", "laplacian", "thickness", "f", "q", "band", "p", "gamma", "board", "mirror",
                 "brush"},
             what);
  SketchStroke s;
  s.where = FileLoc{r.file(), v.line, v.column};
  // Points: [x, y] or [x, y, t_ms] in window pixels.
  const Value& pts = r.require(v, "points", what);
  r.expectType(pts, Type::Array, what + ".points");
  if (pts.array.size() > kMaxStrokeSamples)
    r.fail(pts, what + " has " + std::to_string(pts.array.size()) + " samples; at most " +
                    std::to_string(kMaxStrokeSamples) + " are accepted");
  for (std::size_t i = 0; i < pts.array.size(); ++i) {
    const Value& p = pts.array[i];
    const std::string wp = what + ".points[" + std::to_string(i) + "]";
    if (p.type != Type::Array || p.array.size() < 2 || p.array.size() > 4)
      r.fail(p, wp + " must be [x, y], [x, y, t_ms] or [x, y, t_ms, pressure]");
    StrokeSample q{r.number(p.array[0], wp + "[0]"), r.number(p.array[1], wp + "[1]"),
                   p.array.size() >= 3 ? r.number(p.array[2], wp + "[2]") : 0.0, -1};
    if (p.array.size() == 4) {
      q.pressure = r.number(p.array[3], wp + "[3]");
      if (!(q.pressure >= 0 && q.pressure <= 1)) r.fail(p.array[3], wp + "[3], the pressure, must be in [0, 1]");
    }
    s.points.push_back(q);
  }
  auto action = [&](const Value& a, const std::string& key) {
    auto x = actionFromName(r.str(a, what + "." + key));
    if (!x) r.fail(a, what + "." + key + " must be one of " + actionList());
    return *x;
  };
  s.action = action(r.require(v, "action", what), "action");
  if (const Value* x = v.find("primitive")) {
    s.primitive = action(*x, "primitive");
    if (s.primitive != Action::Inflate && s.primitive != Action::Sweep && s.primitive != Action::Revolve)
      r.fail(*x, what + ".primitive must be \"inflate\", \"sweep\" or \"revolve\"");
    if (s.action != Action::Blend) r.fail(*x, what + ".primitive applies to the \"blend\" action only");
  }
  for (const ReliefKey& k : kReliefKeys)
    if (const Value* x = v.find(k.key)) {
      if (s.action != k.action)
        r.fail(*x, what + "." + k.key + " applies to the \"" + std::string(actionName(k.action)) + "\" action only");
      const double val = r.number(*x, what + "." + k.key);
      if (!((k.loOpen ? val > k.lo : val >= k.lo) && val <= k.hi))
        r.fail(*x, what + "." + k.key + " must be in " + (k.loOpen ? "(" : "[") + json::formatNumber(k.lo) + ", " +
                       json::formatNumber(k.hi) + "]");
      s.*k.member = val;
    }
  if (const Value* x = v.find("width")) s.width = positive(r, *x, what + ".width", 100);
  if (const Value* x = v.find("length")) s.length = positive(r, *x, what + ".length", 1e6);
  if (const Value* x = v.find("radius")) s.radius = positive(r, *x, what + ".radius", 1e6);
  if (const Value* x = v.find("brush")) {
    if (s.action != Action::Surface) r.fail(*x, what + ".brush applies to the \"surface\" action only");
    s.brush = brushFromName(r.str(*x, what + ".brush"));
    if (!s.brush) r.fail(*x, what + ".brush must be \"tube\", \"groove\", \"beads\" or \"ribbon\"");
  }
  if (const Value* x = v.find("caps")) {
    auto c = blobtree::capsFromName(r.str(*x, what + ".caps"));
    if (!c) r.fail(*x, what + ".caps must be \"round\" or \"sharp\"");
    s.caps = *c;
  }
  if (const Value* x = v.find("axis")) {
    if (x->type != Type::Array || x->array.size() != 2)
      r.fail(*x, what + ".axis must be two window points [[x0, y0], [x1, y1]]");
    Vec2 a = point2(r, x->array[0], what + ".axis[0]"), b = point2(r, x->array[1], what + ".axis[1]");
    if (blobtree::length(b - a) < 1) r.fail(*x, what + ".axis needs two points at least 1 px apart");
    s.axis = {a, b};
  }
  if (const Value* x = v.find("color")) {
    Vec3 c = r.vec3(*x, what + ".color");
    for (int i = 0; i < 3; ++i)
      if (!(c[i] >= 0 && c[i] <= 1)) r.fail(*x, what + ".color components must be in [0, 1]");
    s.color = c;
  }
  if (const Value* x = v.find("name")) s.name = r.str(*x, what + ".name");
  if (const Value* x = v.find("place")) {
    auto p = placementFromName(r.str(*x, what + ".place"));
    if (!p) r.fail(*x, what + ".place must be \"auto\", \"surface\", \"middle\" or \"origin\"");
    s.place = *p;
  }
  if (const Value* x = v.find("cut_depth")) {
    if (s.action != Action::Cut) r.fail(*x, what + ".cut_depth applies to the \"cut\" action only");
    s.cutDepth = positive(r, *x, what + ".cut_depth", 1e6);
  }
  if (const Value* x = v.find("depth")) {
    s.depth = r.number(*x, what + ".depth");
    if (std::abs(*s.depth) > 1e6) r.fail(*x, what + ".depth must be within [-1e6, 1e6]");
    if (v.find("place")) r.fail(*x, what + " has both \"place\" and \"depth\"; give one");
  }
  if (const Value* x = v.find("camera")) s.camera = blobtree::readCamera(r, *x);
  // A plane {"point", "normal"}: a drawing board, or a mirror plane.
  auto plane = [&](const Value& x, const std::string& key) {
    const std::string w = what + "." + key;
    r.expectType(x, Type::Object, w);
    r.onlyKeys(x, {"point", "normal"}, w);
    DrawingBoard b;
    b.point = r.vec3(r.require(x, "point", w), w + ".point");
    b.normal = r.vec3(r.require(x, "normal", w), w + ".normal");
    for (int i = 0; i < 3; ++i)
      if (!(std::abs(b.point[i]) <= 1e6)) r.fail(x, w + ".point must be within 1e6");
    if (!(blobtree::length(b.normal) > 1e-9)) r.fail(x, w + ".normal must be non-zero");
    b.normal = blobtree::normalize(b.normal);
    return b;
  };
  if (const Value* x = v.find("board")) {
    if (!takesBoard(s.action))
      r.fail(*x, what + ".board applies to the inflate, sweep, revolve, blend, cut, relief-boundary and patch-stroke "
                        "actions only");
    s.board = plane(*x, "board");
  }
  if (const Value* x = v.find("mirror")) {
    if (!takesBoard(s.action) || s.action == Action::PatchStroke)
      r.fail(*x, what + ".mirror applies to the inflate, sweep, revolve, blend, cut and relief-boundary actions only");
    s.mirror = plane(*x, "mirror");
  }
  return s;
}

}  // namespace

std::string_view actionName(Action a) {
  for (const auto& e : kActions)
    if (e.action == a) return e.name;
  return "unknown";
}

std::string_view brushName(Brush b) {
  for (const auto& e : kBrushes)
    if (e.brush == b) return e.name;
  return "unknown";
}

std::optional<Brush> brushFromName(std::string_view name) {
  for (const auto& e : kBrushes)
    if (name == e.name) return e.brush;
  return std::nullopt;
}

std::optional<Action> actionFromName(std::string_view name) {
  for (const auto& e : kActions)
    if (name == e.name) return e.action;
  return std::nullopt;
}

std::string_view placementName(Placement p) {
  for (const auto& e : kPlacements)
    if (e.place == p) return e.name;
  return "unknown";
}

std::optional<Placement> placementFromName(std::string_view name) {
  for (const auto& e : kPlacements)
    if (name == e.name) return e.place;
  return std::nullopt;
}

View readView(const Reader& r, const Value& view) {
  r.expectType(view, Type::Object, "view");
  r.onlyKeys(view, {"width", "height", "camera"}, "view");
  auto dim = [&](const char* key) {
    const Value& x = r.require(view, key, "view");
    double d = r.number(x, std::string("view.") + key);
    if (!(d >= 16 && d <= 16384 && d == std::floor(d)))
      r.fail(x, std::string("view.") + key + " must be a whole number of pixels in [16, 16384]");
    return int(d);
  };
  View out;
  out.width = dim("width");
  out.height = dim("height");
  if (const Value* c = view.find("camera")) out.camera = blobtree::readCamera(r, *c);
  return out;
}

StrokeFile parseStrokeFile(std::string_view text, const std::string& file) {
  Value doc = json::parse(text, file);
  Reader r(file);
  r.expectType(doc, Type::Object, "the stroke file");
  // The format first: a scene file given by mistake gets the hint, not an unknown key.
  const Value& fmt = r.require(doc, "format", "the stroke file");
  if (r.str(fmt, "format") != "blot-strokes")
    r.fail(fmt, "format must be \"blot-strokes\" (is this a scene file? use it with --base)");
  r.onlyKeys(doc, {"format", "version", "view", "strokes"}, "the stroke file");
  const Value& ver = r.require(doc, "version", "the stroke file");
  if (r.number(ver, "version") != kStrokeFileVersion)
    r.fail(ver, "version " + json::formatNumber(ver.number) + " is not supported (this is version " +
                    std::to_string(kStrokeFileVersion) + ")");
  StrokeFile f;
  f.view = readView(r, r.require(doc, "view", "the stroke file"));
  const Value& strokes = r.require(doc, "strokes", "the stroke file");
  r.expectType(strokes, Type::Array, "strokes");
  for (std::size_t i = 0; i < strokes.array.size(); ++i) f.strokes.push_back(readStroke(r, strokes.array[i], i));
  return f;
}

StrokeFile loadStrokeFile(const std::string& path) {
  return parseStrokeFile(blobtree::readTextFile(path, kMaxStrokeFileBytes), path);
}

std::string writeStrokeFile(const StrokeFile& f) {
  Value doc = Value::makeObject();
  doc.set("format", Value::makeString("blot-strokes"));
  doc.set("version", Value::makeNumber(kStrokeFileVersion));
  auto cameraJson = [](const blobtree::Camera& c) {
    blobtree::Scene cam;
    cam.camera = c;
    return *blobtree::sceneToJson(cam).find("camera");
  };
  Value view = Value::makeObject();
  view.set("width", Value::makeNumber(f.view.width));
  view.set("height", Value::makeNumber(f.view.height));
  view.set("camera", cameraJson(f.view.camera));
  doc.set("view", std::move(view));
  Value strokes = Value::makeArray();
  auto vec = [](std::initializer_list<double> xs) {
    Value a = Value::makeArray();
    for (double x : xs) a.push(Value::makeNumber(x));
    return a;
  };
  for (const SketchStroke& s : f.strokes) {
    Value o = Value::makeObject();
    Value pts = Value::makeArray();
    for (const auto& p : s.points) pts.push(p.pressure >= 0 ? vec({p.x, p.y, p.t_ms, p.pressure}) : vec({p.x, p.y, p.t_ms}));
    o.set("points", std::move(pts));
    o.set("action", Value::makeString(std::string(actionName(s.action))));
    if (s.action == Action::Blend) o.set("primitive", Value::makeString(std::string(actionName(s.primitive))));
    if (s.width) o.set("width", Value::makeNumber(*s.width));
    if (s.length) o.set("length", Value::makeNumber(*s.length));
    if (s.caps) o.set("caps", Value::makeString(std::string(blobtree::capsName(*s.caps))));
    if (s.radius) o.set("radius", Value::makeNumber(*s.radius));
    if (s.brush) o.set("brush", Value::makeString(std::string(brushName(*s.brush))));
    if (s.axis) {
      Value a = Value::makeArray();
      a.push(vec({s.axis->first.x, s.axis->first.y}));
      a.push(vec({s.axis->second.x, s.axis->second.y}));
      o.set("axis", std::move(a));
    }
    if (s.color) o.set("color", vec({s.color->x, s.color->y, s.color->z}));
    if (!s.name.empty()) o.set("name", Value::makeString(s.name));
    if (s.place != Placement::Auto && !s.depth) o.set("place", Value::makeString(std::string(placementName(s.place))));
    if (s.depth) o.set("depth", Value::makeNumber(*s.depth));
    if (s.cutDepth) o.set("cut_depth", Value::makeNumber(*s.cutDepth));
    if (s.camera) o.set("camera", cameraJson(*s.camera));
    for (const ReliefKey& k : kReliefKeys)
      if (s.*k.member) o.set(k.key, Value::makeNumber(*(s.*k.member)));
    for (const auto& [key, pl] : {std::pair{"board", &s.board}, std::pair{"mirror", &s.mirror}})
      if (*pl) {
        Value b = Value::makeObject();
        b.set("point", vec({(*pl)->point.x, (*pl)->point.y, (*pl)->point.z}));
        b.set("normal", vec({(*pl)->normal.x, (*pl)->normal.y, (*pl)->normal.z}));
        o.set(key, std::move(b));
      }
    strokes.push(std::move(o));
  }
  doc.set("strokes", std::move(strokes));
  return json::write(doc);
}

}  // namespace blot::sketch
