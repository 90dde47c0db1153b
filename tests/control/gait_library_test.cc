#include "control/gait_library.h"

#include <google/protobuf/text_format.h>
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "control/gait_design.h"
#include "sim/kinematics.h"

namespace ramone::control {
namespace {

pb::GaitLibrary ThreeGaits() {
  sim::ModelParams m;
  pb::GaitLibrary lib;
  for (double v : {0.2, 0.4, 0.6}) *lib.add_gaits() = DesignGait(m, DefaultDesign(v), v);
  return lib;
}

TEST(GaitLibrary, PicksTheNearestSpeed) {
  const GaitLibrary lib(ThreeGaits());
  EXPECT_DOUBLE_EQ(lib.ForSpeed(0.05).speed, 0.2);
  EXPECT_DOUBLE_EQ(lib.ForSpeed(0.38).speed, 0.4);
  EXPECT_DOUBLE_EQ(lib.ForSpeed(0.5).speed, 0.4);  // tie: the slower
  EXPECT_DOUBLE_EQ(lib.ForSpeed(1.5).speed, 0.6);
}

TEST(GaitLibrary, TextprotoRoundTrip) {
  std::string text;
  ASSERT_TRUE(google::protobuf::TextFormat::PrintToString(ThreeGaits(), &text));
  const GaitLibrary lib = ParseGaitLibrary(text, "test");
  ASSERT_EQ(lib.gaits().size(), 3u);
  EXPECT_EQ(lib.gaits()[1].stance_knee.degree(), 6u);
  EXPECT_THROW(ParseGaitLibrary("gaits { speed: banana }", "bad"), std::invalid_argument);
  // A file that cannot be read is bad input naming the path (wire::ReadInputFile).
  EXPECT_THROW(LoadGaitLibrary("no/such/file.textproto"), std::invalid_argument);
  EXPECT_THROW(LoadGaitLibrary("/dev/zero"), std::invalid_argument);
}

TEST(GaitLibrary, BadGaitsAreNamed) {
  EXPECT_THROW(GaitLibrary(pb::GaitLibrary{}), std::invalid_argument);
  pb::GaitLibrary lib = ThreeGaits();
  lib.mutable_gaits(1)->mutable_swing_knee()->clear_control_points();
  try {
    GaitLibrary{lib};
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("gaits[1]"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("swing_knee"), std::string::npos);
  }
  lib = ThreeGaits();
  lib.mutable_gaits(0)->set_step_length(0.0);
  EXPECT_THROW(GaitLibrary{lib}, std::invalid_argument);
}

TEST(GaitLibrary, InitialStatePutsTheStanceFootOnTheGround) {
  sim::ModelParams m;
  const Gait g = GaitFromProto(DesignGait(m, DefaultDesign(0.4), 0.4));
  for (int leg : {0, 1}) {
    const sim::RobotState s = InitialRobotState(m, g, leg);
    EXPECT_DOUBLE_EQ(s.q.x, 0.0);
    const auto feet = sim::FootCentres(m, s.q);
    EXPECT_NEAR(feet[leg].y, m.foot_radius, 1e-12);
    EXPECT_NEAR(feet[leg].x, -g.hip_offset_start, 1e-9);
    const pb::GaitInitialState back = ToGaitInitialState(s, leg);
    EXPECT_DOUBLE_EQ(back.stance().knee(), g.initial.stance().knee());
    EXPECT_DOUBLE_EQ(back.swing().hip_motor(), g.initial.swing().hip_motor());
    EXPECT_DOUBLE_EQ(back.body_vx(), g.initial.body_vx());
  }
}

TEST(GaitLibrary, BuiltInLibraryCoversEverySpeed) {
  const GaitLibrary& lib = DefaultGaitLibrary();
  for (int i = 1; i <= 10; ++i) {
    EXPECT_NEAR(lib.ForSpeed(0.1 * i).speed, 0.1 * i, 1e-9) << "no gait for " << 0.1 * i;
  }
  EXPECT_FALSE(lib.proto().generated_by().empty());
}

}  // namespace
}  // namespace ramone::control
