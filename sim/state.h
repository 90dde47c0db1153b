#pragma once

#include <array>
#include <cstdint>

namespace ramone::sim {

// Conventions used by every sim/ and control/ interface.
//
// Frame: x forward, y up, z out of the sagittal plane (towards the viewer); gravity is
// -y. Angles are rad, counter-clockwise about +z is positive.
//   pitch       main body angle; 0 = upright (COM straight above the hip axis),
//               positive = leaning backwards (top of the body moves to -x).
//   hip angle   thigh relative to the main body; 0 = thigh along the main body's down
//               axis, positive swings the foot forward (+x).
//   knee angle  shank relative to the thigh; 0 = straight, negative = bent (foot moves
//               behind the thigh's line), range -3 pi/4 ... -0.05.
// The main body position (x, y) is the hip axis (both hips share it). Rates are the time
// derivatives of the quantities above. A joint angle alpha and its motor angle phi are
// measured the same way (phi is the motor's output on the joint side of the gearbox).
//
// Indices: legs 0 and 1; per leg joints hip (0) and knee (1); the four actuators are
// ordered [leg0 hip, leg0 knee, leg1 hip, leg1 knee] = ActuatorIndex(leg, joint).
inline constexpr int kNumLegs = 2;
inline constexpr int kNumActuators = 4;
inline constexpr int kHip = 0;
inline constexpr int kKnee = 1;
inline constexpr int ActuatorIndex(int leg, int joint) { return 2 * leg + joint; }

using ActuatorArray = std::array<double, kNumActuators>;

struct Vec2 {
  double x = 0.0;
  double y = 0.0;
};

// Generalised configuration: main body hip-axis position and pitch plus joint angles.
struct Configuration {
  double x = 0.0;
  double y = 0.0;
  double pitch = 0.0;
  ActuatorArray joint{};  // alpha, rad
};

// The full mechanical state the robot can be placed in (Simulation::Reset).
struct RobotState {
  Configuration q;             // positions
  Configuration q_dot;         // rates (x, y in m/s, angles in rad/s)
  ActuatorArray motor{};       // phi, rad
  ActuatorArray motor_rate{};  // phi_dot, rad/s

  // q and q_dot as given, motors at joint angle + pre_deflection and at joint rates, so the
  // spring starts with torque k * pre_deflection.
  static RobotState WithMotorsAtJoints(const Configuration& q, const Configuration& q_dot,
                                       const ActuatorArray& pre_deflection = {});
};

// One foot and the ground. touching, point and penetration describe the pose after the last
// step (or Reset); force is what the ground exerted on the foot during that step (zero after
// Reset). The soft contact lets the sphere sink in by about force / ground_stiffness.
struct FootContact {
  bool touching = false;
  Vec2 point;                // contact point on the ground (valid when touching), m
  double penetration = 0.0;  // m, >= 0
  Vec2 force;                // contact force on the foot, N (valid when touching)
};

// Sensors after each step (what a controller may read). Everything is SI.
struct Sensors {
  double time = 0.0;                  // s since Reset
  Configuration q;                    // main body hip point, pitch, joint angles
  Configuration q_dot;                // their rates
  ActuatorArray motor{};              // phi
  ActuatorArray motor_rate{};         // phi_dot
  ActuatorArray spring_torque{};      // tau_s acting on each joint (positive increases alpha)
  ActuatorArray motor_torque{};       // u applied this step after the limits
  std::array<Vec2, kNumLegs> foot{};  // foot centres, m
  std::array<FootContact, kNumLegs> contact{};
  double electrical_power = 0.0;  // W, this step's total (may be negative)
};

// Bodies, for reporting which body touched the ground.
enum class Body : std::uint8_t { kNone, kMainBody, kThigh0, kShank0, kThigh1, kShank1 };
const char* BodyName(Body body);

// What a step reports. A fall or a non-finite state is reported, never thrown.
struct StepReport {
  // Something other than a foot touches the ground in the pose after the step (checked in the
  // order main body, thigh 0, shank 0, thigh 1, shank 1; illegal_body is the first found).
  bool illegal_contact = false;
  Body illegal_body = Body::kNone;
  // A state value became NaN/inf or left the sane range (|position| >= 1e3 m, |speed| >=
  // 1e3 m/s, |rate| >= 1e4 rad/s): the simulation diverged. Latched until Reset; further
  // steps do nothing and report it again.
  bool non_finite = false;
  bool torque_limited = false;  // at least one command was clipped by a motor limit
  bool ok() const { return !illegal_contact && !non_finite; }
};

}  // namespace ramone::sim
