#pragma once

#include <stdexcept>
#include <string>

#include "dds/dds.h"

namespace ramone::wire {

// A failed Cyclone DDS call: what() is "<call>: <dds_strretcode(code)>".
class DdsError : public std::runtime_error {
 public:
  DdsError(const std::string& call, dds_return_t code);
  dds_return_t code() const { return code_; }

 private:
  dds_return_t code_;
};

// Every Cyclone DDS call goes through Check: a negative return value (an error
// code) throws DdsError naming `call`; anything else (an entity handle, a count,
// DDS_RETCODE_OK) is returned unchanged.
dds_return_t Check(dds_return_t rc, const char* call);

}  // namespace ramone::wire
