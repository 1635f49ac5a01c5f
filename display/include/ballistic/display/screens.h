// Text screens (instructions, fixation, prompts, breaks, the end) and keyboard responses.
// Text is drawn with a real font: OpenImageIO renders it into an image that becomes a texture,
// once per screen, never per frame.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ballistic/display/offscreen.h"
#include "ballistic/display/window.h"

namespace ballistic::display {

struct KeyPress {
  int key = 0;        // GLFW key code
  double time = 0;    // s, on the display clock (glfwGetTime)
};

// Keyboard events of a window, timestamped when GLFW delivers them.
class Keyboard {
 public:
  explicit Keyboard(Window& window);
  ~Keyboard();
  // The first press of one of `keys` (any key if empty) since the last clear() or drain(), or
  // nothing after `timeout` s (< 0: wait for ever) or once the window should close. Escape is
  // always returned, so the caller can pause and ask.
  std::optional<KeyPress> wait(const std::vector<int>& keys, double timeout = -1.0);
  void clear();                   // forget presses so far
  std::vector<KeyPress> drain();  // the presses so far, oldest first, forgotten

 private:
  Window& window_;
};

// Draws centred lines of text on a plain background and shows them (one flip).
class TextScreen {
 public:
  TextScreen(Window& window, const std::vector<std::string>& lines, int font_size = 32);
  ~TextScreen();
  TextScreen(const TextScreen&) = delete;
  TextScreen& operator=(const TextScreen&) = delete;
  void show();  // draws and flips

 private:
  struct Gl;
  Window& window_;
  std::unique_ptr<Gl> gl_;
  int width_ = 0, height_ = 0;
};

// A key's name for logs: "A"-"Z", "0"-"9", "KP_0"-"KP_9", "Escape", "Space", "Enter", others
// "key<GLFW code>".
std::string key_name(int key);

// What a text screen of `lines` looks like at width x height pixels (exactly what TextScreen
// shows): 8-bit RGB, top row first. The type is font_size pixels, or smaller when a line would
// not fit in 90 % of the width or the lines in 90 % of the height.
Image text_screen_image(int width, int height, const std::vector<std::string>& lines, int font_size = 32);

// The current time on the display clock, s.
double display_time();

}  // namespace ballistic::display
