// GLSL of the figure programs (balls, limbs, and their shadow-map coverage). For the renderer's own use.
#pragma once

namespace ballistic::display::detail {

// Motion blur without copies, in one draw per frame: an instance holds each part at the
// exposure's start and at its end, its motion through the exposure (1/40 s) taken as linear. The
// vertex shaders draw the part where it is in the middle of the exposure, grown by half of what
// it moves, along the move (and half a pixel round), and hand the fragment shaders the part's
// outline at both ends in the target's pixels. The exposure is cut into slices that share out
// each pixel's samples; a fragment shader finds, in closed form, the fraction of its slice during
// which each sample lies inside the moving outline, and keeps the sample if that fraction beats a
// stratified dither threshold. Resolved, a fast limb leaves a continuous smear of the right
// density; a still one has its exact outline, anti-aliased by its samples.
//
// The viewer of a pass: u_eye = (eye point, 1) for the camera, (direction towards the light, 0)
// for the light's orthographic view. The figure is lit by a directional light (towards it:
// u_towards_light) and ambient, without self-shadowing. A surface point p has view-space depth
// z = dot(u_view_z.xyz, p) + u_view_z.w, which the perspective projection makes -A - B / z in
// normalized device coordinates, u_depth = (A, B). Both lighting and depth are linear in the
// surface normal, so the vertex shaders hand the fragment shaders their coefficients.
inline constexpr const char* kFigureCommon = R"(
layout(location = 0) in vec2 a_corner;  // the unit shape (per vertex)
layout(location = 2) in vec4 a_inst0;   // the part (per instance; each shader says how)
layout(location = 3) in vec4 a_inst1;
uniform mat4 u_vp;
uniform vec4 u_eye, u_view_z;
uniform vec3 u_towards_light;
uniform vec2 u_viewport;   // the target's size, pixels
uniform float u_px_per_m;  // pixels per metre at clip w = 1
vec3 towards_viewer(vec3 p) { return normalize(u_eye.xyz - p * u_eye.w); }
vec3 any_perpendicular(vec3 v) { return normalize(cross(v, abs(v.y) < 0.99 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0))); }
float view_z(vec3 p) { return dot(u_view_z.xyz, p) + u_view_z.w; }
// A point's position in the target (pixels, as gl_FragCoord counts them) and its clip w.
vec3 to_pixels(vec3 p) {
  vec4 c = u_vp * vec4(p, 1.0);
  return vec3((c.xy / c.w * 0.5 + 0.5) * u_viewport, c.w);
}
// Metres that make `pixels` pixels at a point of clip w `w`.
float metres_for(float pixels, float w) { return pixels * w / u_px_per_m; }
)";

