#include "worker/robot/udp_robot.h"

#include <spdlog/spdlog.h>

#include <cmath>
#include <memory>

#include "control/drive_electrics.h"
#include "worker/robot/clock.h"
#include "sim/kinematics.h"

namespace ramone::robot {
namespace {

using control::Status;
using control::StatusCode;

std::int64_t NowNs() { return MonotonicNs(); }

}  // namespace

UdpRobot::UdpRobot(const UdpRobotConfig& config) : config_(config) {}

double UdpRobot::newest_state_age_wall_s() const {
  return newest_wall_ns_ == 0 ? 1e9 : static_cast<double>(NowNs() - newest_wall_ns_) * 1e-9;
}

void UdpRobot::Send(MessageType type) {
  std::array<std::uint8_t, kMaxPacketSize> out;
  const std::size_t n = EncodeEmpty(
      type, {kProtocolVersion, type, ++sequence_, ack_, static_cast<std::uint64_t>(NowNs())},
      out.data());
  socket_->SendTo(peer_, out.data(), n);
}

void UdpRobot::Drain() {
  std::array<std::uint8_t, kMaxPacketSize + 1> buf;
  sockaddr_in from{};
  for (;;) {
    const std::size_t n = socket_->Receive(buf.data(), buf.size(), &from);
    if (n == 0) return;
    if (from.sin_addr.s_addr != peer_.sin_addr.s_addr || from.sin_port != peer_.sin_port) {
      ++stats_.malformed;
      spdlog::warn("robot link: packet from an unknown sender dropped");
      continue;
    }
    const std::size_t size = n > buf.size() ? buf.size() : n;
    Header h;
    DecodeError e = DecodeHeader(buf.data(), size, &h);
    if (e == DecodeError::kNone && h.type == MessageType::kHelloReply) {
      e = Decode(buf.data(), size, &info_);
      if (e == DecodeError::kNone) have_info_ = true;
    } else if (e == DecodeError::kNone && h.type == MessageType::kState) {
      State s;
      e = Decode(buf.data(), size, &s);
      if (e == DecodeError::kNone) {
        if (h.sequence <= newest_sequence_) {
          ++stats_.stale;
        } else {
          if (newest_sequence_ != 0 && h.sequence > newest_sequence_ + 1) {
            stats_.missed += h.sequence - newest_sequence_ - 1;
          }
          newest_ = s;
          newest_sequence_ = h.sequence;
          newest_wall_ns_ = NowNs();
          ++stats_.states;
        }
      }
    } else if (e == DecodeError::kNone) {
      e = DecodeError::kBadType;  // client-to-robot types
    }
    if (e != DecodeError::kNone) {
      ++stats_.malformed;
      spdlog::warn("robot link: malformed packet ({} bytes): {}", n, DecodeErrorName(e));
      continue;
    }
    if (h.sequence > ack_) ack_ = h.sequence;
  }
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

Status UdpRobot::Init() {
  try {
    const bool loopback = config_.robot.host.rfind("127.", 0) == 0;
    socket_ = std::make_unique<UdpSocket>(loopback ? "127.0.0.1" : "0.0.0.0", 0);
    peer_ = ToSockaddr(config_.robot);
  } catch (const std::exception& e) {
    spdlog::error("robot link: {}", e.what());
    return {StatusCode::kLink, "UdpRobot: cannot open the socket"};
  }
  have_info_ = false;
  const std::int64_t end = NowNs() + static_cast<std::int64_t>(config_.connect_timeout_s * 1e9);
  while (!have_info_ && NowNs() < end) {
    Send(MessageType::kHello);
    for (int i = 0; i < 50 && !have_info_; ++i) {
      socket_->Wait(2000000);
      Drain();
    }
  }
  if (!have_info_) return {StatusCode::kLink, "UdpRobot: no answer to HELLO"};
  if (info_.num_actuators != 4) return {StatusCode::kLink, "UdpRobot: robot has not 4 actuators"};
  if (info_.period_ns == 0 || !(info_.time_scale > 0.0)) {
    return {StatusCode::kLink, "UdpRobot: robot reports a bad period or time scale"};
  }
  for (double kt : info_.torque_constant) {
    if (!(kt > 0.0)) return {StatusCode::kLink, "UdpRobot: robot reports a bad torque constant"};
  }
  period_ = static_cast<double>(info_.period_ns) * 1e-9;
  initialised_ = true;
  return Status::Ok();
}

Status UdpRobot::RequestReset(const Reset& reset) {
  if (!initialised_) return {StatusCode::kNotReady, "UdpRobot: reset before Init"};
  if (enabled_) return {StatusCode::kNotReady, "UdpRobot: reset with the motors on"};
  std::array<std::uint8_t, kMaxPacketSize> out;
  const std::size_t n = Encode({kProtocolVersion, MessageType::kReset, ++sequence_, ack_,
                                static_cast<std::uint64_t>(NowNs())},
                               reset, out.data());
  socket_->SendTo(peer_, out.data(), n);
  return Status::Ok();
}

Status UdpRobot::Enable() {
  if (!initialised_) return {StatusCode::kNotReady, "UdpRobot: Enable before Init"};
  const std::int64_t end = NowNs() + static_cast<std::int64_t>(config_.connect_timeout_s * 1e9);
  while (NowNs() < end) {
    Send(MessageType::kEnable);
    if (WaitFor(kFlagEnabled, true, 0.05)) {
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
  const double age_robot = newest_state_age_wall_s() * info_.time_scale;
  if (age_robot > config_.watchdog_s) {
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
    c.current[i] = commands.torque[i] / info_.torque_constant[i];
  }
  std::array<std::uint8_t, kMaxPacketSize> out;
  const std::size_t n = Encode({kProtocolVersion, MessageType::kCommand, ++sequence_, ack_,
                                static_cast<std::uint64_t>(NowNs())},
                               c, out.data());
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
