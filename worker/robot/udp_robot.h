#pragma once

#include <array>
#include <cstdint>

#include "control/robot_interface.h"
#include "worker/robot/protocol.h"
#include "worker/robot/udp_socket.h"
#include "sim/model_params.h"

namespace ramone::robot {

struct UdpRobotConfig {
  Endpoint robot;                  // the robot's (or emulator's) address
  double watchdog_s = 0.010;       // robot time without a fresh state before Read times out
  double connect_timeout_s = 2.0;  // wall time Init and Enable wait for an answer
  sim::ModelParams model;          // for the forward kinematics of the foot centres
};

// Link counters, for logs, traces and tests.
struct LinkStats {
  std::uint64_t states = 0;          // valid states received
  std::uint64_t stale = 0;           // states older than one already received (reordered)
  std::uint64_t malformed = 0;       // packets that failed to decode (counted and logged)
  std::uint64_t missed = 0;          // sequence gaps: states the robot sent that never arrived
  std::uint64_t repeated_reads = 0;  // Reads that found no newer state (the last one reused)
  std::uint64_t commands = 0;
};

// The robot interface over docs/robot-protocol.md: the client side.
//   Init     binds a local UDP socket (127.0.0.1 for a loopback robot, else any address),
//            sends HELLO until RobotInfo arrives (connect_timeout_s), checks the protocol
//            version (a packet of another version is malformed) and four actuators.
//   Enable   sends ENABLE until a state with kFlagEnabled arrives.
//   Read     takes every waiting packet, keeps the newest valid state (by sequence) and
//            returns it converted: foot centres by forward kinematics of the measured pose,
//            electrical_power = bus_voltage * bus_current. kTimeout when the newest state
//            arrived more than watchdog_s (robot time: wall time * time_scale) ago; kFault
//            when the robot reports an e-stop, a drive fault or its own watchdog, or reports
//            that it is no longer enabled.
//   Write    sends the commands as currents I = u / k_t (k_t from RobotInfo).
//   Disable  sends DISABLE (three times: UDP may lose one).
// Not real-time by itself: pacing is robot/paced_robot.h's.
class UdpRobot : public control::RobotInterface {
 public:
  explicit UdpRobot(const UdpRobotConfig& config);

  control::Status Init() override;
  control::Status Enable() override;
  control::Status Read(control::Sensors* sensors) override;
  control::Status Write(const control::Commands& commands) override;
  control::Status Disable() override;
  double period() const override { return period_; }
  bool free_running() const override { return true; }

  // Asks the robot to take a start pose (motors must be off); on a robot the operator does
  // it, an emulator places its model. kState is answered by an emulator only.
  control::Status RequestReset(const Reset& reset);

  const RobotInfo& info() const { return info_; }
  bool is_emulator() const { return (info_.flags & kFlagEmulator) != 0; }
  const LinkStats& stats() const { return stats_; }
  // Wall time since the newest state arrived, s (for the watchdog and traces).
  double newest_state_age_wall_s() const;
  // Age of the newest state (robot time) when Read last timed out, s (-1: never).
  double last_timeout_age_s() const { return timeout_age_s_; }

 private:
  void Drain();
  bool WaitFor(std::uint32_t flag_mask, bool set, double timeout_s);
  void Send(MessageType type);

  UdpRobotConfig config_;
  std::unique_ptr<UdpSocket> socket_;
  sockaddr_in peer_{};
  RobotInfo info_;
  bool have_info_ = false;
  bool initialised_ = false;
  bool enabled_ = false;
  double period_ = 0.001;
  std::uint32_t sequence_ = 0;
  std::uint32_t ack_ = 0;
  State newest_;
  std::uint32_t newest_sequence_ = 0;
  std::int64_t newest_wall_ns_ = 0;
  std::uint32_t last_read_sequence_ = 0;
  LinkStats stats_;
  double timeout_age_s_ = -1.0;
};

}  // namespace ramone::robot
