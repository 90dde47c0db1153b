#include "coordinator/job_config.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <string>

#include "control/gait_design.h"
#include "sim/model_params.h"
#include "spdlog/fmt/fmt.h"
#include "tests/proto/bad_values.h"

namespace ramone::coordinator {
namespace {

JobDefaults Hand() {
  JobDefaults d;
  d.episode_initial = {0.1, 0.1, 120, 120};
  d.episode.set_duration_s(7.0);
  return d;
}

void ExpectError(const std::string& text, const std::string& field, const JobDefaults& d = Hand()) {
  try {
    ResolveJobConfig(ParseJobConfig(text, "job"), d);
    FAIL() << "expected an error naming " << field;
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << text << ": " << e.what();
  }
}

TEST(JobConfigTest, TheGaitLibraryIsRecordedAndAnotherOneRefused) {
  JobDefaults d = Hand();
  d.gait_library = "fnv1a64:00000000000000aa";
  const pb::JobConfig r = ResolveJobConfig(ParseJobConfig("", "job"), d);
  EXPECT_EQ(r.gait_library(), "fnv1a64:00000000000000aa");
  EXPECT_NE(ToTextproto(r).find("gait_library: \"fnv1a64:00000000000000aa\""), std::string::npos);
  // The same library again resolves; another one is refused, naming the field.
  EXPECT_EQ(ResolveJobConfig(r, d).SerializeAsString(), r.SerializeAsString());
  ExpectError("gait_library: \"fnv1a64:00000000000000bb\"", "gait_library", d);
  EXPECT_NO_THROW(CheckGaitLibrary(r, d.gait_library));
  EXPECT_THROW(CheckGaitLibrary(r, "fnv1a64:00000000000000bb"), ConfigError);
  EXPECT_THROW(CheckGaitLibrary(r, ""), ConfigError);  // this build has none
  // A run from before the hash was recorded has nothing to compare.
  pb::JobConfig old = r;
  old.clear_gait_library();
  EXPECT_NO_THROW(CheckGaitLibrary(old, "fnv1a64:00000000000000bb"));
  ExpectError(
      "objective: OBJECTIVE_SPHERE search { initial: [1, 1] lower: [0.5, 0.5] upper: [2, 2] } "
      "gait_library: \"x\"",
      "gait_library", d);
}

TEST(JobConfigTest, EmptyEpisodeJobTakesThePapersDefaults) {
  const pb::JobConfig r = ResolveJobConfig(ParseJobConfig("", "job"), Hand());
  EXPECT_EQ(r.objective(), pb::OBJECTIVE_EPISODE);
  EXPECT_EQ(r.seed(), 1u);
  ASSERT_EQ(r.speeds_size(), 10);
  const double order[] = {0.4, 0.3, 0.2, 0.1, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0};
  for (int i = 0; i < 10; ++i) EXPECT_EQ(r.speeds(i), order[i]);
  ASSERT_EQ(r.search().initial_size(), 4);
  EXPECT_EQ(r.search().initial(2), 120.0);
  EXPECT_EQ(r.search().transform(), pb::TRANSFORM_LOG);
  EXPECT_EQ(r.cmaes().lambda(), 8);  // 4 + floor(3 ln 4)
  EXPECT_EQ(r.cmaes().mu(), 4);
  EXPECT_DOUBLE_EQ(r.cmaes().sigma0(), 0.3);
  EXPECT_EQ(r.stop().max_evaluations(), 16000);
  EXPECT_TRUE(r.evaluate_initial());
  EXPECT_DOUBLE_EQ(r.episode().duration_s(), 7.0);
  EXPECT_TRUE(r.cmaes().active());  // active CMA is the episode jobs' default
  EXPECT_EQ(r.search().bound_handling(), pb::BOUND_TRANSFORM);
  EXPECT_FALSE(r.search().has_bound_penalty());
  EXPECT_FALSE(r.has_robustness());
  // Resolving twice changes nothing: the written config reproduces the run.
  EXPECT_EQ(ResolveJobConfig(r, Hand()).SerializeAsString(), r.SerializeAsString());
  EXPECT_EQ(ParseJobConfig(ToTextproto(r), "dump").SerializeAsString(), r.SerializeAsString());
}

JobDefaults WithModel() {
  JobDefaults d = Hand();
  d.model.set_main_body_mass(6.54);
  d.model.set_friction(1.0);
  d.model.mutable_knee()->set_c_lim(0.0707);
  d.check_model = [](const pb::ModelParams& m) {
    if (!(m.friction() >= 0)) throw std::invalid_argument("model params: friction must be >= 0");
  };
  return d;
}

TEST(JobConfigTest, ModelIsResolvedOverTheDefaultsAndChecked) {
  const pb::JobConfig r = ResolveJobConfig(ParseJobConfig(R"pb(
                                                            model {
                                                              friction: 0.6
                                                              knee { motor_power: 1500 }
                                                            }
                                                          )pb",
                                                          "job"),
                                           WithModel());
  ASSERT_TRUE(r.has_model());
  EXPECT_DOUBLE_EQ(r.model().friction(), 0.6);               // set: overrides
  EXPECT_DOUBLE_EQ(r.model().main_body_mass(), 6.54);        // unset: the default
  EXPECT_DOUBLE_EQ(r.model().knee().motor_power(), 1500.0);  // nested fields merge
  EXPECT_DOUBLE_EQ(r.model().knee().c_lim(), 0.0707);
  EXPECT_EQ(ResolveJobConfig(r, WithModel()).SerializeAsString(), r.SerializeAsString());
  // No model section: exactly the defaults.
  const pb::JobConfig d = ResolveJobConfig(ParseJobConfig("", "job"), WithModel());
  EXPECT_EQ(d.model().SerializeAsString(), WithModel().model.SerializeAsString());
  ExpectError("model { friction: -1 }", "model.friction = -1 is outside [0, 10]", WithModel());
  ExpectError(R"pb(objective: OBJECTIVE_SPHERE
                   search {
                     initial: [ 1 ]
                     lower: [ 0.5 ]
                     upper: [ 2 ]
                   }
                   model { friction: 0.5 })pb",
              "model: only the episode objective", WithModel());
}

