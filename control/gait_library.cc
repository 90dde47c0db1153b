#include "control/gait_library.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <stdexcept>

#include "proto/deterministic_bytes.h"
#include "proto/textproto.h"
#include "sim/kinematics.h"

namespace ramone::control {
namespace {

void CheckFinite(double v, const std::string& field) {
  if (!std::isfinite(v)) throw std::invalid_argument("Gait." + field + " is not finite");
}

Bezier CurveFromProto(const pb::BezierCurve& c, const std::string& field) {
  for (int i = 0; i < c.control_points_size(); ++i) {
    CheckFinite(c.control_points(i), field + ".control_points[" + std::to_string(i) + "]");
  }
  try {
    return Bezier({c.control_points().data(), static_cast<std::size_t>(c.control_points_size())});
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("Gait." + field + ": " + e.what());
  }
}

void CheckLeg(const pb::LegState& l, const std::string& f) {
  CheckFinite(l.hip(), f + ".hip");
  CheckFinite(l.knee(), f + ".knee");
  CheckFinite(l.hip_rate(), f + ".hip_rate");
  CheckFinite(l.knee_rate(), f + ".knee_rate");
  CheckFinite(l.hip_motor(), f + ".hip_motor");
  CheckFinite(l.knee_motor(), f + ".knee_motor");
  CheckFinite(l.hip_motor_rate(), f + ".hip_motor_rate");
  CheckFinite(l.knee_motor_rate(), f + ".knee_motor_rate");
}

void SetLeg(const pb::LegState& l, int leg, sim::RobotState* s) {
  const int h = sim::ActuatorIndex(leg, sim::kHip), k = sim::ActuatorIndex(leg, sim::kKnee);
  s->q.joint[h] = l.hip();
  s->q.joint[k] = l.knee();
  s->q_dot.joint[h] = l.hip_rate();
  s->q_dot.joint[k] = l.knee_rate();
  s->motor[h] = l.hip_motor();
  s->motor[k] = l.knee_motor();
  s->motor_rate[h] = l.hip_motor_rate();
  s->motor_rate[k] = l.knee_motor_rate();
}

pb::LegState GetLeg(const sim::RobotState& s, int leg) {
  const int h = sim::ActuatorIndex(leg, sim::kHip), k = sim::ActuatorIndex(leg, sim::kKnee);
  pb::LegState l;
  l.set_hip(s.q.joint[h]);
  l.set_knee(s.q.joint[k]);
  l.set_hip_rate(s.q_dot.joint[h]);
  l.set_knee_rate(s.q_dot.joint[k]);
  l.set_hip_motor(s.motor[h]);
  l.set_knee_motor(s.motor[k]);
  l.set_hip_motor_rate(s.motor_rate[h]);
  l.set_knee_motor_rate(s.motor_rate[k]);
  return l;
}

}  // namespace

Gait GaitFromProto(const pb::Gait& p) {
  Gait g;
  CheckFinite(p.speed(), "speed");
  CheckFinite(p.step_length(), "step_length");
  CheckFinite(p.hip_offset_start(), "hip_offset_start");
  if (p.speed() <= 0.0) throw std::invalid_argument("Gait.speed must be > 0");
  if (p.step_length() <= 0.0) throw std::invalid_argument("Gait.step_length must be > 0");
  g.speed = p.speed();
  g.step_length = p.step_length();
  g.hip_offset_start = p.hip_offset_start();
  CheckFinite(p.pitch(), "pitch");
  g.pitch = p.pitch();
  if (!(p.start_push() >= 0.0 && p.start_push() <= 5.0)) {
    throw std::invalid_argument("Gait.start_push must be in [0, 5] rad per unit deficit");
  }
  if (!(p.start_push_phase() >= 0.0 && p.start_push_phase() <= 1.0)) {
    throw std::invalid_argument("Gait.start_push_phase must be in [0, 1]");
  }
  if (!(p.start_lean() >= 0.0 && p.start_lean() <= 2.0)) {
    throw std::invalid_argument("Gait.start_lean must be in [0, 2] rad per unit deficit");
  }
  if (!(p.step_recovery() >= 0.0 && p.step_recovery() <= 2.0)) {
    throw std::invalid_argument("Gait.step_recovery must be in [0, 2]");
  }
  g.start_push = p.start_push();
  g.start_push_phase = p.start_push_phase();
  g.start_lean = p.start_lean();
  g.step_recovery = p.step_recovery();
  g.stance_hip = CurveFromProto(p.stance_hip(), "stance_hip");
  g.stance_knee = CurveFromProto(p.stance_knee(), "stance_knee");
  g.swing_hip = CurveFromProto(p.swing_hip(), "swing_hip");
  g.swing_knee = CurveFromProto(p.swing_knee(), "swing_knee");
  const pb::GaitInitialState& i = p.initial();
  CheckFinite(i.pitch(), "initial.pitch");
  CheckFinite(i.body_vx(), "initial.body_vx");
  CheckFinite(i.body_vy(), "initial.body_vy");
  CheckFinite(i.pitch_rate(), "initial.pitch_rate");
  CheckLeg(i.stance(), "initial.stance");
  CheckLeg(i.swing(), "initial.swing");
  g.initial = i;
  g.proto = p;
  return g;
}

sim::RobotState InitialRobotState(const sim::ModelParams& model, const Gait& gait, int stance_leg) {
  sim::RobotState s;
  const pb::GaitInitialState& i = gait.initial;
  s.q.pitch = i.pitch();
  s.q_dot.x = i.body_vx();
  s.q_dot.y = i.body_vy();
  s.q_dot.pitch = i.pitch_rate();
  SetLeg(i.stance(), stance_leg, &s);
  SetLeg(i.swing(), 1 - stance_leg, &s);
  s.q.x = 0.0;
  s.q.y = sim::HipHeightForFootOnGround(model, s.q, stance_leg);
  return s;
}

pb::GaitInitialState ToGaitInitialState(const sim::RobotState& state, int stance_leg) {
  pb::GaitInitialState i;
  i.set_pitch(state.q.pitch);
  i.set_body_vx(state.q_dot.x);
  i.set_body_vy(state.q_dot.y);
  i.set_pitch_rate(state.q_dot.pitch);
  *i.mutable_stance() = GetLeg(state, stance_leg);
  *i.mutable_swing() = GetLeg(state, 1 - stance_leg);
  return i;
}

std::string GaitLibraryHash(const pb::GaitLibrary& library) {
  const std::string bytes = wire::DeterministicBytes(library);
  std::uint64_t h = 14695981039346656037ull;  // FNV-1a offset basis
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ull;  // FNV prime
  }
  char hex[17];
  std::snprintf(hex, sizeof(hex), "%016llx", static_cast<unsigned long long>(h));
  return std::string("fnv1a64:") + hex;
}

