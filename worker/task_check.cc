#include "worker/task_check.h"

#include <span>
#include <stdexcept>
#include <string>

#include "control/codesign.h"
#include "control/gait_design.h"
#include "proto/field_ranges.h"

namespace ramone::worker {

CheckedTask CheckTask(const pb::Task& task, const TaskKinds& kinds) {
  // The objective.
  const bool design = task.objective() == pb::OBJECTIVE_GAIT_DESIGN;
  if (task.objective() != pb::OBJECTIVE_EPISODE && !(design && kinds.gait_design)) {
    throw std::invalid_argument("task.objective " + pb::Objective_Name(task.objective()) +
                                " is not OBJECTIVE_EPISODE" +
                                (kinds.gait_design ? " or OBJECTIVE_GAIT_DESIGN" : ""));
  }
  // Every number against the one range table, and the cross-field rules (the control period a
  // whole number of the episode's time step, the model's joint ranges).
  wire::CheckTask(task);
  const bool codesign = task.has_codesign();
  if (codesign && !kinds.codesign) {
    throw std::invalid_argument("task.codesign is set: this backend does not co-design");
  }
  if (codesign && design) {
    throw std::invalid_argument("task.codesign: a gait design task does not co-design");
  }
  // The point's shape for its objective, and the gains it starts with.
  CheckedTask checked;
  if (design) {
    if (task.x_size() != control::kDesignDim) {
      throw std::invalid_argument("task.x must hold the " + std::to_string(control::kDesignDim) +
                                  " gait design parameters");
    }
  } else {
    if (codesign) {
      const std::size_t k = control::CodesignFields(task.codesign()).size();
      if (task.x_size() != static_cast<int>(control::kGainCount + k)) {
        throw std::invalid_argument("task.x must hold the four gains and " + std::to_string(k) +
                                    " design scales");
      }
    } else if (task.x_size() != control::kGainCount) {
      throw std::invalid_argument("task.x must hold the four gains");
    }
    checked.gains =
        control::GainsFromValues(std::span<const double>(task.x().data(), control::kGainCount));
    control::ValidateGains(checked.gains);
    checked.design_gains = checked.gains;
  }
  if (task.design_gains_size() > 0) {
    if (!codesign) throw std::invalid_argument("task.design_gains is set without task.codesign");
    if (task.design_gains_size() != control::kGainCount) {
      throw std::invalid_argument("task.design_gains must hold the four gains");
    }
    checked.design_gains = control::GainsFromValues(
        std::span<const double>(task.design_gains().data(), control::kGainCount));
    try {
      control::ValidateGains(checked.design_gains);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("task.design_gains: ") + e.what());
    }
  }
  checked.episode = control::FromTaskProto(task.episode());
  return checked;
}

}  // namespace ramone::worker
