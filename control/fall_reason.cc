#include "control/fall_reason.h"

namespace ramone::control {

std::string_view FallReasonName(FallReason reason) {
  switch (reason) {
    case FallReason::kNone:
      return "";
    case FallReason::kLowBody:
      return "main body too low";
    case FallReason::kPitch:
      return "main body pitched too far";
    case FallReason::kIllegalContact:
      return "illegal ground contact";
    case FallReason::kNonFinite:
      return "non-finite state";
    case FallReason::kStall:
      return "stall: no touchdown";
  }
  return "unknown";
}

}  // namespace ramone::control
