// Drawing the model with OpenGL 3.3 core: the polygonizer's mesh with its per-vertex colours
// under a simple two-light Lambert + ambient shader in camera space (a key light from the
// upper left, a fill from the right), over the renderer's vertical background gradient.
// Colours are linear; the shader encodes sRGB, as render::writePng does.
#pragma once

#include <cstddef>
#include <vector>

#include "blot/polygonize/mesh.h"
#include "brick_buffers.h"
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
  // Updates the mesh shown brick by brick: only the changed bricks' buffer ranges are
  // rewritten and uploaded (brick_buffers.h).
  void apply(const MeshPieces& pieces);
  std::size_t triangles() const { return buffers_.triangles(); }
  std::size_t uploadedBytes() const { return uploaded_; }  // by the last upload or apply

  // Draws the background and the mesh into the current framebuffer (size in pixels).
  void draw(const ViewCamera& camera, const blobtree::Box3& bounds, int fbWidth, int fbHeight, double aspect);

 private:
  GLuint meshProgram_ = 0, backgroundProgram_ = 0;
  GLuint vao_ = 0, vbo_ = 0, ibo_ = 0, emptyVao_ = 0;
  GLint uMvp_ = -1, uView_ = -1;
  BrickBuffers buffers_;
  std::size_t vboBytes_ = 0, iboBytes_ = 0;  // the GL buffers' sizes
  std::size_t uploaded_ = 0;
  std::vector<GLsizei> counts_;       // glMultiDrawElements' runs of the live ranges
  std::vector<const void*> offsets_;
};

}  // namespace blot::app::gui
