#include "worker/robot/udp_robot.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <random>

#include "sim/kinematics.h"
#include "worker/robot/clock.h"

namespace ramone::robot {
namespace {

using control::Status;
using control::StatusCode;

std::int64_t NowNs() { return MonotonicNs(); }

// Time stamps above 2^62 ns (146 years of uptime) are refused, so that the offset arithmetic
// cannot overflow.
constexpr std::uint64_t kMaxStampNs = std::uint64_t{1} << 62;

PeerAddress AddressOf(const sockaddr_in& a) { return {a.sin_addr.s_addr, a.sin_port}; }

// A fresh nonzero session id from the system's entropy source, other than `previous`.
std::uint64_t NewSessionId(std::uint64_t previous) {
  std::random_device rd;
  for (;;) {
    const std::uint64_t id = (static_cast<std::uint64_t>(rd()) << 32) ^ rd();
    if (id != 0 && id != previous) return id;
  }
}

// Logs the first of a kind of dropped packet and then every 1000th: a flood must not turn
// into a flood of log lines on the control thread.
bool Worth(std::uint64_t count) { return count == 1 || count % 1000 == 0; }

bool SameInfo(const RobotInfo& a, const RobotInfo& b) {
  return a.flags == b.flags && a.num_actuators == b.num_actuators && a.period_ns == b.period_ns &&
         a.time_scale == b.time_scale && a.torque_constant == b.torque_constant;
}

}  // namespace

std::array<double, 4> NominalTorqueConstants(const sim::ModelParams& model, double bus_voltage) {
  std::array<double, 4> k{};
  for (int i = 0; i < 4; ++i) {
    k[i] = control::TorqueConstant(control::ActuatorOf(model, i), bus_voltage);
  }
  return k;
}

std::array<double, 4> DefaultMaxCurrents(const sim::ModelParams& model, double bus_voltage,
                                         double factor) {
  const std::array<double, 4> k = NominalTorqueConstants(model, bus_voltage);
  std::array<double, 4> limit{};
  for (int i = 0; i < 4; ++i) {
    limit[i] = factor * control::ActuatorOf(model, i).torque_limit() / k[i];
  }
  return limit;
}

const char* CheckRobotInfo(const RobotInfo& info, const UdpRobotConfig& config) {
  if ((info.flags & ~kKnownInfoFlags) != 0) return "HELLO_REPLY carries unknown flags";
  if (info.num_actuators != 4) return "the robot has not 4 actuators";
  const double period_ns = config.period_s * 1e9;
  if (std::abs(static_cast<double>(info.period_ns) - period_ns) > 0.5) {
    return "the robot's control period is not the configured one";
  }
  const bool emulator = config.emulator_allowed && (info.flags & kFlagEmulator) != 0;
  if (emulator) {
    if (!(info.time_scale > 0.0 && info.time_scale <= 100.0)) {
      return "the emulator's time scale is not within (0, 100]";
    }
  } else if (info.time_scale != 1.0) {
    return "the robot's time scale is not 1 (another is allowed only for an emulator the "
           "worker was told of)";
  }
  const std::array<double, 4> k = NominalTorqueConstants(config.model, config.nominal_bus_voltage);
  const double tol = config.torque_constant_tolerance;
  for (int i = 0; i < 4; ++i) {
    const double kt = info.torque_constant[i];
    if (!(kt >= k[i] / tol && kt <= k[i] * tol)) {
      return "a torque constant is outside the model's range";
    }
  }
  return nullptr;
}

UdpRobot::UdpRobot(const UdpRobotConfig& config)
    : config_(config),
      max_current_(config.max_current
                       ? *config.max_current
                       : DefaultMaxCurrents(config.model, config.nominal_bus_voltage)) {}

double UdpRobot::newest_state_age_wall_s() const {
  return newest_wall_ns_ == 0 ? 1e9 : static_cast<double>(NowNs() - newest_wall_ns_) * 1e-9;
}

double UdpRobot::newest_state_stamp_age_wall_s() const {
  if (newest_wall_ns_ == 0) return 1e9;
  const std::int64_t stamp_local = static_cast<std::int64_t>(newest_stamp_ns_) + offset_ns_;
  return static_cast<double>(NowNs() - stamp_local) * 1e-9;
}

double UdpRobot::AgeRobotS(std::int64_t now) const {
  if (newest_wall_ns_ == 0) return std::numeric_limits<double>::infinity();
  const std::int64_t stamp_local = static_cast<std::int64_t>(newest_stamp_ns_) + offset_ns_;
  const std::int64_t age_ns = std::max(now - newest_wall_ns_, now - stamp_local);
  return static_cast<double>(age_ns) * 1e-9 * info_.time_scale;
}

Header UdpRobot::NextHeader(MessageType type) {
  return {kProtocolVersion, type, ++sequence_, ack_, static_cast<std::uint64_t>(NowNs()),
          filter_.id()};
}

bool UdpRobot::Send(MessageType type) {
  if (sequence_ == std::numeric_limits<std::uint32_t>::max()) return false;  // session used up
  std::array<std::uint8_t, kMaxPacketSize> out;
  const std::size_t n = EncodeEmpty(type, NextHeader(type), out.data());
  return socket_->SendTo(peer_, out.data(), n);
}

void UdpRobot::Drain() {
  std::array<std::uint8_t, kMaxPacketSize + 1> buf;
  sockaddr_in from{};
  for (int i = 0; i < config_.max_drain; ++i) {
    const UdpSocket::Received r = socket_->Receive(buf.data(), buf.size(), &from);
    if (r.kind == UdpSocket::Received::Kind::kNone) return;
    if (r.kind == UdpSocket::Received::Kind::kError) {
      if (Worth(++stats_.receive_errors)) spdlog::warn("robot link: receive failed ({})", r.error);
      return;
    }
    Take(buf.data(), std::min(r.size, buf.size()), AddressOf(from), NowNs());
  }
  if (Worth(++stats_.drain_limits)) {
    spdlog::warn("robot link: more than {} datagrams waiting at one Read", config_.max_drain);
  }
}

// One datagram: the sender and the session first, then the format, then the content.
void UdpRobot::Take(const std::uint8_t* data, std::size_t n, const PeerAddress& from,
                    std::int64_t now) {
  if (n == 0 && Worth(++stats_.empty)) spdlog::warn("robot link: empty datagram dropped");
  if (!(from == filter_.peer())) {
    if (Worth(++stats_.foreign)) {
      spdlog::warn("robot link: datagram from an unknown sender dropped");
    }
    return;
  }
  Header h;
  DecodeError e = DecodeHeader(data, n, &h);
  if (e == DecodeError::kNone && h.timestamp_ns > kMaxStampNs) {
    if (Worth(++stats_.bad_stamps)) spdlog::warn("robot link: time stamp out of range dropped");
    return;
  }
  if (e == DecodeError::kNone) {
    const Admission a = filter_.Check(from, h);
    if (a == Admission::kOtherSession && h.session == retired_session_) {
      ++stats_.stale;  // still in flight from our previous session: expected, not foreign
      return;
    }
    if (a == Admission::kOtherSession || a == Admission::kNoSession) {
      if (Worth(++stats_.foreign)) spdlog::warn("robot link: packet of another session dropped");
      return;
    }
    if (a == Admission::kNotNewer) {
      ++stats_.stale;
      return;
    }
    if (a != Admission::kAccept) e = DecodeError::kBadType;
  }
  // An accepted packet: a gap in the robot's sequence is packets that never arrived.
  auto accept = [&] {
    const std::uint32_t last = filter_.last_sequence();
    if (last != 0 && h.sequence > last + 1) stats_.missed += h.sequence - last - 1;
    filter_.Accept(h);
  };
  if (e == DecodeError::kNone && h.type == MessageType::kHelloReply) {
    RobotInfo info;
    e = Decode(data, n, &info);
    if (e == DecodeError::kNone) {
      accept();
      if (phase_ == Phase::kHandshake && !have_reply_) {
        reply_ = info;
        have_reply_ = true;
        reply_offset_ns_ = now - static_cast<std::int64_t>(h.timestamp_ns);
        stamp_tolerance_ns_ = std::max<std::int64_t>(now - hello_sent_ns_, 1000000);
      } else if (phase_ != Phase::kStreaming && SameInfo(info, have_reply_ ? reply_ : info_)) {
        ++stats_.duplicate_replies;  // the answer to a repeated HELLO
      } else {
        ++stats_.protocol_errors;
        protocol_error_ = true;
        spdlog::error("robot link: HELLO_REPLY after the handshake (a protocol error)");
      }
    }
  } else if (e == DecodeError::kNone && h.type == MessageType::kState) {
    State s;
    e = Decode(data, n, &s);
    if (e == DecodeError::kNone) {
      accept();
      if (phase_ == Phase::kHandshake) {
        ++stats_.stale;  // before the session's answer: nothing to measure it against
        return;
      }
      // The stamp mapped to the local clock may not lead it by more than the handshake's
      // round trip (the answer's own delay is in the offset), nor go back.
      const std::int64_t lead = static_cast<std::int64_t>(h.timestamp_ns) + offset_ns_ - now;
      if (lead > stamp_tolerance_ns_ || h.timestamp_ns < newest_stamp_ns_) {
        if (Worth(++stats_.bad_stamps)) {
          spdlog::warn("robot link: state with an impossible time stamp dropped");
        }
        return;
      }
      // A state that travelled faster than the handshake's answer tightens the offset (ages
      // only grow by it).
      if (lead > 0) offset_ns_ -= lead;
      newest_ = s;
      newest_sequence_ = h.sequence;
      newest_wall_ns_ = now;
      newest_stamp_ns_ = h.timestamp_ns;
      ++stats_.states;
    }
  } else if (e == DecodeError::kNone) {
    e = DecodeError::kBadType;  // client-to-robot types
  }
  if (e != DecodeError::kNone) {
    if (Worth(++stats_.malformed)) {
      spdlog::warn("robot link: malformed packet ({} bytes): {}", n, DecodeErrorName(e));
    }
    return;
  }
  if (h.sequence > ack_) ack_ = h.sequence;
}

bool UdpRobot::WaitFor(std::uint32_t mask, bool set, double timeout_s) {
  const std::int64_t end = NowNs() + static_cast<std::int64_t>(timeout_s * 1e9);
  const std::uint32_t before = newest_sequence_;
  while (NowNs() < end) {
    socket_->Wait(2000000);
    Drain();
    if (newest_sequence_ != before && ((newest_.flags & mask) != 0) == set) return true;
  }
  return false;
}

// A new session: HELLO (every 100 ms) until its answer arrives; the answer in *reply.
bool UdpRobot::Handshake(RobotInfo* reply) {
  retired_session_ = filter_.id();
  filter_.Open(AddressOf(peer_), NewSessionId(retired_session_));
  phase_ = Phase::kHandshake;
  have_reply_ = false;
  protocol_error_ = false;
  sequence_ = 0;
  ack_ = 0;
  newest_ = {};
  newest_sequence_ = 0;
  newest_wall_ns_ = 0;
  newest_stamp_ns_ = 0;
  const std::int64_t end = NowNs() + static_cast<std::int64_t>(config_.connect_timeout_s * 1e9);
  hello_sent_ns_ = NowNs();
  while (!have_reply_ && NowNs() < end) {
    Send(MessageType::kHello);
    for (int i = 0; i < 50 && !have_reply_; ++i) {
      socket_->Wait(2000000);
      Drain();
    }
  }
  if (!have_reply_) return false;
  *reply = reply_;
  offset_ns_ = reply_offset_ns_;
  phase_ = Phase::kConnected;
  ++stats_.sessions;
  return true;
}

Status UdpRobot::Init() {
  try {
    const bool loopback = config_.robot.host.rfind("127.", 0) == 0;
    socket_ = std::make_unique<UdpSocket>(loopback ? "127.0.0.1" : "0.0.0.0", 0);
    peer_ = ToSockaddr(config_.robot);
  } catch (const std::exception& e) {
    spdlog::error("robot link: {}", e.what());
    return {StatusCode::kLink, "UdpRobot: cannot open the socket"};
  }
  RobotInfo reply;
  if (!Handshake(&reply)) {
    return {StatusCode::kLink,
            "UdpRobot: no answer to HELLO (is another client's session enabled?)"};
  }
  if (const char* why = CheckRobotInfo(reply, config_); why != nullptr) {
    spdlog::error(
        "robot link: HELLO_REPLY refused: {} (flags {:#x}, {} actuators, period {} ns, "
        "time scale {}, k_t {} {} {} {})",
        why, reply.flags, reply.num_actuators, reply.period_ns, reply.time_scale,
        reply.torque_constant[0], reply.torque_constant[1], reply.torque_constant[2],
        reply.torque_constant[3]);
    filter_.Close();
    return {StatusCode::kLink, why};
  }
  info_ = reply;
  period_ = static_cast<double>(info_.period_ns) * 1e-9;
  initialised_ = true;
  return Status::Ok();
}

// After a trial (or a protocol error) the next one gets a session of its own: sequences from
// 1, the clock offset fixed afresh, a robot that restarted found again. Its answer must be
// the committed info, field for field.
Status UdpRobot::RenewSession() {
  if (!used_ && !protocol_error_) return Status::Ok();
  RobotInfo reply;
  if (!Handshake(&reply)) return {StatusCode::kLink, "UdpRobot: no answer to HELLO"};
  if (!SameInfo(reply, info_)) {
    ++stats_.protocol_errors;
    spdlog::error("robot link: the robot's HELLO_REPLY changed since the first handshake");
    filter_.Close();
    return {StatusCode::kLink, "UdpRobot: the robot's info changed"};
  }
  used_ = false;
  return Status::Ok();
}

Status UdpRobot::RequestReset(const Reset& reset) {
  if (!initialised_) return {StatusCode::kNotReady, "UdpRobot: reset before Init"};
  if (enabled_) return {StatusCode::kNotReady, "UdpRobot: reset with the motors on"};
  // The reset belongs to the trial's session: a HELLO from elsewhere between it and ENABLE
  // makes the robot refuse that ENABLE instead of running from a pose nobody asked for.
  if (const Status st = RenewSession(); !st.ok()) return st;
  std::array<std::uint8_t, kMaxPacketSize> out;
  const std::size_t n = Encode(NextHeader(MessageType::kReset), reset, out.data());
  socket_->SendTo(peer_, out.data(), n);
  return Status::Ok();
}

Status UdpRobot::Enable() {
  if (!initialised_) return {StatusCode::kNotReady, "UdpRobot: Enable before Init"};
  if (const Status st = RenewSession(); !st.ok()) return st;
  used_ = true;
  max_read_age_s_ = -1.0;
  last_read_age_s_ = -1.0;
  const std::int64_t end = NowNs() + static_cast<std::int64_t>(config_.connect_timeout_s * 1e9);
  while (NowNs() < end) {
    if (!Send(MessageType::kEnable)) break;
    if (WaitFor(kFlagEnabled, true, 0.05)) {
      phase_ = Phase::kStreaming;
      enabled_ = true;
      last_read_sequence_ = 0;
      return Status::Ok();
    }
  }
  return {StatusCode::kLink, "UdpRobot: the robot did not enable"};
}

Status UdpRobot::Read(control::Sensors* out) {
  if (!enabled_) return {StatusCode::kNotReady, "UdpRobot: Read while disabled"};
  Drain();
  if (protocol_error_) {
    return {StatusCode::kLink, "protocol error: HELLO_REPLY after the handshake"};
  }
  const double age_robot = AgeRobotS(NowNs());
  if (!(age_robot <= config_.watchdog_s)) {
    timeout_age_s_ = age_robot;
    return {StatusCode::kTimeout, "no fresh state"};
  }
  const State& s = newest_;
  if (s.flags & kFlagEstop) return {StatusCode::kFault, "robot e-stop"};
  if (s.flags & kFlagFault) return {StatusCode::kFault, "robot drive fault"};
  if (s.flags & kFlagWatchdog) return {StatusCode::kFault, "robot command watchdog"};
  if (!(s.flags & kFlagEnabled)) return {StatusCode::kFault, "robot not enabled"};
  if (newest_sequence_ == last_read_sequence_) ++stats_.repeated_reads;
  last_read_sequence_ = newest_sequence_;
  last_read_age_s_ = age_robot;
  max_read_age_s_ = std::max(max_read_age_s_, age_robot);

  out->time = static_cast<double>(s.robot_time_ns) * 1e-9;
  out->q.x = s.body_x;
  out->q.y = s.body_y;
  out->q.pitch = s.body_pitch;
  out->q_dot.x = s.body_x_rate;
  out->q_dot.y = s.body_y_rate;
  out->q_dot.pitch = s.body_pitch_rate;
  out->q.joint = s.joint;
  out->q_dot.joint = s.joint_rate;
  out->motor = s.motor;
  out->motor_rate = s.motor_rate;
  out->current = s.current;
  out->bus_voltage = s.bus_voltage;
  out->bus_current = s.bus_current;
  out->contact = {(s.flags & kFlagContact0) != 0, (s.flags & kFlagContact1) != 0};
  out->foot = sim::FootCentres(config_.model, out->q);
  out->electrical_power = s.bus_voltage * s.bus_current;
  out->illegal_contact = (s.flags & kFlagIllegalContact) != 0;
  out->non_finite = (s.flags & kFlagNonFinite) != 0;
  return Status::Ok();
}

Status UdpRobot::Write(const control::Commands& commands) {
  if (!enabled_) return {StatusCode::kNotReady, "UdpRobot: Write while disabled"};
  Command c;
  c.state_sequence = newest_sequence_;
  for (int i = 0; i < 4; ++i) {
    if (!std::isfinite(commands.torque[i])) {
      return {StatusCode::kRefused, "UdpRobot: non-finite command"};
    }
    // The last word on the current, whatever the torque constant says.
    const double current = commands.torque[i] / info_.torque_constant[i];
    c.current[i] = std::clamp(current, -max_current_[i], max_current_[i]);
    if (c.current[i] != current && Worth(++stats_.clipped)) {
      spdlog::warn("robot link: current command {:.4g} A of actuator {} clipped to {:.4g} A",
                   current, i, c.current[i]);
    }
  }
  if (sequence_ == std::numeric_limits<std::uint32_t>::max()) {
    return {StatusCode::kLink, "UdpRobot: the session's sequence numbers are used up"};
  }
  std::array<std::uint8_t, kMaxPacketSize> out;
  const std::size_t n = Encode(NextHeader(MessageType::kCommand), c, out.data());
  if (!socket_->SendTo(peer_, out.data(), n)) return {StatusCode::kLink, "UdpRobot: send failed"};
  ++stats_.commands;
  return Status::Ok();
}

Status UdpRobot::Disable() {
  if (!initialised_) return Status::Ok();
  for (int i = 0; i < 3; ++i) Send(MessageType::kDisable);
  enabled_ = false;
  return Status::Ok();
}

}  // namespace ramone::robot
