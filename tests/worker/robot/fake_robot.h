#pragma once

// A scripted robot for the link's tests: the robot's side of protocol v2 on a loopback
// UdpSocket. A thread of its own answers HELLO (opening the session the client proposed) and
// ENABLE/DISABLE, and records every COMMAND; states go out only when the test sends them
// (SendState), or, with echo on, one after each command. Hooks make it misbehave: any
// RobotInfo, states with any sequence, session or time stamp, unsolicited HELLO_REPLYs, raw
// datagrams, a restart that forgets the session.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <limits>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "control/drive_electrics.h"
#include "sim/model_params.h"
#include "sim/standing.h"
#include "worker/robot/clock.h"
#include "worker/robot/protocol.h"
#include "worker/robot/udp_socket.h"

namespace ramone::robot::testing {

// What RAMone's adapter would report: flags 0, 4 actuators, 1 ms, time scale 1, the model's k_t.
inline RobotInfo RobotLikeInfo(const sim::ModelParams& model = {}) {
  RobotInfo info;
  for (int i = 0; i < 4; ++i) {
    info.torque_constant[i] =
        control::TorqueConstant(control::ActuatorOf(model, i), control::kNominalBusVoltage);
  }
  return info;
}

// A state of the robot standing still with its motors on (within every supervisor limit).
inline State StandingState(const sim::ModelParams& model = {}) {
  const sim::Configuration q = sim::StandingPose(model, 0.2, -0.4);
  State s;
  s.flags = kFlagEnabled | kFlagContact0 | kFlagContact1;
  s.body_x = q.x;
  s.body_y = q.y;
  s.body_pitch = q.pitch;
  s.joint = q.joint;
  s.motor = q.joint;
  s.bus_voltage = control::kNominalBusVoltage;
  return s;
}

class FakeRobot {
 public:
  explicit FakeRobot(const RobotInfo& info = RobotLikeInfo()) : info_(info) {
    thread_ = std::thread([this] { Serve(); });
  }
  ~FakeRobot() {
    stop_ = true;
    thread_.join();
  }
  FakeRobot(const FakeRobot&) = delete;
  FakeRobot& operator=(const FakeRobot&) = delete;

  std::uint16_t port() const { return socket_.port(); }

  // --- What the robot answers.
  void set_info(const RobotInfo& info) {
    std::lock_guard<std::mutex> lock(mutex_);
    info_ = info;
  }
  // With echo on, every COMMAND is answered by one (standing, enabled) state.
  void set_echo(bool echo) { echo_ = echo; }
  // Added to the time stamp of every state (a robot whose data is this old when sent).
  void set_stamp_shift_ns(std::int64_t shift) { stamp_shift_ns_ = shift; }
  // The robot forgets its session and counts from 1 again (an adapter restart).
  void Restart() {
    std::lock_guard<std::mutex> lock(mutex_);
    session_ = 0;
    has_client_ = false;
    sequence_ = 0;
    enabled_ = false;
  }

  // --- Sending, from the test's thread.
  struct StateOptions {
    std::int64_t stamp_shift_ns = 0;        // added to the time stamp (and the above)
    std::optional<std::uint32_t> sequence;  // default: the next one
    std::optional<std::uint64_t> session;   // default: the session's
  };
  // One state to the client, now; returns the sequence it carried.
  std::uint32_t SendState(const State& s, const StateOptions& o) {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::uint32_t seq = o.sequence ? *o.sequence : ++sequence_;
    if (o.sequence) sequence_ = std::max(sequence_, seq);
    const Header h{kProtocolVersion,
                   MessageType::kState,
                   seq,
                   client_sequence_,
                   static_cast<std::uint64_t>(MonotonicNs() + stamp_shift_ns_ + o.stamp_shift_ns),
                   o.session ? *o.session : session_};
    std::uint8_t out[kMaxPacketSize];
    const std::size_t n = Encode(h, s, out);
    socket_.SendTo(client_, out, n);
    return seq;
  }
  std::uint32_t SendState(const State& s) { return SendState(s, StateOptions{}); }
  std::uint32_t SendState() { return SendState(StandingState()); }
  // An unsolicited HELLO_REPLY in the session.
  void SendHelloReply(const RobotInfo& info) {
    std::lock_guard<std::mutex> lock(mutex_);
    std::uint8_t out[kMaxPacketSize];
    const std::size_t n =
        Encode({kProtocolVersion, MessageType::kHelloReply, ++sequence_, client_sequence_,
                static_cast<std::uint64_t>(MonotonicNs()), session_},
               info, out);
    socket_.SendTo(client_, out, n);
  }
  // Any bytes, from the robot's own address.
  void SendRaw(const std::uint8_t* data, std::size_t n) {
    std::lock_guard<std::mutex> lock(mutex_);
    socket_.SendTo(client_, data, n);
  }

