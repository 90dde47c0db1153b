#include "proto/dds_check.h"

namespace ramone::wire {

DdsError::DdsError(const std::string& call, dds_return_t code)
    : std::runtime_error(call + ": " + dds_strretcode(code)), code_(code) {}

dds_return_t Check(dds_return_t rc, const char* call) {
  if (rc < 0) throw DdsError(call, rc);
  return rc;
}

}  // namespace ramone::wire
