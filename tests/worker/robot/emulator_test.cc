#include "worker/robot/emulator.h"

#include <gtest/gtest.h>

#include <stdexcept>

#include "control/drive_electrics.h"
#include "sim/standing.h"
#include "worker/robot/clock.h"

namespace ramone::robot {
namespace {

// A client of the emulator on a raw socket, speaking v2 in session `session`.
struct RawClient {
  UdpSocket socket{"127.0.0.1", 0};
  std::uint64_t session = 0x5E55104;
  std::uint32_t seq = 0;
  std::uint64_t session_seen = 0;  // of the last packet received
  int replies = 0;                 // HELLO_REPLYs received

  static sockaddr_in To(const Emulator& e) { return ToSockaddr({"127.0.0.1", e.port()}); }
  Header Next(MessageType t) { return {kProtocolVersion, t, ++seq, 0, 0, session}; }
  void SendEmpty(const Emulator& e, MessageType t) {
    std::uint8_t out[kMaxPacketSize];
    const std::size_t n = EncodeEmpty(t, Next(t), out);
    ASSERT_TRUE(socket.SendTo(To(e), out, n));
  }
  void SendCommand(const Emulator& e, const std::array<double, 4>& current) {
    std::uint8_t out[kMaxPacketSize];
    Command c;
    c.current = current;
    const std::size_t n = Encode(Next(MessageType::kCommand), c, out);
    ASSERT_TRUE(socket.SendTo(To(e), out, n));
  }
  void SendReset(const Emulator& e, const Reset& r) {
    std::uint8_t out[kMaxPacketSize];
    const std::size_t n = Encode(Next(MessageType::kReset), r, out);
    ASSERT_TRUE(socket.SendTo(To(e), out, n));
  }
  // Takes what has arrived (waiting up to wait_ns for the first datagram): the newest state
  // in *s, true when there was one.
  bool Receive(State* s, std::int64_t wait_ns) {
    bool got = false;
    std::uint8_t buf[kMaxPacketSize + 1];
    sockaddr_in from{};
    while (socket.Wait(got ? 0 : wait_ns)) {
      const UdpSocket::Received r = socket.Receive(buf, sizeof(buf), &from);
      if (!r.datagram()) break;
      Header h;
      if (DecodeHeader(buf, r.size, &h) != DecodeError::kNone) continue;
      session_seen = h.session;
      if (h.type == MessageType::kHelloReply) ++replies;
      if (h.type == MessageType::kState && Decode(buf, r.size, s) == DecodeError::kNone) {
        got = true;
      }
    }
    return got;
  }
};

// The emulator driven period by period (Tick) from raw sockets: no real time involved.
class EmulatorTest : public ::testing::Test {
 protected:
  RawClient main;
  UdpSocket& client = main.socket;
  sockaddr_in To(const Emulator& e) { return RawClient::To(e); }
  void SendEmpty(const Emulator& e, MessageType t) { main.SendEmpty(e, t); }
  void SendCommand(const Emulator& e, const std::array<double, 4>& current) {
    main.SendCommand(e, current);
  }
  // Ticks once (after the datagrams sent have arrived) and returns the newest state.
  bool TickAndReceive(Emulator* e, State* s) {
    client.Wait(1000000);  // nothing to wait for usually; lets loopback deliver
    e->Tick(MonotonicNs());
    return main.Receive(s, 50000000);
  }
  // HELLO, ENABLE and a first command from `main`: the emulator running a trial.
  void StartTrial(Emulator* e) {
    State s;
    SendEmpty(*e, MessageType::kHello);
    ASSERT_TRUE(TickAndReceive(e, &s));
    SendEmpty(*e, MessageType::kEnable);
    SendCommand(*e, {0.5, 0.5, 0.5, 0.5});
    ASSERT_TRUE(TickAndReceive(e, &s));
    ASSERT_TRUE(s.flags & kFlagEnabled);
    ASSERT_EQ(e->stats().commands, 1u);
  }
};

TEST_F(EmulatorTest, RejectsBadConfigNamingTheField) {
  EmulatorConfig c;
  c.time_scale = 0.0;
  EXPECT_THROW(Validate(c), std::invalid_argument);
  c = {};
  c.loss = 1.0;
  try {
    Validate(c);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("loss"), std::string::npos);
  }
  c = {};
  c.angle_noise = -1.0;
  EXPECT_THROW(Validate(c), std::invalid_argument);
}

TEST_F(EmulatorTest, HelloEnableCommandAndTheRobotsOwnWatchdog) {
  EmulatorConfig c;
  Emulator e(c);
  SendEmpty(e, MessageType::kHello);
  State s;
  // The reply to HELLO comes first, then states.
  client.Wait(50000000);
  e.Tick(MonotonicNs());
  std::uint8_t buf[kMaxPacketSize + 1];
  sockaddr_in from{};
  ASSERT_TRUE(client.Wait(100000000));
  const std::size_t n = client.Receive(buf, sizeof(buf), &from).size;
  Header reply;
  ASSERT_EQ(DecodeHeader(buf, n, &reply), DecodeError::kNone);
  EXPECT_EQ(reply.session, main.session);  // the session the client proposed
  EXPECT_EQ(reply.sequence, 1u);
  RobotInfo info;
  ASSERT_EQ(Decode(buf, n, &info), DecodeError::kNone);
  EXPECT_TRUE(info.flags & kFlagEmulator);
  EXPECT_EQ(info.period_ns, 1000000u);
  EXPECT_DOUBLE_EQ(info.torque_constant[0], 48.0 / c.model.hip.no_load_speed);

  ASSERT_TRUE(TickAndReceive(&e, &s));
  EXPECT_FALSE(s.flags & kFlagEnabled);
  SendEmpty(e, MessageType::kEnable);
  SendCommand(e, {0.5, 0.5, 0.5, 0.5});
  ASSERT_TRUE(TickAndReceive(&e, &s));
  EXPECT_TRUE(s.flags & kFlagEnabled);
  EXPECT_EQ(s.robot_time_ns, 1000000u);
  EXPECT_NEAR(s.current[0], 0.5, 1e-12);  // applied: below the motor's limit
  EXPECT_EQ(e.stats().commands, 1u);
  // No more commands: 10 ms later the robot's watchdog switches the motors off.
  for (int i = 0; i < 12; ++i) ASSERT_TRUE(TickAndReceive(&e, &s));
  EXPECT_TRUE(s.flags & kFlagWatchdog);
  EXPECT_EQ(s.current[0], 0.0);
  EXPECT_EQ(e.stats().watchdog_trips, 1u);
  EXPECT_NEAR(e.stats().last_torque_time_s, 0.010, 1e-9);
  // A reset is refused while enabled, taken once disabled.
  Reset r;
  r.body_y = 0.6;
  main.SendReset(e, r);
  ASSERT_TRUE(TickAndReceive(&e, &s));
  EXPECT_EQ(e.stats().resets, 0u);
  SendEmpty(e, MessageType::kDisable);
  ASSERT_TRUE(TickAndReceive(&e, &s));
  const sim::Configuration pose = sim::StandingPose(c.model, 0.25, -0.3);
  r = Reset{};
  r.body_x = pose.x;
  r.body_y = pose.y;
  r.joint = r.motor = pose.joint;
  main.SendReset(e, r);
  ASSERT_TRUE(TickAndReceive(&e, &s));
  EXPECT_EQ(e.stats().resets, 1u);
  EXPECT_FALSE(s.flags & kFlagEnabled);
  EXPECT_NEAR(s.joint[1], pose.joint[1], 1e-9);
  EXPECT_NEAR(s.body_y, pose.y, 1e-9);
}

TEST_F(EmulatorTest, MalformedPacketsAreCountedAndLossDropsStates) {
  EmulatorConfig c;
  c.loss = 0.5;
  c.seed = 3;
  Emulator e(c);
  const std::uint8_t junk[40] = {1, 2, 3};
  // HELLO until one arrives through the loss.
  for (int i = 0; i < 20 && e.stats().malformed == 0; ++i) {
    SendEmpty(e, MessageType::kHello);
    ASSERT_TRUE(client.SendTo(To(e), junk, sizeof(junk)));
    State s;
    TickAndReceive(&e, &s);
  }
  EXPECT_GE(e.stats().malformed, 1u);
  for (int i = 0; i < 200; ++i) e.Tick(MonotonicNs());
  const EmulatorStats st = e.stats();
  EXPECT_GT(st.states_lost, 60u);
  EXPECT_GT(st.states_sent, 60u);
  EXPECT_GT(st.packets_lost, 0u);
}

// Only the session's client counts: ENABLE and COMMAND with the right session id from another
// port, and from the client's port with another session id, are dropped and counted.
TEST_F(EmulatorTest, PacketsFromOutsideTheSessionAreDropped) {
  EmulatorConfig c;
  Emulator e(c);
  State s;
  SendEmpty(e, MessageType::kHello);
  ASSERT_TRUE(TickAndReceive(&e, &s));
  EXPECT_EQ(main.session_seen, main.session);  // states carry the session
  RawClient stranger;
  stranger.session = main.session;  // it knows the id
  stranger.SendEmpty(e, MessageType::kEnable);
  stranger.SendCommand(e, {2, 2, 2, 2});
  main.session = 0x0BAD;
  SendEmpty(e, MessageType::kEnable);
  ASSERT_TRUE(TickAndReceive(&e, &s));
  EXPECT_FALSE(s.flags & kFlagEnabled);
  EXPECT_EQ(e.stats().enables, 0u);
  EXPECT_EQ(e.stats().commands, 0u);
  EXPECT_EQ(e.stats().foreign, 3u);
  EXPECT_FALSE(stranger.Receive(&s, 0));  // and it gets no states
}

// A replayed command (sequence 10 after 5000) is not applied: the current stays the one of
// sequence 5000.
TEST_F(EmulatorTest, AReplayedCommandIsNotApplied) {
  EmulatorConfig c;
  Emulator e(c);
  StartTrial(&e);
  main.seq = 4999;
  SendCommand(e, {1.0, 1.0, 1.0, 1.0});  // sequence 5000
  State s;
  ASSERT_TRUE(TickAndReceive(&e, &s));
  EXPECT_NEAR(s.current[0], 1.0, 1e-12);
  main.seq = 9;
  SendCommand(e, {-2.0, -2.0, -2.0, -2.0});  // sequence 10, replayed
  ASSERT_TRUE(TickAndReceive(&e, &s));
  EXPECT_NEAR(s.current[0], 1.0, 1e-12);
  EXPECT_EQ(e.stats().commands, 2u);
  EXPECT_EQ(e.stats().replayed, 1u);
  // A new session of the same client counts from 1 again, and is taken.
  main.seq = 5000;
  SendEmpty(e, MessageType::kDisable);
  ASSERT_TRUE(TickAndReceive(&e, &s));
  main.session = 0x5E55105;
  main.seq = 0;
  SendEmpty(e, MessageType::kHello);
  SendEmpty(e, MessageType::kEnable);
  SendCommand(e, {0.25, 0.25, 0.25, 0.25});
  ASSERT_TRUE(TickAndReceive(&e, &s));
  EXPECT_TRUE(s.flags & kFlagEnabled);
  EXPECT_NEAR(s.current[0], 0.25, 1e-12);
  EXPECT_EQ(e.stats().sessions, 2u);
  EXPECT_EQ(e.stats().replayed, 1u);
}

// A second client's HELLO while the motors are on is refused: the first keeps the stream.
// Once disabled, a HELLO opens a new session whose sequences start again at 1.
TEST_F(EmulatorTest, HelloWhileEnabledIsRefused) {
  EmulatorConfig c;
  Emulator e(c);
  StartTrial(&e);
  RawClient second;
  second.session = 0x2222;
  second.SendEmpty(e, MessageType::kHello);
  State s;
  ASSERT_TRUE(TickAndReceive(&e, &s));
  EXPECT_EQ(main.session_seen, main.session);
  EXPECT_TRUE(s.flags & kFlagEnabled);
  EXPECT_EQ(e.stats().hellos_refused, 1u);
  EXPECT_FALSE(second.Receive(&s, 0));
  EXPECT_EQ(second.replies, 0);
  // Even the client's own HELLO is refused while enabled.
  SendEmpty(e, MessageType::kHello);
  ASSERT_TRUE(TickAndReceive(&e, &s));
  EXPECT_EQ(e.stats().hellos_refused, 2u);
  SendEmpty(e, MessageType::kDisable);
  ASSERT_TRUE(TickAndReceive(&e, &s));
  second.SendEmpty(e, MessageType::kHello);
  client.Wait(1000000);
  e.Tick(MonotonicNs());
  ASSERT_TRUE(second.Receive(&s, 50000000));
  EXPECT_EQ(second.replies, 1);
  EXPECT_EQ(second.session_seen, 0x2222u);
  EXPECT_EQ(e.stats().sessions, 2u);
  // The former client is now outside the session.
  SendEmpty(e, MessageType::kEnable);
  client.Wait(1000000);
  e.Tick(MonotonicNs());
  EXPECT_EQ(e.stats().enables, 1u);
  EXPECT_EQ(e.stats().foreign, 1u);
}

// The robot's own watchdog latches: once tripped the motors stay off whatever commands come,
// and ENABLE is refused, until a RESET (with the motors off).
TEST_F(EmulatorTest, TheWatchdogLatchesUntilAReset) {
  EmulatorConfig c;
  Emulator e(c);
  StartTrial(&e);
  State s;
  for (int i = 0; i < 12; ++i) ASSERT_TRUE(TickAndReceive(&e, &s));
  ASSERT_TRUE(s.flags & kFlagWatchdog);
  EXPECT_EQ(e.stats().watchdog_trips, 1u);
  // Commands again: not applied, the flag stays.
  for (int i = 0; i < 5; ++i) {
    SendCommand(e, {1.0, 1.0, 1.0, 1.0});
    ASSERT_TRUE(TickAndReceive(&e, &s));
    EXPECT_TRUE(s.flags & kFlagWatchdog);
    EXPECT_EQ(s.current[0], 0.0);
  }
  EXPECT_EQ(e.stats().commands, 1u);
  EXPECT_EQ(e.stats().commands_ignored, 5u);
  // DISABLE and ENABLE do not clear it.
  SendEmpty(e, MessageType::kDisable);
  ASSERT_TRUE(TickAndReceive(&e, &s));
  SendEmpty(e, MessageType::kEnable);
  ASSERT_TRUE(TickAndReceive(&e, &s));
  EXPECT_FALSE(s.flags & kFlagEnabled);
  EXPECT_TRUE(s.flags & kFlagWatchdog);
  EXPECT_EQ(e.stats().enables_refused, 1u);
  // A RESET does.
  const sim::Configuration pose = sim::StandingPose(c.model, 0.25, -0.3);
  Reset r;
  r.body_x = pose.x;
  r.body_y = pose.y;
  r.joint = r.motor = pose.joint;
  main.SendReset(e, r);
  ASSERT_TRUE(TickAndReceive(&e, &s));
  EXPECT_FALSE(s.flags & kFlagWatchdog);
  SendEmpty(e, MessageType::kEnable);
  SendCommand(e, {0.5, 0.5, 0.5, 0.5});
  ASSERT_TRUE(TickAndReceive(&e, &s));
  EXPECT_TRUE(s.flags & kFlagEnabled);
  EXPECT_NEAR(s.current[0], 0.5, 1e-12);
  EXPECT_EQ(e.stats().enables, 2u);
}

// A client that goes away with the motors on: the watchdog switches them off, and then a new
// client's HELLO is taken (the robot is not locked until it is restarted); its RESET clears
// the latch and its ENABLE is obeyed.
TEST_F(EmulatorTest, AClientThatWentAwayDoesNotLockTheRobot) {
  EmulatorConfig c;
  Emulator e(c);
  StartTrial(&e);
  State s;
  RawClient next;
  next.session = 0x3333;
  next.SendEmpty(e, MessageType::kHello);
  ASSERT_TRUE(TickAndReceive(&e, &s));
  EXPECT_EQ(e.stats().hellos_refused, 1u);  // the motors are still on
  for (int i = 0; i < 12; ++i) ASSERT_TRUE(TickAndReceive(&e, &s));
  ASSERT_TRUE(s.flags & kFlagWatchdog);
  next.SendEmpty(e, MessageType::kHello);
  client.Wait(1000000);
  e.Tick(MonotonicNs());
  ASSERT_TRUE(next.Receive(&s, 50000000));
  EXPECT_EQ(next.replies, 1);
  EXPECT_FALSE(s.flags & kFlagEnabled);  // a new session starts with the motors off
  EXPECT_TRUE(s.flags & kFlagWatchdog);
  const sim::Configuration pose = sim::StandingPose(c.model, 0.25, -0.3);
  Reset r;
  r.body_x = pose.x;
  r.body_y = pose.y;
  r.joint = r.motor = pose.joint;
  next.SendReset(e, r);
  next.SendEmpty(e, MessageType::kEnable);
  client.Wait(1000000);
  e.Tick(MonotonicNs());
  ASSERT_TRUE(next.Receive(&s, 50000000));
  EXPECT_TRUE(s.flags & kFlagEnabled);
  EXPECT_FALSE(s.flags & kFlagWatchdog);
  EXPECT_EQ(e.stats().enables, 2u);
}

// Empty datagrams, from the client's port and from anyone, are counted and change nothing:
// the HELLO behind them is answered (300 of them once stopped the emulator answering).
TEST_F(EmulatorTest, EmptyDatagramsAreCountedAndHarmless) {
  EmulatorConfig c;
  Emulator e(c);
  RawClient stranger;
  State s;
  for (int round = 0; round < 3; ++round) {
    for (int i = 0; i < 50; ++i) {
      ASSERT_TRUE(client.SendTo(To(e), nullptr, 0));
      ASSERT_TRUE(stranger.socket.SendTo(To(e), nullptr, 0));
    }
    SendEmpty(e, MessageType::kHello);
    ASSERT_TRUE(TickAndReceive(&e, &s));
  }
  EXPECT_EQ(main.replies, 3);
  EXPECT_EQ(e.stats().empty, 300u);
  EXPECT_EQ(e.stats().sessions, 1u);
  EXPECT_EQ(e.stats().malformed, 0u);
}

}  // namespace
}  // namespace ramone::robot
