// A GLFW window with an OpenGL 4.0 core context (libepoxy loads the functions), vsync on; built
// with emscripten, the page's canvas with a WebGL 2 context (window_web.cpp).
#pragma once

#include <stdexcept>
#include <string>

struct GLFWwindow;

namespace ballistic::display {

class DisplayError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct WindowOptions {
  int width = 1280, height = 720;
  bool fullscreen = false;
  int monitor = 0;          // fullscreen on this monitor (0: primary)
  bool visible = true;      // false: offscreen rendering
  std::string title = "ballistic";
};

class Window {
 public:
  // Throws DisplayError when there is no display ("run under xvfb-run -a" on headless machines)
  // or no OpenGL 4.0 core context.
  explicit Window(const WindowOptions& options = {});
  ~Window();
  Window(const Window&) = delete;
  Window& operator=(const Window&) = delete;

  GLFWwindow* handle() const { return window_; }
  int width() const;   // framebuffer pixels
  int height() const;
  // The monitor's refresh rate in Hz; 60 when the display does not say (Xvfb).
  double refresh_rate() const;
  void swap();
  // Fills the back buffer with grey `level` (0 black, 1 white).
  void fill(float level);
  // Makes this window's context the calling thread's current one (a new window's already is).
  void make_current();
  void poll();
  // True once the user or the window system asked the window to close, or the window system
  // destroyed it (its later requests then fail quietly and swap() does nothing).
  bool should_close() const;
  void set_title(const std::string& title);

 private:
  GLFWwindow* window_ = nullptr;
};

}  // namespace ballistic::display
