// blot render: a ray-traced image of a scene (render/renderer.h), of its mesh or, with
// --exact, of its exact field.
//   blot render SCENE -o OUT.png [--width W] [--height H] [--exact] [--resolution N]
//               [--ao N] [--no-shadows] [--supersample N] [-q]
// The scene's camera and lights are used (a default three-light set when it has none). On
// success one summary line goes to stdout (unless -q); a progress bar goes to stderr only on a
// terminal. Nothing is written to OUT on failure.
#include <cstdio>
#include <memory>
#include <string>

#include "blot/blobtree/error.h"
#include "blot/blobtree/scene.h"
#include "blot/polygonize/mesher.h"
#include "blot/render/renderer.h"
#include "commands.h"
#include "progress.h"

namespace blot::app {

namespace {

struct RenderArgs {
  std::string scene, out;
  int frame = 0;
  int width = 800, height = 600, resolution = 192, ao = 8, supersample = 1;
  bool exact = false, noShadows = false, quiet = false;
};

int cmdRender(const RenderArgs& a) {
  requireOutputExtension(a.out, ".png", "blot render");
  refuseOutputOverInputs(a.out, {a.scene}, "blot render");
  polygonize::checkResolution(a.resolution, "--resolution");
  blobtree::Scene scene = loadSceneArg(a.scene, a.frame);
  render::RenderOptions o;
  o.width = a.width, o.height = a.height;
  o.exact = a.exact;
  o.meshResolution = a.resolution;
  o.aoSamples = a.ao;
  o.shadows = !a.noShadows;
  o.supersample = a.supersample;
  setTaskNote("rendering " + a.scene + " at " + std::to_string(a.width) + "x" + std::to_string(a.height) +
              (a.exact ? " on the exact field" : " from a mesh at --resolution " + std::to_string(a.resolution)));
  ProgressBar bar("render", !a.quiet);
  o.progress = [&bar](double f) {
    bar.update(f);
    return true;
  };
  render::RenderStats st;
  render::Image img = render::renderScene(scene, o, &st, a.scene);
  render::writePng(img, a.out);
  bar.finish();
  if (!a.quiet) {
    double mrays = double(st.primaryRays + st.shadowRays + st.aoRays) / 1e6;
    std::printf("%s: %dx%d, %s, build %.3f s, render %.3f s (%.2f M rays, %.1f M rays/s)\n", a.out.c_str(), img.width,
                img.height, a.exact ? "exact field" : "mesh", st.buildSeconds, st.renderSeconds, mrays,
                st.renderSeconds > 0 ? mrays / st.renderSeconds : 0.0);
  }
  return 0;
}

}  // namespace

void addRenderCommand(CLI::App& app, Action& action) {
  auto a = std::make_shared<RenderArgs>();
  auto* cmd = app.add_subcommand("render", "Ray-trace an image of a scene (its mesh, or its exact field)");
  cmd->add_option("SCENE", a->scene, "scene file (.json) or script (.py)")->required();
  addFrameOption(cmd, a->frame);
  cmd->add_option("-o,--output", a->out, "output image (.png)")->required();
  cmd->add_option("--width", a->width, "image width in pixels (default 800)");
  cmd->add_option("--height", a->height, "image height in pixels (default 600)");
  cmd->add_flag("--exact", a->exact, "trace the exact field instead of the mesh");
  cmd->add_option("--resolution", a->resolution, "mesh cells along the longest side (default 192)");
  cmd->add_option("--ao", a->ao, "ambient-occlusion rays per pixel, 0..256 (default 8)");
  cmd->add_flag("--no-shadows", a->noShadows, "no shadow rays");
  cmd->add_option("--supersample", a->supersample, "N x N samples per pixel, 1..8 (default 1)");
  cmd->add_flag("-q,--quiet", a->quiet, "print nothing on success");
  cmd->callback([a, &action] { action = [a] { return cmdRender(*a); }; });
}

}  // namespace blot::app
