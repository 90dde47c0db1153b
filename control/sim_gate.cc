#include "control/sim_gate.h"

#include "control/scenario.h"
#include "spdlog/fmt/fmt.h"

namespace ramone::control {

std::vector<pb::Scenario> SimGateScenarios(const pb::SimGate& settings) {
  if (settings.scenarios() <= 0) return {};
  return DrawScenarios(settings.robustness(), settings.seed(), settings.speed(), 0,
                       settings.scenarios(), ScenarioStream::kValidation);
}

pb::SimGate DecideSimGate(const pb::SimGate& settings, const pb::EpisodeResult& nominal,
                          const pb::ScenarioSummary& scenarios) {
  pb::SimGate g = settings;
  const int n = scenarios.scenarios();
  const bool scen_ok =
      n == 0 || static_cast<double>(scenarios.walking()) >= g.min_walking() * n - 1e-9;
  g.set_passed(nominal.walking() && scen_ok);
  g.set_evidence(fmt::format(
      "standing start, 1 ms period, {:g} s: nominal {} (CoT {:.4g}, speed {:.3f} m/s, speed "
      "error {:+.3f} m/s{}); {}/{} held-out scenarios walking (needed {:g} %)",
      g.episode().duration_s(), nominal.walking() ? "walks" : "does not walk", nominal.cot(),
      nominal.mean_speed(), nominal.speed_error(),
      nominal.fell() ? ", fell: " + nominal.fall_reason() : "", scenarios.walking(), n,
      100.0 * g.min_walking()));
  return g;
}

pb::SimGate DecideSimGate(const pb::RobotValidationConfig& rv, double speed,
                          const std::vector<double>& gains, const pb::EpisodeResult& nominal,
                          const pb::ScenarioSummary& scenarios) {
  pb::SimGate settings;
  settings.set_speed(speed);
  for (double v : gains) settings.add_gains(v);
  settings.set_start(pb::START_STANDING);
  settings.mutable_episode()->set_duration_s(rv.duration_s());
  settings.set_min_walking(rv.gate_min_walking());
  pb::SimGate g = DecideSimGate(settings, nominal, scenarios);
  g.clear_episode();
  return g;
}

}  // namespace ramone::control
