// The attacks of the robot link's review, each run by a scripted fake robot (fake_robot.h)
// against the real UdpRobot (and where the stop matters, the real SafetySupervisor ->
// PacedRobot -> UdpRobot chain), each asserting its evidence: the largest current the robot
// was commanded, the age of the data acted on, the trial stopped or the packet ignored, the
// counters. No assertion on wall-clock windows: the fake robot sends states only when told,
// the tests wait for counts, and where a fresh state must be accepted the watchdog is 1 s
// for work that takes microseconds.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <thread>

#include "tests/worker/robot/fake_robot.h"
#include "worker/robot/paced_robot.h"
#include "worker/robot/supervisor.h"
#include "worker/robot/udp_robot.h"

namespace ramone::robot {
namespace {

using control::StatusCode;
using testing::FakeRobot;
using testing::RobotLikeInfo;
using testing::StandingState;

UdpRobotConfig Config(const FakeRobot& fake, double watchdog_s = 1.0) {
  UdpRobotConfig c;
  c.robot = {"127.0.0.1", fake.port()};
  c.watchdog_s = watchdog_s;
  c.connect_timeout_s = 1.0;
  return c;
}

// A state carrying a marker in body_x, to tell which one a Read returned.
State Marked(double x) {
  State s = StandingState();
  s.body_x = x;
  return s;
}

// Reads until `done` holds: until the datagrams the test sent have all been delivered
// (loopback usually has them in the socket when sendto returns, but a loaded machine may defer
// that). At most 10 s, a bound for a broken test only. Returns the last Read's status.
control::Status ReadUntil(UdpRobot* link, control::Sensors* s, const std::function<bool()>& done) {
  control::Status st = link->Read(s);
  for (int i = 0; i < 10000 && !done(); ++i) {
    SleepUntilNs(MonotonicNs() + 1000000);
    st = link->Read(s);
  }
  return st;
}

void Connect(FakeRobot* fake, UdpRobot* robot) {
  ASSERT_TRUE(robot->Init().ok());
  ASSERT_TRUE(robot->Enable().ok());
  ASSERT_EQ(fake->session(), robot->session());
}

// --- 1. HELLO_REPLY at any time; bad robot info.

// A HELLO_REPLY in the middle of a trial, with a torque constant 1000 times too small (which
// made 166.7 A of 0.167 A before) and the emulator bit: a protocol error that stops the
// trial through the supervisor at the next Read; the stored info is untouched and the robot
// never saw a current above the limit.
TEST(LinkAttackTest, HelloReplyDuringATrialStopsIt) {
  FakeRobot fake;
  fake.set_echo(true);
  UdpRobot link(Config(fake));
  PacedRobot paced(&link, 1.0, 1000);
  const sim::ModelParams model;
  SafetySupervisor supervisor(&paced, model, {.watchdog_s = 1.0}, nullptr,
                              RobotLikeInfo().torque_constant);
  ASSERT_TRUE(supervisor.Init().ok());
  ASSERT_TRUE(supervisor.Enable().ok());
  control::Sensors s;
  control::Commands u;
  u.torque = {5.0, 5.0, 5.0, 5.0};
  for (int i = 0; i < 5; ++i) {
    ASSERT_TRUE(supervisor.Read(&s).ok()) << i;
    ASSERT_TRUE(supervisor.Write(u).ok()) << i;
  }
  RobotInfo evil = RobotLikeInfo();
  evil.flags = kFlagEmulator;
  for (double& k : evil.torque_constant) k *= 1e-3;
  fake.SendHelloReply(evil);
  control::Status st;
  for (int i = 0; i < 10000 && st.ok(); ++i) {
    st = supervisor.Read(&s);
    if (st.ok()) {
      ASSERT_TRUE(supervisor.Write(u).ok());
    }
  }
  EXPECT_EQ(st.code, StatusCode::kLink);
  EXPECT_TRUE(supervisor.stopped());
  ASSERT_FALSE(supervisor.events().empty());
  EXPECT_EQ(supervisor.events().back().kind, SafetyEventKind::kLinkError);
  EXPECT_EQ(link.stats().protocol_errors, 1u);
  EXPECT_FALSE(link.is_emulator());
  EXPECT_EQ(link.info().torque_constant, RobotLikeInfo().torque_constant);
  ASSERT_TRUE(fake.WaitUntil([&] { return fake.disables() >= 1; }));
  // 5 N m through the committed k_t, never through the evil one; the stop's own command is 0.
  const std::array<double, 4> k = RobotLikeInfo().torque_constant;
  EXPECT_NEAR(fake.max_abs_current(), 5.0 / std::min(k[0], k[1]), 1e-12);
  EXPECT_EQ(fake.currents().back(), (std::array<double, 4>{0, 0, 0, 0}));
}

// A HELLO_REPLY whose time scale is NaN fails to decode: counted as malformed, nothing of it
// taken, and the trial goes on.
TEST(LinkAttackTest, AMalformedHelloReplyTakesNoEffect) {
  FakeRobot fake;
  UdpRobot link(Config(fake));
  Connect(&fake, &link);
  RobotInfo evil = RobotLikeInfo();
  evil.time_scale = std::numeric_limits<double>::quiet_NaN();
  evil.torque_constant = {1e-3, 1e-3, 1e-3, 1e-3};
  fake.SendHelloReply(evil);
  fake.SendState(Marked(0.7));
  control::Sensors s;
  ASSERT_TRUE(ReadUntil(&link, &s, [&] { return s.q.x == 0.7; }).ok());
  EXPECT_EQ(link.stats().malformed, 1u);
  EXPECT_EQ(link.stats().protocol_errors, 0u);
  EXPECT_EQ(link.info().time_scale, 1.0);
  EXPECT_EQ(link.info().torque_constant, RobotLikeInfo().torque_constant);
}

// The handshake's answer is checked whole before anything of it is used: each of these makes
// Init fail, and the robot is never enabled.
TEST(LinkAttackTest, TheHandshakeRefusesBadRobotInfo) {
  auto refused = [](const RobotInfo& info, bool emulator_allowed = false) {
    FakeRobot fake(info);
    UdpRobotConfig c = Config(fake);
    c.connect_timeout_s = 2.0;  // reached only by the NaN answer, which never decodes
    c.emulator_allowed = emulator_allowed;
    UdpRobot link(c);
    const control::Status st = link.Init();
    EXPECT_EQ(fake.enables(), 0);
    return st.code == StatusCode::kLink;
  };
  auto with = [](auto change) {
    RobotInfo info = RobotLikeInfo();
    change(info);
    return info;
  };
  EXPECT_FALSE(refused(RobotLikeInfo()));
  EXPECT_TRUE(refused(with([](RobotInfo& i) { i.time_scale = 0.0; })));
  EXPECT_TRUE(refused(with([](RobotInfo& i) { i.time_scale = 1e-9; })));
  EXPECT_TRUE(refused(with([](RobotInfo& i) { i.time_scale = -1.0; })));
  EXPECT_TRUE(refused(with([](RobotInfo& i) { i.time_scale = std::nan(""); })));  // malformed
  EXPECT_TRUE(refused(with([](RobotInfo& i) { i.time_scale = 4.0; })));           // a robot's is 1
  // An emulator's scale: only with both the worker's word and the robot's flag.
  EXPECT_TRUE(refused(with([](RobotInfo& i) { i.time_scale = 4.0; }), true));
  EXPECT_FALSE(refused(with([](RobotInfo& i) {
                         i.time_scale = 4.0;
                         i.flags = kFlagEmulator;
                       }),
                       true));
  EXPECT_TRUE(refused(with([](RobotInfo& i) {
    i.time_scale = 4.0;
    i.flags = kFlagEmulator;
  })));
  EXPECT_TRUE(refused(with([](RobotInfo& i) { i.torque_constant[1] = 1e-3; })));
  EXPECT_TRUE(refused(with([](RobotInfo& i) { i.torque_constant[2] = -6.1; })));
  EXPECT_TRUE(refused(with([](RobotInfo& i) { i.torque_constant[3] *= 1.3; })));
  EXPECT_TRUE(refused(with([](RobotInfo& i) { i.num_actuators = 3; })));
  EXPECT_TRUE(refused(with([](RobotInfo& i) { i.period_ns = 2000000; })));
  EXPECT_TRUE(refused(with([](RobotInfo& i) { i.flags = 1u << 20; })));
}

// The 166.7 A attack with the torque constant let through (a configuration that accepts any
// k_t): the supervisor clips the torque to the motor's limit, 16.8 N m, which over k_t = 0.1
// would be 168 A; the link's own clamp sends at most max_current (3.4 A) and counts it.
TEST(LinkAttackTest, TheCurrentClampHoldsWhateverTheTorqueConstantSays) {
  RobotInfo info = RobotLikeInfo();
  info.torque_constant = {0.1, 0.1, 0.1, 0.1};
  FakeRobot fake(info);
  fake.set_echo(true);
  UdpRobotConfig c = Config(fake);
  c.torque_constant_tolerance = 1e6;  // the slip
  UdpRobot link(c);
  PacedRobot paced(&link, 1.0, 1000);
  const sim::ModelParams model;
  ASSERT_TRUE(paced.Init().ok());
  SafetySupervisor supervisor(&paced, model, {.watchdog_s = 1.0}, nullptr, info.torque_constant);
  ASSERT_TRUE(supervisor.Enable().ok());
  control::Sensors s;
  control::Commands u;
  u.torque = {100.0, -100.0, 100.0, -100.0};
  for (int i = 0; i < 5; ++i) {
    ASSERT_TRUE(supervisor.Read(&s).ok()) << i;
    ASSERT_TRUE(supervisor.Write(u).ok()) << i;
  }
  ASSERT_TRUE(fake.WaitUntil([&] { return fake.commands() >= 5; }));
  const std::array<double, 4> limit = DefaultMaxCurrents(model, control::kNominalBusVoltage);
  EXPECT_NEAR(limit[0], 1.25 * model.hip.torque_limit() / (48.0 / model.hip.no_load_speed), 1e-12);
  EXPECT_LT(limit[0], 3.5);
  EXPECT_LE(fake.max_abs_current(), std::max(limit[0], limit[1]));
  EXPECT_EQ(fake.currents().back()[1], -limit[1]);
  EXPECT_EQ(link.stats().clipped, 20u);
  EXPECT_EQ(link.max_current(), limit);
  std::printf(
      "largest current commanded: %.3f A (limit %.3f A; through k_t 0.1 it would be "
      "%.1f A)\n",
      fake.max_abs_current(), std::max(limit[0], limit[1]), model.knee.torque_limit() / 0.1);
}

// --- 2. Empty datagrams and queued states.

// 100 empty datagrams from the robot's address and 100 from a stranger (all the socket's
// buffer holds with the states), then five states: the Read takes them all, counts the
// empty and foreign ones and returns the newest state.
TEST(LinkAttackTest, EmptyDatagramsAreCountedAndCannotHideStates) {
  FakeRobot fake;
  UdpRobot link(Config(fake));
  Connect(&fake, &link);
  UdpSocket stranger("127.0.0.1", 0);
  const sockaddr_in worker = fake.client();
  for (int i = 0; i < 100; ++i) {
    fake.SendRaw(nullptr, 0);
    stranger.SendTo(worker, nullptr, 0);
  }
  for (int i = 1; i <= 5; ++i) fake.SendState(Marked(i));
  control::Sensors s;
  ASSERT_TRUE(ReadUntil(&link, &s,
                        [&] {
                          return s.q.x == 5.0 && link.stats().empty == 200 &&
                                 link.stats().foreign == 100;
                        })
                  .ok())
      << link.stats().empty << " empty, " << link.stats().foreign << " foreign, x " << s.q.x;
  EXPECT_EQ(link.stats().empty, 200u);
  EXPECT_EQ(link.stats().foreign, 100u);
  EXPECT_EQ(link.stats().states, 6u);  // the Enable's and these five
  EXPECT_EQ(link.stats().drain_limits, 0u);
}

// The attack of the review as it ran: a trial through supervisor, pacing and link while
// empty datagrams pour in from the robot's address and from a stranger. The data acted on is
// never older than the 10 ms watchdog (the trial runs its 300 cycles, or a loaded machine
// makes the watchdog stop it: nothing else), and the flood is counted.
TEST(LinkAttackTest, AnEmptyDatagramFloodNeverDelaysTheDataActedOn) {
  FakeRobot fake;
  fake.set_echo(true);
  UdpRobot link(Config(fake, 0.010));
  PacedRobot paced(&link, 1.0, 1000);
  const sim::ModelParams model;
  SafetySupervisor supervisor(&paced, model, {.watchdog_s = 0.010}, nullptr,
                              RobotLikeInfo().torque_constant);
  ASSERT_TRUE(supervisor.Init().ok());
  std::atomic<bool> stop{false};
  std::atomic<long> sent{0};
  std::thread flood([&] {
    UdpSocket stranger("127.0.0.1", 0);
    const sockaddr_in worker = fake.client();
    while (!stop) {
      for (int i = 0; i < 10; ++i) {  // 20 a millisecond: 300 in 15 ms
        fake.SendRaw(nullptr, 0);
        stranger.SendTo(worker, nullptr, 0);
      }
      sent += 20;
      SleepUntilNs(MonotonicNs() + 1000000);
    }
  });
  while (sent < 100) SleepUntilNs(MonotonicNs() + 1000000);
  ASSERT_TRUE(supervisor.Enable().ok());
  control::Sensors s;
  control::Status st;
  int cycles = 0;
  for (; cycles < 300; ++cycles) {
    st = supervisor.Read(&s);
    if (!st.ok()) break;
    ASSERT_TRUE(supervisor.Write({}).ok());
  }
  stop = true;
  flood.join();
  EXPECT_TRUE(cycles == 300 || st.code == StatusCode::kTimeout) << control::StatusCodeName(st.code);
  EXPECT_LE(link.max_read_age_s(), 0.010);
  EXPECT_GT(link.stats().empty, 0u);
  EXPECT_GT(link.stats().foreign, 0u);
  EXPECT_EQ(link.stats().malformed, link.stats().empty - link.stats().foreign);
  std::printf(
      "%d cycles under a flood of %ld empty datagrams (%llu read): oldest data acted on "
      "%.2f ms\n",
      cycles, sent.load(), static_cast<unsigned long long>(link.stats().empty),
      link.max_read_age_s() * 1e3);
}

// A full socket buffer is drained, never queued behind: of 400 states sent at once (more
// than the socket holds) every Read returns the newest that arrived. With a bound of 10
// datagrams per Read a flood costs Reads, which count it.
TEST(LinkAttackTest, AFullSocketBufferIsDrainedToTheNewestState) {
  FakeRobot fake;
  UdpRobot link(Config(fake));
  Connect(&fake, &link);
  for (int i = 1; i <= 400; ++i) fake.SendState(Marked(i));
  control::Sensors s;
  for (int i = 0; i < 20; ++i) {
    ASSERT_TRUE(link.Read(&s).ok());
    // Markers count the states in order; the kernel drops those that did not fit.
    EXPECT_GE(s.q.x, static_cast<double>(link.stats().states - 1));
  }
  EXPECT_GT(link.stats().states, 10u);
  EXPECT_EQ(link.stats().stale, 0u);

  FakeRobot fake2;
  UdpRobotConfig c = Config(fake2);
  c.max_drain = 10;
  UdpRobot bounded(c);
  Connect(&fake2, &bounded);
  for (int i = 0; i < 45; ++i) fake2.SendRaw(nullptr, 0);
  fake2.SendState(Marked(9.0));
  int reads = 0;
  ASSERT_TRUE(ReadUntil(&bounded, &s, [&] {
                ++reads;
                return s.q.x == 9.0;
              }).ok());
  EXPECT_GE(reads, 5);  // 46 datagrams, 10 a Read
  EXPECT_EQ(bounded.stats().empty, 45u);
  EXPECT_GE(bounded.stats().drain_limits, 1u);
  EXPECT_LE(bounded.stats().drain_limits, 4u);
}

// Data 150 ms old by the robot's own time stamp, arriving now: the 10 ms watchdog stops the
// trial at the first Read (it was acted on for 2.5 s before), and the only command after it
// is the stop's zero.
TEST(LinkAttackTest, AStateOldByItsTimeStampStopsTheTrial) {
  FakeRobot fake;
  fake.set_echo(true);
  UdpRobot link(Config(fake, 0.010));
  PacedRobot paced(&link, 1.0, 1000);
  const sim::ModelParams model;
  SafetySupervisor supervisor(&paced, model, {.watchdog_s = 0.010}, nullptr,
                              RobotLikeInfo().torque_constant);
  ASSERT_TRUE(supervisor.Init().ok());
  // From the handshake on, every state the robot sends is 150 ms old when it leaves.
  fake.set_stamp_shift_ns(-150000000);
  ASSERT_TRUE(supervisor.Enable().ok());
  const std::uint64_t commands_before = fake.commands();
  for (int i = 0; i < 20; ++i) fake.SendState(Marked(1.0));
  control::Sensors s;
  const control::Status st = supervisor.Read(&s);
  EXPECT_EQ(st.code, StatusCode::kTimeout);
  EXPECT_TRUE(supervisor.stopped());
  EXPECT_EQ(supervisor.events().back().kind, SafetyEventKind::kWatchdog);
  // 150 ms less the handshake answer's own transit, which the clock offset holds.
  EXPECT_GT(link.last_timeout_age_s(), 0.140);
  EXPECT_LT(link.max_read_age_s(), 0.0);  // nothing was acted on
  ASSERT_TRUE(fake.WaitUntil([&] { return fake.disables() >= 1; }));
  EXPECT_EQ(fake.commands(), commands_before + 1);
  EXPECT_EQ(fake.currents().back(), (std::array<double, 4>{0, 0, 0, 0}));
  std::printf(
      "state %.1f ms old by its time stamp: stopped at the first Read, %llu command "
      "after it (the stop's zero)\n",
      link.last_timeout_age_s() * 1e3,
      static_cast<unsigned long long>(fake.commands() - commands_before));
}

// The same on the link alone with a generous watchdog: what a Read returns is never older
// than the watchdog by either clock, and its age is recorded; a state stamped ahead of the
// clock (by more than the handshake's round trip), or before the newest, is refused.
TEST(LinkAttackTest, TheAgeOfTheDataActedOnIsBoundedByBothClocks) {
  FakeRobot fake;
  UdpRobot link(Config(fake, 0.5));
  Connect(&fake, &link);
  control::Sensors s;
  fake.SendState(Marked(1.0));
  ASSERT_TRUE(ReadUntil(&link, &s, [&] { return s.q.x == 1.0; }).ok());
  EXPECT_GE(link.last_read_age_s(), 0.0);
  EXPECT_LE(link.max_read_age_s(), 0.5);
  FakeRobot::StateOptions o;
  o.stamp_shift_ns = -10000000000;  // measured before the newest
  fake.SendState(Marked(2.0), o);
  o.stamp_shift_ns = 5000000000;  // from the future
  fake.SendState(Marked(3.0), o);
  ReadUntil(&link, &s, [&] { return link.stats().bad_stamps == 2; });
  EXPECT_EQ(link.stats().bad_stamps, 2u);
  EXPECT_EQ(s.q.x, 1.0);

  // A robot whose every state is 2 s old: never acted on.
  FakeRobot old;
  UdpRobot stale(Config(old, 0.5));
  ASSERT_TRUE(stale.Init().ok());
  old.set_stamp_shift_ns(-2000000000);
  ASSERT_TRUE(stale.Enable().ok());
  EXPECT_EQ(stale.Read(&s).code, StatusCode::kTimeout);
  EXPECT_GT(stale.last_timeout_age_s(), 1.9);
  EXPECT_LT(stale.max_read_age_s(), 0.0);
}

// --- 5. No session.

// A stranger that knows the session id and the worker's port sends a valid state: not taken.
// A state of another session from the robot's own address: not taken either.
TEST(LinkAttackTest, StatesFromOutsideTheSessionAreIgnored) {
  FakeRobot fake;
  UdpRobot link(Config(fake));
  Connect(&fake, &link);
  fake.SendState(Marked(1.0));
  UdpSocket stranger("127.0.0.1", 0);
  State forged = Marked(66.0);
  forged.flags |= kFlagEstop;
  std::uint8_t out[kMaxPacketSize];
  const std::size_t n = Encode({kProtocolVersion, MessageType::kState, 1000, 0,
                                static_cast<std::uint64_t>(MonotonicNs()), link.session()},
                               forged, out);
  ASSERT_TRUE(stranger.SendTo(fake.client(), out, n));
  FakeRobot::StateOptions other;
  other.session = link.session() + 1;
  fake.SendState(forged, other);
  control::Sensors s;
  ASSERT_TRUE(ReadUntil(&link, &s, [&] { return link.stats().foreign == 2; }).ok());
  EXPECT_EQ(s.q.x, 1.0);
  EXPECT_EQ(link.stats().foreign, 2u);
}

// A replayed state (sequence 10 after 5000) is stale and not taken.
TEST(LinkAttackTest, AReplayedStateIsNotTaken) {
  FakeRobot fake;
  UdpRobot link(Config(fake));
  Connect(&fake, &link);
  FakeRobot::StateOptions o;
  o.sequence = 5000;
  fake.SendState(Marked(5000.0), o);
  o.sequence = 10;
  fake.SendState(Marked(10.0), o);
  control::Sensors s;
  ASSERT_TRUE(ReadUntil(&link, &s, [&] { return link.stats().stale == 1; }).ok());
  EXPECT_EQ(s.q.x, 5000.0);
  EXPECT_EQ(link.stats().stale, 1u);
}

// --- 6. Sequence numbers that never restart.

// A state with sequence 0xFFFFFFFF ends what its session can carry (later ones are stale and
// the watchdog ends the trial), but the next trial is a new session counting from 1 again.
TEST(LinkAttackTest, SequenceMaxEndsOnlyItsSession) {
  FakeRobot fake;
  UdpRobot link(Config(fake, 0.5));
  Connect(&fake, &link);
  const std::uint64_t first = link.session();
  FakeRobot::StateOptions o;
  o.sequence = 0xFFFFFFFFu;
  fake.SendState(Marked(1.0), o);
  control::Sensors s;
  ASSERT_TRUE(ReadUntil(&link, &s, [&] { return s.q.x == 1.0; }).ok());
  o.sequence = 7;
  fake.SendState(Marked(2.0), o);
  ASSERT_TRUE(ReadUntil(&link, &s, [&] { return link.stats().stale == 1; }).ok());
  EXPECT_EQ(s.q.x, 1.0);
  EXPECT_EQ(link.stats().stale, 1u);
  ASSERT_TRUE(link.Disable().ok());
  ASSERT_TRUE(link.Enable().ok());
  EXPECT_NE(link.session(), first);
  EXPECT_EQ(fake.session(), link.session());
  EXPECT_EQ(fake.sessions(), 2);
  fake.SendState(Marked(3.0));
  ASSERT_TRUE(ReadUntil(&link, &s, [&] { return s.q.x == 3.0; }).ok());
  EXPECT_LT(fake.sequence(), 10u);  // the robot counts from 1 in the new session
}

// An adapter that restarts forgets the session and counts from 1: its trial ends (its states
// stop), the next trial's handshake finds it again and its low sequences are taken.
TEST(LinkAttackTest, AnAdapterRestartIsANewSession) {
  FakeRobot fake;
  UdpRobot link(Config(fake, 0.5));
  Connect(&fake, &link);
  FakeRobot::StateOptions o;
  o.sequence = 100000;
  fake.SendState(Marked(1.0), o);
  control::Sensors s;
  ASSERT_TRUE(ReadUntil(&link, &s, [&] { return s.q.x == 1.0; }).ok());
  fake.Restart();
  ASSERT_TRUE(link.Disable().ok());
  // The next trial's reset opens its session; the ENABLE is sent in the same one.
  ASSERT_TRUE(link.RequestReset(Reset{}).ok());
  EXPECT_EQ(fake.sessions(), 2);
  ASSERT_TRUE(link.Enable().ok());
  EXPECT_EQ(fake.sessions(), 2);
  EXPECT_EQ(fake.session(), link.session());
  for (int i = 1; i <= 3; ++i) fake.SendState(Marked(10.0 + i));
  ASSERT_TRUE(ReadUntil(&link, &s, [&] { return s.q.x == 13.0; }).ok());
  EXPECT_EQ(link.stats().sessions, 2u);
}

// --- 7 (the link's half). The robot's own watchdog tripped: the link reports a fault.
TEST(LinkAttackTest, TheRobotsWatchdogFlagIsAFault) {
  FakeRobot fake;
  UdpRobot link(Config(fake));
  Connect(&fake, &link);
  State tripped = StandingState();
  tripped.flags = kFlagWatchdog | kFlagContact0 | kFlagContact1;
  fake.SendState(tripped);
  control::Sensors s;
  EXPECT_EQ(ReadUntil(&link, &s, [&] { return link.stats().states == 2; }).code,
            StatusCode::kFault);
}

}  // namespace
}  // namespace ramone::robot
