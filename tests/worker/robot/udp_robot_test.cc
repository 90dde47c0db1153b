#include "worker/robot/udp_robot.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <stdexcept>
#include <thread>

#include "control/drive_electrics.h"
#include "sim/kinematics.h"
#include "sim/standing.h"
#include "worker/robot/clock.h"
#include "worker/robot/emulator.h"

namespace ramone::robot {
namespace {

// An emulator running in real time on a thread of its own, loopback only.
class LiveEmulator {
 public:
  explicit LiveEmulator(const EmulatorConfig& c)
      : emulator_(c), thread_([this] { emulator_.Run(stop_); }) {}
  ~LiveEmulator() {
    stop_ = true;
    thread_.join();
  }
  Emulator& operator*() { return emulator_; }
  Emulator* operator->() { return &emulator_; }

 private:
  std::atomic<bool> stop_{false};
  Emulator emulator_;
  std::thread thread_;
};

Reset StandingReset(const sim::Configuration& q) {
  return ResetFor(sim::RobotState::WithMotorsAtJoints(q, sim::Configuration{}),
                  ResetMode::kStanding);
}

TEST(RobotUrlTest, ParsesAndRejects) {
  const Endpoint e = ParseRobotUrl("udp://127.0.0.1:7411");
  EXPECT_EQ(e.host, "127.0.0.1");
  EXPECT_EQ(e.port, 7411);
  EXPECT_EQ(ParseRobotUrl("127.0.0.1:9").port, 9);
  EXPECT_THROW(ParseRobotUrl("tcp://127.0.0.1:7411"), std::invalid_argument);
  EXPECT_THROW(ParseRobotUrl("udp://127.0.0.1"), std::invalid_argument);
  EXPECT_THROW(ParseRobotUrl("udp://127.0.0.1:0"), std::invalid_argument);
  EXPECT_THROW(ParseRobotUrl("udp://127.0.0.1:70000"), std::invalid_argument);
  EXPECT_THROW(ParseRobotUrl("udp://robot.lab:7411"), std::invalid_argument);
}

TEST(UdpRobotTest, NobodyListeningIsALinkError) {
  UdpSocket placeholder("127.0.0.1", 0);  // a port that never answers
  UdpRobotConfig c;
  c.robot = {"127.0.0.1", placeholder.port()};
  c.connect_timeout_s = 0.2;
  UdpRobot robot(c);
  EXPECT_EQ(robot.Init().code, control::StatusCode::kLink);
  control::Sensors s;
  EXPECT_EQ(robot.Read(&s).code, control::StatusCode::kNotReady);
}

// Through the link: the robot's info, a reset to a standing pose, readings that are the
// model's (no noise set), commands that arrive as currents, and the pose held.
TEST(UdpRobotTest, TalksToTheEmulator) {
  TryRealtimePriority(80);  // when permitted: a loaded machine then delays this loop less
  EmulatorConfig ec;
  // The robot's own watchdog latches; a loaded machine that delays this loop's first command
  // past 10 ms would trip it. It is tested Tick by Tick in emulator_test.
  ec.command_timeout_s = 60.0;
  LiveEmulator emu(ec);
  UdpRobotConfig c;
  c.robot = {"127.0.0.1", emu->port()};
  UdpRobot robot(c);
  ASSERT_TRUE(robot.Init().ok());
  EXPECT_TRUE(robot.is_emulator());
  EXPECT_DOUBLE_EQ(robot.period(), 0.001);
  EXPECT_DOUBLE_EQ(robot.info().torque_constant[1],
                   control::TorqueConstant(ec.model.knee, ec.bus_voltage));
  const sim::Configuration pose = sim::StandingPose(ec.model, 0.22, -0.35);
  ASSERT_TRUE(robot.RequestReset(StandingReset(pose)).ok());
  for (int i = 0; i < 200 && emu->stats().resets == 0; ++i) SleepUntilNs(MonotonicNs() + 1000000);
  ASSERT_EQ(emu->stats().resets, 1u);
  ASSERT_TRUE(robot.Enable().ok());
  control::Sensors s;
  // Hold the pose with the motors for 50 periods.
  int ok_reads = 0;
  double max_current = 0.0;
  for (int i = 0; i < 50; ++i) {
    SleepUntilNs(MonotonicNs() + 1000000);
    const control::Status st = robot.Read(&s);
    if (!st.ok()) continue;  // a loaded machine may delay a state past the watchdog
    ++ok_reads;
    for (double i_motor : s.current) max_current = std::max(max_current, std::abs(i_motor));
    EXPECT_GE(s.bus_current, 0.0);
    control::Commands u;
    for (int k = 0; k < 4; ++k)
      u.torque[k] = 150.0 * (pose.joint[k] - s.motor[k]) - 8.0 * s.motor_rate[k];
    ASSERT_TRUE(robot.Write(u).ok());
  }
  ASSERT_GT(ok_reads, 0);
  EXPECT_NEAR(s.q.joint[1], pose.joint[1], 0.1);
  EXPECT_NEAR(s.q.y, pose.y, 0.02);
  EXPECT_TRUE(s.contact[0] && s.contact[1]);
  EXPECT_GT(s.time, 0.0);
  EXPECT_DOUBLE_EQ(s.bus_voltage, 48.0);
  EXPECT_GT(max_current, 0.0);  // the commands arrived as currents
  // Feet by forward kinematics of the measured pose.
  const auto feet = sim::FootCentres(ec.model, s.q);
  EXPECT_EQ(s.foot[0].x, feet[0].x);
  EXPECT_GT(emu->stats().commands, 0u);
  EXPECT_EQ(robot.stats().malformed, 0u);
  ASSERT_TRUE(robot.Disable().ok());
  for (int i = 0; i < 200 && emu->stats().disables == 0; ++i) SleepUntilNs(MonotonicNs() + 1000000);
  EXPECT_EQ(emu->stats().disables, 1u);
}

// States stop arriving (a blackout at the emulator): Read times out, and only once the newest
// state is older than the watchdog.
TEST(UdpRobotTest, ReadTimesOutWhenStatesStop) {
  EmulatorConfig ec;
  ec.command_timeout_s = 60.0;  // as above: the link's watchdog is the subject here
  ec.blackout_at_s = 0.02;
  ec.blackout_for_s = 10.0;
  LiveEmulator emu(ec);
  UdpRobotConfig c;
  c.robot = {"127.0.0.1", emu->port()};
  UdpRobot robot(c);
  ASSERT_TRUE(robot.Init().ok());
  ASSERT_TRUE(robot.Enable().ok());
  control::Sensors s;
  control::Status st;
  const std::int64_t give_up = MonotonicNs() + 3000000000LL;
  while (MonotonicNs() < give_up) {
    SleepUntilNs(MonotonicNs() + 500000);
    st = robot.Read(&s);
    if (st.code == control::StatusCode::kTimeout) {
      // Old by its arrival or by its own time stamp, whichever is older.
      EXPECT_GT(std::max(robot.newest_state_age_wall_s(), robot.newest_state_stamp_age_wall_s()),
                c.watchdog_s);
      EXPECT_GT(robot.last_timeout_age_s(), c.watchdog_s);
      break;
    }
    if (st.ok()) robot.Write({});
  }
  EXPECT_EQ(st.code, control::StatusCode::kTimeout);
  EXPECT_GT(emu->stats().states_lost, 0u);
  robot.Disable();
}

// The handshake's check, field by field (the link attack tests run it through a fake robot).
TEST(CheckRobotInfoTest, AcceptsTheModelsRobotAndNothingFarFromIt) {
  UdpRobotConfig c;
  RobotInfo info;
  info.torque_constant = NominalTorqueConstants(c.model, control::kNominalBusVoltage);
  EXPECT_EQ(CheckRobotInfo(info, c), nullptr);
  RobotInfo bad = info;
  bad.torque_constant[0] = info.torque_constant[0] / 1.26;
  EXPECT_NE(CheckRobotInfo(bad, c), nullptr);
  bad.torque_constant[0] = info.torque_constant[0] / 1.24;
  EXPECT_EQ(CheckRobotInfo(bad, c), nullptr);
  bad = info;
  bad.time_scale = 2.0;
  bad.flags = kFlagEmulator;
  EXPECT_NE(CheckRobotInfo(bad, c), nullptr);  // the worker was not told of an emulator
  c.emulator_allowed = true;
  EXPECT_EQ(CheckRobotInfo(bad, c), nullptr);
  bad.time_scale = 101.0;
  EXPECT_NE(CheckRobotInfo(bad, c), nullptr);
  bad = info;
  bad.period_ns = 1000001;
  EXPECT_NE(CheckRobotInfo(bad, c), nullptr);
  bad = info;
  bad.flags = kFlagEnabled;  // a state flag, not one of RobotInfo's
  EXPECT_NE(CheckRobotInfo(bad, c), nullptr);
  // The command current limit against the torque of the motor's limit.
  const std::array<double, 4> limit = DefaultMaxCurrents(c.model, control::kNominalBusVoltage);
  EXPECT_NEAR(limit[1] * info.torque_constant[1], 1.25 * c.model.knee.torque_limit(), 1e-9);
}

// Every trial after the first is a session of its own, against the real emulator; a second
// client cannot take the stream while the first has the motors on.
TEST(UdpRobotTest, ASessionPerTrialAndNoSecondClientWhileEnabled) {
  EmulatorConfig ec;
  ec.command_timeout_s = 60.0;  // the motors stay on without commands: this is about sessions
  LiveEmulator emu(ec);
  UdpRobotConfig c;
  c.robot = {"127.0.0.1", emu->port()};
  c.watchdog_s = 1.0;  // this test is about sessions, not timing
  UdpRobot robot(c);
  ASSERT_TRUE(robot.Init().ok());
  const std::uint64_t first = robot.session();
  ASSERT_TRUE(robot.Enable().ok());
  EXPECT_EQ(robot.session(), first);

  UdpRobotConfig c2 = c;
  c2.connect_timeout_s = 0.3;
  UdpRobot intruder(c2);
  EXPECT_EQ(intruder.Init().code, control::StatusCode::kLink);
  EXPECT_GE(emu->stats().hellos_refused, 1u);
  const std::uint64_t states = robot.stats().states;
  control::Sensors s;
  for (int i = 0; i < 2000 && robot.stats().states == states; ++i) {
    SleepUntilNs(MonotonicNs() + 1000000);
    robot.Read(&s);
  }
  EXPECT_GT(robot.stats().states, states);  // the stream is still the first client's
  EXPECT_EQ(robot.stats().foreign, 0u);

  ASSERT_TRUE(robot.Disable().ok());
  for (int i = 0; i < 2000 && emu->stats().disables == 0; ++i) {
    SleepUntilNs(MonotonicNs() + 1000000);
  }
  ASSERT_TRUE(robot.RequestReset(StandingReset(sim::StandingPose(ec.model, 0.22, -0.35))).ok());
  for (int i = 0; i < 2000 && emu->stats().resets == 0; ++i) SleepUntilNs(MonotonicNs() + 1000000);
  ASSERT_TRUE(robot.Enable().ok());
  EXPECT_NE(robot.session(), first);
  EXPECT_EQ(robot.stats().sessions, 2u);
  EXPECT_EQ(emu->stats().sessions, 2u);
  robot.Disable();
}

}  // namespace
}  // namespace ramone::robot
