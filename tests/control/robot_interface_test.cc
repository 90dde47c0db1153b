#include "control/robot_interface.h"

#include <gtest/gtest.h>

namespace ramone::control {
namespace {

TEST(RobotInterfaceTest, StatusNamesAndOk) {
  EXPECT_TRUE(Status::Ok().ok());
  EXPECT_FALSE((Status{StatusCode::kTimeout, "x"}).ok());
  EXPECT_EQ(StatusCodeName(StatusCode::kOk), "ok");
  EXPECT_EQ(StatusCodeName(StatusCode::kNotReady), "not ready");
  EXPECT_EQ(StatusCodeName(StatusCode::kTimeout), "timeout");
  EXPECT_EQ(StatusCodeName(StatusCode::kLink), "link");
  EXPECT_EQ(StatusCodeName(StatusCode::kFault), "fault");
  EXPECT_EQ(StatusCodeName(StatusCode::kRefused), "refused");
}

}  // namespace
}  // namespace ramone::control
