#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <utility>

namespace ramone::control {

// The random number generators of the project, written here so that a seed means the same
// numbers on every platform and standard library. They live in control/ so that a worker (the
// robot worker's own run of a sim-gate, worker/robot/trial_gate.h) draws the same scenarios
// without the coordinator, and so that the sensor noise (control/disturbance.h) uses the same
// code. All of it uses only integer operations, +, *, /, sqrt (correctly rounded in IEEE 754)
// and std::log.

// One splitmix64 step (Steele, Lea and Flood, "Fast splittable pseudorandom number generators",
// 2014): advances *state by 0x9e3779b97f4a7c15 and returns the mixed value. Rng's seeding, the
// scenario seeds (control/scenario.h) and SplitMixStream use it.
std::uint64_t SplitMix64(std::uint64_t* state);

// The top 53 bits of a 64-bit word as a double in [0, 1).
inline double UnitUniform(std::uint64_t bits) {
  return static_cast<double>(bits >> 11) * 0x1.0p-53;
}

// Marsaglia's polar method: uniforms in (-1, 1)^2, u = 2 uniform() - 1 then v likewise, drawn
// until 0 < s = u^2 + v^2 < 1, give the pair of independent standard normal deviates
// (u f, v f), f = sqrt(-2 ln s / s). `uniform()` returns doubles in [0, 1).
template <typename Uniform>
std::pair<double, double> PolarNormalPair(Uniform&& uniform) {
  for (;;) {
    const double u = 2.0 * uniform() - 1.0;
    const double v = 2.0 * uniform() - 1.0;
    const double s = u * u + v * v;
    if (s > 0.0 && s < 1.0) {
      const double f = std::sqrt(-2.0 * std::log(s) / s);
      return {u * f, v * f};
    }
  }
}

// The coordinator's generator (CMA-ES samples, restarts, the scenarios of robust evaluation):
// xoshiro256** (Blackman and Vigna, "Scrambled linear pseudorandom number generators", 2018),
// state of four 64-bit words seeded from one 64-bit seed through splitmix64.
// Uniform(): UnitUniform of the next word. Normal(): PolarNormalPair over Uniform(), the first
// deviate of each pair returned and the second kept and returned by the next call. The whole
// state (words and the spare deviate) is exposed so that a checkpoint restores the stream
// exactly.
class Rng {
 public:
  struct State {
    std::array<std::uint64_t, 4> s{};
    bool has_spare = false;
    double spare = 0.0;
  };

  explicit Rng(std::uint64_t seed);
  explicit Rng(const State& state) : state_(state) {}

  std::uint64_t Next();
  double Uniform();
  double Normal();

  const State& state() const { return state_; }

 private:
  State state_;
};

// The sensor noise's generator (control/disturbance.h): the splitmix64 sequence from `seed`
// itself (SplitMix64 on one word). Uniform(): UnitUniform of the next word. Normal():
// PolarNormalPair over Uniform(), the second deviate of each pair returned first and the first
// kept for the next call. A different sequence from Rng's for the same seed, and the one every
// scenario episode's noise is.
class SplitMixStream {
 public:
  explicit SplitMixStream(std::uint64_t seed) : state_(seed) {}

  std::uint64_t Next() { return SplitMix64(&state_); }
  double Uniform() { return UnitUniform(Next()); }
  double Normal();

 private:
  std::uint64_t state_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace ramone::control
