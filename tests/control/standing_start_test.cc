#include "control/standing_start.h"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <stdexcept>

#include "control/episode.h"
#include "control/sim_robot.h"
#include "sim/kinematics.h"
#include "sim/simulation.h"

namespace ramone::control {
namespace {

// The plan's geometry at every speed of the library: both feet on the ground, the standing
// pose reaches them with knees bent, the rear foot behind the hip, the push's constant
// acceleration reaches v_h exactly at the hand-over point, and the first step's p_td puts the
// hand-over at phase s_h.
TEST(StandingStartTest, PlanPutsBothFeetOnTheGroundAndHandsOverAtItsPhase) {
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
    EXPECT_NEAR(plan.speed, plan.params.handover_speed * gait.speed, 1e-12);
    const double p_end = gait.hip_offset_end();
    EXPECT_NEAR((plan.hip_offset_switch - plan.p_td) / (p_end - plan.p_td), plan.phase_switch,
                1e-12);
    StartupController c(model, plan, HandTunedGains());
    const sim::ActuatorArray r0 = c.Reference(0.0);
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(r0[i], plan.pose.joint[i], 1e-9);
  }
}

// A restart's plan: the feet where they are (leg 1 leading here), the standing pose's hip where
// the hip is, the push to the gait's hand-over ahead of the lead foot, from the given time on;
// none when the hip is not between the feet, too close to the hand-over, or a foot out of reach.
TEST(StandingStartTest, ARestartPlansThePushFromWhereTheFeetAre) {
  const sim::ModelParams model;
  const Gait& gait = DefaultGaitLibrary().ForSpeed(0.2);
  const StandingStartPlan standing = PlanStandingStart(model, gait);
  const double lead = 0.5, hip = lead + standing.hip_offset_switch - 0.03, rear = hip - 0.05;
  const std::optional<StandingStartPlan> plan = PlanRestart(model, gait, 1, lead, rear, hip, 2.0);
  ASSERT_TRUE(plan.has_value());
  EXPECT_EQ(plan->lead_leg, 1);
  EXPECT_EQ(plan->start_time, 2.0);
  EXPECT_EQ(plan->feet[1].x, lead);
  EXPECT_EQ(plan->feet[0].x, rear);
  const auto feet = sim::FootCentres(model, plan->pose);
  for (int leg = 0; leg < 2; ++leg) {
    EXPECT_NEAR(feet[leg].x, plan->feet[leg].x, 1e-9);
    EXPECT_NEAR(feet[leg].y, model.foot_radius, 1e-9);
  }
  EXPECT_NEAR(plan->pose.x, hip, 1e-12);
  EXPECT_NEAR(plan->x_switch, lead + standing.hip_offset_switch, 1e-12);
  EXPECT_NEAR(plan->pose.x + 0.5 * plan->accel * plan->push_time * plan->push_time, plan->x_switch,
              1e-12);
  EXPECT_NEAR(plan->accel * plan->push_time, standing.speed, 1e-12);
  EXPECT_EQ(plan->p_td, standing.p_td);
  StartupController c(model, *plan, HandTunedGains());
  EXPECT_EQ(plan->params.settle_s, 0.0);  // it pushes at once
  const sim::ActuatorArray r = c.Reference(2.0);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(r[i], plan->pose.joint[i], 1e-9);
  EXPECT_FALSE(PlanRestart(model, gait, 1, lead, rear,
                           lead + standing.hip_offset_switch - 0.5 * kMinRestartPush, 2.0));
  EXPECT_FALSE(PlanRestart(model, gait, 1, lead, hip + 0.01, hip, 2.0));  // rear foot ahead
  EXPECT_FALSE(PlanRestart(model, gait, 1, lead, hip - 1.0, hip, 2.0));   // out of reach
  EXPECT_THROW(PlanRestart(model, gait, 2, lead, rear, hip, 2.0), std::invalid_argument);
}

// The static feed-forward carries the robot's weight: the two legs' torques balance gravity
// (checked through the sim: with the feed-forward the joints hold the standing pose through the
// settle phase to within 0.02 rad; the plain motor loops sag by several times more).
TEST(StandingStartTest, TheFeedForwardHoldsTheStandingPoseWithoutSag) {
  const sim::ModelParams model;
  const Gait& gait = DefaultGaitLibrary().ForSpeed(0.4);
  double worst[2] = {0, 0};
  for (int ff = 0; ff < 2; ++ff) {
    StandingStartParams params;
    params.feed_forward = ff == 1;
    params.settle_s = 0.3;
    const StandingStartPlan plan = PlanStandingStart(model, gait, params);
    sim::Simulation sim{model};
    sim.Reset(StandingStartState(plan));
    SimRobot robot(&sim, 2);  // the robot's 1 ms period
    ASSERT_TRUE(robot.Init().ok());
    ASSERT_TRUE(robot.Enable().ok());
    StartupController c(model, plan, HandTunedGains());
    Sensors s;
    Commands cmd;
    for (int n = 0; n < 290; ++n) {  // the settle phase
      ASSERT_TRUE(robot.Read(&s).ok());
      ASSERT_FALSE(c.Update(s, n * 0.001, &cmd.torque));
      ASSERT_TRUE(robot.Write(cmd).ok());
    }
    ASSERT_TRUE(robot.Read(&s).ok());
    for (int i = 0; i < 4; ++i) {
      worst[ff] = std::max(worst[ff], std::abs(s.q.joint[i] - plan.pose.joint[i]));
    }
    EXPECT_TRUE(s.contact[0] && s.contact[1]) << "feed-forward " << ff;
  }
  EXPECT_LT(worst[1], 0.02);
  EXPECT_GT(worst[0], 3.0 * worst[1]);
}

// The standing start walks on the model at the sweep's speeds from 0.2 to 1.0 m/s with the
// hand-tuned gains and the robot's 1 ms period: the episode verdict `walking` (no fall: the
// main body stays up; at least min_steps alternating steps; the last steps' mean speed within
// the tolerance of the desired one) after starting at rest; 1.0 m/s through the speed ramp
// from the 0.9 m/s gait's start. 0.1 m/s does not: the hand-tuned gains walk too fast there
// from any start (docs/hardware.md).
TEST(StandingStartTest, WalksFromStandingAtTheSweepsSpeeds) {
  sim::Simulation sim{sim::ModelParams{}};
  pb::EpisodeConfig config;
  config.set_start(pb::START_STANDING);
  config.set_control_period_s(0.001);
  const EpisodeParams params = ResolveEpisodeParams(config);
  for (double v : {0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0}) {
    const pb::EpisodeResult r = RunEpisode(&sim, DefaultGaitLibrary(), HandTunedGains(), v, params);
    EXPECT_TRUE(r.walking()) << v << " m/s: fell " << r.fell() << " " << r.fall_reason()
                             << ", steps " << r.steps() << ", speed " << r.mean_speed();
    EXPECT_FALSE(r.fell()) << v;
    EXPECT_GE(r.steps(), params.min_steps) << v;
    EXPECT_LT(std::abs(r.speed_error()), 0.1 * v) << v;
  }
}

// Up to max_direct_speed the library's episode is the gait's own, bit for bit (no ramp); above
// it the start-up is the slower gait's and the episode differs from a direct start of the fast
// gait, which stalls after its first step.
TEST(StandingStartTest, TheRampOnlyChangesSpeedsAboveTheDirectStart) {
  sim::Simulation sim{sim::ModelParams{}};
  pb::EpisodeConfig config;
  config.set_start(pb::START_STANDING);
  config.set_control_period_s(0.001);
  const EpisodeParams params = ResolveEpisodeParams(config);
  const GaitLibrary& lib = DefaultGaitLibrary();
  EXPECT_EQ(&StandingStartGait(lib, 0.6), &lib.ForSpeed(0.6));
  EXPECT_EQ(&StandingStartGait(lib, 1.0), &lib.ForSpeed(0.9));
  EXPECT_DOUBLE_EQ(NextRampSpeed(0.9, 1.0), 0.95);
  EXPECT_DOUBLE_EQ(NextRampSpeed(0.95, 1.0), 1.0);
  for (double v : {0.2, 0.9}) {
    const pb::EpisodeResult a = RunEpisode(&sim, lib, HandTunedGains(), v, params);
    const pb::EpisodeResult b = RunEpisode(&sim, lib.ForSpeed(v), HandTunedGains(), v, params);
    pb::EpisodeResult a0 = a, b0 = b;
    a0.clear_wall_time();
    b0.clear_wall_time();
    EXPECT_EQ(a0.SerializeAsString(), b0.SerializeAsString()) << v;
  }
  const pb::EpisodeResult direct =
      RunEpisode(&sim, lib.ForSpeed(1.0), HandTunedGains(), 1.0, params);
  EXPECT_FALSE(direct.walking());
  EXPECT_TRUE(direct.fell());
}

}  // namespace
}  // namespace ramone::control
