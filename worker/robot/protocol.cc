#include "worker/robot/protocol.h"

#include <cmath>
#include <cstring>

namespace ramone::robot {
namespace {

static_assert(sizeof(double) == 8, "IEEE-754 doubles");

// Little-endian writer and reader over a byte buffer.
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
  std::uint8_t* at() const { return p_; }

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
  double F64() {
    const std::uint64_t bits = U64();
    double v;
    std::memcpy(&v, &bits, 8);
    finite_ = finite_ && std::isfinite(v);
    return v;
  }
  template <std::size_t N>
  void F64s(std::array<double, N>* a) {
    for (double& v : *a) v = F64();
  }
  bool finite() const { return finite_; }

 private:
  std::uint64_t Bytes(int n) {
    std::uint64_t v = 0;
    for (int i = 0; i < n; ++i) v |= static_cast<std::uint64_t>(*p_++) << (8 * i);
    return v;
  }
  const std::uint8_t* p_;
  bool finite_ = true;
};

constexpr std::size_t kInfoSize = 4 + 4 + 8 + 8 + 4 * 8;
constexpr std::size_t kCommandSize = 8 + 4 * 8;
constexpr std::size_t kResetSize = 4 + 4 + 18 * 8;
constexpr std::size_t kStateSize = 8 + 4 + 4 + 6 * 8 + 5 * 4 * 8 + 2 * 8 + 4 * 8;
static_assert(kHeaderSize + kStateSize + kCrcSize <= kMaxPacketSize);

void WriteHeader(MessageType type, const Header& h, std::uint8_t* out) {
  Writer w(out);
  w.U32(kMagic);
  w.U16(kProtocolVersion);
  w.U16(static_cast<std::uint16_t>(type));
  w.U32(h.sequence);
  w.U32(h.ack);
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
  WriteHeader(MessageType::kHelloReply, h, out);
  Writer w(out + kHeaderSize);
  w.U32(info.flags);
  w.U32(info.num_actuators);
  w.U64(info.period_ns);
  w.F64(info.time_scale);
  w.F64s(info.torque_constant);
  return Finish(MessageType::kHelloReply, out);
}

std::size_t Encode(const Header& h, const Command& c, std::uint8_t* out) {
  WriteHeader(MessageType::kCommand, h, out);
  Writer w(out + kHeaderSize);
  w.U64(c.state_sequence);
  w.F64s(c.current);
  return Finish(MessageType::kCommand, out);
}

std::size_t Encode(const Header& h, const Reset& r, std::uint8_t* out) {
  WriteHeader(MessageType::kReset, h, out);
  Writer w(out + kHeaderSize);
  w.U32(static_cast<std::uint32_t>(r.mode));
  w.U32(r.reserved);
  w.F64s(r.state);
  return Finish(MessageType::kReset, out);
}

std::size_t Encode(const Header& h, const State& s, std::uint8_t* out) {
  WriteHeader(MessageType::kState, h, out);
  Writer w(out + kHeaderSize);
  w.U64(s.robot_time_ns);
  w.U32(s.flags);
  w.U32(s.command_age_periods);
  for (double v :
       {s.body_x, s.body_y, s.body_pitch, s.body_x_rate, s.body_y_rate, s.body_pitch_rate}) {
    w.F64(v);
  }
  w.F64s(s.joint);
  w.F64s(s.joint_rate);
  w.F64s(s.motor);
  w.F64s(s.motor_rate);
  w.F64s(s.current);
  w.F64(s.bus_voltage);
  w.F64(s.bus_current);
  w.F64s(s.reserved);
  return Finish(MessageType::kState, out);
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
  h->timestamp_ns = r.U64();
  const std::uint32_t length = r.U32();
  if (length != PayloadSize(h->type) || n != kHeaderSize + length + kCrcSize) {
    return DecodeError::kBadLength;
  }
  Reader crc(data + kHeaderSize + length);
  if (crc.U32() != Crc32(data, kHeaderSize + length)) return DecodeError::kBadChecksum;
  return DecodeError::kNone;
}

DecodeError Decode(const std::uint8_t* data, std::size_t n, RobotInfo* info) {
  if (DecodeError e = Expect(data, n, MessageType::kHelloReply); e != DecodeError::kNone) return e;
  Reader r(data + kHeaderSize);
  info->flags = r.U32();
  info->num_actuators = r.U32();
  info->period_ns = r.U64();
  info->time_scale = r.F64();
  r.F64s(&info->torque_constant);
  return r.finite() ? DecodeError::kNone : DecodeError::kNonFinite;
}

DecodeError Decode(const std::uint8_t* data, std::size_t n, Command* c) {
  if (DecodeError e = Expect(data, n, MessageType::kCommand); e != DecodeError::kNone) return e;
  Reader r(data + kHeaderSize);
  c->state_sequence = r.U64();
  r.F64s(&c->current);
  return r.finite() ? DecodeError::kNone : DecodeError::kNonFinite;
}

DecodeError Decode(const std::uint8_t* data, std::size_t n, Reset* reset) {
  if (DecodeError e = Expect(data, n, MessageType::kReset); e != DecodeError::kNone) return e;
  Reader r(data + kHeaderSize);
  const std::uint32_t mode = r.U32();
  if (mode != 1 && mode != 2) return DecodeError::kBadType;
  reset->mode = static_cast<ResetMode>(mode);
  reset->reserved = r.U32();
  r.F64s(&reset->state);
  return r.finite() ? DecodeError::kNone : DecodeError::kNonFinite;
}

DecodeError Decode(const std::uint8_t* data, std::size_t n, State* s) {
  if (DecodeError e = Expect(data, n, MessageType::kState); e != DecodeError::kNone) return e;
  Reader r(data + kHeaderSize);
  s->robot_time_ns = r.U64();
  s->flags = r.U32();
  s->command_age_periods = r.U32();
  s->body_x = r.F64();
  s->body_y = r.F64();
  s->body_pitch = r.F64();
  s->body_x_rate = r.F64();
  s->body_y_rate = r.F64();
  s->body_pitch_rate = r.F64();
  r.F64s(&s->joint);
  r.F64s(&s->joint_rate);
  r.F64s(&s->motor);
  r.F64s(&s->motor_rate);
  r.F64s(&s->current);
  s->bus_voltage = r.F64();
  s->bus_current = r.F64();
  r.F64s(&s->reserved);
  return r.finite() ? DecodeError::kNone : DecodeError::kNonFinite;
}

}  // namespace ramone::robot
