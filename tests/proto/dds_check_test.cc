#include "proto/dds_check.h"

#include <gtest/gtest.h>

namespace ramone::wire {
namespace {

TEST(DdsCheck, ReturnsNonNegativeValuesUnchanged) {
  EXPECT_EQ(Check(0, "dds_write"), 0);
  EXPECT_EQ(Check(12345, "dds_create_reader"), 12345);
}

TEST(DdsCheck, ThrowsWithCallNameAndRetcodeText) {
  try {
    Check(DDS_RETCODE_TIMEOUT, "dds_write");
    FAIL() << "no throw";
  } catch (const DdsError& e) {
    EXPECT_EQ(e.code(), DDS_RETCODE_TIMEOUT);
    EXPECT_EQ(std::string(e.what()),
              std::string("dds_write: ") + dds_strretcode(DDS_RETCODE_TIMEOUT));
  }
}

TEST(DdsCheck, ARealFailedCallIsReported) {
  // A handle that never existed: Cyclone answers with a negative code.
  EXPECT_THROW(Check(dds_delete(987654321), "dds_delete"), DdsError);
}

}  // namespace
}  // namespace ramone::wire
