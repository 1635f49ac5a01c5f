// The OpenGL API the display module draws with, and the GLSL its shaders are compiled as: OpenGL
// 4.0 core natively (libepoxy loads the functions), OpenGL ES 3.0 as WebGL 2 in the browser
// (emscripten). The shaders are written once, in the common part of GLSL 4.00 and GLSL ES 3.00;
// where the two differ they test GL_ES, which GLSL ES defines. For the display module's own use.
#pragma once

#ifdef __EMSCRIPTEN__
#include <GLES3/gl3.h>
#else
#include <epoxy/gl.h>
#endif

namespace ballistic::display::detail {

// The first lines of every shader: its version and, for GLSL ES, the default precisions.
#ifdef __EMSCRIPTEN__
inline constexpr const char* kGlslPrelude = "#version 300 es\nprecision highp float;\nprecision highp int;\nprecision highp sampler2D;\n";
#else
inline constexpr const char* kGlslPrelude = "#version 400 core\n";  // 4.0: gl_SampleMask
#endif

}  // namespace ballistic::display::detail
