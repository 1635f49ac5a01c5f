#include "ballistic/display/renderer.h"

#include "gl_objects.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <glm/ext/matrix_clip_space.hpp>
#include <glm/ext/matrix_transform.hpp>
#include <glm/geometric.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <glm/matrix.hpp>

// How a frame is made, and why: Mesa's llvmpipe on two cores must manage 1280x720 at 120 frames
// per second, and it pays for every pixel and, above all, for every small or thin triangle.
// - The camera and the ground never move, so sky and ground are drawn once, multisampled and
//   resolved, into a background image; each frame starts as a copy of it.
// - Only the rectangles that the figure and its shadow can reach (over all sub-frames) are
//   drawn again into a multisampled target (sky and ground in one ray-cast pass, the shadow
//   map read only in the shadow's rectangle, then the figure, with depth) and resolved onto it.
// - Motion blur is sampled in time by the multisample buffer itself: sub-frame s writes only
//   its own share of each pixel's samples (glSampleMaski), so resolving the samples blends the
//   sub-frames, each keeping msaa / blur_samples samples for its edges.
// - The figure is smooth-shaded balls and tapered limbs drawn as camera-facing polygons whose
//   fragment shader computes the true surface normal and depth: a ball is a 10- to 48-gon, a
//   limb one quad (its silhouette), so a figure is a few hundred large triangles whose edges
//   are real geometry for the multisampling.
// - The shadow map is rendered from the light, fitted tightly round the figure: sub-frame s
//   marks the texels it covers in colour channel s, and the ground (the only receiver, below
//   every caster) reads one filtered texel to get the mean shadow of all sub-frames.
// - Instance data lives in buffers sized once per track shape: a frame allocates nothing.

namespace ballistic::display {
namespace {

// The viewer of a pass: u_eye = (eye point, 1) for the camera, (direction towards the light, 0)
// for the light's orthographic view. The figure is lit by a directional light (towards it:
// u_towards_light) and ambient, without self-shadowing. A surface point p has view-space depth
// z = dot(u_view_z.xyz, p) + u_view_z.w, which the perspective projection makes -A - B / z in
// normalized device coordinates, u_depth = (A, B). Both lighting and depth are linear in the
// surface normal, so the vertex shaders hand the fragment shaders their coefficients.
const char* kFigureCommon = R"(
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
const char* kBallVert = R"(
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
const char* kLimbVert = R"(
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

const char* kFigureShade = R"(
uniform vec2 u_depth;
uniform vec3 u_colour;
out vec4 o_colour;
void shade(float light, float z) {
  gl_FragDepth = clamp(0.5 - 0.5 * (u_depth.x + u_depth.y / z), 0.0, 1.0);
  o_colour = vec4(u_colour * (0.35 + 0.65 * max(light, 0.0)), 1.0);
}
)";

const char* kBallFrag = R"(
in vec2 v_disc;
flat in vec3 v_light;
flat in vec4 v_depth;
void main() {
  vec3 n = vec3(v_disc, sqrt(max(1.0 - dot(v_disc, v_disc), 0.0)));
  shade(dot(n, v_light), v_depth.x + dot(n, v_depth.yzw));
}
)";

const char* kLimbFrag = R"(
in float v_across;
in vec2 v_light;
in vec3 v_depth;
void main() {
  vec2 n = vec2(v_across, sqrt(max(1.0 - v_across * v_across, 0.0)));
  shade(dot(n, v_light), v_depth.x + dot(n, v_depth.yz));
}
)";

// The shadow pass: a covered texel is 1 in the sub-frame's channel (the colour mask picks it).
const char* kCoverFrag = R"(
out vec4 o_cover;
void main() { o_cover = vec4(1.0); }
)";

