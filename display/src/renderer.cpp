#include "ballistic/display/renderer.h"

#include "figure_shaders.h"
#include "gl_objects.h"
#include "ground_shaders.h"

#include "gl_api.h"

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
// - Only the rectangles that the figure and its shadow can reach (over the exposure) are
//   drawn again into a multisampled target (sky and ground in one ray-cast pass, the shadow
//   map read only in the shadow's rectangle, then the figure, with depth) and resolved onto it.
// - Motion blur integrates the exposure (blur_span before t) in one draw, with the parts where
//   they are at its start and end (moving linearly between). The exposure's blur_samples slices
//   share out each pixel's samples, and each sample is kept in proportion to the part of its
//   slice it is covered for (figure_shaders.h), so resolving the samples blends a continuous
//   smear, not copies. Each slice keeps samples / blur_samples samples for its edges; each pixel
//   is drawn once and shaded once per slice it keeps samples for.
// - The fragment shaders' loops over samples and slices have counts fixed when the renderer is
//   made (they are compiled in), so they unroll and index the sample positions by constants:
//   with the counts as uniforms, a frame took 1.4 times as long.
// - The figure is smooth-shaded balls and tapered limbs drawn as camera-facing polygons whose
//   fragment shader computes the true surface normal and depth: a ball is a 10- to 48-gon, a
//   limb one quad (its silhouette), so a figure is a few hundred large triangles whose edges
//   are real geometry for the multisampling.
// - The shadow map is rendered from the light, fitted tightly round the figure, in one pass over
//   the whole exposure: each texel holds the part of it that the texel is covered for, and the
//   ground (the only receiver, below every caster) reads one filtered texel.
// - Instance data lives in buffers sized once per track shape: a frame allocates nothing.

namespace ballistic::display {
namespace {

const glm::vec3 kSky{0.62f, 0.76f, 0.92f};
const glm::vec3 kFigure{0.78f, 0.62f, 0.50f};
const glm::vec3 kBall{0.85f, 0.35f, 0.2f};
constexpr float kGroundHalfSize = 150.0f;  // m
constexpr double kBigBall = 0.06;          // m: balls this big get more corners
constexpr int kMaxSamples = 16;            // per pixel: the figure shaders' u_sample_at holds this many

// Part i of `out`, whose parts are `vec4s` vec4 long: (a, aw) and, for two, (b, bw).
void put(std::vector<float>& out, int vec4s, std::size_t i, const glm::dvec3& a, double aw, const glm::dvec3& b = {}, double bw = 0) {
  float* p = out.data() + i * 4 * vec4s;
  p[0] = static_cast<float>(a.x); p[1] = static_cast<float>(a.y); p[2] = static_cast<float>(a.z); p[3] = static_cast<float>(aw);
  if (vec4s < 2) return;
  p[4] = static_cast<float>(b.x); p[5] = static_cast<float>(b.y); p[6] = static_cast<float>(b.z); p[7] = static_cast<float>(bw);
}

// A linked program and the locations of the uniforms the shaders above use (-1: not in it).
struct Program {
  detail::GlObject object;
  GLint vp = -1, eye = -1, view_z = -1, depth = -1, towards_light = -1, colour = -1;  // figure
  GLint viewport = -1, px_per_m = -1, sample_at = -1;
  GLint inv_vp = -1, light_vp = -1, eye_light_z = -1, base_light = -1, sky = -1, half_size = -1, shadow_weight = -1, shadow = -1;  // ground
  Program() = default;
  GLuint id() const { return object.id(); }
  Program(const std::string& vertex, const std::string& fragment)
      : object(detail::link_program(vertex.c_str(), fragment.c_str())) {
    const auto at = [this](const char* name) { return glGetUniformLocation(id(), name); };
    vp = at("u_vp"); eye = at("u_eye"); view_z = at("u_view_z"); depth = at("u_depth");
    towards_light = at("u_towards_light"); colour = at("u_colour");
    viewport = at("u_viewport"); px_per_m = at("u_px_per_m"); sample_at = at("u_sample_at");
    inv_vp = at("u_inv_vp"); light_vp = at("u_light_vp"); eye_light_z = at("u_eye_light_z"); base_light = at("u_base_light");
    sky = at("u_sky"); half_size = at("u_half_size"); shadow_weight = at("u_shadow_weight"); shadow = at("u_shadow");
  }
};

// A colour target: a framebuffer and the texture it draws into.
struct Target {
  detail::GlObject fbo, tex;
};

Target colour_target(int width, int height, GLenum filter, const char* what) {
  Target t{detail::make_framebuffer(), detail::make_texture()};
  glBindFramebuffer(GL_FRAMEBUFFER, t.fbo.id());
  glBindTexture(GL_TEXTURE_2D, t.tex.id());
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, width, height, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, filter);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, filter);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, t.tex.id(), 0);
  detail::check_framebuffer(what);
  return t;
}

