#include "sim/state.h"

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
