#include "sim/standing.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "sim/kinematics.h"

namespace ramone::sim {

Configuration StandingPose(const ModelParams& p, double foot_spread, double knee) {
  // Hip-to-foot "virtual leg": length l, angle gamma from the thigh's line at hip angle 0.
  const double lx = p.shank_length * std::sin(knee);
  const double ly = p.thigh_length + p.shank_length * std::cos(knee);
  const double l = std::hypot(lx, ly);
  const double gamma = std::atan2(lx, ly);
  if (!(foot_spread >= 0.0 && foot_spread < 2.0 * l)) {
    throw std::invalid_argument("standing pose: foot_spread " + std::to_string(foot_spread) +
                                " m out of reach");
  }
  // Mirror-image virtual legs at +-beta put both feet at the same height.
  const double beta = std::asin(0.5 * foot_spread / l);
  Configuration q;
  q.joint[ActuatorIndex(0, kHip)] = beta - gamma;
  q.joint[ActuatorIndex(0, kKnee)] = knee;
  q.joint[ActuatorIndex(1, kHip)] = -beta - gamma;
  q.joint[ActuatorIndex(1, kKnee)] = knee;
  q.y = HipHeightForFootOnGround(p, q, 0);
  return q;
}

ActuatorArray HoldTorque(const Sensors& s, const ActuatorArray& phi_ref, const HoldGains& g) {
  ActuatorArray u{};
  for (int i = 0; i < kNumActuators; ++i) {
    u[i] = g.kp * (phi_ref[i] - s.motor[i]) - g.kd * s.motor_rate[i];
  }
  return u;
}

DropResult RunDrop(Simulation* sim, const DropConfig& c, TraceWriter* trace) {
  const ModelParams& p = sim->params();
  Configuration q = StandingPose(p, c.foot_spread, c.knee);
  q.y += c.drop_height;
  sim->Reset(RobotState::WithMotorsAtJoints(q, Configuration{}));
  const ActuatorArray phi_ref = q.joint;

  DropResult r;
  StepReport report;
  if (trace != nullptr) trace->Write(*sim, report);
  const int steps = static_cast<int>(std::lround(c.duration / p.time_step));
  const double settle_start = c.duration - 0.5;
  for (int k = 0; k < steps; ++k) {
    report = sim->Step(HoldTorque(sim->sensors(), phi_ref, c.gains));
    const Sensors& s = sim->sensors();
    if (report.illegal_contact && !r.fell) {
      r.fell = true;
      r.fall_time = s.time;
      r.fall_body = report.illegal_body;
    }
    if (report.non_finite) r.non_finite = true;
    if (trace != nullptr && ((k + 1) % c.trace_every == 0 || !report.ok())) {
      trace->Write(*sim, report);
    }
    if (s.time >= settle_start) {
      for (const FootContact& fc : s.contact) {
        r.max_penetration_end = std::max(r.max_penetration_end, fc.penetration);
      }
      for (const BodyState& b : sim->bodies()) {
        r.max_speed_end = std::max(r.max_speed_end, std::hypot(b.velocity.x, b.velocity.y));
      }
    }
    if (report.non_finite || (c.stop_on_fall && report.illegal_contact)) break;
  }
  r.time = sim->time();
  r.final_state = sim->state();
  r.both_feet_down = sim->sensors().contact[0].touching && sim->sensors().contact[1].touching;
  return r;
}

}  // namespace ramone::sim
