#include "sim/model_params.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>

namespace ramone::sim {
namespace {

std::string WriteTemp(const std::string& name, const std::string& text) {
  const std::string path = testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

TEST(ModelParamsTest, DefaultsAreTheDesignTables) {
  const ModelParams p;
  EXPECT_DOUBLE_EQ(p.main_body_mass, 6.54);
  EXPECT_DOUBLE_EQ(p.thigh_length, 0.200);
  EXPECT_DOUBLE_EQ(p.shank_length, 0.2385);
  EXPECT_DOUBLE_EQ(p.foot_radius, 0.0282);
  EXPECT_NEAR(p.total_mass(), 10.5, 1e-12);
  EXPECT_DOUBLE_EQ(p.hip.spring_stiffness, 70.0);
  EXPECT_DOUBLE_EQ(p.knee.motor_inertia, 0.378);
  EXPECT_NEAR(p.hip.stall_torque(), 1860.0 / 7.84, 1e-12);
  // The source's bounds, derived from c_lim = 0.0707, P and omega_0.
  EXPECT_DOUBLE_EQ(p.hip.c_lim, 0.0707);
  EXPECT_NEAR(p.hip.torque_limit(), 16.77, 0.005);
  EXPECT_NEAR(p.knee.torque_limit(), 18.76, 0.005);
  EXPECT_NEAR(p.hip.speed_limit(), 7.84 * (1.0 - 0.0707), 1e-12);
  EXPECT_NEAR(p.knee.speed_limit(), 7.01 * (1.0 - 0.0707), 1e-12);
  EXPECT_DOUBLE_EQ(p.knee_spring.stiffness_small, 80.0);
  EXPECT_DOUBLE_EQ(p.knee.spring_stiffness, 36.0);
  EXPECT_DOUBLE_EQ(p.knee_spring.damping_small, 10.0);
  EXPECT_DOUBLE_EQ(p.knee.spring_damping, 1.0);
  EXPECT_DOUBLE_EQ(p.knee_spring.small_deflection, 0.05);
  EXPECT_DOUBLE_EQ(p.knee_max, -0.05);
  EXPECT_NEAR(p.knee_min, -0.75 * M_PI, 1e-15);
  EXPECT_NO_THROW(Validate(p));
}

TEST(ModelParamsTest, SetFieldsOverrideUnsetFieldsKeepDefaults) {
  pb::ModelParams proto;
  proto.set_thigh_mass(2.0);
  proto.mutable_knee()->set_spring_stiffness(50.0);
  proto.set_fixed_base(true);
  const ModelParams p = FromProto(proto);
  EXPECT_DOUBLE_EQ(p.thigh_mass, 2.0);
  EXPECT_DOUBLE_EQ(p.knee.spring_stiffness, 50.0);
  EXPECT_DOUBLE_EQ(p.knee.spring_damping, 1.0);
  EXPECT_DOUBLE_EQ(p.shank_mass, 0.42);
  EXPECT_TRUE(p.fixed_base);
  EXPECT_TRUE(p.ground_contact);
}

TEST(ModelParamsTest, RoundTripThroughProto) {
  ModelParams p;
  p.shank_inertia = 0.005;
  p.hip.c_lim = 0.1;
  p.knee_spring.sigma = 0.02;
  p.knee_spring.stiffness_small = 60.0;
  p.joint_limits = false;
  const ModelParams q = FromProto(ToProto(p));
  EXPECT_DOUBLE_EQ(q.shank_inertia, 0.005);
  EXPECT_DOUBLE_EQ(q.hip.c_lim, 0.1);
  EXPECT_DOUBLE_EQ(q.knee_spring.sigma, 0.02);
  EXPECT_DOUBLE_EQ(q.knee_spring.stiffness_small, 60.0);
  EXPECT_FALSE(q.joint_limits);
}

TEST(ModelParamsTest, BadValueNamesTheField) {
  pb::ModelParams proto;
  proto.mutable_hip()->set_motor_inertia(-1.0);
  try {
    FromProto(proto);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("hip.motor_inertia"), std::string::npos) << e.what();
  }
  pb::ModelParams range;
  range.set_knee_max(-3.0);
  EXPECT_THROW(FromProto(range), std::invalid_argument);
  pb::ModelParams c_lim;
  c_lim.mutable_knee()->set_c_lim(1.0);
  EXPECT_THROW(FromProto(c_lim), std::invalid_argument);
  pb::ModelParams sigma;
  sigma.mutable_knee_spring()->set_sigma(0.0);
  try {
    FromProto(sigma);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("knee_spring.sigma"), std::string::npos) << e.what();
  }
  pb::ModelParams nan;
  nan.set_time_step(std::nan(""));
  EXPECT_THROW(FromProto(nan), std::invalid_argument);
}

TEST(ModelParamsTest, LoadsTextproto) {
  const std::string path =
      WriteTemp("params.textproto", "shank_length: 0.25\nhip { spring_stiffness: 80 }\n");
  const ModelParams p = LoadModelParams(path);
  EXPECT_DOUBLE_EQ(p.shank_length, 0.25);
  EXPECT_DOUBLE_EQ(p.hip.spring_stiffness, 80.0);
}

TEST(ModelParamsTest, ParseErrorNamesFileAndLine) {
  const std::string path = WriteTemp("bad.textproto", "shank_length: 0.25\nno_such_field: 1\n");
  try {
    LoadModelParams(path);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("bad.textproto"), std::string::npos) << what;
    EXPECT_NE(what.find("line 2"), std::string::npos) << what;
  }
  // Bad input all: a missing file, a directory, /dev/zero, an empty file, comments only.
  for (const std::string& bad :
       {testing::TempDir() + "does_not_exist.textproto", testing::TempDir(),
        std::string("/dev/zero"), WriteTemp("empty.textproto", ""),
        WriteTemp("comments.textproto", "# only this\n")}) {
    try {
      LoadModelParams(bad);
      ADD_FAILURE() << bad << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace ramone::sim
