#pragma once

#include <google/protobuf/message.h>

#include <string>

namespace ramone::wire {

// Reads a whole file into *text. Returns false (and leaves *text alone) when it cannot be read.
bool ReadTextFile(const std::string& path, std::string* text);

// Parses textproto `text` into *message. Returns an empty string on success, else the first
// error as "line L, column C: what" (1-based), so a bad config names where it is wrong.
std::string ParseTextproto(const std::string& text, google::protobuf::Message* message);

}  // namespace ramone::wire
