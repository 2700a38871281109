#include "mesh_view.h"

#include <vector>

#include "blot/blobtree/error.h"

namespace blot::app::gui {

namespace {

// Vertex: position, normal, colour (9 floats).
const char* kMeshVertex = R"(#version 330 core
layout(location = 0) in vec3 aPos;
layout(location = 1) in vec3 aNormal;
layout(location = 2) in vec3 aColor;
uniform mat4 uMvp;
uniform mat4 uView;
out vec3 vNormal;
out vec3 vColor;
void main() {
  gl_Position = uMvp * vec4(aPos, 1.0);
  vNormal = mat3(uView) * aNormal;  // the view matrix is a rotation plus a translation
  vColor = aColor;
}
)";

// Two Lambert lights and ambient in camera space (x right, y up, z towards the viewer),
// then the sRGB transfer curve.
const char* kMeshFragment = R"(#version 330 core
in vec3 vNormal;
in vec3 vColor;
out vec4 fragColor;
vec3 srgb(vec3 c) {
  c = clamp(c, 0.0, 1.0);
  return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}
void main() {
  vec3 n = normalize(vNormal);
  if (!gl_FrontFacing) n = -n;
  const vec3 key = normalize(vec3(-0.45, 0.65, 0.62));
  const vec3 fill = normalize(vec3(0.8, -0.1, 0.45));
  float light = 0.22 + 0.78 * max(dot(n, key), 0.0) + 0.28 * max(dot(n, fill), 0.0);
  fragColor = vec4(srgb(vColor * light), 1.0);
}
)";

// A full-screen triangle with the renderer's background gradient (linear RGB).
const char* kBackgroundVertex = R"(#version 330 core
out float vT;
void main() {
  vec2 p = vec2((gl_VertexID == 1) ? 3.0 : -1.0, (gl_VertexID == 2) ? 3.0 : -1.0);
  vT = 0.5 * (p.y + 1.0);
  gl_Position = vec4(p, 0.999, 1.0);
}
)";
const char* kBackgroundFragment = R"(#version 330 core
in float vT;
out vec4 fragColor;
vec3 srgb(vec3 c) {
  return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}
void main() {
  vec3 top = vec3(0.82, 0.86, 0.92), bottom = vec3(0.55, 0.58, 0.63);
  fragColor = vec4(srgb(mix(bottom, top, clamp(vT, 0.0, 1.0))), 1.0);
}
)";

GLuint compile(GLenum type, const char* src, const std::string& label) {
  GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048] = {};
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    glDeleteShader(s);
    throw Error("OpenGL: the " + label + " shader does not compile: " + log);
  }
  return s;
}

}  // namespace

GLuint linkProgram(const char* vs, const char* fs, const std::string& label) {
  GLuint v = compile(GL_VERTEX_SHADER, vs, label + " vertex");
  GLuint f = compile(GL_FRAGMENT_SHADER, fs, label + " fragment");
  GLuint p = glCreateProgram();
  glAttachShader(p, v);
  glAttachShader(p, f);
  glLinkProgram(p);
  glDeleteShader(v);
  glDeleteShader(f);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048] = {};
    glGetProgramInfoLog(p, sizeof log, nullptr, log);
    glDeleteProgram(p);
    throw Error("OpenGL: the " + label + " shaders do not link: " + log);
  }
  return p;
}

MeshView::MeshView() {
  meshProgram_ = linkProgram(kMeshVertex, kMeshFragment, "mesh");
  backgroundProgram_ = linkProgram(kBackgroundVertex, kBackgroundFragment, "background");
  uMvp_ = glGetUniformLocation(meshProgram_, "uMvp");
  uView_ = glGetUniformLocation(meshProgram_, "uView");
  glGenVertexArrays(1, &vao_);
  glGenVertexArrays(1, &emptyVao_);
  glGenBuffers(1, &vbo_);
  glGenBuffers(1, &ibo_);
  glBindVertexArray(vao_);
  glBindBuffer(GL_ARRAY_BUFFER, vbo_);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ibo_);
  const GLsizei stride = 9 * sizeof(float);
  for (GLuint a = 0; a < 3; ++a) {
    glEnableVertexAttribArray(a);
    glVertexAttribPointer(a, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<const void*>(std::size_t(a) * 3 * sizeof(float)));
  }
  glBindVertexArray(0);
}

