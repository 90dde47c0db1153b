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
// Physics: five bodies (main body, two thighs, two shanks) each held in the sagittal plane
// by an ODE Plane2D joint (after every step each body's quaternion is reset to its z
// rotation and its angular velocity to (0, 0, w_z)); hips and knees are hinges about z with
// the joint limits of the params; each shank ends in a sphere foot. The ground y = 0 is a
// soft contact (ERP/CFM from ground_stiffness/damping, sim/contacts.h) with Coulomb
// friction mu along x. Only robot-ground pairs collide (leg-leg and leg-body are filtered).
// A series elastic actuator drives each joint (sim/actuator.h), its motor limited and
// accounted for electrically (sim/electrics.h). dWorldStep, step h = params.time_step.
//
// Fixed base (params.fixed_base): the main body is welded to the world where Reset puts it.
//
// Threads: one Simulation per thread; construct and use it on the same thread.
class Simulation {
 public:
  // Builds the world. Throws std::invalid_argument for bad params (sim::Validate).
  explicit Simulation(const ModelParams& params);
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

  // Mechanical energy, J: body kinetic + gravitational potential (zero at y = 0) + spring
  // potential + motor kinetic (1/2 J phi_dot^2). For conservation tests.
  double MechanicalEnergy() const;

  // Largest out-of-plane deviation over all bodies: max of |z| (m), |v_z| (m/s) and the
  // roll and yaw angles (rad) of each body's rotation. For planarity tests.
  double MaxOutOfPlane() const;

 private:
  struct World;  // the ODE objects
  void UpdateSensors();

  const ModelParams params_;
  std::unique_ptr<World> world_;
  Sensors sensors_;
  double x0_ = 0.0;
  double external_force_x_ = 0.0;
};

}  // namespace ramone::sim
