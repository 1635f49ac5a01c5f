#include "ballistic/core/psychometric.h"

#include <stdexcept>

#include "ballistic/core/names.h"
#include "ballistic/core/normal.h"

namespace ballistic::core {
namespace {

// One row per family: name, sdt, positive levels, positive beta, exponent, width, beta starts (and how many).
constexpr FamilyTraits kFamilies[] = {
    {Family::CumulativeNormal, "cumnorm", false, false, true, false, true, {0.03, 0.1, 0.3, 1.0}, 4},
    {Family::Logistic, "logistic", false, false, true, false, true, {0.03, 0.1, 0.3, 1.0}, 4},
    {Family::Weibull, "weibull", false, true, true, true, false, {1.0, 2.0, 4.0}, 3},
    {Family::Gumbel, "gumbel", false, false, true, false, true, {0.03, 0.1, 0.3, 1.0}, 4},
    {Family::SignalDetection, "sdt", true, true, true, true, false, {0.6, 1.0, 1.6, 2.5}, 4},
    {Family::SignalDetectionLinear, "sdt-linear", true, true, false, false, false, {-0.4, -0.1, 0.0, 0.2}, 4},
};
constexpr auto kFamilyNames = name_table(kFamilies, &FamilyTraits::family, &FamilyTraits::name);
constexpr NameTable<Task, 2> kTaskNames{{{Task::TwoInterval, "2afc"}, {Task::YesNo, "yesno"}}};

}  // namespace

const FamilyTraits& traits(Family f) {
  for (const FamilyTraits& t : kFamilies)
    if (t.family == f) return t;
  throw std::invalid_argument("traits: not a family");
}

const std::vector<Family>& all_families() {
  static const std::vector<Family> all = [] {
    std::vector<Family> v;
    for (const FamilyTraits& t : kFamilies) v.push_back(t.family);
    return v;
  }();
  return all;
}

std::string family_names() { return names_list(kFamilyNames); }
std::string_view family_name(Family f) { return name_of(kFamilyNames, f); }
Family parse_family(std::string_view s) { return parse_name(kFamilyNames, s, "family"); }
std::string_view task_name(Task t) { return name_of(kTaskNames, t); }
Task parse_task(std::string_view s) { return parse_name(kTaskNames, s, "task"); }

double sigmoid_inverse(Family family, double alpha, double beta, double f) {
  if (!(f > 0 && f < 1)) throw std::domain_error("threshold: the fitted function never reaches the target");
  switch (family) {
    case Family::CumulativeNormal: return alpha + beta * normal_quantile(f);
    case Family::Logistic: return alpha + beta * std::log(f / (1 - f));
    case Family::Weibull: return alpha * std::pow(-std::log1p(-f), 1 / beta);
    case Family::Gumbel: return alpha + beta * std::log(-std::log1p(-f));
    case Family::SignalDetection:
    case Family::SignalDetectionLinear: break;
  }
  throw std::invalid_argument("sigmoid_inverse: " + std::string(family_name(family)) + " is not a sigmoid family");
}

}  // namespace ballistic::core
