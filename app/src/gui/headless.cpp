#include "headless.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <system_error>

#include "blot/blobtree/error.h"
#include "blot/blobtree/scene.h"
#include "blot/npr/ink.h"
#include "blot/python/script.h"
#include "blot/polygonize/export.h"
#include "blot/polygonize/mesher.h"
#include "blot/render/renderer.h"

namespace blot::app::gui {

namespace fs = std::filesystem;

std::string noDisplayReason() {
  const char* x = std::getenv("DISPLAY");
  const char* w = std::getenv("WAYLAND_DISPLAY");
  if ((x && *x) || (w && *w)) return {};
  return "no display ($DISPLAY and $WAYLAND_DISPLAY are empty)";
}

int writeHeadless(const std::string& scenePath, const std::string& dir, const std::string& why, int resolution,
                  double scriptTimeout) {
  if (scenePath.empty())
    throw Error(why + "; give a scene (blot SCENE.json) to write its mesh, image and pen-and-ink drawing instead, "
                      "or run the modeler under xvfb-run");
  // 1. Load, mesh, render and draw first: a scene that fails any of them, or has no surface,
  //    writes nothing (not even the folder).
  python::ScriptOptions so;
  so.timeoutSeconds = scriptTimeout;
  blobtree::Scene scene = python::loadSceneOrScript(scenePath, so);  // a .py script is evaluated
  polygonize::MeshOptions mo;
  mo.resolution = resolution;
  polygonize::Mesh mesh = polygonize::polygonize(scene.tree, mo);
  if (mesh.triangleCount() == 0)
    throw Error(why + "; the scene has no surface to mesh, render or draw, so nothing was written", FileLoc{scenePath});
  render::RenderOptions ro;
  ro.width = 800, ro.height = 600;
  ro.meshResolution = resolution;
  render::Image image = render::renderScene(scene, ro, nullptr, scenePath);
  npr::InkOptions io;
  io.width = 800, io.height = 600;
  npr::InkDrawing d = npr::drawInk(scene, io);
  // 2. Then the files: the mesh as `blot mesh` writes it, the ray-traced image of the mesh
  //    from the scene's camera and the pen-and-ink drawing.
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Error("cannot create the folder: " + ec.message(), FileLoc{dir});
  const std::string stem = fs::path(scenePath).stem().string();
  const fs::path base = fs::path(dir);
  const std::string plyPath = (base / (stem + ".ply")).string();
  const std::string pngPath = (base / (stem + ".png")).string();
  const std::string svgPath = (base / (stem + "_ink.svg")).string();
  polygonize::writeMesh(mesh, plyPath);
  render::writePng(image, pngPath);
  blobtree::writeFileAtomic(svgPath, npr::toSvg(d.strokes, d.width, d.height));
  std::printf("blot: %s; wrote the mesh, an image and a pen-and-ink drawing of %s instead:\n  %s (%zu triangles)\n  %s\n  %s (%zu strokes)\n",
              why.c_str(), scenePath.c_str(), plyPath.c_str(), mesh.triangleCount(), pngPath.c_str(), svgPath.c_str(),
              d.strokes.size());
  return 0;
}

}  // namespace blot::app::gui
