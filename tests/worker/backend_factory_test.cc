#include "worker/backend_factory.h"

#include <gtest/gtest.h>

#include <stdexcept>

#include "control/episode_params.h"

namespace ramone::worker {
namespace {

TEST(BackendFactory, MakesOneBackendOfTheKindPerCall) {
  const BackendFactory sim = MakeBackendFactory(pb::BACKEND_SIM);
  const auto a = sim();
  const auto b = sim();
  ASSERT_NE(a, nullptr);
  ASSERT_NE(b, nullptr);
  EXPECT_NE(a.get(), b.get());
  EXPECT_EQ(a->kind(), pb::BACKEND_SIM);
  EXPECT_EQ(MakeBackendFactory(pb::BACKEND_ANALYTIC)()->kind(), pb::BACKEND_ANALYTIC);
  EXPECT_THROW(MakeBackendFactory(pb::BACKEND_ROBOT), std::invalid_argument);
}

TEST(BackendFactory, SimBackendsOfOneFactoryScoreATaskAlike) {
  const BackendFactory sim = MakeBackendFactory(pb::BACKEND_SIM);
  pb::Task t;
  t.set_objective(pb::OBJECTIVE_EPISODE);
  for (double v : {0.1, 0.1, 120.0, 120.0}) t.add_x(v);
  t.set_speed(0.4);
  control::EpisodeParams episode;
  episode.duration_s = 1.0;
  *t.mutable_episode() = control::ToTaskProto(episode);
  *t.mutable_model() = pb::ModelParams{};
  const pb::Result r1 = sim()->Evaluate(t);
  const pb::Result r2 = sim()->Evaluate(t);
  EXPECT_TRUE(r1.error().empty()) << r1.error();
  EXPECT_EQ(r1.cost(), r2.cost());
  EXPECT_EQ(r1.episode().steps(), r2.episode().steps());
}

}  // namespace
}  // namespace ramone::worker
