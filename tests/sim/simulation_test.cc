#include "sim/simulation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "proto/field_ranges.h"
#include "sim/kinematics.h"
#include "sim/standing.h"

// Counts heap allocations made by anything in the process (ODE included): malloc and friends
// forward to glibc's and count while counting is on.
extern "C" void* __libc_malloc(size_t size);
extern "C" void* __libc_calloc(size_t n, size_t size);
extern "C" void* __libc_realloc(void* ptr, size_t size);
namespace {
bool counting = false;
long allocations = 0;
}  // namespace
extern "C" void* malloc(size_t size) {
  if (counting) ++allocations;
  return __libc_malloc(size);
}
extern "C" void* calloc(size_t n, size_t size) {
  if (counting) ++allocations;
  return __libc_calloc(n, size);
}
extern "C" void* realloc(void* ptr, size_t size) {
  if (counting) ++allocations;
  return __libc_realloc(ptr, size);
}

namespace ramone::sim {
namespace {

ModelParams InTheAir() {
  ModelParams p;
  p.fixed_base = true;
  p.ground_contact = false;
  return p;
}

Configuration BentPose(double y) {
  Configuration q;
  q.y = y;
  q.joint = {0.5, -0.9, -0.4, -0.6};
  return q;
}

TEST(SimulationTest, ResetPlacesTheRobotWhereAsked) {
  const ModelParams p = InTheAir();
  Simulation sim(p);
  Configuration q{0.2, 0.9, 0.1, {0.3, -0.5, -0.2, -1.0}};
  Configuration qd{0.3, -0.1, 0.2, {1.0, -0.5, 0.4, 0.8}};
  sim.Reset(RobotState::WithMotorsAtJoints(q, qd, {0.01, 0.0, 0.0, -0.02}));
  const Sensors& s = sim.sensors();
  EXPECT_NEAR(s.q.x, 0.2, 1e-12);
  EXPECT_NEAR(s.q.y, 0.9, 1e-12);
  EXPECT_NEAR(s.q.pitch, 0.1, 1e-12);
  EXPECT_NEAR(s.q_dot.x, 0.3, 1e-12);
  EXPECT_NEAR(s.q_dot.pitch, 0.2, 1e-12);
  for (int i = 0; i < kNumActuators; ++i) {
    EXPECT_NEAR(s.q.joint[i], q.joint[i], 1e-12) << i;
    EXPECT_NEAR(s.q_dot.joint[i], qd.joint[i], 1e-12) << i;
    EXPECT_NEAR(s.motor_rate[i], qd.joint[i], 1e-12) << i;
  }
  EXPECT_NEAR(s.motor[0], 0.31, 1e-12);
  EXPECT_NEAR(s.motor[3], -1.02, 1e-12);
  const auto feet = FootCentres(p, q);
  for (int leg = 0; leg < kNumLegs; ++leg) {
    EXPECT_NEAR(s.foot[leg].x, feet[leg].x, 1e-12);
    EXPECT_NEAR(s.foot[leg].y, feet[leg].y, 1e-12);
  }
  EXPECT_EQ(sim.time(), 0.0);
  EXPECT_EQ(sim.energy(), 0.0);
  EXPECT_EQ(sim.distance(), 0.0);
}

TEST(SimulationTest, ResetRejectsNonFiniteState) {
  Simulation sim(InTheAir());
  Configuration q;
  q.pitch = std::nan("");
  EXPECT_THROW(sim.Reset(RobotState::WithMotorsAtJoints(q, Configuration{})),
               std::invalid_argument);
}

TEST(SimulationTest, PositiveTorqueTurnsTheJointCounterClockwise) {
  Simulation sim(InTheAir());
  sim.Reset(RobotState::WithMotorsAtJoints(BentPose(1.0), Configuration{}));
  const Configuration start = sim.sensors().q;
  const double foot_x = sim.sensors().foot[0].x;
  for (int k = 0; k < 400; ++k) sim.Step({5.0, -3.0, 0.0, 0.0});
  const Sensors& s = sim.sensors();
  EXPECT_GT(s.motor[0], start.joint[0] + 0.05);
  EXPECT_GT(s.q.joint[0], start.joint[0] + 0.05);  // hip flexes: the foot swings forward
  EXPECT_LT(s.q.joint[1], start.joint[1] - 0.05);  // knee bends further
  EXPECT_GT(s.foot[0].x, foot_x);
  // The fixed base does not move.
  EXPECT_NEAR(s.q.x, 0.0, 1e-6);
  EXPECT_NEAR(s.q.y, 1.0, 1e-6);
  EXPECT_NEAR(s.q.pitch, 0.0, 1e-6);
}

ModelParams Undamped(double h) {
  ModelParams p = InTheAir();
  p.joint_limits = false;
  p.hip.spring_damping = 0.0;
  p.knee.spring_damping = 0.0;
  p.knee_spring.damping_small = 0.0;
  p.time_step = h;
  return p;
}

// Largest |E(t) - E(0)| over `duration` of free swinging, as a fraction of the energy released
// (E(0) minus the energy of the legs hanging straight at rest). Checks that no joint came near
// the limits the real robot has, so the run is physically meaningful.
double RelativeEnergyError(const ModelParams& p, const Configuration& q,
                           const ActuatorArray& pre_deflection, double duration) {
  Simulation sim(p);
  Configuration hanging;
  hanging.y = q.y;
  sim.Reset(RobotState::WithMotorsAtJoints(hanging, Configuration{}));
  const double e_ref = sim.MechanicalEnergy();
  sim.Reset(RobotState::WithMotorsAtJoints(q, Configuration{}, pre_deflection));
  const double e0 = sim.MechanicalEnergy();
  EXPECT_GT(e0 - e_ref, 0.3);
  double error = 0.0;
  double knee_max = -10.0;
  double knee_min = 10.0;
  double hip_abs_max = 0.0;
  double swing = 0.0;
  const ModelParams limits;
  const int steps = static_cast<int>(std::lround(duration / p.time_step));
  for (int k = 0; k < steps; ++k) {
    EXPECT_TRUE(sim.Step({}).ok());
    error = std::max(error, std::abs(sim.MechanicalEnergy() - e0));
    const Sensors& s = sim.sensors();
    for (int leg = 0; leg < kNumLegs; ++leg) {
      knee_max = std::max(knee_max, s.q.joint[ActuatorIndex(leg, kKnee)]);
      knee_min = std::min(knee_min, s.q.joint[ActuatorIndex(leg, kKnee)]);
      hip_abs_max = std::max(hip_abs_max, std::abs(s.q.joint[ActuatorIndex(leg, kHip)]));
    }
    swing = std::max(swing, std::abs(s.q.joint[0] - q.joint[0]));
  }
  EXPECT_LT(knee_max, limits.knee_max - 0.01);
  EXPECT_GT(knee_min, limits.knee_min + 0.01);
  EXPECT_LT(hip_abs_max, limits.hip_max - 0.01);
  EXPECT_GT(swing, 0.1);         // the legs really swung
  EXPECT_EQ(sim.energy(), 0.0);  // no motor torque, no electrical energy
  return error / (e0 - e_ref);
}

TEST(SimulationTest, UndampedPassiveRobotInTheAirConservesEnergy) {
  // Held by its main body, legs released from a bent pose with relaxed springs, no torque.
  Configuration q;
  q.y = 1.0;
  q.joint = {0.5, -1.2, -0.4, -1.4};
  const double error = RelativeEnergyError(Undamped(0.0005), q, {}, 2.0);
  EXPECT_LT(error, 0.005);
}

TEST(SimulationTest, EnergyErrorOfPreloadedSpringsIsFirstOrderInTheStep) {
  // Pre-deflected springs ring at 40-80 rad/s; semi-implicit Euler keeps their energy within a
  // band of order h omega that halves with the step (no secular drift, no hidden loss).
  Configuration q;
  q.y = 1.0;
  q.joint = {0.5, -1.2, -0.4, -1.4};
  const ActuatorArray pre = {0.15, -0.1, -0.1, 0.1};
  const double e1 = RelativeEnergyError(Undamped(0.0005), q, pre, 2.0);
  const double e2 = RelativeEnergyError(Undamped(0.00025), q, pre, 2.0);
  EXPECT_LT(e1, 0.03);
  EXPECT_GT(e1 / e2, 1.6);
  EXPECT_LT(e1 / e2, 2.5);
}

TEST(SimulationTest, EnergyChecksHoldAtBothEndsOfTheTimeStepRange) {
  // The model's time_step row in the range table (proto/field_ranges.cc) is where these checks
  // hold: free swinging conserves energy and preloaded springs stay within their band at its
  // smallest and its largest step; a step past either end is refused.
  const wire::FieldRange& row = wire::RangeOf("ramone.pb.ModelParams.time_step");
  Configuration q;
  q.y = 1.0;
  q.joint = {0.5, -1.2, -0.4, -1.4};
  const ActuatorArray pre = {0.15, -0.1, -0.1, 0.1};
  for (double h : {row.lo, row.hi}) {
    EXPECT_LT(RelativeEnergyError(Undamped(h), q, {}, 2.0), 0.005) << h;
    EXPECT_LT(RelativeEnergyError(Undamped(h), q, pre, 2.0), 0.03) << h;
  }
  EXPECT_THROW(Simulation{Undamped(row.hi * 1.01)}, std::invalid_argument);
  EXPECT_THROW(Simulation{Undamped(row.lo * 0.99)}, std::invalid_argument);
}

TEST(SimulationTest, SeaOnALockedJointRingsAtTwoPiSqrtJOverK) {
  // Hip 0 locked by a +-1 mrad joint range, no gravity, no spring damping: the motor side
  // oscillates against the spring alone.
  ModelParams p = InTheAir();
  p.gravity = 0.0;
  p.hip_min = -0.001;
  p.hip_max = 0.001;
  p.hip.spring_damping = 0.0;
  Simulation sim(p);
  Configuration q;
  q.y = 1.0;
  q.joint = {0.0, -0.5, 0.0, -0.5};
  sim.Reset(RobotState::WithMotorsAtJoints(q, Configuration{}, {0.1, 0.0, 0.0, 0.0}));
  double first = -1.0;
  double last = -1.0;
  int crossings = 0;
  double joint_max = 0.0;
  for (int k = 0; k < 20000 && crossings < 11; ++k) {
    const double before = sim.sensors().motor[0];
    ASSERT_TRUE(sim.Step({}).ok());
    const double after = sim.sensors().motor[0];
    joint_max = std::max(joint_max, std::abs(sim.sensors().q.joint[0]));
    if (before > 0.0 && after <= 0.0) {
      const double t = (k + before / (before - after)) * p.time_step;
      if (first < 0.0) first = t;
      last = t;
      ++crossings;
    }
  }
  ASSERT_EQ(crossings, 11);
  const double period = (last - first) / 10.0;
  const double expected = 2.0 * M_PI * std::sqrt(p.hip.motor_inertia / p.hip.spring_stiffness);
  EXPECT_NEAR(period / expected, 1.0, 0.01);
  EXPECT_LT(joint_max, 0.003);  // the joint really stayed (nearly) fixed
}

TEST(SimulationTest, JointLimitsStopTheJointsAtTheirRange) {
  // The model's stops (angular motors beside ball joints) hold each joint where the hinges' own
  // stops of the legacy configuration hold it; without limits the same torques go past the range.
  const ModelParams p = InTheAir();
  ModelParams free = p;
  free.joint_limits = false;
  Simulation sim(p);
  Simulation hinged(p, SimOptions{.legacy_constraints = true});
  Simulation unlimited(free);
  for (double sign : {1.0, -1.0}) {
    auto end_of = [&](int i) {
      return i % 2 == kHip ? (sign > 0 ? p.hip_max : p.hip_min)
                           : (sign > 0 ? p.knee_max : p.knee_min);
    };
    ActuatorArray farthest_past{-10.0, -10.0, -10.0, -10.0};  // unlimited, before any wrap
    for (Simulation* s : {&sim, &hinged, &unlimited}) {
      s->Reset(RobotState::WithMotorsAtJoints(BentPose(1.0), Configuration{}));
      // Full torque on every motor for 1.5 s drives each joint into one end of its range.
      for (int k = 0; k < 3000; ++k) {
        s->Step({20.0 * sign, 20.0 * sign, 20.0 * sign, 20.0 * sign});
        if (s != &unlimited) continue;
        for (int i = 0; i < kNumActuators; ++i) {
          const double past = sign * (s->sensors().q.joint[i] - end_of(i));
          if (past < 1.0) farthest_past[i] = std::max(farthest_past[i], past);
        }
      }
    }
    const Sensors& s = sim.sensors();
    for (int leg = 0; leg < kNumLegs; ++leg) {
      for (int joint : {kHip, kKnee}) {
        const int i = ActuatorIndex(leg, joint);
        const double end = end_of(i);
        EXPECT_NEAR(s.q.joint[i], end, 0.03) << leg << " " << joint;
        EXPECT_NEAR(s.q.joint[i], hinged.sensors().q.joint[i], 1e-3) << leg << " " << joint;
        EXPECT_GT(farthest_past[i], 0.1) << leg << " " << joint;
      }
    }
  }
}

// Standing robot swaying fore and aft by moving its knees in anti-phase.
struct Sway {
  static constexpr double kSpread = 0.2;
  static constexpr double kKnee = -0.6;
  static constexpr double kAmplitude = 0.2;
  static constexpr double kFrequency = 0.5;
  ActuatorArray ref{};
  ActuatorArray At(double t) const {
    ActuatorArray r = ref;
    const double d = kAmplitude * std::sin(2.0 * M_PI * kFrequency * t);
    r[ActuatorIndex(0, kKnee)] += d;
    r[ActuatorIndex(1, kKnee)] -= d;
    return r;
  }
};

TEST(SimulationTest, RollingFootDoesNotSlip) {
  // Standing robot; motor references from inverse kinematics move the hip 3 cm fore and aft
  // over the planted feet (0.25 Hz), so both shanks turn and both feet roll.
  const ModelParams p;
  Simulation sim(p);
  const Configuration q = StandingPose(p, 0.3, -0.8);
  sim.Reset(RobotState::WithMotorsAtJoints(q, Configuration{}));
  const auto feet = FootCentres(p, q);
  const HoldGains gains{300.0, 8.0};
  auto reference = [&](double hip_shift) {
    Configuration hip = q;
    hip.x += hip_shift;
    ActuatorArray ref{};
    for (int leg = 0; leg < kNumLegs; ++leg) {
      EXPECT_TRUE(LegAnglesForFoot(p, hip, feet[leg], &ref[ActuatorIndex(leg, kHip)],
                                   &ref[ActuatorIndex(leg, kKnee)]));
    }
    return ref;
  };
  const ActuatorArray still = reference(0.0);
  for (int k = 0; k < 1000; ++k)
    ASSERT_TRUE(sim.Step(HoldTorque(sim.sensors(), still, gains)).ok());
  std::array<double, kNumLegs> x0{};
  std::array<double, kNumLegs> theta0{};
  for (int leg = 0; leg < kNumLegs; ++leg) {
    ASSERT_TRUE(sim.sensors().contact[leg].touching);
    x0[leg] = sim.sensors().contact[leg].point.x;
    theta0[leg] = sim.bodies()[ShankIndex(leg)].angle;
  }
  std::array<double, kNumLegs> max_roll{};
  std::array<double, kNumLegs> max_error{};
  for (int k = 0; k < 8000; ++k) {
    const double t = k * p.time_step;
    const double shift = 0.03 * std::sin(2.0 * M_PI * 0.25 * t);
    ASSERT_TRUE(sim.Step(HoldTorque(sim.sensors(), reference(shift), gains)).ok());
    for (int leg = 0; leg < kNumLegs; ++leg) {
      ASSERT_TRUE(sim.sensors().contact[leg].touching) << "leg " << leg << " at " << t;
      const double rolled = -p.foot_radius * (sim.bodies()[ShankIndex(leg)].angle - theta0[leg]);
      const double advanced = sim.sensors().contact[leg].point.x - x0[leg];
      max_roll[leg] = std::max(max_roll[leg], std::abs(rolled));
      max_error[leg] = std::max(max_error[leg], std::abs(advanced - rolled));
    }
  }
  for (int leg = 0; leg < kNumLegs; ++leg) {
    EXPECT_GT(max_roll[leg], 0.001) << "leg " << leg << " hardly rolled";
    EXPECT_LT(max_error[leg], 0.02 * max_roll[leg])
        << "leg " << leg << ": slip " << max_error[leg] << " m of " << max_roll[leg] << " m";
  }
}

// Drop, sway, then the motors go limp and the robot collapses: 5 s of motion with impacts.
std::vector<RobotState> RunMotion(Simulation* sim, double* out_of_plane) {
  const ModelParams& p = sim->params();
  Configuration q = StandingPose(p, Sway::kSpread, Sway::kKnee);
  q.y += 0.03;
  Configuration qd;
  qd.pitch = 0.3;
  sim->Reset(RobotState::WithMotorsAtJoints(q, qd));
  Sway sway;
  sway.ref = q.joint;
  std::vector<RobotState> samples;
  *out_of_plane = 0.0;
  for (int k = 0; k < 10000; ++k) {
    const double t = k * p.time_step;
    const ActuatorArray u =
        t < 3.0 ? HoldTorque(sim->sensors(), sway.At(t), HoldGains{200.0, 8.0}) : ActuatorArray{};
    const StepReport r = sim->Step(u);
    EXPECT_FALSE(r.non_finite) << "at " << t;
    *out_of_plane = std::max(*out_of_plane, sim->MaxOutOfPlane());
    if (k % 500 == 0) samples.push_back(sim->state());
  }
  samples.push_back(sim->state());
  return samples;
}

TEST(SimulationTest, MotionStaysInThePlane) {
  Simulation sim(ModelParams{});
  double out_of_plane = 0.0;
  const auto samples = RunMotion(&sim, &out_of_plane);
  EXPECT_LT(out_of_plane, 1e-6);
  // It really moved: the robot ends up far from its start.
  EXPECT_LT(samples.back().q.y, samples.front().q.y - 0.1);
}

// The same motion as RunMotion, without recording: returns the number of heap allocations made
// by Reset and the steps when `count` is set.
long CountAllocations(Simulation* sim, bool count) {
  const ModelParams& p = sim->params();
  Configuration q = StandingPose(p, Sway::kSpread, Sway::kKnee);
  q.y += 0.03;
  Configuration qd;
  qd.pitch = 0.3;
  const RobotState start = RobotState::WithMotorsAtJoints(q, qd);
  Sway sway;
  sway.ref = q.joint;
  allocations = 0;
  counting = count;
  sim->Reset(start);
  for (int k = 0; k < 10000; ++k) {
    const double t = k * p.time_step;
    const ActuatorArray u =
        t < 3.0 ? HoldTorque(sim->sensors(), sway.At(t), HoldGains{200.0, 8.0}) : ActuatorArray{};
    sim->Step(u);
  }
  counting = false;
  return allocations;
}

TEST(SimulationTest, ReusedSimulationDoesNotAllocate) {
  Simulation sim(ModelParams{});
  CountAllocations(&sim, false);  // the first episode may grow ODE's arenas
  EXPECT_EQ(CountAllocations(&sim, true), 0);
  // The counter works: a vector allocates.
  counting = true;
  allocations = 0;
  std::vector<double> v(100);
  counting = false;
  EXPECT_GE(allocations, 1);
  EXPECT_EQ(v.size(), 100u);
}

TEST(SimulationTest, EpisodesAreReproducibleAcrossResetsAndInstances) {
  Simulation a(ModelParams{});
  Simulation b(ModelParams{});
  double unused = 0.0;
  const auto first = RunMotion(&a, &unused);
  const auto again = RunMotion(&a, &unused);  // same instance, after Reset
  const auto other = RunMotion(&b, &unused);  // fresh instance
  ASSERT_EQ(first.size(), again.size());
  ASSERT_EQ(first.size(), other.size());
  for (size_t i = 0; i < first.size(); ++i) {
    for (const auto* run : {&again, &other}) {
      const RobotState& s = (*run)[i];
      EXPECT_EQ(s.q.x, first[i].q.x) << i;
      EXPECT_EQ(s.q.y, first[i].q.y) << i;
      EXPECT_EQ(s.q.pitch, first[i].q.pitch) << i;
      EXPECT_EQ(s.q.joint, first[i].q.joint) << i;
      EXPECT_EQ(s.motor, first[i].motor) << i;
    }
  }
}

TEST(SimulationTest, EnergyAccountIntegratesPositiveElectricalPower) {
  Simulation sim(InTheAir());
  sim.Reset(RobotState::WithMotorsAtJoints(BentPose(1.0), Configuration{}));
  double expected = 0.0;
  for (int k = 0; k < 2000; ++k) {
    const double t = k * sim.params().time_step;
    const double u = 6.0 * std::sin(2.0 * M_PI * 2.0 * t);
    sim.Step({u, -u, 0.5 * u, 0.0});
    expected += std::max(0.0, sim.sensors().electrical_power) * sim.params().time_step;
    // Motoring a joint and copper losses draw power; the account never decreases.
  }
  EXPECT_GT(sim.energy(), 0.0);
  EXPECT_NEAR(sim.energy(), expected, 1e-9 * expected);
}

TEST(SimulationTest, TorqueCommandsAreLimited) {
  Simulation sim(InTheAir());
  sim.Reset(RobotState::WithMotorsAtJoints(BentPose(1.0), Configuration{}));
  const StepReport r = sim.Step({100.0, -100.0, 5.0, std::nan("")});
  EXPECT_TRUE(r.torque_limited);
  EXPECT_TRUE(r.ok());
  const Sensors& s = sim.sensors();
  EXPECT_DOUBLE_EQ(s.motor_torque[0], sim.params().hip.torque_limit());
  EXPECT_DOUBLE_EQ(s.motor_torque[1], -sim.params().knee.torque_limit());
  EXPECT_NEAR(s.motor_torque[0], 16.77, 0.005);
  EXPECT_NEAR(s.motor_torque[1], -18.76, 0.005);
  EXPECT_DOUBLE_EQ(s.motor_torque[2], 5.0);
  EXPECT_DOUBLE_EQ(s.motor_torque[3], 0.0);  // a non-finite command applies no torque
}

TEST(SimulationTest, DivergingStateIsReportedNotThrown) {
  // A stiff spring on a light motor: the motor side's explicit integration is unstable
  // (omega h = 16 > 2) and blows up within a few steps.
  ModelParams p = InTheAir();
  p.hip.spring_stiffness = 1e5;
  p.hip.motor_inertia = 1e-4;
  Simulation sim(p);
  const Configuration q = BentPose(1.0);
  sim.Reset(RobotState::WithMotorsAtJoints(q, Configuration{}, {0.01, 0.0, 0.0, 0.0}));
  StepReport r;
  int steps = 0;
  for (; steps < 100 && !r.non_finite; ++steps) r = sim.Step({});
  EXPECT_TRUE(r.non_finite);
  EXPECT_LT(steps, 20);
  EXPECT_FALSE(r.ok());
  // Further steps keep reporting it; a Reset brings the robot back.
  EXPECT_TRUE(sim.Step({}).non_finite);
  sim.Reset(RobotState::WithMotorsAtJoints(q, Configuration{}));
  EXPECT_TRUE(sim.Step({}).ok());
}

TEST(SimulationTest, ResetRejectsAnAbsurdState) {
  Simulation sim(InTheAir());
  Configuration qd;
  qd.x = 1e6;
  EXPECT_THROW(sim.Reset(RobotState::WithMotorsAtJoints(BentPose(1.0), qd)), std::invalid_argument);
}

TEST(SimulationTest, DistanceIsHipTravelSinceReset) {
  ModelParams p = InTheAir();
  p.fixed_base = false;
  p.gravity = 0.0;
  Simulation sim(p);
  Configuration q = BentPose(1.0);
  q.x = 0.5;
  Configuration qd;
  qd.x = 0.4;
  sim.Reset(RobotState::WithMotorsAtJoints(q, qd));
  for (int k = 0; k < 2000; ++k) sim.Step({});
  EXPECT_NEAR(sim.distance(), 0.4 * 1.0, 1e-3);
}

}  // namespace
}  // namespace ramone::sim
