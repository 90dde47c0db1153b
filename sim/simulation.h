#pragma once

#include <array>
#include <memory>

#include "sim/kinematics.h"
#include "sim/model_params.h"
#include "sim/state.h"

namespace ramone::sim {

// The simulated RAMone: the ODE world built once from an immutable ModelParams, plus the
// mutable state (bodies, motor sides, energy account, sensors) that Reset places and Step
// advances. One Simulation is reused for every episode; Step allocates nothing.
//
// Physics: five bodies (main body, two thighs, two shanks) in the sagittal plane. Nothing
// pushes them out of it (gravity along -y, ground normal along y, friction along x, joint torques
// about z, isotropic body inertias, so no gyroscopic torque), so instead of ODE Plane2D joints
// (three constraint rows per body that only resist drift) each body's z position and velocity are
// reset to 0, its quaternion to its z rotation and its angular velocity to (0, 0, w_z) after
// every step; out-of-plane deviation stays below 1e-6 (simulation_test). For the same reason hips
// and knees are ball joints (three rows; a hinge's two out-of-plane rotation rows would carry no
// force), with the joint limits of the params on a one-axis angular motor about z that adds a
// row only while a joint is at a stop (ODE's hinge limit law). Each shank ends in a sphere foot.
// The ground y = 0 is a soft contact (ERP/CFM from ground_stiffness/damping, sim/contacts.h)
// with Coulomb friction mu along x (one friction row per contact: there is nothing to resist
// along z). Only robot-ground pairs collide (leg-leg and leg-body are filtered). A series elastic
// actuator drives each joint (sim/actuator.h: linear at the hips, the nonlinear knee spring at
// both knees), its motor limited and accounted for electrically (sim/electrics.h). dWorldStep,
// step h = params.time_step.
//
// Friction: ODE's dContactApprox1 bounds each friction row by mu times the normal force, but its
// Dantzig LCP fixes that bound once, from the normal forces solved before any friction row is
// added; when friction then unloads a foot (a graze, a lifting foot) the final normal force is
// far below the bound (|Fx| of 14-76 N at Fy < 3 N were measured). Step therefore checks every
// contact after dWorldStep and, when |Fx| > mu Fy anywhere (beyond kFrictionTolerance), steps
// again from the saved state with fixed friction bounds mu Fy taken from the previous solve
// (never increasing), and as a last resort without friction on the contacts still violating
// the law. So |Fx| <= mu Fy holds for every contact after every step.
//
// Fixed base (params.fixed_base): the main body is welded to the world where Reset puts it.
//
// Threads: one Simulation per thread; construct and use it on the same thread.
// Allowed excess of |Fx| over mu Fy per contact: absolute N plus relative to mu Fy.
inline constexpr double kFrictionTolerance = 1e-6;

// How the world is assembled. Only for benchmarks: the default is the model.
struct SimOptions {
  // The step as it was before the constraint clean-up: a Plane2D joint on every body, hinges at
  // the joints (five rows each, limits on the hinges), three rows per contact (friction along z
  // too), friction left to dContactApprox1 alone (no check).
  bool legacy_constraints = false;
};

class Simulation {
 public:
  // Builds the world. Throws std::invalid_argument for bad params (sim::Validate).
  explicit Simulation(const ModelParams& params, const SimOptions& options = {});
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  const ModelParams& params() const { return params_; }

  // Places the robot: body poses and velocities from state.q / state.q_dot (forward
  // kinematics), motors at state.motor / motor_rate; time, energy and distance to zero.
  // Sensors are updated (contacts from the new pose). Throws std::invalid_argument when the
  // state is not finite or out of the sane range (StepReport::non_finite).
  void Reset(const RobotState& state);

  // One step of h = params.time_step: limits the motor torque commands u (order and signs of
  // sim/state.h: u > 0 drives phi, and through the spring alpha, counter-clockwise), applies
  // the spring torques to the joints, steps the world and the motor sides, updates the energy
  // account and the sensors. Never throws; a fall or non-finite state is reported.
  StepReport Step(const ActuatorArray& u);

  // A horizontal force (N, along +x) on the main body's COM, applied in every following Step
  // until changed; Reset sets it to 0. For pushes (robust evaluation).
  void SetExternalForce(double force_x) { external_force_x_ = force_x; }
  double external_force() const { return external_force_x_; }

  const Sensors& sensors() const { return sensors_; }
  double time() const { return sensors_.time; }
  // Positive electrical energy since Reset, J (E = integral max(0, P_el) dt).
  double energy() const;
  // Main body hip-axis horizontal displacement since Reset, x - x_0, m.
  double distance() const { return sensors_.q.x - x0_; }

  // The current generalised state (what Reset would need to reproduce it).
  RobotState state() const;

  // COM pose and velocity of each body (indices of sim/kinematics.h), from ODE.
  std::array<BodyState, kNumBodies> bodies() const;

  // Steps since Reset that were solved again to hold |Fx| <= mu Fy (see the class comment), and
  // those that needed the frictionless last resort.
  long friction_resolves() const;
  long friction_removed() const;

  // Mechanical energy, J: body kinetic + gravitational potential (zero at y = 0) + spring
  // potential (SpringPotential at the hips, KneeSpringPotential at the knees) + motor kinetic
  // (1/2 J phi_dot^2). For conservation tests.
  double MechanicalEnergy() const;

  // Largest out-of-plane deviation over all bodies: max of |z| (m), |v_z| (m/s) and the
  // roll and yaw angles (rad) of each body's rotation. For planarity tests.
  double MaxOutOfPlane() const;

 private:
  struct World;  // the ODE objects
  void UpdateSensors();
  // Adds the spring torques and this step's contact joints (bounds: null for dContactApprox1,
  // else a fixed friction force bound per contact), steps the world, reads the feedback.
  void SolveStep(const ActuatorArray& tau_s, const double* bounds);
  // Whether contact c's last solve has |Fx| > mu Fy beyond kFrictionTolerance.
  bool FrictionViolated(int c) const;

  const ModelParams params_;
  const SimOptions options_;
  std::unique_ptr<World> world_;
  Sensors sensors_;
  double x0_ = 0.0;
  double external_force_x_ = 0.0;
};

}  // namespace ramone::sim
