#pragma once

#include <array>
#include <cstdint>
#include <string_view>

#include "sim/state.h"

namespace ramone::control {

// The robot as the controller and the episode see it, in the style of ros2_control's
// hardware interface (SystemInterface: on_init, on_activate, read, write, on_deactivate).
// Three implementations: the ODE model (control/sim_robot.h), a mock for tests
// (control/mock_robot.h) and the UDP link to a robot or its emulator (worker/robot/udp_robot.h).
// Whoever runs an episode cannot tell them apart.
//
// Life cycle: Init once (connect, check versions), then per trial Enable (motors on), a
// loop of Read and Write, and Disable (motors off). Every call returns a Status; a call out
// of this order returns kNotReady. Disable is always allowed and idempotent.
//
// Units are SI, angles and signs as in sim/state.h; arrays of four are ordered
// [leg0 hip, leg0 knee, leg1 hip, leg1 knee].

enum class StatusCode : std::uint8_t {
  kOk,
  kNotReady,  // called out of the life cycle's order (Read before Enable, ...)
  kTimeout,   // no fresh measurement in time (the communication watchdog)
  kLink,      // the link failed (socket error, version mismatch, the robot went away)
  kFault,     // the robot reports a fault or an emergency stop
  kRefused,   // a command was refused (non-finite, out of range)
};
std::string_view StatusCodeName(StatusCode code);

// A call's outcome. `message` is static text (no allocation on the control path).
struct Status {
  StatusCode code = StatusCode::kOk;
  const char* message = "";
  bool ok() const { return code == StatusCode::kOk; }
  static Status Ok() { return {}; }
};

// What RAMone measures, once per control period.
struct Sensors {
  double time = 0.0;           // s, the robot's clock at the measurement, 0 at Enable
  sim::Configuration q;        // planarizer: hip-axis travel x, height y, pitch; joint encoders
  sim::Configuration q_dot;    // their rates
  sim::ActuatorArray motor{};  // motor encoders phi (joint side of the gearbox), rad
  sim::ActuatorArray motor_rate{};  // rad/s
  sim::ActuatorArray current{};     // motor currents, A (control/drive_electrics.h)
  double bus_voltage = 0.0;         // V
  double bus_current = 0.0;         // A into the power stage over the last period, >= 0: the supply
                             // takes no power back (regenerated power goes to a brake resistor)
  std::array<bool, sim::kNumLegs> contact{};  // foot contact switches

  // Derived by the implementation from the measurements above.
  std::array<sim::Vec2, sim::kNumLegs> foot{};  // foot centres: forward kinematics of q (m)
  double electrical_power = 0.0;  // W, bus_voltage * bus_current, mean over the last period

  // Only a model knows these; a robot without a sensor for them reports false.
  bool illegal_contact = false;  // something other than a foot touches the ground
  bool non_finite = false;       // the state diverged (a model) or a value is not finite
};

// Motor commands for the next control period: torque on the joint side of the gearbox, N m
// (u > 0 drives phi counter-clockwise). A link that takes currents converts through the
// torque constant (control/drive_electrics.h).
struct Commands {
  sim::ActuatorArray torque{};
};

class RobotInterface {
 public:
  virtual ~RobotInterface() = default;
  // Once: connect and check the other side.
  virtual Status Init() = 0;
  // Per trial: motors on. The measurement clock starts at 0.
  virtual Status Enable() = 0;
  // The latest measurement.
  virtual Status Read(Sensors* sensors) = 0;
  // Commands held for the next control period (the model advances by one period here).
  virtual Status Write(const Commands& commands) = 0;
  // Motors off; always allowed, idempotent.
  virtual Status Disable() = 0;
  // The control period the implementation runs at, s.
  virtual double period() const = 0;
  // True when the robot's time runs by itself (a physical robot, its emulator): a late
  // control cycle then does not delay the robot, and an episode takes its times from the
  // readings. False for a model that advances exactly one period per Write.
  virtual bool free_running() const { return false; }
};

}  // namespace ramone::control