TEST(JobConfigTest, OverridesMergeAndStagesGetTheirOwnSeed) {
  const pb::JobConfig r = ResolveJobConfig(ParseJobConfig(R"pb(
                                                            speeds: [ 0.4, 0.3 ]
                                                            cmaes { sigma0: 0.2 lambda: 12 }
                                                            stop { max_evaluations: 500 }
                                                            speed_overrides {
                                                              speed: 0.3
                                                              cmaes { sigma0: 0.1 }
                                                              stop { max_evaluations: 100 }
                                                            }
                                                          )pb",
                                                          "job"),
                                           Hand());
  const StageSettings a = StageFor(r, 0), b = StageFor(r, 1);
  EXPECT_DOUBLE_EQ(a.sigma0, 0.2);
  EXPECT_DOUBLE_EQ(b.sigma0, 0.1);
  EXPECT_EQ(a.params.lambda, 12);
  EXPECT_EQ(b.params.lambda, 12);
  EXPECT_EQ(a.stop.max_evaluations, 500);
  EXPECT_EQ(b.stop.max_evaluations, 100);
  EXPECT_NE(a.seed, b.seed);
  EXPECT_EQ(StageFor(r, 1).seed, b.seed);
}

TEST(JobConfigTest, BadConfigsNameTheField) {
  ExpectError("speeds: [0.4, -0.1]", "speeds[1]");
  ExpectError("speeds: [0.4, 0.4]", "speeds[1]");
  ExpectError("speed_overrides { speed: 0.45 }", "speed_overrides[0].speed");
  ExpectError("cmaes { sigma0: 0 }", "cmaes.sigma0");
  ExpectError("cmaes { lambda: 1 }", "cmaes.lambda");
  ExpectError("stop { max_evaluations: 0 }", "stop.max_evaluations");
  ExpectError("speeds: [0.4] speed_overrides { speed: 0.4 stop { tol_fun: -1 } }",
              "speed_overrides[0].stop.tol_fun");
  ExpectError("search { lower: [0, 0.1, 1, 1] }", "search.lower[0]");
  ExpectError("search { initial: [1, 1, 1] }", "search.");
  ExpectError("objective: OBJECTIVE_SPHERE", "search.initial");
  ExpectError("", "search.initial", JobDefaults{});
  ExpectError("job_id: \"\"", "job_id");
}

