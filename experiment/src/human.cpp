// A person at the display: the welcome, fixation, the jump (or two), the prompts, the keys.
//
// The window's title names the screen on show ("ballistic: STUDY [answer]"): the experimenter
// sees where the participant is, and scripted tests know when to press.
#include <GLFW/glfw3.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <thread>

#include "ballistic/display/presenter.h"
#include "ballistic/display/screens.h"
#include "ballistic/display/window.h"
#include "ballistic/stimulus/synthetic.h"
#include "human.h"

namespace ballistic::experiment {
namespace {

using namespace ballistic::display;

void pause_for(double seconds) { std::this_thread::sleep_for(std::chrono::duration<double>(seconds)); }

WindowOptions window_options(const StudyConfig& c) {
  WindowOptions wo;
  wo.width = c.width;
  wo.height = c.height;
  wo.fullscreen = c.fullscreen;
  wo.monitor = c.monitor;
  wo.title = "ballistic: " + c.name;
  return wo;
}

// The digit a key stands for, top row or number pad; -1 for other keys.
int digit(int key) {
  if (key >= GLFW_KEY_0 && key <= GLFW_KEY_9) return key - GLFW_KEY_0;
  if (key >= GLFW_KEY_KP_0 && key <= GLFW_KEY_KP_9) return key - GLFW_KEY_KP_0;
  return -1;
}

std::vector<int> digit_keys(int from, int to) {
  std::vector<int> keys;
  for (int d = from; d <= to; ++d) {
    keys.push_back(GLFW_KEY_0 + d);
    keys.push_back(GLFW_KEY_KP_0 + d);
  }
  return keys;
}

// What became of a prompt: a key of the ones asked for, or the participant paused and went on,
// or quit (confirmed, or the window closed).
enum class Prompted { Key, Resumed, Quit };

class HumanResponder : public Responder {
 public:
  HumanResponder(const StudyConfig& c, const ParticipantTexts& t)
      : c_(c), t_(t), window_(window_options(c)), keyboard_(window_), fixation_(window_, t.fixation, 64),
        answer_(window_, t.answer), confidence_error_(window_, t.confidence_error),
        confidence_no_error_(window_, t.confidence_no_error), pause_(window_, t.pause), quit_(window_, t.quit) {
    human_ = std::make_unique<Renderer>(window_.width(), window_.height(), scene_options(c, Mode::Human));
    sphere_ = std::make_unique<Renderer>(window_.width(), window_.height(), scene_options(c, Mode::Sphere));
    if (c.timing_check != TimingPolicy::Off) check_display();
  }

  bool simulated() const override { return false; }
  std::string display() const override {
    std::string d = std::to_string(window_.width()) + "x" + std::to_string(window_.height()) + " @ " +
                    std::to_string(static_cast<int>(window_.refresh_rate())) + " Hz";
    if (drawn_rate_ > 0) d += ", " + std::to_string(static_cast<int>(drawn_rate_)) + " frames/s drawn";
    return d;
  }

  bool on_start() override { return message(t_.welcome, "welcome"); }

  Answer respond(const Stimulus& s, std::mt19937_64&) override {
    Answer quit;
    quit.quit = true;
    // Practice is announced when it starts, and its end when the first test trial comes.
    const bool training = s.kind == core::TrialKind::Training;
    if (training != in_practice_ && (training || shown_practice_)) {
      if (!message(training ? t_.practice : t_.test, training ? "practice" : "test")) return quit;
    }
    in_practice_ = training;
    shown_practice_ = shown_practice_ || training;
    Answer a;
    a.anticipations.emplace();
    a.reshown = 0;
    for (;; ++*a.reshown) {  // shown again only after a pause before it was answered
      const std::optional<double> offset = show_stimulus(s, a);
      if (!offset) return quit;
      if (*offset < 0) {  // Escape during the stimulus: paused at its end
        if (!paused()) return quit;
        continue;
      }
      const Prompted p = ask(s, *offset, a);
      if (p == Prompted::Quit) return quit;
      if (p == Prompted::Key) break;
    }
    if (training && c_.training_feedback && !feedback(s, a)) return quit;
    return a;
  }

  bool on_break(int block) override { return message(fill(t_.breaks, "block", std::to_string(block)), "break"); }

  void on_end() override {
    if (window_.should_close()) return;
    TextScreen e(window_, t_.end);
    show(e, "end");
    pause_for(1.0);
  }

