// The blot subcommands. Each command file adds its subcommand to the CLI11 app and, through a
// callback, sets `action` to the work to run once parsing succeeds.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <initializer_list>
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

// What the running command is building and how big, for the out-of-memory message
// (main.cpp): "meshing s.json at 4096 cells along the longest side".
void setTaskNote(std::string note);
const std::string& taskNote();

// Parses the command line and runs a subcommand; returns the process exit status.
int run(int argc, char** argv);

// SCENE arguments are scene files (.json) or scene scripts (.py, run in the embedded Python
// interpreter with blot.frame = --frame N; docs/python.md).
void addFrameOption(CLI::App* cmd, int& frame);
double scriptTimeout();  // the --timeout given with addFrameOption's options (0: no limit)
blobtree::Scene loadSceneArg(const std::string& path, int frame);

// Whether a path has an extension (".png"), in any case: output formats are chosen by
// extension, and "OUT.PNG" is a PNG as "OUT.GLB" is a glTF binary.
bool hasExtension(const std::string& path, const std::string& ext);

// Output checks every command makes before it touches its output file (output_checks.cpp):
// - an output with the wrong extension for `command` (`ext`, e.g. ".json");
void requireOutputExtension(const std::string& out, const std::string& ext, const std::string& command);
// - an output that is one of the command's inputs (same file through any link);
void refuseOutputOverInputs(const std::string& out, std::initializer_list<std::string> inputs,
                            const std::string& command);
// - a result with nothing in it (`what`: "the mesh has 0 triangles"), unless --allow-empty.
void refuseEmptyResult(bool empty, const std::string& what, const std::string& out, bool allowEmpty);
inline constexpr const char* kAllowEmptyHelp = "write the output even when it is empty (no triangles, strokes or voxels)";

}  // namespace blot::app
