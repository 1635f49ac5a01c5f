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
  // The first press of one of `keys` (any key if empty) after now, or nothing after `timeout` s
  // (< 0: wait for ever). Escape is always returned, so the caller can pause and ask.
  std::optional<KeyPress> wait(const std::vector<int>& keys, double timeout = -1.0);
  void clear();  // forget presses so far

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

// Ready-made screens of a study, in the order a participant meets them.
std::vector<std::string> instructions_screen(bool two_interval);  // before the first trial
std::vector<std::string> fixation_screen();
std::vector<std::string> yes_no_prompt();                   // E / N
std::vector<std::string> rating_prompt();                   // after E / N when ratings are collected: 0-9
std::vector<std::string> two_interval_prompt();             // 1 / 2
std::vector<std::string> break_screen(int block);           // between blocks: any key goes on
std::vector<std::string> pause_prompt();                    // Escape: Q quits, any other key goes on
std::vector<std::string> end_screen();

// What a text screen of `lines` looks like at width x height pixels (exactly what TextScreen
// shows): 8-bit RGB, top row first. The type is font_size pixels, or smaller when a line would
// not fit in 90 % of the width.
Image text_screen_image(int width, int height, const std::vector<std::string>& lines, int font_size = 32);

// The current time on the display clock, s.
double display_time();

}  // namespace ballistic::display
