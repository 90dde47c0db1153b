#include "control/scenario.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <string>

#include "control/rng.h"
#include "proto/field_ranges.h"

namespace ramone::control {
namespace {

// splitmix64 of x alone (one step from state x).
std::uint64_t SplitMix(std::uint64_t x) { return SplitMix64(&x); }

void SetDefault(pb::UniformRange* r, bool has, double lo, double hi) {
  if (has) return;
  r->set_min(lo);
  r->set_max(hi);
}

double Draw(Rng* rng, const pb::UniformRange& r) {
  const double u = rng->Uniform();  // always drawn, so the order of draws never changes
  return r.min() + (r.max() - r.min()) * u;
}

double Percentile90(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const double pos = 0.9 * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

double Mean(const std::vector<double>& v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

}  // namespace

pb::RobustnessConfig ResolveRobustness(const pb::RobustnessConfig& config) {
  pb::RobustnessConfig r = config;
  if (!r.has_scenarios()) r.set_scenarios(8);
  SetDefault(r.mutable_main_body_mass_scale(), config.has_main_body_mass_scale(), 0.95, 1.05);
  SetDefault(r.mutable_ground_stiffness_log_scale(), config.has_ground_stiffness_log_scale(),
             -std::log(3.0), std::log(3.0));
  SetDefault(r.mutable_ground_damping_log_scale(), config.has_ground_damping_log_scale(),
             -std::log(2.0), std::log(2.0));
  SetDefault(r.mutable_friction(), config.has_friction(), 0.6, 1.0);
  if (r.time_steps_size() == 0) {
    r.add_time_steps(0.00025);
    r.add_time_steps(0.0005);
  }
  SetDefault(r.mutable_initial_speed_scale(), config.has_initial_speed_scale(), 0.85, 1.15);
  SetDefault(r.mutable_initial_pitch_offset(), config.has_initial_pitch_offset(), -0.05, 0.05);
  SetDefault(r.mutable_push_time(), config.has_push_time(), 1.0, 5.0);
  SetDefault(r.mutable_push_duration(), config.has_push_duration(), 0.05, 0.1);
  SetDefault(r.mutable_push_force(), config.has_push_force(), 3.0, 10.0);
  if (!r.has_push_probability()) r.set_push_probability(0.5);
  SetDefault(r.mutable_encoder_noise(), config.has_encoder_noise(), 0.0002, 0.001);
  SetDefault(r.mutable_rate_noise(), config.has_rate_noise(), 0.01, 0.05);
  if (!r.has_sensor_delay_probability()) r.set_sensor_delay_probability(0.5);
  if (!r.has_validation_scenarios()) r.set_validation_scenarios(64);
  if (!r.has_validation_duration_s()) r.set_validation_duration_s(30.0);
  if (!r.has_sensitivity()) r.set_sensitivity(true);
  if (!r.has_sensitivity_step()) r.set_sensitivity_step(0.05);
  if (r.selection_scenarios() > 0 && !r.has_selection_points()) r.set_selection_points(8);

  // Every value, defaults included, against its row of the range table (min <= max too).
  wire::CheckRanges(r, "robustness.");
  if (r.has_selection_points() && r.selection_scenarios() == 0) {
    throw wire::RangeError(
        "robustness.selection_points: the final selection is off; set "
        "robustness.selection_scenarios > 0 or leave selection_points out");
  }
  return r;
}

pb::Scenario DrawScenario(const pb::RobustnessConfig& c, std::uint64_t seed, double speed,
                          std::int64_t generation, int index, ScenarioStream stream) {
  std::uint64_t h = SplitMix(seed);
  h = SplitMix(h ^ static_cast<std::uint64_t>(stream));
  h = SplitMix(h ^ std::bit_cast<std::uint64_t>(speed));
  h = SplitMix(h ^ static_cast<std::uint64_t>(generation));
  h = SplitMix(h ^ static_cast<std::uint64_t>(index));
  Rng rng(h);

  pb::Scenario s;
  s.set_index(static_cast<std::uint32_t>(index));
  s.set_main_body_mass_scale(Draw(&rng, c.main_body_mass_scale()));
  s.set_ground_stiffness_scale(std::exp(Draw(&rng, c.ground_stiffness_log_scale())));
  s.set_ground_damping_scale(std::exp(Draw(&rng, c.ground_damping_log_scale())));
  s.set_friction(Draw(&rng, c.friction()));
  const double u_step = rng.Uniform();
  const int n_steps = c.time_steps_size();
  s.set_time_step(c.time_steps(std::min(n_steps - 1, static_cast<int>(u_step * n_steps))));
  s.set_initial_speed_scale(Draw(&rng, c.initial_speed_scale()));
  s.set_initial_pitch_offset(Draw(&rng, c.initial_pitch_offset()));
  const bool push = rng.Uniform() < c.push_probability();
  const double push_time = Draw(&rng, c.push_time());
  const double push_duration = Draw(&rng, c.push_duration());
  const double push_force = Draw(&rng, c.push_force());
  const double sign = rng.Uniform() < 0.5 ? -1.0 : 1.0;
  if (push && push_force > 0) {
    s.set_push_time(push_time);
    s.set_push_duration(push_duration);
    s.set_push_force(sign * push_force);
  }
  s.set_encoder_noise(Draw(&rng, c.encoder_noise()));
  s.set_rate_noise(Draw(&rng, c.rate_noise()));
  s.set_sensor_delay_steps(rng.Uniform() < c.sensor_delay_probability() ? 1 : 0);
  s.set_noise_seed(rng.Next());
  return s;
}

std::vector<pb::Scenario> DrawScenarios(const pb::RobustnessConfig& c, std::uint64_t seed,
                                        double speed, std::int64_t generation, int count,
                                        ScenarioStream stream) {
  std::vector<pb::Scenario> out;
  out.reserve(count);
  for (int i = 0; i < count; ++i)
    out.push_back(DrawScenario(c, seed, speed, generation, i, stream));
  return out;
}

pb::ScenarioSummary Summarize(const std::vector<pb::Result>& results) {
  pb::ScenarioSummary s;
  s.set_scenarios(static_cast<int>(results.size()));
  double cost_sum = 0;
  std::vector<double> cot, err;
  for (const pb::Result& r : results) {
    const bool error = !r.error().empty() || std::isnan(r.cost());
    if (error) {
      s.set_errors(s.errors() + 1);
      cost_sum = std::numeric_limits<double>::infinity();
      continue;
    }
    cost_sum += r.cost();
    if (!r.has_episode()) continue;
    const pb::EpisodeResult& e = r.episode();
    if (e.fell()) s.set_falls(s.falls() + 1);
    s.set_scuffs(s.scuffs() + e.scuffs());
    s.set_steps(s.steps() + e.steps());
    if (e.walking()) {
      s.set_walking(s.walking() + 1);
      cot.push_back(e.cot());
      err.push_back(std::abs(e.speed_error()));
    }
  }
  s.set_cost_mean(results.empty() ? std::numeric_limits<double>::infinity()
                                  : cost_sum / static_cast<double>(results.size()));
  s.set_cot_mean(Mean(cot));
  s.set_cot_p90(Percentile90(cot));
  s.set_abs_speed_error_mean(Mean(err));
  s.set_abs_speed_error_p90(Percentile90(err));
  return s;
}

bool BetterSummary(const pb::ScenarioSummary& a, const pb::ScenarioSummary& b) {
  // Walking fractions compared exactly by cross-multiplication (sets may differ in size).
  const long lhs = static_cast<long>(a.walking()) * std::max(b.scenarios(), 1);
  const long rhs = static_cast<long>(b.walking()) * std::max(a.scenarios(), 1);
  if (lhs != rhs) return lhs > rhs;
  return a.cost_mean() < b.cost_mean();
}

}  // namespace ramone::control
