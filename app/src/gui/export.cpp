// File ▸ Export: the model's mesh (polygonize::writeMesh: OBJ, PLY, STL or glTF by the
// extension), a ray-traced image (render::renderScene, PNG) and a pen-and-ink drawing
// (npr::drawInk, SVG or PNG) from the current view, at the window's size.
#include <filesystem>

#include "blot/blobtree/error.h"
#include "blot/blobtree/scene.h"
#include "blot/npr/ink.h"
#include "blot/polygonize/export.h"
#include "blot/polygonize/mesher.h"
#include "blot/render/renderer.h"
#include "modeler.h"

namespace blot::app::gui {

void Modeler::exportFile(const UiAction& a) {
  if (doc_.tree().empty()) throw Error("there is no model to export yet");
  // The scene as shown: the current view is its camera.
  blobtree::Scene scene = doc_.scene();
  scene.camera = camera_.camera();
  const std::string ext = std::filesystem::path(a.text).extension().string();
  if (a.action == "export-mesh") {
    // The mesh on screen when it is current, else a fresh one at the same resolution.
    polygonize::Mesh fresh;
    const polygonize::Mesh* m = shownMesh_.get();
    if (!m || shownGeneration_ != requestedGeneration_) {
      polygonize::MeshOptions mo;
      mo.resolution = opt_.resolution;
      fresh = polygonize::polygonize(doc_.tree(), mo);
      m = &fresh;
    }
    polygonize::writeMesh(*m, a.text);
    setStatus("Exported the mesh to " + a.text + " (" + std::to_string(m->triangleCount()) + " triangles).");
  } else if (a.action == "export-image" || a.action == "export-image-transparent") {
    if (ext != ".png") throw Error("an image is exported as .png", FileLoc{a.text});
    render::RenderOptions ro;
    ro.transparent = a.action == "export-image-transparent";
    ro.width = window_.width(), ro.height = window_.height();
    ro.meshResolution = opt_.resolution;
    render::writePng(render::renderScene(scene, ro, nullptr, a.text), a.text);
    setStatus("Exported a rendered image to " + a.text + ".");
  } else if (a.action == "export-ink") {
    if (ext != ".svg" && ext != ".png") throw Error("a pen-and-ink drawing is exported as .svg or .png", FileLoc{a.text});
    npr::InkOptions io;
    io.width = window_.width(), io.height = window_.height();
    io.meshResolution = opt_.resolution;
    npr::applyStyle(scene.style, io, doc_.path().empty() ? "<scene>" : doc_.path());
    npr::InkDrawing d = npr::drawInk(scene, io);
    if (ext == ".svg") blobtree::writeFileAtomic(a.text, npr::toSvg(d.strokes, d.width, d.height));
    else render::writePng(npr::rasterize(d.strokes, d.width, d.height), a.text);
    setStatus("Exported a pen-and-ink drawing to " + a.text + " (" + std::to_string(d.strokes.size()) + " strokes).");
  }
}

}  // namespace blot::app::gui
