// blot render: a ray-traced image of a scene (render/renderer.h), of its mesh or, with
// --exact, of its exact field.
//   blot render SCENE -o OUT.png [--width W] [--height H] [--exact] [--resolution N]
//               [--ao N] [--no-shadows] [--supersample N] [--transparent]
//               [--background R,G,B] [--passes depth,normal] [-q]
// The scene's camera and lights are used (a default three-light set when it has none). On
// success one summary line goes to stdout (unless -q); a progress bar goes to stderr only on a
// terminal. Nothing is written to OUT on failure.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "blot/blobtree/error.h"
#include "blot/blobtree/scene.h"
#include "blot/polygonize/mesher.h"
#include "blot/render/image.h"
#include "blot/render/renderer.h"
#include "commands.h"
#include "progress.h"

namespace blot::app {

namespace {

struct RenderArgs {
  std::string scene, out, background, passes;
  int frame = 0;
  int width = 800, height = 600, resolution = 192, ao = 8, supersample = 1;
  bool exact = false, noShadows = false, quiet = false, transparent = false;
};

// "R,G,B", each in [0, 1], the colour as it shows in the image (sRGB-encoded), as linear RGB.
render::Vec3 parseBackground(const std::string& text) {
  const std::string bad = "--background must be R,G,B with each between 0 and 1 (got '" + text + "')";
  double c[3];
  std::size_t at = 0;
  for (int i = 0; i < 3; ++i) {
    const std::size_t end = i < 2 ? text.find(',', at) : text.size();
    if (end == std::string::npos) throw Error(bad);
    const std::string part = text.substr(at, end - at);
    char* stop = nullptr;
    c[i] = std::strtod(part.c_str(), &stop);
    if (part.empty() || *stop != 0 || !(c[i] >= 0 && c[i] <= 1)) throw Error(bad);
    at = end + 1;
  }
  return render::linearFromSrgb({c[0], c[1], c[2]});
}

// The passes' files beside OUT.png: OUT.depth.png, OUT.normal.png.
std::string passPath(const std::string& out, const std::string& pass) {
  return out.substr(0, out.size() - 4) + "." + pass + ".png";
}

int cmdRender(const RenderArgs& a) {
  requireOutputExtension(a.out, ".png", "blot render");
  polygonize::checkResolution(a.resolution, "--resolution");
  bool depthPass = false, normalPass = false;
  for (std::size_t at = 0; !a.passes.empty() && at <= a.passes.size();) {
    std::size_t end = std::min(a.passes.find(',', at), a.passes.size());
    const std::string p = a.passes.substr(at, end - at);
    if (p == "depth") depthPass = true;
    else if (p == "normal") normalPass = true;
    else throw Error("--passes takes depth and normal, separated by commas (got '" + p + "')");
    at = end + 1;
  }
  std::vector<std::string> outputs{a.out};
  if (depthPass) outputs.push_back(passPath(a.out, "depth"));
  if (normalPass) outputs.push_back(passPath(a.out, "normal"));
  for (const std::string& out : outputs) refuseOutputOverInputs(out, {a.scene}, "blot render");
  blobtree::Scene scene = loadSceneArg(a.scene, a.frame);
  render::RenderOptions o;
  if (!a.background.empty()) o.backgroundTop = o.backgroundBottom = parseBackground(a.background);
  o.transparent = a.transparent;
  o.passes = depthPass || normalPass;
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
  // Every file encoded before any is written: a failure writes none.
  std::vector<std::string> bytes{render::encodePng(img)};
  std::pair<double, double> range{0, 1};
  if (depthPass) {
    range = render::depthRange(scene.tree.worldBounds(), view::View{a.width, a.height, scene.camera});
    bytes.push_back(render::encodeDepthPng(img, range.first, range.second));
  }
  if (normalPass) bytes.push_back(render::encodeNormalPng(img));
  for (std::size_t i = 0; i < outputs.size(); ++i) blobtree::writeFileAtomic(outputs[i], bytes[i]);
  bar.finish();
  if (!a.quiet) {
    double mrays = double(st.primaryRays + st.shadowRays + st.aoRays) / 1e6;
    std::printf("%s: %dx%d, %s, build %.3f s, render %.3f s (%.2f M rays, %.1f M rays/s)\n", a.out.c_str(), img.width,
                img.height, a.exact ? "exact field" : "mesh", st.buildSeconds, st.renderSeconds, mrays,
                st.renderSeconds > 0 ? mrays / st.renderSeconds : 0.0);
    if (depthPass)
      std::printf("%s: depth %g..%g (camera space) as 0..65535\n", outputs[1].c_str(), range.first, range.second);
    if (normalPass) std::printf("%s: camera-space normals\n", outputs.back().c_str());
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
  cmd->add_flag("--transparent", a->transparent, "transparent background: RGBA with the model's coverage as alpha");
  cmd->add_option("--background", a->background, "flat background colour R,G,B (each 0..1, as shown)");
  cmd->add_option("--passes", a->passes,
                  "also write OUT.depth.png (16-bit camera-space depth) and/or OUT.normal.png: depth,normal");
  cmd->add_flag("-q,--quiet", a->quiet, "print nothing on success");
  cmd->callback([a, &action] { action = [a] { return cmdRender(*a); }; });
}

}  // namespace blot::app
