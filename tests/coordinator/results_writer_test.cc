#include "coordinator/results_writer.h"

#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <string>

#include "coordinator/checkpoint_store.h"
#include "proto/results.pb.h"

namespace ramone::coordinator {
namespace {

std::string ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The committed co-design run's results.json is its checkpoint's view, byte for byte: the view
// derived from the results (DeriveScalars) prints what the hand copies printed.
TEST(ResultsWriter, TheCommittedCodesignResultsAreTheirCheckpointsView) {
  const std::filesystem::path dir = std::filesystem::path(RAMONE_SOURCE_DIR) / "docs" / "codesign";
  pb::SweepCheckpoint state;
  ASSERT_EQ(DecodeCheckpoint(ReadFile(dir / "checkpoint.pb"), &state), "");
  ASSERT_EQ(state.done_size(), 10);
  EXPECT_EQ(ResultsJson(state), ReadFile(dir / "results.json"));
}

// Every figure of an episode reaches its view by name; a reason only when there is one.
TEST(ResultsWriter, AnEpisodesViewHasEveryFigureOfTheSameName) {
  pb::EpisodeResult e;
  e.set_cost(2.5);
  e.set_fell(true);
  e.set_walking(false);
  e.set_cot(0.3);
  e.set_mean_speed(0.41);
  e.set_speed_error(0.01);
  e.set_steps(9);
  e.set_scuffs(2);
  e.set_fall_reason("pitch");
  e.set_energy_j(12.0);
  e.set_distance_m(2.9);
  e.set_abort_reason("left over");
  pb::EpisodeOutcome o;
  DeriveScalars(e, &o);
  const auto* view = pb::EpisodeOutcome::descriptor();
  for (int i = 0; i < view->field_count(); ++i) {
    const auto* f = view->field(i);
    EXPECT_NE(pb::EpisodeResult::descriptor()->FindFieldByName(f->name()), nullptr)
        << "EpisodeOutcome." << f->name() << " has no figure of its name in EpisodeResult";
    EXPECT_TRUE(o.GetReflection()->HasField(o, f)) << f->name();
  }
  EXPECT_EQ(o.steps(), 9);
  EXPECT_EQ(o.fall_reason(), "pitch");
  EXPECT_DOUBLE_EQ(o.distance_m(), 2.9);
}

// Integers narrow into the view's int32 and refuse what does not fit; a shared name whose types
// differ is a schema mistake, named.
TEST(ResultsWriter, DeriveScalarsNarrowsCountsAndRefusesMismatchedTypes) {
  pb::StageResult d;
  d.set_best_generation(12);
  pb::RobustResults r;
  DeriveScalars(d, &r);
  EXPECT_EQ(r.best_generation(), 12);
  d.set_best_generation(int64_t{1} << 40);
  EXPECT_THROW(DeriveScalars(d, &r), std::range_error);
  pb::SensitivityCase sc;  // gain: an index, where the view's gain is a name
  pb::SensitivityResults s;
  try {
    DeriveScalars(sc, &s);
    ADD_FAILURE() << "no error for SensitivityCase.gain";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("SensitivityResults.gain"), std::string::npos) << e.what();
  }
}

TEST(ResultsWriter, CsvHeaderNamesTheGainsOrTheCoordinates) {
  pb::JobConfig episode;
  episode.set_objective(pb::OBJECTIVE_EPISODE);
  EXPECT_EQ(CsvHeader(episode),
            "speed,kind,generation,index,scenario,task_id,k_fc,k_fp,k_hip,k_knee,cost,told_cost,"
            "cot,mean_speed,speed_error,fell,walking,steps,scuffs,error\n");
  pb::JobConfig sphere;
  sphere.set_objective(pb::OBJECTIVE_SPHERE);
  sphere.mutable_search()->add_initial(1.0);
  sphere.mutable_search()->add_initial(2.0);
  EXPECT_EQ(CsvHeader(sphere),
            "speed,kind,generation,index,scenario,task_id,x0,x1,cost,told_cost,cot,mean_speed,"
            "speed_error,fell,walking,steps,scuffs,error\n");
}

TEST(ResultsWriter, CsvRowHasSeventeenDigitsAndNoStrayCommas) {
  pb::Task t;
  t.set_task_id(7);
  t.add_x(0.1);
  t.add_x(2.0);
  pb::Result r;
  r.set_cost(1.0 / 3.0);
  r.set_error("bad, very\nbad");
  EXPECT_EQ(CsvRow(0.4, "cma", 3, 5, t, r, std::numeric_limits<double>::infinity()),
            "0.40000000000000002,cma,3,5,,7,0.10000000000000001,2,0.33333333333333331,inf,"
            ",,,,,,,bad; very bad\n");
}

TEST(ResultsWriter, ResultsJsonListsTheFinishedStagesBySpeed) {
  pb::SweepCheckpoint s;
  s.mutable_config()->set_job_id("j");
  s.mutable_config()->set_objective(pb::OBJECTIVE_EPISODE);
  s.mutable_config()->set_seed(3);
  for (double speed : {0.5, 0.3}) {
    pb::StageResult* d = s.add_done();
    d->set_speed(speed);
    for (double v : {0.1, 0.2, 100.0, 110.0}) d->add_best_x(v);
    d->mutable_best()->set_cost(4.5);
    d->mutable_best()->mutable_episode()->set_walking(true);
    d->set_stop_name("max_evaluations");
  }
  const std::string json = ResultsJson(s);
  // Protobuf's JSON printer: the message reads back, the speeds sorted, the gains by name.
  pb::ResultsFile back;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(json, &back).ok()) << json;
  EXPECT_EQ(back.job_id(), "j");
  EXPECT_EQ(back.objective(), pb::OBJECTIVE_EPISODE);
  EXPECT_EQ(back.seed(), 3u);
  ASSERT_EQ(back.speeds_size(), 2);
  EXPECT_EQ(back.speeds(0).speed(), 0.3);
  EXPECT_EQ(back.speeds(1).speed(), 0.5);
  EXPECT_LT(json.find("\"speed\": 0.3"), json.find("\"speed\": 0.5"));
  const auto& gains = back.speeds(0).gains().struct_value().fields();
  ASSERT_EQ(gains.size(), 4u);
  EXPECT_EQ(gains.at("k_fc").number_value(), 0.1);
  EXPECT_EQ(gains.at("k_knee").number_value(), 110.0);
  // The keys in the gains' order (control/gains.h), proto field names.
  EXPECT_LT(json.find("\"k_fc\": 0.1"), json.find("\"k_fp\": 0.2"));
  EXPECT_LT(json.find("\"k_fp\": 0.2"), json.find("\"k_hip\": 100"));
  EXPECT_LT(json.find("\"k_hip\": 100"), json.find("\"k_knee\": 110"));
  EXPECT_TRUE(back.speeds(0).walking());
  EXPECT_NE(json.find("\"walking\": true"), std::string::npos);
  EXPECT_NE(json.find("\"stop_reason\""), std::string::npos);
  EXPECT_EQ(json.back(), '\n');
  EXPECT_EQ(ResultsJson(s), json);
}

