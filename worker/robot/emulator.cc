#include "worker/robot/emulator.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "control/drive_electrics.h"
#include "sim/standing.h"
#include "worker/robot/clock.h"

namespace ramone::robot {
namespace {

void NonNegative(double v, const char* field) {
  if (!std::isfinite(v) || v < 0.0) {
    throw std::invalid_argument(std::string("emulator: ") + field + " must be finite and >= 0");
  }
}

}  // namespace

void Validate(const EmulatorConfig& c) {
  if (!std::isfinite(c.time_scale) || c.time_scale <= 0.0 || c.time_scale > 100.0) {
    throw std::invalid_argument("emulator: time_scale must be within (0, 100]");
  }
  if (c.steps_per_period < 1 || c.steps_per_period > 100) {
    throw std::invalid_argument("emulator: steps_per_period must be within 1 .. 100");
  }
  if (!std::isfinite(c.bus_voltage) || c.bus_voltage <= 0.0) {
    throw std::invalid_argument("emulator: bus_voltage must be finite and > 0");
  }
  NonNegative(c.command_timeout_s, "command_timeout_s");
  NonNegative(c.angle_noise, "angle_noise");
  NonNegative(c.rate_noise, "rate_noise");
  NonNegative(c.position_noise, "position_noise");
  NonNegative(c.speed_noise, "speed_noise");
  NonNegative(c.current_noise, "current_noise");
  NonNegative(c.voltage_noise, "voltage_noise");
  NonNegative(c.latency_s, "latency_s");
  NonNegative(c.blackout_for_s, "blackout_for_s");
  if (!std::isfinite(c.loss) || c.loss < 0.0 || c.loss >= 1.0) {
    throw std::invalid_argument("emulator: loss must be within [0, 1)");
  }
  if (c.blackout_trials < 0) throw std::invalid_argument("emulator: blackout_trials must be >= 0");
  if (!std::isfinite(c.blackout_at_s)) {
    throw std::invalid_argument("emulator: blackout_at_s must be finite");
  }
}

Emulator::Emulator(const EmulatorConfig& config)
    : config_((Validate(config), config)),
      sim_(config.model),
      robot_(&sim_, config.steps_per_period, config.bus_voltage),
      socket_(config.host, config.port),
      rng_(config.seed) {
  robot_.Init();
  sim_.Reset(sim::RobotState::WithMotorsAtJoints(sim::StandingPose(sim_.params(), 0.2, -0.4),
                                                 sim::Configuration{}));
}

EmulatorStats Emulator::stats() const {
  std::lock_guard<std::mutex> lock(stats_mutex_);
  return stats_;
}

double Emulator::Noise(double sd) {
  if (sd <= 0.0) return 0.0;
  return std::normal_distribution<double>(0.0, sd)(rng_);
}

bool Emulator::Lost() {
  return config_.loss > 0.0 &&
         std::uniform_real_distribution<double>(0.0, 1.0)(rng_) < config_.loss;
}

std::int64_t Emulator::RobotToWallNs(double robot_s) const {
  return static_cast<std::int64_t>(std::llround(robot_s / config_.time_scale * 1e9));
}

void Emulator::Run(const std::atomic<bool>& stop) {
  if (!TryRealtimePriority(70)) spdlog::info("emulator: no real-time priority (not permitted)");
  const std::int64_t wall_period = RobotToWallNs(robot_.period());
  std::int64_t deadline = MonotonicNs();
  while (!stop.load(std::memory_order_relaxed)) {
    deadline += wall_period;
    SleepUntilNs(deadline);
    const std::int64_t now = MonotonicNs();
    // After a long stall (the machine was busy) start afresh rather than catching up.
    if (now - deadline > 10 * wall_period) deadline = now;
    Tick(now);
  }
}

void Emulator::Count(std::uint64_t EmulatorStats::*counter, const char* what) {
  std::uint64_t n;
  {
    std::lock_guard<std::mutex> lock(stats_mutex_);
    n = ++(stats_.*counter);
  }
  // The first and then every 1000th: a flood must not become a flood of log lines.
  if (n == 1 || n % 1000 == 0) spdlog::warn("emulator: {} ({} so far)", what, n);
}

void Emulator::TripWatchdog() {
  if (fault_flags_ & kFlagWatchdog) return;
  fault_flags_ |= kFlagWatchdog;  // latched until a RESET
  command_ = {};
  std::lock_guard<std::mutex> lock(stats_mutex_);
  ++stats_.watchdog_trips;
}

void Emulator::Tick(std::int64_t wall_ns) {
  std::array<std::uint8_t, kMaxPacketSize + 1> buf;
  sockaddr_in from{};
  for (int i = 0; i < kMaxDatagramsPerPeriod; ++i) {
    const UdpSocket::Received r = socket_.Receive(buf.data(), buf.size(), &from);
    if (r.kind == UdpSocket::Received::Kind::kNone) break;
    if (r.kind == UdpSocket::Received::Kind::kError) {
      Count(&EmulatorStats::receive_errors, "receive failed");
      break;
    }
    if (Lost()) {
      std::lock_guard<std::mutex> lock(stats_mutex_);
      ++stats_.packets_lost;
      continue;
    }
    Handle(buf.data(), std::min(r.size, buf.size()), from, wall_ns);
  }

  if (enabled_) {
    // The robot's own watchdog counts from ENABLE, frozen or not; once tripped the motors stay
    // off until a RESET.
    ++periods_since_command_;
    if (static_cast<double>(periods_since_command_) * robot_.period() >
        config_.command_timeout_s + 1e-12) {
      TripWatchdog();
    }
  }
  if (enabled_ && moving_) {
    const bool latched = (fault_flags_ & kFlagWatchdog) != 0;
    robot_.Write(latched ? control::Commands{} : command_);
    bool any = false;
    for (double t : sim_.sensors().motor_torque) any = any || t != 0.0;
    std::lock_guard<std::mutex> lock(stats_mutex_);
    ++stats_.periods;
    if (any) stats_.last_torque_time_s = static_cast<double>(stats_.periods) * robot_.period();
  }
  if (session_.open()) SendState(wall_ns);
  Flush(wall_ns);
}

// A HELLO opens a session unless the motors are on (enabled and the watchdog not tripped: a
// client that went away mid-trial must not lock the robot until it is restarted).
void Emulator::Hello(const Header& h, const sockaddr_in& from, std::int64_t wall_ns) {
  const bool latched = (fault_flags_ & kFlagWatchdog) != 0;
  if (enabled_ && !latched) {
    return Count(&EmulatorStats::hellos_refused, "HELLO refused: the motors are on");
  }
  const PeerAddress addr{from.sin_addr.s_addr, from.sin_port};
  if (h.session == 0 || h.sequence == 0) {
    return Count(&EmulatorStats::malformed, "HELLO without a session id or sequence");
  }
  const Admission a = session_.Check(addr, h);
  if (a == Admission::kNotNewer) return Count(&EmulatorStats::replayed, "replayed HELLO dropped");
  if (a != Admission::kAccept) {
    // A new session: its sequences from 1, nothing of the last one's queued, the motors off
    // (they are already, by the latched watchdog, if the last client left them enabled).
    MotorsOff();
    session_.Open(addr, h.session);
    client_ = from;
    sequence_ = 0;
    ack_ = 0;
    queue_.clear();
    std::lock_guard<std::mutex> lock(stats_mutex_);
    ++stats_.sessions;
  }
  session_.Accept(h);
  ack_ = h.sequence;
  RobotInfo info;
  info.flags = kFlagEmulator;
  info.period_ns = static_cast<std::uint64_t>(std::llround(robot_.period() * 1e9));
  info.time_scale = config_.time_scale;
  for (int i = 0; i < 4; ++i) {
    info.torque_constant[i] =
        control::TorqueConstant(control::ActuatorOf(sim_.params(), i), config_.bus_voltage);
  }
  std::array<std::uint8_t, kMaxPacketSize> out;
  const std::size_t size = Encode({kProtocolVersion, MessageType::kHelloReply, ++sequence_, ack_,
                                   static_cast<std::uint64_t>(wall_ns), session_.id()},
                                  info, out.data());
  socket_.SendTo(client_, out.data(), size);
}

void Emulator::Handle(const std::uint8_t* data, std::size_t n, const sockaddr_in& from,
                      std::int64_t wall_ns) {
  if (n == 0) return Count(&EmulatorStats::empty, "empty datagram dropped");
  const PeerAddress addr{from.sin_addr.s_addr, from.sin_port};
  const bool from_client = session_.open() && addr == session_.peer();
  Header h;
  DecodeError e = DecodeHeader(data, n, &h);
  if (e != DecodeError::kNone) {
    if (!from_client) {
      return Count(&EmulatorStats::foreign, "packet from an unknown sender dropped");
    }
    return Count(&EmulatorStats::malformed, "malformed packet dropped");
  }
  if (h.type == MessageType::kHello) return Hello(h, from, wall_ns);
  // Everything else only from the session's client, in order.
  switch (session_.Check(addr, h)) {
    case Admission::kAccept:
      break;
    case Admission::kNotNewer:
    case Admission::kBadSequence:
      return Count(&EmulatorStats::replayed, "replayed or reordered packet dropped");
    case Admission::kNoSession:
    case Admission::kForeignSender:
    case Admission::kOtherSession:
      return Count(&EmulatorStats::foreign, "packet from outside the session dropped");
  }
  switch (h.type) {
    case MessageType::kHello:
      return;  // handled above
    case MessageType::kEnable:
      session_.Accept(h);
      if (fault_flags_ & kFlagWatchdog) {
        return Count(&EmulatorStats::enables_refused, "ENABLE refused: watchdog latched (RESET)");
      }
      if (!enabled_) {
        enabled_ = true;
        robot_.Enable();
        command_ = {};
        periods_since_command_ = 0;
        moving_ = false;
        std::lock_guard<std::mutex> lock(stats_mutex_);
        ++stats_.enables;
        stats_.periods = 0;
        stats_.last_torque_time_s = -1.0;
      }
      break;
    case MessageType::kDisable:
      session_.Accept(h);
      MotorsOff();
      break;
    case MessageType::kCommand: {
      Command c;
      if ((e = Decode(data, n, &c)) != DecodeError::kNone) {
        return Count(&EmulatorStats::malformed, "malformed COMMAND dropped");
      }
      session_.Accept(h);
      if (!enabled_ || (fault_flags_ & kFlagWatchdog)) {
        Count(&EmulatorStats::commands_ignored, "COMMAND ignored: disabled or watchdog latched");
        break;
      }
      for (int i = 0; i < 4; ++i) {
        command_.torque[i] = control::MotorTorque(control::ActuatorOf(sim_.params(), i),
                                                  config_.bus_voltage, c.current[i]);
      }
      periods_since_command_ = 0;
      moving_ = true;
      std::lock_guard<std::mutex> lock(stats_mutex_);
      ++stats_.commands;
      break;
    }
    case MessageType::kReset: {
      Reset r;
      if ((e = Decode(data, n, &r)) != DecodeError::kNone) {
        return Count(&EmulatorStats::malformed, "malformed RESET dropped");
      }
      session_.Accept(h);
      if (enabled_) {
        spdlog::warn("emulator: reset refused while the motors are on");
        break;
      }
      try {
        sim_.Reset(ResetState(r));
      } catch (const std::invalid_argument& ex) {
        spdlog::warn("emulator: reset refused: {}", ex.what());
        break;
      }
      fault_flags_ &= ~kFlagWatchdog;  // the latch's only way out
      std::lock_guard<std::mutex> lock(stats_mutex_);
      ++stats_.resets;
      break;
    }
    case MessageType::kHelloReply:
    case MessageType::kState:
      return Count(&EmulatorStats::malformed, "robot-to-client packet type dropped");
  }
  if (h.sequence > ack_) ack_ = h.sequence;
}

void Emulator::MotorsOff() {
  if (!enabled_) return;
  enabled_ = false;
  robot_.Disable();
  command_ = {};
  std::lock_guard<std::mutex> lock(stats_mutex_);
  ++stats_.disables;
}

void Emulator::SendState(std::int64_t wall_ns) {
  control::Sensors s;
  State st;
  if (enabled_) {
    robot_.Read(&s);
  } else {
    // Frozen model: the readings of the pose it holds, no current.
    const sim::Sensors& m = sim_.sensors();
    s.q = m.q;
    s.q_dot = m.q_dot;
    s.motor = m.motor;
    s.motor_rate = m.motor_rate;
    for (int leg = 0; leg < 2; ++leg) s.contact[leg] = m.contact[leg].touching;
    s.bus_voltage = config_.bus_voltage;
  }
  const double robot_time = enabled_ ? static_cast<double>(stats().periods) * robot_.period() : 0;
  st.robot_time_ns = static_cast<std::uint64_t>(std::llround(robot_time * 1e9));
  st.flags = (enabled_ ? kFlagEnabled : 0u) | (s.contact[0] ? kFlagContact0 : 0u) |
             (s.contact[1] ? kFlagContact1 : 0u) | fault_flags_ |
             (s.illegal_contact ? kFlagIllegalContact : 0u) | (s.non_finite ? kFlagNonFinite : 0u);
  st.command_age_periods = static_cast<std::uint32_t>(
      periods_since_command_ > 1000000 ? 1000000 : periods_since_command_);
  const double ap = config_.angle_noise, ar = config_.rate_noise;
  st.body_x = s.q.x + Noise(config_.position_noise);
  st.body_y = s.q.y + Noise(config_.position_noise);
  st.body_pitch = s.q.pitch + Noise(ap);
  st.body_x_rate = s.q_dot.x + Noise(config_.speed_noise);
  st.body_y_rate = s.q_dot.y + Noise(config_.speed_noise);
  st.body_pitch_rate = s.q_dot.pitch + Noise(ar);
  for (int i = 0; i < 4; ++i) {
    st.joint[i] = s.q.joint[i] + Noise(ap);
    st.joint_rate[i] = s.q_dot.joint[i] + Noise(ar);
    st.motor[i] = s.motor[i] + Noise(ap);
    st.motor_rate[i] = s.motor_rate[i] + Noise(ar);
    st.current[i] = s.current[i] + Noise(config_.current_noise);
  }
  st.bus_voltage = s.bus_voltage + Noise(config_.voltage_noise);
  st.bus_current = s.bus_current + Noise(config_.current_noise);
  if (!std::isfinite(st.body_x)) {
    // A diverged model: report the flag with zeros (the wire carries finite numbers only).
    st = State{};
    st.flags = kFlagNonFinite | (enabled_ ? kFlagEnabled : 0u);
  }

  const bool blackout = enabled_ && config_.blackout_for_s > 0.0 &&
                        (config_.blackout_trials == 0 ||
                         stats_.enables <= static_cast<std::uint64_t>(config_.blackout_trials)) &&
                        robot_time >= config_.blackout_at_s &&
                        robot_time < config_.blackout_at_s + config_.blackout_for_s;
  Pending p;
  p.due_ns = wall_ns + RobotToWallNs(config_.latency_s);
  if (sequence_ == std::numeric_limits<std::uint32_t>::max()) return;  // the session is used up
  p.size = Encode({kProtocolVersion, MessageType::kState, ++sequence_, ack_,
                   static_cast<std::uint64_t>(wall_ns), session_.id()},
                  st, p.bytes.data());
  std::lock_guard<std::mutex> lock(stats_mutex_);
  if (blackout || Lost()) {
    ++stats_.states_lost;
    return;
  }
  queue_.push_back(p);
}

void Emulator::Flush(std::int64_t wall_ns) {
  while (!queue_.empty() && queue_.front().due_ns <= wall_ns) {
    socket_.SendTo(client_, queue_.front().bytes.data(), queue_.front().size);
    queue_.pop_front();
    std::lock_guard<std::mutex> lock(stats_mutex_);
    ++stats_.states_sent;
  }
}

}  // namespace ramone::robot
