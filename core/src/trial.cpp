#include "ballistic/core/trial.h"

#include "ballistic/core/names.h"

namespace ballistic::core {
namespace {

constexpr NameTable<TrialKind, 3> kTrialKindNames{
    {{TrialKind::Test, "test"}, {TrialKind::Catch, "catch"}, {TrialKind::Training, "training"}}};
constexpr NameTable<Render, 2> kRenderNames{{{Render::Human, "human"}, {Render::Sphere, "sphere"}}};

}  // namespace

std::string_view trial_kind_name(TrialKind k) { return name_of(kTrialKindNames, k); }
TrialKind parse_trial_kind(std::string_view s) { return parse_name(kTrialKindNames, s, "trial kind"); }
std::string_view render_name(Render r) { return name_of(kRenderNames, r); }
Render parse_render(std::string_view s) { return parse_name(kRenderNames, s, "render"); }

}  // namespace ballistic::core
