#include "ballistic/experiment/condition_data.h"

namespace ballistic::experiment {

bool counts_for(const logging::TrialRecord& r, const Condition& k) {
  return r.kind == core::TrialKind::Test && !r.put_back && r.condition == k.id;
}

bool is_noise_for(const logging::TrialRecord& r, const Condition& k) {
  return r.kind == core::TrialKind::Catch && !r.put_back && r.render.value_or(core::Render::Human) == k.render;
}

analysis::Data fit_data(const TrialRefs& trials, const Condition& k, core::Task task) {
  std::vector<double> level;
  std::vector<int> response;
  const bool yes_no = task == core::Task::YesNo;
  for (const logging::TrialRecord* r : trials) {
    if (counts_for(*r, k)) {
      level.push_back(r->level);
      response.push_back(r->positive);
    } else if (yes_no && is_noise_for(*r, k)) {
      level.push_back(0.0);
      response.push_back(r->positive);
    }
  }
  return analysis::Data::trials(level, response);
}

}  // namespace ballistic::experiment
