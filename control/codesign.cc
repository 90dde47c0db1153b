#include "control/codesign.h"

#include <cmath>
#include <set>
#include <stdexcept>
#include <string>

#include "control/design_objective.h"
#include "control/gait_design.h"
#include "control/gait_library.h"

namespace ramone::control {

std::vector<int> CodesignFields(const pb::CodesignConfig& config) {
  const auto* d = pb::GaitDesign::descriptor();
  if (config.parameters_size() == 0) {
    throw std::invalid_argument("codesign.parameters: name at least one pb.GaitDesign field");
  }
  std::vector<int> fields;
  std::set<int> seen;
  for (int i = 0; i < config.parameters_size(); ++i) {
    const std::string at = "codesign.parameters[" + std::to_string(i) + "]";
    const auto* f = d->FindFieldByName(config.parameters(i));
    if (f == nullptr) {
      throw std::invalid_argument(at + " = \"" + config.parameters(i) +
                                  "\" is not a field of pb.GaitDesign");
    }
    if (!seen.insert(f->number()).second) {
      throw std::invalid_argument(at + " = \"" + config.parameters(i) + "\" is listed twice");
    }
    fields.push_back(f->number());
  }
  return fields;
}

bool ScalesAnEpisodeSwitch(std::string_view design_field) {
  return design_field == "start_push" || design_field == "start_lean" ||
         design_field == "step_recovery";
}

namespace {

// What a design's start push field at 0 stands for: the episode's gain, phase, lean or recovery
// (`episode_push`), which a scale then multiplies; 0 for any other field. Throws
// std::invalid_argument for a ScalesAnEpisodeSwitch field when the episode's is off.
double EpisodesValue(int field, const std::string& name, const StartPush& episode_push) {
  double value = 0.0;
  switch (field) {
    case pb::GaitDesign::kStartPushPhaseFieldNumber:
      return episode_push.phase;
    case pb::GaitDesign::kStartPushFieldNumber:
      value = episode_push.gain;
      break;
    case pb::GaitDesign::kStartLeanFieldNumber:
      value = episode_push.lean;
      break;
    case pb::GaitDesign::kStepRecoveryFieldNumber:
      value = episode_push.recovery;
      break;
    default:
      return 0.0;
  }
  if (!(value > 0.0)) {
    throw std::invalid_argument("codesign: " + name + " scales the episode's " + name +
                                ", which is off (episode." + name + " = 0)");
  }
  return value;
}

}  // namespace

pb::GaitDesign ScaledDesign(const pb::GaitDesign& base, const pb::CodesignConfig& config,
                            std::span<const double> scales, const StartPush& episode_push) {
  const std::vector<int> fields = CodesignFields(config);
  if (scales.size() != fields.size()) {
    throw std::invalid_argument("codesign: " + std::to_string(fields.size()) +
                                " design scales expected, got " + std::to_string(scales.size()));
  }
  pb::GaitDesign out = base;
  const auto* d = pb::GaitDesign::descriptor();
  const auto* r = out.GetReflection();
  for (std::size_t j = 0; j < fields.size(); ++j) {
    if (!std::isfinite(scales[j]) || !(scales[j] > 0)) {
      throw std::invalid_argument("codesign: the scale of " +
                                  config.parameters(static_cast<int>(j)) +
                                  " must be finite and > 0");
    }
    const auto* f = d->FindFieldByNumber(fields[j]);
    double value = r->GetDouble(out, f);
    if (value == 0.0) value = EpisodesValue(f->number(), f->name(), episode_push);
    r->SetDouble(&out, f, value * scales[j]);
  }
  return out;
}

EpisodeParams OrbitParams(const EpisodeParams& params) {
  EpisodeParams p = params;
  p.start = pb::START_ORBIT;
  p.duration_s = 7.0;
  return p;
}

pb::Gait CodesignGait(sim::Simulation* sim, const pb::GaitDesign& design, const Gains& gains,
                      double speed, const EpisodeParams& params) {
  pb::Gait gait = DesignGait(sim->params(), design, speed);
  DesignScoring scoring;
  scoring.gains = gains;
  const DesignScore s = ScoreGait(sim, GaitFromProto(gait), speed, OrbitParams(params),
                                  Disturbance{}, scoring, /*want_periodic=*/true);
  if (s.periodic) *gait.mutable_initial() = ToGaitInitialState(*s.periodic, s.periodic_leg);
  gait.set_design_cost(s.episode.cost());
  gait.set_design_cot(s.episode.cot());
  gait.set_design_mean_speed(s.episode.mean_speed());
  return gait;
}

}  // namespace ramone::control
