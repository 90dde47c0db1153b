// ramone-gait-library: writes the gait library a finished gait design run stands for
// (coordinator/gait_library_writer.h), e.g. control/gaits/gaits.textproto.
//
//   ramone-gait-library --run DIR --out FILE [--keep LIBRARY]
//
// DIR is a run of a gait design job (deploy/jobs/gait-design.textproto); --keep's gaits stay at
// the speeds the run did not finish. Exit codes: 0 written, 2 bad command line, run or library
// (the message says which), 1 failure.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>

#include "control/gait_library.h"
#include "coordinator/checkpoint_store.h"
#include "coordinator/durable_file.h"
#include "coordinator/gait_library_writer.h"
#include "coordinator/job_config.h"

int main(int argc, char** argv) {
  spdlog::set_default_logger(spdlog::stderr_color_st("ramone-gait-library"));
  CLI::App app{"Writes the gait library of a finished gait design run."};
  std::string run_dir, out_path, keep_path;
  app.add_option("--run", run_dir, "the gait design run's directory")->required();
  app.add_option("--out", out_path, "gait library textproto to write")->required();
  app.add_option("--keep", keep_path,
                 "a gait library whose gaits stay at the speeds the run did not finish");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "ramone-gait-library: %s\n", e.what());
    return 2;
  }
  namespace pb = ramone::pb;
  pb::SweepCheckpoint run;
  std::optional<pb::GaitLibrary> keep;
  try {
    run = ramone::coordinator::LoadCheckpoint(run_dir);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ramone-gait-library: --run: %s\n", e.what());
    return 2;
  }
  try {
    if (!keep_path.empty()) keep = ramone::control::LoadGaitLibrary(keep_path).proto();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ramone-gait-library: --keep: %s\n", e.what());
    return 2;
  }
  try {
    const pb::GaitLibrary lib = ramone::coordinator::LibraryFromRun(
        run, keep ? &*keep : nullptr, ramone::control::DefaultGaitLibrary());
    ramone::coordinator::WriteFileDurably(out_path, ramone::coordinator::GaitLibraryText(lib));
    spdlog::info("wrote {} gaits to {} (content hash {})", lib.gaits_size(), out_path,
                 ramone::control::GaitLibraryHash(lib));
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "ramone-gait-library: --run: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ramone-gait-library: %s\n", e.what());
    return 1;
  }
  return 0;
}
