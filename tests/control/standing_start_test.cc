#include "control/standing_start.h"

#include <gtest/gtest.h>

#include <cmath>

#include "control/episode.h"
#include "sim/kinematics.h"
#include "sim/simulation.h"

namespace ramone::control {
namespace {

// The plan's geometry at every speed of the library: both feet on the ground where the
// gait's step begins, the standing pose reaches them with knees bent, the push's constant
// acceleration reaches the gait's initial speed exactly at the hand-over point.
TEST(StandingStartTest, PlanPutsBothFeetOnTheGroundAndReachesTheGaitsSpeed) {
  const sim::ModelParams model;
  for (const Gait& gait : DefaultGaitLibrary().gaits()) {
    const StandingStartPlan plan = PlanStandingStart(model, gait);
    const auto feet = sim::FootCentres(model, plan.pose);
    for (int leg = 0; leg < 2; ++leg) {
      EXPECT_NEAR(feet[leg].x, plan.feet[leg].x, 1e-9) << gait.speed;
      EXPECT_NEAR(feet[leg].y, model.foot_radius, 1e-9) << gait.speed;
      EXPECT_LE(plan.pose.joint[sim::ActuatorIndex(leg, sim::kKnee)], -0.3 + 1e-9);
    }
    EXPECT_LT(plan.feet[1].x, plan.pose.x);  // the rear foot behind the hip
    EXPECT_LT(plan.pose.x, plan.x_switch);
    const double distance = 0.5 * plan.accel * plan.push_time * plan.push_time;
    EXPECT_NEAR(plan.pose.x + distance, plan.x_switch, 1e-12);
    EXPECT_NEAR(plan.accel * plan.push_time, plan.speed, 1e-12);
    // References: the standing pose at the start, the hand-over pose after the push.
    StartupController c(model, plan, HandTunedGains());
    const sim::ActuatorArray r0 = c.Reference(0.0);
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(r0[i], plan.pose.joint[i], 1e-9);
  }
}

// The standing start on the model: placed at rest in the plan's pose, the robot starts from
// standing (no fall in the settle phase) and the episode is a result, not a crash. It does not
// walk yet (docs/hardware.md): this test holds what is true today, that the robot neither
// diverges nor falls over before the walking controller takes over.
TEST(StandingStartTest, StartsAtRestAndHoldsThroughTheSettlePhase) {
  sim::Simulation sim{sim::ModelParams{}};
  pb::EpisodeConfig config;
  config.set_start(pb::START_STANDING);
  config.set_control_period_s(0.001);
  config.set_duration_s(0.3);
  const Gait& gait = DefaultGaitLibrary().ForSpeed(0.4);
  const pb::EpisodeResult r =
      RunEpisode(&sim, gait, HandTunedGains(), 0.4, ResolveEpisodeParams(config));
  EXPECT_FALSE(r.aborted());
  EXPECT_FALSE(r.fell()) << r.fall_reason();
  EXPECT_NEAR(r.sim_time(), 0.3, 1e-9);
  EXPECT_LT(std::abs(r.distance_m()), 0.05);  // still standing, nearly where it was
}

}  // namespace
}  // namespace ramone::control
