#include "proto/field_ranges.h"

#include <gtest/gtest.h>

#include <string>

#include "tests/proto/bad_values.h"

namespace ramone::wire {
namespace {

std::string ErrorOf(const google::protobuf::Message& m, const std::string& path = "") {
  try {
    CheckRanges(m, path);
  } catch (const RangeError& e) {
    return e.what();
  }
  return "";
}

TEST(FieldRangesTest, EveryNumericFieldOfTheJobAndTheTaskHasARow) {
  // The task carries the model, the episode, the scenario and a gait design's scoring; the job
  // everything a config can say.
  for (const auto* type : {pb::JobConfig::descriptor(), pb::Task::descriptor()}) {
    std::string rows;
    for (const std::string& f : FieldsWithoutRange(type)) {
      rows += "\n    {\"" + f + "\", LO, HI, /*lo_open=*/false, /*max_count=*/0, \"UNIT\"},";
    }
    EXPECT_TRUE(rows.empty()) << "numeric fields reachable from " << type->full_name()
                              << " have no range: add these rows to kFieldRanges in "
                              << "proto/field_ranges.cc (max_count: entries of a repeated field; "
                              << "a UniformRange field's row bounds its min and max):" << rows;
  }
}

TEST(FieldRangesTest, EveryRowNamesAFieldThatExists) {
  const auto* pool = google::protobuf::DescriptorPool::generated_pool();
  for (const FieldRange& r : FieldRanges()) {
    EXPECT_NE(pool->FindFieldByName(r.field), nullptr) << r.field << ": no such field";
    EXPECT_LE(r.lo, r.hi) << r.field;
  }
}

TEST(FieldRangesTest, EveryValueOutsideARowIsRefusedNamingTheField) {
  // Below, above, NaN and infinity of every numeric field of the task (model, episode,
  // scenario, gait design scoring, gate) and of the job.
  int checked = 0;
  for (const auto* type : {pb::JobConfig::descriptor(), pb::Task::descriptor()}) {
    const auto good = test::GoodMessage(type);
    EXPECT_EQ(ErrorOf(*good), "") << type->full_name();
    for (const test::BadValue& bad : test::BadValuesOf(type)) {
      std::unique_ptr<google::protobuf::Message> m(good->New());
      m->CopyFrom(*good);
      test::SetBadValue(m.get(), bad);
      const std::string what = ErrorOf(*m);
      EXPECT_NE(what.find(bad.name), std::string::npos)
          << bad.name << " " << bad.kind << " (" << bad.value << "): " << what;
      ++checked;
    }
  }
  EXPECT_GT(checked, 400);
}

TEST(FieldRangesTest, MessagesNameThePathAndTheInterval) {
  pb::JobConfig job;
  job.add_speed_overrides()->mutable_cmaes()->set_lambda(10000000);
  EXPECT_EQ(ErrorOf(job), "speed_overrides[0].speed = 0 is outside [0.05, 1.5] m/s");
  job.mutable_speed_overrides(0)->set_speed(0.4);
  EXPECT_EQ(ErrorOf(job), "speed_overrides[0].cmaes.lambda = 10000000 is outside [2, 10000]");
  pb::ModelParams m;
  m.set_time_step(1e6);
  EXPECT_EQ(ErrorOf(m, "model."), "model.time_step = 1000000 is outside [0.0001, 0.0005] s");
  m.set_time_step(0.0005);
  m.mutable_knee()->set_c_lim(1.0);
  EXPECT_EQ(ErrorOf(m), "knee.c_lim = 1 is outside (0, 1)");
}

TEST(FieldRangesTest, AUniformRangeIsBoundByItsFieldsRowAndOrdered) {
  pb::RobustnessConfig r;
  r.mutable_friction()->set_min(0.5);
  r.mutable_friction()->set_max(20);
  EXPECT_NE(ErrorOf(r).find("friction.max = 20 is outside [0, 10]"), std::string::npos);
  r.mutable_friction()->set_max(0.4);
  EXPECT_NE(ErrorOf(r).find("friction: min 0.5 exceeds max 0.4"), std::string::npos);
  // An unset min reads 0, a value (a mass scale of 0 is outside (0, 10]).
  pb::RobustnessConfig mass;
  mass.mutable_main_body_mass_scale()->set_max(1.1);
  EXPECT_NE(ErrorOf(mass).find("main_body_mass_scale.min = 0"), std::string::npos);
}

TEST(FieldRangesTest, CrossFieldRulesOfTheModel) {
  pb::ModelParams m;
  m.set_hip_min(0.5);
  m.set_hip_max(0.5);
  EXPECT_THROW(CheckModel(m), RangeError);
  m.set_hip_max(0.6);
  EXPECT_NO_THROW(CheckModel(m));
  m.set_foot_radius(0.1);
  m.set_shank_length(0.1);
  try {
    CheckModel(m, "model.");
    ADD_FAILURE();
  } catch (const RangeError& e) {
    EXPECT_NE(std::string(e.what()).find("model.foot_radius"), std::string::npos) << e.what();
  }
}

TEST(FieldRangesTest, TheControlPeriodIsAWholeNumberOfSteps) {
  EXPECT_NO_THROW(CheckControlPeriod(0.0, 0.0005, "p"));  // one step
  EXPECT_NO_THROW(CheckControlPeriod(0.001, 0.0005, "p"));
  EXPECT_NO_THROW(CheckControlPeriod(0.001, 0.00025, "p"));
  EXPECT_NO_THROW(CheckControlPeriod(0.001, 0.0001, "p"));
  EXPECT_THROW(CheckControlPeriod(0.0003, 0.0005, "p"), RangeError);
  EXPECT_THROW(CheckControlPeriod(0.00075, 0.0005, "p"), RangeError);
  EXPECT_THROW(CheckControlPeriod(0.001, 0.0003, "p"), RangeError);
  try {
    CheckControlPeriod(0.0003, 0.0005, "episode.control_period_s");
    ADD_FAILURE();
  } catch (const RangeError& e) {
    EXPECT_NE(std::string(e.what()).find("episode.control_period_s = 0.0003"), std::string::npos)
        << e.what();
  }
}

TEST(FieldRangesTest, ATaskIsCheckedWholeWithItsCrossFieldRules) {
  pb::Task t;
  t.set_speed(0.4);
  t.mutable_model()->set_time_step(0.0005);
  t.mutable_episode()->set_control_period_s(0.001);
  EXPECT_NO_THROW(CheckTask(t));
  t.mutable_scenario()->set_time_step(0.0004);  // 0.001 is 2.5 of its steps
  EXPECT_THROW(CheckTask(t), RangeError);
  t.mutable_scenario()->set_time_step(0.00025);
  EXPECT_NO_THROW(CheckTask(t));
  t.clear_speed();
  try {
    CheckTask(t);
    ADD_FAILURE();
  } catch (const RangeError& e) {
    EXPECT_NE(std::string(e.what()).find("task.speed = 0"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace ramone::wire