TEST(JobConfigTest, EveryValueOutsideItsRowIsRefusedNamingTheField) {
  // Below, above, NaN and infinity of every numeric field of a job config (the model, the
  // episode and robustness included), as text through the parser and the resolver; each alone
  // in a config whose every other number is inside its row. Rows: proto/field_ranges.cc; that
  // every numeric field has one: tests/proto/field_ranges_test.cc.
  const auto good = test::GoodMessage(pb::JobConfig::descriptor());
  int checked = 0;
  for (const test::BadValue& bad : test::BadValuesOf(pb::JobConfig::descriptor())) {
    pb::JobConfig m;
    m.CopyFrom(*good);
    test::SetBadValue(&m, bad);
    const std::string text = ToTextproto(m);
    try {
      ResolveJobConfig(ParseJobConfig(text, "job"), WithModel());
      ADD_FAILURE() << bad.name << " " << bad.kind << " accepted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(bad.name + " = "), std::string::npos)
          << bad.name << " " << bad.kind << ": " << e.what();
    }
    ++checked;
  }
  EXPECT_GT(checked, 300);
}

TEST(JobConfigTest, OutOfRangeValuesAreRefusedNamingTheField) {
  ExpectError("cmaes { lambda: 10000000 }", "cmaes.lambda = 10000000 is outside [2, 10000]");
  ExpectError("speeds: [100]", "speeds[0] = 100 is outside [0.05, 1.5] m/s");
  ExpectError("speeds: [5]", "speeds[0] = 5 is outside [0.05, 1.5] m/s");  // as ramone-episode
  ExpectError("cmaes { sigma0: 1e300 }", "cmaes.sigma0");
  ExpectError("cmaes { sigma0: nan }", "cmaes.sigma0");
  ExpectError("cmaes { mu: -3 }", "cmaes.mu");
  ExpectError("stop { max_evaluations: 100000000000 }", "stop.max_evaluations");
  ExpectError("stop { max_condition: inf }", "stop.max_condition");
  ExpectError("stop { target_cost: -inf }", "stop.target_cost");
  ExpectError("episode { duration_s: -1 }", "episode.duration_s = -1 is outside (0, 600] s");
  ExpectError("episode { duration_s: nan }", "episode.duration_s");
  ExpectError("episode { duration_s: 1e9 }", "episode.duration_s");
  ExpectError("episode { stall_time_s: 0 }", "episode.stall_time_s");
  ExpectError("episode { min_steps: 0 }", "episode.min_steps");
  ExpectError("episode { max_pitch_rad: 4 }", "episode.max_pitch_rad");
  ExpectError("search { bound_penalty: 1e300 }", "search.bound_penalty");
  ExpectError("search { upper: [1, 1, 1, 1e13] }", "search.upper[3]");
  ExpectError("objective: 77", "objective = 77");
  ExpectError("search { transform: 9 }", "search.transform = 9");
  ExpectError("speeds: [0.4] speed_overrides { speed: 0.4 cmaes { lambda: 20000 } }",
              "speed_overrides[0].cmaes.lambda");
  std::string many = "speeds: [";
  for (int i = 1; i <= 101; ++i) many += fmt::format("{}{}", i > 1 ? ", " : "", i * 0.01);
  ExpectError(many + "]", "speeds has 101 entries");
  // The episode section is checked for analytic jobs too, where it is unused.
  ExpectError(
      "objective: OBJECTIVE_SPHERE search { initial: [1] lower: [0] upper: [2] transform: "
      "TRANSFORM_LINEAR } episode { duration_s: -1 }",
      "episode.duration_s");
  // The edges are inside.
  EXPECT_NO_THROW(ResolveJobConfig(
      ParseJobConfig("speeds: [1.5] cmaes { lambda: 2 mu: 1 } episode { duration_s: 600 }", "job"),
      Hand()));
}

TEST(JobConfigTest, EmptyFilesAndDirectoriesAreRefused) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("ramone_job_config_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  EXPECT_THROW(LoadJobConfig(dir.string()), ConfigError);
  for (const char* text : {"", "\n  \n", "# only a comment\n"}) {
    std::ofstream(dir / "empty.textproto") << text;
    try {
      LoadJobConfig((dir / "empty.textproto").string());
      ADD_FAILURE() << "accepted '" << text << "'";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("--config"), std::string::npos) << e.what();
    }
  }
  std::ofstream(dir / "one.textproto") << "seed: 3\n";
  EXPECT_EQ(LoadJobConfig((dir / "one.textproto").string()).seed(), 3u);
  std::filesystem::remove_all(dir);
}

