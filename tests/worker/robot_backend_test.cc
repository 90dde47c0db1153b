#include "worker/robot_backend.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <thread>

#include "control/episode.h"
#include "control/episode_params.h"
#include "control/gait_library.h"
#include "control/hzd_controller.h"
#include "control/sim_robot.h"
#include "worker/robot/clock.h"
#include "worker/robot/emulator.h"

namespace ramone::worker {
namespace {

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

class RobotBackendTest : public ::testing::Test {
 protected:
  std::shared_ptr<const control::GaitLibrary> gaits =
      std::make_shared<const control::GaitLibrary>(control::DefaultGaitLibrary());
  std::atomic<bool> estop{false};

  RobotBackendOptions Options(std::uint16_t port) {
    RobotBackendOptions o;
    o.robot = {"127.0.0.1", port};
    o.auto_confirm = true;
    o.gaits = gaits;
    o.estop = &estop;
    return o;
  }
  // A gated task for the hand-tuned gains at 0.4 m/s, 1 ms control period.
  static pb::Task GatedTask(double duration, pb::EpisodeStart start) {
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
    episode.start = start == pb::START_STANDING ? control::EpisodeStart::kStanding
                                                : control::EpisodeStart::kOrbit;
    *t.mutable_episode() = control::ToTaskProto(episode);
    pb::SimGate* gate = t.mutable_sim_gate();
    gate->set_passed(true);
    gate->set_speed(0.4);
    for (double v : t.x()) gate->add_gains(v);
    gate->set_start(pb::START_STANDING);
    return t;
  }
};

// Only gains that passed in simulation at this speed from standing reach the robot.
TEST_F(RobotBackendTest, UnscreenedCandidatesAndGatelessTasksAreRefused) {
  LiveEmulator emu(robot::EmulatorConfig{});
  RobotBackend backend(Options(emu->port()));
  EXPECT_TRUE(backend.is_emulator());
  pb::Task gateless = GatedTask(0.5, pb::START_ORBIT);
  gateless.clear_sim_gate();
  pb::Task failed = GatedTask(0.5, pb::START_ORBIT);
  failed.mutable_sim_gate()->set_passed(false);
  pb::Task other_gains = GatedTask(0.5, pb::START_ORBIT);
  other_gains.mutable_sim_gate()->set_gains(2, 121.0);
  pb::Task other_speed = GatedTask(0.5, pb::START_ORBIT);
  other_speed.mutable_sim_gate()->set_speed(0.5);
  pb::Task not_standing = GatedTask(0.5, pb::START_ORBIT);
  not_standing.mutable_sim_gate()->set_start(pb::START_ORBIT);
  for (const pb::Task* t : {&gateless, &failed, &other_gains, &other_speed, &not_standing}) {
    const pb::Result r = backend.Evaluate(*t);
    EXPECT_EQ(r.error().rfind("refused: ", 0), 0u) << r.error();
    EXPECT_TRUE(std::isinf(r.cost()));
    EXPECT_FALSE(r.aborted());
  }
  EXPECT_EQ(backend.trials(), 0);
  EXPECT_EQ(emu->stats().enables, 0u);  // the robot never moved
}

// A robot that is not the emulator: --auto-confirm is refused.
TEST_F(RobotBackendTest, AutoConfirmOnlyAgainstTheEmulator) {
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
      const std::size_t m = robot::Encode(
          {robot::kProtocolVersion, robot::MessageType::kHelloReply, 1, h.sequence,
           static_cast<std::uint64_t>(robot::MonotonicNs()), h.session},
          info, out);
      fake.SendTo(from, out, m);
    }
  });
  EXPECT_THROW(RobotBackend(Options(fake.port())), std::invalid_argument);
  RobotBackendOptions o = Options(fake.port());
  o.auto_confirm = false;
  int asked = 0;
  o.confirm = [&](const std::string&) {
    ++asked;
    return false;
  };
  RobotBackend declined(o);
  EXPECT_FALSE(declined.is_emulator());
  // On a robot an orbit start is refused; a standing one is offered to the operator, who
  // declines: aborted, never run.
  EXPECT_EQ(declined.Evaluate(GatedTask(0.5, pb::START_ORBIT)).error().rfind("refused", 0), 0u);
  const pb::Result r = declined.Evaluate(GatedTask(0.5, pb::START_STANDING));
  EXPECT_TRUE(r.aborted());
  EXPECT_EQ(r.episode().abort_reason(), "the operator declined the trial");
  EXPECT_EQ(asked, 1);
  stop = true;
  server.join();
}

