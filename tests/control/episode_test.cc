#include "control/episode.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "control/gait_library.h"
#include "control/hzd_controller.h"
#include "sim/simulation.h"

namespace ramone::control {
namespace {

class EpisodeTest : public ::testing::Test {
 protected:
  sim::Simulation sim{sim::ModelParams{}};
  EpisodeParams params;
  const Gait& Gait04() { return DefaultGaitLibrary().ForSpeed(0.4); }
};

// Records the hip height range and the stance leg at each touchdown, without touching u.
struct Watch {
  double min_y = 1e9, max_y = -1e9;
  static void Observe(void* user, const sim::Sensors& s, int, sim::ActuatorArray*) {
    auto* w = static_cast<Watch*>(user);
    w->min_y = std::min(w->min_y, s.q.y);
    w->max_y = std::max(w->max_y, s.q.y);
  }
};

// Hand-tuned gains at 0.4 m/s walk: no fall, at least six alternating steps, the main body
// up, the speed within 10 %. Height band: the hip never rises above the straight leg on its
// foot (0.200 + 0.2385 + 0.0282 = 0.467 m: no flight) and never sinks below 0.36 m (a stance
// knee bent past about 1.3 rad, a crouch RAMone's gaits never use).
TEST_F(EpisodeTest, HandTunedGainsWalkAt04) {
  Watch w;
  EpisodeHooks hooks;
  hooks.override_commands = &Watch::Observe;
  hooks.user = &w;
  const pb::EpisodeResult r = RunEpisode(&sim, Gait04(), HandTunedGains(), 0.4, params, hooks);
  EXPECT_FALSE(r.fell()) << r.fall_reason() << " at " << r.fall_time();
  EXPECT_GE(r.steps(), 6);
  EXPECT_TRUE(r.walking());
  EXPECT_LE(std::abs(r.speed_error()), 0.04) << "mean speed " << r.mean_speed();
  EXPECT_GT(w.min_y, 0.36);
  EXPECT_LT(w.max_y, 0.467);
  EXPECT_DOUBLE_EQ(r.sim_time(), 7.0);
  EXPECT_GT(r.cot(), 0.0);
  // The cost is the paper's formula on the reported figures.
  EXPECT_DOUBLE_EQ(r.cost(), 30.0 * r.cot() + 1000.0 * r.speed_error() * r.speed_error());
}

TEST_F(EpisodeTest, ForcedFallAtAKnownTimeCostsTheFormula) {
  // From t = 2 s the motor commands are NaN: the state stops being finite, which is a fall.
  EpisodeHooks hooks;
  hooks.override_commands = [](void*, const sim::Sensors& s, int, sim::ActuatorArray* u) {
    if (s.time >= 2.0) u->fill(std::numeric_limits<double>::quiet_NaN());
  };
  const pb::EpisodeResult r = RunEpisode(&sim, Gait04(), HandTunedGains(), 0.4, params, hooks);
  ASSERT_TRUE(r.fell());
  EXPECT_GE(r.fall_time(), 2.0);
  EXPECT_LE(r.fall_time(), 2.0 + 2 * sim.params().time_step);
  EXPECT_DOUBLE_EQ(r.cost(), 100.0 + 20.0 * (7.0 - r.fall_time()));
  EXPECT_EQ(r.fall_reason(), "non-finite state");
  EXPECT_TRUE(std::isfinite(r.cot()));
}

TEST_F(EpisodeTest, GainsThatCannotWalkFall) {
  const Gains weak{0.1, 0.1, 0.5, 0.5};
  const pb::EpisodeResult limp = RunEpisode(&sim, Gait04(), weak, 0.4, params);
  EXPECT_TRUE(limp.fell());
  EXPECT_GE(limp.cost(), 100.0);
  EXPECT_FALSE(limp.walking());
  const Gains wrong_sign{HandTunedGains().k_fc, -3.0, HandTunedGains().k_hip,
                         HandTunedGains().k_knee};
  const pb::EpisodeResult wrong = RunEpisode(&sim, Gait04(), wrong_sign, 0.4, params);
  EXPECT_TRUE(wrong.fell());
  EXPECT_GE(wrong.cost(), 100.0);
  EXPECT_FALSE(wrong.walking());
}

// Holds the motors at the pose they had when holding began.
struct Hold {
  int after_steps = 0;  // start holding once the controller has counted this many touchdowns
  int touchdowns = 0;
  bool holding = false;
  sim::ActuatorArray pose{};
  static void Apply(void* user, const sim::Sensors& s, int stance, sim::ActuatorArray* u) {
    auto* h = static_cast<Hold*>(user);
    static_cast<void>(stance);
    if (!h->holding && h->touchdowns >= h->after_steps) {
      h->holding = true;
      h->pose = s.q.joint;
    }
    if (!h->holding) return;
    for (int i = 0; i < sim::kNumActuators; ++i) {
      (*u)[i] = 150.0 * (h->pose[i] - s.motor[i]) - 10.0 * s.motor_rate[i];
    }
  }
  static void Count(void* user, const sim::Simulation&, int steps, int) {
    static_cast<Hold*>(user)->touchdowns = steps;
  }
};

TEST_F(EpisodeTest, RobotHeldStandingStallsAndScoresAboveHundred) {
  Hold hold;
  EpisodeHooks hooks;
  hooks.override_commands = &Hold::Apply;
  hooks.on_touchdown = &Hold::Count;
  hooks.user = &hold;
  const Gait& g = DefaultGaitLibrary().ForSpeed(0.1);
  const pb::EpisodeResult r = RunEpisode(&sim, g, HandTunedGains(), 0.1, params, hooks);
  EXPECT_TRUE(r.fell());
  EXPECT_EQ(r.fall_reason(), "stall: no touchdown");
  EXPECT_EQ(r.steps(), 0);
  EXPECT_NEAR(r.fall_time(), 3.0, 1e-9);
  EXPECT_GT(r.cost(), 100.0);
  EXPECT_FALSE(r.walking());
}

TEST_F(EpisodeTest, ThreeStepsThenStoppingIsNotWalkingAndScoresWorse) {
  Hold hold;
  hold.after_steps = 3;
  EpisodeHooks hooks;
  hooks.override_commands = &Hold::Apply;
  hooks.on_touchdown = &Hold::Count;
  hooks.user = &hold;
  const pb::EpisodeResult stopped =
      RunEpisode(&sim, Gait04(), HandTunedGains(), 0.4, params, hooks);
  EXPECT_GE(stopped.steps(), 3);
  EXPECT_LT(stopped.steps(), 6);
  EXPECT_FALSE(stopped.walking());
  const pb::EpisodeResult walked = RunEpisode(&sim, Gait04(), HandTunedGains(), 0.4, params);
  ASSERT_TRUE(walked.walking());
  EXPECT_GT(stopped.cost(), walked.cost());
}

TEST_F(EpisodeTest, DeterministicOnOneModelAndAcrossModels) {
  const Gains g = HandTunedGains();
  const pb::EpisodeResult a = RunEpisode(&sim, Gait04(), g, 0.4, params);
  RunEpisode(&sim, DefaultGaitLibrary().ForSpeed(0.7), {0.2, 0.3, 90.0, 150.0}, 0.7, params);
  const pb::EpisodeResult b = RunEpisode(&sim, Gait04(), g, 0.4, params);
  sim::Simulation fresh{sim::ModelParams{}};
  const pb::EpisodeResult c = RunEpisode(&fresh, Gait04(), g, 0.4, params);
  for (const pb::EpisodeResult* x : {&b, &c}) {
    EXPECT_EQ(a.cost(), x->cost());
    EXPECT_EQ(a.cot(), x->cot());
    EXPECT_EQ(a.mean_speed(), x->mean_speed());
    EXPECT_EQ(a.steps(), x->steps());
    EXPECT_EQ(a.fall_time(), x->fall_time());
    EXPECT_EQ(a.energy_j(), x->energy_j());
    EXPECT_EQ(a.distance_m(), x->distance_m());
  }
}

}  // namespace
}  // namespace ramone::control
