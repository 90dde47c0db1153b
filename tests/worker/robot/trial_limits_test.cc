#include "worker/robot/trial_limits.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "control/episode_params.h"
#include "control/gains.h"

namespace ramone::robot {
namespace {

pb::Task Task() {
  pb::Task t;
  const auto g = control::GainValues(control::HandTunedGains());
  for (double v : g) t.add_x(v);
  t.set_speed(0.4);
  control::EpisodeParams e;
  e.start = pb::START_STANDING;
  e.control_period_s = 0.001;
  *t.mutable_episode() = control::ToTaskProto(e);
  return t;
}

// The robot stage's own trials are within the defaults.
TEST(TrialLimitsTest, TheRobotStagesTrialsAreWithinTheDefaults) {
  const TrialLimits l;
  EXPECT_NO_THROW(Validate(l));
  EXPECT_EQ(TrialLimitsRefusal(l, Task()), "");
  pb::Task fast = Task();
  fast.set_speed(1.0);
  EXPECT_EQ(TrialLimitsRefusal(l, fast), "");
}

// The step recovery is off on the robot unless the worker's command line allows it.
TEST(TrialLimitsTest, TheStepRecoveryNeedsTheWorkersLimit) {
  pb::Task t = Task();
  t.mutable_episode()->set_step_recovery(0.5);
  EXPECT_NE(TrialLimitsRefusal(TrialLimits{}, t).find("--max-step-recovery"), std::string::npos);
  TrialLimits lab;
  lab.max_step_recovery = 1.0;
  EXPECT_EQ(TrialLimitsRefusal(lab, t), "");
}

// What issue 20 found accepted: each is refused, naming the field and the option to change.
TEST(TrialLimitsTest, OutOfRangeTasksAreRefusedNeverClipped) {
  const TrialLimits l;
  struct Case {
    const char* name;
    void (*forge)(pb::Task*);
    const char* says;
  };
  const Case cases[] = {
      {"50 m/s", [](pb::Task* t) { t->set_speed(50.0); }, "task.speed 50 m/s"},
      {"NaN speed", [](pb::Task* t) { t->set_speed(std::nan("")); }, "task.speed"},
      {"1e6 s", [](pb::Task* t) { t->mutable_episode()->set_duration_s(1e6); },
       "episode.duration_s 1e+06 s"},
      {"stall 1e6 s", [](pb::Task* t) { t->mutable_episode()->set_stall_time_s(1e6); },
       "episode.stall_time_s"},
      {"hip 1e-6 m", [](pb::Task* t) { t->mutable_episode()->set_min_hip_height_m(1e-6); },
       "episode.min_hip_height_m"},
      {"pitch 3 rad", [](pb::Task* t) { t->mutable_episode()->set_max_pitch_rad(3.0); },
       "episode.max_pitch_rad"},
      {"lean 2 rad", [](pb::Task* t) { t->mutable_episode()->set_start_lean(2.0); },
       "episode.start_lean 2 rad"},
      {"negative lean", [](pb::Task* t) { t->mutable_episode()->set_start_lean(-0.5); },
       "episode.start_lean"},
      {"no lean", [](pb::Task* t) { t->mutable_episode()->clear_start_lean(); }, "not resolved"},
      {"push 3", [](pb::Task* t) { t->mutable_episode()->set_start_push(3.0); },
       "episode.start_push 3 rad is outside [0, 2.5] (--max-start-push)"},
      {"negative push", [](pb::Task* t) { t->mutable_episode()->set_start_push(-1.0); },
       "episode.start_push"},
      {"no push", [](pb::Task* t) { t->mutable_episode()->clear_start_push(); }, "not resolved"},
      {"recovery 0.5", [](pb::Task* t) { t->mutable_episode()->set_step_recovery(0.5); },
       "episode.step_recovery 0.5 is outside [0, 0] (--max-step-recovery)"},
      {"negative recovery", [](pb::Task* t) { t->mutable_episode()->set_step_recovery(-0.1); },
       "episode.step_recovery"},
      {"no recovery", [](pb::Task* t) { t->mutable_episode()->clear_step_recovery(); },
       "not resolved"},
      {"no foot placement", [](pb::Task* t) { t->mutable_episode()->clear_foot_placement(); },
       "not resolved"},
      {"restart 0.2", [](pb::Task* t) { t->mutable_episode()->set_restart_max_speed(0.2); },
       "episode.restart_max_speed 0.2 m/s is outside [0, 0] (--max-restart-speed)"},
      {"no restart", [](pb::Task* t) { t->mutable_episode()->clear_restart_max_speed(); },
       "not resolved"},
      {"gains 1e300", [](pb::Task* t) { t->set_x(2, 1e300); }, "task.x k_hip 1e+300"},
      {"k_fc 5", [](pb::Task* t) { t->set_x(0, 5.0); }, "task.x k_fc"},
      {"negative k_fp", [](pb::Task* t) { t->set_x(1, -0.1); }, "task.x k_fp"},
      {"min steps 1", [](pb::Task* t) { t->mutable_episode()->set_min_steps(1); },
       "episode.min_steps"},
      {"tolerance 100", [](pb::Task* t) { t->mutable_episode()->set_speed_tolerance(100); },
       "episode.speed_tolerance"},
      {"unresolved", [](pb::Task* t) { t->mutable_episode()->clear_stall_time_s(); },
       "not resolved"},
      {"three gains", [](pb::Task* t) { t->mutable_x()->RemoveLast(); }, "four gains"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    pb::Task t = Task();
    c.forge(&t);
    const std::string why = TrialLimitsRefusal(l, t);
    EXPECT_NE(why.find(c.says), std::string::npos) << why;
  }
  // The worker's own configuration moves them.
  TrialLimits wide = l;
  wide.max_duration_s = 60;
  pb::Task long_trial = Task();
  long_trial.mutable_episode()->set_duration_s(45);
  EXPECT_NE(TrialLimitsRefusal(l, long_trial), "");
  EXPECT_EQ(TrialLimitsRefusal(wide, long_trial), "");
}

TEST(TrialLimitsTest, BadLimitsThrowNamingTheOption) {
  auto bad = [](void (*edit)(TrialLimits*), const char* says) {
    TrialLimits l;
    edit(&l);
    try {
      Validate(l);
      ADD_FAILURE() << "accepted: " << says;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
    }
  };
  bad([](TrialLimits* l) { l->min_speed = 2.0; }, "--min-speed");
  bad([](TrialLimits* l) { l->max_gains[3] = std::numeric_limits<double>::infinity(); }, "k_knee");
  bad([](TrialLimits* l) { l->max_duration_s = 1e6; }, "--max-duration");
  bad([](TrialLimits* l) { l->max_stall_time_s = -1; }, "--max-stall-time");
  bad([](TrialLimits* l) { l->min_hip_height_m = 0; }, "--min-hip-height");
  bad([](TrialLimits* l) { l->max_pitch_rad = std::nan(""); }, "--max-pitch");
  bad([](TrialLimits* l) { l->max_start_lean = 3.0; }, "--max-start-lean");
  bad([](TrialLimits* l) { l->max_step_recovery = -1.0; }, "--max-step-recovery");
  bad([](TrialLimits* l) { l->max_start_push = 6.0; }, "--max-start-push");
  bad([](TrialLimits* l) { l->min_gate_walking = 1.5; }, "--gate-min-walking");
}

}  // namespace
}  // namespace ramone::robot
