#include "ballistic/display/renderer.h"

#include "gl_program.h"

#include <epoxy/gl.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include <glm/ext/matrix_clip_space.hpp>
#include <glm/ext/matrix_transform.hpp>
#include <glm/geometric.hpp>
#include <glm/gtc/type_ptr.hpp>

namespace ballistic::display {
namespace {

const char* kSceneVert = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;
uniform mat4 u_model, u_vp, u_light_vp;
uniform int u_taper;
uniform vec3 u_taper_params;  // r0, r1, length
out vec3 v_world;
out vec3 v_normal;
out vec4 v_light;
void main() {
  vec3 p = a_pos;
  if (u_taper == 1) {
    float r = mix(u_taper_params.x, u_taper_params.y, a_pos.y);
    p = vec3(a_pos.x * r, a_pos.y * u_taper_params.z, a_pos.z * r);
  }
  vec4 w = u_model * vec4(p, 1.0);
  v_world = w.xyz;
  v_normal = mat3(u_model) * a_normal;
  v_light = u_light_vp * w;
  gl_Position = u_vp * w;
}
)";

const char* kSceneFrag = R"(#version 330 core
in vec3 v_world;
in vec3 v_normal;
in vec4 v_light;
out vec4 o_colour;
uniform vec3 u_colour, u_light_dir;
uniform int u_ground, u_shadows;
uniform sampler2DShadow u_shadow;
uniform float u_texel;
float lit() {
  if (u_shadows == 0) return 1.0;
  vec3 c = v_light.xyz / v_light.w * 0.5 + 0.5;
  if (c.x < 0.0 || c.x > 1.0 || c.y < 0.0 || c.y > 1.0 || c.z > 1.0) return 1.0;
  float s = 0.0;
  for (int i = -1; i <= 1; ++i)
    for (int j = -1; j <= 1; ++j) s += texture(u_shadow, vec3(c.xy + vec2(i, j) * u_texel, c.z - 0.002));
  return s / 9.0;
}
void main() {
  vec3 n = normalize(v_normal);
  vec3 base = u_colour;
  if (u_ground == 1) {
    vec2 g = floor(v_world.xz / 0.5);
    base = mix(vec3(0.40, 0.48, 0.36), vec3(0.56, 0.63, 0.50), mod(g.x + g.y, 2.0));
    vec2 f = abs(fract(v_world.xz) - 0.5);
    if (max(f.x, f.y) > 0.488) base *= 0.75;
    n = vec3(0.0, 1.0, 0.0);
  }
  float diffuse = max(dot(n, normalize(-u_light_dir)), 0.0);
  o_colour = vec4(base * (0.35 + 0.65 * diffuse * lit()), 1.0);
}
)";

const char* kDepthFrag = R"(#version 330 core
void main() {}
)";

const char* kQuadVert = R"(#version 330 core
out vec2 v_uv;
void main() {
  vec2 p = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2);
  v_uv = p;
  gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}
)";

const char* kAccumFrag = R"(#version 330 core
in vec2 v_uv;
out vec4 o_colour;
uniform sampler2D u_tex;
uniform float u_weight;
void main() { o_colour = texture(u_tex, v_uv) * u_weight; }
)";

const glm::vec3 kSky{0.62f, 0.76f, 0.92f};
const glm::vec3 kFigure{0.78f, 0.62f, 0.50f};
const glm::vec3 kBall{0.85f, 0.35f, 0.2f};

struct Mesh {
  GLuint vao = 0, vbo = 0, ibo = 0;
  GLsizei count = 0;
  void create(const std::vector<float>& vertices, const std::vector<unsigned>& indices) {
    glGenVertexArrays(1, &vao);
    glBindVertexArray(vao);
    glGenBuffers(1, &vbo);
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    glBufferData(GL_ARRAY_BUFFER, vertices.size() * sizeof(float), vertices.data(), GL_STATIC_DRAW);
    glGenBuffers(1, &ibo);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ibo);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, indices.size() * sizeof(unsigned), indices.data(), GL_STATIC_DRAW);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), nullptr);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), reinterpret_cast<void*>(3 * sizeof(float)));
    glEnableVertexAttribArray(1);
    count = static_cast<GLsizei>(indices.size());
    glBindVertexArray(0);
  }
  void draw() const {
    glBindVertexArray(vao);
    glDrawElements(GL_TRIANGLES, count, GL_UNSIGNED_INT, nullptr);
  }
  void destroy() {
    glDeleteBuffers(1, &vbo);
    glDeleteBuffers(1, &ibo);
    glDeleteVertexArrays(1, &vao);
  }
};

