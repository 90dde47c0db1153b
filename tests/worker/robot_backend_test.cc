#include "worker/robot_backend.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "control/episode.h"
#include "control/episode_params.h"
#include "control/gait_library.h"
#include "control/hzd_controller.h"
#include "control/sim_robot.h"
#include "worker/robot/clock.h"
#include "worker/robot/emulator.h"

namespace ramone::worker {
namespace {

// Robot time and the loaded machine: every assertion below is on recorded events and counts
// (the supervisor's events, the link's and the emulator's counters, the trial's trace rows),
// never on how long something took. A process that stalls (no real-time priority, other
// builds on two cores) must not abort a trial that is not about the watchdog, so those tests
// run with 250 ms watchdogs on both sides; the watchdog's own test counts control cycles.
constexpr double kLenientWatchdog = 0.25;

// An emulator on its own thread, loopback only, in real time.
class LiveEmulator {
 public:
  explicit LiveEmulator(const robot::EmulatorConfig& c)
      : emulator_(c), thread_([this] { emulator_.Run(stop_); }) {}
  ~LiveEmulator() {
    stop_ = true;
    thread_.join();
  }
  robot::Emulator* operator->() { return &emulator_; }

 private:
  std::atomic<bool> stop_{false};
  robot::Emulator emulator_;
  std::thread thread_;
};

robot::EmulatorConfig Lenient() {
  robot::EmulatorConfig c;
  c.command_timeout_s = kLenientWatchdog;
  return c;
}

// Waits (bounded) until the emulator has seen `n` DISABLEs; DISABLE is sent after the stop.
void AwaitDisables(LiveEmulator& emu, std::uint64_t n) {
  for (int i = 0; i < 2000 && emu->stats().disables < n; ++i) {
    robot::SleepUntilNs(robot::MonotonicNs() + 1000000);
  }
}

// The "t" column (robot time of each reading) of a trial's trace file.
std::vector<double> TraceTimes(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header: t is the first column
  std::vector<double> t;
  while (std::getline(in, line)) t.push_back(std::stod(line.substr(0, line.find(','))));
  return t;
}

class RobotBackendTest : public ::testing::Test {
 protected:
  std::shared_ptr<const control::GaitLibrary> gaits =
      std::make_shared<const control::GaitLibrary>(control::DefaultGaitLibrary());
  std::atomic<bool> estop{false};

