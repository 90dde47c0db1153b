#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <deque>
#include <mutex>
#include <random>
#include <string>

#include "control/sim_robot.h"
#include "sim/model_params.h"
#include "sim/simulation.h"
#include "worker/robot/protocol.h"
#include "worker/robot/udp_socket.h"

namespace ramone::robot {

// The robot's side of docs/robot-protocol.md, played by the ODE model: what
// ramone-robot-emulator runs.
struct EmulatorConfig {
  std::string host = "127.0.0.1";
  std::uint16_t port = 0;            // 0: any free port (see Emulator::port)
  double time_scale = 1.0;           // robot seconds per wall second (> 1: faster than real time)
  int steps_per_period = 2;          // physics steps per control period (2 x 0.5 ms = 1 ms)
  double bus_voltage = 48.0;         // V, nominal (control/drive_electrics.h)
  double command_timeout_s = 0.010;  // the robot's own watchdog: motors off without commands
                                     // (latched until a RESET)
  // Sensor noise, standard deviations of independent Gaussian noise per reading.
  double angle_noise = 0.0;     // rad: joint and motor encoders, planarizer pitch
  double rate_noise = 0.0;      // rad/s: their rates
  double position_noise = 0.0;  // m: planarizer travel and height
  double speed_noise = 0.0;     // m/s: their rates
  double current_noise = 0.0;   // A: motor currents and the bus current
  double voltage_noise = 0.0;   // V
  // The link.
  double latency_s = 0.0;  // robot time added before each state is sent
  double loss = 0.0;       // probability that any one packet (either way) is lost
  // All states lost while robot time since Enable is in [blackout_at_s, +blackout_for_s).
  double blackout_at_s = -1.0;
  double blackout_for_s = 0.0;
  int blackout_trials = 0;  // the blackout happens in the first this many trials (0: every one)
  std::uint64_t seed = 1;
  sim::ModelParams model;
};

// Throws std::invalid_argument naming the field (time_scale <= 0, steps < 1, voltage <= 0,
// a negative noise, latency or timeout, loss outside [0, 1), ...).
void Validate(const EmulatorConfig& config);

// Counters, for logs and tests.
struct EmulatorStats {
  std::uint64_t states_sent = 0;
  std::uint64_t states_lost = 0;       // by `loss` or the blackout
  std::uint64_t commands = 0;          // commands applied
  std::uint64_t packets_lost = 0;      // incoming packets dropped by `loss`
  std::uint64_t malformed = 0;         // incoming packets of the session that failed to decode
  std::uint64_t foreign = 0;           // packets from another address or of another session
  std::uint64_t empty = 0;             // zero-length datagrams (from anyone; otherwise ignored)
  std::uint64_t replayed = 0;          // session packets not newer than the last accepted
  std::uint64_t sessions = 0;          // sessions opened by a HELLO
  std::uint64_t hellos_refused = 0;    // HELLO while enabled (the current client keeps it)
  std::uint64_t enables_refused = 0;   // ENABLE while the watchdog is latched
  std::uint64_t commands_ignored = 0;  // COMMAND while disabled or latched
  std::uint64_t receive_errors = 0;
  std::uint64_t watchdog_trips = 0;
  std::uint64_t enables = 0;
  std::uint64_t disables = 0;
  std::uint64_t resets = 0;
  std::uint64_t periods = 0;  // control periods simulated while enabled
  // Robot time of the last period with non-zero motor torque since the last Enable, s.
  double last_torque_time_s = -1.0;
};

// The emulator: a real-time loop of control periods at absolute deadlines
// (clock_nanosleep, wall period = period / time_scale). Each period it reads the waiting
// datagrams (at most kMaxDatagramsPerPeriod) with the robot's rules of
// docs/robot-protocol.md: a HELLO opens a session (its id and sender) and is answered with
// RobotInfo, unless the motors are on (enabled, watchdog not tripped: then it is refused and
// the current client keeps the stream); ENABLE, DISABLE, RESET and COMMAND count only from the
// session's sender, with its id and a sequence newer than the last accepted (SessionFilter);
// anything else is counted and dropped, empty datagrams included. Then, while enabled, it holds the
// latest command's currents as torques u = k_t I for steps_per_period physics steps and sends a
// State: the model's readings (control::SimRobot) with noise, currents of the torques applied after
// the motor limits, the bus current of the model's electrical power. Its own watchdog: once no
// command arrived for command_timeout_s the motors are off and kFlagWatchdog is set, latched
// (commands and ENABLE are refused) until a RESET. While disabled, and after ENABLE until the
// first command arrives, the model is frozen (the robot on its stand; a trial placed in
// motion does not coast unpowered); states are still sent to the session's client.
class Emulator {
 public:
  explicit Emulator(const EmulatorConfig& config);

  // Datagrams read per period at most: a flood delays the next packets, never the period.
  static constexpr int kMaxDatagramsPerPeriod = 1024;

  std::uint16_t port() const { return socket_.port(); }
  double period() const { return robot_.period(); }

  // Runs until *stop is set (checked every period).
  void Run(const std::atomic<bool>& stop);
  // One period without sleeping (Run's body); `wall_ns` is the current monotonic time.
  void Tick(std::int64_t wall_ns);

  EmulatorStats stats() const;  // thread-safe snapshot

 private:
  void Handle(const std::uint8_t* data, std::size_t n, const sockaddr_in& from,
              std::int64_t wall_ns);
  void Hello(const Header& h, const sockaddr_in& from, std::int64_t wall_ns);
  void TripWatchdog();
  void Count(std::uint64_t EmulatorStats::*counter, const char* what);
  void SendState(std::int64_t wall_ns);
  void Flush(std::int64_t wall_ns);
  void MotorsOff();  // disabled, the command cleared, counted; nothing when already off
  std::int64_t RobotToWallNs(double robot_s) const;
  double Noise(double sd);
  bool Lost();  // one packet lost to `loss`

  EmulatorConfig config_;
  sim::Simulation sim_;
  control::SimRobot robot_;
  UdpSocket socket_;
  std::mt19937_64 rng_;
  SessionFilter session_;  // the client's packets
  sockaddr_in client_{};
  bool enabled_ = false;
  bool moving_ = false;  // the model runs from the first command after ENABLE
  std::uint32_t sequence_ = 0;
  std::uint32_t ack_ = 0;
  control::Commands command_;
  std::int64_t periods_since_command_ = 1 << 30;
  std::uint32_t fault_flags_ = 0;
  struct Pending {
    std::int64_t due_ns;
    std::size_t size;
    std::array<std::uint8_t, kMaxPacketSize> bytes;
  };
  std::deque<Pending> queue_;
  EmulatorStats stats_;
  mutable std::mutex stats_mutex_;
};

}  // namespace ramone::robot
