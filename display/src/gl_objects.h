// OpenGL objects owned like values: each GlObject deletes its name when it goes, so a
// constructor that throws half-way frees what it made. For the display module's own use.
#pragma once

#include "gl_api.h"

#include <vector>

namespace ballistic::display::detail {

enum class GlKind { Buffer, VertexArray, Texture, Framebuffer, Renderbuffer, Program, Shader };

// One GL name and the duty to delete it. Move-only; 0 owns nothing.
class GlObject {
 public:
  GlObject() = default;
  GlObject(GlKind kind, GLuint id) : kind_(kind), id_(id) {}
  ~GlObject() { reset(); }
  GlObject(GlObject&& other) noexcept : kind_(other.kind_), id_(other.id_) { other.id_ = 0; }
  GlObject& operator=(GlObject&& other) noexcept;
  GlObject(const GlObject&) = delete;
  GlObject& operator=(const GlObject&) = delete;

  GLuint id() const { return id_; }
  void reset();  // deletes the object now

 private:
  GlKind kind_ = GlKind::Buffer;
  GLuint id_ = 0;
};

// A new object of each kind (glGen* / glCreate*).
GlObject make_buffer();
GlObject make_vertex_array();
GlObject make_texture();
GlObject make_framebuffer();
GlObject make_renderbuffer();

// Compiles and links a vertex and a fragment shader, each after kGlslPrelude (so a source
// starts without a #version line); throws std::runtime_error with the
// driver's compile or link log if either fails (nothing is left allocated then).
GlObject link_program(const char* vertex_source, const char* fragment_source);

// Throws std::runtime_error naming `what` when the bound framebuffer is not complete.
void check_framebuffer(const char* what);

// Indexed triangles with `components` floats a vertex at attribute 0; with an instance
// buffer, each instance is a part at two times: attributes 2 on hold `vec4s` vec4 of the part at
// the first time, the next `vec4s` attributes the same part at the second (the buffer stays the
// caller's, holding one run of parts per time).
struct Mesh {
  GlObject vao, vbo, ibo;
  GLsizei count = 0;
  int vec4s = 0;  // per part and time
  static Mesh create(const std::vector<float>& vertices, int components, const std::vector<unsigned>& indices, GLuint instances,
                     int vec4s);
  // Instance attributes read the parts from `first` (first time) and from `second` (second
  // time) of the bound GL_ARRAY_BUFFER (VAO bound).
  void point_instances(std::size_t first, std::size_t second) const;
  // n instances: parts first.. at the first time, second.. at the second.
  void draw_instances(GLuint instances, std::size_t first, std::size_t second, int n) const;
};
// The regular polygon with `corners` corners on the unit circle, turned so that an edge lies along
// x at its top and at its bottom, as a zig-zag of triangles (no slivers meeting in one point).
Mesh polygon_mesh(int corners, GLuint instances, int vec4s);
// The unit quad [0, 1] x [-1, 1].
Mesh quad_mesh(GLuint instances, int vec4s);

}  // namespace ballistic::display::detail
