#include "coordinator/gait_library_writer.h"

#include <google/protobuf/text_format.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <map>
#include <span>
#include <stdexcept>

#include "control/codesign.h"
#include "control/design_objective.h"
#include "control/episode_params.h"
#include "control/gains.h"
#include "control/gait_design.h"
#include "control/gait_library.h"
#include "coordinator/job_config.h"
#include "sim/model_params.h"
#include "sim/simulation.h"
#include "spdlog/fmt/fmt.h"

namespace ramone::coordinator {
namespace {

long SpeedKey(double v) { return std::lround(v * 1000.0); }

void SetFigures(pb::Gait* g, const pb::EpisodeResult& e) {
  g->set_design_cost(e.cost());
  g->set_design_cot(e.cot());
  g->set_design_mean_speed(e.mean_speed());
}

// A co-design run's library: the run's library with each finished speed's gait replaced by the
// gait of its best point (control::CodesignGait on the run's model), its gains recorded.
pb::GaitLibrary LibraryFromCodesignRun(const pb::SweepCheckpoint& run, const pb::GaitLibrary* keep,
                                       const control::GaitLibrary& built_in) {
  const pb::JobConfig& c = run.config();
  const control::GaitLibrary base =
      c.has_gait_library_file() ? control::LoadGaitLibrary(c.gait_library_file()) : built_in;
  if (c.has_gait_library() && c.gait_library() != base.content_hash()) {
    throw std::invalid_argument(
        "the run used gait library " + c.gait_library() + ", " +
        (c.has_gait_library_file() ? c.gait_library_file() : "this build's") + " is " +
        base.content_hash());
  }
  const sim::ModelParams model = sim::FromProto(c.model());
  const control::EpisodeParams params = control::ResolveEpisodeParams(c.episode());
  sim::Simulation sim(model);
  std::map<long, pb::Gait> gaits;
  for (const pb::Gait& g : (keep ? *keep : base.proto()).gaits()) gaits[SpeedKey(g.speed())] = g;
  std::int64_t evaluations = 0;
  const std::size_t k = control::CodesignFields(c.codesign()).size();
  for (const pb::StageResult& d : run.done()) {
    evaluations += d.evaluations();
    const double v = d.speed();
    if (d.best_x_size() != static_cast<int>(control::kGainCount + k)) {
      throw std::invalid_argument(fmt::format("{} m/s: the best point has {} values, not {}", v,
                                              d.best_x_size(), control::kGainCount + k));
    }
    const std::span<const double> x(d.best_x().data(), d.best_x().size());
    const control::Gains gains = control::GainsFromValues(x.first(control::kGainCount));
    const control::Gait& from = base.ForSpeed(v);
    const pb::GaitDesign design = control::ScaledDesign(
        from.proto.design(), c.codesign(), x.subspan(control::kGainCount), params.start_push);
    pb::Gait g = control::CodesignGait(&sim, design, gains, v, params);
    for (double value : x.first(control::kGainCount)) g.add_gains(value);
    // design_cost and design_cot are of the episode that found the orbit, from the design's
    // constructed state; the run's nominal episode starts on the orbit and scores differently.
    spdlog::info(
        "{:.2f} m/s: replaces the {:.2f} m/s gait; the episode that found its orbit (from the "
        "constructed state) cost {:.4f}, CoT {:.4f}",
        v, from.speed, g.design_cost(), g.design_cot());
    gaits[SpeedKey(v)] = g;
  }
  pb::GaitLibrary lib;
  for (const auto& [key, g] : gaits) *lib.add_gaits() = g;
  std::string names;
  for (const std::string& p : c.codesign().parameters()) names += (names.empty() ? "" : ", ") + p;
  lib.set_generated_by(fmt::format(
      "co-design job {} (codesign of {}), seed {}, {} candidate evaluations, {} of {} speeds, "
      "from gait library {}{}; written by ramone-gait-library",
      c.job_id(), names, c.seed(), evaluations, run.done_size(), c.speeds_size(),
      base.content_hash(),
      keep ? "; the other speeds' gaits kept from " + control::GaitLibraryHash(*keep) +
                 (keep->generated_by().empty() ? "" : " (" + keep->generated_by() + ")")
           : std::string()));
  return lib;
}

}  // namespace

pb::GaitLibrary LibraryFromRun(const pb::SweepCheckpoint& run, const pb::GaitLibrary* keep,
                               const control::GaitLibrary& built_in) {
  const pb::JobConfig& c = run.config();
  if (c.objective() == pb::OBJECTIVE_EPISODE && c.has_codesign()) {
    if (run.done_size() == 0) throw std::invalid_argument("the run has no finished speed");
    return LibraryFromCodesignRun(run, keep, built_in);
  }
  if (c.objective() != pb::OBJECTIVE_GAIT_DESIGN) {
    throw std::invalid_argument("the run's objective is " + pb::Objective_Name(c.objective()) +
                                ", not OBJECTIVE_GAIT_DESIGN");
  }
  if (run.done_size() == 0) throw std::invalid_argument("the run has no finished speed");
  if (c.has_gait_library() && c.gait_library() != built_in.content_hash()) {
    throw std::invalid_argument("the run used gait library " + c.gait_library() +
                                ", this build's is " + built_in.content_hash());
  }
  const sim::ModelParams model = sim::FromProto(c.model());
  const control::EpisodeParams params = control::ResolveEpisodeParams(c.episode());
  sim::Simulation sim(model);

  std::map<long, pb::Gait> gaits;
  if (keep) {
    for (const pb::Gait& g : keep->gaits()) gaits[SpeedKey(g.speed())] = g;
  }
  std::int64_t evaluations = 0;
  for (const pb::StageResult& d : run.done()) {
    evaluations += d.evaluations();
    const double v = d.speed();
    int stage = 0;
    while (stage < c.speeds_size() && c.speeds(stage) != v) ++stage;
    if (stage == c.speeds_size()) {
      throw std::invalid_argument(fmt::format("finished speed {} is not in the config", v));
    }
    const control::DesignScoring scoring =
        control::ScoringFromProto(StageFor(c, stage).gait_design);
    const pb::GaitDesign design =
        control::DesignFromUnit(std::span<const double>(d.best_x().data(), d.best_x().size()), v);
    pb::Gait best = control::DesignGait(model, design, v);
    const control::DesignScore designed =
        control::ScoreGait(&sim, control::GaitFromProto(best), v, params, control::Disturbance{},
                           scoring, true, &built_in);
    SetFigures(&best, designed.episode);
    if (designed.periodic) {
      pb::Gait periodic = best;
      *periodic.mutable_initial() =
          control::ToGaitInitialState(*designed.periodic, designed.periodic_leg);
      const control::DesignScore p =
          control::ScoreGait(&sim, control::GaitFromProto(periodic), v, params,
                             control::Disturbance{}, scoring, false, &built_in);
      spdlog::info("{:.2f} m/s: designed initial state score {:.4f}, periodic {:.4f} ({})", v,
                   designed.score, p.score, p.score <= designed.score ? "taken" : "not taken");
      if (p.score <= designed.score) {
        SetFigures(&periodic, p.episode);
        best = periodic;
      }
    }
    spdlog::info("{:.2f} m/s: cost {:.4f}, CoT {:.4f}, speed {:.4f} m/s", v, best.design_cost(),
                 best.design_cot(), best.design_mean_speed());
    gaits[SpeedKey(v)] = best;
  }
  pb::GaitLibrary lib;
  for (const auto& [key, g] : gaits) *lib.add_gaits() = g;
  lib.set_generated_by(fmt::format(
      "gait design job {} (OBJECTIVE_GAIT_DESIGN), seed {}, {} episodes, {} of {} speeds; "
      "written by ramone-gait-library",
      c.job_id(), c.seed(), evaluations, run.done_size(), c.speeds_size()));
  return lib;
}

std::string GaitLibraryText(const pb::GaitLibrary& library) {
  std::string text;
  google::protobuf::TextFormat::PrintToString(library, &text);
  return "# Written by ramone-gait-library from a gait design run; do not edit by hand.\n" + text;
}

}  // namespace ramone::coordinator