// The measured CoT, speed and distance of a trial on the emulator with sensor noise (energy
// from the reported bus voltage and current, speed from the planarizer) match the
// simulation's of the same episode at the same 1 ms control period: CoT within 5 %, distance
// and speed within 2 % (docs/hardware.md: measured 3 % and 0.1 % here; the link's timing,
// late cycles holding the previous command, is most of the CoT's difference).
TEST_F(RobotBackendTest, EmulatorTrialMatchesTheSimulation) {
  robot::EmulatorConfig ec;
  ec.angle_noise = 2e-4;     // rad
  ec.rate_noise = 0.01;      // rad/s
  ec.position_noise = 2e-4;  // m
  ec.speed_noise = 0.005;    // m/s
  ec.current_noise = 0.01;   // A
  ec.voltage_noise = 0.05;   // V
  LiveEmulator emu(ec);
  RobotBackend backend(Options(emu->port()));
  const pb::Task task = GatedTask(2.0, pb::START_ORBIT);
  pb::Result r;
  for (int attempt = 0; attempt < 3; ++attempt) {  // a loaded machine may trip the watchdog
    r = backend.Evaluate(task);
    if (!r.aborted()) break;
  }
  ASSERT_FALSE(r.aborted()) << r.episode().abort_reason();
  ASSERT_TRUE(r.error().empty()) << r.error();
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

// States lost past the watchdog (a 60 ms blackout 0.3 s into the first trials): the
// supervisor switches the motors off in the first control cycle after the 10 ms timeout, the
// trial is reported aborted (never a cost), and the same task run again completes.
// "Within one cycle" is checked against the measured lateness of that cycle, so a loaded
// machine cannot make it pass or fail by itself.
TEST_F(RobotBackendTest, WatchdogStopsTheMotorsWithinOneCycleAndTheTrialIsRunAgain) {
  robot::EmulatorConfig ec;
  ec.blackout_at_s = 0.3;
  ec.blackout_for_s = 0.06;
  ec.blackout_trials = 3;
  LiveEmulator emu(ec);
  RobotBackend backend(Options(emu->port()));
  const pb::Task task = GatedTask(0.8, pb::START_ORBIT);
  // A stall of this process longer than 10 ms trips the robot's own command watchdog first
  // (also a safe stop, but not the one under test): try again, up to the three blackouts.
  pb::Result first;
  for (int attempt = 0; attempt < 3; ++attempt) {
    first = backend.Evaluate(task);
    if (first.episode().abort_reason().find("timeout") != std::string::npos) break;
  }
  ASSERT_TRUE(first.aborted());
  EXPECT_TRUE(first.episode().aborted());
  EXPECT_TRUE(std::isinf(first.cost()));
  EXPECT_NE(first.episode().abort_reason().find("timeout"), std::string::npos)
      << first.episode().abort_reason();
  ASSERT_FALSE(backend.supervisor().events().empty());
  EXPECT_EQ(backend.supervisor().events().back().kind, robot::SafetyEventKind::kWatchdog);
  EXPECT_EQ(backend.supervisor().last_sent().torque, (sim::ActuatorArray{0, 0, 0, 0}));
  // The stop came in the first cycle past the timeout: the newest state's age then exceeds
  // the watchdog by at most one period plus that cycle's own lateness (and the read's time).
  const double period = backend.link().period();
  const double age = backend.link().last_timeout_age_s();
  const auto& errors = backend.last_timing().start_error_s;
  ASSERT_FALSE(errors.empty());
  const double lateness = errors.back() * backend.link().info().time_scale;
  std::printf(
      "watchdog: state age at the stop %.3f ms (timeout 10 ms, period %.1f ms, that "
      "cycle %.3f ms late)\n",
      age * 1e3, period * 1e3, lateness * 1e3);
  EXPECT_GT(age, 0.010);
  EXPECT_LE(age, 0.010 + period + lateness + 0.0005);
  // The emulator saw the motors go off (DISABLE) and the robot stopped applying torque.
  for (int i = 0; i < 200 && emu->stats().disables == 0; ++i) {
    robot::SleepUntilNs(robot::MonotonicNs() + 1000000);
  }
  EXPECT_GE(emu->stats().disables, 1u);
  // Run again (as the coordinator does with an aborted result) until the blackouts are used
  // up: the task completes.
  pb::Task again = task;
  again.set_attempt(1);
  pb::Result second;
  for (int attempt = 0; attempt < 6; ++attempt) {
    second = backend.Evaluate(again);
    if (!second.aborted()) break;
  }
  ASSERT_FALSE(second.aborted()) << second.episode().abort_reason();
  EXPECT_TRUE(std::isfinite(second.cost()));
  EXPECT_GE(backend.trials(), 2);
}

// A limit violation (here a pitch limit tighter than the gait's own pitch) stops the motors
// in the first cycle: one command at most reached the robot.
TEST_F(RobotBackendTest, LimitViolationStopsTheMotorsAtOnce) {
  LiveEmulator emu(robot::EmulatorConfig{});
  RobotBackendOptions o = Options(emu->port());
  o.limits.max_pitch_rad = 0.01;
  RobotBackend backend(o);
  const pb::Result r = backend.Evaluate(GatedTask(0.5, pb::START_ORBIT));
  ASSERT_TRUE(r.aborted());
  EXPECT_NE(r.episode().abort_reason().find("pitch limit"), std::string::npos);
  ASSERT_EQ(backend.supervisor().events().size(), 1u);
  EXPECT_EQ(backend.supervisor().events()[0].kind, robot::SafetyEventKind::kPitchLimit);
  EXPECT_EQ(backend.link().stats().commands, 1u);  // the stop's own zero command
  for (int i = 0; i < 200 && emu->stats().disables == 0; ++i) {
    robot::SleepUntilNs(robot::MonotonicNs() + 1000000);
  }
  EXPECT_EQ(emu->stats().disables, 1u);
  EXPECT_LE(emu->stats().commands, 1u);
}

// The emergency stop (the flag a signal or the key sets) aborts a running trial.
TEST_F(RobotBackendTest, EmergencyStopAbortsTheTrial) {
  LiveEmulator emu(robot::EmulatorConfig{});
  RobotBackend backend(Options(emu->port()));
  // A loaded machine may abort a trial by the watchdog before the stop is pressed: try again.
  pb::Result r;
  for (int attempt = 0; attempt < 3; ++attempt) {
    estop = false;
    std::thread presser([&] {
      robot::SleepUntilNs(robot::MonotonicNs() + 200000000);
      estop = true;
    });
    r = backend.Evaluate(GatedTask(2.0, pb::START_ORBIT));
    presser.join();
    if (r.episode().abort_reason().find("emergency stop") != std::string::npos) break;
  }
  ASSERT_TRUE(r.aborted());
  EXPECT_NE(r.episode().abort_reason().find("emergency stop"), std::string::npos)
      << r.episode().abort_reason();
  // While it is engaged no trial starts.
  const pb::Result next = backend.Evaluate(GatedTask(0.5, pb::START_ORBIT));
  EXPECT_TRUE(next.aborted());
  EXPECT_EQ(next.episode().abort_reason(), "emergency stop engaged");
}

}  // namespace
}  // namespace ramone::worker