 private:
  // Before anything is shown: can the display present the study's content rate? A built-in
  // jump drawn as the study draws it (into the renderer, while the screen says "Getting ready"),
  // each frame timed. "refuse" throws DisplayError, "warn" says so on stderr.
  void check_display() {
    TextScreen ready(window_, {"Getting ready ..."});
    name_screen("timing");
    const Track track = make_track(stimulus::builtin_jump(1), {c_.sphere_radius});
    int frame = 0;
    const TimingCheck t = check_timing(c_.content_rate, window_.refresh_rate(), [&] {
      human_->draw(track, std::fmod(frame++ / c_.content_rate, track.duration()));
      ready.show();
    });
    drawn_rate_ = t.drawn_rate;
    if (t.ok()) return;
    if (c_.timing_check == TimingPolicy::Refuse) throw DisplayError(t.problem + " ([display] timing_check = \"warn\" runs anyway)");
    std::fprintf(stderr, "warning: %s\n", t.problem.c_str());
  }

  // The title names the screen on show: "ballistic: STUDY [name]".
  void name_screen(const char* name) { window_.set_title("ballistic: " + c_.name + " [" + name + "]"); }

  // Shows a screen and names it in the title once the keys before it are forgotten: a key that
  // a script sends on seeing the title belongs to this screen.
  void show(TextScreen& screen, const char* name) {
    screen.show();
    keyboard_.clear();
    name_screen(name);
  }

  // A text screen that any key takes away; Q asks to quit. False: the participant quit.
  bool message(const std::vector<std::string>& lines, const char* name) {
    if (window_.should_close()) return false;
    TextScreen screen(window_, lines);
    for (;;) {
      show(screen, name);
      const auto k = keyboard_.wait({});
      if (!k) return false;
      if (k->key == GLFW_KEY_Q) {
        if (!confirm_quit()) continue;
        return false;
      }
      if (k->key == GLFW_KEY_ESCAPE) {
        if (!paused()) return false;
        continue;
      }
      return true;
    }
  }

  // Fixation and the stimulus; the keys pressed from its onset to the prompt go into
  // a.anticipations. Returns the stimulus offset on the display clock (s), -1 when Escape was
  // pressed during it, nothing when the window closed.
  std::optional<double> show_stimulus(const Stimulus& s, Answer& a) {
    Renderer& r = s.render == Render::Sphere ? *sphere_ : *human_;
    PresentOptions po;
    po.content_rate = c_.content_rate;
    show(fixation_, "fixation");
    pause_for(0.5);
    keyboard_.clear();
    name_screen("jump");
    onset_ = display_time();
    if (c_.task == core::Task::TwoInterval) {
      const Track first = make_track(s.interval_with_error == 1 ? *s.modified : *s.unchanged, {c_.sphere_radius});
      const Track second = make_track(s.interval_with_error == 2 ? *s.modified : *s.unchanged, {c_.sphere_radius});
      a.dropped_frames += present(window_, r, first, po).late_frames;
      fixation_.show();
      pause_for(0.5);
      a.dropped_frames += present(window_, r, second, po).late_frames;
    } else {
      a.dropped_frames += present(window_, r, make_track(*s.modified, {c_.sphere_radius}), po).late_frames;
    }
    const double offset = display_time();
    if (window_.should_close()) return std::nullopt;
    bool escape = false;
    for (const KeyPress& k : keyboard_.drain()) {
      if (k.key == GLFW_KEY_ESCAPE) escape = true;
      else a.anticipations->push_back({key_name(k.key), k.time - onset_});
    }
    return escape ? -1.0 : offset;
  }

  // Waits at `screen` for one of `keys`; Escape pauses (and, with `reshow`, gives Resumed so the
  // stimulus is shown again), Q asks to quit. Keys pressed between the stimulus and the prompt
  // count as anticipations.
  Prompted wait_at(TextScreen& screen, const char* name, const std::vector<int>& keys, bool reshow, Answer& a, KeyPress& out) {
    for (bool first = true;; first = false) {
      screen.show();
      for (const KeyPress& k : keyboard_.drain())  // after a pause, what came before the prompt is forgotten
        if (first && k.key != GLFW_KEY_ESCAPE) a.anticipations->push_back({key_name(k.key), k.time - onset_});
      name_screen(name);
      std::vector<int> with_q = keys;
      with_q.push_back(GLFW_KEY_Q);
      const auto k = keyboard_.wait(with_q);
      if (!k) return Prompted::Quit;
      if (k->key == GLFW_KEY_Q) {
        if (confirm_quit()) return Prompted::Quit;
        continue;
      }
      if (k->key == GLFW_KEY_ESCAPE) {
        if (!paused()) return Prompted::Quit;
        if (reshow) return Prompted::Resumed;
        continue;
      }
      out = *k;
      return Prompted::Key;
    }
  }

