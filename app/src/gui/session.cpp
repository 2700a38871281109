#include "session.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "blot/blobtree/json_reader.h"
#include "blot/blobtree/scene.h"
#include "tree_panel.h"

namespace blot::app::gui {

using json::Reader;
using json::Type;
using json::Value;

namespace {

constexpr std::uintmax_t kMaxSessionBytes = 64ull << 20;

// The UI actions and the keys each one takes (besides "type", "action" and "t").
const std::vector<std::pair<std::string, std::set<std::string>>>& uiActions() {
  static const std::vector<std::pair<std::string, std::set<std::string>>> k = {
      {"undo", {}},
      {"redo", {}},
      {"new", {}},
      {"view", {"view"}},           // front, side, top, fit
      {"orbit", {"yaw", "pitch"}},  // radians
      {"zoom", {"factor"}},
      {"open", {"path"}},
      {"save", {"path"}},
      {"export-mesh", {"path"}},   // .obj, .ply, .stl, .glb
      {"export-image", {"path"}},  // .png
      {"export-image-transparent", {"path"}},  // .png with alpha: the background transparent
      {"export-ink", {"path"}},    // .svg or .png
      {"select", {"node"}},
      {"shading", {"mode"}},       // shaded | ink | exact
      {"board", {"board"}},        // the drawing board: view | front | side | top | off
      {"symmetry", {"mode"}},      // symmetric strokes (mirrored in x = 0): on | off
      {"brush", {"brush"}},        // the surface brush: tube | groove | beads | ribbon
      {"set-param", {"node", "key", "value"}},
      {"set-name", {"node", "value"}},
      {"set-color", {"node", "value"}},
      {"set-type", {"node", "value"}},  // an operator kind
      {"select-detail", {"node", "list", "index"}},  // a relief's detail: soft_bumps, hard_bumps, feature_lines, refine
      {"set-detail", {"node", "list", "index", "key", "value"}},  // key: f, q, p (its value) or band, gamma (its width)
      {"delete-detail", {"node", "list", "index"}},
      {"copy", {"node"}},        // Edit > Copy part
      {"paste", {"x", "y"}},     // Edit > Paste part: the copy's centre under this window point
      {"stroke-options", {"stroke"}},
      {"cancel-script", {}},  // stops the scene script that runs (its modal's Cancel, Escape)
  };
  return k;
}

std::string actionNames() {
  std::string s;
  for (const auto& [n, keys] : uiActions()) s += (s.empty() ? "\"" : ", \"") + n + "\"";
  return s;
}

Value num(double x) { return Value::makeNumber(x); }

double finite(const Reader& r, const Value& v, const std::string& what) {
  double x = r.number(v, what);
  if (!std::isfinite(x)) r.fail(v, what + " must be finite");
  return x;
}

sketch::SketchStroke readStroke(const Reader& r, const Value& s, const view::View& view, const std::string& what);

UiAction readUi(const Reader& r, const Value& e, const view::View& view, const std::string& what) {
  UiAction a;
  a.where = FileLoc{r.file(), e.line, e.column};
  const Value& act = r.require(e, "action", what);
  a.action = r.str(act, what + ".action");
  const std::set<std::string>* keys = nullptr;
  for (const auto& [n, k] : uiActions())
    if (n == a.action) keys = &k;
  if (!keys) r.fail(act, what + ".action must be one of " + actionNames());
  std::set<std::string> allowed = *keys;
  allowed.insert({"type", "action", "t"});
  r.onlyKeys(e, allowed, what + " (" + a.action + ")");
  for (const std::string& k : *keys) r.require(e, k.c_str(), what + " (" + a.action + ")");
  if (a.action == "view") {
    a.text = r.str(*e.find("view"), what + ".view");
    if (a.text != "front" && a.text != "side" && a.text != "top" && a.text != "fit")
      r.fail(*e.find("view"), what + ".view must be \"front\", \"side\", \"top\" or \"fit\"");
  } else if (a.action == "shading") {
    a.text = r.str(*e.find("mode"), what + ".mode");
    if (a.text != "shaded" && a.text != "ink" && a.text != "exact")
      r.fail(*e.find("mode"), what + ".mode must be \"shaded\", \"ink\" or \"exact\"");
  } else if (a.action == "brush") {
    a.text = r.str(*e.find("brush"), what + ".brush");
    if (!sketch::brushFromName(a.text)) r.fail(*e.find("brush"), what + ".brush must be \"tube\", \"groove\", \"beads\" or \"ribbon\"");
  } else if (a.action == "symmetry") {
    a.text = r.str(*e.find("mode"), what + ".mode");
    if (a.text != "on" && a.text != "off") r.fail(*e.find("mode"), what + ".mode must be \"on\" or \"off\"");
  } else if (a.action == "board") {
    a.text = r.str(*e.find("board"), what + ".board");
    if (a.text != "view" && a.text != "front" && a.text != "side" && a.text != "top" && a.text != "off")
      r.fail(*e.find("board"), what + ".board must be \"view\", \"front\", \"side\", \"top\" or \"off\"");
  } else if (a.action == "orbit") {
    a.a = finite(r, *e.find("yaw"), what + ".yaw"), a.b = finite(r, *e.find("pitch"), what + ".pitch");
  } else if (a.action == "paste") {
    a.a = finite(r, *e.find("x"), what + ".x"), a.b = finite(r, *e.find("y"), what + ".y");
  } else if (a.action == "zoom") {
    a.a = finite(r, *e.find("factor"), what + ".factor");
    if (!(a.a > 0 && a.a <= 1e3)) r.fail(*e.find("factor"), what + ".factor must be in (0, 1000]");
  } else if (a.action == "open" || a.action == "save" || a.action.starts_with("export-")) {
    a.text = r.str(*e.find("path"), what + ".path");
    if (a.text.empty()) r.fail(*e.find("path"), what + ".path must not be empty");
  }
  if (const Value* n = e.find("node")) {
    double id = r.number(*n, what + ".node");
    if (!(id >= 1 && id <= 9e15 && id == std::floor(id))) r.fail(*n, what + ".node must be a node id (a positive whole number)");
    a.node = blobtree::NodeId(id);
  }
  if (a.action.ends_with("-detail")) {
    a.detail.relief = a.node;
    a.detail.list = r.str(*e.find("list"), what + ".list");
    if (!blobtree::isReliefDetailList(a.detail.list))
      r.fail(*e.find("list"), what + ".list must be \"soft_bumps\", \"hard_bumps\", \"feature_lines\", \"refine\" or \"align\"");
    const double i = r.number(*e.find("index"), what + ".index");
    if (!(i >= 0 && i <= 1e6 && i == std::floor(i))) r.fail(*e.find("index"), what + ".index must be a whole number from 0");
    a.detail.index = std::size_t(i);
  }
  if (a.action == "set-detail") {
    a.text = r.str(*e.find("key"), what + ".key");
    const std::string_view vk = blobtree::detailValueKey(a.detail.list), wk = blobtree::detailWidthKey(a.detail.list);
    if (vk.empty() || (a.text != vk && a.text != wk))
      r.fail(*e.find("key"), what + ".key must be " +
                                 (vk.empty() ? "absent: a refine entry has no value to set" :
                                  "\"" + std::string(vk) + "\"" + (wk.empty() ? "" : " or \"" + std::string(wk) + "\"")) +
                                 " for a " + a.detail.list + " entry");
    a.value = *e.find("value");
    finite(r, a.value, what + ".value");
  } else if (a.action == "set-param") {
    a.text = r.str(*e.find("key"), what + ".key");
    const Value& v = *e.find("value");
    if (v.type != Type::Number && !(v.type == Type::Array && v.array.size() == 3))
      r.fail(v, what + ".value must be a number or [x, y, z]");
    if (v.type == Type::Number) finite(r, v, what + ".value");
    else r.vec3(v, what + ".value");
    a.value = v;
  } else if (a.action == "set-name") {
    a.text = r.str(*e.find("value"), what + ".value");
  } else if (a.action == "set-color") {
    const Value& v = *e.find("value");
    blobtree::Vec3 c = r.vec3(v, what + ".value");
    for (int i = 0; i < 3; ++i)
      if (!(c[i] >= 0 && c[i] <= 1)) r.fail(v, what + ".value components must be in [0, 1]");
    a.value = v;
  } else if (a.action == "set-type") {
    const Value& v = *e.find("value");
    a.text = r.str(v, what + ".value");
    if (const auto t = blobtree::nodeTypeFromName(a.text); !t || !isChangeableOperator(*t)) {
      std::string names;
      const auto& k = changeableOperators();
      for (std::size_t i = 0; i < k.size(); ++i)
        names += std::string(i == 0 ? "" : i + 1 == k.size() ? " or " : ", ") + "\"" + std::string(blobtree::nodeTypeName(k[i])) + "\"";
      r.fail(v, what + ".value must be " + names);
    }
  } else if (a.action == "stroke-options") {
    // The stroke reader checks the options; the points are stand-ins (a recording drops them).
    const Value& st = *e.find("stroke");
    r.expectType(st, Type::Object, what + ".stroke");
    Value withPoints = st;
    if (!st.find("points")) withPoints.set("points", json::parse("[[0, 0], [10, 0]]", "<points>"));
    if (!st.find("action")) withPoints.set("action", Value::makeString("inflate"));
    a.options = readStroke(r, withPoints, view, what + ".stroke");
    a.options.points.clear();
    a.optionsJson = st;
  }
  return a;
}

// A stroke object, checked by the stroke-file reader itself: it is wrapped in a one-stroke
// stroke file; a problem is reported at the stroke object with the reader's message.
sketch::SketchStroke readStroke(const Reader& r, const Value& s, const view::View& view, const std::string& what) {
  r.expectType(s, Type::Object, what);
  Value doc = Value::makeObject();
  doc.set("format", Value::makeString("blot-strokes"));
  doc.set("version", num(sketch::kStrokeFileVersion));
  Value v = Value::makeObject();
  v.set("width", num(view.width));
  v.set("height", num(view.height));
  doc.set("view", std::move(v));
  Value strokes = Value::makeArray();
  strokes.push(s);
  doc.set("strokes", std::move(strokes));
  try {
    sketch::StrokeFile f = sketch::parseStrokeFile(json::write(doc), r.file());
    sketch::SketchStroke out = f.strokes.at(0);
    out.where = FileLoc{r.file(), s.line, s.column};
    return out;
  } catch (const Error& e) {
    std::string msg = e.message();
    if (msg.rfind("stroke 0", 0) == 0) msg = what + msg.substr(8);
    r.fail(s, msg);
  }
}

}  // namespace

Session parseSession(std::string_view text, const std::string& file) {
  Value doc = json::parse(text, file);
  Reader r(file);
  r.expectType(doc, Type::Object, "the session");
  const Value& fmt = r.require(doc, "format", "the session");
  const std::string format = r.str(fmt, "format");
  Session s;
  // 1. A plain stroke file: each stroke is drawn and its action chosen in the menu.
  if (format == "blot-strokes") {
    sketch::StrokeFile f = sketch::parseStrokeFile(text, file);
    s.view = f.view;
    for (std::size_t i = 0; i < f.strokes.size(); ++i) {
      SessionEvent e;
      e.kind = SessionEvent::Kind::Stroke;
      e.stroke = f.strokes[i];
      e.strokeJson = strokeToJson(f.strokes[i]);
      e.where = f.strokes[i].where;
      s.events.push_back(std::move(e));
    }
    return s;
  }
  if (format != "blot-session")
    r.fail(fmt, "format must be \"blot-session\" or \"blot-strokes\" (is this a scene file? open it as blot SCENE)");
  // 2. A session: the view, then the events in order.
  r.onlyKeys(doc, {"format", "version", "view", "events"}, "the session");
  const Value& ver = r.require(doc, "version", "the session");
  if (r.number(ver, "version") != kSessionVersion)
    r.fail(ver, "version " + json::formatNumber(ver.number) + " is not supported (this is version " +
                    std::to_string(kSessionVersion) + ")");
  s.view = sketch::readView(r, r.require(doc, "view", "the session"));
  const Value& events = r.require(doc, "events", "the session");
  r.expectType(events, Type::Array, "events");
  double lastT = 0;
  // The gesture in progress: the event that pressed, and where the pointer is.
  const Value* down = nullptr;
  std::size_t downIndex = 0;
  double lastX = 0, lastY = 0;
  const auto downAt = [&] {
    return "events[" + std::to_string(downIndex) + "] (line " + std::to_string(down->line) + ")";
  };
  for (std::size_t i = 0; i < events.array.size(); ++i) {
    const Value& ev = events.array[i];
    const std::string what = "events[" + std::to_string(i) + "]";
    r.expectType(ev, Type::Object, what);
    SessionEvent e;
    e.where = FileLoc{file, ev.line, ev.column};
    if (const Value* t = ev.find("t")) {
      e.t_ms = finite(r, *t, what + ".t");
      if (e.t_ms < lastT) r.fail(*t, what + ".t goes back in time (" + json::formatNumber(e.t_ms) + " ms after " +
                                          json::formatNumber(lastT) + " ms)");
      lastT = e.t_ms;
    } else {
      e.t_ms = lastT;
    }
    const std::string type = r.str(r.require(ev, "type", what), what + ".type");
    if (type == "press" || type == "move" || type == "release" || type == "wheel") {
      const bool wheel = type == "wheel";
      r.onlyKeys(ev, wheel ? std::set<std::string>{"type", "t", "x", "y", "notches"} : std::set<std::string>{"type", "t", "x", "y"}, what);
      e.kind = SessionEvent::Kind::Pointer;
      PointerEvent& p = e.pointer;
      p.kind = type == "press" ? PointerEvent::Kind::Press
               : type == "move" ? PointerEvent::Kind::Move
               : type == "release" ? PointerEvent::Kind::Release : PointerEvent::Kind::Wheel;
      p.x = finite(r, r.require(ev, "x", what), what + ".x");
      p.y = finite(r, r.require(ev, "y", what), what + ".y");
      if (std::abs(p.x) > 1e7 || std::abs(p.y) > 1e7) r.fail(ev, what + " lies beyond 1e7 pixels");
      if (wheel) p.wheel = finite(r, r.require(ev, "notches", what), what + ".notches");
      p.t_ms = e.t_ms;
      if (p.kind == PointerEvent::Kind::Press && down)
        r.fail(ev, what + " is a press while the pointer is still down from " + downAt() +
                       ": a gesture ends with a release before the next press");
      if (p.kind == PointerEvent::Kind::Press) down = &ev, downIndex = i;
      if (p.kind == PointerEvent::Kind::Release) down = nullptr;
      if (!wheel) lastX = p.x, lastY = p.y;
    } else if (type == "stroke" && down) {
      r.fail(ev, what + " (a stroke) comes while the pointer is still down from " + downAt() +
                     ": a gesture ends with a release before a stroke is drawn");
    } else if (type == "ui") {
      e.kind = SessionEvent::Kind::Ui;
      e.duringGesture = down != nullptr;
      e.ui = readUi(r, ev, s.view, what);
    } else if (type == "stroke") {
      r.onlyKeys(ev, {"type", "t", "stroke"}, what);
      e.kind = SessionEvent::Kind::Stroke;
      const Value& st = r.require(ev, "stroke", what);
      e.stroke = readStroke(r, st, s.view, what + ".stroke");
      e.strokeJson = st;
    } else {
      r.fail(ev, what + ".type must be \"press\", \"move\", \"release\", \"wheel\", \"ui\" or \"stroke\"");
    }
    s.events.push_back(std::move(e));
  }
  // A session that ends inside a gesture (a recording cut short): the gesture ends where
  // the pointer was last.
  if (down) {
    SessionEvent e;
    e.kind = SessionEvent::Kind::Pointer;
    e.t_ms = lastT;
    e.pointer = {PointerEvent::Kind::Release, lastX, lastY, lastT, 0};
    e.where = FileLoc{file, down->line, down->column};
    s.warnings.push_back(e.where.str() + ": the session ends inside the gesture pressed here (events[" +
                         std::to_string(downIndex) + "]): it is ended with a release at its last position (" + json::formatNumber(lastX) + ", " +
                         json::formatNumber(lastY) + ")");
    s.events.push_back(std::move(e));
  }
  return s;
}

Session loadSession(const std::string& path) {
  return parseSession(blobtree::readTextFile(path, kMaxSessionBytes), path);
}

json::Value strokeToJson(const sketch::SketchStroke& s) {
  sketch::StrokeFile f;
  f.strokes.push_back(s);
  Value doc = json::parse(sketch::writeStrokeFile(f), "<stroke>");
  return doc.find("strokes")->array.at(0);
}

SessionRecorder::SessionRecorder(std::string path, const view::View& view) : path_(std::move(path)), view_(view) {}

double SessionRecorder::time(double t_ms) {
  lastT_ = std::max(lastT_, std::round(t_ms * 10) / 10);
  return lastT_;
}

void SessionRecorder::pointer(const PointerEvent& e) {
  Value v = Value::makeObject();
  using K = PointerEvent::Kind;
  v.set("type", Value::makeString(e.kind == K::Press ? "press" : e.kind == K::Move ? "move" : e.kind == K::Release ? "release" : "wheel"));
  v.set("t", num(time(e.t_ms)));
  v.set("x", num(e.x));
  v.set("y", num(e.y));
  if (e.kind == K::Wheel) v.set("notches", num(e.wheel));
  events_.push(std::move(v));
}

void SessionRecorder::ui(const UiAction& a, double t_ms) {
  Value v = Value::makeObject();
  v.set("type", Value::makeString("ui"));
  v.set("t", num(time(t_ms)));
  v.set("action", Value::makeString(a.action));
  if (a.action == "view") v.set("view", Value::makeString(a.text));
  if (a.action == "shading") v.set("mode", Value::makeString(a.text));
  if (a.action == "board") v.set("board", Value::makeString(a.text));
  if (a.action == "symmetry") v.set("mode", Value::makeString(a.text));
  if (a.action == "brush") v.set("brush", Value::makeString(a.text));
  if (a.action == "orbit") v.set("yaw", num(a.a)), v.set("pitch", num(a.b));
  if (a.action == "zoom") v.set("factor", num(a.a));
  if (a.action == "paste") v.set("x", num(a.a)), v.set("y", num(a.b));
  if (a.action == "open" || a.action == "save" || a.action.starts_with("export-")) v.set("path", Value::makeString(a.text));
  if (a.node != blobtree::kNoNode) v.set("node", num(double(a.node)));
  if (a.action == "set-param" || a.action == "set-detail") v.set("key", Value::makeString(a.text)), v.set("value", a.value);
  if (a.action.ends_with("-detail"))
    v.set("list", Value::makeString(a.detail.list)), v.set("index", num(double(a.detail.index)));
  if (a.action == "set-name" || a.action == "set-type") v.set("value", Value::makeString(a.text));
  if (a.action == "set-color") v.set("value", a.value);
  if (a.action == "stroke-options") v.set("stroke", a.optionsJson);
  events_.push(std::move(v));
}

bool SessionRecorder::stream(double now, double interval) {
  if (events_.array.size() == writtenEvents_ || now - lastWrite_ < interval) return false;
  flush();
  lastWrite_ = now;
  return true;
}

void SessionRecorder::flush() {
  Value doc = Value::makeObject();
  doc.set("format", Value::makeString("blot-session"));
  doc.set("version", num(kSessionVersion));
  // The view as a stroke file writes it (camera with both fov and height).
  sketch::StrokeFile f;
  f.view = view_;
  doc.set("view", *json::parse(sketch::writeStrokeFile(f), "<view>").find("view"));
  doc.set("events", events_);
  blobtree::writeFileAtomic(path_, json::write(doc));
  writtenEvents_ = events_.array.size();
}

}  // namespace blot::app::gui
