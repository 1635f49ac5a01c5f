// Simulated participants over HTTP: each starts a session on a study server and answers with
// the study's simulated observer exactly as `simulate` would for the same seed and id (its own
// session engine plans each trial beside the server's, and a trial the two plan differently is
// an error). Requests that find no server, or a 5xx, are sent again with backoff, so a server
// may be killed and restarted under them; an answer is the same request each time, which the
// server stores once.
#pragma once

#include <string>
#include <vector>

namespace ballistic::server {

struct ParticipateOptions {
  std::vector<std::string> urls;          // "http://127.0.0.1:8080"; each request goes to one at random
  std::vector<std::string> participants;  // ids
  std::vector<int> indices;               // each one's simulated participant (its observer's traits), as simulate's sim-NNN is NNN-1
  double patience = 120;                  // s a participant waits for any server before it gives up
  double pace = 0;                        // s from one trial's start to the next, as a person takes (0: each at once)
};

struct ParticipateResult {
  int complete = 0;     // sessions that reached their end
  long answers = 0;     // answers acknowledged (stored, or found stored)
  long retries = 0;     // requests sent again
  std::vector<double> answer_seconds;  // each answer's request until its acknowledgement with the next trial, s (retries included)
  double seconds = 0;   // wall time from the first start to the last participant's end
  std::vector<std::string> failures;  // "ID: what went wrong", one per participant that did not finish
};

// Runs every participant on its own thread, at once. Throws std::runtime_error when no server
// answers GET /api/v1/study as a study server.
ParticipateResult participate(const ParticipateOptions& options);

}  // namespace ballistic::server
