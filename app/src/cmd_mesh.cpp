// blot mesh: polygonize a scene and write OBJ, PLY, STL or glTF binary (DESIGN.md, "Command
// line"). N is the number of cells along the longest side of the scene's bounds.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>

#include "blot/blobtree/error.h"
#include "blot/blobtree/json.h"
#include "blot/blobtree/scene.h"
#include "blot/polygonize/export.h"
#include "blot/polygonize/mesh_checks.h"
#include "blot/polygonize/mesher.h"
#include "commands.h"
#include "progress.h"

namespace blot::app {

namespace {

struct MeshArgs {
  std::string scene, out;
  int frame = 0;
  int resolution = 128;
  std::optional<double> cell;
  bool quiet = false, check = false, timings = false, cache = false, allowEmpty = false;
};

int cmdMesh(const MeshArgs& a) {
  using namespace blot::polygonize;
  auto format = meshFormatFromPath(a.out);
  if (!format) throw Error("unknown mesh file extension; use .obj, .ply, .stl or .glb", FileLoc{a.out});
  if (!a.cell) checkResolution(a.resolution, "--resolution");
  if (a.cell && !(*a.cell > 0 && std::isfinite(*a.cell)))
    throw Error("--cell must be a positive cell size in world units (got " + json::formatNumber(*a.cell) + ")");
  refuseOutputOverInputs(a.out, {a.scene}, "blot mesh");
  auto start = std::chrono::steady_clock::now();
  auto lap = [last = start]() mutable {
    auto t = std::chrono::steady_clock::now();
    double ms = std::chrono::duration<double, std::milli>(t - last).count();
    last = t;
    return ms;
  };
  blobtree::Scene scene = loadSceneArg(a.scene, a.frame);
  double tLoad = lap();
  MeshOptions opt;
  opt.resolution = a.resolution;
  opt.cellSize = a.cell.value_or(0.0);
  opt.cache = a.cache;
  // Colours and vertex normals only where the format stores them (STL has facet normals).
  opt.colors = *format != MeshFormat::Stl;
  opt.normals = *format != MeshFormat::Stl;
  ProgressBar bar("meshing", !a.quiet);
  opt.progress = [&](double f) {
    bar.update(f);
    return true;
  };
  Mesher mesher(scene.tree, opt);
  setTaskNote("meshing " + a.scene + (a.cell ? " with --cell " + json::formatNumber(*a.cell)
                                              : " at --resolution " + std::to_string(a.resolution)));
  const Mesh& mesh = mesher.remesh(scene.tree);
  bar.finish();
  double tMesh = lap();
  // The result is checked before the old file is touched: an empty mesh, or one that fails
  // --check, leaves it as it was.
  refuseEmptyResult(mesh.triangleCount() == 0, "the mesh has 0 triangles (the field has no surface inside the scene's bounds)",
                    a.out, a.allowEmpty);
  if (a.check) {
    // Topology of the mesh: the properties the polygonizer promises for closed surfaces.
    TopologyReport t = analyzeTopology(mesh);
    std::printf("check: %zu components, Euler characteristic %ld, genus %ld, %zu boundary edges, "
                "%zu non-manifold edges, %zu misoriented edges, %zu degenerate triangles, volume %.6g\n",
                t.components, t.euler, t.genus(), t.boundaryEdges, t.nonManifoldEdges, t.misorientedEdges,
                t.degenerateTriangles, enclosedVolume(mesh));
    if (!t.watertight() || !t.consistentlyOriented() || t.degenerateTriangles)
      throw Error("not written: the mesh is not a closed, consistently oriented manifold", FileLoc{a.out});
  }
  double tCheck = lap();
  writeMesh(mesh, a.out);
  double tWrite = lap();
  if (a.timings)
    std::printf("timings: load %.1f ms, mesh %.1f ms, check %.1f ms, encode+write %.1f ms\n", tLoad, tMesh, tCheck,
                tWrite);
  double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!a.quiet)
    std::printf("%s: %zu vertices, %zu triangles, cell %.4g, %zu bricks, %.3f s\n", a.out.c_str(),
                mesh.vertexCount(), mesh.triangleCount(), mesher.cellSize(), mesher.stats().bricks, secs);
  return 0;
}

}  // namespace

void addMeshCommand(CLI::App& app, Action& action) {
  auto a = std::make_shared<MeshArgs>();
  auto* cmd = app.add_subcommand("mesh", "Polygonize a scene into OBJ, PLY, STL or GLB");
  cmd->add_option("SCENE", a->scene, "scene file (.json) or script (.py)")->required();
  addFrameOption(cmd, a->frame);
  cmd->add_option("-o,--output", a->out, "output mesh (.obj, .ply, .stl or .glb)")->required();
  auto* res = cmd->add_option("--resolution", a->resolution, "cells along the longest side (default 128)");
  cmd->add_option("--cell", a->cell, "cell size in world units (instead of --resolution)")->excludes(res);
  cmd->add_flag("-q,--quiet", a->quiet, "print nothing on success");
  cmd->add_flag("--timings", a->timings, "print the time of each phase");
  cmd->add_flag("--cache", a->cache, "evaluate through field caches (for comparison; slower for one mesh)");
  cmd->add_flag("--check", a->check, "check and print the mesh's topology first (fails, writing nothing, if not watertight)");
  cmd->add_flag("--allow-empty", a->allowEmpty, kAllowEmptyHelp);
  cmd->callback([a, &action] { action = [a] { return cmdMesh(*a); }; });
}

}  // namespace blot::app
