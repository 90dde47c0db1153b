#pragma once

#include <cstdint>
#include <string_view>

namespace ramone::control {

// Why an episode ended early. Every one of them is a fall, scored as one (control/score.h).
enum class FallReason : std::uint8_t {
  kNone,
  kLowBody,         // the hip axis below EpisodeParams::min_hip_height_m
  kPitch,           // |pitch| above EpisodeParams::max_pitch_rad
  kIllegalContact,  // anything but a foot touched the ground
  kNonFinite,       // the state stopped being finite (or diverged)
  kStall            // no touchdown for EpisodeParams::stall_time_s
};

// The reason as results carry it (EpisodeResult.fall_reason): "" for kNone.
std::string_view FallReasonName(FallReason reason);

}  // namespace ramone::control