// The shadow map: the exposure's coverage in the red channel, filtered. Its edge texels are
// uncovered (the light's box is 5 cm wider all round than the figure's bounding sphere, a few
// texels), so clamping to the edge leaves the ground beyond the box unshadowed (OpenGL ES has no
// border colour).
Target shadow_target(int size) {
  GLint max_size = 0;
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &max_size);
  if (size < 64 || size > std::min(8192, static_cast<int>(max_size)))
    throw std::invalid_argument("renderer: shadow size must be 64 to " + std::to_string(std::min(8192, static_cast<int>(max_size))) + " texels");
  Target t = colour_target(size, size, GL_LINEAR, "shadow");
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  return t;
}

// The multisampled scene: colour and depth renderbuffers (0 samples: a plain one).
struct Scene {
  detail::GlObject fbo, colour, depth;
};

Scene scene_target(int width, int height, int samples) {
  Scene s{detail::make_framebuffer(), detail::make_renderbuffer(), detail::make_renderbuffer()};
  glBindFramebuffer(GL_FRAMEBUFFER, s.fbo.id());
  glBindRenderbuffer(GL_RENDERBUFFER, s.colour.id());
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples > 1 ? samples : 0, GL_RGBA8, width, height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, s.colour.id());
  glBindRenderbuffer(GL_RENDERBUFFER, s.depth.id());
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples > 1 ? samples : 0, GL_DEPTH_COMPONENT24, width, height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, s.depth.id());
  detail::check_framebuffer("scene");
  return s;
}

// Samples per pixel for these options: max(msaa, blur samples). Throws for what this OpenGL
// cannot honour.
int samples_for(int width, int height, const SceneOptions& options) {
  if (width < 16 || height < 16 || width > 8192 || height > 8192)
    throw std::invalid_argument("renderer: size must be between 16 and 8192 pixels");
  const int n = options.blur_samples;
  if (n != 1 && n != 2 && n != 4) throw std::invalid_argument("renderer: blur samples must be 1, 2 or 4");
  const int msaa = std::max(options.msaa, 1);
  if (msaa != 1 && msaa != 2 && msaa != 4 && msaa != 8 && msaa != 16) throw std::invalid_argument("renderer: msaa must be 0, 1, 2, 4, 8 or 16");
  const int samples = std::max(msaa, n);
  GLint max_samples = 1;
  glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
  if (samples > max_samples)
    throw std::invalid_argument("renderer: " + std::to_string(samples) + " samples per pixel asked (msaa and blur samples); this OpenGL offers " +
                                std::to_string(max_samples));
  return samples;
}

