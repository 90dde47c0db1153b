// ramone-drop: drops RAMone from a few cm with its motors holding a standing pose (or with no
// motor torque: --collapse) and writes the trace as CSV.
#include <google/protobuf/text_format.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>

#include "sim/model_params.h"
#include "sim/simulation.h"
#include "sim/standing.h"
#include "sim/trace_writer.h"

int main(int argc, char** argv) {
  using namespace ramone::sim;
  CLI::App app{"Drop-and-stand of the simulated RAMone; writes a CSV trace."};
  std::string params_path;
  std::string out_dir = "runs/drop";
  DropConfig config;
  bool collapse = false;
  app.add_option("--params", params_path, "pb.ModelParams textproto overriding the defaults")
      ->check(CLI::ExistingFile);
  app.add_option("--out", out_dir, "output directory (trace.csv, model_params.textproto)");
  app.add_option("--height", config.drop_height, "drop height above ground contact, m")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--duration", config.duration, "simulated time, s")->check(CLI::Range(0.5, 60.0));
  app.add_option("--spread", config.foot_spread, "fore-aft distance between the feet, m")
      ->check(CLI::Range(0.0, 0.8));
  app.add_option("--knee", config.knee, "knee angle of the standing pose, rad (negative)")
      ->check(CLI::Range(-2.3, -0.05));
  app.add_option("--kp", config.gains.kp, "motor position gain, N m/rad")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--kd", config.gains.kd, "motor rate gain, N m s/rad")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--collapse", collapse, "no motor torque: the robot collapses");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (collapse) config.gains = HoldGains{0.0, 0.0};

  ModelParams params;
  try {
    if (!params_path.empty()) params = LoadModelParams(params_path);
    Validate(params);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 2;
  }

  try {
    std::filesystem::create_directories(out_dir);
    // The resolved parameters next to the trace.
    std::string text;
    google::protobuf::TextFormat::PrintToString(ToProto(params), &text);
    std::ofstream(out_dir + "/model_params.textproto") << text;

    Simulation sim(params);
    TraceWriter trace(out_dir + "/trace.csv");
    const DropResult r = RunDrop(&sim, config, &trace);
    trace.Close();
    const RobotState& s = r.final_state;
    spdlog::info("simulated {:.3f} s, energy {:.3f} J", r.time, sim.energy());
    spdlog::info("final hip x {:.4f} m, y {:.4f} m, pitch {:.4f} rad; both feet down: {}", s.q.x,
                 s.q.y, s.q.pitch, r.both_feet_down);
    spdlog::info("last 0.5 s: max penetration {:.2f} mm, max body speed {:.4f} m/s",
                 1e3 * r.max_penetration_end, r.max_speed_end);
    if (r.fell) {
      spdlog::info("fell: {} touched the ground at {:.3f} s", BodyName(r.fall_body), r.fall_time);
    } else {
      spdlog::info("no illegal contact");
    }
    if (r.non_finite) spdlog::warn("state became non-finite");
    std::printf("%s/trace.csv\n", out_dir.c_str());
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
  return 0;
}
