#include "control/codesign.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "control/episode.h"
#include "control/gait_design.h"
#include "control/gait_library.h"

namespace ramone::control {
namespace {

pb::CodesignConfig Config(std::vector<std::string> names) {
  pb::CodesignConfig c;
  for (const auto& n : names) c.add_parameters(n);
  return c;
}

std::string ErrorOf(const pb::CodesignConfig& c) {
  try {
    CodesignFields(c);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(CodesignTest, ParametersAreGaitDesignFieldsEachOnce) {
  EXPECT_EQ(CodesignFields(Config({"step_length", "pitch"})), (std::vector<int>{9, 1}));
  EXPECT_NE(ErrorOf(Config({})).find("codesign.parameters"), std::string::npos);
  EXPECT_NE(ErrorOf(Config({"pitch", "lean"})).find("codesign.parameters[1]"), std::string::npos);
  EXPECT_NE(ErrorOf(Config({"pitch", "pitch"})).find("listed twice"), std::string::npos);
}

TEST(CodesignTest, ScalesMultiplyOnlyTheNamedFields) {
  const pb::GaitDesign base = DefaultDesign(0.4);
  const pb::GaitDesign d =
      ScaledDesign(base, Config({"stance_knee_mid", "step_length"}), std::vector{1.2, 0.9});
  EXPECT_EQ(d.stance_knee_mid(), base.stance_knee_mid() * 1.2);
  EXPECT_EQ(d.step_length(), base.step_length() * 0.9);
  EXPECT_EQ(d.pitch(), base.pitch());
  EXPECT_EQ(d.swing_knee_lift(), base.swing_knee_lift());
  // Scale 1 is the base itself.
  const pb::GaitDesign same = ScaledDesign(base, Config({"pitch"}), std::vector{1.0});
  EXPECT_EQ(same.SerializeAsString(), base.SerializeAsString());
  EXPECT_THROW(ScaledDesign(base, Config({"pitch"}), std::vector{0.0}), std::invalid_argument);
  EXPECT_THROW(ScaledDesign(base, Config({"pitch"}), std::vector{1.0, 1.0}), std::invalid_argument);
}

TEST(CodesignTest, TheGaitStartsOnItsOwnOrbit) {
  const sim::ModelParams model;
  sim::Simulation sim(model);
  // The built-in library's 0.4 m/s design, which walks with the hand-tuned gains.
  const pb::GaitDesign design = DefaultGaitLibrary().ForSpeed(0.4).proto.design();
  const EpisodeParams params;
  const pb::Gait a = CodesignGait(&sim, design, HandTunedGains(), 0.4, params);
  const pb::Gait b = CodesignGait(&sim, design, HandTunedGains(), 0.4, params);
  EXPECT_EQ(a.SerializeAsString(), b.SerializeAsString());  // deterministic
  // The references are DesignGait's; the initial state is the walking robot's at step 5, not
  // the constructed one, and the figures are those of the orbit-finding episode.
  const pb::Gait constructed = DesignGait(model, design, 0.4);
  EXPECT_EQ(a.stance_knee().SerializeAsString(), constructed.stance_knee().SerializeAsString());
  EXPECT_NE(a.initial().SerializeAsString(), constructed.initial().SerializeAsString());
  const pb::EpisodeResult orbit =
      RunEpisode(&sim, GaitFromProto(constructed), HandTunedGains(), 0.4, OrbitParams(params));
  EXPECT_EQ(a.design_cost(), orbit.cost());
  EXPECT_GE(orbit.steps(), 5);
  // A design that cannot be built throws.
  pb::GaitDesign far = design;
  far.set_step_length(0.9);
  EXPECT_THROW(CodesignGait(&sim, far, HandTunedGains(), 0.4, params), std::invalid_argument);
}

}  // namespace
}  // namespace ramone::control