// The samples per pixel the bound scene target was given: an OpenGL may give more than asked.
// Throws if the slices cannot share them out, or if they are more than the figure shaders hold.
int samples_given(int asked, int slices) {
  if (asked <= 1) return asked;
  GLint given = 0;
  glGetIntegerv(GL_SAMPLES, &given);
  if (given == asked) return asked;
  if (given < asked || given > kMaxSamples || given % slices != 0)
    throw std::invalid_argument("renderer: asked for " + std::to_string(asked) + " samples per pixel, this OpenGL gave " + std::to_string(given));
  return given;
}

// Where each sample of the scene target `fbo` lies in its pixel (0 to 1), kMaxSamples (x, y)
// pairs into `out`; a single-sampled target's is the centre. OpenGL says where. OpenGL ES 3.0
// cannot, and there the figure's coverage goes to the samples by alpha (figure_shaders.h), so
// its shaders' samples take the standard pattern of Direct3D, which WebGL's implementations use.
void sample_positions(GLuint fbo, int samples, float* out) {
  for (int i = 0; i < 2 * kMaxSamples; ++i) out[i] = 0.5f;
#ifdef __EMSCRIPTEN__
  (void)fbo;
  static constexpr float two[4] = {0.75f, 0.75f, 0.25f, 0.25f};
  static constexpr float four[8] = {0.375f, 0.125f, 0.875f, 0.375f, 0.125f, 0.625f, 0.625f, 0.875f};
  if (samples == 2) std::copy(two, two + 4, out);
  if (samples == 4) std::copy(four, four + 8, out);
  if (samples != 1 && samples != 2 && samples != 4)
    throw std::invalid_argument("renderer: in WebGL, 1, 2 or 4 samples per pixel (msaa and blur samples); this one gives " + std::to_string(samples));
#else
  glBindFramebuffer(GL_FRAMEBUFFER, fbo);
  for (int i = 0; samples > 1 && i < samples; ++i) glGetMultisamplefv(GL_SAMPLE_POSITION, static_cast<GLuint>(i), out + 2 * i);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
#endif
}

}  // namespace

// Every GL object of a renderer, each freed with it (or with a constructor that throws).
struct Renderer::Gl {
  Program ball, limb, ball_cover, limb_cover, ground, shadowed_ground;
  detail::GlObject ball_instances, limb_instances;
  detail::Mesh big_ball, small_ball, fine_ball, limb_quad;
  detail::GlObject empty_vao;  // for the sky-and-ground triangle
  Target shadow;
  Scene scene;
  Target frame, background;
  std::size_t ball_capacity = 0, limb_capacity = 0;  // floats the instance buffers hold
};