  // The answer under the study's scheme. Reaction time: from the stimulus offset to the
  // deciding key (E / N, the rating, 1 / 2).
  Prompted ask(const Stimulus& s, double offset, Answer& a) {
    KeyPress k;
    switch (c_.response) {
      case ResponseScheme::TwoInterval: {
        const Prompted p = wait_at(answer_, "answer", {GLFW_KEY_1, GLFW_KEY_2, GLFW_KEY_KP_1, GLFW_KEY_KP_2}, true, a, k);
        if (p != Prompted::Key) return p;
        const int chosen = digit(k.key);
        a.response = std::to_string(chosen);
        a.positive = chosen == s.interval_with_error;
        break;
      }
      case ResponseScheme::Rating: {
        const Prompted p = wait_at(answer_, "answer", digit_keys(0, 9), true, a, k);
        if (p != Prompted::Key) return p;
        a.rating = digit(k.key);
        a.positive = a.rating <= 4;
        a.response = a.positive ? "error" : "no error";
        break;
      }
      case ResponseScheme::YesNo:
      case ResponseScheme::YesNoConfidence: {
        const Prompted p = wait_at(answer_, "answer", {GLFW_KEY_E, GLFW_KEY_N}, true, a, k);
        if (p != Prompted::Key) return p;
        a.positive = k.key == GLFW_KEY_E;
        a.response = a.positive ? "error" : "no error";
        if (c_.response == ResponseScheme::YesNoConfidence) {
          KeyPress sure;
          TextScreen& screen = a.positive ? confidence_error_ : confidence_no_error_;
          // Answered: a pause here comes back to this question, never to the stimulus.
          const Prompted q = wait_at(screen, "confidence", digit_keys(1, 5), false, a, sure);
          if (q != Prompted::Key) return q;
          const int confidence = digit(sure.key);
          a.rating = a.positive ? 5 - confidence : 4 + confidence;
        }
        break;
      }
    }
    a.reaction_time = k.time - offset;
    return Prompted::Key;
  }

  // The pause screen: Q asks to quit, any other key goes on. False: quit.
  bool paused() {
    for (;;) {
      show(pause_, "pause");
      const auto k = keyboard_.wait({});
      if (!k) return false;
      if (k->key != GLFW_KEY_Q) return true;
      if (confirm_quit()) return false;
    }
  }

  // "Quit the study now?": Y quits. True: quit.
  bool confirm_quit() {
    show(quit_, "quit");
    const auto k = keyboard_.wait({});
    return !k || k->key == GLFW_KEY_Y;
  }

  // Practice feedback for one second. False: the window closed.
  bool feedback(const Stimulus& s, const Answer& a) {
    const bool right = c_.task == core::Task::TwoInterval ? a.positive : a.positive == (s.level > 0);
    std::string truth = s.level > 0 ? "that jump had an error" : "that jump had no error";
    if (c_.task == core::Task::TwoInterval) truth = std::string("the error was in the ") + (s.interval_with_error == 1 ? "first" : "second") + " jump";
    TextScreen screen(window_, right ? t_.feedback_right : fill(t_.feedback_wrong, "truth", truth));
    show(screen, "feedback");
    pause_for(1.0);
    return !window_.should_close();
  }

  const StudyConfig& c_;
  ParticipantTexts t_;
  Window window_;
  Keyboard keyboard_;
  TextScreen fixation_, answer_, confidence_error_, confidence_no_error_, pause_, quit_;
  std::unique_ptr<Renderer> human_, sphere_;
  bool in_practice_ = false, shown_practice_ = false;
  double onset_ = 0;  // the stimulus onset on the display clock, s
  double drawn_rate_ = 0;  // frames/s the timing check drew (0: not checked)
};

}  // namespace

SceneOptions scene_options(const StudyConfig& c, Mode mode) {
  SceneOptions o;
  o.mode = mode;
  o.blur_samples = c.blur_samples;
  o.msaa = c.msaa;
  o.shadow_size = c.shadow_size;
  return o;
}

std::unique_ptr<Responder> make_human_responder(const StudyConfig& c, const ParticipantTexts& texts) {
  return std::make_unique<HumanResponder>(c, texts);
}

}  // namespace ballistic::experiment
