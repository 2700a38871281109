// Drawing the model with OpenGL 3.3 core: the polygonizer's mesh with its per-vertex colours
// under a simple two-light Lambert + ambient shader in camera space (a key light from the
// upper left, a fill from the right), over the renderer's vertical background gradient.
// Colours are linear; the shader encodes sRGB, as render::writePng does.
#pragma once

#include <cstddef>

#include "blot/polygonize/mesh.h"
#include "gl.h"
#include "view_camera.h"

namespace blot::app::gui {

class MeshView {
 public:
  MeshView();  // needs a current GL context; throws blot::Error if a shader fails
  ~MeshView();
  MeshView(const MeshView&) = delete;
  MeshView& operator=(const MeshView&) = delete;

  // Uploads a mesh (replacing the one shown). Meshes without normals or colours get flat
  // grey and normals from the triangles.
  void upload(const polygonize::Mesh& mesh);
  std::size_t triangles() const { return indexCount_ / 3; }

  // Draws the background and the mesh into the current framebuffer (size in pixels).
  void draw(const ViewCamera& camera, const blobtree::Box3& bounds, int fbWidth, int fbHeight, double aspect);

 private:
  GLuint meshProgram_ = 0, backgroundProgram_ = 0;
  GLuint vao_ = 0, vbo_ = 0, ibo_ = 0, emptyVao_ = 0;
  GLint uMvp_ = -1, uView_ = -1;
  GLsizei indexCount_ = 0;
  blobtree::Vec3 origin_{};  // of the uploaded mesh's vertices
};

}  // namespace blot::app::gui