Renderer::Renderer(int width, int height, SceneOptions options, Camera camera)
    : gl_(std::make_unique<Gl>()), width_(width), height_(height), options_(options), camera_(camera) {
  samples_ = samples_for(width, height, options_);
  view_ = camera_.view();
  projection_ = camera_.projection(static_cast<double>(width_) / height_);
  Gl& g = *gl_;
  g.scene = scene_target(width, height, samples_);
  samples_ = samples_given(samples_, options_.blur_samples);
  const std::string ball_vert = std::string(detail::kFigureCommon) + detail::kBallVert, limb_vert = std::string(detail::kFigureCommon) + detail::kLimbVert;
  const std::string shade = "#define SAMPLES " + std::to_string(samples_) + "\n#define SLICES " + std::to_string(options_.blur_samples) + "\n" +
                            detail::kFigureShade;
  g.ball = Program(ball_vert, shade + detail::kBallCoverage + detail::kBallShade);
  g.limb = Program(limb_vert, shade + detail::kLimbCoverage + detail::kLimbShade);
  g.ball_cover = Program(ball_vert, std::string(detail::kCoverFrag) + detail::kBallCoverage);
  g.limb_cover = Program(limb_vert, std::string(detail::kCoverFrag) + detail::kLimbCoverage);
  g.ground = Program(detail::kGroundVert, detail::kGroundFrag);
  g.shadowed_ground = Program(detail::kGroundVert, std::string("#define SHADOWED\n") + detail::kGroundFrag);
  g.ball_instances = detail::make_buffer();
  g.limb_instances = detail::make_buffer();
  g.big_ball = detail::polygon_mesh(16, g.ball_instances.id(), 1);
  g.small_ball = detail::polygon_mesh(10, g.ball_instances.id(), 1);
  g.fine_ball = detail::polygon_mesh(48, g.ball_instances.id(), 1);
  g.limb_quad = detail::quad_mesh(g.limb_instances.id(), 2);
  g.empty_vao = detail::make_vertex_array();
  g.shadow = shadow_target(options_.shadow_size);
  set_fixed_uniforms();
  g.frame = colour_target(width, height, GL_NEAREST, "frame");
  g.background = colour_target(width, height, GL_NEAREST, "background");

  // The background: sky and ground without the figure, as every frame draws them.
  const Region all{0, 0, width_, height_};
  draw_region(all, {}, false, glm::mat4(1.0f));
  copy(all, g.scene.fbo.id(), g.background.fbo.id());
  copy(all, g.background.fbo.id(), g.frame.fbo.id());
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

Renderer::~Renderer() = default;

// The bounding box of a frame's figure over the exposure, and the screen rectangles (GL pixels)
// that the figure and its shadow on the ground can reach (the shadow of a ball of radius r has a
// radius of at most r / |light.y|, plus the shadow map's filter).
struct Renderer::Reach {
  struct Box { double x0 = 1e30, y0 = 1e30, x1 = -1e30, y1 = -1e30; };
  glm::dmat4 to_clip;
  double pixels_per_unit;  // at a depth of 1 m
  double near_plane;
  int width, height;
  glm::dvec3 light;
  bool ground_shadow;
  glm::dvec3 lo{1e30}, hi{-1e30};
  Box body, shadow;
  bool whole = false;  // a part is at or behind the near plane: the whole frame

  void add(Box& box, const glm::dvec3& p, double r) {
    const glm::dvec4 clip = to_clip * glm::dvec4(p, 1.0);
    if (clip.w < near_plane + r) {
      whole = true;
      return;
    }
    const double px = (clip.x / clip.w * 0.5 + 0.5) * width, py = (clip.y / clip.w * 0.5 + 0.5) * height;
    const double rp = r * pixels_per_unit / clip.w;
    box = {std::min(box.x0, px - rp), std::min(box.y0, py - rp), std::max(box.x1, px + rp), std::max(box.y1, py + rp)};
  }
  // A ball of radius r at c.
  void grow(const glm::dvec3& c, double r) {
    lo = glm::min(lo, c - r);
    hi = glm::max(hi, c + r);
    add(body, c, r);
    if (ground_shadow) add(shadow, c + (-c.y / light.y) * light, r / -light.y + 0.03);
  }
  // In GL pixels, 2 more round, clipped to the frame.
  Region region(const Box& b) const {
    if (whole) return Region{0, 0, width, height};
    if (b.x1 < b.x0) return Region{};
    const int x0 = std::clamp(static_cast<int>(std::floor(b.x0)) - 2, 0, width), x1 = std::clamp(static_cast<int>(std::ceil(b.x1)) + 2, 0, width);
    const int y0 = std::clamp(static_cast<int>(std::floor(b.y0)) - 2, 0, height), y1 = std::clamp(static_cast<int>(std::ceil(b.y1)) + 2, 0, height);
    return Region{x0, y0, std::max(x1 - x0, 0), std::max(y1 - y0, 0)};
  }
};

void Renderer::count_parts(const Track& track) {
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
  // Sized once per track shape: the parts at the exposure's start and end.
  if (static_cast<int>(pose_.size()) != track.joints) pose_.resize(track.joints);
  ball_data_.resize(std::size_t{2} * (big_balls_ + small_balls_) * 4);
  limb_data_.resize(std::size_t{2} * limbs_ * 8);
}

void Renderer::pose_at(const Track& track, int k, double tk, Reach& reach) {
  // Big balls first, then small ones: each a contiguous run per time.
  std::size_t big = static_cast<std::size_t>(k) * (big_balls_ + small_balls_), small = big + big_balls_;
  if (options_.mode == Mode::Sphere) {
    const glm::dvec3 centre = track.sphere_at(tk);
    put(ball_data_, 1, big, centre, track.sphere_radius);
    reach.grow(centre, track.sphere_radius);
    return;
  }
  glm::dvec3 com;
  track.pose_at(tk, pose_, com);
  for (int j = 0; j < track.joints; ++j) {
    const double r = track.joint_radius[j];
    if (r <= 0) continue;
    put(ball_data_, 1, r >= kBigBall ? big++ : small++, pose_[j], r);
    reach.grow(pose_[j], r);
  }
  if (track.head >= 0 && track.head_end >= 0) {
    const glm::dvec3 a = pose_[track.head], e = pose_[track.head_end];
    const double r = 0.9 * std::max(0.08, 0.55 * glm::length(e - a));
    put(ball_data_, 1, big++, 0.5 * (a + e), r);
    reach.grow(0.5 * (a + e), r);
  }
  std::size_t l = static_cast<std::size_t>(k) * limbs_;
  for (const Track::Bone& bone : track.bones) {
    put(limb_data_, 2, l++, pose_[bone.from], bone.r0, pose_[bone.to], bone.r1);
    reach.grow(pose_[bone.from], bone.r0);
    reach.grow(pose_[bone.to], bone.r1);
  }
}

void Renderer::upload_instances() {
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
  upload(g.ball_instances.id(), g.ball_capacity, ball_data_);
  upload(g.limb_instances.id(), g.limb_capacity, limb_data_);
}

void Renderer::fill_instances(const Track& track, double t) {
  const int n = options_.blur_samples;
  count_parts(track);
  const glm::dvec3 light = glm::normalize(options_.light_direction);
  Reach reach;
  reach.to_clip = projection_ * view_;
  reach.pixels_per_unit = projection_[1][1] * 0.5 * height_;
  reach.near_plane = camera_.near_plane;
  reach.width = width_;
  reach.height = height_;
  reach.light = light;
  reach.ground_shadow = options_.shadows && light.y < -1e-3;
  // The exposure runs from pose 0 to pose 1 (without blur: t to t).
  for (int k = 0; k < 2 && big_balls_ + small_balls_ > 0; ++k)
    pose_at(track, k, k == 1 || n == 1 ? t : t - options_.blur_span, reach);
  upload_instances();
  bounds_lo_ = reach.lo;
  bounds_hi_ = reach.hi;
  body_reach_ = reach.region(reach.body);
  shadow_reach_ = reach.region(reach.shadow);
}

void Renderer::set_fixed_uniforms() const {
  const Gl& g = *gl_;
  const glm::dmat4 to_clip = projection_ * view_;
  const glm::mat4 vp(to_clip), inv_vp(glm::inverse(to_clip));
  const glm::vec3 eye(camera_.eye), towards_light(-glm::normalize(options_.light_direction));
  const glm::vec4 view_z(view_[0][2], view_[1][2], view_[2][2], view_[3][2]);
  const glm::vec2 depth(projection_[2][2], projection_[3][2]);
  float sample_at[2 * kMaxSamples];
  sample_positions(g.scene.fbo.id(), samples_, sample_at);
  for (const Program* p : {&g.ball, &g.limb}) {
    glUseProgram(p->id());
    glUniformMatrix4fv(p->vp, 1, GL_FALSE, glm::value_ptr(vp));
    glUniform2f(p->viewport, static_cast<float>(width_), static_cast<float>(height_));
    glUniform1f(p->px_per_m, static_cast<float>(projection_[1][1] * 0.5 * height_));
    glUniform2fv(p->sample_at, kMaxSamples, sample_at);
    glUniform4f(p->eye, eye.x, eye.y, eye.z, 1.0f);
    glUniform4fv(p->view_z, 1, glm::value_ptr(view_z));
    glUniform2fv(p->depth, 1, glm::value_ptr(depth));
    glUniform3fv(p->towards_light, 1, glm::value_ptr(towards_light));
    glUniform3fv(p->colour, 1, glm::value_ptr(options_.mode == Mode::Sphere ? kBall : kFigure));
  }
  for (const Program* p : {&g.ball_cover, &g.limb_cover}) {  // seen from the light
    glUseProgram(p->id());
    glUniform4f(p->eye, towards_light.x, towards_light.y, towards_light.z, 0.0f);
    glUniform2f(p->viewport, static_cast<float>(options_.shadow_size), static_cast<float>(options_.shadow_size));
  }
  for (const Program* p : {&g.ground, &g.shadowed_ground}) {
    glUseProgram(p->id());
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

void Renderer::draw_figure(bool shadow_pass) const {
  const Gl& g = *gl_;
  // The parts' runs at the exposure's start (pose 0) and end (pose 1).
  const std::size_t balls = static_cast<std::size_t>(big_balls_ + small_balls_), limbs = static_cast<std::size_t>(limbs_);
  glUseProgram((shadow_pass ? g.ball_cover : g.ball).id());
  (options_.mode == Mode::Sphere ? g.fine_ball : g.big_ball).draw_instances(g.ball_instances.id(), 0, balls, big_balls_);
  g.small_ball.draw_instances(g.ball_instances.id(), big_balls_, balls + big_balls_, small_balls_);
  glUseProgram((shadow_pass ? g.limb_cover : g.limb).id());
  g.limb_quad.draw_instances(g.limb_instances.id(), 0, limbs, limbs_);
}

void Renderer::draw_region(const Region& r, const Region& shadowed, bool figure, const glm::mat4& light_vp) {
  const Gl& g = *gl_;

  glBindFramebuffer(GL_FRAMEBUFFER, g.scene.fbo.id());
  glViewport(0, 0, width_, height_);
  glEnable(GL_SCISSOR_TEST);
  glScissor(r.x, r.y, r.w, r.h);
  glEnable(GL_DEPTH_TEST);
  // Sky and ground once for every sample (colour and depth), the figure's shadow on the ground
  // while it is drawn.
  glDepthFunc(GL_ALWAYS);
  const glm::vec3 eye(camera_.eye);
  const glm::vec4 eye_light = light_vp * glm::vec4(eye, 1.0f);
  const float eye_z = static_cast<float>(glm::dot(glm::dvec3(view_[0][2], view_[1][2], view_[2][2]), camera_.eye) + view_[3][2]);
  for (const Program* p : {&g.ground, &g.shadowed_ground}) {
    glUseProgram(p->id());
    glUniformMatrix4fv(p->light_vp, 1, GL_FALSE, glm::value_ptr(light_vp));
    glUniform3f(p->eye_light_z, eye_light.x, eye_light.y, eye_z);
    glUniform1f(p->shadow_weight, options_.shadows && figure ? 1.0f : 0.0f);
  }
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, g.shadow.tex.id());
  glBindVertexArray(g.empty_vao.id());
  glUseProgram(g.ground.id());
  glDrawArrays(GL_TRIANGLES, 0, 3);
  // Where the shadow can fall, with the shadow map (its lookup is most of the ground's cost).
  if (options_.shadows && figure && shadowed.w > 0 && shadowed.h > 0) {
    glScissor(shadowed.x, shadowed.y, shadowed.w, shadowed.h);
    glUseProgram(g.shadowed_ground.id());
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glScissor(r.x, r.y, r.w, r.h);
  }
  glDepthFunc(GL_LESS);
  // The figure over the exposure, each slice into its own samples (the fragment shaders pick them;
  // in OpenGL ES, their count goes to alpha, which the GL turns into samples).
#ifdef __EMSCRIPTEN__
  if (samples_ > 1) glEnable(GL_SAMPLE_ALPHA_TO_COVERAGE);
  if (figure) draw_figure(false);
  glDisable(GL_SAMPLE_ALPHA_TO_COVERAGE);
#else
  if (figure) draw_figure(false);
#endif
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_SCISSOR_TEST);
}

void Renderer::draw(const Track& track, double t) {
  Gl& g = *gl_;
  fill_instances(track, t);

  // Start from the background, where the last frame drew.
  for (Region& d : dirty_) {
    copy(d, g.background.fbo.id(), g.frame.fbo.id());
    d = {};
  }
  if (big_balls_ + small_balls_ + limbs_ == 0) {
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    return;
  }

  // A light box round the figure, over the exposure; its shadow is inside the box's columns.
  const glm::dvec3 light = glm::normalize(options_.light_direction);
  const glm::dvec3 centre = 0.5 * (bounds_lo_ + bounds_hi_);
  const double radius = 0.5 * glm::length(bounds_hi_ - bounds_lo_) + 0.05;
  const glm::dvec3 up = std::abs(light.y) > 0.99 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
  const glm::mat4 light_vp = glm::mat4(glm::ortho(-radius, radius, -radius, radius, 0.5, 1.0 + 2 * radius) *
                                       glm::lookAt(centre - (radius + 1.0) * light, centre, up));
  if (options_.shadows) {
    glBindFramebuffer(GL_FRAMEBUFFER, g.shadow.fbo.id());
    glViewport(0, 0, options_.shadow_size, options_.shadow_size);
    glClearColor(0, 0, 0, 0);
    glClear(GL_COLOR_BUFFER_BIT);
    for (const Program* p : {&g.ball_cover, &g.limb_cover}) {
      glUseProgram(p->id());
      glUniformMatrix4fv(p->vp, 1, GL_FALSE, glm::value_ptr(light_vp));
      glUniform1f(p->px_per_m, static_cast<float>(0.5 * options_.shadow_size / radius));
    }
    // The whole exposure as one slice: a soft shadow needs no finer steps.
    glEnable(GL_BLEND);
    glBlendEquation(GL_MAX);  // parts over each other: the most covered
    draw_figure(true);
    glBlendEquation(GL_FUNC_ADD);
    glDisable(GL_BLEND);
  }

  draw_region(body_reach_, shadow_reach_, true, light_vp);
  dirty_ = {body_reach_, options_.shadows ? shadow_reach_ : Region{}};
  for (const Region& d : dirty_) copy(d, g.scene.fbo.id(), g.frame.fbo.id());  // resolving the samples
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
  glBindFramebuffer(GL_READ_FRAMEBUFFER, gl_->frame.fbo.id());
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
  glBlitFramebuffer(0, 0, width_, height_, 0, 0, w, h, GL_COLOR_BUFFER_BIT, GL_LINEAR);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

void Renderer::read_rgb(std::vector<std::uint8_t>& out) const {
  // RGBA: the one format OpenGL ES reads for certain.
  const std::size_t pixels = static_cast<std::size_t>(width_) * height_;
  std::vector<std::uint8_t> rgba(pixels * 4);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, gl_->frame.fbo.id());
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  glReadPixels(0, 0, width_, height_, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  // GL's first row is the bottom one.
  out.resize(pixels * 3);
  for (int y = 0; y < height_; ++y) {
    const std::uint8_t* from = rgba.data() + static_cast<std::size_t>(height_ - 1 - y) * width_ * 4;
    std::uint8_t* to = out.data() + static_cast<std::size_t>(y) * width_ * 3;
    for (int x = 0; x < width_; ++x) std::copy(from + 4 * x, from + 4 * x + 3, to + 3 * x);
  }
}

}  // namespace ballistic::display