// A ball: the polygon a_corner (on the unit circle, an edge along x at top and bottom) spread
// over the sphere's outline and swept through the exposure, in the basis x (along the centre's move
// across the view), y and w (towards the viewer); at disc point q of the outline the normal is
// (q, sqrt(1 - |q|^2)) in that basis. Instance: a_inst0 = (centre at
// the exposure's start, radius), a_inst1 = (centre at its end, radius), metres.
inline constexpr const char* kBallVert = R"(
flat out vec2 v_c0;         // the centre at the exposure's start, pixels
flat out mat2 v_to_disc;    // pixels from the centre -> disc coordinates (the outline: |q| = 1)
flat out vec2 v_move;       // the centre's move through the exposure, disc coordinates
flat out vec2 v_move2;      // |v_move|^2 and its inverse (0 for a still ball)
flat out vec3 v_light;      // the normal's light terms along x, y, w
flat out vec4 v_depth;      // view z of the centre, and r times the view-z terms along x, y, w
void main() {
  vec3 c = 0.5 * (a_inst0.xyz + a_inst1.xyz);
  float r = a_inst0.w;
  vec3 w = towards_viewer(c);
  float d = length(u_eye.xyz - c);
  // Seen from a point, the outline is a little wider than the radius.
  float outline = u_eye.w > 0.5 ? r * d / sqrt(max(d * d - r * r, 1e-8)) : r;
  vec3 travel = a_inst1.xyz - a_inst0.xyz;
  vec3 across = travel - dot(travel, w) * w;  // the move as the viewer sees it
  float half_move = 0.5 * length(across);
  vec3 x = half_move > 1e-9 ? normalize(across) : any_perpendicular(w);
  vec3 y = cross(w, x);
  vec3 pc = to_pixels(c);
  v_to_disc = inverse(mat2(to_pixels(c + outline * x).xy - pc.xy, to_pixels(c + outline * y).xy - pc.xy));
  v_c0 = to_pixels(a_inst0.xyz).xy;
  v_move = v_to_disc * (to_pixels(a_inst1.xyz).xy - v_c0);
  float move2 = dot(v_move, v_move);
  v_move2 = vec2(move2, move2 < 1e-8 ? 0.0 : 1.0 / move2);
  v_light = vec3(dot(x, u_towards_light), dot(y, u_towards_light), dot(w, u_towards_light));
  v_depth = vec4(view_z(c), r * vec3(dot(x, u_view_z.xyz), dot(y, u_view_z.xyz), dot(w, u_view_z.xyz)));
  // The polygon, half a pixel wider, with each corner moved half the move forward or back as it
  // faces: with its edges along the move at top and bottom, that is the polygon swept through the
  // exposure exactly (a Minkowski sum with the move), as a still ball is its polygon.
  vec2 corner = (outline + metres_for(0.5, pc.z)) * a_corner + vec2(sign(a_corner.x) * half_move, 0.0);
  gl_Position = u_vp * vec4(c + corner.x * x + corner.y * y, 1.0);
}
)";

