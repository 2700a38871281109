// blot ink: a pen-and-ink drawing of a scene (npr/ink.h) as SVG or PNG.
//   blot ink SCENE -o OUT.{svg,png} [--width W] [--height H] [--particles N] [--seed S] [style options]
// The scene's `style` object sets the pen-and-ink parameters; options given on the command
// line override it. Progress goes to stderr on a terminal; on success one summary line goes to
// stdout (unless -q); nothing is written to OUT on failure.
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "blot/blobtree/error.h"
#include "blot/blobtree/scene.h"
#include "blot/npr/ink.h"
#include "commands.h"
#include "progress.h"

namespace blot::app {

namespace {

struct InkArgs {
  std::string scene, out;
  int frame = 0;
  int width = 800, height = 600;
  // Style options: unset ones keep the scene's style (or the defaults).
  std::optional<double> strokeWidth, taper;
  // Signed, so that a negative value is refused with the number typed (not wrapped around).
  std::optional<long long> particles, seed;
  std::optional<std::string> hiddenLines, hatchDirection, hatchMeasure, widthBy;
  bool timings = false, quiet = false, allowEmpty = false, noHatching = false, stipple = false, noCreases = false, crossHatch = false;
};

int cmdInk(const InkArgs& a) {
  const bool svg = hasExtension(a.out, ".svg"), png = hasExtension(a.out, ".png");
  if (!svg && !png) throw Error("the output of blot ink must be a .svg or .png file", FileLoc{a.out});
  refuseOutputOverInputs(a.out, {a.scene}, "blot ink");
  blobtree::Scene scene = loadSceneArg(a.scene, a.frame);
  npr::InkOptions o;
  npr::applyStyle(scene.style, o, a.scene);
  o.width = a.width, o.height = a.height;
  if (a.strokeWidth) o.style.width = *a.strokeWidth;
  if (a.taper) o.style.taper = *a.taper;
  if (a.particles) {
    if (*a.particles != 0 && (*a.particles < (long long)npr::kMinParticles || *a.particles > (long long)npr::kMaxParticles))
      throw Error("--particles must be 0 or between " + std::to_string(npr::kMinParticles) + " and " +
                  std::to_string(npr::kMaxParticles) + " (got " + std::to_string(*a.particles) + ")");
    o.particles = std::size_t(*a.particles);
  }
  if (a.seed) {
    if (*a.seed < 0) throw Error("--seed must be a non-negative integer (got " + std::to_string(*a.seed) + ")");
    o.seed = std::uint64_t(*a.seed);
  }
  if (a.noHatching) o.hatching = false;
  if (a.stipple) o.stipples = true;
  if (a.noCreases) o.creases = false;
  if (a.crossHatch) o.hatchOptions.crossHatch = true;
  try {
    if (a.hiddenLines) o.visibility.method = npr::parseHiddenLineMethod(*a.hiddenLines);
    if (a.hatchDirection) o.hatchOptions.direction = npr::parseHatchDirection(*a.hatchDirection);
    if (a.hatchMeasure) o.hatchOptions.measure = npr::parseHatchMeasure(*a.hatchMeasure);
    if (a.widthBy) o.style.widthBy = npr::parseWidthBy(*a.widthBy);
  } catch (const Error& e) {
    throw Error("blot ink: " + e.message());
  }
  setTaskNote("drawing " + a.scene + " in ink at " + std::to_string(o.width) + "x" + std::to_string(o.height) +
              " with " + std::to_string(o.particles) + " particles");
  ProgressBar bar("ink", !a.quiet);
  o.progress = [&bar](const char*, double f) { bar.update(f); };
  npr::InkDrawing d = npr::drawInk(scene, o);
  bar.finish();
  refuseEmptyResult(d.strokes.empty(), "the drawing has no strokes (nothing of the model is in view)", a.out,
                    a.allowEmpty);
  if (svg) blobtree::writeFileAtomic(a.out, npr::toSvg(d.strokes, d.width, d.height));
  else render::writePng(npr::rasterize(d.strokes, d.width, d.height), a.out);
  const npr::InkStats& s = d.stats;
  if (!a.quiet)
    std::printf("%s: %zu strokes (%zu silhouette traces from %zu seeds), %.3f s\n", a.out.c_str(), s.strokes,
                s.silhouettes.traces, s.silhouettes.seeds, s.totalSeconds);
  if (a.timings)
    std::printf("timings: mesh %.1f ms, particles %.1f ms, silhouettes %.1f ms, creases %.1f ms, hatching %.1f ms, "
                "hidden lines (%s) %.1f ms; %zu particles (%zu silhouette seeds), %zu crease traces, %zu hatching "
                "strokes, %zu stipples, %zu visible and %zu hidden points\n",
                1e3 * s.meshSeconds, 1e3 * s.particleSeconds, 1e3 * s.silhouetteSeconds, 1e3 * s.creaseSeconds,
                1e3 * s.hatchSeconds, npr::toString(o.visibility.method).c_str(), 1e3 * s.visibilitySeconds,
                s.particleCount, s.particleSeeds, s.creases.traces, s.hatching.strokes + s.hatching.crossStrokes,
                s.stipples, s.visiblePoints, s.hiddenPoints);
  return 0;
}

}  // namespace

void addInkCommand(CLI::App& app, Action& action) {
  auto a = std::make_shared<InkArgs>();
  auto* cmd = app.add_subcommand("ink", "Draw a scene in pen and ink (SVG or PNG)");
  cmd->add_option("SCENE", a->scene, "scene file (.json) or script (.py)")->required();
  addFrameOption(cmd, a->frame);
  cmd->add_option("-o,--output", a->out, "output drawing (.svg or .png)")->required();
  cmd->add_option("--width", a->width, "drawing width in pixels (default 800)");
  cmd->add_option("--height", a->height, "drawing height in pixels (default 600)");
  cmd->add_option("--particles", a->particles, "surface particles that seed the strokes, 0 or 100..100000 (default 2000)");
  cmd->add_option("--seed", a->seed, "random seed of the particles and strokes (default 1)");
  cmd->add_option("--stroke-width", a->strokeWidth, "pen width in pixels (default 1.5)");
  cmd->add_option("--taper", a->taper, "fraction of an open stroke's length over which each end thins, 0..0.5 (default 0.15)");
  cmd->add_option("--width-by", a->widthBy, "what scales stroke widths: none, depth or tone (default none)");
  cmd->add_option("--hidden-lines", a->hiddenLines, "hidden-line removal: mesh (rays against the mesh, default), field (rays on the exact field) or surfels (particle depth buffer)");
  cmd->add_option("--hatch-direction", a->hatchDirection, "hatching along max or min principal curvature, or the contour direction (default max)");
  cmd->add_option("--hatch-measure", a->hatchMeasure, "what picks hatched particles: tone, curvature, depth or silhouette (default tone)");
  cmd->add_flag("--cross-hatch", a->crossHatch, "a second hatching layer across the first where the measure is high");
  cmd->add_flag("--no-hatching", a->noHatching, "no hatching strokes");
  cmd->add_flag("--no-creases", a->noCreases, "no crease strokes");
  cmd->add_flag("--stipple", a->stipple, "stipple dots where the measure is high (with --no-hatching: stipples alone)");
  cmd->add_flag("--timings", a->timings, "print the time of each stage");
  cmd->add_flag("--allow-empty", a->allowEmpty, kAllowEmptyHelp);
  cmd->add_flag("-q,--quiet", a->quiet, "print nothing on success");
  cmd->callback([a, &action] { action = [a] { return cmdInk(*a); }; });
}

}  // namespace blot::app