Mesh cylinder_mesh(int slices) {
  std::vector<float> v;
  std::vector<unsigned> idx;
  for (int y = 0; y < 2; ++y)
    for (int i = 0; i <= slices; ++i) {
      const double a = 2 * M_PI * i / slices;
      const float c = static_cast<float>(std::cos(a)), s = static_cast<float>(std::sin(a));
      v.insert(v.end(), {c, static_cast<float>(y), s, c, 0.0f, s});
    }
  for (int i = 0; i < slices; ++i) {
    const unsigned a = i, b = i + 1, c = slices + 1 + i, d = slices + 2 + i;
    idx.insert(idx.end(), {a, c, b, b, c, d});
  }
  Mesh m;
  m.create(v, idx);
  return m;
}

Mesh sphere_mesh(int stacks, int slices) {
  std::vector<float> v;
  std::vector<unsigned> idx;
  for (int i = 0; i <= stacks; ++i) {
    const double phi = M_PI * i / stacks;
    for (int j = 0; j <= slices; ++j) {
      const double th = 2 * M_PI * j / slices;
      const float x = static_cast<float>(std::sin(phi) * std::cos(th)), y = static_cast<float>(std::cos(phi)),
                  z = static_cast<float>(std::sin(phi) * std::sin(th));
      v.insert(v.end(), {x, y, z, x, y, z});
    }
  }
  for (int i = 0; i < stacks; ++i)
    for (int j = 0; j < slices; ++j) {
      const unsigned a = i * (slices + 1) + j, b = a + 1, c = a + slices + 1, d = c + 1;
      idx.insert(idx.end(), {a, b, c, b, d, c});
    }
  Mesh m;
  m.create(v, idx);
  return m;
}

Mesh ground_mesh() {
  const float s = 150.0f;
  Mesh m;
  m.create({-s, 0, -s, 0, 1, 0, s, 0, -s, 0, 1, 0, s, 0, s, 0, 1, 0, -s, 0, s, 0, 1, 0}, {0, 2, 1, 0, 3, 2});
  return m;
}

void check_framebuffer(const char* what) {
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw std::runtime_error(std::string("framebuffer incomplete: ") + what);
}

// Rotation taking +Y onto `dir` (unit), as the columns of a model matrix.
glm::mat4 bone_matrix(const glm::dvec3& from, const glm::dvec3& dir) {
  const glm::dvec3 helper = std::abs(dir.z) < 0.9 ? glm::dvec3(0, 0, 1) : glm::dvec3(1, 0, 0);
  const glm::dvec3 x = glm::normalize(glm::cross(dir, helper));
  const glm::dvec3 z = glm::cross(x, dir);
  glm::dmat4 m(1.0);
  m[0] = glm::dvec4(x, 0);
  m[1] = glm::dvec4(dir, 0);
  m[2] = glm::dvec4(z, 0);
  m[3] = glm::dvec4(from, 1);
  return glm::mat4(m);
}

}  // namespace

struct Renderer::Gl {
  GLuint scene = 0, depth = 0, accum = 0;
  GLuint empty_vao = 0;
  Mesh cylinder, sphere, ground;
  GLuint shadow_fbo = 0, shadow_tex = 0;
  GLuint msaa_fbo = 0, msaa_colour = 0, msaa_depth = 0;
  GLuint resolve_fbo = 0, resolve_tex = 0, resolve_depth = 0;
  GLuint accum_fbo = 0, accum_tex = 0;
  struct Uniforms { GLint model, vp, light_vp, taper, taper_params, colour, light_dir, ground, shadows, shadow, texel; } su{}, du{};
  GLint accum_tex_u = 0, accum_weight_u = 0;

