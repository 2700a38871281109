// blot vdb: the field as an OpenVDB narrow-band level set (polygonize/vdb_export.h).
//   blot vdb SCENE -o OUT.vdb [--resolution N] [-q]
// N is the number of voxels along the longest side of the scene's bounds (8..2048, default
// 128). On success one summary line goes to stdout (unless -q); a progress bar goes to stderr
// only when stderr is a terminal. Errors throw blot::Error (main prints "blot: FILE: message");
// nothing is written to OUT on failure.
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>

#include "blot/blobtree/error.h"
#include "blot/blobtree/scene.h"
#include "blot/polygonize/vdb_export.h"
#include "commands.h"
#include "progress.h"

namespace blot::app {

namespace {

struct VdbArgs {
  std::string scene, out;
  int frame = 0;
  int resolution = polygonize::kVdbDefaultResolution;
  bool quiet = false, allowEmpty = false;
};

int cmdVdb(const VdbArgs& a) {
  using namespace blot::polygonize;
  if (a.resolution < kVdbMinResolution || a.resolution > kVdbMaxResolution)
    throw Error("--resolution must be between " + std::to_string(kVdbMinResolution) + " and " +
                std::to_string(kVdbMaxResolution) + " voxels along the longest side (got " +
                std::to_string(a.resolution) + ")");
  if (!hasVdbExtension(a.out))
    throw Error("the output of blot vdb must be a .vdb file", FileLoc{a.out});
  refuseOutputOverInputs(a.out, {a.scene}, "blot vdb");
  auto start = std::chrono::steady_clock::now();
  blobtree::Scene scene = loadSceneArg(a.scene, a.frame);

  VdbOptions opt;
  opt.resolution = a.resolution;
  opt.sourceScene = a.scene;
  ProgressBar bar("vdb", !a.quiet);  // draws only when stderr is a terminal
  // Building is most of the work; the write takes the last few percent.
  opt.progress = [&bar](double f) {
    bar.update(0.95 * f);
    return true;
  };
  setTaskNote("building the level set of " + a.scene + " at --resolution " + std::to_string(a.resolution));
  VdbGrid grid = buildVdbGrid(scene.tree, opt);
  refuseEmptyResult(grid.stats().activeVoxels == 0, "the level set has no active voxels (the field has no surface)",
                    a.out, a.allowEmpty);
  grid.write(a.out);
  bar.finish();
  double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const VdbStats& s = grid.stats();
  if (!a.quiet)
    std::printf("%s: %llu active voxels in %llu leaves, voxel size %.4g, resolution %d, %.3f s\n",
                a.out.c_str(), static_cast<unsigned long long>(s.activeVoxels),
                static_cast<unsigned long long>(s.leaves), s.voxelSize, s.resolution, secs);
  return 0;
}

}  // namespace

void addVdbCommand(CLI::App& app, Action& action) {
  auto a = std::make_shared<VdbArgs>();
  auto* cmd =
      app.add_subcommand("vdb", "Write the field as an OpenVDB narrow-band level set (.vdb)");
  cmd->add_option("SCENE", a->scene, "scene file (.json) or script (.py)")->required();
  addFrameOption(cmd, a->frame);
  cmd->add_option("-o,--output", a->out, "output file (.vdb)")->required();
  cmd->add_option("--resolution", a->resolution,
                  "voxels along the longest side of the scene's bounds, 8..2048 (default 128)");
  cmd->add_flag("--allow-empty", a->allowEmpty, kAllowEmptyHelp);
  cmd->add_flag("-q,--quiet", a->quiet, "print nothing on success");
  cmd->callback([a, &action] { action = [a] { return cmdVdb(*a); }; });
}

}  // namespace blot::app