TEST(JobConfigTest, SyntaxErrorsCarryLineAndColumn) {
  try {
    ParseJobConfig("seed: 1\nspeedz: [0.4]\n", "job.textproto");
    FAIL();
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("job.textproto"), std::string::npos) << what;
    EXPECT_NE(what.find("line 2"), std::string::npos) << what;
    EXPECT_NE(what.find("speedz"), std::string::npos) << what;
  }
  EXPECT_THROW(LoadJobConfig("/nonexistent/job.textproto"), ConfigError);
}

TEST(JobConfigTest, OptimiserSettingsThatCannotWorkAreRefused) {
  ExpectError("search { bound_handling: BOUND_PENALTY bound_penalty: 0 }", "search.bound_penalty");
  ExpectError("search { bound_handling: BOUND_PENALTY }", "search.bound_penalty");
  ExpectError("search { bound_penalty: 1e4 }", "search.bound_penalty");  // transform: unused
  ExpectError("cmaes { lambda: 8 mu: 9 }", "cmaes.mu");
  ExpectError("cmaes { lambda: 8 mu: 0 }", "cmaes.mu");
  for (int mu : {1, 2, 6, 8}) {
    const pb::JobConfig r = ResolveJobConfig(
        ParseJobConfig("cmaes { lambda: 8 mu: " + std::to_string(mu) + " }", "job"), Hand());
    EXPECT_EQ(r.cmaes().mu(), mu);
  }
  const pb::JobConfig analytic = ResolveJobConfig(
      ParseJobConfig("objective: OBJECTIVE_SPHERE search { initial: [1] lower: [0] upper: [2] "
                     "transform: TRANSFORM_LINEAR }",
                     "job"),
      {});
  EXPECT_FALSE(analytic.cmaes().active());  // the tutorial's plain default off episodes
}

TEST(JobConfigTest, RobustnessIsResolvedAndChecked) {
  const pb::JobConfig r =
      ResolveJobConfig(ParseJobConfig("robustness { scenarios: 5 }", "job"), Hand());
  EXPECT_EQ(r.robustness().scenarios(), 5);
  EXPECT_EQ(r.robustness().validation_scenarios(), 64);
  EXPECT_EQ(ResolveJobConfig(r, Hand()).SerializeAsString(), r.SerializeAsString());
  ExpectError("robustness { scenarios: 0 }", "robustness.scenarios");
  ExpectError("robustness { friction { min: 2 max: 1 } }", "robustness.friction");
  ExpectError("robustness { validation_duration_s: -1 }", "robustness.validation_duration_s");
  ExpectError(
      "objective: OBJECTIVE_SPHERE search { initial: [1] lower: [0] upper: [2] transform: "
      "TRANSFORM_LINEAR } robustness {}",
      "robustness");
}

TEST(JobConfigTest, TheFinalSelectionIsResolvedAndBadValuesRefusedNamingTheField) {
  // Off unless asked for: nothing is added to a config without it.
  const pb::JobConfig off = ResolveJobConfig(ParseJobConfig("robustness { }", "job"), Hand());
  EXPECT_FALSE(off.robustness().has_selection_scenarios());
  EXPECT_FALSE(off.robustness().has_selection_points());
  const pb::JobConfig on =
      ResolveJobConfig(ParseJobConfig("robustness { selection_scenarios: 32 }", "job"), Hand());
  EXPECT_EQ(on.robustness().selection_scenarios(), 32);
  EXPECT_EQ(on.robustness().selection_points(), 8);
  EXPECT_EQ(ResolveJobConfig(on, Hand()).SerializeAsString(), on.SerializeAsString());
  ExpectError("robustness { selection_scenarios: -1 }",
              "robustness.selection_scenarios = -1 is outside [0, 4096]");
  ExpectError("robustness { selection_scenarios: 16 selection_points: -2 }",
              "robustness.selection_points = -2 is outside [1, 256]");
  ExpectError("robustness { selection_scenarios: 16 selection_points: 0 }",
              "robustness.selection_points = 0");
  // A number of points without the selection would do nothing.
  ExpectError("robustness { selection_points: 4 }", "robustness.selection_points");
  ExpectError("robustness { selection_scenarios: 0 selection_points: 4 }",
              "robustness.selection_scenarios > 0");
}

}  // namespace
}  // namespace ramone::coordinator