  RobotBackendOptions Options(std::uint16_t port) {
    RobotBackendOptions o;
    o.robot = {"127.0.0.1", port};
    o.emulator = true;
    o.auto_confirm = true;
    o.gaits = gaits;
    o.estop = &estop;
    o.limits.watchdog_s = kLenientWatchdog;
    // Short trials on the emulator: their walking verdict (and so their gate's) asks for one
    // step, which the worker's limits must allow.
    o.trial_limits.min_steps = 1;
    return o;
  }
  // A trial of the hand-tuned gains at 0.4 m/s, 1 ms control period, with a gate record for
  // exactly its settings (what the coordinator would send; the worker runs it again).
  pb::Task GatedTask(double duration, pb::EpisodeStart start) const {
    pb::Task t;
    t.set_task_id(7);
    t.set_job_id("robot");
    t.set_objective(pb::OBJECTIVE_EPISODE);
    const control::Gains g = control::HandTunedGains();
    for (double v : {g.k_fc, g.k_fp, g.k_hip, g.k_knee}) t.add_x(v);
    t.set_speed(0.4);
    control::EpisodeParams episode;
    episode.duration_s = duration;
    episode.control_period_s = 0.001;
    episode.min_steps = 1;
    episode.start = start;
    *t.mutable_episode() = control::ToTaskProto(episode);
    *t.mutable_model() = sim::ToProto(sim::ModelParams{});
    t.set_gait_library(gaits->content_hash());
    pb::SimGate* gate = t.mutable_sim_gate();
    gate->set_passed(true);
    gate->set_speed(0.4);
    for (double v : t.x()) gate->add_gains(v);
    gate->set_start(start);
    *gate->mutable_episode() = t.episode();
    gate->set_gait_library(gaits->content_hash());
    *gate->mutable_model() = t.model();
    gate->set_min_walking(1.0);
    return t;
  }
};

// Forged tasks, as any participant on the DDS domain could send them: each is refused before
// the robot is touched (no ENABLE reaches the emulator, no command is sent, no trial counted),
// with the reason logged and in Result.error.
TEST_F(RobotBackendTest, ForgedTasksAreRefusedAndNoTrialStarts) {
  LiveEmulator emu(Lenient());
  RobotBackend backend(Options(emu->port()));
  ASSERT_TRUE(backend.emulator_confirmed());
  struct Case {
    const char* name;
    void (*forge)(pb::Task*);
    const char* says;
  };
  const Case cases[] = {
      {"no gate", [](pb::Task* t) { t->clear_sim_gate(); }, "no sim-gate"},
      {"gate not passed", [](pb::Task* t) { t->mutable_sim_gate()->set_passed(false); },
       "did not pass"},
      {"gate for other gains", [](pb::Task* t) { t->mutable_sim_gate()->set_gains(2, 121.0); },
       "other gains"},
      {"gate for another speed", [](pb::Task* t) { t->mutable_sim_gate()->set_speed(0.5); },
       "another speed"},
      {"ungated gains (a gate record claiming they passed)",
       [](pb::Task* t) {
         for (int i : {2, 3}) {
           t->set_x(i, 2.0);
           t->mutable_sim_gate()->set_gains(i, 2.0);
         }
       },
       "do not pass the sim-gate on this worker"},
      {"gains 1e300",
       [](pb::Task* t) {
         t->set_x(2, 1e300);
         t->mutable_sim_gate()->set_gains(2, 1e300);
       },
       "task.x k_hip"},
      {"speed 50 m/s",
       [](pb::Task* t) {
         t->set_speed(50);
         t->mutable_sim_gate()->set_speed(50);
       },
       "task.speed"},
      {"duration 1e6 s",
       [](pb::Task* t) {
         t->mutable_episode()->set_duration_s(1e6);
         t->mutable_sim_gate()->mutable_episode()->set_duration_s(1e6);
       },
       "episode.duration_s"},
      {"stall 1e6 s", [](pb::Task* t) { t->mutable_episode()->set_stall_time_s(1e6); },
       "episode.stall_time_s"},
      {"min hip height 1e-6 m",
       [](pb::Task* t) { t->mutable_episode()->set_min_hip_height_m(1e-6); },
       "episode.min_hip_height_m"},
      {"a gate for a shorter episode",
       [](pb::Task* t) { t->mutable_sim_gate()->mutable_episode()->set_duration_s(0.5); },
       "episode.duration_s differs"},
      {"a gate for another model",
       [](pb::Task* t) { t->mutable_sim_gate()->mutable_model()->set_thigh_mass(1.0); },
       "another model"},
      {"a scenario on a robot trial", [](pb::Task* t) { t->mutable_scenario()->set_friction(0); },
       "task.scenario"},
      {"a gate for another gait library",
       [](pb::Task* t) { t->mutable_sim_gate()->set_gait_library("ffff"); }, "gait library"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    pb::Task t = GatedTask(1.0, pb::START_ORBIT);
    c.forge(&t);
    const pb::Result r = backend.Evaluate(t);
    EXPECT_EQ(r.error().rfind("refused: ", 0), 0u) << r.error();
    EXPECT_NE(r.error().find(c.says), std::string::npos) << r.error();
    EXPECT_TRUE(std::isinf(r.cost()));
    EXPECT_FALSE(r.episode().aborted());
  }
  EXPECT_EQ(backend.trials(), 0);
  EXPECT_EQ(backend.gate().gates_simulated(), 1);  // only the ungated gains were simulated
  EXPECT_EQ(backend.link().stats().commands, 0u);
  EXPECT_EQ(emu->stats().enables, 0u);  // the robot never moved
  EXPECT_EQ(emu->stats().commands, 0u);
}

// Emulator identity is not the robot's word: --auto-confirm and orbit starts need --emulator,
// a loopback address and the emulator's handshake, all three.
TEST_F(RobotBackendTest, EmulatorPrivilegesNeedTheCommandLineTheAddressAndTheHandshake) {
  LiveEmulator emu(Lenient());
  {
    RobotBackendOptions o = Options(emu->port());
    o.emulator = false;  // --auto-confirm alone
    EXPECT_THROW(RobotBackend{o}, std::invalid_argument);
    o = Options(emu->port());
    o.robot.host = "10.1.2.3";  // not loopback: refused before any packet is sent
    EXPECT_THROW(RobotBackend{o}, std::invalid_argument);
  }
  // The emulator's handshake without --emulator: a robot, so the operator is asked and the
  // episode must start standing. The prompt shows the trial, its rules and the gate's evidence.
  RobotBackendOptions o = Options(emu->port());
  o.emulator = false;
  o.auto_confirm = false;
  std::vector<std::string> asked;
  o.confirm = [&](const std::string& text) {
    asked.push_back(text);
    return false;
  };
  RobotBackend robot(o);
  EXPECT_TRUE(robot.is_emulator());
  EXPECT_FALSE(robot.emulator_confirmed());
  const pb::Result orbit = robot.Evaluate(GatedTask(1.0, pb::START_ORBIT));
  EXPECT_NE(orbit.error().find("must start standing"), std::string::npos) << orbit.error();
  const pb::Result r = robot.Evaluate(GatedTask(7.0, pb::START_STANDING));
  ASSERT_TRUE(r.error().empty()) << r.error();
  EXPECT_TRUE(r.episode().aborted());
  EXPECT_EQ(r.episode().abort_reason(), "the operator declined the trial");
  ASSERT_EQ(asked.size(), 1u);
  const std::string& text = asked[0];
  for (const char* part :
       {"speed 0.40 m/s", "k_hip 120", "Episode: 7 s", "below 0.250 m hip height",
        "beyond 0.900 rad pitch", "after 3 s without a step",
        "100 % walking (the nominal episode walks)", "simulated CoT", "Place the robot standing"}) {
    EXPECT_NE(text.find(part), std::string::npos) << part << " not in:\n" << text;
  }
  EXPECT_EQ(emu->stats().enables, 0u);
}

// --emulator against a robot whose handshake does not say it is an emulator: refused.
TEST_F(RobotBackendTest, EmulatorOnTheCommandLineNeedsTheHandshakesFlag) {
  robot::UdpSocket fake("127.0.0.1", 0);
  std::atomic<bool> stop{false};
  std::thread server([&] {
    std::uint8_t buf[robot::kMaxPacketSize + 1];
    sockaddr_in from{};
    while (!stop) {
      if (!fake.Wait(10000000)) continue;
      const std::size_t n = fake.Receive(buf, sizeof(buf), &from).size;
      robot::Header h;
      if (robot::DecodeHeader(buf, n, &h) != robot::DecodeError::kNone ||
          h.type != robot::MessageType::kHello) {
        continue;
      }
      robot::RobotInfo info;  // flags 0: a robot
      info.torque_constant = {6.0, 6.8, 6.0, 6.8};
      std::uint8_t out[robot::kMaxPacketSize];
      const std::size_t m =
          robot::Encode({robot::kProtocolVersion, robot::MessageType::kHelloReply, 1, h.sequence,
                         static_cast<std::uint64_t>(robot::MonotonicNs()), h.session},
                        info, out);
      fake.SendTo(from, out, m);
    }
  });
  EXPECT_THROW(RobotBackend(Options(fake.port())), std::invalid_argument);
  stop = true;
  server.join();
}

// The measured CoT, speed and distance of a trial on the emulator with sensor noise (energy
// from the reported bus voltage and current, speed from the planarizer) match the
// simulation's of the same episode at the same 1 ms control period: CoT within 5 %, distance
// and speed within 2 % (docs/hardware.md: measured 3 % and 0.1 % here; the link's timing,
// late cycles holding the previous command, is most of the CoT's difference).
TEST_F(RobotBackendTest, EmulatorTrialMatchesTheSimulation) {
  robot::EmulatorConfig ec = Lenient();
  ec.angle_noise = 2e-4;     // rad
  ec.rate_noise = 0.01;      // rad/s
  ec.position_noise = 2e-4;  // m
  ec.speed_noise = 0.005;    // m/s
  ec.current_noise = 0.01;   // A
  ec.voltage_noise = 0.05;   // V
  LiveEmulator emu(ec);
  RobotBackend backend(Options(emu->port()));
  const pb::Task task = GatedTask(2.0, pb::START_ORBIT);
  const pb::Result r = backend.Evaluate(task);
  ASSERT_TRUE(r.error().empty()) << r.error();
  ASSERT_FALSE(r.episode().aborted()) << r.episode().abort_reason();
  EXPECT_EQ(backend.gate().gates_simulated(), 1);
  sim::Simulation sim{sim::ModelParams{}};
  const pb::EpisodeResult s =
      control::RunEpisode(&sim, gaits->ForSpeed(0.4), control::HandTunedGains(), 0.4,
                          control::ResolveEpisodeParams(task.episode()));
  const pb::EpisodeResult& e = r.episode();
  std::printf(
      "emulator: cot %.4f speed %.4f distance %.4f steps %d; simulation: cot %.4f "
      "speed %.4f distance %.4f steps %d\n",
      e.cot(), e.mean_speed(), e.distance_m(), e.steps(), s.cot(), s.mean_speed(), s.distance_m(),
      s.steps());
  const robot::CycleTiming& t = backend.last_timing();
  std::printf(
      "control loop cycle start error over %zu cycles: median %.1f us, p99 %.1f us, "
      "max %.1f us, %llu overruns\n",
      t.start_error_s.size(), t.Median() * 1e6, t.Percentile(99) * 1e6, t.Max() * 1e6,
      static_cast<unsigned long long>(t.overruns));
  EXPECT_EQ(e.fell(), s.fell());
  EXPECT_NEAR(e.cot(), s.cot(), 0.05 * s.cot());
  EXPECT_NEAR(e.distance_m(), s.distance_m(), 0.02 * s.distance_m());
  EXPECT_NEAR(e.mean_speed(), s.mean_speed(), 0.02 * s.mean_speed());
  EXPECT_NEAR(e.steps(), s.steps(), 1);
}

// States lost past the watchdog (a 200 ms blackout 0.3 s into the first trial): the supervisor
// switches the motors off, the trial is reported aborted (never a cost), and the same task run
// again completes without its gate being simulated again. "In time" is counted, not timed: the
// trailing rows of the trace that acted on the last state before the loss are at most the
// control cycles whose deadlines fit in the watchdog's window (watchdog / period + 2), however
// late the loaded machine ran them; without the watchdog they would be the whole blackout's.
TEST_F(RobotBackendTest, WatchdogStopsTheMotorsWithinItsWindowAndTheTrialIsRunAgain) {
  robot::EmulatorConfig ec = Lenient();
  ec.blackout_at_s = 0.3;
  ec.blackout_for_s = 0.2;
  ec.blackout_trials = 1;
  LiveEmulator emu(ec);
  const std::filesystem::path dir =
      std::filesystem::path(::testing::TempDir()) / "robot_backend_watchdog";
  std::filesystem::remove_all(dir);
  RobotBackendOptions o = Options(emu->port());
  o.limits.watchdog_s = 0.05;  // below the blackout, above a loaded machine's usual stall
  o.trace_dir = dir.string();
  RobotBackend backend(o);
  const pb::Task task = GatedTask(1.0, pb::START_ORBIT);
  const pb::Result first = backend.Evaluate(task);
  ASSERT_TRUE(first.episode().aborted()) << "the blackout did not abort the trial";
  EXPECT_TRUE(first.episode().aborted());
  EXPECT_TRUE(std::isinf(first.cost()));
  ASSERT_FALSE(backend.supervisor().events().empty());
  EXPECT_EQ(backend.supervisor().events().back().kind, robot::SafetyEventKind::kWatchdog);
  EXPECT_EQ(backend.supervisor().last_sent().torque, (sim::ActuatorArray{0, 0, 0, 0}));
  const std::vector<double> t = TraceTimes((dir / "trial_7_0.csv").string());
  ASSERT_GE(t.size(), 2u);
  std::size_t stale = 0;
  for (auto it = t.rbegin(); it != t.rend() && *it == t.back(); ++it) ++stale;
  const double period = backend.link().period();
  std::printf("watchdog: %zu control cycles acted on the last state before the stop (window %g)\n",
              stale, o.limits.watchdog_s / period + 2);
  EXPECT_LE(static_cast<double>(stale), o.limits.watchdog_s / period + 2);
  // The emulator saw the motors go off (DISABLE).
  AwaitDisables(emu, 1);
  EXPECT_GE(emu->stats().disables, 1u);
  // Run again, as the coordinator does with an aborted result: the blackout is used up.
  pb::Task again = task;
  again.set_attempt(1);
  const pb::Result second = backend.Evaluate(again);
  ASSERT_FALSE(second.episode().aborted()) << second.episode().abort_reason();
  EXPECT_TRUE(std::isfinite(second.cost()));
  EXPECT_EQ(backend.trials(), 2);
  EXPECT_EQ(backend.gate().gates_simulated(), 1);  // the verdict was remembered
  EXPECT_EQ(emu->stats().enables, 2u);
}

// A limit violation (here a pitch limit tighter than the gait's own pitch) stops the motors
// in the first cycle: one command at most reached the robot.
TEST_F(RobotBackendTest, LimitViolationStopsTheMotorsAtOnce) {
  LiveEmulator emu(Lenient());
  RobotBackendOptions o = Options(emu->port());
  o.limits.max_pitch_rad = 0.01;
  RobotBackend backend(o);
  const pb::Result r = backend.Evaluate(GatedTask(1.0, pb::START_ORBIT));
  ASSERT_TRUE(r.episode().aborted()) << r.error();
  EXPECT_NE(r.episode().abort_reason().find("pitch limit"), std::string::npos);
  ASSERT_EQ(backend.supervisor().events().size(), 1u);
  EXPECT_EQ(backend.supervisor().events()[0].kind, robot::SafetyEventKind::kPitchLimit);
  EXPECT_EQ(backend.link().stats().commands, 1u);  // the stop's own zero command
  AwaitDisables(emu, 1);
  EXPECT_EQ(emu->stats().disables, 1u);
  EXPECT_LE(emu->stats().commands, 1u);
}

// The emergency stop (the flag a signal or the key sets), pressed once the emulator has run
// 200 control periods of the trial, aborts it; while it is engaged no trial starts.
TEST_F(RobotBackendTest, EmergencyStopAbortsTheTrial) {
  LiveEmulator emu(Lenient());
  RobotBackend backend(Options(emu->port()));
  std::thread presser;
  backend.set_trial_running_hook([&](bool running) {
    if (!running) return;
    presser = std::thread([&] {
      for (int i = 0; i < 20000 && emu->stats().periods < 200; ++i) {
        robot::SleepUntilNs(robot::MonotonicNs() + 1000000);
      }
      estop = true;
    });
  });
  const pb::Result r = backend.Evaluate(GatedTask(2.0, pb::START_ORBIT));
  if (presser.joinable()) presser.join();
  ASSERT_TRUE(r.episode().aborted()) << r.error();
  EXPECT_NE(r.episode().abort_reason().find("emergency stop"), std::string::npos)
      << r.episode().abort_reason();
  ASSERT_FALSE(backend.supervisor().events().empty());
  EXPECT_EQ(backend.supervisor().events().back().kind, robot::SafetyEventKind::kEmergencyStop);
  EXPECT_GE(emu->stats().periods, 200u);
  AwaitDisables(emu, 1);
  EXPECT_GE(emu->stats().disables, 1u);
  backend.set_trial_running_hook(nullptr);
  const pb::Result next = backend.Evaluate(GatedTask(2.0, pb::START_ORBIT));
  EXPECT_TRUE(next.episode().aborted());
  EXPECT_EQ(next.episode().abort_reason(), "emergency stop engaged");
  EXPECT_EQ(emu->stats().enables, 1u);
}

}  // namespace
}  // namespace ramone::worker
