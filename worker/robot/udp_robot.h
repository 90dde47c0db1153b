#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>

#include "control/drive_electrics.h"
#include "control/robot_interface.h"
#include "sim/model_params.h"
#include "worker/robot/protocol.h"
#include "worker/robot/udp_socket.h"

namespace ramone::robot {

struct UdpRobotConfig {
  Endpoint robot;                  // the robot's (or emulator's) address
  double watchdog_s = 0.010;       // robot time without a fresh state before Read times out
  double connect_timeout_s = 2.0;  // wall time a handshake and Enable wait for an answer
  sim::ModelParams model;          // forward kinematics, and the ranges the robot must be in
  double period_s = 0.001;         // the control period the robot must report (RAMone: 1 ms)
  // The worker was told (its --emulator flag) that it talks to an emulator. Only then, and
  // only when the robot also claims to be one, may HELLO_REPLY carry a time scale other than
  // 1 (within (0, 100]); a robot's is exactly 1.
  bool emulator_allowed = false;
  // HELLO_REPLY's torque constants must lie within [k / tol, k * tol] of the model's nominal
  // k = control::TorqueConstant(actuator, nominal_bus_voltage).
  double torque_constant_tolerance = 1.25;
  double nominal_bus_voltage = control::kNominalBusVoltage;
  // The largest current Write ever sends, A per actuator; unset: DefaultMaxCurrents(model).
  std::optional<std::array<double, 4>> max_current;
  int max_drain = 1024;  // datagrams one Read takes at most (a flood cannot hold it forever)
};

// The model's nominal torque constants, N m/A (control/drive_electrics.h).
std::array<double, 4> NominalTorqueConstants(const sim::ModelParams& model, double bus_voltage);
// The command current limit: factor * torque_limit / nominal k_t per actuator, A. With the
// default factor 1.25 (the supervisor's current_factor) and tolerance 1.25 the supervisor's
// torque clip (at torque_limit, converted with an accepted k_t >= k / 1.25) never reaches
// it; it bounds what goes to the motors whatever the torque constant in use says.
std::array<double, 4> DefaultMaxCurrents(const sim::ModelParams& model, double bus_voltage,
                                         double factor = 1.25);

// The whole HELLO_REPLY against the configuration: flags known (kKnownInfoFlags), 4
// actuators, the period equal to config.period_s (to 1 ns), the time scale exactly 1 (or
// within (0, 100] when config.emulator_allowed and the robot claims kFlagEmulator), every
// torque constant within the tolerance of the nominal. nullptr when it passes, else the
// reason (static text).
const char* CheckRobotInfo(const RobotInfo& info, const UdpRobotConfig& config);

// Link counters, for logs, traces and tests.
struct LinkStats {
  std::uint64_t states = 0;     // valid states taken
  std::uint64_t stale = 0;      // packets not newer than one taken, or late from our last session
  std::uint64_t malformed = 0;  // packets of the robot that failed to decode
  std::uint64_t missed = 0;     // sequence gaps: packets the robot sent that never arrived
  std::uint64_t repeated_reads = 0;  // Reads that found no newer state (the last one reused)
  std::uint64_t commands = 0;
  std::uint64_t foreign = 0;            // datagrams from another address or of another session
  std::uint64_t empty = 0;              // zero-length datagrams (from anyone)
  std::uint64_t bad_stamps = 0;         // states stamped ahead of the clock, or before the newest
  std::uint64_t protocol_errors = 0;    // a HELLO_REPLY after the handshake
  std::uint64_t duplicate_replies = 0;  // an identical answer to a repeated HELLO
  std::uint64_t clipped = 0;            // current commands clipped to max_current
  std::uint64_t drain_limits = 0;       // Reads that stopped at max_drain with more waiting
  std::uint64_t receive_errors = 0;     // recvfrom failures
  std::uint64_t sessions = 0;           // handshakes completed
};

// The robot interface over docs/robot-protocol.md (version 2): the client side.
//   Init     binds a local UDP socket (127.0.0.1 for a loopback robot, else any address) and
//            does the handshake: HELLO with a fresh random session id until a HELLO_REPLY of
//            that session arrives (connect_timeout_s), decoded into a temporary, checked
//            whole (CheckRobotInfo) and only then committed. The clock offset between the
//            robot's time stamps and the local monotonic clock is fixed there.
//   RequestReset / Enable   after a trial, whichever comes first opens a new session: the
//            same handshake, whose answer must equal the committed info field for field (so
//            the reset, the ENABLE and the trial share one session). Enable then sends ENABLE
//            until a state with kFlagEnabled arrives.
//   Read     takes every waiting datagram (at most max_drain), the sender and session checked
//            first (SessionFilter), keeps the newest valid state and returns it converted:
//            foot centres by forward kinematics of the measured pose, electrical_power =
//            bus_voltage * bus_current. kTimeout when that state is older than watchdog_s of
//            robot time by its arrival or by its own time stamp (each wall age * time_scale;
//            the stamp mapped through the clock offset); kFault when the robot reports an
//            e-stop, a drive fault or its own watchdog, or is no longer enabled; kLink after a
//            HELLO_REPLY outside a handshake (a protocol error, kept until the next Enable).
//   Write    sends the commands as currents I = u / k_t (k_t from RobotInfo), each clipped
//            to max_current (counted); a non-finite command is refused.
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
  // The robot claims to be an emulator (HELLO_REPLY's kFlagEmulator). Its word only: the
  // backend decides what to believe.
  bool is_emulator() const { return (info_.flags & kFlagEmulator) != 0; }
  const LinkStats& stats() const { return stats_; }
  const std::array<double, 4>& max_current() const { return max_current_; }
  std::uint64_t session() const { return filter_.id(); }
  // Local monotonic time minus the robot's time stamp, ns, as fixed at the handshake (and
  // only ever lowered since, by a state that travelled faster than the handshake's answer).
  std::int64_t clock_offset_ns() const { return offset_ns_; }
  // Wall time since the newest state arrived, s (1e9 before any).
  double newest_state_age_wall_s() const;
  // Wall time since the newest state was measured, by its time stamp, s (1e9 before any).
  double newest_state_stamp_age_wall_s() const;
  // Age of the newest state (robot time) when Read last timed out, s (-1: never).
  double last_timeout_age_s() const { return timeout_age_s_; }
  // Robot-time age of the state the last successful Read returned, and the largest since
  // Enable, s (the larger of its arrival and time-stamp ages; -1: none yet).
  double last_read_age_s() const { return last_read_age_s_; }
  double max_read_age_s() const { return max_read_age_s_; }

