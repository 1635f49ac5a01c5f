#include "ballistic/experiment/participant_texts.h"

#include <array>

#include <algorithm>

namespace ballistic::experiment {
namespace {

// Where the motions come from, said only as it is: motion capture for files, made by the
// program for the built-in jumps.
std::string origin(const StudyConfig& c) {
  if (c.motion_files.empty()) return "animated jumps of a figure (made by computer, not recorded from people)";
  if (c.builtin_motions.empty()) return "animated jumps of a figure, created from motion capture of real people";
  return "animated jumps of a figure, some created from motion capture of real people, some made by computer";
}

std::string keys_line(const StudyConfig& c) {
  switch (c.response) {
    case ResponseScheme::Rating:
      return "After each jump press 0-9: 0 = most confident an error is present ... 9 = most confident it is not.";
    case ResponseScheme::YesNoConfidence:
      return "After each jump press E (error) or N (no error), then 1-5 for how sure you are.";
    case ResponseScheme::TwoInterval:
      return "Each trial shows two jumps, one with an error: press 1 or 2 for the jump that had it.";
    case ResponseScheme::YesNo: break;
  }
  return "After each jump press E if it had an error, N if it had none.";
}

ParticipantTexts defaults(const StudyConfig& c) {
  ParticipantTexts t;
  const bool sphere = std::any_of(c.conditions.begin(), c.conditions.end(), [](const Condition& k) { return k.render == Render::Sphere; });
  t.welcome.push_back("You will see " + origin(c) + ".");
  t.welcome.push_back("Some of them contain errors. Every motion is a jump, and errors appear only in the flight,");
  t.welcome.push_back("while the figure is in the air.");
  if (sphere) t.welcome.push_back("Some trials show a ball flying on the path of a jump instead of the figure.");
  t.welcome.push_back(keys_line(c));
  if (c.training_trials > 0) t.welcome.push_back("A few practice trials come first.");
  if (c.breaks) t.welcome.push_back("There is a break every " + std::to_string(c.block_trials) + " trials.");
  t.welcome.push_back("Escape pauses the study; Q and then Y quits (your answers so far are kept).");
  t.welcome.push_back("Press any key to begin.");
  t.practice = {"Practice", std::to_string(c.training_trials) + " practice trials come now" +
                                (c.training_feedback ? "; after each you will see whether you were right." : "."),
                "Press any key to begin."};
  t.test = {"Practice is over: the study begins now.", "Press any key to begin."};
  t.fixation = {"+"};
  switch (c.response) {
    case ResponseScheme::Rating:
      t.answer = {"Was there an error in that jump?", "0 = most confident there was an error", "...",
                  "9 = most confident there was none", "(0-4: error, 5-9: no error)"};
      break;
    case ResponseScheme::TwoInterval:
      t.answer = {"Which jump had the error?", "1 = the first      2 = the second"};
      break;
    default:
      t.answer = {"Was there an error in that jump?", "E = error      N = no error"};
  }
  t.confidence_error = {"How sure are you that there was an error?", "1 = guessing  2  3  4  5 = certain"};
  t.confidence_no_error = {"How sure are you that there was no error?", "1 = guessing  2  3  4  5 = certain"};
  t.feedback_right = {"Right."};
  t.feedback_wrong = {"Not quite: {truth}."};
  t.pause = {"Paused", "Q = quit (your answers so far are kept)", "any other key = go on"};
  t.quit = {"Quit the study now?", "Y = yes, quit (your answers so far are kept)", "any other key = go on"};
  t.breaks = {"Break {block}", "Rest as long as you like, then press any key to go on."};
  t.end = {"That is the end. Thank you!"};
  return t;
}

}  // namespace

const std::vector<std::string>& participant_text_names() {
  static const std::vector<std::string> names = {"welcome", "practice", "test", "fixation", "answer", "confidence_error",
                                                 "confidence_no_error", "feedback_right", "feedback_wrong", "pause", "quit",
                                                 "break", "end"};
  return names;
}

namespace {
// The screens' lines in participant_text_names()'s order.
template <class Texts>
auto slots_of(Texts& t) {
  return std::array{&t.welcome, &t.practice, &t.test, &t.fixation, &t.answer, &t.confidence_error, &t.confidence_no_error,
                    &t.feedback_right, &t.feedback_wrong, &t.pause, &t.quit, &t.breaks, &t.end};
}
}  // namespace

ParticipantTexts participant_texts(const StudyConfig& c) {
  ParticipantTexts t = defaults(c);
  const auto slots = slots_of(t);
  const std::vector<std::string>& names = participant_text_names();
  for (std::size_t i = 0; i < names.size(); ++i)
    if (const auto it = c.instructions.find(names[i]); it != c.instructions.end()) *slots[i] = it->second;
  return t;
}

std::map<std::string, ParticipantTexts::Lines> texts_by_name(const ParticipantTexts& t) {
  std::map<std::string, ParticipantTexts::Lines> out;
  const auto slots = slots_of(t);
  for (std::size_t i = 0; i < slots.size(); ++i) out[participant_text_names()[i]] = *slots[i];
  return out;
}

}  // namespace ballistic::experiment
