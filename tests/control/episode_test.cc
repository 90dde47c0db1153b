#include "control/episode.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <new>

#include "control/gait_library.h"
#include "control/hzd_controller.h"
#include "control/mock_robot.h"
#include "control/sim_robot.h"
#include "sim/kinematics.h"
#include "sim/simulation.h"
#include "sim/standing.h"

// Counts heap allocations, to show that the step loop allocates nothing.
namespace {
std::atomic<long> g_allocations{0};
}  // namespace

// GCC's -Wmismatched-new-delete takes the free() below, inlined into a delete of memory from the
// operator new above, for a mismatch: both use malloc's heap.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace ramone::control {
namespace {

class EpisodeTest : public ::testing::Test {
 protected:
  sim::Simulation sim{sim::ModelParams{}};
  EpisodeParams params;
  const Gait& Gait04() { return DefaultGaitLibrary().ForSpeed(0.4); }
};

// Records the hip height range and the stance leg at each touchdown, without touching u.
struct Watch {
  double min_y = 1e9, max_y = -1e9;
  static void Observe(void* user, const Sensors& s, int, sim::ActuatorArray*) {
    auto* w = static_cast<Watch*>(user);
    w->min_y = std::min(w->min_y, s.q.y);
    w->max_y = std::max(w->max_y, s.q.y);
  }
};

// Hand-tuned gains at 0.4 m/s walk: no fall, at least six alternating steps, the main body
// up, the speed within 10 %. Height band: the hip never rises above the straight leg on its
// foot (0.200 + 0.2385 + 0.0282 = 0.467 m: no flight) and never sinks below 0.36 m (a stance
// knee bent past about 1.3 rad, a crouch RAMone's gaits never use).
TEST_F(EpisodeTest, HandTunedGainsWalkAt04) {
  Watch w;
  EpisodeHooks hooks;
  hooks.override_commands = &Watch::Observe;
  hooks.user = &w;
  const pb::EpisodeResult r = RunEpisode(&sim, Gait04(), HandTunedGains(), 0.4, params, hooks);
  EXPECT_FALSE(r.fell()) << r.fall_reason() << " at " << r.fall_time();
  EXPECT_GE(r.steps(), 6);
  EXPECT_TRUE(r.walking());
  EXPECT_LE(std::abs(r.speed_error()), 0.04) << "mean speed " << r.mean_speed();
  EXPECT_GT(w.min_y, 0.36);
  EXPECT_LT(w.max_y, 0.467);
  EXPECT_DOUBLE_EQ(r.sim_time(), 7.0);
  EXPECT_GT(r.cot(), 0.0);
  // The cost is the paper's formula on the reported figures.
  EXPECT_DOUBLE_EQ(r.cost(), 30.0 * r.cot() + 1000.0 * r.speed_error() * r.speed_error());
}

TEST_F(EpisodeTest, GainsThatCannotWalkFall) {
  const Gains weak{0.1, 0.1, 0.5, 0.5};
  const pb::EpisodeResult limp = RunEpisode(&sim, Gait04(), weak, 0.4, params);
  EXPECT_TRUE(limp.fell());
  EXPECT_GE(limp.cost(), 100.0);
  EXPECT_FALSE(limp.walking());
  const Gains wrong_sign{HandTunedGains().k_fc, -10.0, HandTunedGains().k_hip,
                         HandTunedGains().k_knee};
  const pb::EpisodeResult wrong = RunEpisode(&sim, Gait04(), wrong_sign, 0.4, params);
  EXPECT_TRUE(wrong.fell());
  EXPECT_GE(wrong.cost(), 100.0);
  EXPECT_FALSE(wrong.walking());
}

// Holds the robot's knees at the pose they had when holding began while both hips bring the
// main body upright (the robot stands on both feet).
struct Hold {
  int after_steps = 0;  // start holding once the controller has counted this many touchdowns
  int touchdowns = 0;
  bool holding = false;
  sim::ActuatorArray pose{};
  double pitch = 0.0;
  static void Apply(void* user, const Sensors& s, int stance, sim::ActuatorArray* u) {
    auto* h = static_cast<Hold*>(user);
    static_cast<void>(stance);
    if (!h->holding && h->touchdowns >= h->after_steps) {
      h->holding = true;
      h->pose = s.q.joint;
      h->pitch = 0.0;  // upright: the COM over the hips, between the feet
    }
    if (!h->holding) return;
    for (int i = 0; i < sim::kNumActuators; ++i) {
      const bool hip = i % 2 == sim::kHip;
      const double r = h->pose[i] + (hip ? s.q.pitch - h->pitch : 0.0);
      const double r_dot = hip ? s.q_dot.pitch : 0.0;
      (*u)[i] = 150.0 * (r - s.motor[i]) + 10.0 * (r_dot - s.motor_rate[i]);
    }
  }
  static void Count(void* user, const Sensors&, int steps, int) {
    static_cast<Hold*>(user)->touchdowns = steps;
  }
};

// A gait that stands: constant references at sim's standing pose (feet 0.2 m apart, knees
// bent 0.4 rad, upright), starting at rest. It is what an optimiser finds at 0.1 m/s when
// standing is cheap.
Gait StandingGait(const sim::ModelParams& m) {
  const sim::Configuration q = sim::StandingPose(m, 0.20, -0.4);
  pb::Gait p;
  p.set_speed(0.1);
  p.set_step_length(0.2);
  p.set_hip_offset_start(-0.1);
  auto constant = [](pb::BezierCurve* c, double v) {
    c->add_control_points(v);
    c->add_control_points(v);
  };
  constant(p.mutable_stance_hip(), q.joint[0]);
  constant(p.mutable_stance_knee(), q.joint[1]);
  constant(p.mutable_swing_hip(), q.joint[2]);
  constant(p.mutable_swing_knee(), q.joint[3]);
  sim::RobotState rest = sim::RobotState::WithMotorsAtJoints(q, sim::Configuration{});
  *p.mutable_initial() = ToGaitInitialState(rest, 0);
  return GaitFromProto(p);
}

TEST_F(EpisodeTest, RobotHeldStandingStallsAndScoresAboveHundred) {
  const Gait standing = StandingGait(sim.params());
  const pb::EpisodeResult r = RunEpisode(&sim, standing, HandTunedGains(), 0.1, params);
  EXPECT_TRUE(r.fell());
  EXPECT_EQ(r.fall_reason(), "stall: no touchdown");
  EXPECT_EQ(r.steps(), 0);
  EXPECT_DOUBLE_EQ(r.fall_time(), 3.0);
  EXPECT_DOUBLE_EQ(r.cost(), 100.0 + 20.0 * 4.0);
  EXPECT_GT(r.cost(), 100.0);
  EXPECT_FALSE(r.walking());
  // The distance is clamped at 5 cm: standing's CoT is its energy over m g 0.05 m, more than
  // walking's at 0.4 m/s.
  EXPECT_LT(std::abs(r.distance_m()), params.min_distance_m);
  EXPECT_DOUBLE_EQ(r.cot(), r.energy_j() / (sim.params().total_mass() * 9.81 * 0.05));
  const pb::EpisodeResult walked = RunEpisode(&sim, Gait04(), HandTunedGains(), 0.4, params);
  EXPECT_GT(r.cot(), walked.cot());
}

TEST_F(EpisodeTest, ForcedFallAtAKnownTimeCostsTheFormula) {
  // A standing robot with a 1.25 s stall limit falls at exactly 1.25 s.
  pb::EpisodeConfig config;
  config.set_stall_time_s(1.25);
  const pb::EpisodeResult r = RunEpisode(&sim, StandingGait(sim.params()), HandTunedGains(), 0.1,
                                         ResolveEpisodeParams(config));
  ASSERT_TRUE(r.fell());
  EXPECT_DOUBLE_EQ(r.fall_time(), 1.25);
  EXPECT_DOUBLE_EQ(r.cost(), 100.0 + 20.0 * (7.0 - 1.25));
  // A body-height limit above the standing robot: a fall at the first step.
  config.Clear();
  config.set_min_hip_height_m(0.6);
  const pb::EpisodeResult low =
      RunEpisode(&sim, Gait04(), HandTunedGains(), 0.4, ResolveEpisodeParams(config));
  ASSERT_TRUE(low.fell());
  EXPECT_EQ(low.fall_reason(), "main body too low");
  EXPECT_DOUBLE_EQ(low.fall_time(), sim.params().time_step);
  EXPECT_DOUBLE_EQ(low.cost(), 100.0 + 20.0 * (7.0 - sim.params().time_step));
}

TEST_F(EpisodeTest, ThreeStepsThenStoppingIsNotWalkingAndScoresWorse) {
  Hold hold;
  hold.after_steps = 3;
  EpisodeHooks hooks;
  hooks.override_commands = &Hold::Apply;
  hooks.on_touchdown = &Hold::Count;
  hooks.user = &hold;
  const pb::EpisodeResult stopped =
      RunEpisode(&sim, Gait04(), HandTunedGains(), 0.4, params, hooks);
  EXPECT_GE(stopped.steps(), 3);
  EXPECT_LT(stopped.steps(), 6);
  EXPECT_FALSE(stopped.walking());
  const pb::EpisodeResult walked = RunEpisode(&sim, Gait04(), HandTunedGains(), 0.4, params);
  ASSERT_TRUE(walked.walking());
  EXPECT_GT(stopped.cost(), walked.cost());
}

TEST_F(EpisodeTest, DeterministicOnOneModelAndAcrossModels) {
  const Gains g = HandTunedGains();
  const pb::EpisodeResult a = RunEpisode(&sim, Gait04(), g, 0.4, params);
  RunEpisode(&sim, DefaultGaitLibrary().ForSpeed(0.7), {0.2, 0.3, 90.0, 150.0}, 0.7, params);
  const pb::EpisodeResult b = RunEpisode(&sim, Gait04(), g, 0.4, params);
  sim::Simulation fresh{sim::ModelParams{}};
  const pb::EpisodeResult c = RunEpisode(&fresh, Gait04(), g, 0.4, params);
  for (const pb::EpisodeResult* x : {&b, &c}) {
    EXPECT_EQ(a.cost(), x->cost());
    EXPECT_EQ(a.cot(), x->cot());
    EXPECT_EQ(a.mean_speed(), x->mean_speed());
    EXPECT_EQ(a.steps(), x->steps());
    EXPECT_EQ(a.fall_time(), x->fall_time());
    EXPECT_EQ(a.energy_j(), x->energy_j());
    EXPECT_EQ(a.distance_m(), x->distance_m());
  }
}

TEST_F(EpisodeTest, NominalDisturbanceIsBitIdentical) {
  const Gains g = HandTunedGains();
  const pb::EpisodeResult a = RunEpisode(&sim, Gait04(), g, 0.4, params);
  const pb::EpisodeResult b = RunEpisode(&sim, Gait04(), g, 0.4, params, Disturbance{});
  EXPECT_EQ(a.SerializeAsString().size(), b.SerializeAsString().size());
  EXPECT_EQ(a.cost(), b.cost());
  EXPECT_EQ(a.energy_j(), b.energy_j());
  EXPECT_EQ(a.scuffs(), b.scuffs());
}

TEST_F(EpisodeTest, PushesNoiseAndDelayChangeTheEpisodeDeterministically) {
  const Gains g = HandTunedGains();
  const pb::EpisodeResult nominal = RunEpisode(&sim, Gait04(), g, 0.4, params);
  Disturbance d;
  d.push_time = 2.0;
  d.push_duration = 0.1;
  d.push_force = 8.0;
  const pb::EpisodeResult pushed = RunEpisode(&sim, Gait04(), g, 0.4, params, d);
  EXPECT_NE(pushed.distance_m(), nominal.distance_m());
  // A forward push of 0.8 N s moves the robot further in the same time than no push does.
  EXPECT_GT(pushed.distance_m(), nominal.distance_m());
  Disturbance noisy;
  noisy.encoder_noise = 0.001;
  noisy.rate_noise = 0.05;
  noisy.noise_seed = 7;
  noisy.sensor_delay_steps = 1;
  const pb::EpisodeResult a = RunEpisode(&sim, Gait04(), g, 0.4, params, noisy);
  const pb::EpisodeResult b = RunEpisode(&sim, Gait04(), g, 0.4, params, noisy);
  EXPECT_NE(a.energy_j(), nominal.energy_j());
  EXPECT_EQ(a.energy_j(), b.energy_j());
  EXPECT_EQ(a.cost(), b.cost());
  noisy.noise_seed = 8;
  EXPECT_NE(RunEpisode(&sim, Gait04(), g, 0.4, params, noisy).energy_j(), a.energy_j());
}

// A start 35 % slower than the gait's orbit at 0.4 m/s (the library's gait walks on from
// starts down to 30 % slower): the hand-tuned gains alone stall
// before the first step's vault (the hip rolls back, no touchdown for 3 s); with the start
// push the trailing knee extends early in the first step, the robot completes it and walks
// (at least six alternating steps at the desired speed). On the orbit's own start there is
// no deficit, so the push changes nothing there (bit for bit), and above its maximum speed
// it is off.
TEST_F(EpisodeTest, StartPushRescuesASlowStartAndLeavesTheOrbitAlone) {
  const Gains g = HandTunedGains();
  Disturbance slow;
  slow.initial_speed_scale = 0.65;
  const pb::EpisodeResult stalled = RunEpisode(&sim, Gait04(), g, 0.4, params, slow);
  EXPECT_TRUE(stalled.fell());
  EXPECT_EQ(stalled.steps(), 0);
  EpisodeParams pushing = params;
  pushing.start_push = {.gain = 2.5, .phase = 0.5, .max_speed = 0.75};
  const pb::EpisodeResult rescued = RunEpisode(&sim, Gait04(), g, 0.4, pushing, slow);
  EXPECT_FALSE(rescued.fell()) << rescued.fall_reason();
  EXPECT_TRUE(rescued.walking());
  EXPECT_GE(rescued.steps(), 6);
  EXPECT_NEAR(rescued.mean_speed(), 0.4, 0.04);
  const pb::EpisodeResult nominal = RunEpisode(&sim, Gait04(), g, 0.4, params);
  const pb::EpisodeResult nominal_pushing = RunEpisode(&sim, Gait04(), g, 0.4, pushing);
  EXPECT_EQ(nominal.cost(), nominal_pushing.cost());
  EXPECT_EQ(nominal.energy_j(), nominal_pushing.energy_j());
  pushing.start_push.max_speed = 0.3;
  const pb::EpisodeResult off = RunEpisode(&sim, Gait04(), g, 0.4, pushing, slow);
  EXPECT_EQ(off.cost(), stalled.cost());
  EXPECT_EQ(off.energy_j(), stalled.energy_j());
}

TEST_F(EpisodeTest, AGaitsOwnStartPushIsTheEpisodesPushForThatGait) {
  const Gains g = HandTunedGains();
  Disturbance slow;
  slow.initial_speed_scale = 0.65;
  // The 0.4 m/s gait with the push of its own that the episode would otherwise give it.
  pb::Gait own_proto = Gait04().proto;
  own_proto.set_start_push(2.5);
  own_proto.set_start_push_phase(0.5);
  const Gait own = GaitFromProto(own_proto);
  EpisodeParams pushing = params;
  pushing.start_push = {.gain = 2.5, .phase = 0.5, .max_speed = 0.75};
  const pb::EpisodeResult by_episode = RunEpisode(&sim, Gait04(), g, 0.4, pushing, slow);
  const pb::EpisodeResult by_gait = RunEpisode(&sim, own, g, 0.4, params, slow);
  EXPECT_TRUE(by_gait.walking()) << by_gait.fall_reason();
  EXPECT_EQ(by_gait.cost(), by_episode.cost());
  EXPECT_EQ(by_gait.energy_j(), by_episode.energy_j());
  // Above the episode's maximum speed for its own push, the gait's still pushes.
  pushing.start_push.max_speed = 0.3;
  const pb::EpisodeResult gait_over_episode = RunEpisode(&sim, own, g, 0.4, pushing, slow);
  EXPECT_EQ(gait_over_episode.cost(), by_episode.cost());
  const pb::EpisodeResult none = RunEpisode(&sim, Gait04(), g, 0.4, params, slow);
  EXPECT_TRUE(none.fell());
}

TEST_F(EpisodeTest, HardBackwardPushFalls) {
  Disturbance d;
  d.push_time = 1.0;
  d.push_duration = 0.3;
  d.push_force = -150.0;  // 45 N s backwards: more than the robot's 0.4 m/s of momentum, twice
  const pb::EpisodeResult r = RunEpisode(&sim, Gait04(), HandTunedGains(), 0.4, params, d);
  EXPECT_TRUE(r.fell());
  EXPECT_FALSE(r.walking());
}

// Foot clearance decides the scuffs: at 0.6 m/s the swing knee needs the extra flexion k_fc;
// with almost none the foot touches the ground in the middle of its swing, with plenty it
// clears it. At most one scuff per step.
TEST_F(EpisodeTest, ScuffsFollowFootClearance) {
  const Gait& gait = DefaultGaitLibrary().ForSpeed(0.6);
  const pb::EpisodeResult high = RunEpisode(&sim, gait, {0.3, 0.1, 120.0, 120.0}, 0.6, params);
  const pb::EpisodeResult low = RunEpisode(&sim, gait, {0.005, 0.1, 120.0, 120.0}, 0.6, params);
  ASSERT_FALSE(high.fell());
  ASSERT_FALSE(low.fell());
  EXPECT_EQ(high.scuffs(), 0);
  EXPECT_GE(low.scuffs(), low.steps() / 2);
  EXPECT_LE(low.scuffs(), low.steps() + 1);
}

TEST_F(EpisodeTest, StepLoopAllocatesNothing) {
  // A 1 s and a 4 s episode allocate the same: the 6000 extra steps allocate nothing.
  auto count = [&](double duration) {
    pb::EpisodeConfig c;
    c.set_duration_s(duration);
    const EpisodeParams p = ResolveEpisodeParams(c);
    const long before = g_allocations.load();
    const pb::EpisodeResult r = RunEpisode(&sim, Gait04(), HandTunedGains(), 0.4, p);
    EXPECT_FALSE(r.fell());
    return g_allocations.load() - before;
  };
  count(1.0);  // warm-up
  EXPECT_EQ(count(1.0), count(4.0));
}

// Coulomb's law per foot at every step: |Fx| <= mu Fy (within the solver's tolerance), for the
// loaded stance foot and for grazing and unloading feet alike.
struct FrictionWatch {
  const sim::Simulation* sim = nullptr;
  double mu = 0.0;
  long steps = 0;
  long contacts = 0;
  long grazes = 0;      // a touching foot carrying less than 3 N
  long violations = 0;  // |Fx| > mu Fy beyond the tolerance
  double worst = 0.0;   // largest |Fx| - mu Fy, N
  static void Observe(void* user, const Sensors&, long, bool) {
    auto* w = static_cast<FrictionWatch*>(user);
    ++w->steps;
    for (const sim::FootContact& c : w->sim->sensors().contact) {
      if (c.force.y == 0.0 && c.force.x == 0.0) continue;
      ++w->contacts;
      if (c.force.y < 3.0) ++w->grazes;
      const double excess = std::abs(c.force.x) - w->mu * c.force.y;
      w->worst = std::max(w->worst, excess);
      if (excess > sim::kFrictionTolerance * (1.0 + w->mu * std::abs(c.force.y))) ++w->violations;
    }
  }
};

FrictionWatch WalkAndWatch(sim::Simulation* sim, double speed, const Gains& gains) {
  FrictionWatch w;
  w.sim = sim;
  w.mu = sim->params().friction;
  EpisodeHooks hooks;
  hooks.after_step = &FrictionWatch::Observe;
  hooks.user = &w;
  EpisodeParams p;
  p.duration_s = 4.0;
  RunEpisode(sim, DefaultGaitLibrary().ForSpeed(speed), gains, speed, p, hooks);
  return w;
}

TEST(EpisodeFrictionTest, CoulombHoldsPerFootAtEveryStepOfWalkingEpisodes) {
  // Hand-tuned gains at five speeds and the gains that walked fastest in the paper sweep (the
  // 0.9 m/s optimum, whose grazes broke the law before), on the model and on a slippery floor.
  struct Case {
    double speed;
    Gains gains;
    double mu;
  };
  const Gains fast{0.21538666835110262, 0.05974036995251001, 32.148252650578954,
                   33.263035477777166};
  const Case cases[] = {{0.2, HandTunedGains(), 1.0}, {0.4, HandTunedGains(), 1.0},
                        {0.6, HandTunedGains(), 1.0}, {0.8, HandTunedGains(), 1.0},
                        {1.0, HandTunedGains(), 1.0}, {0.9, fast, 1.0},
                        {0.4, HandTunedGains(), 0.3}, {0.9, fast, 0.5}};
  long grazes = 0;
  long contacts = 0;
  for (const Case& c : cases) {
    sim::ModelParams m;
    m.friction = c.mu;
    sim::Simulation sim(m);
    const FrictionWatch w = WalkAndWatch(&sim, c.speed, c.gains);
    std::printf(
        "v %.1f mu %.1f: %ld steps, %ld foot contacts, %ld grazes (< 3 N), %ld steps "
        "re-solved, %ld frictionless, worst |Fx| - mu Fy %.3g N\n",
        c.speed, c.mu, w.steps, w.contacts, w.grazes, sim.friction_resolves(),
        sim.friction_removed(), w.worst);
    EXPECT_EQ(w.violations, 0) << "v = " << c.speed << " mu = " << c.mu << ": worst excess "
                               << w.worst << " N";
    EXPECT_GT(w.steps, 1000);
    grazes += w.grazes;
    contacts += w.contacts;
  }
  EXPECT_GT(contacts, 10000);
  EXPECT_GT(grazes, 20);  // the episodes really include grazing and unloading feet
}

TEST(EpisodeFrictionTest, OdesApprox1AloneBreaksTheLawOnTheSameEpisodes) {
  // The check can fail: without the re-solve (the old configuration) the same walks show
  // friction far beyond mu Fy on some foot.
  long violations = 0;
  double worst = 0.0;
  const Gains fast{0.21538666835110262, 0.05974036995251001, 32.148252650578954,
                   33.263035477777166};
  for (double speed : {0.4, 0.8, 0.9}) {
    sim::SimOptions legacy;
    legacy.legacy_constraints = true;
    sim::Simulation sim(sim::ModelParams{}, legacy);
    const FrictionWatch w = WalkAndWatch(&sim, speed, speed == 0.9 ? fast : HandTunedGains());
    std::printf("Approx1 alone, v %.1f: %ld of %ld foot contacts beyond mu Fy, worst by %.3g N\n",
                speed, w.violations, w.contacts, w.worst);
    violations += w.violations;
    worst = std::max(worst, w.worst);
  }
  EXPECT_GT(violations, 0);
  EXPECT_GT(worst, 1.0);
}

// Through the robot interface the episode's energy is the model's own energy account to the
// last bit (the power read is the model's, summed the same way), and the figures are those
// of the simulation overload.
TEST_F(EpisodeTest, OnTheInterfaceTheEnergyIsTheModelsOwnAccount) {
  const pb::EpisodeResult r = RunEpisode(&sim, Gait04(), HandTunedGains(), 0.4, params);
  ASSERT_FALSE(r.fell());
  EXPECT_EQ(r.energy_j(), sim.energy());
  EXPECT_EQ(r.distance_m(), sim.distance());
  sim.Reset(InitialRobotState(sim.params(), Gait04(), 0));
  SimRobot robot(&sim);
  ASSERT_TRUE(robot.Init().ok());
  const pb::EpisodeResult again =
      RunEpisode(&robot, sim.params(), Gait04(), HandTunedGains(), 0.4, params);
  EXPECT_EQ(again.cost(), r.cost());
  EXPECT_EQ(again.energy_j(), r.energy_j());
  EXPECT_FALSE(robot.enabled());  // disabled at the end
}

// A robot at rest that stops answering after 100 reads: the trial is aborted, never scored,
// and the motors are switched off.
TEST_F(EpisodeTest, AFailedReadAbortsTheTrialAndDisablesTheMotors) {
  MockRobot robot(0.001);
  robot.state.q = InitialRobotState(sim.params(), Gait04(), 0).q;
  robot.state.foot = sim::FootCentres(sim.params(), robot.state.q);
  robot.fail_read_at = 101;
  ASSERT_TRUE(robot.Init().ok());
  const pb::EpisodeResult r =
      RunEpisode(&robot, sim.params(), Gait04(), HandTunedGains(), 0.4, params);
  EXPECT_TRUE(r.aborted());
  EXPECT_EQ(r.abort_reason(), "Read: timeout: MockRobot: injected failure");
  EXPECT_TRUE(std::isinf(r.cost()));
  EXPECT_FALSE(r.walking());
  EXPECT_EQ(robot.writes(), 100);
  EXPECT_DOUBLE_EQ(r.sim_time(), 0.099);  // the 100th period was written but never read back
  EXPECT_FALSE(robot.enabled());
  EXPECT_EQ(robot.disables(), 1);
  // A robot never initialised refuses to be enabled: aborted at once, nothing written.
  MockRobot cold(0.001);
  const pb::EpisodeResult refused =
      RunEpisode(&cold, sim.params(), Gait04(), HandTunedGains(), 0.4, params);
  EXPECT_TRUE(refused.aborted());
  EXPECT_EQ(refused.abort_reason(), "Enable: not ready: MockRobot: Enable before Init");
  EXPECT_EQ(cold.writes(), 0);
}

// The controller sees only what the interface reports: a robot whose readings say the body
// is on the ground ends the episode as a fall in the first period, whatever the model does.
TEST_F(EpisodeTest, FallRulesApplyToTheReadings) {
  MockRobot robot(0.001);
  robot.state.q = InitialRobotState(sim.params(), Gait04(), 0).q;
  robot.state.foot = sim::FootCentres(sim.params(), robot.state.q);
  robot.on_write = [](MockRobot* m) { m->state.q.y = 0.1; };
  ASSERT_TRUE(robot.Init().ok());
  const pb::EpisodeResult r =
      RunEpisode(&robot, sim.params(), Gait04(), HandTunedGains(), 0.4, params);
  EXPECT_FALSE(r.aborted());
  EXPECT_TRUE(r.fell());
  EXPECT_EQ(r.fall_reason(), "main body too low");
  EXPECT_DOUBLE_EQ(r.fall_time(), 0.001);
  EXPECT_EQ(robot.writes(), 1);
}

}  // namespace
}  // namespace ramone::control
