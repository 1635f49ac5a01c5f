#include "ballistic/display/screens.h"

#include "gl_objects.h"
#include "text_screen_shaders.h"

#include "gl_api.h"
#include <GLFW/glfw3.h>

#include <algorithm>
#include <deque>
#include <map>
#include <mutex>
#include <stdexcept>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

namespace ballistic::display {
namespace {

// Key presses per window, filled by GLFW's callback while events are polled.
std::map<GLFWwindow*, std::deque<KeyPress>>& queues() {
  static std::map<GLFWwindow*, std::deque<KeyPress>> q;
  return q;
}

void on_key(GLFWwindow* w, int key, int, int action, int) {
  if (action == GLFW_PRESS) queues()[w].push_back({key, glfwGetTime()});
}

}  // namespace

// The text screen's GL objects, freed with it.
struct TextScreen::Gl {
  detail::GlObject texture, program, vao;
};

double display_time() { return glfwGetTime(); }

Keyboard::Keyboard(Window& window) : window_(window) {
  queues()[window.handle()].clear();
  glfwSetKeyCallback(window.handle(), on_key);
}

Keyboard::~Keyboard() {
  glfwSetKeyCallback(window_.handle(), nullptr);
  queues().erase(window_.handle());
}

void Keyboard::clear() {
  window_.poll();
  queues()[window_.handle()].clear();
}

std::vector<KeyPress> Keyboard::drain() {
  window_.poll();
  auto& q = queues()[window_.handle()];
  std::vector<KeyPress> out(q.begin(), q.end());
  q.clear();
  return out;
}

std::optional<KeyPress> Keyboard::wait(const std::vector<int>& keys, double timeout) {
  const double until = timeout < 0 ? -1.0 : glfwGetTime() + timeout;
  auto& q = queues()[window_.handle()];
  for (;;) {
    while (!q.empty()) {
      const KeyPress k = q.front();
      q.pop_front();
      if (keys.empty() || k.key == GLFW_KEY_ESCAPE || std::find(keys.begin(), keys.end(), k.key) != keys.end()) return k;
    }
    if (window_.should_close()) return std::nullopt;
    const double left = until < 0 ? 0.05 : std::min(0.05, until - glfwGetTime());
    if (until >= 0 && left <= 0) return std::nullopt;
    glfwWaitEventsTimeout(left);
  }
}

Image text_screen_image(int width, int height, const std::vector<std::string>& lines, int font_size) {
  OIIO::ImageBuf img(OIIO::ImageSpec(width, height, 3, OIIO::TypeDesc::UINT8));
  const float background[3] = {0.5f, 0.5f, 0.5f};
  OIIO::ImageBufAlgo::fill(img, background);
  const float white[3] = {1, 1, 1};
  // Smaller type for a narrow screen: the widest line fits in 90 % of the width.
  // ... and all lines fit in 90 % of the height.
  while (font_size > 8 && static_cast<int>(lines.size()) * font_size * 3 / 2 > 0.9 * height) font_size = font_size * 9 / 10;
  for (const std::string& line : lines)
    while (font_size > 8) {
      const OIIO::ROI box = OIIO::ImageBufAlgo::text_size(line, font_size, "DejaVuSans");
      if (!box.defined() || box.width() <= 0.9 * width) break;
      font_size = font_size * 9 / 10;
    }
  const int line_height = font_size * 3 / 2;
  const int top = height / 2 - static_cast<int>(lines.size()) * line_height / 2;
  for (std::size_t i = 0; i < lines.size(); ++i)
    OIIO::ImageBufAlgo::render_text(img, width / 2, top + static_cast<int>(i) * line_height + line_height / 2, lines[i],
                                    font_size, "DejaVuSans", white, OIIO::ImageBufAlgo::TextAlignX::Center,
                                    OIIO::ImageBufAlgo::TextAlignY::Center);
  Image out{width, height, std::vector<std::uint8_t>(static_cast<std::size_t>(width) * height * 3)};
  img.get_pixels(OIIO::ROI::All(), OIIO::TypeDesc::UINT8, out.rgb.data());
  return out;
}

TextScreen::TextScreen(Window& window, const std::vector<std::string>& lines, int font_size) : window_(window) {
  width_ = window.width();
  height_ = window.height();
  const Image img = text_screen_image(width_, height_, lines, font_size);
  gl_ = std::make_unique<Gl>();
  gl_->texture = detail::make_texture();
  glBindTexture(GL_TEXTURE_2D, gl_->texture.id());
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, width_, height_, 0, GL_RGB, GL_UNSIGNED_BYTE, img.rgb.data());
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  gl_->program = detail::link_program(detail::kVert, detail::kFrag);
  gl_->vao = detail::make_vertex_array();
}

TextScreen::~TextScreen() = default;

void TextScreen::show() {
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glViewport(0, 0, window_.width(), window_.height());
  glDisable(GL_DEPTH_TEST);
  glUseProgram(gl_->program.id());
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, gl_->texture.id());
  glUniform1i(glGetUniformLocation(gl_->program.id(), "u_tex"), 0);
  glBindVertexArray(gl_->vao.id());
  glDrawArrays(GL_TRIANGLES, 0, 3);
  window_.swap();
  window_.poll();
}

std::string key_name(int key) {
  if (key >= GLFW_KEY_A && key <= GLFW_KEY_Z) return std::string(1, static_cast<char>('A' + (key - GLFW_KEY_A)));
  if (key >= GLFW_KEY_0 && key <= GLFW_KEY_9) return std::string(1, static_cast<char>('0' + (key - GLFW_KEY_0)));
  if (key >= GLFW_KEY_KP_0 && key <= GLFW_KEY_KP_9) return "KP_" + std::to_string(key - GLFW_KEY_KP_0);
  if (key == GLFW_KEY_ESCAPE) return "Escape";
  if (key == GLFW_KEY_SPACE) return "Space";
  if (key == GLFW_KEY_ENTER || key == GLFW_KEY_KP_ENTER) return "Enter";
  return "key" + std::to_string(key);
}

}  // namespace ballistic::display
