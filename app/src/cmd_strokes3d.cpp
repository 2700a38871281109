// blot strokes3d: 3D strokes (as VR drawing tools export them) into a scene of polyline tubes
// or surface patches, grouped by voting over a spatial grid (sketch/strokes3d.h,
// sketch/patch_fit.h; docs/strokes3d-format.md).
//   blot strokes3d STROKES3D.json -o SCENE.json [--fit tubes|patches] [--base SCENE.json]
//                  [--min-votes F] [-q]
// On success one summary line goes to stdout (unless -q); nothing is written on failure.
#include <cstdio>
#include <memory>
#include <string>

#include "blot/blobtree/error.h"
#include "blot/blobtree/scene.h"
#include "blot/sketch/strokes3d.h"
#include "commands.h"

namespace blot::app {

namespace {

struct Strokes3DArgs {
  std::string strokes, out, base;
  double minVotes = 0.2;
  std::string fit = "tubes";
  bool quiet = false;
};

int cmdStrokes3D(const Strokes3DArgs& a) {
  if (!(a.minVotes > 0 && a.minVotes <= 1)) throw Error("--min-votes must be in (0, 1]");
  if (a.fit != "tubes" && a.fit != "patches") throw Error("--fit must be tubes or patches, not \"" + a.fit + "\"");
  requireOutputExtension(a.out, ".json", "blot strokes3d");
  refuseOutputOverInputs(a.out, {a.strokes, a.base}, "blot strokes3d");
  const sketch::Strokes3DFile f = sketch::loadStrokes3D(a.strokes);
  blobtree::Scene base;
  if (!a.base.empty()) base = loadSceneArg(a.base, 0);
  sketch::GroupingOptions go;
  go.minVotes = a.minVotes;
  go.fit = a.fit == "patches" ? sketch::StrokeFit::Patches : sketch::StrokeFit::Tubes;
  sketch::StrokesScene made;
  try {
    made = sketch::strokesScene(f, a.base.empty() ? nullptr : &base, go);
  } catch (const Error& e) {
    throw Error(e.message(), FileLoc{a.strokes});
  }
  const blobtree::Scene& scene = made.scene;
  blobtree::saveScene(scene, a.out);
  if (a.quiet) return 0;
  std::printf("%s: %zu strokes in %zu groups, %zu nodes\n", a.out.c_str(), f.strokes.size(), made.groups.size(),
              scene.tree.size());
  if (go.fit == sketch::StrokeFit::Patches)
    for (std::size_t g = 0; g < made.groups.size(); ++g) {
      const sketch::StrokeGroup& grp = made.groups[g];
      if (grp.patch != blobtree::kNoNode) {
        const blobtree::Node& n = scene.tree.node(grp.patch);
        if (grp.fitError < 0)
          std::printf("  group %zu: a patch of %zu strokes (%g x %g Bézier patches), unchanged\n", g + 1, grp.strokes.size(),
                      n.patch_cols - 3, n.patch_rows - 3);
        else
          std::printf("  group %zu: a patch of %zu strokes (%g x %g Bézier patches, every sample within %.3g)\n", g + 1,
                      grp.strokes.size(), n.patch_cols - 3, n.patch_rows - 3, grp.fitError);
      } else if (!grp.strokes.empty()) {
        std::printf("  group %zu: stays tubes: %s\n", g + 1, grp.tubesBecause.c_str());
      }
    }
  return 0;
}

}  // namespace

void addStrokes3DCommand(CLI::App& app, Action& action) {
  auto a = std::make_shared<Strokes3DArgs>();
  auto* cmd = app.add_subcommand("strokes3d", "Turn a file of 3D strokes into grouped tubes or surface patches");
  cmd->add_option("STROKES3D", a->strokes, "3D stroke file (.json, format blot-strokes3d)")->required();
  cmd->add_option("-o,--output", a->out, "output scene file (.json)")->required();
  cmd->add_option("--fit", a->fit, "what a group becomes: tubes (each stroke a tube, the default) or patches (one smooth surface fitted to the group's strokes)");
  cmd->add_option("--base", a->base, "scene whose root union's children are existing groups");
  cmd->add_option("--min-votes", a->minVotes, "fraction of a stroke's samples that must fall in a group's buffer zone to join it (default 0.2)");
  cmd->add_flag("-q,--quiet", a->quiet, "print nothing on success");
  cmd->callback([a, &action] { action = [a] { return cmdStrokes3D(*a); }; });
}

}  // namespace blot::app