GaitLibrary::GaitLibrary(const pb::GaitLibrary& proto)
    : proto_(proto), hash_(GaitLibraryHash(proto)) {
  if (proto.gaits_size() == 0) throw std::invalid_argument("GaitLibrary.gaits is empty");
  for (int i = 0; i < proto.gaits_size(); ++i) {
    try {
      gaits_.push_back(GaitFromProto(proto.gaits(i)));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("GaitLibrary.gaits[" + std::to_string(i) + "]: " + e.what());
    }
  }
}

const Gait& GaitLibrary::ForSpeed(double speed) const {
  const Gait* best = &gaits_.front();
  for (const Gait& g : gaits_) {
    const double d = std::abs(g.speed - speed), b = std::abs(best->speed - speed);
    if (d < b - 1e-12 || (std::abs(d - b) <= 1e-12 && g.speed < best->speed)) best = &g;
  }
  return *best;
}

GaitLibrary ParseGaitLibrary(const std::string& text, const std::string& what) {
  pb::GaitLibrary proto;
  const std::string error = wire::ParseTextproto(text, &proto);
  if (!error.empty()) {
    throw std::invalid_argument("cannot parse gait library " + what +
                                " as ramone.pb.GaitLibrary: " + error);
  }
  return GaitLibrary(proto);
}

GaitLibrary LoadGaitLibrary(const std::string& path) {
  return ParseGaitLibrary(wire::ReadInputFile(path), path);
}

}  // namespace ramone::control
