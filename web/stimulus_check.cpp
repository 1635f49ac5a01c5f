// One trial's motion, made by the appendix routines: builtin:jumpNN with an error of VARIETY
// and VALUE (Table 2's terms), every channel value of every frame, one per line (%.17g), after
// a first line "FRAMES CHANNELS". The same source builds natively and for the web.
// Usage: stimulus_check NN VARIETY VALUE
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <stdexcept>
#include <string>

#include "ballistic/core/numbers.h"
#include "ballistic/stimulus/error.h"
#include "ballistic/stimulus/perturb.h"
#include "ballistic/stimulus/source_jump.h"
#include "ballistic/stimulus/synthetic.h"

int main(int argc, char** argv) {
  using namespace ballistic;
  if (argc != 4) {
    std::fprintf(stderr, "usage: stimulus_check NN VARIETY VALUE\n");
    return 2;
  }
  try {
    const auto value = core::parse_double(argv[3]);
    if (!value) throw std::invalid_argument(std::string("not a number: ") + argv[3]);
    const stimulus::SourceJump jump = stimulus::prepare_source(stimulus::builtin_jump(std::atoi(argv[1])));
    stimulus::Motion m;
    stimulus::StimulusWorkspace workspace;
    stimulus::apply_error(jump, stimulus::make_error(stimulus::parse_variety(argv[2]), *value), m, workspace);
    std::printf("%d %d\n", m.frames, m.skeleton.channel_count);
    for (double v : m.values) std::printf("%.17g\n", v);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stimulus_check: %s\n", e.what());
    return 1;
  }
  return 0;
}
