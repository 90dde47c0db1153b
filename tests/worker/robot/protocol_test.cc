#include "worker/robot/protocol.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

namespace ramone::robot {
namespace {

Header H(MessageType type, std::uint32_t seq) {
  return {kProtocolVersion, type, seq, 7, 123456789, 0x1122334455667788u};
}

double F64At(const std::uint8_t* p) {
  std::uint64_t bits = 0;
  for (int i = 0; i < 8; ++i) bits |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  double v;
  std::memcpy(&v, &bits, 8);
  return v;
}

std::uint32_t U32At(const std::uint8_t* p) {
  return p[0] | (p[1] << 8) | (p[2] << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}

TEST(ProtocolTest, Crc32IsTheIeeeCheckValue) {
  const char* text = "123456789";
  EXPECT_EQ(Crc32(reinterpret_cast<const std::uint8_t*>(text), 9), 0xCBF43926u);
}

// The layout of docs/robot-protocol.md, byte by byte where it matters.
TEST(ProtocolTest, StatePacketLayoutMatchesTheSpecification) {
  State s;
  s.robot_time_ns = 42;
  s.flags = kFlagEnabled | kFlagContact1;
  s.command_age_periods = 3;
  s.body_x = 1.25;
  s.body_y = 0.43;
  s.body_pitch = -0.1;
  s.joint = {0.1, -0.2, 0.3, -0.4};
  s.motor_rate = {1, 2, 3, 4};
  s.current = {0.5, -0.5, 1.5, -1.5};
  s.bus_voltage = 48.0;
  s.bus_current = 2.5;
  std::uint8_t out[kMaxPacketSize];
  const std::size_t n = Encode(H(MessageType::kState, 9), s, out);
  EXPECT_EQ(n, 40u + 272u + 4u);
  EXPECT_EQ(U32At(out), kMagic);
  EXPECT_EQ(out[0], 0x31);  // "1MAR" on the wire
  EXPECT_EQ(out[4] | (out[5] << 8), 2);
  EXPECT_EQ(out[6] | (out[7] << 8), 6);
  EXPECT_EQ(U32At(out + 8), 9u);
  EXPECT_EQ(U32At(out + 12), 7u);
  EXPECT_EQ(U32At(out + 16), 0x55667788u);  // the session id, little-endian
  EXPECT_EQ(U32At(out + 20), 0x11223344u);
  EXPECT_EQ(U32At(out + 24), 123456789u);  // the time stamp
  EXPECT_EQ(U32At(out + 32), 272u);
  EXPECT_EQ(U32At(out + 36), 0u);
  const std::uint8_t* p = out + 40;
  EXPECT_EQ(U32At(p + 8), s.flags);
  EXPECT_EQ(U32At(p + 12), 3u);
  EXPECT_EQ(F64At(p + 16), 1.25);
  EXPECT_EQ(F64At(p + 24), 0.43);
  EXPECT_EQ(F64At(p + 64 + 8), -0.2);
  EXPECT_EQ(F64At(p + 160 + 24), 4.0);
  EXPECT_EQ(F64At(p + 192 + 8), -0.5);
  EXPECT_EQ(F64At(p + 224), 48.0);
  EXPECT_EQ(F64At(p + 232), 2.5);
  EXPECT_EQ(U32At(out + 40 + 272), Crc32(out, 40 + 272));
}

TEST(ProtocolTest, EveryMessageRoundTrips) {
  std::uint8_t out[kMaxPacketSize];
  Header h;
  {
    RobotInfo info;
    info.flags = kFlagEmulator;
    info.period_ns = 1000000;
    info.time_scale = 4.0;
    info.torque_constant = {6.1, 6.8, 6.1, 6.8};
    const std::size_t n = Encode(H(MessageType::kHelloReply, 1), info, out);
    ASSERT_EQ(DecodeHeader(out, n, &h), DecodeError::kNone);
    EXPECT_EQ(h.type, MessageType::kHelloReply);
    EXPECT_EQ(h.timestamp_ns, 123456789u);
    EXPECT_EQ(h.session, 0x1122334455667788u);
    RobotInfo back;
    ASSERT_EQ(Decode(out, n, &back), DecodeError::kNone);
    EXPECT_EQ(back.flags, kFlagEmulator);
    EXPECT_EQ(back.time_scale, 4.0);
    EXPECT_EQ(back.torque_constant[3], 6.8);
  }
  {
    Command c;
    c.state_sequence = 77;
    c.current = {1, -2, 3, -4};
    const std::size_t n = Encode(H(MessageType::kCommand, 2), c, out);
    EXPECT_EQ(n, 40u + 40u + 4u);
    Command back;
    ASSERT_EQ(Decode(out, n, &back), DecodeError::kNone);
    EXPECT_EQ(back.state_sequence, 77u);
    EXPECT_EQ(back.current[3], -4.0);
  }
  {
    Reset r;
    r.mode = ResetMode::kState;
    r.motor[3] = 0.5;
    const std::size_t n = Encode(H(MessageType::kReset, 3), r, out);
    EXPECT_EQ(n, 40u + 152u + 4u);
    Reset back;
    ASSERT_EQ(Decode(out, n, &back), DecodeError::kNone);
    EXPECT_EQ(back.mode, ResetMode::kState);
    EXPECT_EQ(back.motor[3], 0.5);
  }
  for (MessageType t : {MessageType::kHello, MessageType::kEnable, MessageType::kDisable}) {
    const std::size_t n = EncodeEmpty(t, H(t, 4), out);
    EXPECT_EQ(n, 44u);
    ASSERT_EQ(DecodeHeader(out, n, &h), DecodeError::kNone);
    EXPECT_EQ(h.type, t);
    EXPECT_EQ(h.sequence, 4u);
  }
}

// A state the worker sends in a RESET comes back out of the emulator's decoding as it was
// (motor rates: the joint rates, the one thing a reset does not carry).
TEST(ProtocolTest, AResetCarriesTheRobotStateBothWays) {
  sim::RobotState s;
  s.q = {0.1, 0.45, -0.05, {0.3, -0.6, -0.2, -0.4}};
  s.q_dot = {0.4, -0.02, 0.3, {1.5, -2.5, -1.0, 0.5}};
  s.motor = {0.31, -0.62, -0.19, -0.41};
  s.motor_rate = s.q_dot.joint;
  std::uint8_t out[kMaxPacketSize];
  const std::size_t n = Encode(H(MessageType::kReset, 1), ResetFor(s, ResetMode::kState), out);
  Reset decoded;
  ASSERT_EQ(Decode(out, n, &decoded), DecodeError::kNone);
  const sim::RobotState back = ResetState(decoded);
  EXPECT_EQ(back.q.x, s.q.x);
  EXPECT_EQ(back.q.y, s.q.y);
  EXPECT_EQ(back.q.pitch, s.q.pitch);
  EXPECT_EQ(back.q_dot.x, s.q_dot.x);
  EXPECT_EQ(back.q_dot.y, s.q_dot.y);
  EXPECT_EQ(back.q_dot.pitch, s.q_dot.pitch);
  EXPECT_EQ(back.q.joint, s.q.joint);
  EXPECT_EQ(back.q_dot.joint, s.q_dot.joint);
  EXPECT_EQ(back.motor, s.motor);
  EXPECT_EQ(back.motor_rate, s.motor_rate);
  // Standing: the pose at rest, the motors at the joints, whatever rates were sent.
  const sim::RobotState standing = ResetState(ResetFor(s, ResetMode::kStanding));
  EXPECT_EQ(standing.q.x, s.q.x);
  EXPECT_EQ(standing.q.pitch, s.q.pitch);
  EXPECT_EQ(standing.q.joint, s.q.joint);
  EXPECT_EQ(standing.q_dot.x, 0.0);
  EXPECT_EQ(standing.q_dot.joint, sim::ActuatorArray{});
  EXPECT_EQ(standing.motor, s.q.joint);
  EXPECT_EQ(standing.motor_rate, sim::ActuatorArray{});
}

// The RESET payload's bytes in the order docs/robot-protocol.md gives: mode, reserved, then
// x, y, pitch, their rates, the four joint angles, the four joint rates, the four motor angles.
TEST(ProtocolTest, TheResetLayoutIsTheDocumentedOne) {
  Reset r;
  r.mode = ResetMode::kState;
  r.body_x = 1;
  r.body_y = 2;
  r.body_pitch = 3;
  r.body_x_rate = 4;
  r.body_y_rate = 5;
  r.body_pitch_rate = 6;
  r.joint = {7, 8, 9, 10};
  r.joint_rate = {11, 12, 13, 14};
  r.motor = {15, 16, 17, 18};
  std::uint8_t out[kMaxPacketSize];
  const std::size_t n = Encode(H(MessageType::kReset, 1), r, out);
  ASSERT_EQ(n, kHeaderSize + 152 + kCrcSize);
  const std::uint8_t* payload = out + kHeaderSize;
  EXPECT_EQ(U32At(payload), 2u);      // offset 0: mode
  EXPECT_EQ(U32At(payload + 4), 0u);  // offset 4: reserved
  // Offsets 8, 16, ... 144: the 18 doubles, numbered above in the documented order.
  for (int k = 0; k < 18; ++k) EXPECT_EQ(F64At(payload + 8 + 8 * k), k + 1.0) << "double " << k;
}

TEST(ProtocolTest, MalformedPacketsAreRejectedWithTheReason) {
  std::uint8_t out[kMaxPacketSize];
  Command c;
  const std::size_t n = Encode(H(MessageType::kCommand, 1), c, out);
  Header h;
  Command back;
  EXPECT_EQ(DecodeHeader(out, 10, &h), DecodeError::kTooShort);
  EXPECT_EQ(DecodeHeader(out, n - 1, &h), DecodeError::kBadLength);
  std::uint8_t bad[kMaxPacketSize];
  std::memcpy(bad, out, n);
  bad[48] ^= 0x01;  // a payload bit
  EXPECT_EQ(DecodeHeader(bad, n, &h), DecodeError::kBadChecksum);
  std::memcpy(bad, out, n);
  bad[0] = 0;
  EXPECT_EQ(DecodeHeader(bad, n, &h), DecodeError::kBadMagic);
  // Another protocol version (1, the former one), with a valid checksum: refused as a version.
  std::memcpy(bad, out, n);
  bad[4] = 1;
  const std::uint32_t crc = Crc32(bad, n - 4);
  for (int i = 0; i < 4; ++i) bad[n - 4 + i] = static_cast<std::uint8_t>(crc >> (8 * i));
  EXPECT_EQ(DecodeHeader(bad, n, &h), DecodeError::kBadVersion);
  // A command decoded as a state: wrong type.
  State s;
  EXPECT_EQ(Decode(out, n, &s), DecodeError::kBadType);
  // NaN in a payload.
  c.current[2] = std::numeric_limits<double>::quiet_NaN();
  const std::size_t m = Encode(H(MessageType::kCommand, 2), c, out);
  EXPECT_EQ(Decode(out, m, &back), DecodeError::kNonFinite);
  EXPECT_EQ(DecodeErrorName(DecodeError::kBadChecksum), "bad checksum");
}

// A payload that fails to decode leaves the message it was decoded into untouched: nothing of
// a bad packet takes effect (the torque constants of a HELLO_REPLY with a NaN time scale).
TEST(ProtocolTest, AFailedDecodeLeavesTheMessageAsItWas) {
  RobotInfo bad;
  bad.time_scale = std::numeric_limits<double>::quiet_NaN();
  bad.torque_constant = {1e-3, 1e-3, 1e-3, 1e-3};
  std::uint8_t out[kMaxPacketSize];
  const std::size_t n = Encode(H(MessageType::kHelloReply, 1), bad, out);
  RobotInfo kept;
  kept.torque_constant = {6.1, 6.8, 6.1, 6.8};
  EXPECT_EQ(Decode(out, n, &kept), DecodeError::kNonFinite);
  EXPECT_EQ(kept.time_scale, 1.0);
  EXPECT_EQ(kept.torque_constant[0], 6.1);
  Reset r;
  r.body_x_rate = 2.0;
  std::size_t m = Encode(H(MessageType::kReset, 2), r, out);
  out[40] = 9;  // mode 9, checksum made valid again
  const std::uint32_t crc = Crc32(out, m - 4);
  for (int i = 0; i < 4; ++i) out[m - 4 + i] = static_cast<std::uint8_t>(crc >> (8 * i));
  Reset back;
  EXPECT_EQ(Decode(out, m, &back), DecodeError::kBadType);
  EXPECT_EQ(back.body_x_rate, 0.0);
}

// The session rule both sides apply: the peer's address and port, the session id, a newer
// sequence; 0xFFFFFFFF ends a session and a new one starts again from 1.
TEST(SessionFilterTest, TakesOnlyTheSessionsPeerInOrder) {
  SessionFilter f;
  const PeerAddress peer{0x0100007f, 4000};
  Header h = H(MessageType::kCommand, 1);
  EXPECT_EQ(f.Check(peer, h), Admission::kNoSession);
  f.Open(peer, 42);
  EXPECT_EQ(f.id(), 42u);
  h.session = 42;
  EXPECT_EQ(f.Check(peer, h), Admission::kAccept);
  EXPECT_EQ(f.Check({0x0100007f, 4001}, h), Admission::kForeignSender);
  EXPECT_EQ(f.Check({0x0200007f, 4000}, h), Admission::kForeignSender);
  h.session = 43;
  EXPECT_EQ(f.Check(peer, h), Admission::kOtherSession);
  h.session = 42;
  h.sequence = 0;
  EXPECT_EQ(f.Check(peer, h), Admission::kBadSequence);
  h.sequence = 5000;
  f.Accept(h);
  h.sequence = 10;  // a replay
  EXPECT_EQ(f.Check(peer, h), Admission::kNotNewer);
  h.sequence = 5000;  // a duplicate
  EXPECT_EQ(f.Check(peer, h), Admission::kNotNewer);
  h.sequence = 5001;
  EXPECT_EQ(f.Check(peer, h), Admission::kAccept);
  h.sequence = 0xFFFFFFFFu;
  f.Accept(h);
  h.sequence = 1;
  EXPECT_EQ(f.Check(peer, h), Admission::kNotNewer);  // nothing after the last sequence ...
  f.Open(peer, 44);                                   // ... until a new session
  h.session = 44;
  EXPECT_EQ(f.Check(peer, h), Admission::kAccept);
  f.Close();
  EXPECT_EQ(f.Check(peer, h), Admission::kNoSession);
  EXPECT_EQ(f.id(), 0u);
  f.Open(peer, 0);  // 0 is no session
  EXPECT_FALSE(f.open());
  EXPECT_EQ(AdmissionName(Admission::kForeignSender), "unknown sender");
}

}  // namespace
}  // namespace ramone::robot
