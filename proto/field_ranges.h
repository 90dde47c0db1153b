#pragma once

#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>

#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "proto/model.pb.h"
#include "proto/task.pb.h"

namespace ramone::wire {

// The one range table of ramone-tune: every numeric field of the messages a user or a peer can
// hand the programs (pb::JobConfig and everything in it, the model pb::ModelParams, the episode
// pb::EpisodeConfig, the scenario pb::Scenario and the pb::Task that carries them) has one row
// in kFieldRanges (field_ranges.cc), keyed by the field's full proto name
// ("ramone.pb.CmaesConfig.lambda"), so a range holds wherever its message appears (a job's
// cmaes and speed_overrides[i].cmaes, a job's model and a task's model, ramone-episode --params).
// It lives in proto/ because the lowest user of it, sim/model_params, sits above proto only.
//
// CheckRanges walks a message by reflection and checks every set field (and every number without
// presence, whose 0 is a value, e.g. a UniformRange's min and a task's speed): a number outside its
// range (NaN always is, and so is an infinity unless the range has it) or a repeated field with
// more entries than its limit throws RangeError naming the path
// ("speed_overrides[0].cmaes.lambda = 10000000 is outside [2, 10000]"), and an enum must be one
// of its named values. A row on a pb::UniformRange field bounds that range's min and max, and
// min <= max is required.
//
// To extend: add a row per new numeric field (tests/proto/field_ranges_test.cc fails for any
// numeric field without one and names the row to add); keep only the cross-field rules below in
// code.

// A value out of range (what() names the field). Bad input: the programs exit 2 for it.
class RangeError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

struct FieldRange {
  const char* field;      // full proto name
  double lo, hi;          // the allowed interval
  bool lo_open = false;   // (lo, ...] instead of [lo, ...]
  int max_count = 0;      // repeated fields: at most this many entries (0: 1)
  const char* unit = "";  // shown in the message
  bool hi_open = false;   // [..., hi) instead of [..., hi]
};

// Every row, in the table's order (for listing them).
std::span<const FieldRange> FieldRanges();
const FieldRange* FindFieldRange(const std::string& full_name);
// "[0.0001, 0.0005] s", "(0, 1)".
std::string Interval(const FieldRange& range);
// True when `v` lies in the range.
bool InRange(const FieldRange& range, double v);
// The row of `full_name`, which must exist (std::logic_error otherwise): for code that checks a
// plain number against a field's range (a command line's --speed against JobConfig.speeds).
const FieldRange& RangeOf(const std::string& full_name);
// Throws RangeError "`name` = v is outside <interval>" unless `v` is in the row's range.
void CheckValue(const std::string& full_name, double v, const std::string& name);

void CheckRanges(const google::protobuf::Message& message, const std::string& path = "");

// Full names of the numeric fields reachable from `type` that have no row (for the test).
std::vector<std::string> FieldsWithoutRange(const google::protobuf::Descriptor* type);

// Cross-field rules.
//
// A resolved model: CheckRanges, then hip_min < hip_max, knee_min < knee_max and foot_radius <
// shank_length (each when both fields are set). Throws RangeError naming the fields, prefixed
// with `path` ("model.").
void CheckModel(const pb::ModelParams& model, const std::string& path = "");

// A controller period on a model step: 0 (one step) or a whole number n >= 1 of steps,
// |n h - period| <= 1e-12 s. Throws RangeError naming both (`name` and `step_name`) and values.
void CheckControlPeriod(double period_s, double time_step_s, const std::string& name,
                        const std::string& step_name = "the model's time step");

// A task as a worker receives it: CheckRanges over all of it ("task.model.time_step = ..."; an
// unset speed reads 0, which is refused), CheckModel on its model, and its episode's control period
// a whole number of the time step the episode runs at (the scenario's when it sets one, else the
// model's). The one check of a task's numbers for every backend. Throws RangeError.
void CheckTask(const pb::Task& task);

}  // namespace ramone::wire