TEST(ResultsWriter, AbsentFiguresHaveNoValue) {
  pb::SweepCheckpoint s;
  s.mutable_config()->set_objective(pb::OBJECTIVE_SPHERE);
  pb::StageResult* d = s.add_done();
  for (double v : {1.5, -2.0}) d->add_best_x(v);
  d->mutable_best()->set_cost(0.25);
  d->mutable_initial()->set_cost(std::numeric_limits<double>::infinity());
  pb::ResultsFile back;
  const std::string json = ResultsJson(s);
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(json, &back).ok()) << json;
  // An analytic point: its coordinates as a list, a cost and no episode figures.
  const pb::SpeedResults& e = back.speeds(0);
  ASSERT_EQ(e.gains().list_value().values_size(), 2);
  EXPECT_EQ(e.gains().list_value().values(1).number_value(), -2.0);
  EXPECT_EQ(e.cost(), 0.25);
  EXPECT_FALSE(e.has_cot() || e.has_fell() || e.has_walking());
  EXPECT_EQ(json.find("\"cot\""), std::string::npos) << json;
  // A non-finite figure is absent, never "Infinity" or "NaN".
  EXPECT_TRUE(e.has_hand_tuned());
  EXPECT_FALSE(e.hand_tuned().has_cost());
  EXPECT_EQ(json.find("Infinity"), std::string::npos) << json;
}

