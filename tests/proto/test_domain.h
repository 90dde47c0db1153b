#pragma once

#include <cstdint>
#include <cstdlib>
#include <string>

namespace ramone::wire::testing {

// The DDS domain id ctest gives this test binary (RAMONE_TEST_DOMAIN).
inline uint32_t TestDomain() {
  const char* d = std::getenv("RAMONE_TEST_DOMAIN");
  return d == nullptr ? 99 : static_cast<uint32_t>(std::stoul(d));
}

}  // namespace ramone::wire::testing