// Sky and ground in one pass over the pixels, so no clear is needed: each pixel's camera ray
// eye + t * ray meets the ground square (half-size u_half_size, m) or the sky at the far plane.
// The ray, and what is linear in it (light-space x and y, view-space z), interpolate linearly
// across the screen before the perspective divide, so a pixel only finds t. The ground is a
// checker with lines, lit by the light unless the shadow map says a sub-frame's figure is in
// the way: u_cover_weights averages the channels of the sub-frames drawn (all zero: none); the
// map's border is uncovered.
const char* kGroundVert = R"(#version 330 core
uniform mat4 u_inv_vp;
uniform vec3 u_eye;
uniform mat4 u_light_vp;
uniform vec4 u_view_z;
noperspective out vec3 v_ray;
noperspective out vec3 v_light_z;  // light x, y and view z per unit of t
void main() {
  vec2 p = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2) * 2.0 - 1.0;
  vec4 far = u_inv_vp * vec4(p, 1.0, 1.0);
  v_ray = far.xyz - u_eye * far.w;
  v_light_z = vec3((mat3(u_light_vp) * v_ray).xy, dot(u_view_z.xyz, v_ray));
  gl_Position = vec4(p, 0.0, 1.0);
}
)";

const char* kGroundFrag = R"(
noperspective in vec3 v_ray;
noperspective in vec3 v_light_z;
uniform vec3 u_eye, u_sky, u_base_light;  // u_base_light: (ambient, lit diffuse) factors
uniform vec3 u_eye_light_z;               // light x, y and view z of the eye
uniform vec2 u_depth;
uniform vec4 u_cover_weights;
uniform float u_half_size;
uniform sampler2D u_shadow;
out vec4 o_colour;
void main() {
  float t = -u_eye.y / v_ray.y;
  vec2 p = u_eye.xz + t * v_ray.xz;
  if (!(t > 0.0) || max(abs(p.x), abs(p.y)) > u_half_size) {
    o_colour = vec4(u_sky, 1.0);
    gl_FragDepth = 1.0;
    return;
  }
  vec2 g = floor(p / 0.5);
  vec3 base = mix(vec3(0.40, 0.48, 0.36), vec3(0.56, 0.63, 0.50), mod(g.x + g.y, 2.0));
  vec2 f = abs(fract(p) - 0.5);
  if (max(f.x, f.y) > 0.488) base *= 0.75;
  vec3 l = u_eye_light_z + t * v_light_z;
#ifdef SHADOWED
  float shadow = dot(texture(u_shadow, l.xy * 0.5 + 0.5), u_cover_weights);
#else
  float shadow = 0.0;
#endif
  o_colour = vec4(base * (u_base_light.x + u_base_light.y * (1.0 - shadow)), 1.0);
  gl_FragDepth = clamp(0.5 - 0.5 * (u_depth.x + u_depth.y / l.z), 0.0, 1.0);
}
)";

std::string figure_vertex(const char* body) { return std::string("#version 330 core\n") + kFigureCommon + body; }
std::string figure_fragment(const char* body) { return std::string("#version 330 core\n") + kFigureShade + body; }

const glm::vec3 kSky{0.62f, 0.76f, 0.92f};
const glm::vec3 kFigure{0.78f, 0.62f, 0.50f};
const glm::vec3 kBall{0.85f, 0.35f, 0.2f};
constexpr float kGroundHalfSize = 150.0f;  // m
constexpr double kBigBall = 0.06;          // m: balls this big get more corners

struct Mesh {
  GLuint vao = 0, vbo = 0, ibo = 0;
  GLsizei count = 0;
  // `components` floats a vertex at attribute 0; with an instance buffer, attributes 2 and 3
  // read two vec4 per instance from it (the buffer stays the caller's).
  void create(const std::vector<float>& vertices, int components, const std::vector<unsigned>& indices, GLuint instances) {
    glGenVertexArrays(1, &vao);
    glBindVertexArray(vao);
    glGenBuffers(1, &vbo);
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    glBufferData(GL_ARRAY_BUFFER, vertices.size() * sizeof(float), vertices.data(), GL_STATIC_DRAW);
    glGenBuffers(1, &ibo);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ibo);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, indices.size() * sizeof(unsigned), indices.data(), GL_STATIC_DRAW);
    glVertexAttribPointer(0, components, GL_FLOAT, GL_FALSE, components * sizeof(float), nullptr);
    glEnableVertexAttribArray(0);
    if (instances) {
      glBindBuffer(GL_ARRAY_BUFFER, instances);
      point_instances(0);
      glEnableVertexAttribArray(2);
      glEnableVertexAttribArray(3);
      glVertexAttribDivisor(2, 1);
      glVertexAttribDivisor(3, 1);
    }
    count = static_cast<GLsizei>(indices.size());
    glBindVertexArray(0);
  }
  // Instance attributes start at instance `first` of the bound GL_ARRAY_BUFFER (VAO bound).
  static void point_instances(std::size_t first) {
    const std::size_t stride = 8 * sizeof(float);
    glVertexAttribPointer(2, 4, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(first * stride));
    glVertexAttribPointer(3, 4, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(first * stride + 4 * sizeof(float)));
  }
  void draw_instances(GLuint instances, std::size_t first, int n) const {
    if (n <= 0) return;
    glBindVertexArray(vao);
    glBindBuffer(GL_ARRAY_BUFFER, instances);
    point_instances(first);
    glDrawElementsInstanced(GL_TRIANGLES, count, GL_UNSIGNED_INT, nullptr, n);
  }
  void destroy() {
    const GLuint buffers[] = {vbo, ibo};
    glDeleteBuffers(2, buffers);
    glDeleteVertexArrays(1, &vao);
  }
};

