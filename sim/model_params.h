#pragma once

#include <string>

#include "proto/ramone.pb.h"

namespace ramone::sim {

// One series elastic actuator with its motor (all quantities on the joint side of the
// gearbox). Spring torque tau_s = k (phi - alpha) + b (phi_dot - alpha_dot); motor
// J phi_ddot = u - tau_s. Stall torque tau_0 = motor_power / no_load_speed.
struct ActuatorParams {
  double spring_stiffness;  // k, N m/rad
  double spring_damping;    // b, N m s/rad
  double motor_inertia;     // J, kg m^2
  double no_load_speed;     // omega_0, rad/s
  double motor_power;       // P, W
  double torque_limit;      // |u| <= this, N m

  double stall_torque() const { return motor_power / no_load_speed; }
};

// RAMone's parameters. Defaults are DESIGN.md's tables (Smit-Anseeuw's optimisation
// model of the robot, nilssmit/MUSCOD_models RAMone/SRC/AB_Constraints.cpp); the ground
// and step values are this project's choices (README). SI units; inertias are about
// each body's COM and the pitch (z) axis.
struct ModelParams {
  double main_body_mass = 6.54;
  double main_body_inertia = 0.04;
  double main_body_com_above_hip = 0.1377;
  double thigh_length = 0.200;
  double thigh_mass = 1.56;
  double thigh_inertia = 0.0085;
  double thigh_com_below_hip = 0.016;
  double shank_length = 0.2385;  // knee axis to foot centre
  double shank_mass = 0.42;
  double shank_inertia = 0.0035;
  double shank_com_below_knee = 0.080;
  double foot_radius = 0.0282;

  double hip_min = -1.5707963267948966;  // -pi/2
  double hip_max = 1.5707963267948966;   // +pi/2
  double knee_min = -2.356194490192345;  // -3 pi/4
  double knee_max = -0.05;

  ActuatorParams hip{70.0, 7.0, 0.3025, 7.84, 1860.0, 20.0};
  ActuatorParams knee{36.0, 1.0, 0.378, 7.01, 1860.0, 20.0};

  double gravity = 9.81;            // m/s^2 along -y
  double time_step = 0.0005;        // s
  double ground_stiffness = 1.0e5;  // N/m
  double ground_damping = 1.0e3;    // N s/m
  double friction = 1.0;            // mu along x

  bool joint_limits = true;
  bool ground_contact = true;
  bool fixed_base = false;  // main body welded to the world where Reset places it

  double total_mass() const { return main_body_mass + 2.0 * (thigh_mass + shank_mass); }
};

// Throws std::invalid_argument naming the first bad field (non-positive mass, length,
// inertia, stiffness, step; empty joint range; negative damping or friction; ...).
void Validate(const ModelParams& params);

// Defaults overridden by every field set in `proto`; validated. Throws
// std::invalid_argument naming the field.
ModelParams FromProto(const pb::ModelParams& proto);

// Every field set, for dumping the resolved config next to a run's results.
pb::ModelParams ToProto(const ModelParams& params);

// Reads a pb::ModelParams textproto file. Throws std::runtime_error when the file cannot
// be read or parsed (message names the file and the parse error), std::invalid_argument
// for a bad value.
ModelParams LoadModelParams(const std::string& path);

}  // namespace ramone::sim
