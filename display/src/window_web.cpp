// window.h's Window in a browser (built with emscripten): its GLFW on the page's canvas with a
// WebGL 2 context (OpenGL ES 3.0). The canvas has no alpha, so the page never shows through it,
// and no depth or stencil: the renderer draws into framebuffers of its own. The browser presents
// what was drawn when the animation frame's callback returns, so swap() only marks the frame.
#include "ballistic/display/window.h"

#include <GLES3/gl3.h>
#include <GLFW/glfw3.h>

namespace ballistic::display {

Window::Window(const WindowOptions& o) {
  static const bool initialised = glfwInit() == GLFW_TRUE;
  if (!initialised) throw DisplayError("cannot initialise GLFW on this page");
  glfwWindowHint(GLFW_CLIENT_API, GLFW_OPENGL_ES_API);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 0);
  glfwWindowHint(GLFW_ALPHA_BITS, 0);
  glfwWindowHint(GLFW_DEPTH_BITS, 0);
  glfwWindowHint(GLFW_STENCIL_BITS, 0);
  glfwWindowHint(GLFW_SAMPLES, 0);
  window_ = glfwCreateWindow(o.width, o.height, o.title.c_str(), nullptr, nullptr);
  if (!window_) throw DisplayError("this browser cannot give the page WebGL 2");
  glfwMakeContextCurrent(window_);
}

void Window::make_current() { glfwMakeContextCurrent(window_); }

Window::~Window() {
  if (window_) glfwDestroyWindow(window_);
}

int Window::width() const { int w, h; glfwGetFramebufferSize(window_, &w, &h); return w; }
int Window::height() const { int w, h; glfwGetFramebufferSize(window_, &w, &h); return h; }

// A page cannot ask the display: the client measures the rate from its animation frames.
double Window::refresh_rate() const { return 60.0; }

void Window::fill(float level) {
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glViewport(0, 0, width(), height());
  glClearColor(level, level, level, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT);
}

void Window::swap() { glfwSwapBuffers(window_); }
void Window::poll() { glfwPollEvents(); }
bool Window::should_close() const { return glfwWindowShouldClose(window_); }
void Window::set_title(const std::string& title) { glfwSetWindowTitle(window_, title.c_str()); }

}  // namespace ballistic::display
