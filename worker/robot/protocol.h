#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace ramone::robot {

// The UDP packet format between the worker (client) and the robot's real-time computer
// (server), version 1. docs/robot-protocol.md is the specification for a lab's adapter; this
// header is its implementation. All integers and IEEE-754 doubles are little-endian.
//
// Every packet: a 32-byte header, a payload whose size is fixed by the type, a CRC-32.
//   off size  field
//     0    4  magic 0x52414D31 ("RAM1" as bytes 31 4D 41 52 read little-endian)
//     4    2  protocol version (kProtocolVersion)
//     6    2  type (MessageType)
//     8    4  sequence: the sender's packet counter, +1 per packet sent, from 1
//    12    4  ack: the highest sequence received from the peer so far (0: none)
//    16    8  timestamp: the sender's monotonic clock at sending, ns
//    24    4  payload length in bytes (must equal the type's)
//    28    4  reserved, 0
//    32    n  payload
//  32+n    4  CRC-32 (IEEE 802.3, reflected, poly 0xEDB88320) of bytes 0 .. 32+n-1
inline constexpr std::uint32_t kMagic = 0x52414D31;
inline constexpr std::uint16_t kProtocolVersion = 1;
inline constexpr std::size_t kHeaderSize = 32;
inline constexpr std::size_t kCrcSize = 4;
inline constexpr std::size_t kMaxPacketSize = 512;

enum class MessageType : std::uint16_t {
  kHello = 1,       // client -> robot: who are you (empty payload)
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

// kReset payload (8 + 18 * 8 = 152 bytes).
enum class ResetMode : std::uint32_t {
  kStanding = 1,  // a pose at rest, both feet down: on a robot the operator places it there
  kState = 2,     // any state, rates included (an emulator only; a robot ignores it)
};
struct Reset {
  ResetMode mode = ResetMode::kStanding;
  std::uint32_t reserved = 0;
  // x, y, pitch, x_rate, y_rate, pitch_rate, joint[4], joint_rate[4], motor[4] (motor rates
  // are the joint rates). kStanding uses the positions only: rates 0, motors at the joints.
  std::array<double, 18> state{};
};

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

// A decoded packet's header.
struct Header {
  std::uint16_t version = 0;
  MessageType type = MessageType::kHello;
  std::uint32_t sequence = 0;
  std::uint32_t ack = 0;
  std::uint64_t timestamp_ns = 0;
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
// then read with the matching Decode* (which also rejects non-finite doubles).
DecodeError DecodeHeader(const std::uint8_t* data, std::size_t n, Header* header);
DecodeError Decode(const std::uint8_t* data, std::size_t n, RobotInfo* info);
DecodeError Decode(const std::uint8_t* data, std::size_t n, Command* command);
DecodeError Decode(const std::uint8_t* data, std::size_t n, Reset* reset);
DecodeError Decode(const std::uint8_t* data, std::size_t n, State* state);

}  // namespace ramone::robot
