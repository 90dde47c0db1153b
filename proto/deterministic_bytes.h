#pragma once

#include <google/protobuf/message_lite.h>

#include <string>

namespace ramone::wire {

// The message's binary serialisation with Protobuf's deterministic option (map entries in key
// order), so equal messages give equal bytes: what a content hash or a cache key is made from.
std::string DeterministicBytes(const google::protobuf::MessageLite& message);

}  // namespace ramone::wire
