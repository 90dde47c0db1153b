#include "worker/robot/emulator.h"

#include <gtest/gtest.h>

#include <stdexcept>

#include "control/drive_electrics.h"
#include "worker/robot/clock.h"
#include "sim/standing.h"

namespace ramone::robot {
namespace {

// The emulator driven period by period (Tick) from a raw socket: no real time involved.
class EmulatorTest : public ::testing::Test {
 protected:
  UdpSocket client{"127.0.0.1", 0};
  std::uint32_t seq = 0;
  sockaddr_in To(const Emulator& e) { return ToSockaddr({"127.0.0.1", e.port()}); }
  void SendEmpty(const Emulator& e, MessageType t) {
    std::uint8_t out[kMaxPacketSize];
    const std::size_t n = EncodeEmpty(t, {kProtocolVersion, t, ++seq, 0, 0}, out);
    ASSERT_TRUE(client.SendTo(To(e), out, n));
  }
  void SendCommand(const Emulator& e, const std::array<double, 4>& current) {
    std::uint8_t out[kMaxPacketSize];
    Command c;
    c.current = current;
    const std::size_t n = Encode({kProtocolVersion, MessageType::kCommand, ++seq, 0, 0}, c, out);
    ASSERT_TRUE(client.SendTo(To(e), out, n));
  }
  // Ticks once (after the datagrams sent have arrived) and returns the newest state.
  bool TickAndReceive(Emulator* e, State* s) {
    client.Wait(1000000);  // nothing to wait for usually; lets loopback deliver
    e->Tick(MonotonicNs());
    bool got = false;
    std::uint8_t buf[kMaxPacketSize + 1];
    sockaddr_in from{};
    while (client.Wait(got ? 0 : 50000000)) {
      const std::size_t n = client.Receive(buf, sizeof(buf), &from);
      if (n == 0) break;
      Header h;
      if (DecodeHeader(buf, n, &h) == DecodeError::kNone && h.type == MessageType::kState &&
          Decode(buf, n, s) == DecodeError::kNone) {
        got = true;
      }
    }
    return got;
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
  const std::size_t n = client.Receive(buf, sizeof(buf), &from);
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
  r.state[1] = 0.6;
  std::uint8_t out[kMaxPacketSize];
  std::size_t m = Encode({kProtocolVersion, MessageType::kReset, ++seq, 0, 0}, r, out);
  ASSERT_TRUE(client.SendTo(To(e), out, m));
  ASSERT_TRUE(TickAndReceive(&e, &s));
  EXPECT_EQ(e.stats().resets, 0u);
  SendEmpty(e, MessageType::kDisable);
  ASSERT_TRUE(TickAndReceive(&e, &s));
  const sim::Configuration pose = sim::StandingPose(c.model, 0.25, -0.3);
  r.state = {};
  r.state[0] = pose.x;
  r.state[1] = pose.y;
  for (int i = 0; i < 4; ++i) r.state[6 + i] = r.state[14 + i] = pose.joint[i];
  m = Encode({kProtocolVersion, MessageType::kReset, ++seq, 0, 0}, r, out);
  ASSERT_TRUE(client.SendTo(To(e), out, m));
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

}  // namespace
}  // namespace ramone::robot
