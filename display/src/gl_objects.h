// Shader programs for the display module's own use.
#pragma once

#include <epoxy/gl.h>

namespace ballistic::display::detail {

// Compiles and links a vertex and a fragment shader; throws std::runtime_error with the
// driver's log if either fails.
GLuint link_program(const char* vertex_source, const char* fragment_source);

}  // namespace ballistic::display::detail