  static Uniforms locate(GLuint p) {
    return {glGetUniformLocation(p, "u_model"),  glGetUniformLocation(p, "u_vp"),         glGetUniformLocation(p, "u_light_vp"),
            glGetUniformLocation(p, "u_taper"),  glGetUniformLocation(p, "u_taper_params"), glGetUniformLocation(p, "u_colour"),
            glGetUniformLocation(p, "u_light_dir"), glGetUniformLocation(p, "u_ground"), glGetUniformLocation(p, "u_shadows"),
            glGetUniformLocation(p, "u_shadow"), glGetUniformLocation(p, "u_texel")};
  }
};

Renderer::Renderer(int width, int height, SceneOptions options, Camera camera)
    : gl_(std::make_unique<Gl>()), width_(width), height_(height), options_(options), camera_(camera) {
  if (width < 16 || height < 16 || width > 8192 || height > 8192)
    throw std::invalid_argument("renderer: size must be between 16 and 8192 pixels");
  if (options_.blur_samples < 1 || options_.blur_samples > 64) throw std::invalid_argument("renderer: blur samples must be 1 to 64");
  Gl& g = *gl_;
  g.scene = detail::link_program(kSceneVert, kSceneFrag);
  g.depth = detail::link_program(kSceneVert, kDepthFrag);
  g.accum = detail::link_program(kQuadVert, kAccumFrag);
  g.su = Gl::locate(g.scene);
  g.du = Gl::locate(g.depth);
  g.accum_tex_u = glGetUniformLocation(g.accum, "u_tex");
  g.accum_weight_u = glGetUniformLocation(g.accum, "u_weight");
  glGenVertexArrays(1, &g.empty_vao);
  g.cylinder = cylinder_mesh(18);
  g.sphere = sphere_mesh(14, 20);
  g.ground = ground_mesh();

  // Shadow map.
  glGenTextures(1, &g.shadow_tex);
  glBindTexture(GL_TEXTURE_2D, g.shadow_tex);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT24, options_.shadow_size, options_.shadow_size, 0, GL_DEPTH_COMPONENT, GL_FLOAT, nullptr);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_FUNC, GL_LEQUAL);
  glGenFramebuffers(1, &g.shadow_fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, g.shadow_fbo);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, g.shadow_tex, 0);
  glDrawBuffer(GL_NONE);
  glReadBuffer(GL_NONE);
  check_framebuffer("shadow");

  // Multisampled scene target.
  if (options_.msaa > 1) {
    glGenFramebuffers(1, &g.msaa_fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, g.msaa_fbo);
    glGenRenderbuffers(1, &g.msaa_colour);
    glBindRenderbuffer(GL_RENDERBUFFER, g.msaa_colour);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, options_.msaa, GL_RGBA8, width, height);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, g.msaa_colour);
    glGenRenderbuffers(1, &g.msaa_depth);
    glBindRenderbuffer(GL_RENDERBUFFER, g.msaa_depth);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, options_.msaa, GL_DEPTH_COMPONENT24, width, height);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, g.msaa_depth);
    check_framebuffer("multisample");
  }
  // Resolved single-sample target.
  glGenFramebuffers(1, &g.resolve_fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, g.resolve_fbo);
  glGenTextures(1, &g.resolve_tex);
  glBindTexture(GL_TEXTURE_2D, g.resolve_tex);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, width, height, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, g.resolve_tex, 0);
  glGenRenderbuffers(1, &g.resolve_depth);
  glBindRenderbuffer(GL_RENDERBUFFER, g.resolve_depth);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, width, height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, g.resolve_depth);
  check_framebuffer("resolve");
  // Accumulation of the blurred sub-frames.
  glGenFramebuffers(1, &g.accum_fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, g.accum_fbo);
  glGenTextures(1, &g.accum_tex);
  glBindTexture(GL_TEXTURE_2D, g.accum_tex);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA16F, width, height, 0, GL_RGBA, GL_FLOAT, nullptr);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, g.accum_tex, 0);
  check_framebuffer("accumulation");
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

