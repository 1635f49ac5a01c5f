#include "ballistic/display/window.h"

#include <epoxy/gl.h>
#include <GLFW/glfw3.h>

#include <cstdlib>
#include <mutex>

namespace ballistic::display {
namespace {
// GLFW is initialised once per process and terminated at exit: repeated init/terminate cycles
// leak X connections in some drivers until the server refuses new ones.
bool ensure_glfw() {
  static std::once_flag once;
  static bool ok = false;
  std::call_once(once, [] {
    ok = glfwInit() == GLFW_TRUE;
    if (ok) std::atexit(glfwTerminate);
  });
  return ok;
}
}  // namespace

Window::Window(const WindowOptions& o) {
  if (!std::getenv("DISPLAY") && !std::getenv("WAYLAND_DISPLAY"))
    throw DisplayError("no display: set DISPLAY, or run headless under xvfb-run -a");
  if (!ensure_glfw()) throw DisplayError("cannot initialise GLFW: is a display reachable? (headless: xvfb-run -a)");
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_VISIBLE, o.visible ? GLFW_TRUE : GLFW_FALSE);
  glfwWindowHint(GLFW_RESIZABLE, GLFW_FALSE);
  GLFWmonitor* monitor = nullptr;
  if (o.fullscreen) {
    int count = 0;
    GLFWmonitor** monitors = glfwGetMonitors(&count);
    if (o.monitor < 0 || o.monitor >= count) throw DisplayError("no monitor " + std::to_string(o.monitor));
    monitor = monitors[o.monitor];
  }
  window_ = glfwCreateWindow(o.width, o.height, o.title.c_str(), monitor, nullptr);
  if (!window_) throw DisplayError("cannot open an OpenGL 3.3 core window");
  glfwMakeContextCurrent(window_);
  glfwSwapInterval(1);
}

void Window::make_current() { glfwMakeContextCurrent(window_); }

Window::~Window() {
  if (window_) glfwDestroyWindow(window_);
}

int Window::width() const { int w, h; glfwGetFramebufferSize(window_, &w, &h); return w; }
int Window::height() const { int w, h; glfwGetFramebufferSize(window_, &w, &h); return h; }

double Window::refresh_rate() const {
  GLFWmonitor* m = glfwGetWindowMonitor(window_);
  if (!m) m = glfwGetPrimaryMonitor();
  const GLFWvidmode* mode = m ? glfwGetVideoMode(m) : nullptr;
  return mode && mode->refreshRate > 0 ? mode->refreshRate : 60.0;
}

void Window::swap() { glfwSwapBuffers(window_); }
void Window::poll() { glfwPollEvents(); }
bool Window::should_close() const { return glfwWindowShouldClose(window_); }

}  // namespace ballistic::display
