#include "sim/standing.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "sim/kinematics.h"

namespace ramone::sim {
namespace {

TEST(StandingTest, PoseHasBothFeetOnTheGroundApartForeAndAft) {
  const ModelParams p;
  const Configuration q = StandingPose(p, 0.24, -0.5);
  const auto feet = FootCentres(p, q);
  EXPECT_NEAR(feet[0].x, 0.12, 1e-12);
  EXPECT_NEAR(feet[1].x, -0.12, 1e-12);
  EXPECT_NEAR(feet[0].y, p.foot_radius, 1e-12);
  EXPECT_NEAR(feet[1].y, p.foot_radius, 1e-12);
  EXPECT_DOUBLE_EQ(q.joint[ActuatorIndex(0, kKnee)], -0.5);
  EXPECT_THROW(StandingPose(p, 2.0, -0.5), std::invalid_argument);
}

TEST(StandingTest, DropAndStandComesToRestUpright) {
  Simulation sim(ModelParams{});
  DropConfig config;  // 2 cm, 2 s, feet 0.2 m apart
  const DropResult r = RunDrop(&sim, config);
  EXPECT_FALSE(r.fell) << BodyName(r.fall_body) << " at " << r.fall_time;
  EXPECT_FALSE(r.non_finite);
  EXPECT_TRUE(r.both_feet_down);
  EXPECT_LT(r.max_speed_end, 0.01);  // at rest: every body slower than 1 cm/s
  EXPECT_LT(std::abs(r.final_state.q.pitch), 0.15);
  EXPECT_GT(r.final_state.q.y, 0.4);  // standing, not crouched
  EXPECT_LT(r.max_penetration_end, 0.002);
  // Both feet carry the robot's weight, each sinking in by its load over the ground stiffness.
  const ModelParams& p = sim.params();
  const Sensors& s = sim.sensors();
  const double weight = p.total_mass() * p.gravity;
  EXPECT_NEAR(s.contact[0].force.y + s.contact[1].force.y, weight, 0.02 * weight);
  for (int leg = 0; leg < kNumLegs; ++leg) {
    EXPECT_GT(s.contact[leg].force.y, 0.2 * weight) << leg;
    EXPECT_NEAR(s.contact[leg].penetration, s.contact[leg].force.y / p.ground_stiffness,
                0.1 * s.contact[leg].force.y / p.ground_stiffness)
        << leg;
  }
}

TEST(StandingTest, WithoutMotorTorqueTheRobotCollapsesAndTheFallIsReported) {
  Simulation sim(ModelParams{});
  DropConfig config;
  config.gains = HoldGains{0.0, 0.0};
  config.stop_on_fall = true;
  const DropResult r = RunDrop(&sim, config);
  EXPECT_TRUE(r.fell);
  EXPECT_LT(r.fall_time, 1.5);
  EXPECT_NE(r.fall_body, Body::kNone);
  EXPECT_NEAR(r.time, r.fall_time, 1e-9);  // stopped there
  EXPECT_LT(r.final_state.q.y, 0.3);       // the hip came down
  EXPECT_DOUBLE_EQ(sim.energy(), 0.0);
}

}  // namespace
}  // namespace ramone::sim
