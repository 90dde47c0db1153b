#include "coordinator/final_selection.h"

#include <algorithm>
#include <stdexcept>

#include "control/scenario.h"

namespace ramone::coordinator {
namespace {

bool SameX(const pb::BestPoint& p, const pb::StageResult& stage) {
  return std::equal(p.x().begin(), p.x().end(), stage.best_x().begin(), stage.best_x().end());
}

}  // namespace

bool SelectionOn(const pb::RobustnessConfig& resolved) {
  return resolved.selection_scenarios() > 0;
}

void RecordBestPoint(int keep, pb::StageResult* stage) {
  if (keep < 1) throw std::invalid_argument("RecordBestPoint: keep must be >= 1");
  auto* points = stage->mutable_best_points();
  // The incumbent measured again: its record follows it.
  if (!points->empty() && SameX(points->Get(points->size() - 1), *stage)) {
    pb::BestPoint& last = *points->Mutable(points->size() - 1);
    *last.mutable_best() = stage->best();
    *last.mutable_training() = stage->best_training();
    last.set_scenario_set(stage->best_scenario_set());
    return;
  }
  // A point best again (a restart's start): only its latest record stays.
  for (int i = points->size() - 1; i >= 0; --i) {
    if (SameX(points->Get(i), *stage)) points->DeleteSubrange(i, 1);
  }
  // One record per generation: a later candidate of the same generation that beat the one
  // before it on the same set replaces that one's record.
  const bool same_generation =
      !points->empty() && stage->best_generation() >= 0 &&
      points->Get(points->size() - 1).generation() == stage->best_generation();
  pb::BestPoint& p = same_generation ? *points->Mutable(points->size() - 1) : *points->Add();
  *p.mutable_x() = stage->best_x();
  p.set_generation(stage->best_generation());
  *p.mutable_best() = stage->best();
  *p.mutable_training() = stage->best_training();
  p.set_scenario_set(stage->best_scenario_set());
  if (points->size() > keep) points->DeleteSubrange(0, points->size() - keep);
}

std::size_t PickSelection(const std::vector<pb::ScenarioSummary>& summaries) {
  if (summaries.empty()) throw std::invalid_argument("PickSelection: no points");
  std::size_t pick = 0;
  // A later point wins unless the earlier pick is strictly better.
  for (std::size_t i = 1; i < summaries.size(); ++i) {
    if (!control::BetterSummary(summaries[pick], summaries[i])) pick = i;
  }
  return pick;
}

void TakeSelection(const std::vector<pb::ScenarioSummary>& summaries, int scenarios,
                   pb::StageResult* stage) {
  if (summaries.size() != static_cast<std::size_t>(stage->best_points_size())) {
    throw std::invalid_argument("TakeSelection: one summary per recorded best point needed");
  }
  const std::size_t pick = PickSelection(summaries);
  for (std::size_t i = 0; i < summaries.size(); ++i) {
    *stage->mutable_best_points(static_cast<int>(i))->mutable_selection() = summaries[i];
  }
  const pb::BestPoint& p = stage->best_points(static_cast<int>(pick));
  pb::Selection* s = stage->mutable_selection();
  s->set_scenarios(scenarios);
  s->set_pick(static_cast<int>(pick));
  s->set_generation(p.generation());
  *stage->mutable_best_x() = p.x();
  stage->set_best_generation(p.generation());
  *stage->mutable_best() = p.best();
  *stage->mutable_best_training() = p.training();
  stage->set_best_scenario_set(p.scenario_set());
}

}  // namespace ramone::coordinator
