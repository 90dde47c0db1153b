#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "sim/state.h"

namespace ramone::robot {

// The UDP packet format between the worker (client) and the robot's real-time computer
// (server), version 2. docs/robot-protocol.md is the specification for a lab's adapter; this
// header is its implementation. All integers and IEEE-754 doubles are little-endian.
//
// Every packet: a 40-byte header, a payload whose size is fixed by the type, a CRC-32.
//   off size  field
//     0    4  magic 0x52414D31 ("RAM1" as bytes 31 4D 41 52 read little-endian)
//     4    2  protocol version (kProtocolVersion)
//     6    2  type (MessageType)
//     8    4  sequence: the sender's packet counter in this session, 1 for its first, +1 per
//             packet; never 0 and never wrapping (a new session starts again at 1)
//    12    4  ack: the highest sequence received from the peer in this session (0: none)
//    16    8  session: the id the client proposed in its HELLO, nonzero
//    24    8  timestamp: the sender's monotonic clock, ns of wall time (a STATE: when it was
//             measured)
//    32    4  payload length in bytes (must equal the type's)
//    36    4  reserved, 0
//    40    n  payload
//  40+n    4  CRC-32 (IEEE 802.3, reflected, poly 0xEDB88320) of bytes 0 .. 40+n-1
// The decoder checks the format only; who may send what (session, source address, sequence)
// is the receiver's rule (docs/robot-protocol.md).
inline constexpr std::uint32_t kMagic = 0x52414D31;
inline constexpr std::uint16_t kProtocolVersion = 2;
inline constexpr std::size_t kHeaderSize = 40;
inline constexpr std::size_t kCrcSize = 4;
inline constexpr std::size_t kMaxPacketSize = 512;

enum class MessageType : std::uint16_t {
  kHello = 1,       // client -> robot: who are you; opens session `session` (empty payload)
  kHelloReply = 2,  // robot -> client: RobotInfo
  kEnable = 3,      // client -> robot: motors on (empty)
  kDisable = 4,     // client -> robot: motors off now (empty)
  kCommand = 5,     // client -> robot: Command
  kState = 6,       // robot -> client: State, once per control period while a client is known
  kReset = 7,       // client -> robot: Reset (motors must be off)
};

// Robot flags (State.flags and RobotInfo.flags).
inline constexpr std::uint32_t kFlagEnabled = 1u << 0;         // motors on
inline constexpr std::uint32_t kFlagContact0 = 1u << 1;        // foot switch, leg 0
inline constexpr std::uint32_t kFlagContact1 = 1u << 2;        // foot switch, leg 1
inline constexpr std::uint32_t kFlagEstop = 1u << 3;           // the robot's own e-stop is in
inline constexpr std::uint32_t kFlagFault = 1u << 4;           // drive fault; motors off
inline constexpr std::uint32_t kFlagWatchdog = 1u << 5;        // the robot's command watchdog
inline constexpr std::uint32_t kFlagIllegalContact = 1u << 6;  // a model only: non-foot contact
inline constexpr std::uint32_t kFlagNonFinite = 1u << 7;       // a model only: diverged
inline constexpr std::uint32_t kFlagEmulator = 1u << 16;       // RobotInfo: this is an emulator
// The RobotInfo flags a robot may set (any other bit in a HELLO_REPLY is refused).
inline constexpr std::uint32_t kKnownInfoFlags = kFlagEmulator;

// kHelloReply payload (56 bytes).
struct RobotInfo {
  std::uint32_t flags = 0;  // kFlagEmulator for ramone-robot-emulator
  std::uint32_t num_actuators = 4;
  std::uint64_t period_ns = 1000000;  // the robot's control period in robot time
  double time_scale = 1.0;            // robot time per wall time (emulator speed-up; 1 on a robot)
  std::array<double, 4> torque_constant{};  // k_t, N m/A on the joint side
};

// kCommand payload (40 bytes): motor current setpoints, held until the next command.
struct Command {
  std::uint64_t state_sequence = 0;  // sequence of the State the command was computed from
  std::array<double, 4> current{};   // A
};

// kReset payload (8 + 18 * 8 = 152 bytes), fields in wire order: the state to place the robot
// in, in sim/state.h's conventions (motor rates are not sent: they are the joint rates).
// kStanding uses the positions only: rates 0, motors at the joints.
enum class ResetMode : std::uint32_t {
  kStanding = 1,  // a pose at rest, both feet down: on a robot the operator places it there
  kState = 2,     // any state, rates included (an emulator only; a robot ignores it)
};
struct Reset {
  ResetMode mode = ResetMode::kStanding;
  std::uint32_t reserved = 0;
  double body_x = 0, body_y = 0, body_pitch = 0;  // hip axis travel and height, m; pitch, rad
  double body_x_rate = 0, body_y_rate = 0, body_pitch_rate = 0;
  std::array<double, 4> joint{}, joint_rate{};  // rad, rad/s
  std::array<double, 4> motor{};                // rad, joint side
};

// The reset that asks for `state` (its motor rates are dropped), and the state a reset asks
// for: kState as sent with the motor rates at the joint rates; kStanding the pose at rest with
// the motors at the joints. The worker sends the one, the emulator places the other.
Reset ResetFor(const sim::RobotState& state, ResetMode mode);
sim::RobotState ResetState(const Reset& reset);

// kState payload (16 + 32 * 8 = 272 bytes).
struct State {
  std::uint64_t robot_time_ns = 0;  // robot time since Enable (0 while disabled)
  std::uint32_t flags = 0;
  std::uint32_t command_age_periods = 0;          // periods since the last command arrived
  double body_x = 0, body_y = 0, body_pitch = 0;  // planarizer: hip axis travel, height, pitch
  double body_x_rate = 0, body_y_rate = 0, body_pitch_rate = 0;
  std::array<double, 4> joint{}, joint_rate{};  // joint encoders
  std::array<double, 4> motor{}, motor_rate{};  // motor encoders (joint side)
  std::array<double, 4> current{};              // measured motor currents, A
  double bus_voltage = 0;                       // V
  double bus_current = 0;                       // A, mean over the last period, >= 0
  std::array<double, 4> reserved{};
};

// A decoded packet's header. (session last, so that a header can be written
// {version, type, sequence, ack, timestamp, session}.)
struct Header {
  std::uint16_t version = 0;
  MessageType type = MessageType::kHello;
  std::uint32_t sequence = 0;
  std::uint32_t ack = 0;
  std::uint64_t timestamp_ns = 0;
  std::uint64_t session = 0;
};

// A UDP sender as the socket reports it: IPv4 address and port, both in network byte order
// (sockaddr_in's sin_addr.s_addr and sin_port).
struct PeerAddress {
  std::uint32_t ip = 0;
  std::uint16_t port = 0;
  bool operator==(const PeerAddress&) const = default;
};

// Which packets of one session a receiver takes (docs/robot-protocol.md, "Sessions"): those
// from the session's peer address, carrying the session's id and a sequence newer than the
// last one accepted from that peer. Sequences start at 1 per session and never wrap:
// "newer" is strictly greater, so a replayed or reordered packet (sequence 10 after 5000) is
// refused, and 0xFFFFFFFF is a session's last packet (49.7 days at 1 kHz). Whoever wants to
// talk on must open a new session, whose sequences start again at 1; that is how a wrap, or
// a peer that restarted and counts from 1 again, ends instead of making every later packet
// stale. Pure bookkeeping, no I/O: the worker's link and the emulator share it.
enum class Admission : std::uint8_t {
  kAccept,
  kNoSession,      // no session is open
  kForeignSender,  // another address or port than the session's peer
  kOtherSession,   // the peer's address, another session id
  kBadSequence,    // sequence 0 (never sent)
  kNotNewer,       // not newer than the last accepted: a replay, a duplicate or reordered
};
std::string_view AdmissionName(Admission admission);

class SessionFilter {
 public:
  // Opens session `id` (nonzero) with `peer`; its packets are taken from sequence 1 on.
  void Open(const PeerAddress& peer, std::uint64_t id);
  void Close() { open_ = false; }
  bool open() const { return open_; }
  std::uint64_t id() const { return open_ ? id_ : 0; }
  const PeerAddress& peer() const { return peer_; }
  std::uint32_t last_sequence() const { return last_; }