// The regular polygon with `corners` corners on the unit circle, as a zig-zag of triangles
// (no slivers meeting in one point).
Mesh polygon_mesh(int corners, GLuint instances) {
  std::vector<float> v;
  for (int i = 0; i < corners; ++i) {
    const double a = 2 * M_PI * i / corners;
    v.insert(v.end(), {static_cast<float>(std::cos(a)), static_cast<float>(std::sin(a))});
  }
  std::vector<unsigned> order{0};  // 0, 1, n-1, 2, n-2, ...
  for (int lo = 1, hi = corners - 1; lo <= hi;) order.push_back(order.size() % 2 == 1 ? lo++ : hi--);
  std::vector<unsigned> idx;
  for (std::size_t i = 2; i < order.size(); ++i) idx.insert(idx.end(), {order[i - 2], order[i - 1], order[i]});
  Mesh m;
  m.create(v, 2, idx, instances);
  return m;
}

Mesh quad_mesh(GLuint instances) {
  Mesh m;
  m.create({0, -1, 1, -1, 1, 1, 0, 1}, 2, {0, 1, 2, 0, 2, 3}, instances);
  return m;
}

void check_framebuffer(const char* what) {
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw std::runtime_error(std::string("renderer: framebuffer incomplete: ") + what);
}

void put(std::vector<float>& out, std::size_t i, const glm::dvec3& a, double aw, const glm::dvec3& b, double bw) {
  float* p = out.data() + i * 8;
  p[0] = static_cast<float>(a.x); p[1] = static_cast<float>(a.y); p[2] = static_cast<float>(a.z); p[3] = static_cast<float>(aw);
  p[4] = static_cast<float>(b.x); p[5] = static_cast<float>(b.y); p[6] = static_cast<float>(b.z); p[7] = static_cast<float>(bw);
}

// A linked program and the locations of the uniforms the shaders above use (-1: not in it).
struct Program {
  GLuint id = 0;
  GLint vp = -1, eye = -1, view_z = -1, depth = -1, towards_light = -1, colour = -1;  // figure
  GLint inv_vp = -1, light_vp = -1, eye_light_z = -1, base_light = -1, sky = -1, half_size = -1, cover_weights = -1, shadow = -1;  // ground
  Program() = default;
  Program(const std::string& vertex, const std::string& fragment) : id(detail::link_program(vertex.c_str(), fragment.c_str())) {
    const auto at = [this](const char* name) { return glGetUniformLocation(id, name); };
    vp = at("u_vp"); eye = at("u_eye"); view_z = at("u_view_z"); depth = at("u_depth");
    towards_light = at("u_towards_light"); colour = at("u_colour");
    inv_vp = at("u_inv_vp"); light_vp = at("u_light_vp"); eye_light_z = at("u_eye_light_z"); base_light = at("u_base_light");
    sky = at("u_sky"); half_size = at("u_half_size"); cover_weights = at("u_cover_weights"); shadow = at("u_shadow");
  }
};

}  // namespace

