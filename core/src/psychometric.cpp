#include "ballistic/core/psychometric.h"

#include "ballistic/core/names.h"

namespace ballistic::core {
namespace {

constexpr NameTable<Family, 5> kFamilyNames{{{Family::CumulativeNormal, "cumnorm"},
                                             {Family::Logistic, "logistic"},
                                             {Family::Weibull, "weibull"},
                                             {Family::SignalDetection, "sdt"},
                                             {Family::SignalDetectionLinear, "sdt-linear"}}};
constexpr NameTable<Task, 2> kTaskNames{{{Task::TwoInterval, "2afc"}, {Task::YesNo, "yesno"}}};

}  // namespace

std::string_view family_name(Family f) { return name_of(kFamilyNames, f); }
Family parse_family(std::string_view s) { return parse_name(kFamilyNames, s, "family"); }
std::string_view task_name(Task t) { return name_of(kTaskNames, t); }
Task parse_task(std::string_view s) { return parse_name(kTaskNames, s, "task"); }

}  // namespace ballistic::core
