// GLSL of the figure programs (balls, limbs, and their shadow-map coverage). For the renderer's own use.
#pragma once

namespace ballistic::display::detail {

// The viewer of a pass: u_eye = (eye point, 1) for the camera, (direction towards the light, 0)
// for the light's orthographic view. The figure is lit by a directional light (towards it:
// u_towards_light) and ambient, without self-shadowing. A surface point p has view-space depth
// z = dot(u_view_z.xyz, p) + u_view_z.w, which the perspective projection makes -A - B / z in
// normalized device coordinates, u_depth = (A, B). Both lighting and depth are linear in the
// surface normal, so the vertex shaders hand the fragment shaders their coefficients.
inline constexpr const char* kFigureCommon = R"(
layout(location = 0) in vec2 a_corner;  // the unit shape (per vertex)
layout(location = 2) in vec4 a_inst0;   // the part (per instance)
layout(location = 3) in vec4 a_inst1;
uniform mat4 u_vp;
uniform vec4 u_eye, u_view_z;
uniform vec3 u_towards_light;
vec3 towards_viewer(vec3 p) { return normalize(u_eye.xyz - p * u_eye.w); }
vec3 any_perpendicular(vec3 v) { return normalize(cross(v, abs(v.y) < 0.99 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0))); }
float view_z(vec3 p) { return dot(u_view_z.xyz, p) + u_view_z.w; }
)";

// A ball: the unit polygon a_corner spread over the disc that covers the sphere's outline, in
// the basis x, y (across the view) and w (towards the viewer); the normal at disc point q is
// (q, sqrt(1 - |q|^2)) in that basis. Instance: a_inst0.xyz = centre (m), a_inst1.x = radius (m).
inline constexpr const char* kBallVert = R"(
out vec2 v_disc;
flat out vec3 v_light;  // the normal's light terms along x, y, w
flat out vec4 v_depth;  // view z of the centre, and r times the view-z terms along x, y, w
void main() {
  vec3 c = a_inst0.xyz;
  float r = a_inst1.x;
  vec3 w = towards_viewer(c);
  float d = length(u_eye.xyz - c);
  // Seen from a point, the outline is a little wider than the radius.
  float outline = u_eye.w > 0.5 ? r * d / sqrt(max(d * d - r * r, 1e-8)) : r;
  vec3 x = any_perpendicular(w);
  vec3 y = cross(w, x);
  v_disc = a_corner;
  v_light = vec3(dot(x, u_towards_light), dot(y, u_towards_light), dot(w, u_towards_light));
  v_depth = vec4(view_z(c), r * vec3(dot(x, u_view_z.xyz), dot(y, u_view_z.xyz), dot(w, u_view_z.xyz)));
  gl_Position = u_vp * vec4(c + outline * (a_corner.x * x + a_corner.y * y), 1.0);
}
)";

// A limb: the quad spanned by the tapered tube's outline, from joint to joint (the joints'
// balls round its ends), in the basis side (across) and front (towards the viewer, square to
// the axis); across it the normal is (a, sqrt(1 - a^2)). a_corner.x: 0 at `from`, 1 at `to`;
// a_corner.y: -1 or +1 across. Instance: a_inst0 = (from, r0), a_inst1 = (to, r1), metres.
inline constexpr const char* kLimbVert = R"(
out float v_across;
out vec2 v_light;  // the normal's light terms along side, front
out vec3 v_depth;  // view z of the axis, and r times the view-z terms along side, front
void main() {
  vec3 d = a_inst1.xyz - a_inst0.xyz;
  float len = length(d);
  d = len > 1e-6 ? d / len : vec3(0.0, 1.0, 0.0);
  vec3 p = mix(a_inst0.xyz, a_inst1.xyz, a_corner.x);
  float r = mix(a_inst0.w, a_inst1.w, a_corner.x);
  vec3 side = cross(d, towards_viewer(p));
  side = length(side) > 1e-4 ? normalize(side) : any_perpendicular(d);
  vec3 front = cross(side, d);
  v_across = a_corner.y;
  v_light = vec2(dot(side, u_towards_light), dot(front, u_towards_light));
  v_depth = vec3(view_z(p), r * vec2(dot(side, u_view_z.xyz), dot(front, u_view_z.xyz)));
  gl_Position = u_vp * vec4(p + a_corner.y * r * side, 1.0);
}
)";

inline constexpr const char* kFigureShade = R"(
uniform vec2 u_depth;
uniform vec3 u_colour;
out vec4 o_colour;
void shade(float light, float z) {
  gl_FragDepth = clamp(0.5 - 0.5 * (u_depth.x + u_depth.y / z), 0.0, 1.0);
  o_colour = vec4(u_colour * (0.35 + 0.65 * max(light, 0.0)), 1.0);
}
)";

inline constexpr const char* kBallFrag = R"(
in vec2 v_disc;
flat in vec3 v_light;
flat in vec4 v_depth;
void main() {
  vec3 n = vec3(v_disc, sqrt(max(1.0 - dot(v_disc, v_disc), 0.0)));
  shade(dot(n, v_light), v_depth.x + dot(n, v_depth.yzw));
}
)";

inline constexpr const char* kLimbFrag = R"(
in float v_across;
in vec2 v_light;
in vec3 v_depth;
void main() {
  vec2 n = vec2(v_across, sqrt(max(1.0 - v_across * v_across, 0.0)));
  shade(dot(n, v_light), v_depth.x + dot(n, v_depth.yz));
}
)";

// The shadow pass: a covered texel is 1 in the sub-frame's channel (the colour mask picks it).
inline constexpr const char* kCoverFrag = R"(
out vec4 o_cover;
void main() { o_cover = vec4(1.0); }
)";

}  // namespace ballistic::display::detail