// A limb: the quad spanned by the tapered tube's outline, from joint to joint (the joints' balls
// round its ends), in the middle of the exposure and grown by what it sweeps, in the basis side
// (across) and front (towards the viewer, square to the axis); across it the normal is
// (a, sqrt(1 - a^2)). a_corner.x: 0 at `from`, 1 at `to`; a_corner.y: -1 or +1 across.
// Instance: a_inst0 = (from, r0), a_inst1 = (to, r1) at the exposure's start, a_inst2 and a_inst3
// the same at its end, metres.
inline constexpr const char* kLimbVert = R"(
layout(location = 4) in vec4 a_inst2;
layout(location = 5) in vec4 a_inst3;
flat out vec2 v_origin;          // `from` at the exposure's start, pixels
// The four outline bounds g (kLimbCoverage) at the exposure's start and end as affine functions of
// the pixel point's offset o from v_origin: g = v_g + o.x v_gx + o.y v_gy.
flat out vec4 v_g0, v_g0x, v_g0y, v_g1, v_g1x, v_g1y;
flat out float v_side_sign;      // +1 where `side` points to the left of from -> to on the screen
out vec2 v_light;                // the normal's light terms along side, front
out vec3 v_depth;                // view z of the axis, and r times the view-z terms along side, front
// The limb's outline bounds at one instant, its ends at a and b (pixels), radii r (pixels):
// g = (-u, u - 1, s - r(u), -s - r(u)) at offset o from `origin`, as g + o.x gx + o.y gy, where u
// is where the point is along the axis (0 at a, 1 at b), s how far to its left (pixels) and
// r(u) = r.x + (r.y - r.x) u; the point is inside while every bound is <= 0.
void outline_bounds(vec2 origin, vec2 a, vec2 b, vec2 r, out vec4 g, out vec4 gx, out vec4 gy) {
  vec2 axis = b - a, e = origin - a;
  float l2 = dot(axis, axis);
  if (l2 < 1e-6) {  // no length on the screen: its joints' balls are its outline
    g = vec4(1.0);
    gx = gy = vec4(0.0);
    return;
  }
  float il = inversesqrt(l2), dr = r.y - r.x;
  vec2 du = axis / l2, ds = vec2(-axis.y, axis.x) * il;  // the gradients of u and s
  float u = dot(e, du), s = dot(e, ds);
  g = vec4(-u, u - 1.0, s - r.x - dr * u, -s - r.x - dr * u);
  gx = vec4(-du.x, du.x, ds.x - dr * du.x, -ds.x - dr * du.x);
  gy = vec4(-du.y, du.y, ds.y - dr * du.y, -ds.y - dr * du.y);
}
void main() {
  vec3 from = 0.5 * (a_inst0.xyz + a_inst2.xyz), to = 0.5 * (a_inst1.xyz + a_inst3.xyz);
  vec3 d = to - from;
  float len = length(d);
  d = len > 1e-6 ? d / len : vec3(0.0, 1.0, 0.0);
  // Grown by half of what each end moves in the exposure, along the axis and across it, by what the
  // outline's corners swing out as the limb turns (r sin of half the turn), and half a pixel round.
  vec3 move_from = 0.5 * (a_inst2.xyz - a_inst0.xyz), move_to = 0.5 * (a_inst3.xyz - a_inst1.xyz);
  vec3 axis0 = a_inst1.xyz - a_inst0.xyz, axis1 = a_inst3.xyz - a_inst2.xyz;
  // (A limb of no length at either end of the exposure has no turn: it draws as a sliver.)
  float lengths = length(axis0) * length(axis1);
  float turn_cos = lengths > 1e-12 ? dot(axis0, axis1) / lengths : 1.0;
  float swing = sqrt(max(0.5 * (1.0 - turn_cos), 0.0));
  float margin = metres_for(0.5, to_pixels(from).z);
  float along = a_corner.x < 0.5 ? -abs(dot(move_from, d)) - swing * a_inst0.w - margin
                                 : len + abs(dot(move_to, d)) + swing * a_inst1.w + margin;
  vec3 p = from + along * d;
  float r = a_corner.x < 0.5 ? a_inst0.w : a_inst1.w;
  vec3 side = cross(d, towards_viewer(p));
  side = length(side) > 1e-4 ? normalize(side) : any_perpendicular(d);
  vec3 front = cross(side, d);
  float grow = max(abs(dot(move_from, side)), abs(dot(move_to, side))) + margin;
  v_light = vec2(dot(side, u_towards_light), dot(front, u_towards_light));
  v_depth = vec3(view_z(p), r * vec2(dot(side, u_view_z.xyz), dot(front, u_view_z.xyz)));
  gl_Position = u_vp * vec4(p + a_corner.y * (r + grow) * side, 1.0);
  vec3 a0 = to_pixels(a_inst0.xyz), b0 = to_pixels(a_inst1.xyz);
  vec2 radii = vec2(a_inst0.w, a_inst1.w) * u_px_per_m / vec2(a0.z, b0.z);
  v_origin = a0.xy;
  outline_bounds(a0.xy, a0.xy, b0.xy, radii, v_g0, v_g0x, v_g0y);
  outline_bounds(a0.xy, to_pixels(a_inst2.xyz).xy, to_pixels(a_inst3.xyz).xy, radii, v_g1, v_g1x, v_g1y);
  vec2 axis = b0.xy - a0.xy, across = to_pixels(p + r * side).xy - to_pixels(p).xy;
  v_side_sign = dot(vec2(-axis.y, axis.x), across) >= 0.0 ? 1.0 : -1.0;
}
)";

