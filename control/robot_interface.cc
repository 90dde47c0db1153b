#include "control/robot_interface.h"

namespace ramone::control {

std::string_view StatusCodeName(StatusCode code) {
  switch (code) {
    case StatusCode::kOk:
      return "ok";
    case StatusCode::kNotReady:
      return "not ready";
    case StatusCode::kTimeout:
      return "timeout";
    case StatusCode::kLink:
      return "link";
    case StatusCode::kFault:
      return "fault";
    case StatusCode::kRefused:
      return "refused";
  }
  return "unknown";
}

}  // namespace ramone::control
