#pragma once

#include <string>

#include "proto/model.pb.h"

namespace ramone::sim {

// One series elastic actuator with its motor (all quantities on the joint side of the
// gearbox). Hip spring torque tau_s = k (phi - alpha) + b (phi_dot - alpha_dot); the knee's
// spring is nonlinear (KneeSpring, sim/actuator.h) with k and b its large-deflection values;
// motor J phi_ddot = u - tau_s. Stall torque tau_0 = motor_power / no_load_speed.
//
// Motor bounds as in the source model (nilssmit/MUSCOD_models RAMone/SRC/AB_Dynamics.cpp,
// Constraints): |u| <= c_lim P / omega_0 and |phi_dot| <= omega_0 (1 - c_lim). With the
// defaults: 16.77 N m and 7.29 rad/s at the hip, 18.76 N m and 6.51 rad/s at the knee.
struct ActuatorParams {
  double spring_stiffness;  // k, N m/rad (knee: k2, beyond the small deflection)
  double spring_damping;    // b, N m s/rad (knee: b2)
  double motor_inertia;     // J, kg m^2
  double no_load_speed;     // omega_0, rad/s
  double motor_power;       // P, W
  double c_lim;             // bound fraction, (0, 1)

  double stall_torque() const { return motor_power / no_load_speed; }
  double torque_limit() const { return c_lim * motor_power / no_load_speed; }  // N m
  double speed_limit() const { return no_load_speed * (1.0 - c_lim); }         // rad/s
};

// The knee's series spring (source: AB_Dynamics::ComputeJointForces, series-elastic branch).
// Deflection d = alpha - phi (joint minus motor):
//   tau_s = k1 (phi - alpha) + (k1 - k2) softplus_sigma(d - small_deflection) + b (phi_dot -
//   alpha_dot), b switching from b1 (d < small_deflection and d decreasing) to b2.
// k2 and b2 are the knee's ActuatorParams spring_stiffness and spring_damping. sigma: the source
// leaves it free (its walking DAT files use 0.05); 0.01 rad is this model's choice, so that the
// spring is relaxed at d = 0 (0.003 N m) and the stiffness change sits within +-0.05 rad of
// small_deflection.
struct KneeSpring {
  double stiffness_small = 80.0;   // k1, N m/rad
  double damping_small = 10.0;     // b1, N m s/rad
  double small_deflection = 0.05;  // beta_small, rad
  double sigma = 0.01;             // rad (rad/s for the rate switch)
};

// RAMone's parameters. Defaults are DESIGN.md's tables (Smit-Anseeuw's optimisation
// model of the robot, nilssmit/MUSCOD_models RAMone/SRC/AB_Constraints.cpp); the ground
// and step values are this project's choices (docs/model.md). SI units; inertias are about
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

  ActuatorParams hip{70.0, 7.0, 0.3025, 7.84, 1860.0, 0.0707};
  ActuatorParams knee{36.0, 1.0, 0.378, 7.01, 1860.0, 0.0707};
  KneeSpring knee_spring;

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

// Throws std::invalid_argument (wire::RangeError) naming the first bad field: every field
// against its row of the one range table (proto/field_ranges.h; the time step within the range
// where tests/sim's physics checks hold), then the cross-field rules (hip_min < hip_max,
// knee_min < knee_max, foot_radius < shank_length; wire::CheckModel).
void Validate(const ModelParams& params);

// Defaults overridden by every field set in `proto`; validated. Throws
// std::invalid_argument naming the field.
ModelParams FromProto(const pb::ModelParams& proto);

// Every field set, for dumping the resolved config next to a run's results.
pb::ModelParams ToProto(const ModelParams& params);

// Reads a pb::ModelParams textproto file (wire::ReadInputFile: a regular file of bounded
// size). Throws std::invalid_argument naming the file when it cannot be read, is not a regular
// file, is too big, does not parse (with line and column) or sets no field, and naming the
// field for a bad value.
ModelParams LoadModelParams(const std::string& path);
// The same file's fields as set in it (unvalidated; the same read, parse and empty checks), for
// a caller that merges them over another model before FromProto.
pb::ModelParams ReadModelParamsFile(const std::string& path);

}  // namespace ramone::sim
