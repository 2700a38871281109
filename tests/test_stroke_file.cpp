// Stroke files (sketch/src/stroke_file.cpp, docs/stroke-format.md): the parser's error table
// (every kind of bad input throws blot::Error naming the problem at its line and column),
// the limits, a write/parse round trip with every option, and the bundled stroke files.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "blot/blobtree/error.h"
#include "blot/sketch/stroke_file.h"
#include "error_helpers.h"
#include "test_files.h"

using namespace blot::sketch;
using blot::Error;
namespace fs = std::filesystem;

namespace {

using blot::test::TempDir;
using blot::test::writeFile;

// ---- helpers ---------------------------------------------------------------------------
using blot::test::errorOf;
using blot::test::mark;
using blot::test::Marked;

// parseStrokeFile(text) throws blot::Error at the '@' with a message containing every keyword.
void expectStrokeError(const std::string& withMarker, const std::vector<std::string>& keywords) {
  Marked m = mark(withMarker);
  SCOPED_TRACE(m.text.size() < 2000 ? m.text : m.text.substr(0, 2000) + "...");
  auto e = errorOf([&] { parseStrokeFile(m.text, "bad.json"); });
  if (!e) return;
  for (const auto& k : keywords)
    EXPECT_NE(e->message().find(k), std::string::npos) << "\"" << k << "\" not in: " << e->what();
  EXPECT_EQ(e->location().file, "bad.json");
  EXPECT_EQ(e->location().line, m.line) << e->what();
  EXPECT_EQ(e->location().column, m.column) << e->what();
  std::string prefix = "bad.json:" + std::to_string(m.line) + ":" + std::to_string(m.column) + ": ";
  EXPECT_EQ(std::string(e->what()).rfind(prefix, 0), 0u) << e->what();
}

// The first two lines of every test file; the strokes follow.
const std::string K =
    "{\"format\": \"blot-strokes\", \"version\": 1,\n"
    " \"view\": {\"width\": 1280, \"height\": 800},\n";

// A file whose only stroke is `stroke` (which may carry the '@' marker), on line 3.
std::string S(const std::string& stroke) { return K + " \"strokes\": [" + stroke + "]}"; }

// A small closed stroke, for strokes whose points are not under test.
const std::string P = "\"points\": [[10, 10], [20, 10], [20, 20]]";

// ---- valid input -----------------------------------------------------------------------

TEST(StrokeFile, MinimalFileParses) {
  StrokeFile f = parseStrokeFile(K + " \"strokes\": []}");
  EXPECT_EQ(f.view.width, 1280);
  EXPECT_EQ(f.view.height, 800);
  EXPECT_TRUE(f.view.camera == blot::blobtree::Camera{}) << "no camera: the default camera";
  EXPECT_TRUE(f.strokes.empty());
}

TEST(StrokeFile, StrokeDefaults) {
  StrokeFile f = parseStrokeFile(S("{\"action\": \"inflate\", \"points\": [[1, 2], [3.5, 4, 16]]}"));
  ASSERT_EQ(f.strokes.size(), 1u);
  const SketchStroke& s = f.strokes[0];
  ASSERT_EQ(s.points.size(), 2u);
  EXPECT_EQ(s.points[0].x, 1);
  EXPECT_EQ(s.points[0].y, 2);
  EXPECT_EQ(s.points[0].t_ms, 0) << "[x, y] has time 0";
  EXPECT_EQ(s.points[1].x, 3.5);
  EXPECT_EQ(s.points[1].t_ms, 16);
  EXPECT_EQ(s.action, Action::Inflate);
  EXPECT_EQ(s.primitive, Action::Inflate);
  EXPECT_FALSE(s.width || s.length || s.caps || s.radius || s.axis || s.color || s.depth || s.camera);
  EXPECT_EQ(s.place, Placement::Auto);
  EXPECT_TRUE(s.name.empty());
  EXPECT_EQ(s.where.file, "<strokes>");
  EXPECT_EQ(s.where.line, 3);
  EXPECT_EQ(s.where.column, 14) << "the stroke object's opening brace";
}

TEST(StrokeFile, ActionAndPlacementNames) {
  for (Action a : {Action::Inflate, Action::Sweep, Action::Revolve, Action::Blend, Action::Cut, Action::Contour}) {
    auto back = actionFromName(actionName(a));
    ASSERT_TRUE(back) << actionName(a);
    EXPECT_EQ(*back, a);
  }
  for (Placement p : {Placement::Auto, Placement::Surface, Placement::Middle, Placement::Origin}) {
    auto back = placementFromName(placementName(p));
    ASSERT_TRUE(back) << placementName(p);
    EXPECT_EQ(*back, p);
  }
  EXPECT_FALSE(actionFromName("Inflate")) << "names are case-sensitive";
  EXPECT_FALSE(actionFromName("paint"));
  for (Action a : {Action::Surface, Action::Oversketch, Action::Axis, Action::Erase, Action::SelectBoundary, Action::Align})
    EXPECT_EQ(actionFromName(actionName(a)), a) << actionName(a);
  EXPECT_FALSE(placementFromName(""));
}

TEST(StrokeFile, ActionsParse) {
  const std::vector<std::pair<std::string, Action>> cases = {
      {"inflate", Action::Inflate}, {"sweep", Action::Sweep}, {"revolve", Action::Revolve},
      {"blend", Action::Blend},     {"cut", Action::Cut},     {"contour", Action::Contour}};
  for (const auto& [name, a] : cases) {
    StrokeFile f = parseStrokeFile(S("{\"action\": \"" + name + "\", " + P + "}"));
    EXPECT_EQ(f.strokes.at(0).action, a) << name;
  }
  for (const char* prim : {"inflate", "sweep", "revolve"}) {
    StrokeFile f = parseStrokeFile(S("{\"action\": \"blend\", \"primitive\": \"" + std::string(prim) + "\", " + P + "}"));
    EXPECT_EQ(actionName(f.strokes.at(0).primitive), prim);
  }
}

TEST(StrokeFile, ExactlyTheSampleLimitIsAccepted) {
  std::string pts;
  pts.reserve(kMaxStrokeSamples * 8);
  for (std::size_t i = 0; i < kMaxStrokeSamples; ++i) pts += (i ? ",[" : "[") + std::to_string(i % 997) + ",1]";
  StrokeFile f = parseStrokeFile(S("{\"action\": \"inflate\", \"points\": [" + pts + "]}"));
  EXPECT_EQ(f.strokes.at(0).points.size(), kMaxStrokeSamples);
}

// ---- errors: the document ----------------------------------------------------------------

TEST(StrokeFileErrors, NotAStrokeFile) {
  expectStrokeError("{\"format\": @\"blot-scene\", \"version\": 1, \"view\": {\"width\": 64, \"height\": 64}, \"strokes\": []}",
                    {"format must be \"blot-strokes\"", "--base"});
  expectStrokeError("{\"format\": @\"blot-stroke\", \"version\": 1}", {"blot-strokes"});
  expectStrokeError("{\"format\": @1, \"version\": 1}", {"format", "string"});
  expectStrokeError("@{\"version\": 1, \"view\": {\"width\": 64, \"height\": 64}, \"strokes\": []}",
                    {"missing the required key \"format\""});
  expectStrokeError("@[1, 2]", {"the stroke file", "object"});
  expectStrokeError("@not json", {});
  expectStrokeError("{\"format\": \"blot-strokes\", \"version\": 1, \"strokes\": [@", {});
}

TEST(StrokeFileErrors, Version) {
  expectStrokeError("{\"format\": \"blot-strokes\", \"version\": @2}", {"version 2 is not supported", "version 1"});
  expectStrokeError("{\"format\": \"blot-strokes\", \"version\": @0}", {"version 0 is not supported"});
  expectStrokeError("{\"format\": \"blot-strokes\", \"version\": @1.5}", {"version 1.5 is not supported"});
  expectStrokeError("{\"format\": \"blot-strokes\", \"version\": @\"1\"}", {"version", "number"});
  expectStrokeError("@{\"format\": \"blot-strokes\"}", {"missing the required key \"version\""});
}

TEST(StrokeFileErrors, MissingKeys) {
  expectStrokeError("@{\"format\": \"blot-strokes\", \"version\": 1, \"strokes\": []}",
                    {"missing the required key \"view\""});
  expectStrokeError("{\"format\": \"blot-strokes\", \"version\": 1,\n \"view\": @{\"height\": 800}, \"strokes\": []}",
                    {"view", "missing the required key \"width\""});
  expectStrokeError("{\"format\": \"blot-strokes\", \"version\": 1,\n \"view\": @{\"width\": 800}, \"strokes\": []}",
                    {"view", "missing the required key \"height\""});
  expectStrokeError("@{\"format\": \"blot-strokes\", \"version\": 1,\n \"view\": {\"width\": 1280, \"height\": 800}}",
                    {"missing the required key \"strokes\""});
  expectStrokeError(S("@{\"action\": \"inflate\"}"), {"stroke 0", "missing the required key \"points\""});
  expectStrokeError(S("@{" + P + "}"), {"stroke 0", "missing the required key \"action\""});
  // The index names the failing stroke.
  expectStrokeError(K + " \"strokes\": [{\"action\": \"inflate\", " + P + "},\n  @{" + P + "}]}",
                    {"stroke 1 is missing the required key \"action\""});
}

TEST(StrokeFileErrors, ViewSize) {
  auto view = [](const std::string& w, const std::string& h) {
    return "{\"format\": \"blot-strokes\", \"version\": 1,\n \"view\": {\"width\": " + w + ", \"height\": " + h +
           "}, \"strokes\": []}";
  };
  for (const char* bad : {"15", "0", "-1280", "16385", "1e9", "1280.5", "16.01"}) {
    expectStrokeError(view(std::string("@") + bad, "800"), {"view.width must be a whole number of pixels in [16, 16384]"});
    expectStrokeError(view("1280", std::string("@") + bad), {"view.height must be a whole number of pixels in [16, 16384]"});
  }
  expectStrokeError(view("@\"1280\"", "800"), {"view.width", "number"});
  expectStrokeError(view("1280", "@null"), {"view.height", "number"});
  // The ends of the range are allowed, and so are whole numbers written with a fraction.
  for (const char* ok : {"16", "16384", "1280.0", "1.28e3"}) {
    std::string t = view(ok, ok);
    EXPECT_NO_THROW(parseStrokeFile(t)) << t;
  }
  StrokeFile f = parseStrokeFile(view("16", "16384"));
  EXPECT_EQ(f.view.width, 16);
  EXPECT_EQ(f.view.height, 16384);
}

TEST(StrokeFileErrors, UnknownKeys) {
  expectStrokeError(K + " \"strokes\": [], \"stroke\": @[]}",
                    {"unknown key \"stroke\" in the stroke file", "known keys: format, strokes, version, view"});
  expectStrokeError(
      "{\"format\": \"blot-strokes\", \"version\": 1,\n \"view\": {\"width\": 1280, \"height\": 800, \"fov\": @35},"
      " \"strokes\": []}",
      {"unknown key \"fov\" in view", "known keys: camera, height, width"});
  expectStrokeError(S("{\"action\": \"sweep\", " + P + ", \"lenght\": @2}"),
                    {"unknown key \"lenght\" in stroke 0",
                     "known keys: action, axis, band, board, brush, camera, caps, color, cut_depth, depth, f, gamma, laplacian, length, mirror, name, "
                     "p, place, points, primitive, q, radius, thickness, width"});
  expectStrokeError(S("{\"action\": \"inflate\", " + P + ", \"colour\": @[1, 0, 0]}"),
                    {"unknown key \"colour\"", "color"});
  expectStrokeError(S("{\"action\": \"inflate\", " + P + ", \"camera\": {\"eye\": [0, 0, 5], \"fov\": 30, \"zoom\": @2}}"),
                    {"unknown key \"zoom\" in camera", "known keys: eye, fov, height, projection, target, up"});
  expectStrokeError(S("{\"action\": \"inflate\", " + P + ", @\"action\": \"sweep\"}"), {"duplicate key \"action\""});
}

TEST(StrokeFileErrors, WrongTypes) {
  expectStrokeError(K + " \"strokes\": @{}}", {"strokes must be an array", "object"});
  expectStrokeError(K + " \"strokes\": [@3]}", {"stroke 0 must be an object", "number"});
  expectStrokeError("{\"format\": \"blot-strokes\", \"version\": 1, \"view\": @[1280, 800], \"strokes\": []}",
                    {"view must be an object", "array"});
  expectStrokeError(S("{\"action\": \"inflate\", \"points\": @{}}"), {"stroke 0.points must be an array"});
  expectStrokeError(S("{\"action\": @5, " + P + "}"), {"stroke 0.action must be a string"});
  expectStrokeError(S("{\"action\": \"inflate\", " + P + ", \"name\": @7}"), {"stroke 0.name must be a string"});
  expectStrokeError(S("{\"action\": \"inflate\", " + P + ", \"width\": @\"wide\"}"), {"stroke 0.width must be a number"});
  expectStrokeError(S("{\"action\": \"inflate\", " + P + ", \"depth\": @true}"), {"stroke 0.depth must be a number"});
  expectStrokeError(S("{\"action\": \"inflate\", " + P + ", \"camera\": @[0, 0, 6]}"), {"camera must be an object"});
}

// ---- errors: points ----------------------------------------------------------------------

TEST(StrokeFileErrors, Points) {
  const std::string a = "{\"action\": \"inflate\", \"points\": ";
  expectStrokeError(S(a + "[[1, 2], @[3]]}"), {"stroke 0.points[1] must be [x, y], [x, y, t_ms] or [x, y, t_ms, pressure]"});
  expectStrokeError(S(a + "[@[]]}"), {"stroke 0.points[0] must be [x, y], [x, y, t_ms] or [x, y, t_ms, pressure]"});
  expectStrokeError(S(a + "[[1, 2], [3, 4], @[5, 6, 7, 8, 9]]}"), {"stroke 0.points[2] must be [x, y], [x, y, t_ms] or [x, y, t_ms, pressure]"});
  expectStrokeError(S(a + "[[1, 2], [3, 4], [5, 6, 7, @8]]}"), {"stroke 0.points[2][3], the pressure, must be in [0, 1]"});
  expectStrokeError(S(a + "[@5, 6]}"), {"stroke 0.points[0] must be [x, y], [x, y, t_ms] or [x, y, t_ms, pressure]"});
  expectStrokeError(S(a + "[@{\"x\": 1, \"y\": 2}]}"), {"points[0] must be [x, y]"});
  expectStrokeError(S(a + "[[1, @\"2\"]]}"), {"stroke 0.points[0][1] must be a number", "string"});
  expectStrokeError(S(a + "[[1, 2], [@null, 2]]}"), {"stroke 0.points[1][0] must be a number", "null"});
  expectStrokeError(S(a + "[[1, 2, @\"t\"]]}"), {"stroke 0.points[0][2] must be a number"});
  expectStrokeError(S(a + "[[1, @[2]]]}"), {"stroke 0.points[0][1] must be a number", "array"});
  // Numbers must be finite: JSON has no NaN or Infinity, and overflow is an error.
  expectStrokeError(S(a + "[[1, @1e400]]}"), {});
  expectStrokeError(S(a + "[[1, @NaN]]}"), {});
}

TEST(StrokeFileErrors, TooManySamples) {
  std::string pts;
  const std::size_t n = kMaxStrokeSamples + 1;
  pts.reserve(n * 8);
  for (std::size_t i = 0; i < n; ++i) pts += (i ? ",[" : "[") + std::to_string(i % 997) + ",1]";
  expectStrokeError(S("{\"action\": \"inflate\", \"points\": @[" + pts + "]}"),
                    {"stroke 0 has " + std::to_string(n) + " samples",
                     "at most " + std::to_string(kMaxStrokeSamples) + " are accepted"});
}

// ---- errors: options ---------------------------------------------------------------------

TEST(StrokeFileErrors, Action) {
  expectStrokeError(S("{\"action\": @\"push\", " + P + "}"),
                    {"stroke 0.action must be one of", "\"inflate\", \"sweep\", \"revolve\", \"blend\", \"cut\", \"contour\""});
  expectStrokeError(S("{\"action\": @\"Inflate\", " + P + "}"), {"stroke 0.action must be one of"});
  expectStrokeError(S("{\"action\": @\"paint\", " + P + "}"), {"stroke 0.action must be one of"});
  expectStrokeError(S("{\"action\": @\"\", " + P + "}"), {"stroke 0.action must be one of"});
}

TEST(StrokeFileErrors, Primitive) {
  for (const char* action : {"inflate", "sweep", "revolve", "cut", "contour"})
    expectStrokeError(S("{\"action\": \"" + std::string(action) + "\", \"primitive\": @\"sweep\", " + P + "}"),
                      {"stroke 0.primitive applies to the \"blend\" action only"});
  for (const char* prim : {"blend", "cut", "contour"})
    expectStrokeError(S("{\"action\": \"blend\", \"primitive\": @\"" + std::string(prim) + "\", " + P + "}"),
                      {"stroke 0.primitive must be \"inflate\", \"sweep\" or \"revolve\""});
  expectStrokeError(S("{\"action\": \"blend\", \"primitive\": @\"sphere\", " + P + "}"), {"stroke 0.primitive must be"});
  expectStrokeError(S("{\"action\": \"blend\", \"primitive\": @3, " + P + "}"), {"stroke 0.primitive must be a string"});
}

TEST(StrokeFileErrors, Caps) {
  expectStrokeError(S("{\"action\": \"sweep\", \"caps\": @\"flat\", " + P + "}"),
                    {"stroke 0.caps must be \"round\" or \"sharp\""});
  expectStrokeError(S("{\"action\": \"sweep\", \"caps\": @\"Round\", " + P + "}"), {"caps must be"});
  expectStrokeError(S("{\"action\": \"sweep\", \"caps\": @true, " + P + "}"), {"stroke 0.caps must be a string"});
}

TEST(StrokeFileErrors, PositiveSizes) {
  const std::vector<std::pair<std::string, std::string>> keys = {
      {"width", "(0, 100]"}, {"length", "(0, 1e+06]"}, {"radius", "(0, 1e+06]"}};
  for (const auto& [key, range] : keys) {
    for (const char* bad : {"0", "-0", "-1", "-1e-300"})
      expectStrokeError(S("{\"action\": \"sweep\", " + P + ", \"" + key + "\": @" + bad + "}"),
                        {"stroke 0." + key + " must be in " + range});
  }
  expectStrokeError(S("{\"action\": \"inflate\", " + P + ", \"width\": @100.5}"), {"stroke 0.width must be in (0, 100]"});
  expectStrokeError(S("{\"action\": \"sweep\", " + P + ", \"length\": @2e6}"), {"stroke 0.length must be in (0, 1e+06]"});
  expectStrokeError(S("{\"action\": \"sweep\", " + P + ", \"radius\": @1e7}"), {"stroke 0.radius must be in (0, 1e+06]"});
  // The upper ends are allowed.
  StrokeFile f = parseStrokeFile(S("{\"action\": \"sweep\", " + P + ", \"width\": 100, \"length\": 1e6, \"radius\": 1e-9}"));
  EXPECT_EQ(*f.strokes.at(0).width, 100);
  EXPECT_EQ(*f.strokes.at(0).length, 1e6);
  EXPECT_EQ(*f.strokes.at(0).radius, 1e-9);
}

TEST(StrokeFileErrors, Axis) {
  const std::string a = "{\"action\": \"revolve\", " + P + ", \"axis\": ";
  for (const char* bad : {"@[[1, 2]]", "@[[1, 2], [3, 4], [5, 6]]", "@[]", "@\"vertical\"", "@{}"})
    expectStrokeError(S(a + bad + "}"), {"stroke 0.axis must be two window points [[x0, y0], [x1, y1]]"});
  expectStrokeError(S(a + "[[1, 2], @[3]]}"), {"stroke 0.axis[1] must be a window point [x, y]"});
  expectStrokeError(S(a + "[@1, 2]}"), {"stroke 0.axis[0] must be a window point [x, y]"});
  expectStrokeError(S(a + "[@[1, 2, 3], [3, 4]]}"), {"stroke 0.axis[0] must be a window point [x, y]"});
  expectStrokeError(S(a + "[[1, 2], [3, @\"4\"]]}"), {"stroke 0.axis[1][1] must be a number"});
  // Coincident, or closer than a pixel.
  expectStrokeError(S(a + "@[[400, 100], [400, 100]]}"), {"stroke 0.axis needs two points at least 1 px apart"});
  expectStrokeError(S(a + "@[[400, 100], [400.5, 100.5]]}"), {"at least 1 px apart"});
  StrokeFile f = parseStrokeFile(S(a + "[[400, 100], [400, 101]]}"));
  ASSERT_TRUE(f.strokes.at(0).axis);
  EXPECT_EQ(f.strokes[0].axis->second.y, 101);
}

TEST(StrokeFileErrors, Color) {
  const std::string a = "{\"action\": \"inflate\", " + P + ", \"color\": ";
  for (const char* bad : {"@[1.2, 0, 0]", "@[0, -0.1, 0]", "@[0, 0, 2]", "@[0, 0, -1e-9]"})
    expectStrokeError(S(a + bad + "}"), {"stroke 0.color components must be in [0, 1]"});
  expectStrokeError(S(a + "@[0.5, 0.5]}"), {"stroke 0.color must be an array of 3 numbers"});
  expectStrokeError(S(a + "@\"red\"}"), {"stroke 0.color must be an array of 3 numbers"});
  expectStrokeError(S(a + "[0.5, @\"a\", 0.5]}"), {"stroke 0.color[1] must be a number"});
  StrokeFile f = parseStrokeFile(S(a + "[0, 1, 0.25]}"));
  EXPECT_EQ(*f.strokes.at(0).color, (blot::blobtree::Color{0, 1, 0.25}));
}

TEST(StrokeFileErrors, Placement) {
  const std::string a = "{\"action\": \"inflate\", " + P + ", ";
  expectStrokeError(S(a + "\"place\": @\"top\"}"),
                    {"stroke 0.place must be \"auto\", \"surface\", \"middle\" or \"origin\""});
  expectStrokeError(S(a + "\"place\": @\"Surface\"}"), {"stroke 0.place must be"});
  expectStrokeError(S(a + "\"place\": @0}"), {"stroke 0.place must be a string"});
  // Both: reported at the depth, whichever comes first in the text.
  expectStrokeError(S(a + "\"place\": \"surface\", \"depth\": @0.5}"),
                    {"stroke 0 has both \"place\" and \"depth\"; give one"});
  expectStrokeError(S(a + "\"depth\": @0.5, \"place\": \"auto\"}"), {"both \"place\" and \"depth\""});
  expectStrokeError(S(a + "\"depth\": @2e6}"), {"stroke 0.depth must be within [-1e6, 1e6]"});
  expectStrokeError(S(a + "\"depth\": @-1.5e6}"), {"stroke 0.depth must be within [-1e6, 1e6]"});
  const std::vector<std::pair<std::string, Placement>> cases = {
      {"auto", Placement::Auto}, {"surface", Placement::Surface}, {"middle", Placement::Middle},
      {"origin", Placement::Origin}};
  for (const auto& [name, p] : cases)
    EXPECT_EQ(parseStrokeFile(S(a + "\"place\": \"" + name + "\"}")).strokes.at(0).place, p) << name;
  StrokeFile f = parseStrokeFile(S(a + "\"depth\": -0.25}"));
  EXPECT_EQ(f.strokes.at(0).depth, -0.25);
  EXPECT_EQ(f.strokes.at(0).place, Placement::Auto);
}

TEST(StrokeFileErrors, Camera) {
  const std::string a = "{\"action\": \"inflate\", " + P + ", \"camera\": ";
  expectStrokeError(S(a + "@{\"eye\": [1, 2, 3], \"target\": [1, 2, 3]}}"),
                    {"camera.eye and camera.target must differ"});
  EXPECT_NO_THROW(parseStrokeFile(S(a + "{\"eye\": [0, 0, 6]}}")));
  expectStrokeError(S(a + "@{\"eye\": [0, 0, 0]}}"), {"camera.eye and camera.target must differ"});
  expectStrokeError(S(a + "@{\"eye\": [0, 5, 0], \"up\": [0, 1, 0]}}"), {"camera.up must not be parallel"});
  expectStrokeError(S(a + "{\"projection\": @\"fisheye\"}}"), {"camera.projection must be"});
  expectStrokeError(S(a + "{\"fov\": @180}}"), {"camera.fov must be in (0, 180)"});
  expectStrokeError(S(a + "{\"projection\": \"orthographic\", \"height\": @0}}"), {"camera.height must be positive"});
  expectStrokeError(S(a + "{\"eye\": @[0, 6]}}"), {"camera.eye must be an array of 3 numbers"});
  // The view's camera follows the same rules.
  expectStrokeError("{\"format\": \"blot-strokes\", \"version\": 1,\n \"view\": {\"width\": 1280, \"height\": 800, "
                    "\"camera\": @{\"eye\": [0, 0, 0]}}, \"strokes\": []}",
                    {"camera.eye and camera.target must differ"});
  StrokeFile f = parseStrokeFile(S(a + "{\"eye\": [4, 0, 0], \"projection\": \"orthographic\", \"height\": 3}}"));
  ASSERT_TRUE(f.strokes.at(0).camera);
  EXPECT_EQ(f.strokes[0].camera->eye, (blot::blobtree::Vec3{4, 0, 0}));
  EXPECT_EQ(f.strokes[0].camera->projection, blot::blobtree::Camera::Projection::Orthographic);
  EXPECT_EQ(f.strokes[0].camera->height, 3);
}

TEST(StrokeFileErrors, LoadNamesThePath) {
  TempDir dir("blot_strokes");
  const std::string path = dir / "bad strokes.json";
  writeFile(path, K + " \"strokes\": [{\"action\": \"puff\", " + P + "}]}");
  auto e = errorOf([&] { loadStrokeFile(path); });
  ASSERT_TRUE(e);
  EXPECT_EQ(e->location().file, path);
  EXPECT_EQ(e->location().line, 3);
  EXPECT_EQ(e->location().column, 25);
  EXPECT_NE(e->message().find("action must be one of"), std::string::npos) << e->what();
  auto missing = errorOf([&] { loadStrokeFile(dir / "no-such-file.json"); });
  ASSERT_TRUE(missing);
  EXPECT_NE(std::string(missing->what()).find("no-such-file.json"), std::string::npos) << missing->what();
  auto empty = errorOf([&] { loadStrokeFile("/dev/null"); });
  ASSERT_TRUE(empty);
}

// ---- round trip --------------------------------------------------------------------------

void expectSameCamera(const blot::blobtree::Camera& a, const blot::blobtree::Camera& b, const std::string& what) {
  EXPECT_EQ(a.eye, b.eye) << what;
  EXPECT_EQ(a.target, b.target) << what;
  EXPECT_EQ(a.up, b.up) << what;
  EXPECT_EQ(a.projection, b.projection) << what;
  EXPECT_EQ(a.fov, b.fov) << what;
  EXPECT_EQ(a.height, b.height) << what;
}

template <class T>
void expectSameOptional(const std::optional<T>& a, const std::optional<T>& b, const std::string& what) {
  ASSERT_EQ(a.has_value(), b.has_value()) << what;
  if (a) {
    EXPECT_TRUE(*a == *b) << what;
  }
}

// Field by field; `where` (the location in the text) is not part of a stroke's value.
void expectSameStrokeFile(const StrokeFile& a, const StrokeFile& b) {
  EXPECT_EQ(a.view.width, b.view.width);
  EXPECT_EQ(a.view.height, b.view.height);
  expectSameCamera(a.view.camera, b.view.camera, "view.camera");
  ASSERT_EQ(a.strokes.size(), b.strokes.size());
  for (std::size_t i = 0; i < a.strokes.size(); ++i) {
    SCOPED_TRACE("stroke " + std::to_string(i));
    const SketchStroke& x = a.strokes[i];
    const SketchStroke& y = b.strokes[i];
    ASSERT_EQ(x.points.size(), y.points.size());
    for (std::size_t j = 0; j < x.points.size(); ++j) {
      EXPECT_EQ(x.points[j].x, y.points[j].x) << "points[" << j << "]";
      EXPECT_EQ(x.points[j].y, y.points[j].y) << "points[" << j << "]";
      EXPECT_EQ(x.points[j].t_ms, y.points[j].t_ms) << "points[" << j << "]";
    }
    EXPECT_EQ(x.action, y.action);
    EXPECT_EQ(x.primitive, y.primitive);
    expectSameOptional(x.width, y.width, "width");
    expectSameOptional(x.length, y.length, "length");
    expectSameOptional(x.caps, y.caps, "caps");
    expectSameOptional(x.radius, y.radius, "radius");
    ASSERT_EQ(x.axis.has_value(), y.axis.has_value()) << "axis";
    if (x.axis) {
      EXPECT_EQ(x.axis->first, y.axis->first) << "axis[0]";
      EXPECT_EQ(x.axis->second, y.axis->second) << "axis[1]";
    }
    expectSameOptional(x.color, y.color, "color");
    EXPECT_EQ(x.place, y.place);
    expectSameOptional(x.depth, y.depth, "depth");
    expectSameOptional(x.laplacian, y.laplacian, "laplacian");
    expectSameOptional(x.thickness, y.thickness, "thickness");
    expectSameOptional(x.f, y.f, "f");
    expectSameOptional(x.q, y.q, "q");
    expectSameOptional(x.band, y.band, "band");
    expectSameOptional(x.p, y.p, "p");
    expectSameOptional(x.gamma, y.gamma, "gamma");
    ASSERT_EQ(x.camera.has_value(), y.camera.has_value()) << "camera";
    if (x.camera) expectSameCamera(*x.camera, *y.camera, "camera");
    EXPECT_EQ(x.name, y.name);
  }
}

std::vector<StrokeSample> samples(int n, double phase) {
  std::vector<StrokeSample> s;
  for (int i = 0; i < n; ++i)
    s.push_back({640 + 100.0 / 3 * std::cos(0.1 * i + phase), 400.125 - 1e-7 * i + 50 * std::sin(0.1 * i),
                 8.0 * i + 1.0 / 7});
  return s;
}

// A file that uses every option, with numbers that need all 17 digits.
StrokeFile everyOption() {
  StrokeFile f;
  f.view.width = 1917;
  f.view.height = 16;
  f.view.camera.eye = {1.0 / 3, -2.5, 7.25};
  f.view.camera.target = {0.1, 0.2, 0.3};
  f.view.camera.up = {0, 0, 1};
  f.view.camera.projection = blot::blobtree::Camera::Projection::Orthographic;
  f.view.camera.height = 5.5;
  f.view.camera.fov = 22.5;

  SketchStroke inflate;
  inflate.points = samples(40, 0);
  inflate.action = Action::Inflate;
  inflate.width = 0.8;
  inflate.radius = 0.123456789012345;
  inflate.color = blot::blobtree::Color{0.85, 0.45, 1.0 / 3};
  inflate.name = "ball \"quoted\"\tand\nescaped, with non-ASCII: \xc3\xa9t\xc3\xa9";
  inflate.place = Placement::Surface;
  f.strokes.push_back(inflate);

  SketchStroke sweep;
  sweep.points = samples(3, 1);
  sweep.action = Action::Sweep;
  sweep.length = 1e6;
  sweep.caps = blot::blobtree::Caps::Sharp;
  sweep.radius = 1e-9;
  sweep.depth = -0.2;
  blot::blobtree::Camera cam;
  cam.eye = {6, 0, 0};
  cam.fov = 60;
  sweep.camera = cam;
  f.strokes.push_back(sweep);

  SketchStroke round = sweep;
  round.caps = blot::blobtree::Caps::Round;
  round.depth.reset();
  round.camera.reset();
  round.place = Placement::Origin;
  f.strokes.push_back(round);

  SketchStroke revolve;
  revolve.points = samples(25, 2);
  revolve.action = Action::Revolve;
  revolve.axis = std::pair{blot::blobtree::Vec2{400.5, 100}, blot::blobtree::Vec2{400.5, 700.25}};
  revolve.place = Placement::Middle;
  revolve.color = blot::blobtree::Color{0, 1, 0};
  f.strokes.push_back(revolve);

  for (Action prim : {Action::Inflate, Action::Sweep, Action::Revolve}) {
    SketchStroke blend;
    blend.points = samples(12, 3);
    blend.action = Action::Blend;
    blend.primitive = prim;
    blend.name = "blend " + std::string(actionName(prim));
    if (prim == Action::Sweep) blend.length = 0.5, blend.caps = blot::blobtree::Caps::Round;
    if (prim == Action::Revolve) blend.axis = std::pair{blot::blobtree::Vec2{0, 0}, blot::blobtree::Vec2{1280, 800}};
    if (prim == Action::Inflate) blend.width = 100;
    f.strokes.push_back(blend);
  }

  SketchStroke cut;
  cut.points = samples(30, 4);
  cut.action = Action::Cut;
  cut.depth = 1e6;
  cut.name = "hole";
  f.strokes.push_back(cut);

  SketchStroke contour;
  contour.points = {{1, 2, 0}, {3, 4, 0}};  // [x, y] reads back with time 0
  contour.action = Action::Contour;
  f.strokes.push_back(contour);

  // The relief actions with their own options.
  SketchStroke relief;
  relief.points = samples(20, 5);
  relief.action = Action::ReliefBoundary;
  relief.laplacian = -1.0 / 3;
  relief.thickness = 1;
  f.strokes.push_back(relief);
  SketchStroke soft = relief;
  soft.action = Action::SoftBump, soft.laplacian.reset(), soft.thickness.reset(), soft.f = 100;
  f.strokes.push_back(soft);
  SketchStroke hard = soft;
  hard.action = Action::HardBump, hard.f.reset(), hard.q = -2.5, hard.band = 1e-3;
  f.strokes.push_back(hard);
  SketchStroke line = hard;
  line.action = Action::FeatureLine, line.q.reset(), line.band.reset(), line.p = 0.7, line.gamma = 0.125;
  f.strokes.push_back(line);
  SketchStroke refine = line;
  refine.action = Action::Refine, refine.p.reset(), refine.gamma.reset(), refine.camera = cam;
  f.strokes.push_back(refine);
  return f;
}

TEST(StrokeFile, RoundTripEveryOption) {
  const StrokeFile f = everyOption();
  const std::string text = writeStrokeFile(f);
  StrokeFile back = parseStrokeFile(text, "round.json");
  expectSameStrokeFile(f, back);
  // The text form is stable, and the strokes' locations are in the written text.
  EXPECT_EQ(writeStrokeFile(back), text);
  for (const auto& s : back.strokes) {
    EXPECT_EQ(s.where.file, "round.json");
    EXPECT_GT(s.where.line, 0);
    EXPECT_GT(s.where.column, 0);
  }
}

TEST(StrokeFile, RoundTripEmpty) {
  StrokeFile f;
  StrokeFile back = parseStrokeFile(writeStrokeFile(f));
  expectSameStrokeFile(f, back);
}

TEST(StrokeFile, RoundTripThroughAFile) {
  TempDir dir("blot_strokes");
  const std::string path = dir / "session.json";
  const StrokeFile f = everyOption();
  writeFile(path, writeStrokeFile(f));
  expectSameStrokeFile(f, loadStrokeFile(path));
}

// ---- the bundled stroke files --------------------------------------------------------------

TEST(StrokeFile, BundledFilesParse) {
  const fs::path dir = fs::path(BLOT_SOURCE_DIR) / "scenes" / "strokes";
  ASSERT_TRUE(fs::is_directory(dir)) << dir;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".json") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  ASSERT_GE(files.size(), 7u) << "inflate, inflate_hole, sweep, revolve, blend, cut, dog";
  std::set<Action> actions;
  for (const auto& p : files) {
    SCOPED_TRACE(p.string());
    StrokeFile f;
    ASSERT_NO_THROW(f = loadStrokeFile(p.string()));
    EXPECT_FALSE(f.strokes.empty());
    EXPECT_EQ(f.view.width, 1280);
    EXPECT_EQ(f.view.height, 800);
    for (const auto& s : f.strokes) {
      actions.insert(s.action);
      EXPECT_GE(s.points.size(), 20u) << "the bundled strokes are drawn loops";
      EXPECT_EQ(s.where.file, p.string());
    }
    // A bundled file survives the writer too.
    expectSameStrokeFile(f, parseStrokeFile(writeStrokeFile(f)));
  }
  // The six sketch actions, patch-stroke (the fish's fin) and surface (the brushes); the
  // relief actions are in scenes/relief/.
  EXPECT_EQ(actions.size(), 8u) << "between them the bundled files use every action";
}

}  // namespace