 private:
  enum class Phase : std::uint8_t { kHandshake, kConnected, kStreaming };
  void Drain();
  void Take(const std::uint8_t* data, std::size_t n, const PeerAddress& from, std::int64_t now);
  bool Handshake(RobotInfo* reply);
  control::Status RenewSession();
  bool WaitFor(std::uint32_t flag_mask, bool set, double timeout_s);
  bool Send(MessageType type);
  Header NextHeader(MessageType type);
  double AgeRobotS(std::int64_t now) const;

  UdpRobotConfig config_;
  std::array<double, 4> max_current_{};
  std::unique_ptr<UdpSocket> socket_;
  sockaddr_in peer_{};
  SessionFilter filter_;
  std::uint64_t retired_session_ = 0;  // the session before this one (its late packets are stale)
  Phase phase_ = Phase::kHandshake;
  RobotInfo info_;
  // The handshake's answer, until checked.
  bool have_reply_ = false;
  RobotInfo reply_;
  std::int64_t reply_offset_ns_ = 0;
  std::int64_t hello_sent_ns_ = 0;
  // How far a state's stamp may lead the local clock through the offset: the handshake's
  // round trip, at least 1 ms.
  std::int64_t stamp_tolerance_ns_ = 0;
  bool initialised_ = false;
  bool enabled_ = false;
  bool used_ = false;  // the session has been enabled: the next trial opens a new one
  bool protocol_error_ = false;
  double period_ = 0.001;
  std::uint32_t sequence_ = 0;
  std::uint32_t ack_ = 0;
  std::int64_t offset_ns_ = 0;
  State newest_;
  std::uint32_t newest_sequence_ = 0;
  std::int64_t newest_wall_ns_ = 0;    // arrival, local monotonic
  std::uint64_t newest_stamp_ns_ = 0;  // the robot's time stamp
  std::uint32_t last_read_sequence_ = 0;
  LinkStats stats_;
  double timeout_age_s_ = -1.0;
  double last_read_age_s_ = -1.0;
  double max_read_age_s_ = -1.0;
};

}  // namespace ramone::robot
