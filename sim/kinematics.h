#pragma once

#include <array>

#include "sim/model_params.h"
#include "sim/state.h"

namespace ramone::sim {

// Forward kinematics of RAMone in the sagittal plane (conventions: sim/state.h).
// With main body pitch theta, hip angle a_h and knee angle a_k of one leg:
//   thigh angle  theta_t = theta + a_h,     knee = hip + Rot(theta_t) (0, -thigh_length)
//   shank angle  theta_s = theta_t + a_k,   foot = knee + Rot(theta_s) (0, -shank_length)
// where Rot(a) rotates counter-clockwise by a. Positions in m.

struct LegPoints {
  Vec2 hip;
  Vec2 knee;
  Vec2 foot;  // foot (sphere) centre
};

LegPoints LegGeometry(const ModelParams& params, const Configuration& q, int leg);

std::array<Vec2, kNumLegs> FootCentres(const ModelParams& params, const Configuration& q);

// The hip height y that puts foot `leg`'s sphere exactly on the ground (y = 0) for the
// angles in q (q.y is ignored): y = q.y - foot.y + foot_radius.
double HipHeightForFootOnGround(const ModelParams& params, const Configuration& q, int leg);

// Inverse kinematics of one leg: the hip and knee angles (knee <= 0, bent the documented way)
// that put the foot centre at `foot` with the main body at q.x, q.y, q.pitch (q.joint is
// ignored). Returns false when the foot is out of reach (farther than thigh + shank or nearer
// than |thigh - shank|); *hip and *knee are then untouched.
bool LegAnglesForFoot(const ModelParams& params, const Configuration& q, Vec2 foot, double* hip,
                      double* knee);

// Pose and velocity of one rigid body's COM, and its pitch angle and rate.
struct BodyState {
  Vec2 position;
  double angle = 0.0;
  Vec2 velocity;
  double angular_velocity = 0.0;
};

// Body indices used by BodyStates and the trace: main body, thigh 0, shank 0, thigh 1,
// shank 1.
inline constexpr int kNumBodies = 5;
inline constexpr int kMainBodyIndex = 0;
inline constexpr int ThighIndex(int leg) { return 1 + 2 * leg; }
inline constexpr int ShankIndex(int leg) { return 2 + 2 * leg; }

// COM pose and velocity of every body for configuration q moving at rates q_dot.
std::array<BodyState, kNumBodies> BodyStates(const ModelParams& params, const Configuration& q,
                                             const Configuration& q_dot);

// Total COM of the robot, m.
Vec2 CentreOfMass(const ModelParams& params, const Configuration& q);

}  // namespace ramone::sim