// coverage(q, window, mid): the fraction of the window (exposure times, 0 to 1) during which
// pixel point q is inside the part's outline, and the middle of that time. where_at(q, mid): the outline point
// q is at then (the disc point for a ball; for a limb, x is the across coordinate, -1 to 1), for
// shading. Each is a few multiply-adds per sample: what the coverage needs per part is worked
// out in the vertex shaders.
inline constexpr const char* kBallCoverage = R"(
flat in vec2 v_c0;
flat in mat2 v_to_disc;
flat in vec2 v_move, v_move2;
float coverage(vec2 q, vec2 window, out float mid) {
  // |e - t m|^2 < 1: the disc point q is at, at exposure time t, is e - t m.
  vec2 e = v_to_disc * (q - v_c0);
  float b = dot(e, v_move), c = dot(e, e) - 1.0;
  mid = 0.5 * (window.x + window.y);
  if (v_move2.y == 0.0) return c < 0.0 ? 1.0 : 0.0;
  float h = b * b - v_move2.x * c;
  if (h <= 0.0) return 0.0;
  h = sqrt(h);
  float lo = max((b - h) * v_move2.y, window.x), hi = min((b + h) * v_move2.y, window.y);
  mid = 0.5 * (lo + hi);
  return max(hi - lo, 0.0) / (window.y - window.x);
}
vec2 where_at(vec2 q, float mid) { return v_to_disc * (q - v_c0) - mid * v_move; }
)";

// The limb's outline: along the axis between its joints, and nearer it than its radius there.
// Where a pixel point is along the axis and across it is taken as linear in the exposure's time, so
// each bound g (kLimbVert) is too, from its value at the exposure's start (g0) to its end (g1).
inline constexpr const char* kLimbCoverage = R"(
flat in vec2 v_origin;
flat in vec4 v_g0, v_g0x, v_g0y, v_g1, v_g1x, v_g1y;
flat in float v_side_sign;
// The bounds at pixel point q at the exposure's start (g0) and end (g1).
void bounds_at(vec2 q, out vec4 g0, out vec4 g1) {
  vec2 o = q - v_origin;
  g0 = v_g0 + o.x * v_g0x + o.y * v_g0y;
  g1 = v_g1 + o.x * v_g1x + o.y * v_g1y;
}
float coverage(vec2 q, vec2 window, out float mid) {
  vec4 g0, g1;
  bounds_at(q, g0, g1);
  // Inside while every g(t) = g0 + t (g1 - g0) <= 0. Each g bounds t from above (rising) or
  // below (falling); a still one holds or fails for all t.
  vec4 slope = g1 - g0;
  bvec4 rising = greaterThan(slope, vec4(1e-6)), falling = lessThan(slope, vec4(-1e-6));
  vec4 root = -g0 / mix(vec4(1.0), slope, bvec4(ivec4(rising) | ivec4(falling)));
  vec4 upper = mix(vec4(1.0), root, rising), lower = mix(vec4(0.0), root, falling);
  vec4 still = mix(g0, vec4(-1.0), bvec4(ivec4(rising) | ivec4(falling)));
  float lo = max(max(max(lower.x, lower.y), max(lower.z, lower.w)), window.x);
  float hi = min(min(min(upper.x, upper.y), min(upper.z, upper.w)), window.y);
  mid = 0.5 * (lo + hi);
  if (hi <= lo || any(greaterThan(still, vec4(0.0)))) return 0.0;
  return (hi - lo) / (window.y - window.x);
}
vec2 where_at(vec2 q, float mid) {
  // At the middle of the time covered, s = (g.z - g.w) / 2 and r(u) = -(g.z + g.w) / 2.
  vec4 g0, g1;
  bounds_at(q, g0, g1);
  vec4 g = mix(g0, g1, mid);
  return vec2(v_side_sign * clamp((g.z - g.w) / max(-(g.z + g.w), 1e-6), -1.0, 1.0), 0.0);
}
)";

