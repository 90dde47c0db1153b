#include "sim/state.h"

#include <google/protobuf/repeated_field.h>

#include <stdexcept>
#include <string>

namespace ramone::sim {

RobotState RobotState::WithMotorsAtJoints(const Configuration& q, const Configuration& q_dot,
                                          const ActuatorArray& pre_deflection) {
  RobotState s;
  s.q = q;
  s.q_dot = q_dot;
  for (int i = 0; i < kNumActuators; ++i) {
    s.motor[i] = q.joint[i] + pre_deflection[i];
    s.motor_rate[i] = q_dot.joint[i];
  }
  return s;
}

namespace {

void CopyFour(const google::protobuf::RepeatedField<double>& from, const char* field,
              ActuatorArray* to) {
  if (from.size() != kNumActuators) {
    throw std::invalid_argument(std::string("robot state: ") + field + " must hold 4 values, got " +
                                std::to_string(from.size()));
  }
  for (int i = 0; i < kNumActuators; ++i) (*to)[i] = from.Get(i);
}

}  // namespace

pb::RobotState ToProto(const RobotState& s) {
  pb::RobotState m;
  m.set_x(s.q.x);
  m.set_y(s.q.y);
  m.set_pitch(s.q.pitch);
  m.set_x_rate(s.q_dot.x);
  m.set_y_rate(s.q_dot.y);
  m.set_pitch_rate(s.q_dot.pitch);
  for (int i = 0; i < kNumActuators; ++i) {
    m.add_joint_angle(s.q.joint[i]);
    m.add_joint_rate(s.q_dot.joint[i]);
    m.add_motor_angle(s.motor[i]);
    m.add_motor_rate(s.motor_rate[i]);
  }
  return m;
}

RobotState FromProto(const pb::RobotState& m) {
  RobotState s;
  s.q.x = m.x();
  s.q.y = m.y();
  s.q.pitch = m.pitch();
  s.q_dot.x = m.x_rate();
  s.q_dot.y = m.y_rate();
  s.q_dot.pitch = m.pitch_rate();
  CopyFour(m.joint_angle(), "joint_angle", &s.q.joint);
  CopyFour(m.joint_rate(), "joint_rate", &s.q_dot.joint);
  CopyFour(m.motor_angle(), "motor_angle", &s.motor);
  CopyFour(m.motor_rate(), "motor_rate", &s.motor_rate);
  return s;
}

const char* BodyName(Body body) {
  switch (body) {
    case Body::kNone:
      return "none";
    case Body::kMainBody:
      return "main body";
    case Body::kThigh0:
      return "thigh 0";
    case Body::kShank0:
      return "shank 0";
    case Body::kThigh1:
      return "thigh 1";
    case Body::kShank1:
      return "shank 1";
  }
  return "unknown";
}

}  // namespace ramone::sim
