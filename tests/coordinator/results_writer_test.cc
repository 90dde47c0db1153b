#include "coordinator/results_writer.h"

#include <gtest/gtest.h>

#include <limits>
#include <string>

namespace ramone::coordinator {
namespace {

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
  EXPECT_EQ(json.rfind("{\"job_id\": \"j\", \"objective\": \"OBJECTIVE_EPISODE\", \"seed\": 3", 0),
            0u);
  EXPECT_LT(json.find("\"speed\": 0.29999999999999999"), json.find("\"speed\": 0.5"));
  EXPECT_NE(json.find("\"gains\": {\"k_fc\": 0.10000000000000001, \"k_fp\": 0.20000000000000001, "
                      "\"k_hip\": 100, \"k_knee\": 110}"),
            std::string::npos);
  EXPECT_NE(json.find("\"walking\": true"), std::string::npos);
  EXPECT_EQ(json.substr(json.size() - 4), "\n]}\n");
}

}  // namespace
}  // namespace ramone::coordinator
