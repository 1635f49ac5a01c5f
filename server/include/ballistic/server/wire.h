// The request bodies of the study server's API (v1), read strictly: a body that is not JSON, a
// field of the wrong type or range, or one the API does not know is refused with BadRequest
// naming it. The service reads a body before it looks anything up.
#pragma once

#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "ballistic/logging/log.h"

namespace ballistic::server {

// The largest request body the server reads (a bigger one gets 413): 64 KiB.
inline constexpr std::size_t kMaxBodyBytes = std::size_t{64} << 10;

class BadRequest : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// POST /api/v1/sessions: {"participant": ID, "secret": S, "display": D, "observer": SPEC}. The
// secret is optional (the server makes one); a client that sends its own (32-128 of [0-9a-f])
// can repeat a start whose answer it never received and get the same session back. An observer
// says that a simulated participant answers in the page (the study must allow it).
struct StartRequest {
  std::string participant;
  std::string secret;    // empty: the server makes one
  std::string display;   // what the participant's screen is, for the manifest (at most 200 bytes)
  std::string observer;  // empty: a person; else the page's simulated observer's spec (at most 200 bytes)
  bool operator==(const StartRequest&) const = default;
};
StartRequest parse_start_request(std::string_view body);
std::string to_json(const StartRequest& r);

// PUT /api/v1/sessions/ID/trials/I: the answer to trial I. Times in s: when the stimulus began
// and ended since the session began, and the reaction from the stimulus' end.
struct AnswerRequest {
  std::string response;  // "error" / "no error" (yes/no), "1" / "2" (2AFC)
  int rating = -1;       // 0-9 with ratings, else -1
  double reaction_time = 0;
  int dropped_frames = 0;
  double started = 0, ended = 0;
  std::optional<std::vector<logging::KeyEvent>> anticipations;  // a person's keys during the stimulus
  std::optional<int> reshown;                                   // a person's: times shown again after a pause
  std::optional<logging::FrameStats> frames;                    // a browser's: the stimulus' refreshes (at most 100000)
  bool operator==(const AnswerRequest&) const = default;
};
AnswerRequest parse_answer_request(std::string_view body);
// The answer a trial record holds: what a client sent for it (or would send).
AnswerRequest answer_of(const logging::TrialRecord& record);
std::string to_json(const AnswerRequest& r);

// Whether a client's secret is acceptable: 32 to 128 lower-case hex digits.
bool valid_secret(std::string_view secret);

}  // namespace ballistic::server