Renderer::~Renderer() {
  Gl& g = *gl_;
  g.cylinder.destroy();
  g.sphere.destroy();
  g.ground.destroy();
  glDeleteVertexArrays(1, &g.empty_vao);
  const GLuint fbos[] = {g.shadow_fbo, g.msaa_fbo, g.resolve_fbo, g.accum_fbo};
  glDeleteFramebuffers(4, fbos);
  const GLuint textures[] = {g.shadow_tex, g.resolve_tex, g.accum_tex};
  glDeleteTextures(3, textures);
  const GLuint rbs[] = {g.msaa_colour, g.msaa_depth, g.resolve_depth};
  glDeleteRenderbuffers(3, rbs);
  glDeleteProgram(g.scene);
  glDeleteProgram(g.depth);
  glDeleteProgram(g.accum);
}

void Renderer::draw(const Track& track, double t) {
  Gl& g = *gl_;
  if (static_cast<int>(pose_.size()) != track.joints) pose_.resize(track.joints);  // once per track shape
  const glm::mat4 vp = glm::mat4(camera_.projection(static_cast<double>(width_) / height_) * camera_.view());
  const glm::dvec3 light = glm::normalize(options_.light_direction);
  const glm::dvec3 centre(0.75, 0.4, 0.0);
  const glm::mat4 light_vp = glm::mat4(glm::ortho(-3.0, 3.0, -3.0, 3.0, 0.1, 14.0) *
                                       glm::lookAt(centre - 6.0 * light, centre, glm::dvec3(0, 1, 0)));
  const int n = options_.blur_samples;

  const auto draw_figure = [&](const Gl::Uniforms& u, const glm::dvec3& com) {
    if (!options_.draw_figure) return;
    glUniform1i(u.taper, 0);
    if (options_.mode == Mode::Sphere) {
      const glm::mat4 m = glm::mat4(glm::scale(glm::translate(glm::dmat4(1.0), com), glm::dvec3(options_.sphere_radius)));
      glUniformMatrix4fv(u.model, 1, GL_FALSE, glm::value_ptr(m));
      glUniform3fv(u.colour, 1, glm::value_ptr(kBall));
      g.sphere.draw();
      return;
    }
    glUniform3fv(u.colour, 1, glm::value_ptr(kFigure));
    for (int j = 0; j < track.joints; ++j) {
      const double r = track.joint_radius[j];
      if (r <= 0) continue;
      const glm::mat4 m = glm::mat4(glm::scale(glm::translate(glm::dmat4(1.0), pose_[j]), glm::dvec3(r)));
      glUniformMatrix4fv(u.model, 1, GL_FALSE, glm::value_ptr(m));
      g.sphere.draw();
    }
    if (track.head >= 0 && track.head_end >= 0) {
      const glm::dvec3 a = pose_[track.head], b = pose_[track.head_end];
      const double r = std::max(0.08, 0.55 * glm::length(b - a));
      const glm::mat4 m = glm::mat4(glm::scale(glm::translate(glm::dmat4(1.0), 0.5 * (a + b)), glm::dvec3(r * 0.85, r, r * 0.9)));
      glUniformMatrix4fv(u.model, 1, GL_FALSE, glm::value_ptr(m));
      g.sphere.draw();
    }
    glUniform1i(u.taper, 1);
    for (const Track::Bone& b : track.bones) {
      const glm::dvec3 d = pose_[b.to] - pose_[b.from];
      const double len = glm::length(d);
      if (len < 1e-4) continue;
      const glm::mat4 m = bone_matrix(pose_[b.from], d / len);
      glUniformMatrix4fv(u.model, 1, GL_FALSE, glm::value_ptr(m));
      glUniform3f(u.taper_params, static_cast<float>(b.r0), static_cast<float>(b.r1), static_cast<float>(len));
      g.cylinder.draw();
    }
    glUniform1i(u.taper, 0);
  };

  glEnable(GL_DEPTH_TEST);
  glEnable(GL_CULL_FACE);
  glCullFace(GL_BACK);
  glFrontFace(GL_CCW);
  for (int s = 0; s < n; ++s) {
    const double ts = n == 1 ? t : t - options_.blur_span * (1.0 - static_cast<double>(s) / (n - 1));
    glm::dvec3 com;
    track.pose_at(ts, pose_, com);
    if (options_.shadows) {
      glBindFramebuffer(GL_FRAMEBUFFER, g.shadow_fbo);
      glViewport(0, 0, options_.shadow_size, options_.shadow_size);
      glClear(GL_DEPTH_BUFFER_BIT);
      glDisable(GL_CULL_FACE);
      glUseProgram(g.depth);
      glUniformMatrix4fv(g.du.vp, 1, GL_FALSE, glm::value_ptr(light_vp));
      glUniformMatrix4fv(g.du.light_vp, 1, GL_FALSE, glm::value_ptr(light_vp));
      draw_figure(g.du, com);
      glEnable(GL_CULL_FACE);
    }
    glBindFramebuffer(GL_FRAMEBUFFER, options_.msaa > 1 ? g.msaa_fbo : g.resolve_fbo);
    glViewport(0, 0, width_, height_);
    glClearColor(kSky.r, kSky.g, kSky.b, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glUseProgram(g.scene);
    glUniformMatrix4fv(g.su.vp, 1, GL_FALSE, glm::value_ptr(vp));
    glUniformMatrix4fv(g.su.light_vp, 1, GL_FALSE, glm::value_ptr(light_vp));
    const glm::vec3 ld(light);
    glUniform3fv(g.su.light_dir, 1, glm::value_ptr(ld));
    glUniform1i(g.su.shadows, options_.shadows ? 1 : 0);
    glUniform1f(g.su.texel, 1.0f / options_.shadow_size);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, g.shadow_tex);
    glUniform1i(g.su.shadow, 0);
    glUniform1i(g.su.ground, 1);
    glUniform1i(g.su.taper, 0);
    const glm::mat4 identity(1.0f);
    glUniformMatrix4fv(g.su.model, 1, GL_FALSE, glm::value_ptr(identity));
    glDisable(GL_CULL_FACE);
    g.ground.draw();
    glEnable(GL_CULL_FACE);
    glUniform1i(g.su.ground, 0);
    glDisable(GL_CULL_FACE);  // tapered limbs are open tubes: draw both faces
    draw_figure(g.su, com);
    glEnable(GL_CULL_FACE);
    if (options_.msaa > 1) {
      glBindFramebuffer(GL_READ_FRAMEBUFFER, g.msaa_fbo);
      glBindFramebuffer(GL_DRAW_FRAMEBUFFER, g.resolve_fbo);
      glBlitFramebuffer(0, 0, width_, height_, 0, 0, width_, height_, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    }
    // Accumulate this sub-frame with weight 1/n.
    glBindFramebuffer(GL_FRAMEBUFFER, g.accum_fbo);
    glViewport(0, 0, width_, height_);
    if (s == 0) {
      glClearColor(0, 0, 0, 0);
      glClear(GL_COLOR_BUFFER_BIT);
    }
    glDisable(GL_DEPTH_TEST);
    glEnable(GL_BLEND);
    glBlendFunc(GL_ONE, GL_ONE);
    glUseProgram(g.accum);
    glBindTexture(GL_TEXTURE_2D, g.resolve_tex);
    glUniform1i(g.accum_tex_u, 0);
    glUniform1f(g.accum_weight_u, 1.0f / n);
    glBindVertexArray(g.empty_vao);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glDisable(GL_BLEND);
    glEnable(GL_DEPTH_TEST);
  }
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

void Renderer::blit_to_screen(int w, int h) const {
  glBindFramebuffer(GL_READ_FRAMEBUFFER, gl_->accum_fbo);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
  glBlitFramebuffer(0, 0, width_, height_, 0, 0, w, h, GL_COLOR_BUFFER_BIT, GL_LINEAR);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

void Renderer::read_rgb(std::vector<std::uint8_t>& out) const {
  out.resize(static_cast<std::size_t>(width_) * height_ * 3);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, gl_->accum_fbo);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, width_, height_, GL_RGB, GL_UNSIGNED_BYTE, out.data());
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  // GL's first row is the bottom one.
  const std::size_t row = static_cast<std::size_t>(width_) * 3;
  for (int y = 0; y < height_ / 2; ++y)
    std::swap_ranges(out.begin() + y * row, out.begin() + (y + 1) * row, out.begin() + (height_ - 1 - y) * row);
}

}  // namespace ballistic::display
