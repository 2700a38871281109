// blot-vdb: the work of `blot vdb`, the field as an OpenVDB narrow-band level set
// (polygonize/vdb_export.h). A program of its own so that only it loads OpenVDB (and Boost,
// Blosc, ...), whose dynamic loading costs about 60 ms: the blot executable parses
// `blot vdb ...` and replaces itself with this program (app/src/cmd_vdb.cpp), which takes the
// same arguments (vdb_args.h):
//   blot-vdb SCENE -o OUT.vdb [--resolution N] [--frame N] [--timeout S] [--allow-empty] [-q]
// N is the number of voxels along the longest side of the scene's bounds (8..2048, default
// 128). On success one summary line goes to stdout (unless -q); a progress bar goes to stderr
// only when stderr is a terminal. Errors go to stderr as blot's do ("blot: FILE: message", exit
// status 1); nothing is written to OUT on failure.
#include <chrono>
#include <cstdio>
#include <string>

#include "blot/blobtree/error.h"
#include "blot/blobtree/scene.h"
#include "blot/polygonize/vdb_export.h"
#include "commands.h"
#include "progress.h"
#include "report_errors.h"
#include "vdb_args.h"

namespace blot::app {

namespace {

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

int runVdb(int argc, char** argv) {
  CLI::App app{"blot vdb: write the field as an OpenVDB narrow-band level set (.vdb)", "blot vdb"};
  VdbArgs a;
  addVdbOptions(&app, a);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help prints as CLI11 prints it; errors carry the program's prefix, as blot's do.
    if (e.get_exit_code() == 0) return app.exit(e);
    std::fprintf(stderr, "blot: %s\nRun with --help for more information.\n", e.what());
    return e.get_exit_code();
  }
  return cmdVdb(a);
}

}  // namespace

}  // namespace blot::app

int main(int argc, char** argv) {
  return blot::app::runReportingErrors([&] { return blot::app::runVdb(argc, argv); });
}
