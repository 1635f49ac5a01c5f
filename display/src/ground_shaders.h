// GLSL of the sky-and-ground program. For the renderer's own use.
#pragma once

namespace ballistic::display::detail {

// Sky and ground in one pass over the pixels, so no clear is needed: each pixel's camera ray
// eye + t * ray meets the ground square (half-size u_half_size, m) or the sky at the far plane.
// The ray, and what is linear in it (light-space x and y, view-space z), interpolate linearly
// across the screen before the perspective divide (the triangle's clip w is 1 at every corner, so
// perspective-correct interpolation is linear on the screen: GLSL ES has no noperspective), so a
// pixel only finds t. The ground is a
// checker with lines, lit by the light unless the shadow map says the figure is in the way for
// part of the exposure (u_shadow_weight 1; 0 while no figure is drawn); the
// map's border is uncovered. Checker and lines are filtered over each pixel's footprint.
inline constexpr const char* kGroundVert = R"(
uniform mat4 u_inv_vp;
uniform vec3 u_eye;
uniform mat4 u_light_vp;
uniform vec4 u_view_z;
out vec3 v_ray;
out vec3 v_light_z;  // light x, y and view z per unit of t
void main() {
  vec2 p = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2) * 2.0 - 1.0;
  vec4 far = u_inv_vp * vec4(p, 1.0, 1.0);
  v_ray = far.xyz - u_eye * far.w;
  v_light_z = vec3((mat3(u_light_vp) * v_ray).xy, dot(u_view_z.xyz, v_ray));
  gl_Position = vec4(p, 0.0, 1.0);
}
)";

inline constexpr const char* kGroundFrag = R"(
in vec3 v_ray;
in vec3 v_light_z;
uniform vec3 u_eye, u_sky, u_base_light;  // u_base_light: (ambient, lit diffuse) factors
uniform vec3 u_eye_light_z;               // light x, y and view z of the eye
uniform vec2 u_depth;
uniform float u_shadow_weight;
uniform float u_half_size;
uniform sampler2D u_shadow;
out vec4 o_colour;
// The integral from 0 to x of a pulse train: 1 on [k - w/2, k + w/2] round every integer k.
vec2 pulse_integral(vec2 x, float w) { return floor(x + 0.5 * w) * w + min(fract(x + 0.5 * w), vec2(w)); }
// The integral from 0 to x of the checker's stripe pattern, 1 on odd squares of size 1.
vec2 stripe_integral(vec2 x) { return floor(0.5 * x) + 2.0 * max(fract(0.5 * x) - 0.5, vec2(0.0)); }
void main() {
  float t = -u_eye.y / v_ray.y;
  vec2 p = u_eye.xz + t * v_ray.xz;
  // The pixel's footprint on the ground, m (taken before any branch, so derivatives exist).
  vec2 w = max(fwidth(p), vec2(1e-4));
  if (!(t > 0.0) || max(abs(p.x), abs(p.y)) > u_half_size) {
    o_colour = vec4(u_sky, 1.0);
    gl_FragDepth = 1.0;
    return;
  }
  // Box-filtered over the footprint, so squares and lines too small for a pixel fade to their
  // mean instead of aliasing into moire near the horizon. Squares of 0.5 m: the fraction of the
  // footprint on odd stripes in x and in z, combined as the checker's XOR.
  vec2 q = p / 0.5, qw = min(w / 0.5, vec2(1e3));
  vec2 odd = clamp((stripe_integral(q + 0.5 * qw) - stripe_integral(q - 0.5 * qw)) / qw, 0.0, 1.0);
  float light_square = odd.x + odd.y - 2.0 * odd.x * odd.y;
  vec3 base = mix(vec3(0.40, 0.48, 0.36), vec3(0.56, 0.63, 0.50), light_square);
  // Lines 2.4 cm wide on the 1 m grid: the covered fraction of the footprint, either way.
  vec2 wl = min(w, vec2(1e3));
  vec2 on = clamp((pulse_integral(p + 0.5 * wl, 0.024) - pulse_integral(p - 0.5 * wl, 0.024)) / wl, 0.0, 1.0);
  base *= 1.0 - 0.25 * (on.x + on.y - on.x * on.y);
  vec3 l = u_eye_light_z + t * v_light_z;
#ifdef SHADOWED
  float shadow = u_shadow_weight * texture(u_shadow, l.xy * 0.5 + 0.5).r;
#else
  float shadow = 0.0;
#endif
  o_colour = vec4(base * (u_base_light.x + u_base_light.y * (1.0 - shadow)), 1.0);
  gl_FragDepth = clamp(0.5 - 0.5 * (u_depth.x + u_depth.y / l.z), 0.0, 1.0);
}
)";

}  // namespace ballistic::display::detail