namespace ramone::coordinator {
namespace {

JobDefaults DesignDefaults() {
  JobDefaults d = Hand();
  d.model = sim::ToProto(sim::ModelParams{});
  d.gait_library = "fnv1a64:00000000000000aa";
  d.library_design = [](double speed) -> std::optional<pb::GaitDesign> {
    if (speed != 0.5) return std::nullopt;
    pb::GaitDesign g = control::DefaultDesign(0.5);
    g.set_pitch(-0.2);
    g.set_swing_knee_lift(5.0);  // outside the box: clamped to its bound
    return g;
  };
  return d;
}

TEST(JobConfigTest, GaitDesignResolvesItsBoxScoringAndLibraryStarts) {
  const pb::JobConfig r =
      ResolveJobConfig(ParseJobConfig(R"pb(
                                        objective: OBJECTIVE_GAIT_DESIGN
                                        speeds: [ 0.4, 0.5 ]
                                        gait_design { start_from_library: true }
                                        speed_overrides {
                                          speed: 0.4
                                          gait_design { gains: [ 0.1, 0.4, 120, 120 ] }
                                        })pb",
                                      "job"),
                       DesignDefaults());
  ASSERT_EQ(r.search().initial_size(), control::kDesignDim);
  EXPECT_EQ(r.search().transform(), pb::TRANSFORM_LINEAR);
  EXPECT_EQ(r.search().bound_handling(), pb::BOUND_PENALTY);
  EXPECT_DOUBLE_EQ(r.search().bound_penalty(), 100.0);
  EXPECT_DOUBLE_EQ(r.cmaes().sigma0(), 0.15);
  EXPECT_EQ(r.gait_library(), "fnv1a64:00000000000000aa");  // recorded, as for episodes
  EXPECT_FALSE(r.gait_design().from_standing());
  ASSERT_TRUE(r.has_model());
  // The job's scoring: the defaults; start_from_library resolved away into starts.
  EXPECT_EQ(r.gait_design().gains_size(), 4);
  EXPECT_DOUBLE_EQ(r.gait_design().not_walking_penalty(), 50.0);
  EXPECT_DOUBLE_EQ(r.gait_design().min_clearance_m(), 0.025);
  EXPECT_DOUBLE_EQ(r.gait_design().clearance_penalty(), 1000.0);
  EXPECT_FALSE(r.gait_design().has_start_from_library());
  // 0.4 has no library design: the neighbour rule; its override's gains are the stage's.
  const StageSettings s04 = StageFor(r, 0);
  EXPECT_TRUE(s04.start.empty());
  EXPECT_DOUBLE_EQ(s04.gait_design.gains(1), 0.4);
  EXPECT_DOUBLE_EQ(s04.gait_design.not_walking_penalty(), 50.0);
  // 0.5 starts at the library's design in unit coordinates, clamped into the box.
  const StageSettings s05 = StageFor(r, 1);
  ASSERT_EQ(s05.start.size(), static_cast<std::size_t>(control::kDesignDim));
  const control::DesignBox box = control::DesignBoxFor(0.5);
  EXPECT_NEAR(s05.start[0], (-0.2 - box.lower[0]) / (box.upper[0] - box.lower[0]), 1e-12);
  EXPECT_DOUBLE_EQ(s05.start[4], 1.0);
  EXPECT_DOUBLE_EQ(s05.gait_design.gains(1), 0.1);
  // Resolving the resolved config again changes nothing (a resume's check).
  EXPECT_EQ(ResolveJobConfig(r, DesignDefaults()).SerializeAsString(), r.SerializeAsString());
}

TEST(JobConfigTest, GaitDesignRefusesWhatItCannotRun) {
  const JobDefaults d = DesignDefaults();
  ExpectError(
      "objective: OBJECTIVE_GAIT_DESIGN search { initial: [ 0.5 ] lower: [ 0 ] upper: "
      "[ 1 ] }",
      "search.initial: a gait design has 10 parameters", d);
  ExpectError("objective: OBJECTIVE_GAIT_DESIGN gait_design { gains: [ 1, 2 ] }",
              "gait_design.gains", d);
  ExpectError(
      "objective: OBJECTIVE_GAIT_DESIGN speeds: [ 0.4 ] speed_overrides { speed: 0.4 "
      "gait_design { not_walking_penalty: -1 } }",
      "speed_overrides[0].gait_design.not_walking_penalty", d);
  ExpectError("objective: OBJECTIVE_GAIT_DESIGN gait_library: \"fnv1a64:00000000000000bb\"",
              "gait_library: the run uses gait library fnv1a64:00000000000000bb", d);
  ExpectError("objective: OBJECTIVE_GAIT_DESIGN robustness { scenarios: 2 }",
              "robustness: only the episode objective", d);
  ExpectError("gait_design { not_walking_penalty: 1 }",
              "gait_design: only the gait design objective", d);
  ExpectError("speeds: [ 0.4 ] speed_overrides { speed: 0.4 start: [ 0.1, 0.1, 120 ] }",
              "speed_overrides[0].start has 3 values", d);
  ExpectError("speeds: [ 0.4 ] speed_overrides { speed: 0.4 start: [ 0.1, 0.1, 120, 1e5 ] }",
              "speed_overrides[0].start[3]", d);
}

TEST(JobConfigTest, CodesignExtendsTheSearchByOneScalePerParameter) {
  const pb::JobConfig r = ResolveJobConfig(
      ParseJobConfig("codesign { parameters: [\"step_length\", \"pitch\"] }", "job"), Hand());
  ASSERT_EQ(r.search().initial_size(), 6);
  EXPECT_EQ(r.search().initial(4), 1.0);
  EXPECT_EQ(r.search().lower(5), kDefaultScaleLower);
  EXPECT_EQ(r.search().upper(5), kDefaultScaleUpper);
  EXPECT_EQ(r.cmaes().lambda(), 4 + static_cast<int>(3 * std::log(6.0)));
  ExpectError("codesign { parameters: [\"lean\"] }", "codesign.parameters[0]");
  ExpectError("codesign { parameters: [\"pitch\", \"pitch\"] }", "codesign.parameters[1]");
  ExpectError("codesign { }", "codesign.parameters");
  ExpectError("codesign { parameters: [\"pitch\"] } search { initial: [0.1, 0.1, 120, 120] }",
              "search.initial");
  ExpectError(
      "objective: OBJECTIVE_SPHERE search { initial: [1, 1] lower: [0.5, 0.5] upper: [2, 2] } "
      "codesign { parameters: [\"pitch\"] }",
      "codesign");
  // The start push is searched as a scale of the episode's: with the episode's off, refused.
  ExpectError("codesign { parameters: [\"pitch\", \"start_push\"] }", "episode.start_push > 0");
  const pb::JobConfig push = ResolveJobConfig(
      ParseJobConfig("episode { start_push: 2.5 } codesign { parameters: [\"start_push\", "
                     "\"start_push_phase\"] }",
                     "job"),
      Hand());
  EXPECT_EQ(push.search().initial_size(), 6);
  // So is the start lean.
  ExpectError("episode { start_push: 2.5 } codesign { parameters: [\"start_lean\"] }",
              "episode.start_lean > 0");
  const pb::JobConfig lean = ResolveJobConfig(
      ParseJobConfig("episode { start_lean: 1 } codesign { parameters: [\"start_lean\"] }", "job"),
      Hand());
  EXPECT_EQ(lean.search().initial_size(), 5);
  // And the step recovery.
  ExpectError("episode { start_push: 2.5 } codesign { parameters: [\"step_recovery\"] }",
              "episode.step_recovery > 0");
  const pb::JobConfig recovery = ResolveJobConfig(
      ParseJobConfig("episode { start_push: 2.5 step_recovery: 1 } codesign { parameters: "
                     "[\"step_recovery\", \"start_push\"] }",
                     "job"),
      Hand());
  EXPECT_EQ(recovery.search().initial_size(), 6);
}

TEST(JobConfigTest, AGaitLibraryFileIsHashedAndRecorded) {
  JobDefaults d = Hand();
  d.gait_library = "fnv1a64:00000000000000aa";
  d.library_hash = [](const std::string& path) -> std::string {
    if (path != "ok.textproto") throw std::runtime_error("cannot read gait library " + path);
    return "fnv1a64:00000000000000cc";
  };
  const pb::JobConfig r =
      ResolveJobConfig(ParseJobConfig("gait_library_file: \"ok.textproto\"", "job"), d);
  EXPECT_EQ(r.gait_library(), "fnv1a64:00000000000000cc");
  EXPECT_NO_THROW(CheckGaitLibrary(r, d.gait_library));  // the file is checked where it is read
  EXPECT_EQ(ResolveJobConfig(r, d).SerializeAsString(), r.SerializeAsString());
  ExpectError("gait_library_file: \"missing.textproto\"", "gait_library_file", d);
  ExpectError("gait_library_file: \"ok.textproto\" gait_library: \"fnv1a64:00000000000000aa\"",
              "gait_library", d);
  ExpectError("gait_library_file: \"\"", "gait_library_file", d);
}

}  // namespace
}  // namespace ramone::coordinator

