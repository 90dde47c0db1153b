#pragma once

#include "control/drive_electrics.h"
#include "control/robot_interface.h"
#include "sim/simulation.h"

namespace ramone::control {

// The ODE model behind the robot interface. The caller places the robot (sim->Reset) before
// Enable; each Write holds the commands for `steps_per_period` physics steps (the control
// period is steps_per_period * time_step), and the next Read reports the state after them.
//
// Read fills everything from the model: angles, rates and contacts exactly as the simulation
// has them (foot centres from its bodies), currents I = u / k_t of the torques the motors
// actually applied after their limits, the bus voltage given, and the electrical power as the
// mean over the period of max(0, P_el) (the model's energy account; control/drive_electrics.h
// shows that currents give the same power), bus current = that / V. With one step per period
// RunEpisode on a SimRobot reproduces the model's own figures bit for bit.
//
// illegal_contact and non_finite are set when any step of the last period reported them
// (sim::StepReport); the period's remaining steps are then not simulated.
class SimRobot : public RobotInterface {
 public:
  // Throws std::invalid_argument for steps_per_period < 1 or a bus voltage <= 0.
  explicit SimRobot(sim::Simulation* sim, int steps_per_period = 1,
                    double bus_voltage = kNominalBusVoltage);

  Status Init() override;
  Status Enable() override;
  Status Read(Sensors* sensors) override;
  Status Write(const Commands& commands) override;
  Status Disable() override;
  double period() const override { return period_; }

  sim::Simulation* sim() { return sim_; }
  const sim::StepReport& last_report() const { return report_; }
  bool enabled() const { return enabled_; }

 private:
  sim::Simulation* sim_;
  int steps_per_period_;
  double period_;
  double bus_voltage_;
  bool initialised_ = false;
  bool enabled_ = false;
  double t0_ = 0.0;
  double power_ = 0.0;  // mean positive P_el over the last period
  sim::StepReport report_;
};

}  // namespace ramone::control