MeshView::~MeshView() {
  glDeleteBuffers(1, &vbo_);
  glDeleteBuffers(1, &ibo_);
  glDeleteVertexArrays(1, &vao_);
  glDeleteVertexArrays(1, &emptyVao_);
  glDeleteProgram(meshProgram_);
  glDeleteProgram(backgroundProgram_);
}

void MeshView::upload(const polygonize::Mesh& mesh) { apply(MeshPieces::whole(mesh)); }

namespace {

// Uploads `data` into the bound buffer `target`: whole (reallocated with room to grow) when
// the layout was rebuilt or outgrew the buffer, else only the changed ranges.
template <class T>
std::size_t uploadRanges(GLenum target, const std::vector<T>& data, const std::vector<BrickBuffers::Range>& ranges,
                         bool whole, std::size_t& bufferBytes) {
  const std::size_t bytes = data.size() * sizeof(T);
  if (whole || bytes > bufferBytes) {
    bufferBytes = bytes + bytes / 4;
    glBufferData(target, GLsizeiptr(bufferBytes), nullptr, GL_DYNAMIC_DRAW);
    glBufferSubData(target, 0, GLsizeiptr(bytes), data.data());
    return bytes;
  }
  std::size_t sent = 0;
  for (const auto& r : ranges) {
    glBufferSubData(target, GLintptr(r.begin * sizeof(T)), GLsizeiptr((r.end - r.begin) * sizeof(T)), data.data() + r.begin);
    sent += (r.end - r.begin) * sizeof(T);
  }
  return sent;
}

}  // namespace

void MeshView::apply(const MeshPieces& pieces) {
  buffers_.apply(pieces);
  glBindVertexArray(vao_);
  glBindBuffer(GL_ARRAY_BUFFER, vbo_);
  uploaded_ = uploadRanges(GL_ARRAY_BUFFER, buffers_.vertices(), buffers_.vertexRanges(), buffers_.rebuilt(), vboBytes_);
  uploaded_ += uploadRanges(GL_ELEMENT_ARRAY_BUFFER, buffers_.indices(), buffers_.indexRanges(), buffers_.rebuilt(), iboBytes_);
  glBindVertexArray(0);
  counts_.clear(), offsets_.clear();
  for (std::size_t i = 0; i < buffers_.drawFirst().size(); ++i) {
    counts_.push_back(GLsizei(buffers_.drawCount()[i]));
    offsets_.push_back(reinterpret_cast<const void*>(buffers_.drawFirst()[i] * sizeof(std::uint32_t)));
  }
}

void MeshView::draw(const ViewCamera& camera, const blobtree::Box3& bounds, int fbWidth, int fbHeight, double aspect) {
  glViewport(0, 0, fbWidth, fbHeight);
  glDisable(GL_SCISSOR_TEST);
  glDisable(GL_BLEND);
  glDisable(GL_CULL_FACE);
  glClearColor(0.6f, 0.62f, 0.66f, 1.f);
  glClearDepth(1.0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  // 1. Background gradient (behind everything, no depth writes).
  glDisable(GL_DEPTH_TEST);
  glUseProgram(backgroundProgram_);
  glBindVertexArray(emptyVao_);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  // 2. The model.
  if (buffers_.triangles() > 0) {
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    const Mat4 view = camera.viewMatrix(buffers_.origin());
    const Mat4 mvp = multiply(camera.projectionMatrix(aspect, bounds), view);
    glUseProgram(meshProgram_);
    glUniformMatrix4fv(uMvp_, 1, GL_FALSE, mvp.data());
    glUniformMatrix4fv(uView_, 1, GL_FALSE, view.data());
    glBindVertexArray(vao_);
    glMultiDrawElements(GL_TRIANGLES, counts_.data(), GL_UNSIGNED_INT, offsets_.data(), GLsizei(counts_.size()));
    glDisable(GL_DEPTH_TEST);
  }
  glBindVertexArray(0);
  glUseProgram(0);
}

}  // namespace blot::app::gui
