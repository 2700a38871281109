// OpenGL 3.3 core entry points for the modeler's own drawing, straight from Mesa's libGL
// (GL_GLEXT_PROTOTYPES; no loader library). Dear ImGui's OpenGL3 backend uses its own.
#pragma once

#ifndef GL_GLEXT_PROTOTYPES
#define GL_GLEXT_PROTOTYPES 1
#endif
#include <GL/gl.h>
#include <GL/glext.h>

#include <string>

namespace blot::app::gui {

// Compiles and links a vertex + fragment shader pair; throws blot::Error with the GL log.
GLuint linkProgram(const char* vertexSource, const char* fragmentSource, const std::string& label);

}  // namespace blot::app::gui