struct Renderer::Gl {
  Program ball, limb, ball_cover, limb_cover, ground, shadowed_ground;
  GLuint ball_instances = 0, limb_instances = 0;
  Mesh big_ball, small_ball, fine_ball, limb_quad;
  GLuint empty_vao = 0;  // for the sky-and-ground triangle
  GLuint shadow_fbo = 0, shadow_tex = 0;
  GLuint scene_fbo = 0, scene_colour = 0, scene_depth = 0;  // multisampled
  GLuint frame_fbo = 0, frame_tex = 0, background_fbo = 0, background_tex = 0;
  std::size_t ball_capacity = 0, limb_capacity = 0;  // floats the instance buffers hold
};

Renderer::Renderer(int width, int height, SceneOptions options, Camera camera)
    : gl_(std::make_unique<Gl>()), width_(width), height_(height), options_(options), camera_(camera) {
  if (width < 16 || height < 16 || width > 8192 || height > 8192)
    throw std::invalid_argument("renderer: size must be between 16 and 8192 pixels");
  const int n = options_.blur_samples;
  if (n != 1 && n != 2 && n != 4) throw std::invalid_argument("renderer: blur samples must be 1, 2 or 4");
  const int msaa = std::max(options_.msaa, 1);
  if (msaa != 1 && msaa != 2 && msaa != 4 && msaa != 8 && msaa != 16) throw std::invalid_argument("renderer: msaa must be 0, 1, 2, 4, 8 or 16");
  samples_ = std::max(msaa, n);
  view_ = camera_.view();
  projection_ = camera_.projection(static_cast<double>(width_) / height_);
  GLint max_samples = 1;
  glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
  if (samples_ > max_samples)
    throw std::invalid_argument("renderer: " + std::to_string(samples_) + " samples per pixel asked (msaa and blur samples); this OpenGL offers " +
                                std::to_string(max_samples));
  if (options_.shadow_size < 64 || options_.shadow_size > 8192) throw std::invalid_argument("renderer: shadow size must be 64 to 8192 texels");
  if (!(options_.sphere_radius > 0)) throw std::invalid_argument("renderer: the sphere radius must be positive");

  Gl& g = *gl_;
  g.ball = Program(figure_vertex(kBallVert), figure_fragment(kBallFrag));
  g.limb = Program(figure_vertex(kLimbVert), figure_fragment(kLimbFrag));
  g.ball_cover = Program(figure_vertex(kBallVert), std::string("#version 330 core\n") + kCoverFrag);
  g.limb_cover = Program(figure_vertex(kLimbVert), std::string("#version 330 core\n") + kCoverFrag);
  g.ground = Program(kGroundVert, std::string("#version 330 core\n") + kGroundFrag);
  g.shadowed_ground = Program(kGroundVert, std::string("#version 330 core\n#define SHADOWED\n") + kGroundFrag);
  set_fixed_uniforms();
  glGenBuffers(1, &g.ball_instances);
  glGenBuffers(1, &g.limb_instances);
  g.big_ball = polygon_mesh(16, g.ball_instances);
  g.small_ball = polygon_mesh(10, g.ball_instances);
  g.fine_ball = polygon_mesh(48, g.ball_instances);
  g.limb_quad = quad_mesh(g.limb_instances);
  glGenVertexArrays(1, &g.empty_vao);

  // The shadow map: one colour channel per sub-frame, filtered.
  glGenTextures(1, &g.shadow_tex);
  glBindTexture(GL_TEXTURE_2D, g.shadow_tex);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, options_.shadow_size, options_.shadow_size, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_BORDER);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_BORDER);
  const float uncovered[4] = {0, 0, 0, 0};
  glTexParameterfv(GL_TEXTURE_2D, GL_TEXTURE_BORDER_COLOR, uncovered);
  glGenFramebuffers(1, &g.shadow_fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, g.shadow_fbo);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, g.shadow_tex, 0);
  check_framebuffer("shadow");

  // The multisampled scene (one sample per pixel when neither blur nor anti-aliasing asks more).
  glGenFramebuffers(1, &g.scene_fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, g.scene_fbo);
  glGenRenderbuffers(1, &g.scene_colour);
  glBindRenderbuffer(GL_RENDERBUFFER, g.scene_colour);
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples_ > 1 ? samples_ : 0, GL_RGBA8, width, height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, g.scene_colour);
  glGenRenderbuffers(1, &g.scene_depth);
  glBindRenderbuffer(GL_RENDERBUFFER, g.scene_depth);
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples_ > 1 ? samples_ : 0, GL_DEPTH_COMPONENT24, width, height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, g.scene_depth);
  check_framebuffer("scene");

  const auto colour_target = [&](GLuint& fbo, GLuint& tex, const char* what) {
    glGenFramebuffers(1, &fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glGenTextures(1, &tex);
    glBindTexture(GL_TEXTURE_2D, tex);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, width, height, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, tex, 0);
    check_framebuffer(what);
  };
  colour_target(g.frame_fbo, g.frame_tex, "frame");
  colour_target(g.background_fbo, g.background_tex, "background");

  // The background: sky and ground without the figure, as every frame draws them.
  const Region all{0, 0, width_, height_};
  draw_region(all, {}, 0, glm::mat4(1.0f));
  copy(all, g.scene_fbo, g.background_fbo);
  copy(all, g.background_fbo, g.frame_fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

Renderer::~Renderer() {
  Gl& g = *gl_;
  for (Mesh* m : {&g.big_ball, &g.small_ball, &g.fine_ball, &g.limb_quad}) m->destroy();
  glDeleteVertexArrays(1, &g.empty_vao);
  const GLuint buffers[] = {g.ball_instances, g.limb_instances};
  glDeleteBuffers(2, buffers);
  const GLuint fbos[] = {g.shadow_fbo, g.scene_fbo, g.frame_fbo, g.background_fbo};
  glDeleteFramebuffers(4, fbos);
  const GLuint textures[] = {g.shadow_tex, g.frame_tex, g.background_tex};
  glDeleteTextures(3, textures);
  const GLuint rbs[] = {g.scene_colour, g.scene_depth};
  glDeleteRenderbuffers(2, rbs);
  for (const Program* p : {&g.ball, &g.limb, &g.ball_cover, &g.limb_cover, &g.ground, &g.shadowed_ground}) glDeleteProgram(p->id);
}

void Renderer::fill_instances(const Track& track, double t) {
  const int n = options_.blur_samples;
  const bool sphere = options_.mode == Mode::Sphere;
  const bool head = !sphere && track.head >= 0 && track.head_end >= 0;
  big_balls_ = small_balls_ = limbs_ = 0;
  if (options_.draw_figure && sphere) big_balls_ = 1;
  if (options_.draw_figure && !sphere) {
    big_balls_ = head ? 1 : 0;
    for (double r : track.joint_radius) {
      big_balls_ += r >= kBigBall ? 1 : 0;
      small_balls_ += r > 0 && r < kBigBall ? 1 : 0;
    }
    limbs_ = static_cast<int>(track.bones.size());
  }
  const int balls = big_balls_ + small_balls_;
  // Sized once per track shape.
  if (static_cast<int>(pose_.size()) != track.joints) pose_.resize(track.joints);
  ball_data_.resize(static_cast<std::size_t>(n) * balls * 8);
  limb_data_.resize(static_cast<std::size_t>(n) * limbs_ * 8);

  // The bounding box, and the screen rectangle (GL pixels) of every part and of its shadow on
  // the ground (the shadow of a ball of radius r has a radius of at most r / |light.y|, plus
  // the shadow map's filter).
  bounds_lo_ = glm::dvec3(1e30);
  bounds_hi_ = glm::dvec3(-1e30);
  const glm::dvec3 light = glm::normalize(options_.light_direction);
  const bool ground_shadow = options_.shadows && light.y < -1e-3;
  const glm::dmat4 to_clip = projection_ * view_;
  const double pixels_per_unit = projection_[1][1] * 0.5 * height_;  // at a depth of 1 m
  struct Box { double x0 = 1e30, y0 = 1e30, x1 = -1e30, y1 = -1e30; } body, shadow;
  bool whole = false;
  const auto reach = [&](Box& box, const glm::dvec3& p, double r) {
    const glm::dvec4 clip = to_clip * glm::dvec4(p, 1.0);
    if (clip.w < camera_.near_plane + r) {
      whole = true;
      return;
    }
    const double px = (clip.x / clip.w * 0.5 + 0.5) * width_, py = (clip.y / clip.w * 0.5 + 0.5) * height_;
    const double rp = r * pixels_per_unit / clip.w;
    box = {std::min(box.x0, px - rp), std::min(box.y0, py - rp), std::max(box.x1, px + rp), std::max(box.y1, py + rp)};
  };
  const auto grow = [&](const glm::dvec3& c, double r) {
    bounds_lo_ = glm::min(bounds_lo_, c - r);
    bounds_hi_ = glm::max(bounds_hi_, c + r);
    reach(body, c, r);
    if (ground_shadow) reach(shadow, c + (-c.y / light.y) * light, r / -light.y + 0.03);
  };
  for (int s = 0; s < n && balls > 0; ++s) {
    const double ts = n == 1 ? t : t - options_.blur_span * (1.0 - static_cast<double>(s) / (n - 1));
    glm::dvec3 com;
    track.pose_at(ts, pose_, com);
    // Big balls first, then small ones: each a contiguous run per sub-frame.
    std::size_t big = static_cast<std::size_t>(s) * balls, small = big + big_balls_;
    if (sphere) {
      put(ball_data_, big, com, 0, glm::dvec3(options_.sphere_radius, 0, 0), 0);
      grow(com, options_.sphere_radius);
      continue;
    }
    for (int j = 0; j < track.joints; ++j) {
      const double r = track.joint_radius[j];
      if (r <= 0) continue;
      put(ball_data_, r >= kBigBall ? big++ : small++, pose_[j], 0, glm::dvec3(r, 0, 0), 0);
      grow(pose_[j], r);
    }
    if (head) {
      const glm::dvec3 a = pose_[track.head], e = pose_[track.head_end];
      const double r = 0.9 * std::max(0.08, 0.55 * glm::length(e - a));
      put(ball_data_, big++, 0.5 * (a + e), 0, glm::dvec3(r, 0, 0), 0);
      grow(0.5 * (a + e), r);
    }
    std::size_t l = static_cast<std::size_t>(s) * limbs_;
    for (const Track::Bone& bone : track.bones) {
      put(limb_data_, l++, pose_[bone.from], bone.r0, pose_[bone.to], bone.r1);
      grow(pose_[bone.from], bone.r0);
      grow(pose_[bone.to], bone.r1);
    }
  }

  Gl& g = *gl_;
  const auto upload = [](GLuint buffer, std::size_t& capacity, const std::vector<float>& data) {
    if (data.empty()) return;
    glBindBuffer(GL_ARRAY_BUFFER, buffer);
    if (data.size() > capacity) {  // once per track shape
      capacity = data.size();
      glBufferData(GL_ARRAY_BUFFER, capacity * sizeof(float), nullptr, GL_STREAM_DRAW);
    }
    glBufferSubData(GL_ARRAY_BUFFER, 0, data.size() * sizeof(float), data.data());
  };
  upload(g.ball_instances, g.ball_capacity, ball_data_);
  upload(g.limb_instances, g.limb_capacity, limb_data_);

  // In GL pixels, 2 more round, clipped to the frame.
  const auto region = [&](const Box& b) {
    if (b.x1 < b.x0) return Region{};
    const int x0 = std::clamp(static_cast<int>(std::floor(b.x0)) - 2, 0, width_), x1 = std::clamp(static_cast<int>(std::ceil(b.x1)) + 2, 0, width_);
    const int y0 = std::clamp(static_cast<int>(std::floor(b.y0)) - 2, 0, height_), y1 = std::clamp(static_cast<int>(std::ceil(b.y1)) + 2, 0, height_);
    return Region{x0, y0, std::max(x1 - x0, 0), std::max(y1 - y0, 0)};
  };
  if (whole) {
    body_reach_ = shadow_reach_ = {0, 0, width_, height_};
    return;
  }
  body_reach_ = region(body);
  shadow_reach_ = region(shadow);
}

void Renderer::set_fixed_uniforms() const {
  const Gl& g = *gl_;
  const glm::dmat4 to_clip = projection_ * view_;
  const glm::mat4 vp(to_clip), inv_vp(glm::inverse(to_clip));
  const glm::vec3 eye(camera_.eye), towards_light(-glm::normalize(options_.light_direction));
  const glm::vec4 view_z(view_[0][2], view_[1][2], view_[2][2], view_[3][2]);
  const glm::vec2 depth(projection_[2][2], projection_[3][2]);
  for (const Program* p : {&g.ball, &g.limb}) {
    glUseProgram(p->id);
    glUniformMatrix4fv(p->vp, 1, GL_FALSE, glm::value_ptr(vp));
    glUniform4f(p->eye, eye.x, eye.y, eye.z, 1.0f);
    glUniform4fv(p->view_z, 1, glm::value_ptr(view_z));
    glUniform2fv(p->depth, 1, glm::value_ptr(depth));
    glUniform3fv(p->towards_light, 1, glm::value_ptr(towards_light));
    glUniform3fv(p->colour, 1, glm::value_ptr(options_.mode == Mode::Sphere ? kBall : kFigure));
  }
  for (const Program* p : {&g.ball_cover, &g.limb_cover}) {  // seen from the light
    glUseProgram(p->id);
    glUniform4f(p->eye, towards_light.x, towards_light.y, towards_light.z, 0.0f);
  }
  for (const Program* p : {&g.ground, &g.shadowed_ground}) {
    glUseProgram(p->id);
    glUniformMatrix4fv(p->inv_vp, 1, GL_FALSE, glm::value_ptr(inv_vp));
    glUniform4fv(p->view_z, 1, glm::value_ptr(view_z));
    glUniform3fv(p->eye, 1, glm::value_ptr(eye));
    glUniform2fv(p->depth, 1, glm::value_ptr(depth));
    glUniform3f(p->base_light, 0.35f, 0.65f * std::max(towards_light.y, 0.0f), 0.0f);
    glUniform3fv(p->sky, 1, glm::value_ptr(kSky));
    glUniform1f(p->half_size, kGroundHalfSize);
    glUniform1i(p->shadow, 0);
  }
}

void Renderer::draw_figure(int subframe, bool shadow_pass) const {
  const Gl& g = *gl_;
  const std::size_t first = static_cast<std::size_t>(subframe) * (big_balls_ + small_balls_);
  glUseProgram((shadow_pass ? g.ball_cover : g.ball).id);
  (options_.mode == Mode::Sphere ? g.fine_ball : g.big_ball).draw_instances(g.ball_instances, first, big_balls_);
  g.small_ball.draw_instances(g.ball_instances, first + big_balls_, small_balls_);
  glUseProgram((shadow_pass ? g.limb_cover : g.limb).id);
  g.limb_quad.draw_instances(g.limb_instances, static_cast<std::size_t>(subframe) * limbs_, limbs_);
}

void Renderer::draw_region(const Region& r, const Region& shadowed, int subframes, const glm::mat4& light_vp) {
  const Gl& g = *gl_;
  const int per = samples_ / options_.blur_samples;  // samples each sub-frame owns
  glm::vec4 weights(0.0f);
  if (options_.shadows)
    for (int s = 0; s < subframes; ++s) weights[s] = 1.0f / subframes;

  glBindFramebuffer(GL_FRAMEBUFFER, g.scene_fbo);
  glViewport(0, 0, width_, height_);
  glEnable(GL_SCISSOR_TEST);
  glScissor(r.x, r.y, r.w, r.h);
  glEnable(GL_DEPTH_TEST);
  // Sky and ground once for every sample (colour and depth), the ground's shadow the mean of
  // the sub-frames' shadows.
  glDepthFunc(GL_ALWAYS);
  const glm::vec3 eye(camera_.eye);
  const glm::vec4 eye_light = light_vp * glm::vec4(eye, 1.0f);
  const float eye_z = static_cast<float>(glm::dot(glm::dvec3(view_[0][2], view_[1][2], view_[2][2]), camera_.eye) + view_[3][2]);
  for (const Program* p : {&g.ground, &g.shadowed_ground}) {
    glUseProgram(p->id);
    glUniformMatrix4fv(p->light_vp, 1, GL_FALSE, glm::value_ptr(light_vp));
    glUniform3f(p->eye_light_z, eye_light.x, eye_light.y, eye_z);
    glUniform4fv(p->cover_weights, 1, glm::value_ptr(weights));
  }
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, g.shadow_tex);
  glBindVertexArray(g.empty_vao);
  glUseProgram(g.ground.id);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  // Where the shadow can fall, with the shadow map (its lookup is most of the ground's cost).
  if (options_.shadows && subframes > 0 && shadowed.w > 0 && shadowed.h > 0) {
    glScissor(shadowed.x, shadowed.y, shadowed.w, shadowed.h);
    glUseProgram(g.shadowed_ground.id);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glScissor(r.x, r.y, r.w, r.h);
  }
  glDepthFunc(GL_LESS);
  // Each sub-frame's figure into its own samples.
  if (samples_ > 1 && subframes > 0) glEnable(GL_SAMPLE_MASK);
  for (int s = 0; s < subframes; ++s) {
    if (samples_ > 1) glSampleMaski(0, ((1u << per) - 1u) << (s * per));
    draw_figure(s, false);
  }
  glDisable(GL_SAMPLE_MASK);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_SCISSOR_TEST);
}

