#include "commands.h"

#include <cstdio>
#include <algorithm>
#include <filesystem>
#include <map>
#include <vector>

#include "blot/blobtree/error.h"
#include "blot/blobtree/eval_reference.h"
#include "blot/blobtree/json.h"
#include "blot/blobtree/program.h"
#include "blot/blobtree/scene.h"
#include "blot/npr/ink.h"
#include "blot/render/renderer.h"
#include "gui/options.h"

namespace blot::app {

using namespace blot::blobtree;

namespace {

json::Value vecJson(const Vec3& v) {
  json::Value a = json::Value::makeArray();
  for (int i = 0; i < 3; ++i) a.push(json::Value::makeNumber(v[i]));
  return a;
}

int cmdInfo(const std::string& path, int frame, bool asJson) {
  Scene s = loadSceneArg(path, frame);
  // The scene's style and lights are checked as render and ink check them, so a scene that
  // info accepts is one they accept.
  (void)render::readLights(s.lights, s.camera, path);
  npr::InkOptions ink;
  npr::applyStyle(s.style, ink, path);
  const Tree& t = s.tree;
  std::map<std::string, int> counts;
  int prims = 0, ops = 0, warps = 0;
  for (NodeId id : t.empty() ? std::vector<NodeId>{} : t.subtree(t.root())) {
    const Node& n = t.node(id);
    counts[std::string(nodeTypeName(n.type))]++;
    switch (nodeClass(n.type)) {
      case NodeClass::Primitive: ++prims; break;
      case NodeClass::Operator: ++ops; break;
      case NodeClass::Warp: ++warps; break;
    }
  }
  // An empty scene has no bounds and a zero field.
  Box3 b = t.worldBounds();
  double lipschitz = t.empty() ? 0.0 : t.lipschitz(t.root());
  if (asJson) {
    json::Value o = json::Value::makeObject();
    o.set("file", json::Value::makeString(path));
    o.set("nodes", json::Value::makeNumber(double(t.size())));
    o.set("primitives", json::Value::makeNumber(prims));
    o.set("operators", json::Value::makeNumber(ops));
    o.set("warps", json::Value::makeNumber(warps));
    o.set("depth", json::Value::makeNumber(t.depth()));
    json::Value byType = json::Value::makeObject();
    for (const auto& [k, v] : counts) byType.set(k, json::Value::makeNumber(v));
    o.set("by_type", std::move(byType));
    if (b.isEmpty()) {
      o.set("bounds", json::Value{});
    } else {
      json::Value bounds = json::Value::makeObject();
      bounds.set("min", vecJson(b.lo));
      bounds.set("max", vecJson(b.hi));
      o.set("bounds", std::move(bounds));
    }
    o.set("lipschitz", json::Value::makeNumber(lipschitz));
    std::fputs(json::write(o).c_str(), stdout);
    return 0;
  }
  std::printf("%s: %zu nodes (%d primitives, %d operators, %d warps/transforms), depth %d\n",
              path.c_str(), t.size(), prims, ops, warps, t.depth());
  for (const auto& [k, v] : counts) std::printf("  %-14s %d\n", k.c_str(), v);
  if (b.isEmpty()) std::printf("bounds: empty (the field is 0 everywhere)\n");
  else
    std::printf("bounds: [%g, %g, %g] .. [%g, %g, %g]\n", b.lo.x, b.lo.y, b.lo.z, b.hi.x, b.hi.y, b.hi.z);
  std::printf("lipschitz bound: %g\n", lipschitz);
  return 0;
}

int cmdEval(const std::string& path, int frame, double x, double y, double z, bool asJson, bool reference) {
  Scene s = loadSceneArg(path, frame);
  Vec3 p{x, y, z};
  if (!isFinite(p)) throw Error("the point must be finite");
  FieldSample fs;
  if (reference) {
    fs = ReferenceEvaluator(s.tree).sample(p);
  } else {
    Program prog = Program::compile(s.tree);
    fs = prog.sample(p);
  }
  Color c = ReferenceEvaluator(s.tree).color(p);
  const char* where = fs.value > 0.5 ? "inside" : (fs.value < 0.5 ? "outside" : "on the surface");
  if (asJson) {
    json::Value o = json::Value::makeObject();
    o.set("point", vecJson(p));
    o.set("value", json::Value::makeNumber(fs.value));
    o.set("gradient", vecJson(fs.gradient));
    o.set("color", vecJson(c));
    o.set("inside", json::Value::makeBool(fs.value > 0.5));
    std::fputs(json::write(o).c_str(), stdout);
    return 0;
  }
  std::printf("value %.9g (%s)\ngradient %.9g %.9g %.9g\ncolor %.4g %.4g %.4g\n", fs.value, where,
              fs.gradient.x, fs.gradient.y, fs.gradient.z, c.x, c.y, c.z);
  return 0;
}

}  // namespace

void addInfoCommands(CLI::App& app, Action& action) {
  struct Args {
    std::string scene;
    int frame = 0;
    bool asJson = false, reference = false;
    double x = 0, y = 0, z = 0;
  };
  auto a = std::make_shared<Args>();
  auto* info = app.add_subcommand("info", "Node counts by type, depth, bounds of a scene");
  info->add_option("SCENE", a->scene, "scene file (.json) or script (.py)")->required();
  addFrameOption(info, a->frame);
  info->add_flag("--json", a->asJson, "print JSON");
  info->callback([a, &action] { action = [a] { return cmdInfo(a->scene, a->frame, a->asJson); }; });

  auto* eval = app.add_subcommand("eval", "Field value and gradient at a point");
  eval->add_option("SCENE", a->scene, "scene file (.json) or script (.py)")->required();
  addFrameOption(eval, a->frame);
  eval->add_option("X", a->x)->required();
  eval->add_option("Y", a->y)->required();
  eval->add_option("Z", a->z)->required();
  eval->add_flag("--json", a->asJson, "print JSON");
  eval->add_flag("--reference", a->reference, "use the recursive reference evaluator");
  eval->callback([a, &action] {
    action = [a] { return cmdEval(a->scene, a->frame, a->x, a->y, a->z, a->asJson, a->reference); };
  });
}

namespace {

// Levenshtein distance, for "did you mean" hints.
std::size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// A first argument that is neither a subcommand nor a file the modeler could open (no such
// path, and no scene extension) was meant as a command: the message names it and, when one is
// close, the command it resembles. Empty when `word` may be a scene.
std::string unknownCommandMessage(const CLI::App& app, const std::string& word) {
  if (word.empty() || word[0] == '-') return {};
  std::error_code ec;
  if (std::filesystem::exists(word, ec) || std::filesystem::path(word).has_extension() ||
      word.find('/') != std::string::npos)
    return {};
  std::string best, names;
  std::size_t bestDist = 3;  // at most two edits away
  for (const CLI::App* sub : app.get_subcommands({}))
    if (sub->get_name() == word) return {};  // a command whose own arguments were wrong
  for (const CLI::App* sub : app.get_subcommands({})) {
    const std::string& n = sub->get_name();
    names += (names.empty() ? "" : ", ") + n;
    if (std::size_t d = editDistance(word, n); d < bestDist) bestDist = d, best = n;
  }
  if (!best.empty()) return "unknown command '" + word + "' (did you mean '" + best + "'?)";
  return "unknown command '" + word + "' (the commands are " + names +
         "; a scene to open in the modeler is a .json or .py file)";
}

}  // namespace

// The modeler's options on the top-level command (DESIGN.md: `blot [SCENE]`).
void addModelerOptions(CLI::App& app, gui::ModelerOptions& o) {
  app.add_option("SCENE", o.scene, "scene file (.json) or scene script (.py) to open in the modeler");
  app.add_option("--replay", o.replay, "play a session or stroke file through the modeler, then exit");
  app.add_option("--record", o.record, "record the session (pointer events, UI actions) to this file");
  app.add_option("--screenshot", o.screenshot, "after the replay, write the final frame to this .png");
  app.add_option("--save", o.save, "after the replay, save the scene to this .json");
  app.add_flag("--stay", o.stay, "keep the window open after the replay");
  app.add_flag("--recover", o.recover, "restore the newest recovery file of a session that did not exit cleanly");
  app.add_option("--recovery-file", o.recoveryFile,
                 "autosave/recovery file, locked while this process runs (default: one per process, "
                 "$XDG_STATE_HOME/blot/recovery-<pid>-<start>.json)");
  app.add_option("--autosave", o.autosaveSeconds, "seconds between autosaves of unsaved work (default 5)");
  app.add_option("--headless-out", o.headlessOut, "without a display: folder for the mesh, image and drawing (default blot-out)");
  app.add_option("--width", o.width, "window width (default 1280; a replayed session sets its own)");
  app.add_option("--height", o.height, "window height (default 800)");
  app.add_option("--resolution", o.resolution, "mesh cells along the model's longest side (default 128)");
  // The commands' own --timeout is theirs (each subcommand has its options); this one is the modeler's.
  app.add_option("--timeout", o.scriptTimeout,
                 "seconds a .py scene script the modeler opens may run before it is stopped (default 0: no limit)");
}

int run(int argc, char** argv) {
  CLI::App app{"Blot: a sketch-based implicit modeler (BlobTree fields, meshes, pen-and-ink)\n"
               "With no subcommand, `blot [SCENE]` opens the interactive modeler."};
  app.require_subcommand(0, 1);
  app.set_version_flag("--version", "blot 0.1.0");
  Action action;
  auto modeler = std::make_shared<gui::ModelerOptions>();
  addModelerOptions(app, *modeler);
  addInfoCommands(app, action);
  addMeshCommand(app, action);
  addVdbCommand(app, action);
  addSketchCommand(app, action);
  addRenderCommand(app, action);
  addInkCommand(app, action);
  addStrokes3DCommand(app, action);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version print as CLI11 prints them; errors carry the program's prefix.
    if (e.get_exit_code() == 0) return app.exit(e);
    std::string msg = argc > 1 ? unknownCommandMessage(app, argv[1]) : std::string();
    std::fprintf(stderr, "blot: %s\n", msg.empty() ? e.what() : msg.c_str());
    if (msg.empty()) std::fprintf(stderr, "Run with --help for more information.\n");
    return e.get_exit_code();
  }
  if (!action) {
    if (std::string msg = unknownCommandMessage(app, modeler->scene); !msg.empty()) throw Error(msg);
  }
  if (action) {
    // The modeler's options belong to the top-level command only.
    for (const CLI::Option* o : app.get_options())
      if (o->count() > 0 && o->get_name() != "--help" && o->get_name() != "--version")
        throw Error(o->get_name() + " applies to the modeler (blot [SCENE]), not to the " +
                    app.get_subcommands().front()->get_name() + " command");
    return action();
  }
  return gui::runModeler(*modeler);
}

}  // namespace blot::app
