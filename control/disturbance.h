#pragma once

#include <cstdint>

#include "control/rng.h"
#include "control/robot_interface.h"
#include "proto/scenario.pb.h"
#include "sim/model_params.h"
#include "sim/simulation.h"
#include "sim/state.h"

namespace ramone::control {

// The perturbed conditions of one episode (robust evaluation), from a pb::Scenario: a perturbed
// copy of the model (ModelForScenario) plus what happens during the episode (Disturbance).

// The model of a scenario: `base` with the main body mass and pitch inertia x
// main_body_mass_scale, ground stiffness and damping x their scales, friction and time step
// replaced, each only when the scenario sets it. Throws std::invalid_argument (naming the
// scenario field) for a field outside its row of the range table (proto/field_ranges.h) or a
// result sim::Validate refuses.
sim::ModelParams ModelForScenario(const sim::ModelParams& base, const pb::Scenario& scenario);

// Episode-level perturbations. The defaults change nothing.
struct Disturbance {
  double initial_speed_scale = 1.0;   // every rate of the initial state x this
  double initial_pitch_offset = 0.0;  // rad, added to the main body pitch with the legs' pose
                                      // (thigh angles in the world) kept
  double push_time = 0.0;             // s
  double push_duration = 0.0;         // s; 0 = no push
  double push_force = 0.0;            // N along x on the main body
  double encoder_noise = 0.0;         // rad, std on the angles the controller reads
  double rate_noise = 0.0;            // rad/s, std on their rates
  std::uint64_t noise_seed = 0;
  int sensor_delay_steps = 0;  // 0 or 1

  bool pushes() const { return push_duration > 0.0 && push_force != 0.0; }
  bool nominal_sensors() const {
    return encoder_noise == 0.0 && rate_noise == 0.0 && sensor_delay_steps == 0;
  }
};

// Throws std::invalid_argument naming the field for a value outside its row of the range table
// (proto/field_ranges.h: scales in (0, 10], |pitch offset| <= 0.5 rad, times and noise >= 0,
// |push force| <= 500 N, delay 0 or 1, ...).
Disturbance DisturbanceFromScenario(const pb::Scenario& scenario);

// The initial state with the disturbance's initial speed scale and pitch offset applied: rates
// (body, joints, motors) x scale; pitch + offset with both hip joint and motor angles - offset,
// so the thighs, shanks and feet stay where they were.
sim::RobotState PerturbInitialState(const sim::RobotState& state, const Disturbance& d);

// What the controller reads: the true sensors with white Gaussian noise on the main body pitch,
// the four joint and four motor angles (std encoder_noise) and their rates (std rate_noise),
// the foot centres recomputed from the noisy angles (forward kinematics from the true hip
// point), and with sensor_delay_steps = 1 the reading of the period before (the first reading
// stands in for the one before it). Deterministic from noise_seed: the deviates are
// control::SplitMixStream's (control/rng.h), not control::Rng's, drawn in the order pitch,
// pitch rate, then per actuator joint angle, motor angle, joint rate, motor rate. Everything
// else is passed through. Allocates nothing.
class SensorLayer {
 public:
  SensorLayer(const sim::ModelParams& model, const Disturbance& d);

  // The sensors the controller sees for this step's true sensors. With nominal sensors it
  // returns `truth` itself.
  const Sensors& Read(const Sensors& truth);

 private:
  const sim::ModelParams& model_;
  Disturbance d_;
  SplitMixStream noise_;
  bool has_previous_ = false;
  Sensors current_, previous_, out_;
};

// A robot whose measurements reach the controller through a SensorLayer, and (on the model)
// a push: for control periods starting in [push_time, push_time + push_duration) the
// simulation gets the push force on its main body (sim::Simulation::SetExternalForce), 0
// otherwise. Everything else is forwarded to `inner`. The layer on the sensor readings that a
// real robot's encoders and bus would add; the push needs the model (`sim` may be null when
// the disturbance has none).
class DisturbedRobot : public RobotInterface {
 public:
  DisturbedRobot(RobotInterface* inner, sim::Simulation* sim, const sim::ModelParams& model,
                 const Disturbance& d);

  Status Init() override { return inner_->Init(); }
  Status Enable() override;
  Status Read(Sensors* sensors) override;
  Status Write(const Commands& commands) override;
  Status Disable() override;
  double period() const override { return inner_->period(); }

 private:
  RobotInterface* inner_;
  sim::Simulation* sim_;
  Disturbance d_;
  SensorLayer layer_;
  long periods_ = 0;
  Sensors truth_;
};

}  // namespace ramone::control
