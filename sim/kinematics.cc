#include "sim/kinematics.h"

#include <cmath>

namespace ramone::sim {
namespace {

// Rot(angle) (0, -length): a segment hanging down, rotated counter-clockwise.
Vec2 Down(double angle, double length) {
  return Vec2{length * std::sin(angle), -length * std::cos(angle)};
}

Vec2 Add(Vec2 a, Vec2 b) { return Vec2{a.x + b.x, a.y + b.y}; }

// Velocity of base + r when r rotates at rate w: base_dot + w x r.
Vec2 Moving(Vec2 base_dot, Vec2 r, double w) {
  return Vec2{base_dot.x - w * r.y, base_dot.y + w * r.x};
}

}  // namespace

LegPoints LegGeometry(const ModelParams& p, const Configuration& q, int leg) {
  const double thigh = q.pitch + q.joint[ActuatorIndex(leg, kHip)];
  const double shank = thigh + q.joint[ActuatorIndex(leg, kKnee)];
  LegPoints pts;
  pts.hip = Vec2{q.x, q.y};
  pts.knee = Add(pts.hip, Down(thigh, p.thigh_length));
  pts.foot = Add(pts.knee, Down(shank, p.shank_length));
  return pts;
}

std::array<Vec2, kNumLegs> FootCentres(const ModelParams& p, const Configuration& q) {
  return {LegGeometry(p, q, 0).foot, LegGeometry(p, q, 1).foot};
}

double HipHeightForFootOnGround(const ModelParams& p, const Configuration& q, int leg) {
  return q.y - LegGeometry(p, q, leg).foot.y + p.foot_radius;
}

bool LegAnglesForFoot(const ModelParams& p, const Configuration& q, Vec2 foot, double* hip,
                      double* knee) {
  const double dx = foot.x - q.x;
  const double dy = foot.y - q.y;
  const double l1 = p.thigh_length;
  const double l2 = p.shank_length;
  const double c = (dx * dx + dy * dy - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
  if (!(c >= -1.0 && c <= 1.0)) return false;
  const double k = -std::acos(c);
  // Angle of the hip-to-foot line from straight down, minus its angle within the leg.
  const double line = std::atan2(dx, -dy);
  const double within = std::atan2(l2 * std::sin(k), l1 + l2 * std::cos(k));
  *hip = line - within - q.pitch;
  *knee = k;
  return true;
}

std::array<BodyState, kNumBodies> BodyStates(const ModelParams& p, const Configuration& q,
                                             const Configuration& qd) {
  std::array<BodyState, kNumBodies> out{};
  const Vec2 hip{q.x, q.y};
  const Vec2 hip_dot{qd.x, qd.y};

  const Vec2 r_main = Down(q.pitch, -p.main_body_com_above_hip);
  out[kMainBodyIndex] =
      BodyState{Add(hip, r_main), q.pitch, Moving(hip_dot, r_main, qd.pitch), qd.pitch};
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const double thigh = q.pitch + q.joint[ActuatorIndex(leg, kHip)];
    const double thigh_rate = qd.pitch + qd.joint[ActuatorIndex(leg, kHip)];
    const double shank = thigh + q.joint[ActuatorIndex(leg, kKnee)];
    const double shank_rate = thigh_rate + qd.joint[ActuatorIndex(leg, kKnee)];

    const Vec2 r_thigh_com = Down(thigh, p.thigh_com_below_hip);
    out[ThighIndex(leg)] = BodyState{Add(hip, r_thigh_com), thigh,
                                     Moving(hip_dot, r_thigh_com, thigh_rate), thigh_rate};

    const Vec2 r_knee = Down(thigh, p.thigh_length);
    const Vec2 knee = Add(hip, r_knee);
    const Vec2 knee_dot = Moving(hip_dot, r_knee, thigh_rate);
    const Vec2 r_shank_com = Down(shank, p.shank_com_below_knee);
    out[ShankIndex(leg)] = BodyState{Add(knee, r_shank_com), shank,
                                     Moving(knee_dot, r_shank_com, shank_rate), shank_rate};
  }
  return out;
}

Vec2 CentreOfMass(const ModelParams& p, const Configuration& q) {
  const auto bodies = BodyStates(p, q, Configuration{});
  const double masses[kNumBodies] = {p.main_body_mass, p.thigh_mass, p.shank_mass, p.thigh_mass,
                                     p.shank_mass};
  Vec2 com;
  double total = 0.0;
  for (int i = 0; i < kNumBodies; ++i) {
    com.x += masses[i] * bodies[i].position.x;
    com.y += masses[i] * bodies[i].position.y;
    total += masses[i];
  }
  return Vec2{com.x / total, com.y / total};
}

}  // namespace ramone::sim
