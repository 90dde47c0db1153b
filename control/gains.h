#pragma once

#include <array>
#include <span>
#include <string_view>

namespace ramone::control {

// The four tuned gains K = [k_fc, k_fp, k_hip, k_knee] (laws in control/hzd_controller.h).
struct Gains {
  double k_fc = 0.0;    // rad, peak extra swing-knee flexion
  double k_fp = 0.0;    // rad per m/s, swing-hip offset per unit speed error
  double k_hip = 0.0;   // N m/rad, hip motors' proportional gain
  double k_knee = 0.0;  // N m/rad, knee motors' proportional gain
};

// The one definition of the gains' names and order: a Task's x, the CSV columns of
// evaluations.csv, the keys of results.json, the sensitivity cases and the command lines'
// K1,K2,K3,K4 all follow this table.
// `max` is the gain's upper limit (ValidateGains): far past anything that walks (the default
// search box ends at 1, 2, 2000, 2000), so that a typo like 1e300 is refused, not run.
struct GainField {
  std::string_view name;
  double Gains::*member;
  double max;
};
inline constexpr std::array<GainField, 4> kGainFields = {{
    {"k_fc", &Gains::k_fc, 3.0},      // rad
    {"k_fp", &Gains::k_fp, 10.0},     // rad per m/s
    {"k_hip", &Gains::k_hip, 1e4},    // N m/rad
    {"k_knee", &Gains::k_knee, 1e4},  // N m/rad
}};
inline constexpr int kGainCount = static_cast<int>(kGainFields.size());

// The gains as values, in kGainFields' order: the one shape of a gain vector outside Gains
// (per-gain limits, a command line's list).
using GainArray = std::array<double, kGainFields.size()>;

// The gains as values in kGainFields' order, and back. GainsFromValues throws
// std::invalid_argument unless there are exactly kGainCount values.
GainArray GainValues(const Gains& gains);
Gains GainsFromValues(std::span<const double> values);

// The hand-tuned set the sweep starts from (docs/controller.md: how it was chosen).
Gains HandTunedGains();

// Throws std::invalid_argument naming the gain when one is outside [0, max] (NaN is; the CLI's
// and the worker's rule; the controller itself accepts any finite value).
void ValidateGains(const Gains& gains);

}  // namespace ramone::control
