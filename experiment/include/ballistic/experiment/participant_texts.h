// What a participant reads: every text screen of a session, made from the study's config (its
// task, answer scheme, practice, breaks, render modes, where its motions come from) and replaced
// screen by screen by its [instructions]. No I/O: the display draws these lines.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "ballistic/experiment/config.h"

namespace ballistic::experiment {

struct ParticipantTexts {
  using Lines = std::vector<std::string>;
  Lines welcome;              // before anything: what the study is, the keys, practice, breaks, pausing
  Lines practice;             // before the practice trials (shown only when there are some)
  Lines test;                 // after practice, before the first test trial
  Lines fixation;             // before each stimulus
  Lines answer;               // the prompt: E / N, 0-9, or 1 / 2
  Lines confidence_error;     // yesno+confidence, after E: how sure, 1-5
  Lines confidence_no_error;  // yesno+confidence, after N
  Lines feedback_right;       // practice feedback ([training] feedback)
  Lines feedback_wrong;       // ... "{truth}" is replaced by what the trial held
  Lines pause;                // Escape: Q quits, any other key goes on
  Lines quit;                 // Q: Y quits, any other key goes on
  Lines breaks;               // between blocks ("{block}" is replaced by its number)
  Lines end;
};

// The [instructions] keys, one per screen: welcome, practice, test, fixation, answer,
// confidence_error, confidence_no_error, feedback_right, feedback_wrong, pause, quit, break, end.
const std::vector<std::string>& participant_text_names();

// The study's texts: defaults, then whatever its [instructions] replace.
ParticipantTexts participant_texts(const StudyConfig& config);

// Each screen's lines by its [instructions] name (a page gets them so).
std::map<std::string, ParticipantTexts::Lines> texts_by_name(const ParticipantTexts& texts);

// `lines` with every "{key}" replaced by `value` (inline: the drawing library fills them too).
inline std::vector<std::string> fill(std::vector<std::string> lines, const std::string& key, const std::string& value) {
  const std::string token = "{" + key + "}";
  for (std::string& line : lines)
    for (std::size_t at = line.find(token); at != std::string::npos; at = line.find(token, at + value.size()))
      line.replace(at, token.size(), value);
  return lines;
}

}  // namespace ballistic::experiment