namespace ramone::coordinator {
namespace {

TEST(JobConfigTest, AnOverridesLambdaBringsItsOwnMu) {
  // n = 4: the job's lambda 8, mu 4. The override's lambda 16 without a mu: mu = 8, not the
  // job's resolved 4.
  const pb::JobConfig r = ResolveJobConfig(
      ParseJobConfig("speeds: [0.4, 0.3] speed_overrides { speed: 0.3 cmaes { lambda: 16 } }",
                     "job"),
      Hand());
  EXPECT_EQ(StageFor(r, 0).params.lambda, 8);
  EXPECT_EQ(StageFor(r, 0).params.mu, 4);
  EXPECT_EQ(StageFor(r, 1).params.lambda, 16);
  EXPECT_EQ(StageFor(r, 1).params.mu, 8);
  EXPECT_EQ(r.speed_overrides(0).cmaes().mu(), 8);  // written resolved
  EXPECT_EQ(ResolveJobConfig(r, Hand()).SerializeAsString(), r.SerializeAsString());
  // lambda 2 with no mu anywhere: mu 1, accepted.
  const pb::JobConfig two = ResolveJobConfig(
      ParseJobConfig("speeds: [0.4, 0.3] speed_overrides { speed: 0.3 cmaes { lambda: 2 } }",
                     "job"),
      Hand());
  EXPECT_EQ(StageFor(two, 1).params.mu, 1);
  // A mu the job sets itself holds for an override's lambda too, and is checked against it.
  const pb::JobConfig own = ResolveJobConfig(
      ParseJobConfig(
          "speeds: [0.4, 0.3] cmaes { mu: 3 } speed_overrides { speed: 0.3 cmaes { lambda: 16 } }",
          "job"),
      Hand());
  EXPECT_EQ(StageFor(own, 1).params.mu, 3);
  ExpectError(
      "speeds: [0.4, 0.3] cmaes { mu: 3 } speed_overrides { speed: 0.3 cmaes { lambda: 2 } }",
      "speed_overrides[0].");
}

TEST(JobConfigTest, TheControlPeriodIsAWholeNumberOfEveryTimeStep) {
  JobDefaults d = WithModel();
  d.model.set_time_step(0.0005);
  ExpectError("episode { control_period_s: 0.0003 }", "episode.control_period_s = 0.0003", d);
  ExpectError("episode { control_period_s: 0.0003 }", "model.time_step", d);
  EXPECT_NO_THROW(
      ResolveJobConfig(ParseJobConfig("episode { control_period_s: 0.001 }", "job"), d));
  // Robust time steps too: 1 ms is 2.5 of 0.4 ms.
  ExpectError("episode { control_period_s: 0.001 } robustness { time_steps: [0.0005, 0.0004] }",
              "robustness.time_steps[1]", d);
  // The time step's own range (where tests/sim's physics checks hold).
  ExpectError("model { time_step: 1e6 }", "model.time_step = 1000000 is outside", d);
  ExpectError("model { time_step: 1e-300 }", "model.time_step", d);
  ExpectError("model { time_step: 0.001 }", "model.time_step", d);
  // Standing episodes run at the robot's 1 ms.
  ExpectError("model { time_step: 0.0003 } robot_validation {}", "model.time_step", d);
}

TEST(JobConfigTest, AnEpisodeSearchBoxStaysWithinTheGainsLimits) {
  ExpectError("search { upper: [1, 2, 2000, 20000] }", "search.upper[3]");
  ExpectError("search { upper: [5, 2, 2000, 2000] }", "k_fc");
  EXPECT_NO_THROW(
      ResolveJobConfig(ParseJobConfig("search { upper: [3, 10, 10000, 10000] }", "job"), Hand()));
}

}  // namespace
}  // namespace ramone::coordinator
