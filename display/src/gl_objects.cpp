#include "gl_objects.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace ballistic::display::detail {
namespace {

// The driver's info log of a shader or program (glGetShaderiv/InfoLog or the Program pair).
std::string info_log(GLuint id, void (*get_iv)(GLuint, GLenum, GLint*), void (*get_log)(GLuint, GLsizei, GLsizei*, GLchar*)) {
  GLint length = 0;
  get_iv(id, GL_INFO_LOG_LENGTH, &length);
  std::string log(static_cast<std::size_t>(std::max(length, 1)), '\0');
  get_log(id, length, nullptr, log.data());
  return log.c_str();
}

GlObject compile(GLenum type, const char* src) {
  GlObject s(GlKind::Shader, glCreateShader(type));
  const char* parts[2] = {kGlslPrelude, src};
  glShaderSource(s.id(), 2, parts, nullptr);
  glCompileShader(s.id());
  GLint ok = 0;
  glGetShaderiv(s.id(), GL_COMPILE_STATUS, &ok);
  if (!ok)
    throw std::runtime_error(std::string(type == GL_VERTEX_SHADER ? "vertex" : "fragment") + " shader does not compile: " + info_log(s.id(), glGetShaderiv, glGetShaderInfoLog));
  return s;
}

}  // namespace

GlObject& GlObject::operator=(GlObject&& other) noexcept {
  if (this != &other) {
    reset();
    kind_ = other.kind_;
    id_ = other.id_;
    other.id_ = 0;
  }
  return *this;
}

void GlObject::reset() {
  if (id_ == 0) return;
  switch (kind_) {
    case GlKind::Buffer: glDeleteBuffers(1, &id_); break;
    case GlKind::VertexArray: glDeleteVertexArrays(1, &id_); break;
    case GlKind::Texture: glDeleteTextures(1, &id_); break;
    case GlKind::Framebuffer: glDeleteFramebuffers(1, &id_); break;
    case GlKind::Renderbuffer: glDeleteRenderbuffers(1, &id_); break;
    case GlKind::Program: {
      // A program in use would live on (flagged for deletion) until another is used.
      GLint current = 0;
      glGetIntegerv(GL_CURRENT_PROGRAM, &current);
      if (static_cast<GLuint>(current) == id_) glUseProgram(0);
      glDeleteProgram(id_);
      break;
    }
    case GlKind::Shader: glDeleteShader(id_); break;
  }
  id_ = 0;
}

namespace {
// glGen* all have this shape.
GlObject generated(GlKind kind, void (*generate)(GLsizei, GLuint*)) {
  GLuint id = 0;
  generate(1, &id);
  return {kind, id};
}
}  // namespace

GlObject make_buffer() { return generated(GlKind::Buffer, glGenBuffers); }
GlObject make_vertex_array() { return generated(GlKind::VertexArray, glGenVertexArrays); }
GlObject make_texture() { return generated(GlKind::Texture, glGenTextures); }
GlObject make_framebuffer() { return generated(GlKind::Framebuffer, glGenFramebuffers); }
GlObject make_renderbuffer() { return generated(GlKind::Renderbuffer, glGenRenderbuffers); }

GlObject link_program(const char* vs, const char* fs) {
  const GlObject v = compile(GL_VERTEX_SHADER, vs), f = compile(GL_FRAGMENT_SHADER, fs);
  GlObject p(GlKind::Program, glCreateProgram());
  glAttachShader(p.id(), v.id());
  glAttachShader(p.id(), f.id());
  glLinkProgram(p.id());
  glDetachShader(p.id(), v.id());
  glDetachShader(p.id(), f.id());
  GLint ok = 0;
  glGetProgramiv(p.id(), GL_LINK_STATUS, &ok);
  if (!ok) throw std::runtime_error("shader program does not link: " + info_log(p.id(), glGetProgramiv, glGetProgramInfoLog));
  return p;
}

void check_framebuffer(const char* what) {
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw std::runtime_error(std::string("renderer: framebuffer incomplete: ") + what);
}

Mesh Mesh::create(const std::vector<float>& vertices, int components, const std::vector<unsigned>& indices, GLuint instances,
                  int vec4s) {
  Mesh m;
  m.vec4s = vec4s;
  m.vao = make_vertex_array();
  glBindVertexArray(m.vao.id());
  m.vbo = make_buffer();
  glBindBuffer(GL_ARRAY_BUFFER, m.vbo.id());
  glBufferData(GL_ARRAY_BUFFER, vertices.size() * sizeof(float), vertices.data(), GL_STATIC_DRAW);
  m.ibo = make_buffer();
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, m.ibo.id());
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, indices.size() * sizeof(unsigned), indices.data(), GL_STATIC_DRAW);
  glVertexAttribPointer(0, components, GL_FLOAT, GL_FALSE, components * sizeof(float), nullptr);
  glEnableVertexAttribArray(0);
  if (instances) {
    glBindBuffer(GL_ARRAY_BUFFER, instances);
    m.point_instances(0, 0);
    for (int a = 0; a < 2 * vec4s; ++a) {
      glEnableVertexAttribArray(2 + a);
      glVertexAttribDivisor(2 + a, 1);
    }
  }
  m.count = static_cast<GLsizei>(indices.size());
  glBindVertexArray(0);
  return m;
}

void Mesh::point_instances(std::size_t first, std::size_t second) const {
  const std::size_t stride = static_cast<std::size_t>(vec4s) * 4 * sizeof(float);
  for (int a = 0; a < vec4s; ++a) {
    const std::size_t within = static_cast<std::size_t>(a) * 4 * sizeof(float);
    glVertexAttribPointer(2 + a, 4, GL_FLOAT, GL_FALSE, static_cast<GLsizei>(stride), reinterpret_cast<void*>(first * stride + within));
    glVertexAttribPointer(2 + vec4s + a, 4, GL_FLOAT, GL_FALSE, static_cast<GLsizei>(stride),
                          reinterpret_cast<void*>(second * stride + within));
  }
}

void Mesh::draw_instances(GLuint instances, std::size_t first, std::size_t second, int n) const {
  if (n <= 0) return;
  glBindVertexArray(vao.id());
  glBindBuffer(GL_ARRAY_BUFFER, instances);
  point_instances(first, second);
  glDrawElementsInstanced(GL_TRIANGLES, count, GL_UNSIGNED_INT, nullptr, n);
}

Mesh polygon_mesh(int corners, GLuint instances, int vec4s) {
  std::vector<float> v;
  const double turn = corners % 4 == 0 ? M_PI / corners : 0.0;
  for (int i = 0; i < corners; ++i) {
    const double a = 2 * M_PI * i / corners + turn;
    v.insert(v.end(), {static_cast<float>(std::cos(a)), static_cast<float>(std::sin(a))});
  }
  std::vector<unsigned> order{0};  // 0, 1, n-1, 2, n-2, ...
  for (int lo = 1, hi = corners - 1; lo <= hi;) order.push_back(order.size() % 2 == 1 ? lo++ : hi--);
  std::vector<unsigned> idx;
  for (std::size_t i = 2; i < order.size(); ++i) idx.insert(idx.end(), {order[i - 2], order[i - 1], order[i]});
  return Mesh::create(v, 2, idx, instances, vec4s);
}

Mesh quad_mesh(GLuint instances, int vec4s) { return Mesh::create({0, -1, 1, -1, 1, 1, 0, 1}, 2, {0, 1, 2, 0, 2, 3}, instances, vec4s); }

}  // namespace ballistic::display::detail
