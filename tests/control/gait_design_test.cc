#include "control/gait_design.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "control/gait_library.h"
#include "sim/kinematics.h"
#include "sim/model_params.h"

namespace ramone::control {
namespace {

// Robot on the references at phase s with the stance foot (leg 0) at x = 0.
sim::Configuration Pose(const sim::ModelParams& m, const Gait& g, double s) {
  sim::Configuration q;
  q.pitch = g.pitch;
  q.joint[0] = g.stance_hip.Value(s);
  q.joint[1] = g.stance_knee.Value(s);
  q.joint[2] = g.swing_hip.Value(s);
  q.joint[3] = g.swing_knee.Value(s);
  q.y = sim::HipHeightForFootOnGround(m, q, 0);
  const double foot0 = sim::FootCentres(m, q)[0].x;
  q.x = -foot0;  // stance foot at x = 0
  return q;
}

class GaitDesignTest : public ::testing::TestWithParam<double> {
 protected:
  sim::ModelParams model;
};

TEST_P(GaitDesignTest, ReferencesAreAWalkingStep) {
  const double v = GetParam();
  const Gait g = GaitFromProto(DesignGait(model, DefaultDesign(v), v));
  // The legs' references join at the exchange.
  EXPECT_NEAR(g.stance_hip.Value(0.0), g.swing_hip.Value(1.0), 1e-9);
  EXPECT_NEAR(g.stance_knee.Value(0.0), g.swing_knee.Value(1.0), 1e-9);
  EXPECT_NEAR(g.swing_hip.Value(0.0), g.stance_hip.Value(1.0), 1e-9);
  EXPECT_NEAR(g.swing_knee.Value(0.0), g.stance_knee.Value(1.0), 1e-9);
  // At s = 0 both feet are on the ground, one step apart; the hip is at hip_offset_start.
  const sim::Configuration q0 = Pose(model, g, 0.0);
  const auto feet0 = sim::FootCentres(model, q0);
  EXPECT_NEAR(q0.x, g.hip_offset_start, 2e-3);
  EXPECT_NEAR(feet0[1].y, model.foot_radius, 2e-3);
  EXPECT_NEAR(feet0[0].x - feet0[1].x, g.step_length, 2e-3);
  // Through stance the hip moves s L ahead of the stance foot and the swing foot stays above
  // the ground; at s = 1 the swing foot lands one step ahead.
  for (double s = 0.1; s < 0.95; s += 0.1) {
    const sim::Configuration q = Pose(model, g, s);
    EXPECT_NEAR(q.x, g.hip_offset_start + s * g.step_length, 3e-3) << "s=" << s;
    EXPECT_GT(sim::FootCentres(model, q)[1].y, model.foot_radius) << "s=" << s;
  }
  const sim::Configuration q1 = Pose(model, g, 1.0);
  const auto feet1 = sim::FootCentres(model, q1);
  EXPECT_NEAR(feet1[1].x, g.step_length, 3e-3);
  EXPECT_NEAR(feet1[1].y, model.foot_radius, 3e-3);
}

INSTANTIATE_TEST_SUITE_P(Speeds, GaitDesignTest, ::testing::Values(0.1, 0.4, 1.0));

TEST(GaitDesign, RefusesBadDesigns) {
  sim::ModelParams m;
  pb::GaitDesign d = DefaultDesign(0.4);
  d.set_step_length(-0.1);
  EXPECT_THROW(DesignGait(m, d, 0.4), std::invalid_argument);
  d = DefaultDesign(0.4);
  d.set_step_length(2.0);  // longer than the legs reach
  EXPECT_THROW(DesignGait(m, d, 0.4), std::invalid_argument);
  d = DefaultDesign(0.4);
  d.set_swing_knee_peak(1.2);
  try {
    DesignGait(m, d, 0.4);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("swing_knee_peak"), std::string::npos);
  }
}

}  // namespace
}  // namespace ramone::control

namespace ramone::control {
namespace {

TEST(GaitDesignBox, UnitCoordinatesRoundTripAndScaleWithSpeed) {
  for (double v : {0.1, 0.4, 1.0}) {
    const pb::GaitDesign d = DefaultDesign(v);
    const std::vector<double> u = DesignToUnit(d, v);
    ASSERT_EQ(u.size(), static_cast<std::size_t>(kDesignDim));
    const auto back = DesignValues(DesignFromUnit(u, v));
    const auto orig = DesignValues(d);
    const DesignBox box = DesignBoxFor(v);
    for (int i = 0; i < kDesignDim; ++i) {
      EXPECT_NEAR(back[i], orig[i], 1e-12) << i;
      EXPECT_LT(box.lower[i], box.upper[i]) << i;
      // The default design is inside the box, at the same unit point at every speed.
      EXPECT_GT(u[i], 0.0) << i;
      EXPECT_LT(u[i], 1.0) << i;
      EXPECT_NEAR(u[i], DesignToUnit(DefaultDesign(0.4), 0.4)[i], 1e-12) << i;
    }
  }
  EXPECT_THROW(DesignFromUnit(std::vector<double>(9, 0.5), 0.4), std::invalid_argument);
}

}  // namespace
}  // namespace ramone::control