// The camera pass, once per frame: the exposure's SLICES slices share out the pixel's SAMPLES
// samples (at u_sample_at within it), slice k taking the k-th run of SAMPLES / SLICES of them
// (both defined by the renderer, so that the loops unroll), and a sample is kept if the part covers it for more of its slice than a
// dither threshold. The thresholds are stratified: a slice's samples in a pixel take one place in
// each of their equal strata of [0, 1), a place that every 8 pixels of a row, and every 8 of a
// column, take each eighth of once ((y + 5 x) mod 8), and the slices' places are turned apart; so
// each slice's density is right on its own, along and across the motion. One colour goes to all
// kept samples: the mean of each slice's shading (where its first kept sample is, in the middle
// of the time it is covered), weighted by the samples it keeps; the depth is the first's.
// GLSL ES 3.00 has no gl_SampleMask: there the count of kept samples goes out as alpha, and the
// renderer has the GL turn it into as many of the pixel's samples (alpha to coverage).
inline constexpr const char* kFigureShade = R"(
uniform vec2 u_depth;
uniform vec3 u_colour;
uniform vec2 u_sample_at[16];  // kMaxSamples in renderer.cpp
out vec4 o_colour;
float coverage(vec2 q, vec2 window, out float mid);
vec2 where_at(vec2 q, float mid);
vec2 light_and_z(vec2 where);  // the light term (dot of normal and light) and view z there
void main() {
  ivec2 pixel = ivec2(gl_FragCoord.xy);
  float dither = (float((pixel.y + 5 * pixel.x) & 7) + 0.5) / 8.0;
  vec2 corner = floor(gl_FragCoord.xy);
  const int per = SAMPLES / SLICES;
  int mask = 0, kept = 0;
  float lit = 0.0, z = 1.0;
  for (int slice = 0; slice < SLICES; ++slice) {
    vec2 window = vec2(float(slice), float(slice + 1)) / float(SLICES);
    int slice_mask = 0, n = 0;
    vec2 first_q = vec2(0.0);
    float first_mid = 0.5;
    for (int j = 0; j < per; ++j) {
      int i = slice * per + j;
      vec2 q = corner + u_sample_at[i];
      float mid;
      float threshold = fract((float(j) + dither) / float(per) + float(slice) / float(SAMPLES));
      if (coverage(q, window, mid) > threshold) {
        if (slice_mask == 0) { first_q = q; first_mid = mid; }
        slice_mask |= 1 << i;
        ++n;
      }
    }
    if (slice_mask != 0) {
      vec2 lz = light_and_z(where_at(first_q, first_mid));
      lit += float(n) * max(lz.x, 0.0);
      kept += n;
      if (mask == 0) z = lz.y;
      mask |= slice_mask;
    }
  }
  if (mask == 0) discard;
  gl_FragDepth = clamp(0.5 - 0.5 * (u_depth.x + u_depth.y / z), 0.0, 1.0);
#ifdef GL_ES
  o_colour = vec4(u_colour * (0.35 + 0.65 * lit / float(kept)), float(kept) / float(SAMPLES));
#else
  gl_SampleMask[0] = mask;
  o_colour = vec4(u_colour * (0.35 + 0.65 * lit / float(kept)), 1.0);
#endif
}
)";

inline constexpr const char* kBallShade = R"(
flat in vec3 v_light;
flat in vec4 v_depth;
vec2 light_and_z(vec2 q) {
  vec3 n = vec3(q, sqrt(max(1.0 - dot(q, q), 0.0)));
  return vec2(dot(n, v_light), v_depth.x + dot(n, v_depth.yzw));
}
)";

inline constexpr const char* kLimbShade = R"(
in vec2 v_light;
in vec3 v_depth;
vec2 light_and_z(vec2 where) {
  vec2 n = vec2(where.x, sqrt(max(1.0 - where.x * where.x, 0.0)));
  return vec2(dot(n, v_light), v_depth.x + dot(n, v_depth.yz));
}
)";

// The shadow pass: a texel's coverage through the exposure (parts over each
// other blend by their maximum, which undercounts a texel that one part covers early and another
// late).
inline constexpr const char* kCoverFrag = R"(
out vec4 o_cover;
float coverage(vec2 q, vec2 window, out float mid);
void main() {
  float mid;
  float f = coverage(gl_FragCoord.xy, vec2(0.0, 1.0), mid);
  if (f <= 0.0) discard;
  o_cover = vec4(f);
}
)";

}  // namespace ballistic::display::detail
