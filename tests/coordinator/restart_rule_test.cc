#include "coordinator/restart_rule.h"

#include <gtest/gtest.h>

#include "coordinator/job_config.h"

namespace ramone::coordinator {
namespace {

pb::JobConfig Job(const std::string& restart) {
  return ResolveJobConfig(ParseJobConfig(R"pb(
                                               job_id: "restart"
                                               speeds: [ 0.4, 0.7 ]
                                               search { initial: [ 0.5, 0.3, 100, 100 ] }
                                               cmaes { lambda: 8 mu: 4 sigma0: 0.3 }
                                               stop { max_evaluations: 200 }
                                             )pb" +
                                             restart,
                                         "restart"),
                          {});
}

pb::StageResult Stage(std::int64_t generations, std::int64_t evaluations, bool walked) {
  pb::StageResult s;
  s.set_speed(0.7);
  s.set_generations(generations);
  s.set_evaluations(evaluations);
  s.set_search_walked(walked);
  return s;
}

TEST(RestartRuleTest, DefaultsAreResolvedOnlyWhenTheSectionIsSet) {
  EXPECT_FALSE(Job("").has_restart());  // a job without it keeps its resolved config
  const pb::RestartConfig r = Job("restart { rule: RESTART_IPOP }").restart();
  EXPECT_EQ(r.rule(), pb::RESTART_IPOP);
  EXPECT_EQ(r.generations(), 5);
  EXPECT_EQ(r.population_factor(), 2.0);
  EXPECT_EQ(r.max_restarts(), 3);
  EXPECT_TRUE(r.on_stop());
  EXPECT_EQ(Job("restart { generations: 2 }").restart().rule(), pb::RESTART_NONE);
}

TEST(RestartRuleTest, BadSettingsAreRefusedNamingTheField) {
  for (const char* bad : {"restart { rule: RESTART_IPOP generations: 0 }",
                          "restart { rule: RESTART_IPOP population_factor: 0.5 }",
                          "restart { rule: RESTART_IPOP max_restarts: -1 }",
                          "restart { rule: RESTART_IPOP max_restarts: 20 }"}) {
    try {
      Job(bad);
      ADD_FAILURE() << "accepted " << bad;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("restart."), std::string::npos) << e.what();
    }
  }
}

TEST(RestartRuleTest, EachRestartMultipliesThePopulationAndDrawsItsOwnSeed) {
  const pb::JobConfig job = Job("restart { rule: RESTART_IPOP }");
  const StageSettings stage = StageFor(job, 1);
  const StageSettings first = SearchSettings(stage, job.restart(), 1);
  const StageSettings second = SearchSettings(stage, job.restart(), 2);
  EXPECT_EQ(SearchSettings(stage, job.restart(), 0).params.lambda, 8);
  EXPECT_EQ(first.params.lambda, 16);
  EXPECT_EQ(first.params.mu, 8);
  EXPECT_EQ(second.params.lambda, 32);
  EXPECT_EQ(second.params.mu, 16);
  EXPECT_EQ(first.params.active, stage.params.active);
  EXPECT_EQ(first.sigma0, stage.sigma0);
  EXPECT_NE(first.seed, stage.seed);
  EXPECT_NE(first.seed, second.seed);
  EXPECT_EQ(first.seed, SearchSettings(stage, job.restart(), 1).seed);  // a pure function
}

TEST(RestartRuleTest, TheRunningSearchGetsWhatIsLeftOfTheStagesBudget) {
  pb::JobConfig job = Job("restart { rule: RESTART_IPOP }");
  job.mutable_stop()->set_max_generations(30);
  pb::StageResult cur = Stage(5, 40, false);
  EXPECT_EQ(RunningSearch(job, 1, cur).stop.max_evaluations, 200);
  pb::StageRestart* r = cur.add_restarts();
  r->set_generation(5);
  r->set_evaluations(40);
  const StageSettings s = RunningSearch(job, 1, cur);
  EXPECT_EQ(s.params.lambda, 16);
  EXPECT_EQ(s.stop.max_evaluations, 160);
  EXPECT_EQ(s.stop.max_generations, 25);
  EXPECT_EQ(GenerationsBefore(cur), 5);
  EXPECT_EQ(EvaluationsBefore(cur), 40);
}

TEST(RestartRuleTest, TriggersOnASearchThatHasNotWalkedAndOnlyThen) {
  const pb::JobConfig job = Job("restart { rule: RESTART_IPOP generations: 3 max_restarts: 2 }");
  const std::optional<StopReason> none;
  const StopReason tol{"tol_fun", "flat"}, budget{"max_evaluations", "spent"};
  // Not before its first 3 generations; then yes, unless it walked.
  EXPECT_FALSE(RestartReason(job, 1, Stage(2, 16, false), 2, none));
  const auto why = RestartReason(job, 1, Stage(3, 24, false), 3, none);
  ASSERT_TRUE(why);
  EXPECT_NE(why->find("first 3 generations"), std::string::npos) << *why;
  EXPECT_FALSE(RestartReason(job, 1, Stage(3, 24, true), 3, none));
  // A local stop of a search that has not walked restarts it; a budget stop does not.
  const auto on_stop = RestartReason(job, 1, Stage(2, 16, false), 2, tol);
  ASSERT_TRUE(on_stop);
  EXPECT_NE(on_stop->find("tol_fun"), std::string::npos) << *on_stop;
  EXPECT_FALSE(RestartReason(job, 1, Stage(3, 24, false), 3, budget));
  EXPECT_FALSE(RestartReason(Job("restart { rule: RESTART_IPOP on_stop: false }"), 1,
                             Stage(2, 16, false), 2, tol));
  // Not past max_restarts, not without a generation of the next search left in the budget.
  pb::StageResult twice = Stage(20, 200 - 64, false);
  twice.add_restarts()->set_generation(3);
  twice.add_restarts()->set_generation(6);
  EXPECT_FALSE(RestartReason(job, 1, twice, 3, none));
  EXPECT_FALSE(RestartReason(job, 1, Stage(3, 200 - 15, false), 3, none));  // 15 < lambda 16
  EXPECT_TRUE(RestartReason(job, 1, Stage(3, 200 - 16, false), 3, none));
  // Off: never.
  EXPECT_FALSE(RestartReason(Job(""), 1, Stage(30, 240, false), 30, tol));
  EXPECT_FALSE(
      RestartReason(Job("restart { rule: RESTART_NONE }"), 1, Stage(30, 240, false), 30, tol));
}

}  // namespace
}  // namespace ramone::coordinator