  // The verdict on a packet from `from` with header `h` (no side effect).
  Admission Check(const PeerAddress& from, const Header& h) const;
  // Records an accepted packet's sequence (after Check said kAccept and the payload decoded).
  void Accept(const Header& h) { last_ = h.sequence; }

 private:
  bool open_ = false;
  PeerAddress peer_;
  std::uint64_t id_ = 0;
  std::uint32_t last_ = 0;
};

enum class DecodeError : std::uint8_t {
  kNone,
  kTooShort,
  kBadMagic,
  kBadVersion,
  kBadType,
  kBadLength,
  kBadChecksum,
  kNonFinite,  // a double in the payload is NaN or infinite
};
std::string_view DecodeErrorName(DecodeError error);

std::size_t PayloadSize(MessageType type);

// CRC-32 (IEEE) of n bytes.
std::uint32_t Crc32(const std::uint8_t* data, std::size_t n);

// Encoders: write header + payload + CRC into out (at least kMaxPacketSize bytes) and return
// the packet's size. No allocation.
std::size_t EncodeEmpty(MessageType type, const Header& header, std::uint8_t* out);
std::size_t Encode(const Header& header, const RobotInfo& info, std::uint8_t* out);
std::size_t Encode(const Header& header, const Command& command, std::uint8_t* out);
std::size_t Encode(const Header& header, const Reset& reset, std::uint8_t* out);
std::size_t Encode(const Header& header, const State& state, std::uint8_t* out);

// Checks magic, version, type, length and checksum and decodes the header. The payload is
// then read with the matching Decode* (which also rejects non-finite doubles and a reset's
// unknown mode). A Decode* that fails leaves *message as it was.
DecodeError DecodeHeader(const std::uint8_t* data, std::size_t n, Header* header);
DecodeError Decode(const std::uint8_t* data, std::size_t n, RobotInfo* info);
DecodeError Decode(const std::uint8_t* data, std::size_t n, Command* command);
DecodeError Decode(const std::uint8_t* data, std::size_t n, Reset* reset);
DecodeError Decode(const std::uint8_t* data, std::size_t n, State* state);

}  // namespace ramone::robot
