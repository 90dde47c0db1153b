#include "control/disturbance.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "control/gait_library.h"
#include "control/sim_robot.h"
#include "sim/kinematics.h"
#include "sim/simulation.h"

namespace ramone::control {
namespace {

TEST(DisturbanceTest, ModelForScenarioScalesOnlyWhatIsSet) {
  const sim::ModelParams base;
  pb::Scenario s;
  sim::ModelParams m = ModelForScenario(base, s);
  EXPECT_EQ(m.main_body_mass, base.main_body_mass);
  EXPECT_EQ(m.time_step, base.time_step);
  s.set_main_body_mass_scale(1.1);
  s.set_ground_stiffness_scale(0.3);
  s.set_ground_damping_scale(2.0);
  s.set_friction(0.6);
  s.set_time_step(0.00025);
  m = ModelForScenario(base, s);
  EXPECT_DOUBLE_EQ(m.main_body_mass, 1.1 * base.main_body_mass);
  EXPECT_DOUBLE_EQ(m.main_body_inertia, 1.1 * base.main_body_inertia);
  EXPECT_DOUBLE_EQ(m.ground_stiffness, 0.3 * base.ground_stiffness);
  EXPECT_DOUBLE_EQ(m.ground_damping, 2.0 * base.ground_damping);
  EXPECT_EQ(m.friction, 0.6);
  EXPECT_EQ(m.time_step, 0.00025);
  EXPECT_EQ(m.thigh_mass, base.thigh_mass);  // everything else untouched
}

void ExpectError(const pb::Scenario& s, const std::string& field) {
  try {
    ModelForScenario(sim::ModelParams{}, s);
    DisturbanceFromScenario(s);
    FAIL() << "expected an error naming " << field;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
}

TEST(DisturbanceTest, BadScenariosNameTheField) {
  pb::Scenario s;
  s.set_main_body_mass_scale(0);
  ExpectError(s, "main_body_mass_scale");
  s.Clear();
  s.set_ground_stiffness_scale(std::nan(""));
  ExpectError(s, "ground_stiffness_scale");
  s.Clear();
  s.set_time_step(-1);
  ExpectError(s, "time_step");
  s.Clear();
  s.set_initial_pitch_offset(1.0);
  ExpectError(s, "initial_pitch_offset");
  s.Clear();
  s.set_sensor_delay_steps(2);
  ExpectError(s, "sensor_delay_steps");
  s.Clear();
  s.set_encoder_noise(-1);
  ExpectError(s, "encoder_noise");
}

TEST(DisturbanceTest, PitchOffsetKeepsTheFeetAndSpeedScaleTheRates) {
  const sim::ModelParams model;
  const Gait& gait = DefaultGaitLibrary().ForSpeed(0.4);
  const sim::RobotState s0 = InitialRobotState(model, gait, 0);
  Disturbance d;
  d.initial_pitch_offset = 0.05;
  d.initial_speed_scale = 1.2;
  const sim::RobotState s1 = PerturbInitialState(s0, d);
  EXPECT_DOUBLE_EQ(s1.q.pitch, s0.q.pitch + 0.05);
  const auto f0 = sim::FootCentres(model, s0.q);
  const auto f1 = sim::FootCentres(model, s1.q);
  for (int leg = 0; leg < 2; ++leg) {
    EXPECT_NEAR(f0[leg].x, f1[leg].x, 1e-12);
    EXPECT_NEAR(f0[leg].y, f1[leg].y, 1e-12);
  }
  // Spring deflections (motor - joint) unchanged, rates x 1.2.
  for (int i = 0; i < sim::kNumActuators; ++i) {
    EXPECT_NEAR(s1.motor[i] - s1.q.joint[i], s0.motor[i] - s0.q.joint[i], 1e-12);
    EXPECT_NEAR(s1.motor_rate[i], 1.2 * s0.motor_rate[i], 1e-12);
  }
  EXPECT_NEAR(s1.q_dot.x, 1.2 * s0.q_dot.x, 1e-12);
}

TEST(DisturbanceTest, SensorLayerNoiseHasItsStdAndDelayIsOneStep) {
  const sim::ModelParams model;
  sim::Simulation sim(model);
  sim.Reset(InitialRobotState(model, DefaultGaitLibrary().ForSpeed(0.4), 0));
  SimRobot robot(&sim);
  ASSERT_TRUE(robot.Init().ok());
  ASSERT_TRUE(robot.Enable().ok());
  Sensors truth;
  ASSERT_TRUE(robot.Read(&truth).ok());

  Disturbance nominal;
  SensorLayer pass(model, nominal);
  EXPECT_EQ(&pass.Read(truth), &truth);  // nominal: the truth itself

  Disturbance noisy;
  noisy.encoder_noise = 0.001;
  noisy.rate_noise = 0.05;
  noisy.noise_seed = 42;
  SensorLayer layer(model, noisy);
  double sum = 0, sq = 0, rsq = 0;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    const Sensors& seen = layer.Read(truth);
    const double e = seen.q.joint[1] - truth.q.joint[1];
    sum += e;
    sq += e * e;
    rsq += std::pow(seen.motor_rate[2] - truth.motor_rate[2], 2);
    EXPECT_EQ(seen.contact[0], truth.contact[0]);
  }
  EXPECT_NEAR(sum / n, 0.0, 5e-5);
  EXPECT_NEAR(std::sqrt(sq / n), 0.001, 3e-5);
  EXPECT_NEAR(std::sqrt(rsq / n), 0.05, 1.5e-3);
  // The same seed gives the same noise.
  SensorLayer again(model, noisy);
  SensorLayer twin(model, noisy);
  EXPECT_EQ(again.Read(truth).q.pitch, twin.Read(truth).q.pitch);
  // Feet follow the noisy angles (forward kinematics from the true hip).
  const Sensors& seen = again.Read(truth);
  const auto feet = sim::FootCentres(model, seen.q);
  EXPECT_EQ(seen.foot[0].x, feet[0].x);

  Disturbance late;
  late.sensor_delay_steps = 1;
  SensorLayer delay(model, late);
  Sensors a = truth, b = truth, c = truth;
  a.time = 1;
  b.time = 2;
  c.time = 3;
  EXPECT_EQ(delay.Read(a).time, 1);  // the first reading stands in for the one before
  EXPECT_EQ(delay.Read(b).time, 1);
  EXPECT_EQ(delay.Read(c).time, 2);
}

TEST(DisturbanceTest, SensorLayerNoiseIsTheSeedsFixedSequence) {
  // Unit noise on zero sensors reads the noise stream itself, in the order the layer draws it
  // (pitch, pitch rate, then per actuator joint, motor, joint rate, motor rate): seed 42's
  // first two readings, bit for bit. Every scenario episode's sensor noise is this stream.
  constexpr double kSeed42[2][18] = {
      {-0x1.6354b5f7dce79p-1, 0x1.f8c80e851c08cp-2,  //
       -0x1.cd98e78b167aep-1, -0x1.47f4af60c7f94p+0, 0x1.48fe9fcfdf274p-1, -0x1.342959c9fa344p-1,
       0x1.2442e8a5b1229p+0, -0x1.8ad8264f1e64dp+0, -0x1.1a7eee75da661p-5, -0x1.73962f43d35a8p+0,
       0x1.7281004a23fefp+1, 0x1.f0006370cf65ap+0, -0x1.165e0b9706e15p+0, 0x1.360cd49f8cac2p-1,
       -0x1.6672f1c8f486ep-7, -0x1.ed400da52bb3fp-1, 0x1.1d0e007563575p-2, -0x1.32b040eab5002p-1},
      {0x1.a89cf301c3234p+0, 0x1.61ba48dc1d5d2p+0,  //
       -0x1.7ae79abad2aafp-3, -0x1.6ab31d0ada7ffp-2, 0x1.a470298c868c8p-1, 0x1.64593cbb66433p-1,
       0x1.3523d730e4cd8p-3, 0x1.5fc8e49e8d7d4p-2, 0x1.04711302ddd76p-1, 0x1.bb77fcd0ed444p-2,
       0x1.3136bfaa32e13p+0, 0x1.3e3aeaf416784p-1, -0x1.51e4df0252d52p+0, 0x1.8353802c31c8ap+0,
       -0x1.6909292f00c62p-4, -0x1.512d8856c55d4p-3, -0x1.324ddd008875bp-2, 0x1.882a55df50e39p-3}};
  const sim::ModelParams model;
  Disturbance d;
  d.encoder_noise = 1.0;
  d.rate_noise = 1.0;
  d.noise_seed = 42;
  SensorLayer layer(model, d);
  const Sensors zero;
  for (const auto& expected : kSeed42) {
    const Sensors& s = layer.Read(zero);
    EXPECT_EQ(s.q.pitch, expected[0]);
    EXPECT_EQ(s.q_dot.pitch, expected[1]);
    for (int i = 0; i < sim::kNumActuators; ++i) {
      EXPECT_EQ(s.q.joint[i], expected[2 + 4 * i]) << i;
      EXPECT_EQ(s.motor[i], expected[3 + 4 * i]) << i;
      EXPECT_EQ(s.q_dot.joint[i], expected[4 + 4 * i]) << i;
      EXPECT_EQ(s.motor_rate[i], expected[5 + 4 * i]) << i;
    }
  }
}

TEST(DisturbanceTest, DisturbedRobotPushesOnlyInItsWindow) {
  const sim::ModelParams model;
  sim::Simulation sim(model);
  sim.Reset(InitialRobotState(model, DefaultGaitLibrary().ForSpeed(0.4), 0));
  SimRobot inner(&sim);
  Disturbance d;
  d.push_time = 0.01;
  d.push_duration = 0.005;
  d.push_force = 7.0;
  DisturbedRobot robot(&inner, &sim, model, d);
  ASSERT_TRUE(robot.Init().ok());
  ASSERT_TRUE(robot.Enable().ok());
  Commands c;
  int on = 0;
  for (int k = 0; k < 60; ++k) {
    ASSERT_TRUE(robot.Write(c).ok());
    const double t = k * robot.period();
    const bool window = t >= 0.01 && t < 0.015;
    EXPECT_EQ(sim.external_force(), window ? 7.0 : 0.0) << t;
    on += window;
  }
  EXPECT_NEAR(on, 10, 1);  // 5 ms of 0.5 ms periods
  robot.Disable();
  EXPECT_EQ(sim.external_force(), 0.0);
}

}  // namespace
}  // namespace ramone::control
