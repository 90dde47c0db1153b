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
      ScaledDesign(base, Config({"stance_knee_mid", "step_length"}), std::vector{1.2, 0.9}, {});
  EXPECT_EQ(d.stance_knee_mid(), base.stance_knee_mid() * 1.2);
  EXPECT_EQ(d.step_length(), base.step_length() * 0.9);
  EXPECT_EQ(d.pitch(), base.pitch());
  EXPECT_EQ(d.swing_knee_lift(), base.swing_knee_lift());
  // Scale 1 is the base itself.
  const pb::GaitDesign same = ScaledDesign(base, Config({"pitch"}), std::vector{1.0}, {});
  EXPECT_EQ(same.SerializeAsString(), base.SerializeAsString());
  EXPECT_THROW(ScaledDesign(base, Config({"pitch"}), std::vector{0.0}, {}), std::invalid_argument);
  EXPECT_THROW(ScaledDesign(base, Config({"pitch"}), std::vector{1.0, 1.0}, {}),
               std::invalid_argument);
}

TEST(CodesignTest, TheStartPushScalesTheEpisodesWhenTheDesignHasNone) {
  const pb::GaitDesign base = DefaultGaitLibrary().ForSpeed(0.1).proto.design();
  ASSERT_EQ(base.start_push(), 0.0);
  const StartPush episode{.gain = 2.5, .phase = 0.5, .max_speed = 0.75};
  const pb::CodesignConfig c = Config({"pitch", "start_push", "start_push_phase"});
  const pb::GaitDesign d = ScaledDesign(base, c, std::vector{1.0, 1.2, 1.5}, episode);
  EXPECT_DOUBLE_EQ(d.start_push(), 3.0);
  EXPECT_DOUBLE_EQ(d.start_push_phase(), 0.75);
  EXPECT_EQ(d.pitch(), base.pitch());
  // A design with its own push scales that one.
  pb::GaitDesign own = base;
  own.set_start_push(2.0);
  EXPECT_DOUBLE_EQ(ScaledDesign(own, c, std::vector{1.0, 1.2, 1.0}, episode).start_push(), 2.4);
  // With the episode's push off there is nothing to scale.
  EXPECT_THROW(ScaledDesign(base, c, std::vector{1.0, 1.2, 1.0}, StartPush{}),
               std::invalid_argument);
  // The gait carries the design's push, and a library gait checks its range.
  const sim::ModelParams model;
  pb::Gait g = DesignGait(model, d, 0.1);
  EXPECT_DOUBLE_EQ(g.start_push(), 3.0);
  EXPECT_DOUBLE_EQ(g.start_push_phase(), 0.75);
  EXPECT_DOUBLE_EQ(GaitFromProto(g).start_push, 3.0);
  g.set_start_push(5.5);
  EXPECT_THROW(GaitFromProto(g), std::invalid_argument);
  g.set_start_push(3.0);
  g.set_start_push_phase(1.5);
  EXPECT_THROW(GaitFromProto(g), std::invalid_argument);
}

TEST(CodesignTest, TheStartLeanScalesTheEpisodesWhenTheDesignHasNone) {
  const pb::GaitDesign base = DefaultGaitLibrary().ForSpeed(0.1).proto.design();
  ASSERT_EQ(base.start_lean(), 0.0);
  const StartPush episode{.gain = 2.5, .phase = 0.5, .max_speed = 0.75, .lean = 1.0};
  const pb::CodesignConfig c = Config({"pitch", "start_lean"});
  const pb::GaitDesign d = ScaledDesign(base, c, std::vector{1.0, 0.6}, episode);
  EXPECT_DOUBLE_EQ(d.start_lean(), 0.6);
  EXPECT_EQ(d.start_push(), 0.0);  // not searched: the episode's
  pb::GaitDesign own = base;
  own.set_start_lean(0.5);
  EXPECT_DOUBLE_EQ(ScaledDesign(own, c, std::vector{1.0, 2.0}, episode).start_lean(), 1.0);
  // With the episode's lean off there is nothing to scale.
  StartPush no_lean = episode;
  no_lean.lean = 0.0;
  try {
    ScaledDesign(base, c, std::vector{1.0, 0.6}, no_lean);
    FAIL() << "start_lean scaled with the episode's lean off";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("episode.start_lean"), std::string::npos) << e.what();
  }
  // The gait carries the design's lean, and a library gait checks its range.
  const sim::ModelParams model;
  pb::Gait g = DesignGait(model, d, 0.1);
  EXPECT_DOUBLE_EQ(g.start_lean(), 0.6);
  EXPECT_DOUBLE_EQ(GaitFromProto(g).start_lean, 0.6);
  g.set_start_lean(2.5);
  EXPECT_THROW(GaitFromProto(g), std::invalid_argument);
  g.set_start_lean(-0.1);
  EXPECT_THROW(GaitFromProto(g), std::invalid_argument);
}

TEST(CodesignTest, TheStepRecoveryScalesTheEpisodesWhenTheDesignHasNone) {
  const pb::GaitDesign base = DefaultGaitLibrary().ForSpeed(0.1).proto.design();
  ASSERT_EQ(base.step_recovery(), 0.0);
  const StartPush episode{.gain = 2.5, .phase = 0.5, .max_speed = 0.75, .recovery = 1.0};
  const pb::CodesignConfig c = Config({"step_recovery"});
  const pb::GaitDesign d = ScaledDesign(base, c, std::vector{0.4}, episode);
  EXPECT_DOUBLE_EQ(d.step_recovery(), 0.4);
  StartPush off = episode;
  off.recovery = 0.0;
  try {
    ScaledDesign(base, c, std::vector{0.4}, off);
    FAIL() << "step_recovery scaled with the episode's off";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("episode.step_recovery"), std::string::npos) << e.what();
  }
  // The gait carries it, the controller's push takes it, and a library gait checks its range.
  const sim::ModelParams model;
  pb::Gait g = DesignGait(model, d, 0.1);
  EXPECT_DOUBLE_EQ(g.step_recovery(), 0.4);
  const Gait gait = GaitFromProto(g);
  EXPECT_DOUBLE_EQ(WithGaitStartPush(episode, {.recovery = gait.step_recovery}).recovery, 0.4);
  g.set_step_recovery(2.5);
  EXPECT_THROW(GaitFromProto(g), std::invalid_argument);
  g.set_step_recovery(-0.1);
  EXPECT_THROW(GaitFromProto(g), std::invalid_argument);
  EXPECT_TRUE(ScalesAnEpisodeSwitch("step_recovery"));
  EXPECT_FALSE(ScalesAnEpisodeSwitch("start_push_phase"));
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
