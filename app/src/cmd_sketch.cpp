// blot sketch: replays a stroke file through the sketch pipeline (sketch/sketcher.h) and
// writes the scene.
//   blot sketch STROKES.json -o SCENE.json [--base SCENE.json] [--grid N] [-q]
// --base starts from an existing scene instead of an empty one. On success one summary line
// goes to stdout (unless -q). Errors name the stroke and its place in the file; nothing is
// written to the output on failure.
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>

#include "blot/blobtree/error.h"
#include "blot/blobtree/scene.h"
#include "blot/sketch/sketcher.h"
#include "commands.h"

namespace blot::app {

namespace {

struct SketchArgs {
  std::string strokes, out, base;
  int grid = 128;
  bool quiet = false;
};

int cmdSketch(const SketchArgs& a) {
  if (a.grid < 16 || a.grid > 1024)
    throw Error("--grid must be between 16 and 1024 template nodes (got " + std::to_string(a.grid) + ")");
  requireOutputExtension(a.out, ".json", "blot sketch");
  refuseOutputOverInputs(a.out, {a.strokes, a.base}, "blot sketch");
  auto start = std::chrono::steady_clock::now();
  sketch::StrokeFile strokes = sketch::loadStrokeFile(a.strokes);
  blobtree::Scene scene;
  if (!a.base.empty()) scene = loadSceneArg(a.base, 0);
  sketch::SketchOptions opt;
  opt.grid = a.grid;
  sketch::playStrokes(strokes, scene, opt);
  blobtree::saveScene(scene, a.out);
  double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!a.quiet)
    std::printf("%s: %zu strokes, %zu nodes, %.3f s\n", a.out.c_str(), strokes.strokes.size(),
                scene.tree.size(), secs);
  return 0;
}

}  // namespace

void addSketchCommand(CLI::App& app, Action& action) {
  auto a = std::make_shared<SketchArgs>();
  auto* cmd = app.add_subcommand("sketch", "Replay a stroke file through the sketch pipeline into a scene");
  cmd->add_option("STROKES", a->strokes, "stroke file (.json, format blot-strokes)")->required();
  cmd->add_option("-o,--output", a->out, "output scene file (.json)")->required();
  cmd->add_option("--base", a->base, "scene file or script to sketch onto (default: an empty scene)");
  cmd->add_option("--grid", a->grid, "template grid nodes per primitive, 16..1024 (default 128)");
  cmd->add_flag("-q,--quiet", a->quiet, "print nothing on success");
  cmd->callback([a, &action] { action = [a] { return cmdSketch(*a); }; });
}

}  // namespace blot::app
