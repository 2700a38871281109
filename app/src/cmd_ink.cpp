// blot ink: a pen-and-ink drawing of a scene (npr/ink.h) as SVG or PNG.
//   blot ink SCENE -o OUT.{svg,png} [--width W] [--height H] [--stroke-width PX] [--timings] [-q]
// This first version draws the visible silhouettes (traced on the field, hidden lines removed
// by ray casting). On success one summary line goes to stdout (unless -q); nothing is written
// to OUT on failure.
#include <cstdio>
#include <memory>
#include <string>

#include "blot/blobtree/error.h"
#include "blot/blobtree/scene.h"
#include "blot/npr/ink.h"
#include "commands.h"

namespace blot::app {

namespace {

struct InkArgs {
  std::string scene, out;
  int width = 800, height = 600;
  double strokeWidth = 1.5;
  std::size_t particles = 2000;
  std::uint64_t seed = 1;
  bool timings = false, quiet = false, noHatching = false, stipple = false;
};

int cmdInk(const InkArgs& a) {
  const bool svg = endsWith(a.out, ".svg"), png = endsWith(a.out, ".png");
  if (!svg && !png) throw Error("the output of blot ink must be a .svg or .png file", FileLoc{a.out});
  blobtree::Scene scene = blobtree::loadScene(a.scene);
  npr::InkOptions o;
  o.width = a.width, o.height = a.height;
  o.strokeWidth = a.strokeWidth;
  if (a.particles != 0 && (a.particles < npr::kMinParticles || a.particles > npr::kMaxParticles))
    throw Error("--particles must be 0 or between " + std::to_string(npr::kMinParticles) + " and " +
                std::to_string(npr::kMaxParticles) + " (got " + std::to_string(a.particles) + ")");
  o.particles = a.particles;
  o.seed = a.seed;
  o.hatching = !a.noHatching;
  o.stipples = a.stipple;
  npr::InkDrawing d = npr::drawInk(scene, o);
  if (svg) blobtree::writeFileAtomic(a.out, npr::toSvg(d.strokes, d.width, d.height));
  else render::writePng(npr::rasterize(d.strokes, d.width, d.height), a.out);
  const npr::InkStats& s = d.stats;
  if (!a.quiet)
    std::printf("%s: %zu strokes (%zu silhouette traces from %zu seeds), %.3f s\n", a.out.c_str(), s.strokes,
                s.silhouettes.traces, s.silhouettes.seeds, s.totalSeconds);
  if (a.timings)
    std::printf("timings: mesh %.1f ms, particles %.1f ms, silhouettes %.1f ms, creases %.1f ms, hatching %.1f ms, visibility %.1f ms; "
                "%zu particles (%zu silhouette seeds), %zu crease traces, %zu visible and %zu hidden points\n",
                1e3 * s.meshSeconds, 1e3 * s.particleSeconds, 1e3 * s.silhouetteSeconds, 1e3 * s.creaseSeconds, 1e3 * s.hatchSeconds,
                1e3 * s.visibilitySeconds, s.particleCount, s.particleSeeds, s.creases.traces, s.visiblePoints,
                s.hiddenPoints);
  return 0;
}

}  // namespace

void addInkCommand(CLI::App& app, Action& action) {
  auto a = std::make_shared<InkArgs>();
  auto* cmd = app.add_subcommand("ink", "Draw a scene in pen and ink (SVG or PNG)");
  cmd->add_option("SCENE", a->scene, "scene file (.json)")->required();
  cmd->add_option("-o,--output", a->out, "output drawing (.svg or .png)")->required();
  cmd->add_option("--width", a->width, "drawing width in pixels (default 800)");
  cmd->add_option("--height", a->height, "drawing height in pixels (default 600)");
  cmd->add_option("--stroke-width", a->strokeWidth, "pen width in pixels (default 1.5)");
  cmd->add_option("--particles", a->particles, "surface particles that seed the strokes, 0 or 100..100000 (default 2000)");
  cmd->add_option("--seed", a->seed, "random seed of the particles (default 1)");
  cmd->add_flag("--no-hatching", a->noHatching, "no hatching strokes in the dark regions");
  cmd->add_flag("--stipple", a->stipple, "stipple dots in the dark regions (with --no-hatching: stipples alone)");
  cmd->add_flag("--timings", a->timings, "print the time of each stage");
  cmd->add_flag("-q,--quiet", a->quiet, "print nothing on success");
  cmd->callback([a, &action] { action = [a] { return cmdInk(*a); }; });
}

}  // namespace blot::app
