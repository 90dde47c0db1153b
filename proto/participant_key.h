#pragma once

#include <array>
#include <cstdint>

namespace ramone::wire {

// The GUID of a domain participant (dds_guid_t): who sent a sample, as DDS discovery (and, with
// DDS Security, the authentication handshake) established it, not as the sample claims. A header
// of its own, so that code which only compares senders (coordinator/worker_binding.h, the worker
// table and the scheduler) compiles without the DDS headers.
using ParticipantKey = std::array<uint8_t, 16>;

}  // namespace ramone::wire