  // --- What it saw.
  bool has_client() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return has_client_;
  }
  sockaddr_in client() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return client_;
  }
  std::uint64_t session() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return session_;
  }
  std::uint32_t sequence() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return sequence_;
  }
  bool enabled() const { return enabled_; }
  int hellos() const { return hellos_; }
  int sessions() const { return sessions_; }
  int enables() const { return enables_; }
  int disables() const { return disables_; }
  std::uint64_t commands() const { return commands_; }
  // The largest |current| any command carried, A, and all commands' currents.
  double max_abs_current() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return max_abs_current_;
  }
  std::vector<std::array<double, 4>> currents() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return currents_;
  }

  // Waits until pred() holds (checked whenever a packet was handled, and every 10 ms); false
  // after timeout_s. A bound for a broken test only: a passing test never reaches it.
  bool WaitUntil(const std::function<bool()>& pred, double timeout_s = 10.0) {
    std::unique_lock<std::mutex> lock(wait_mutex_);
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (!pred()) {
      if (std::chrono::steady_clock::now() > end) return false;
      handled_.wait_for(lock, std::chrono::milliseconds(10));
    }
    return true;
  }

 private:
  void Serve() {
    std::uint8_t buf[kMaxPacketSize + 1];
    sockaddr_in from{};
    while (!stop_) {
      if (!socket_.Wait(5000000)) continue;
      const UdpSocket::Received r = socket_.Receive(buf, sizeof(buf), &from);
      if (!r.datagram()) continue;
      Handle(buf, std::min(r.size, sizeof(buf)), from);
      handled_.notify_all();
    }
  }

  void Handle(const std::uint8_t* data, std::size_t n, const sockaddr_in& from) {
    Header h;
    if (DecodeHeader(data, n, &h) != DecodeError::kNone) return;
    bool echo = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (h.type == MessageType::kHello) {
        ++hellos_;
        if (h.session != session_) {
          session_ = h.session;
          sequence_ = 0;
          ++sessions_;
        }
        client_ = from;
        has_client_ = true;
        client_sequence_ = h.sequence;
        std::uint8_t out[kMaxPacketSize];
        const std::size_t m =
            Encode({kProtocolVersion, MessageType::kHelloReply, ++sequence_, h.sequence,
                    static_cast<std::uint64_t>(MonotonicNs()), session_},
                   info_, out);
        socket_.SendTo(client_, out, m);
        return;
      }
      if (h.session != session_) return;
      client_sequence_ = h.sequence;
      switch (h.type) {
        case MessageType::kEnable:
          ++enables_;
          enabled_ = true;
          echo = true;  // the state that tells the client the motors are on
          break;
        case MessageType::kDisable:
          ++disables_;
          enabled_ = false;
          break;
        case MessageType::kCommand: {
          Command c;
          if (Decode(data, n, &c) != DecodeError::kNone) return;
          currents_.push_back(c.current);
          for (double i : c.current) max_abs_current_ = std::max(max_abs_current_, std::abs(i));
          ++commands_;
          echo = echo_;
          break;
        }
        default:
          break;
      }
    }
    if (echo) SendState();
  }

  UdpSocket socket_{"127.0.0.1", 0};
  std::atomic<bool> stop_{false};
  std::atomic<bool> echo_{false};
  std::atomic<std::int64_t> stamp_shift_ns_{0};
  mutable std::mutex mutex_;
  RobotInfo info_;
  std::uint64_t session_ = 0;
  bool has_client_ = false;
  sockaddr_in client_{};
  std::uint32_t sequence_ = 0;
  std::uint32_t client_sequence_ = 0;
  double max_abs_current_ = 0.0;
  std::vector<std::array<double, 4>> currents_;
  std::atomic<bool> enabled_{false};
  std::atomic<int> hellos_{0}, sessions_{0}, enables_{0}, disables_{0};
  std::atomic<std::uint64_t> commands_{0};
  std::mutex wait_mutex_;
  std::condition_variable handled_;
  std::thread thread_;
};

}  // namespace ramone::robot::testing
