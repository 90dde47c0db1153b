#include "control/run_directory.h"

#include <google/protobuf/util/json_util.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "proto/job.pb.h"
#include "proto/results.pb.h"
#include "proto/textproto.h"

namespace ramone::control {
namespace {

namespace fs = std::filesystem;

std::string Read(const fs::path& path) {
  std::string text;
  if (fs::is_directory(path) || !wire::ReadTextFile(path.string(), &text)) {
    throw std::invalid_argument("--run: cannot read " + path.string());
  }
  return text;
}

// A speed as a person writes it (%g).
std::string Speed(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

}  // namespace

RunInputs LoadRunInputs(const fs::path& dir, double speed) {
  if (!fs::is_directory(dir))
    throw std::invalid_argument("--run: " + dir.string() + " is not a directory");
  const fs::path config_path = dir / "config.textproto";
  const fs::path results_path = dir / "results.json";

  // The resolved config: episode, model and gait library as every task of the run carried them.
  pb::JobConfig job;
  if (const std::string error = wire::ParseTextproto(Read(config_path), &job); !error.empty()) {
    throw std::invalid_argument("--run: " + config_path.string() + ": " + error);
  }
  if (job.objective() != pb::OBJECTIVE_EPISODE) {
    throw std::invalid_argument("--run: " + config_path.string() + " is a " +
                                pb::Objective_Name(job.objective()) +
                                " job; only episode jobs have gains to run");
  }
  RunInputs out;
  out.episode = job.episode();
  out.model = job.model();
  out.gait_library = job.gait_library();
  out.gait_library_file = job.gait_library_file();
  out.codesign = job.has_codesign();
  out.seed = job.seed();
  if (job.has_robustness()) out.robustness = job.robustness();

  // The finished speeds and their best gains.
  pb::ResultsFile results;
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = true;  // a newer run's fields
  if (const auto status =
          google::protobuf::util::JsonStringToMessage(Read(results_path), &results, options);
      !status.ok()) {
    throw std::invalid_argument("--run: " + results_path.string() + ": " + status.ToString());
  }
  const pb::SpeedResults* at = nullptr;
  for (const pb::SpeedResults& s : results.speeds()) {
    out.speeds.push_back(s.speed());
    if (std::abs(s.speed() - speed) <= 1e-9) at = &s;
  }
  std::sort(out.speeds.begin(), out.speeds.end());
  if (at == nullptr) {
    std::string listed;
    for (double v : out.speeds) listed += (listed.empty() ? "" : ", ") + Speed(v);
    throw std::invalid_argument("--run: " + results_path.string() + " has no finished speed " +
                                Speed(speed) +
                                " m/s (it has: " + (listed.empty() ? "none" : listed) + ")");
  }
  out.speed = at->speed();
  const auto& fields = at->gains().struct_value().fields();
  std::vector<double> values;
  for (const GainField& f : kGainFields) {
    const auto it = fields.find(std::string(f.name));
    if (it == fields.end() || !it->second.has_number_value()) {
      throw std::invalid_argument("--run: " + results_path.string() + ": speed " + Speed(speed) +
                                  " has no gain " + std::string(f.name));
    }
    values.push_back(it->second.number_value());
  }
  out.gains = GainsFromValues(values);
  try {
    ValidateGains(out.gains);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("--run: " + results_path.string() + ": the gains at " +
                                Speed(speed) + " m/s: " + e.what());
  }
  return out;
}

}  // namespace ramone::control
