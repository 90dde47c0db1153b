#include "worker/robot/protocol.h"

#include <cmath>
#include <concepts>
#include <cstring>
#include <type_traits>

namespace ramone::robot {
namespace {

static_assert(sizeof(double) == 8, "IEEE-754 doubles");

// Little-endian writer and reader over a byte buffer, with the same member names, so that one
// field list per message (Fields below) both encodes and decodes it.
class Writer {
 public:
  explicit Writer(std::uint8_t* out) : p_(out) {}
  void U16(std::uint16_t v) { Bytes(v, 2); }
  void U32(std::uint32_t v) { Bytes(v, 4); }
  void U64(std::uint64_t v) { Bytes(v, 8); }
  void F64(double v) {
    std::uint64_t bits;
    std::memcpy(&bits, &v, 8);
    U64(bits);
  }
  template <std::size_t N>
  void F64s(const std::array<double, N>& a) {
    for (double v : a) F64(v);
  }
  void Mode(ResetMode m) { U32(static_cast<std::uint32_t>(m)); }

 private:
  void Bytes(std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) *p_++ = static_cast<std::uint8_t>(v >> (8 * i));
  }
  std::uint8_t* p_;
};

class Reader {
 public:
  explicit Reader(const std::uint8_t* in) : p_(in) {}
  std::uint16_t U16() { return static_cast<std::uint16_t>(Bytes(2)); }
  std::uint32_t U32() { return static_cast<std::uint32_t>(Bytes(4)); }
  std::uint64_t U64() { return Bytes(8); }
  void U32(std::uint32_t& v) { v = U32(); }
  void U64(std::uint64_t& v) { v = U64(); }
  void F64(double& v) {
    const std::uint64_t bits = U64();
    std::memcpy(&v, &bits, 8);
    finite_ = finite_ && std::isfinite(v);
  }
  template <std::size_t N>
  void F64s(std::array<double, N>& a) {
    for (double& v : a) F64(v);
  }
  void Mode(ResetMode& m) {
    const std::uint32_t v = U32();
    if (v != 1 && v != 2) bad_type_ = true;
    m = static_cast<ResetMode>(v);
  }
  DecodeError error() const {
    if (bad_type_) return DecodeError::kBadType;
    return finite_ ? DecodeError::kNone : DecodeError::kNonFinite;
  }

