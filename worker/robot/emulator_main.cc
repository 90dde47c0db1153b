// ramone-robot-emulator: the robot's side of docs/robot-protocol.md, played by the ODE model
// in real time (or faster, --time-scale), with settable sensor noise, latency and loss.
//
//   ramone-robot-emulator --port P [--host 127.0.0.1] [--time-scale S] [--angle-noise RAD]
//       [--rate-noise RAD_S] [--position-noise M] [--speed-noise M_S] [--current-noise A]
//       [--voltage-noise V] [--latency S] [--loss P] [--blackout-at S --blackout-for S]
//       [--model FILE] [--seed N]
//
// Prints "listening on HOST:PORT" on stdout once ready (port 0 picks a free one). Ends
// cleanly on SIGINT/SIGTERM and prints its counters. Exit codes: 0 clean, 1 runtime
// failure, 2 bad command line.
#include <signal.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>

#include "proto/field_ranges.h"
#include "sim/model_params.h"
#include "worker/robot/emulator.h"

namespace {

std::atomic<bool> g_stop{false};

void OnSignal(int) { g_stop.store(true); }

}  // namespace

int main(int argc, char** argv) {
  spdlog::set_default_logger(spdlog::stderr_color_st("ramone-robot-emulator"));
  CLI::App app{"ramone-robot-emulator: RAMone's side of the UDP robot protocol, on the ODE model"};
  ramone::robot::EmulatorConfig c;
  int port = -1;
  std::string model_path;
  app.add_option("--port", port, "UDP port to listen on (0: any free port)")
      ->required()
      ->check(CLI::Range(0, 65535));
  app.add_option("--host", c.host, "address to bind, default 127.0.0.1");
  app.add_option("--time-scale", c.time_scale, "robot seconds per wall second, default 1");
  app.add_option("--angle-noise", c.angle_noise, "encoder noise sd, rad");
  app.add_option("--rate-noise", c.rate_noise, "encoder rate noise sd, rad/s");
  app.add_option("--position-noise", c.position_noise, "planarizer position noise sd, m");
  app.add_option("--speed-noise", c.speed_noise, "planarizer speed noise sd, m/s");
  app.add_option("--current-noise", c.current_noise, "current noise sd, A");
  app.add_option("--voltage-noise", c.voltage_noise, "bus voltage noise sd, V");
  app.add_option("--latency", c.latency_s, "added latency of the states, s (robot time)");
  app.add_option("--loss", c.loss, "probability of losing any packet, [0, 1)");
  app.add_option("--blackout-at", c.blackout_at_s,
                 "robot time after Enable when all states "
                 "are lost, s");
  app.add_option("--blackout-for", c.blackout_for_s, "length of that blackout, s");
  app.add_option("--blackout-trials", c.blackout_trials,
                 "the blackout happens in the first N trials only (0: every trial)");
  app.add_option("--command-timeout", c.command_timeout_s,
                 "the robot's own watchdog: motors off after this long without a command, s "
                 "(latched until a RESET)");
  app.add_option("--bus-voltage", c.bus_voltage, "bus voltage, V, default 48");
  app.add_option("--model", model_path, "pb.ModelParams textproto (default: the built-in model)");
  app.add_option("--seed", c.seed, "noise and loss seed, default 1");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "ramone-robot-emulator: %s\n", e.what());
    return 2;
  }
  c.port = static_cast<std::uint16_t>(port);
  try {
    if (!model_path.empty()) c.model = ramone::sim::LoadModelParams(model_path);
    // The robot's 1 ms control period in whole physics steps of the model's time step.
    ramone::wire::CheckControlPeriod(0.001, c.model.time_step,
                                     "--model: the robot's control period 0.001 s");
    c.steps_per_period = static_cast<int>(std::lround(0.001 / c.model.time_step));
    ramone::robot::Validate(c);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ramone-robot-emulator: %s\n", e.what());
    return 2;
  }

  try {
    ramone::robot::Emulator emulator(c);
    signal(SIGINT, OnSignal);
    signal(SIGTERM, OnSignal);
    std::printf("listening on %s:%u\n", c.host.c_str(), emulator.port());
    std::fflush(stdout);
    spdlog::info(
        "period {:.4f} s, time scale {}, noise angle {} rate {} current {}, latency "
        "{} s, loss {}",
        emulator.period(), c.time_scale, c.angle_noise, c.rate_noise, c.current_noise, c.latency_s,
        c.loss);
    emulator.Run(g_stop);
    const ramone::robot::EmulatorStats s = emulator.stats();
    spdlog::info(
        "stopped: {} states sent, {} lost, {} commands, {} packets lost, {} malformed, "
        "{} watchdog trips, {} enables, {} resets; {} sessions, {} foreign, {} replayed, "
        "{} empty, {} HELLOs refused, {} ENABLEs refused, {} commands ignored",
        s.states_sent, s.states_lost, s.commands, s.packets_lost, s.malformed, s.watchdog_trips,
        s.enables, s.resets, s.sessions, s.foreign, s.replayed, s.empty, s.hellos_refused,
        s.enables_refused, s.commands_ignored);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
  return 0;
}