void Renderer::draw(const Track& track, double t) {
  Gl& g = *gl_;
  const int n = options_.blur_samples;
  fill_instances(track, t);

  // Start from the background, where the last frame drew.
  for (Region& d : dirty_) {
    copy(d, g.background_fbo, g.frame_fbo);
    d = {};
  }
  if (big_balls_ + small_balls_ + limbs_ == 0) {
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    return;
  }

  // A light box round the figure, from all sub-frames; its shadow is inside the box's columns.
  const glm::dvec3 light = glm::normalize(options_.light_direction);
  const glm::dvec3 centre = 0.5 * (bounds_lo_ + bounds_hi_);
  const double radius = 0.5 * glm::length(bounds_hi_ - bounds_lo_) + 0.05;
  const glm::dvec3 up = std::abs(light.y) > 0.99 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
  const glm::mat4 light_vp = glm::mat4(glm::ortho(-radius, radius, -radius, radius, 0.5, 1.0 + 2 * radius) *
                                       glm::lookAt(centre - (radius + 1.0) * light, centre, up));
  if (options_.shadows) {
    glBindFramebuffer(GL_FRAMEBUFFER, g.shadow_fbo);
    glViewport(0, 0, options_.shadow_size, options_.shadow_size);
    glClearColor(0, 0, 0, 0);
    glClear(GL_COLOR_BUFFER_BIT);
    for (const Program* p : {&g.ball_cover, &g.limb_cover}) {
      glUseProgram(p->id);
      glUniformMatrix4fv(p->vp, 1, GL_FALSE, glm::value_ptr(light_vp));
    }
    for (int s = 0; s < n; ++s) {
      glColorMask(s == 0, s == 1, s == 2, s == 3);
      draw_figure(s, true);
    }
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  }

  draw_region(body_reach_, shadow_reach_, n, light_vp);
  dirty_ = {body_reach_, options_.shadows ? shadow_reach_ : Region{}};
  for (const Region& d : dirty_) copy(d, g.scene_fbo, g.frame_fbo);  // resolving the samples
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

void Renderer::copy(const Region& r, unsigned from_fbo, unsigned to_fbo) const {
  if (r.w <= 0 || r.h <= 0) return;
  glBindFramebuffer(GL_READ_FRAMEBUFFER, from_fbo);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, to_fbo);
  glBlitFramebuffer(r.x, r.y, r.x + r.w, r.y + r.h, r.x, r.y, r.x + r.w, r.y + r.h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
}

void Renderer::finish() const { glFinish(); }

void Renderer::blit_to_screen(int w, int h) const {
  glBindFramebuffer(GL_READ_FRAMEBUFFER, gl_->frame_fbo);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
  glBlitFramebuffer(0, 0, width_, height_, 0, 0, w, h, GL_COLOR_BUFFER_BIT, GL_LINEAR);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

void Renderer::read_rgb(std::vector<std::uint8_t>& out) const {
  out.resize(static_cast<std::size_t>(width_) * height_ * 3);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, gl_->frame_fbo);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, width_, height_, GL_RGB, GL_UNSIGNED_BYTE, out.data());
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  // GL's first row is the bottom one.
  const std::size_t row = static_cast<std::size_t>(width_) * 3;
  for (int y = 0; y < height_ / 2; ++y)
    std::swap_ranges(out.begin() + y * row, out.begin() + (y + 1) * row, out.begin() + (height_ - 1 - y) * row);
}

}  // namespace ballistic::display