 private:
  std::uint64_t Bytes(int n) {
    std::uint64_t v = 0;
    for (int i = 0; i < n; ++i) v |= static_cast<std::uint64_t>(*p_++) << (8 * i);
    return v;
  }
  const std::uint8_t* p_;
  bool finite_ = true;
  bool bad_type_ = false;
};

// Each payload's fields in wire order, for a Writer (const message) or a Reader.
template <typename IO, typename M>
requires std::same_as<std::remove_const_t<M>, RobotInfo>
void Fields(IO& io, M& info) {
  io.U32(info.flags);
  io.U32(info.num_actuators);
  io.U64(info.period_ns);
  io.F64(info.time_scale);
  io.F64s(info.torque_constant);
}

template <typename IO, typename M>
requires std::same_as<std::remove_const_t<M>, Command>
void Fields(IO& io, M& c) {
  io.U64(c.state_sequence);
  io.F64s(c.current);
}

template <typename IO, typename M>
requires std::same_as<std::remove_const_t<M>, Reset>
void Fields(IO& io, M& r) {
  io.Mode(r.mode);
  io.U32(r.reserved);
  io.F64(r.body_x);
  io.F64(r.body_y);
  io.F64(r.body_pitch);
  io.F64(r.body_x_rate);
  io.F64(r.body_y_rate);
  io.F64(r.body_pitch_rate);
  io.F64s(r.joint);
  io.F64s(r.joint_rate);
  io.F64s(r.motor);
}

template <typename IO, typename M>
requires std::same_as<std::remove_const_t<M>, State>
void Fields(IO& io, M& s) {
  io.U64(s.robot_time_ns);
  io.U32(s.flags);
  io.U32(s.command_age_periods);
  io.F64(s.body_x);
  io.F64(s.body_y);
  io.F64(s.body_pitch);
  io.F64(s.body_x_rate);
  io.F64(s.body_y_rate);
  io.F64(s.body_pitch_rate);
  io.F64s(s.joint);
  io.F64s(s.joint_rate);
  io.F64s(s.motor);
  io.F64s(s.motor_rate);
  io.F64s(s.current);
  io.F64(s.bus_voltage);
  io.F64(s.bus_current);
  io.F64s(s.reserved);
}

// The message type of each payload.
constexpr MessageType TypeOf(const RobotInfo&) { return MessageType::kHelloReply; }
constexpr MessageType TypeOf(const Command&) { return MessageType::kCommand; }
constexpr MessageType TypeOf(const Reset&) { return MessageType::kReset; }
constexpr MessageType TypeOf(const State&) { return MessageType::kState; }

constexpr std::size_t kInfoSize = 4 + 4 + 8 + 8 + 4 * 8;
constexpr std::size_t kCommandSize = 8 + 4 * 8;
constexpr std::size_t kResetSize = 4 + 4 + 6 * 8 + 3 * 4 * 8;
constexpr std::size_t kStateSize = 8 + 4 + 4 + 6 * 8 + 5 * 4 * 8 + 2 * 8 + 4 * 8;
static_assert(kHeaderSize + kStateSize + kCrcSize <= kMaxPacketSize);

void WriteHeader(MessageType type, const Header& h, std::uint8_t* out) {
  Writer w(out);
  w.U32(kMagic);
  w.U16(kProtocolVersion);
  w.U16(static_cast<std::uint16_t>(type));
  w.U32(h.sequence);
  w.U32(h.ack);
  w.U64(h.session);
  w.U64(h.timestamp_ns);
  w.U32(static_cast<std::uint32_t>(PayloadSize(type)));
  w.U32(0);
}

// Appends the CRC after header and payload; returns the packet's size.
std::size_t Finish(MessageType type, std::uint8_t* out) {
  const std::size_t n = kHeaderSize + PayloadSize(type);
  Writer w(out + n);
  w.U32(Crc32(out, n));
  return n + kCrcSize;
}

// Header checks for a payload decoder of `type`.
DecodeError Expect(const std::uint8_t* data, std::size_t n, MessageType type) {
  Header h;
  const DecodeError e = DecodeHeader(data, n, &h);
  if (e != DecodeError::kNone) return e;
  return h.type == type ? DecodeError::kNone : DecodeError::kBadType;
}

template <typename M>
std::size_t EncodePayload(const Header& h, const M& message, std::uint8_t* out) {
  WriteHeader(TypeOf(message), h, out);
  Writer w(out + kHeaderSize);
  Fields(w, message);
  return Finish(TypeOf(message), out);
}

template <typename M>
DecodeError DecodePayload(const std::uint8_t* data, std::size_t n, M* message) {
  if (DecodeError e = Expect(data, n, TypeOf(*message)); e != DecodeError::kNone) return e;
  // Into a temporary: *message is written only when the whole packet is valid.
  M decoded;
  Reader r(data + kHeaderSize);
  Fields(r, decoded);
  if (const DecodeError e = r.error(); e != DecodeError::kNone) return e;
  *message = decoded;
  return DecodeError::kNone;
}

}  // namespace

std::string_view DecodeErrorName(DecodeError e) {
  switch (e) {
    case DecodeError::kNone:
      return "none";
    case DecodeError::kTooShort:
      return "too short";
    case DecodeError::kBadMagic:
      return "bad magic";
    case DecodeError::kBadVersion:
      return "unsupported protocol version";
    case DecodeError::kBadType:
      return "bad type";
    case DecodeError::kBadLength:
      return "bad length";
    case DecodeError::kBadChecksum:
      return "bad checksum";
    case DecodeError::kNonFinite:
      return "non-finite value";
  }
  return "unknown";
}

std::size_t PayloadSize(MessageType type) {
  switch (type) {
    case MessageType::kHello:
    case MessageType::kEnable:
    case MessageType::kDisable:
      return 0;
    case MessageType::kHelloReply:
      return kInfoSize;
    case MessageType::kCommand:
      return kCommandSize;
    case MessageType::kState:
      return kStateSize;
    case MessageType::kReset:
      return kResetSize;
  }
  return 0;
}

