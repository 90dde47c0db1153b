#pragma once

#include <string>
#include <vector>

#include "control/bezier.h"
#include "proto/gait.pb.h"
#include "sim/model_params.h"
#include "sim/state.h"

namespace ramone::control {

// A reference gait for one desired speed (pb::Gait in evaluated form). The phase of a step is
//   s = (p - p_td) / (p_end - p_td),  p = x_hip - x_stance_foot,  p_end = hip_offset_start +
//   step_length,
// with p_td the offset measured at the touchdown that began the step (hip_offset_start for a
// step started from the gait's initial state). The four references are joint angles (rad,
// sim/state.h conventions) as Bezier polynomials in s.
struct Gait {
  double speed = 0.0;             // m/s
  double step_length = 0.0;       // m
  double hip_offset_start = 0.0;  // m
  double pitch = 0.0;             // rad, main body pitch the references hold
  double start_push = 0.0;        // the gait's own start push gain, phase, lean and
  double start_push_phase = 0.0;  // step recovery; 0: the episode's
  double start_lean = 0.0;
  double step_recovery = 0.0;
  Bezier stance_hip, stance_knee, swing_hip, swing_knee;
  pb::GaitInitialState initial;
  pb::Gait proto;  // the source, for the record

  double hip_offset_end() const { return hip_offset_start + step_length; }
};

// Validates and evaluates one pb::Gait. Throws std::invalid_argument naming the field: speed
// and step_length must be finite and > 0, hip_offset_start finite, every curve 2..10 finite
// control points, the initial state finite, start_push in [0, 5], start_push_phase in [0, 1],
// start_lean and step_recovery in [0, 2].
Gait GaitFromProto(const pb::Gait& proto);

// The robot placed at the start of a step of `gait`: `stance_leg` is the gait's stance leg,
// the main body's hip axis at x = 0 and at the height that puts the stance foot on the ground.
sim::RobotState InitialRobotState(const sim::ModelParams& model, const Gait& gait,
                                  int stance_leg = 0);

// The inverse: the state at a step's start in the gait's stance/swing terms (for recording a
// periodic initial state).
pb::GaitInitialState ToGaitInitialState(const sim::RobotState& state, int stance_leg);

// The content hash of a library: "fnv1a64:" and 16 hex digits of the 64-bit FNV-1a hash of its
// deterministic binary serialisation, so comments and layout of the textproto do not count.
// It identifies a library in a run's config; it is not a cryptographic hash.
std::string GaitLibraryHash(const pb::GaitLibrary& library);

// A set of gaits by speed. ForSpeed picks the gait whose design speed is nearest the desired
// speed (ties: the slower).
class GaitLibrary {
 public:
  // Throws std::invalid_argument for an empty library or a bad gait (naming its index).
  explicit GaitLibrary(const pb::GaitLibrary& proto);

  const Gait& ForSpeed(double speed) const;
  const std::vector<Gait>& gaits() const { return gaits_; }
  const pb::GaitLibrary& proto() const { return proto_; }
  // GaitLibraryHash(proto()), computed once.
  const std::string& content_hash() const { return hash_; }

 private:
  pb::GaitLibrary proto_;
  std::string hash_;
  std::vector<Gait> gaits_;
};

// Parses a pb::GaitLibrary textproto. Throws std::invalid_argument naming `what` and the parse
// error, or the bad gait.
GaitLibrary ParseGaitLibrary(const std::string& text, const std::string& what);
// Reads (wire::ReadInputFile: a regular file of bounded size; wire::InputFileError, an
// std::invalid_argument, naming the path) and parses a textproto file.
GaitLibrary LoadGaitLibrary(const std::string& path);
// The library control/gaits/gaits.textproto, compiled into the binary.
const GaitLibrary& DefaultGaitLibrary();

}  // namespace ramone::control
