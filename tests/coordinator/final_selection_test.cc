#include "coordinator/final_selection.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

namespace ramone::coordinator {
namespace {

pb::ScenarioSummary Summary(int walking, int scenarios, double cost) {
  pb::ScenarioSummary s;
  s.set_walking(walking);
  s.set_scenarios(scenarios);
  s.set_cost_mean(cost);
  return s;
}

// The stage's best becomes x (first coordinate; the rest fixed) from `generation`, measured on
// that generation's set.
void Best(pb::StageResult* stage, double x0, std::int64_t generation, int walking) {
  stage->clear_best_x();
  for (double v : {x0, 0.3, 100.0, 100.0, 1.1}) stage->add_best_x(v);
  stage->set_best_generation(generation);
  stage->set_best_scenario_set(generation < 0 ? 0 : generation);
  *stage->mutable_best_training() = Summary(walking, 4, 10.0 - walking);
  stage->mutable_best()->set_cost(10.0 - walking);
}

std::vector<double> FirstCoordinates(const pb::StageResult& stage) {
  std::vector<double> x;
  for (const pb::BestPoint& p : stage.best_points()) x.push_back(p.x(0));
  return x;
}

TEST(FinalSelectionTest, KeepsTheLastDistinctBestPoints) {
  pb::StageResult stage;
  Best(&stage, 0.5, -1, 1);
  RecordBestPoint(3, &stage);
  ASSERT_EQ(stage.best_points_size(), 1);
  EXPECT_EQ(stage.best_points(0).generation(), -1);
  EXPECT_EQ(stage.best_points(0).x_size(), 5);  // every coordinate, a co-design's scale too
  for (int g = 0; g < 4; ++g) {
    Best(&stage, 0.6 + 0.1 * g, g, 2);
    RecordBestPoint(3, &stage);
  }
  // Five points became best; the last three are kept, oldest first.
  EXPECT_EQ(FirstCoordinates(stage), (std::vector<double>{0.7, 0.8, 0.9}));
  EXPECT_EQ(stage.best_points(2).generation(), 3);

  // The incumbent measured again on a later set: its record follows, its generation stays.
  *stage.mutable_best_training() = Summary(4, 4, 6.0);
  stage.set_best_scenario_set(5);
  RecordBestPoint(3, &stage);
  ASSERT_EQ(stage.best_points_size(), 3);
  EXPECT_EQ(stage.best_points(2).generation(), 3);
  EXPECT_EQ(stage.best_points(2).scenario_set(), 5);
  EXPECT_EQ(stage.best_points(2).training().walking(), 4);

  // An earlier point best again (a restart's start): one record, the latest.
  Best(&stage, 0.8, 6, 3);
  RecordBestPoint(3, &stage);
  EXPECT_EQ(FirstCoordinates(stage), (std::vector<double>{0.7, 0.9, 0.8}));
  EXPECT_EQ(stage.best_points(2).generation(), 6);

  // Two candidates of one generation that beat the best one after the other: one record, the
  // later, so a generation takes one of the kept places.
  Best(&stage, 1.1, 7, 7);
  RecordBestPoint(3, &stage);
  Best(&stage, 1.2, 7, 7);
  RecordBestPoint(3, &stage);
  EXPECT_EQ(FirstCoordinates(stage), (std::vector<double>{0.9, 0.8, 1.2}));
  EXPECT_EQ(stage.best_points(2).generation(), 7);

  EXPECT_THROW(RecordBestPoint(0, &stage), std::invalid_argument);
}

TEST(FinalSelectionTest, PicksTheBetterSummaryAndTiesGoToTheLaterPoint) {
  // Walking fraction first, then the mean cost.
  EXPECT_EQ(PickSelection({Summary(3, 8, 20), Summary(5, 8, 40), Summary(4, 8, 10)}), 1u);
  EXPECT_EQ(PickSelection({Summary(8, 8, 12), Summary(8, 8, 11), Summary(8, 8, 13)}), 1u);
  // Ties: the later point.
  EXPECT_EQ(PickSelection({Summary(6, 8, 12), Summary(6, 8, 12)}), 1u);
  EXPECT_EQ(PickSelection({Summary(6, 8, 11), Summary(6, 8, 12), Summary(6, 8, 11)}), 2u);
  EXPECT_EQ(PickSelection({Summary(2, 8, 1)}), 0u);
  EXPECT_THROW(PickSelection({}), std::invalid_argument);
}

TEST(FinalSelectionTest, ThePickBecomesTheStagesBest) {
  pb::StageResult stage;
  Best(&stage, 0.5, -1, 1);
  RecordBestPoint(8, &stage);
  Best(&stage, 0.6, 2, 3);
  RecordBestPoint(8, &stage);
  Best(&stage, 0.7, 9, 4);
  RecordBestPoint(8, &stage);
  // The middle point walks most of the selection's scenarios.
  TakeSelection({Summary(10, 16, 30), Summary(15, 16, 12), Summary(12, 16, 20)}, 16, &stage);
  EXPECT_EQ(stage.selection().pick(), 1);
  EXPECT_EQ(stage.selection().generation(), 2);
  EXPECT_EQ(stage.selection().scenarios(), 16);
  EXPECT_EQ(stage.best_x(0), 0.6);
  EXPECT_EQ(stage.best_x_size(), 5);
  EXPECT_EQ(stage.best_generation(), 2);
  EXPECT_EQ(stage.best_scenario_set(), 2);
  EXPECT_EQ(stage.best_training().walking(), 3);
  EXPECT_EQ(stage.best().cost(), 7.0);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(stage.best_points(i).selection().scenarios(), 16);
  EXPECT_EQ(stage.best_points(1).selection().walking(), 15);

  EXPECT_THROW(TakeSelection({Summary(1, 16, 1)}, 16, &stage), std::invalid_argument);
}

TEST(FinalSelectionTest, IsOnlyOnWithSelectionScenarios) {
  pb::RobustnessConfig rc;
  EXPECT_FALSE(SelectionOn(rc));
  rc.set_selection_scenarios(0);
  EXPECT_FALSE(SelectionOn(rc));
  rc.set_selection_scenarios(16);
  EXPECT_TRUE(SelectionOn(rc));
}

}  // namespace
}  // namespace ramone::coordinator