std::uint32_t Crc32(const std::uint8_t* data, std::size_t n) {
  static const auto table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) c = table[(c ^ data[i]) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

std::size_t EncodeEmpty(MessageType type, const Header& h, std::uint8_t* out) {
  WriteHeader(type, h, out);
  return Finish(type, out);
}

std::size_t Encode(const Header& h, const RobotInfo& info, std::uint8_t* out) {
  return EncodePayload(h, info, out);
}
std::size_t Encode(const Header& h, const Command& c, std::uint8_t* out) {
  return EncodePayload(h, c, out);
}
std::size_t Encode(const Header& h, const Reset& r, std::uint8_t* out) {
  return EncodePayload(h, r, out);
}
std::size_t Encode(const Header& h, const State& s, std::uint8_t* out) {
  return EncodePayload(h, s, out);
}

DecodeError DecodeHeader(const std::uint8_t* data, std::size_t n, Header* h) {
  if (n < kHeaderSize + kCrcSize) return DecodeError::kTooShort;
  Reader r(data);
  if (r.U32() != kMagic) return DecodeError::kBadMagic;
  h->version = r.U16();
  if (h->version != kProtocolVersion) return DecodeError::kBadVersion;
  const std::uint16_t type = r.U16();
  if (type < 1 || type > 7) return DecodeError::kBadType;
  h->type = static_cast<MessageType>(type);
  h->sequence = r.U32();
  h->ack = r.U32();
  h->session = r.U64();
  h->timestamp_ns = r.U64();
  const std::uint32_t length = r.U32();
  if (length != PayloadSize(h->type) || n != kHeaderSize + length + kCrcSize) {
    return DecodeError::kBadLength;
  }
  Reader crc(data + kHeaderSize + length);
  if (crc.U32() != Crc32(data, kHeaderSize + length)) return DecodeError::kBadChecksum;
  return DecodeError::kNone;
}

std::string_view AdmissionName(Admission a) {
  switch (a) {
    case Admission::kAccept:
      return "accepted";
    case Admission::kNoSession:
      return "no session open";
    case Admission::kForeignSender:
      return "unknown sender";
    case Admission::kOtherSession:
      return "another session";
    case Admission::kBadSequence:
      return "sequence 0";
    case Admission::kNotNewer:
      return "not newer than the last accepted (replayed or reordered)";
  }
  return "unknown";
}

void SessionFilter::Open(const PeerAddress& peer, std::uint64_t id) {
  open_ = id != 0;
  peer_ = peer;
  id_ = id;
  last_ = 0;
}

Admission SessionFilter::Check(const PeerAddress& from, const Header& h) const {
  if (!open_) return Admission::kNoSession;
  if (!(from == peer_)) return Admission::kForeignSender;
  if (h.session != id_) return Admission::kOtherSession;
  if (h.sequence == 0) return Admission::kBadSequence;
  if (h.sequence <= last_) return Admission::kNotNewer;
  return Admission::kAccept;
}

Reset ResetFor(const sim::RobotState& s, ResetMode mode) {
  Reset r;
  r.mode = mode;
  r.body_x = s.q.x;
  r.body_y = s.q.y;
  r.body_pitch = s.q.pitch;
  r.body_x_rate = s.q_dot.x;
  r.body_y_rate = s.q_dot.y;
  r.body_pitch_rate = s.q_dot.pitch;
  r.joint = s.q.joint;
  r.joint_rate = s.q_dot.joint;
  r.motor = s.motor;
  return r;
}

sim::RobotState ResetState(const Reset& r) {
  sim::RobotState s;
  s.q.x = r.body_x;
  s.q.y = r.body_y;
  s.q.pitch = r.body_pitch;
  s.q.joint = r.joint;
  if (r.mode == ResetMode::kStanding) {
    return sim::RobotState::WithMotorsAtJoints(s.q, sim::Configuration{});
  }
  s.q_dot.x = r.body_x_rate;
  s.q_dot.y = r.body_y_rate;
  s.q_dot.pitch = r.body_pitch_rate;
  s.q_dot.joint = r.joint_rate;
  s.motor = r.motor;
  s.motor_rate = r.joint_rate;
  return s;
}

DecodeError Decode(const std::uint8_t* data, std::size_t n, RobotInfo* info) {
  return DecodePayload(data, n, info);
}
DecodeError Decode(const std::uint8_t* data, std::size_t n, Command* c) {
  return DecodePayload(data, n, c);
}
DecodeError Decode(const std::uint8_t* data, std::size_t n, Reset* r) {
  return DecodePayload(data, n, r);
}
DecodeError Decode(const std::uint8_t* data, std::size_t n, State* s) {
  return DecodePayload(data, n, s);
}

}  // namespace ramone::robot
