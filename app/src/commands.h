// The blot subcommands. Each command file adds its subcommand to the CLI11 app and, through a
// callback, sets `action` to the work to run once parsing succeeds.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>

#include "blot/blobtree/scene.h"

namespace blot::app {

using Action = std::function<int()>;

void addInfoCommands(CLI::App& app, Action& action);  // info, eval (commands.cpp)
void addMeshCommand(CLI::App& app, Action& action);   // mesh (cmd_mesh.cpp)
void addVdbCommand(CLI::App& app, Action& action);    // vdb (cmd_vdb.cpp)
void addSketchCommand(CLI::App& app, Action& action); // sketch (cmd_sketch.cpp)
void addRenderCommand(CLI::App& app, Action& action); // render (cmd_render.cpp)
void addInkCommand(CLI::App& app, Action& action);    // ink (cmd_ink.cpp)
void addStrokes3DCommand(CLI::App& app, Action& action);  // strokes3d (cmd_strokes3d.cpp)

// Parses the command line and runs a subcommand; returns the process exit status.
int run(int argc, char** argv);

// SCENE arguments are scene files (.json) or scene scripts (.py, run in the embedded Python
// interpreter with blot.frame = --frame N; docs/python.md).
void addFrameOption(CLI::App* cmd, int& frame);
blobtree::Scene loadSceneArg(const std::string& path, int frame);

// Whether a path ends with a suffix (output formats are chosen by extension).
inline bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace blot::app
