#include "coordinator/backend_factory.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "control/hzd_controller.h"
#include "coordinator/job_config.h"
#include "coordinator/sweep.h"
#include "proto/textproto.h"

namespace ramone::coordinator {
namespace {

namespace fs = std::filesystem;

std::string Slurp(const fs::path& p) {
  std::string text;
  wire::ReadTextFile(p.string(), &text);
  return text;
}

pb::JobConfig EpisodeJob() {
  JobDefaults d;
  const control::Gains g = control::HandTunedGains();
  d.episode_initial = {g.k_fc, g.k_fp, g.k_hip, g.k_knee};
  return ResolveJobConfig(ParseJobConfig(R"pb(
                                           speeds: [ 0.4, 0.3 ]
                                           stop { max_generations: 2 }
                                           episode { duration_s: 3 }
                                         )pb",
                                         "job"),
                          d);
}

TEST(BackendFactoryTest, MakesTheBackendOfTheObjective) {
  pb::JobConfig analytic;
  analytic.set_objective(pb::OBJECTIVE_SPHERE);
  EXPECT_EQ(MakeBackendFactory(analytic)()->kind(), pb::BACKEND_ANALYTIC);
  EXPECT_EQ(MakeBackendFactory(EpisodeJob())()->kind(), pb::BACKEND_SIM);
}

TEST(BackendFactoryTest, EpisodeSweepIsIdenticalOnOneAndTwoThreads) {
  const pb::JobConfig job = EpisodeJob();
  std::string first;
  for (std::size_t threads : {std::size_t{1}, std::size_t{2}}) {
    const fs::path dir =
        fs::temp_directory_path() /
        ("ramone_episode_sweep_" + std::to_string(::getpid()) + "_" + std::to_string(threads));
    fs::remove_all(dir);
    LocalEvaluator eval(threads, MakeBackendFactory(job));
    const pb::SweepCheckpoint done = Sweep(job, dir, &eval).Run();
    ASSERT_EQ(done.done_size(), 2);
    for (const auto& d : done.done()) {
      EXPECT_TRUE(d.best().has_episode());
      EXPECT_TRUE(d.initial().has_episode());
      EXPECT_EQ(d.evaluations(), 16);
    }
    const std::string csv = Slurp(dir / "evaluations.csv");
    // A speed with any walking evaluation reports walking gains (the stage-best rule).
    for (const auto& d : done.done()) {
      std::istringstream lines(csv);
      std::string line;
      bool any_walks = false;
      std::getline(lines, line);  // header; walking is the 16th column
      while (std::getline(lines, line)) {
        std::vector<std::string> f;
        std::stringstream ls(line);
        for (std::string c; std::getline(ls, c, ',');) f.push_back(c);
        if (f.size() > 15 && std::stod(f[0]) == d.speed() && f[15] == "1") any_walks = true;
      }
      EXPECT_EQ(d.best().episode().walking(), any_walks) << d.speed();
    }
    EXPECT_NE(csv.find("k_fc,k_fp,k_hip,k_knee"), std::string::npos);
    if (first.empty()) {
      first = csv + Slurp(dir / "results.json");
    } else {
      EXPECT_EQ(csv + Slurp(dir / "results.json"), first);
    }
    fs::remove_all(dir);
  }
}

}  // namespace
}  // namespace ramone::coordinator