TEST(ResultsWriter, RobotStageMeansOverNoWalkingTrialHaveNoValue) {
  pb::RobotStageResult r;
  r.set_speed(0.6);
  r.mutable_sim_nominal()->set_cot(0.2);
  r.mutable_sim_nominal()->set_walking(true);
  r.add_trials()->mutable_episode()->set_walking(false);
  r.set_robot_cot_mean(std::numeric_limits<double>::quiet_NaN());
  const pb::RobotStageResults o = RobotResults(r);
  EXPECT_FALSE(o.has_robot_cot_mean());
  EXPECT_EQ(o.sim_cot(), 0.2);
  EXPECT_EQ(o.trials_run(), 1);
  EXPECT_FALSE(o.trials(0).episode().walking());
  pb::SweepCheckpoint s;
  *s.add_robot() = r;
  const std::string json = ResultsJson(s);
  EXPECT_NE(json.find("\"sim_cot\""), std::string::npos) << json;
  EXPECT_EQ(json.find("\"robot_cot_mean\""), std::string::npos) << json;
  EXPECT_EQ(json.find("NaN"), std::string::npos) << json;
}

// results.json lists each robot trial's trace files in the run directory, the aborted trials'
// too.
TEST(ResultsWriter, RobotTrialsListTheirTraceFilesAbortedOnesToo) {
  pb::RobotStageResult r;
  r.set_speed(0.4);
  pb::Result* t = r.add_trials();
  t->set_worker_id("robot-0");
  t->set_trace_file("robot-traces/trial_12_1.csv");
  t->mutable_trace()->set_rows(7000);
  t->mutable_trace()->set_row_stride(1);
  t->mutable_episode()->set_walking(true);
  pb::Result* a = r.add_aborted_trials();
  *a = *t;
  a->set_trace_file("robot-traces/trial_12_0.csv");
  a->mutable_episode()->set_aborted(true);
  a->mutable_episode()->set_abort_reason("Read: timeout: no fresh state");
  const pb::RobotStageResults o = RobotResults(r);
  ASSERT_EQ(o.trials_size(), 1);
  EXPECT_EQ(o.trials(0).trace(), "robot-traces/trial_12_1.csv");
  EXPECT_EQ(o.trials(0).events(), "robot-traces/trial_12_1_events.csv");
  EXPECT_EQ(o.trials(0).trace_rows(), 7000);
  EXPECT_EQ(o.trials(0).trace_row_stride(), 1);
  ASSERT_EQ(o.aborted_trials_size(), 1);
  EXPECT_EQ(o.aborted_trials(0).events(), "robot-traces/trial_12_0_events.csv");
  EXPECT_TRUE(o.aborted_trials(0).episode().aborted());
  EXPECT_EQ(o.trials_run(), 1);  // the aborted attempt is not a trial run
  pb::SweepCheckpoint s;
  *s.add_robot() = r;
  const std::string json = ResultsJson(s);
  EXPECT_NE(json.find("\"aborted_trials\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"trace_row_stride\": 1"), std::string::npos) << json;
  EXPECT_NE(json.find("no fresh state"), std::string::npos) << json;
}

}  // namespace
}  // namespace ramone::coordinator
