// The arguments of `blot vdb`, shared by the blot executable (which parses them for its help
// and errors and then runs the blot-vdb helper with them, cmd_vdb.cpp) and by blot-vdb itself
// (app/vdb/blot_vdb.cpp), so that both accept exactly the same command line.
//   blot vdb SCENE -o OUT.vdb [--resolution N] [--frame N] [--timeout S] [--allow-empty] [-q]
#pragma once

#include <string>

#include "blot/polygonize/vdb_export.h"
#include "commands.h"

namespace blot::app {

struct VdbArgs {
  std::string scene, out;
  int frame = 0;
  int resolution = polygonize::kVdbDefaultResolution;
  bool quiet = false, allowEmpty = false;
};

// The options and positionals of the vdb command on `cmd`, read into `a`.
inline void addVdbOptions(CLI::App* cmd, VdbArgs& a) {
  cmd->add_option("SCENE", a.scene, "scene file (.json) or script (.py)")->required();
  addFrameOption(cmd, a.frame);
  cmd->add_option("-o,--output", a.out, "output file (.vdb)")->required();
  cmd->add_option("--resolution", a.resolution,
                  "voxels along the longest side of the scene's bounds, 8..2048 (default 128)");
  cmd->add_flag("--allow-empty", a.allowEmpty, kAllowEmptyHelp);
  cmd->add_flag("-q,--quiet", a.quiet, "print nothing on success");
}

// The name of the helper program, in the blot executable's folder.
inline constexpr const char* kVdbHelperName = "blot-vdb";

}  // namespace blot::app
