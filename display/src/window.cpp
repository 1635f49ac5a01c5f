#include "ballistic/display/window.h"

#include <epoxy/gl.h>
#include <GLFW/glfw3.h>
#include <X11/Xlib.h>

#include <atomic>
#include <cstdlib>
#include <mutex>

// GLFW's X11 native access (glfw3native.h would need the Xrandr headers for this one line).
extern "C" Display* glfwGetX11Display(void);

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

// A window the window system destroyed (not asked to close: destroyed, as `xdotool windowclose`
// or a crashed window manager does) makes every later request on it fail with BadWindow,
// BadDrawable or a GLX error, and Xlib's default handler ends the process. This handler notes it instead; the
// window then reads as closed, so the session quits cleanly with its data.
std::atomic<bool> window_lost{false};
XErrorHandler previous_handler = nullptr;
int glx_opcode = -1;  // GLX's requests (GLXBadWindow, GLXBadDrawable when the window went)

int on_x_error(Display* display, XErrorEvent* e) {
  if (e->error_code == BadWindow || e->error_code == BadDrawable || e->request_code == glx_opcode) {
    window_lost = true;
    return 0;
  }
  return previous_handler ? previous_handler(display, e) : 0;
}

// GLFW restores Xlib's default handler after its own requests that may fail (window creation),
// so this is installed after each window is made.
void install_x_error_handler() {
  Display* display = glfwGetX11Display();
  if (!display) return;  // not on X11
  int event = 0, error = 0;
  if (glx_opcode < 0 && !XQueryExtension(display, "GLX", &glx_opcode, &event, &error)) glx_opcode = -1;
  const XErrorHandler old = XSetErrorHandler(on_x_error);
  if (old != on_x_error) previous_handler = old;
}
}  // namespace

Window::Window(const WindowOptions& o) {
  if (!std::getenv("DISPLAY") && !std::getenv("WAYLAND_DISPLAY"))
    throw DisplayError("no display: set DISPLAY, or run headless under xvfb-run -a");
  if (!ensure_glfw()) throw DisplayError("cannot initialise GLFW: is a display reachable? (headless: xvfb-run -a)");
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 0);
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
  if (!window_) throw DisplayError("cannot open an OpenGL 4.0 core window");
  glfwMakeContextCurrent(window_);
  glfwSwapInterval(1);
  install_x_error_handler();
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

void Window::fill(float level) {
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glViewport(0, 0, width(), height());
  glClearColor(level, level, level, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT);
}

void Window::swap() {
  if (!window_lost) glfwSwapBuffers(window_);
}
void Window::poll() { glfwPollEvents(); }
bool Window::should_close() const { return window_lost || glfwWindowShouldClose(window_); }
void Window::set_title(const std::string& title) {
  if (!window_lost) glfwSetWindowTitle(window_, title.c_str());
}

}  // namespace ballistic::display
