#pragma once

#include <array>
#include <cstdint>

namespace ramone::control {

// The one random number generator of the coordinator's draws (CMA-ES samples, restarts, the
// scenarios of robust evaluation), written here so that a seed means the same run on every
// platform and standard library. It lives in control/ so that a worker (the robot worker's own
// run of a sim-gate, worker/robot/trial_gate.h) draws the same scenarios without the coordinator.
//
// Generator: xoshiro256** (Blackman and Vigna, "Scrambled linear pseudorandom
// number generators", 2018), state of four 64-bit words seeded from one 64-bit
// seed through splitmix64. Uniform(): the top 53 bits as a double in [0, 1).
// Normal(): standard normal deviates by Marsaglia's polar method (two uniforms
// in (-1, 1)^2 accepted inside the unit circle, then
// v * sqrt(-2 ln s / s)); the second deviate of each pair is kept and returned
// by the next call. It uses only +, *, /, sqrt (correctly rounded in IEEE 754)
// and std::log. The whole state (words and the spare deviate) is exposed so
// that a checkpoint restores the stream exactly.
// One splitmix64 step (Steele, Lea and Flood, "Fast splittable pseudorandom number generators",
// 2014): advances *state by 0x9e3779b97f4a7c15 and returns the mixed value. Rng's seeding, the
// scenario seeds (control/scenario.h) and the sensor noise stream (control/disturbance.h) use it.
std::uint64_t SplitMix64(std::uint64_t* state);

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

}  // namespace ramone::control
