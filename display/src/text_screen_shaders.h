// GLSL of the text-screen program: one full-screen triangle showing a texture. For the display
// module's own use.
#pragma once

namespace ballistic::display::detail {

inline constexpr const char* kVert = R"(
out vec2 v_uv;
void main() {
  vec2 p = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2);
  v_uv = vec2(p.x, 1.0 - p.y);
  gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}
)";
inline constexpr const char* kFrag = R"(
in vec2 v_uv;
out vec4 o;
uniform sampler2D u_tex;
void main() { o = texture(u_tex, v_uv); }
)";

}  // namespace ballistic::display::detail
