#include "coordinator/worker_table.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <utility>

namespace ramone::coordinator {

std::chrono::steady_clock::duration SteadySeconds(double s) {
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(std::min(s, 1e9)));
}

bool BackendServes(pb::BackendKind backend, pb::Objective objective) {
  switch (objective) {
    case pb::OBJECTIVE_EPISODE:
      return backend == pb::BACKEND_SIM || backend == pb::BACKEND_ROBOT;
    case pb::OBJECTIVE_GAIT_DESIGN:
      return backend == pb::BACKEND_SIM;
    case pb::OBJECTIVE_SPHERE:
    case pb::OBJECTIVE_ELLIPSOID:
    case pb::OBJECTIVE_ROSENBROCK:
    case pb::OBJECTIVE_RASTRIGIN:
      return backend == pb::BACKEND_ANALYTIC;
    default:
      return false;
  }
}

bool TaskServedBy(pb::BackendKind backend, const pb::Task& task) {
  if (task.objective() == pb::OBJECTIVE_EPISODE) {
    return task.has_sim_gate() ? backend == pb::BACKEND_ROBOT : backend == pb::BACKEND_SIM;
  }
  return BackendServes(backend, task.objective());
}

WorkerTable::WorkerTable(const WorkerTableOptions& options, Now now,
                         std::function<void(const std::string& id)> on_forget)
    : options_(options), now_(std::move(now)), on_forget_(std::move(on_forget)) {}

void WorkerTable::StartWake() {
  joins_this_wake_ = 0;
  joins_by_participant_.clear();
}

bool WorkerTable::TakeJoin(const std::string& id,
                           const std::optional<wire::ParticipantKey>& sender) {
  uint32_t& from_joins = joins_by_participant_[sender.value_or(wire::ParticipantKey{})];
  if (joins_this_wake_ >= kJoinsPerWake || from_joins >= kJoinsPerParticipantPerWake) {
    if (counts_.deferred++ % 100000 == 0) {
      spdlog::warn(
          "dds: new worker '{}' deferred: more new ids than are admitted per wake-up "
          "(deferred {})",
          id, counts_.deferred);
    }
    return false;
  }
  ++from_joins;
  return true;
}

bool WorkerTable::MakeRoom(const std::string& id) {
  if (workers_.size() < options_.max_workers) return true;
  // Forget the worker gone longest; else the live one heard from least recently that has not
  // been confirmed (it holds no task: a flood of ids that only heartbeat); never a confirmed one.
  auto victim = workers_.end();
  for (auto w = workers_.begin(); w != workers_.end(); ++w) {
    if (!w->second.alive && (victim == workers_.end() || victim->second.alive ||
                             w->second.gone_since < victim->second.gone_since)) {
      victim = w;
    } else if (w->second.alive && !bindings_.confirmed(w->first) &&
               (victim == workers_.end() ||
                (victim->second.alive && w->second.last_seen < victim->second.last_seen))) {
      victim = w;
    }
  }
  if (victim == workers_.end()) {
    if (counts_.refused++ % 1000 == 0) {
      spdlog::warn(
          "dds: worker table full ({} confirmed live workers): status of new worker '{}' "
          "dropped (refused {})",
          workers_.size(), id, counts_.refused);
    }
    return false;
  }
  Forget(victim->first);
  return true;
}

WorkerTable::Admission WorkerTable::Admit(
    const std::string& id, const std::optional<wire::ParticipantKey>& sender,
    const std::function<bool(const wire::ParticipantKey&)>& reads_tasks) {
  auto known = workers_.find(id);
  // A new id needs a place in this wake-up's admissions, then room in the table before it is
  // bound (bindings are dropped with entries). A worker already in the table is never deferred.
  if (known == workers_.end()) {
    if (!TakeJoin(id, sender)) return Admission::kDeferred;
    if (!MakeRoom(id)) return Admission::kRefused;
  }
  const bool was_live = known != workers_.end() && known->second.alive;
  const auto verdict = bindings_.OnStatus(id, sender, was_live, reads_tasks);
  if (verdict == WorkerBindings::Verdict::kImpostor) return Admission::kImpostor;
  if (workers_.try_emplace(id).second) ++joins_this_wake_;
  return verdict == WorkerBindings::Verdict::kRebound ? Admission::kRebound : Admission::kAccepted;
}

void WorkerTable::Heard(const std::string& id, pb::WorkerStatus status) {
  Worker& w = workers_.at(id);
  if (!w.alive) {
    // Every join is logged while the table is small; in a flood, every 1000th.
    if (workers_.size() <= 64 || joins_ % 1000 == 0) {
      spdlog::info("dds: worker {} joined ({} on {}, pid {}, {} slot(s), version {}; {} known)", id,
                   pb::BackendKind_Name(status.backend()), status.host(), status.pid(),
                   status.slots(), status.version(), workers_.size());
    }
    ++joins_;
    w.alive = true;
    w.misses = 0;
    w.answered = 0;
    w.in_flight = 0;
  }
  w.status = std::move(status);
  w.last_seen = now_();
}

void WorkerTable::ConfirmReaders(
    const std::function<bool(const std::string&, const wire::ParticipantKey&)>& reads_tasks) {
  // A worker counts (live_workers) and gets tasks only once the matched reader of its task
  // partition is its bound participant's own: tasks go only to the participant whose results
  // are accepted.
  for (auto& [id, w] : workers_) {
    if (!w.alive || bindings_.confirmed(id)) continue;
    const auto p = bindings_.participant(id);
    if (p.has_value() && reads_tasks(id, *p)) {
      bindings_.Confirm(id);
      // Logged while the table is small; a flood of ids would flood the log.
      if (workers_.size() <= 64) {
        spdlog::info("dds: worker {} reads its tasks; {} live", id, live_workers());
      }
    }
  }
}

void WorkerTable::Lose(const std::string& id) {
  Worker& w = workers_.at(id);
  w.alive = false;
  w.in_flight = 0;
  w.gone_since = now_();
  ++counts_.workers_lost;
}

std::vector<std::string> WorkerTable::Silent() const {
  const auto now = now_();
  const auto timeout = std::chrono::duration<double>(options_.worker_timeout_s);
  std::vector<std::string> silent;
  for (const auto& [id, w] : workers_) {
    if (w.alive && now - w.last_seen > timeout) silent.push_back(id);
  }
  return silent;
}

void WorkerTable::ForgetGone() {
  const auto now = now_();
  const auto after = std::chrono::duration<double>(options_.forget_after_s);
  std::vector<std::string> gone;
  for (const auto& [id, w] : workers_) {
    if (!w.alive && now - w.gone_since > after) gone.push_back(id);
  }
  for (const auto& id : gone) Forget(id);
}

void WorkerTable::Forget(const std::string& id) {
  bindings_.Forget(id);
  auto it = workers_.find(id);
  if (it == workers_.end()) return;
  on_forget_(id);
  workers_.erase(it);
  ++counts_.forgotten;
}

void WorkerTable::OnAnswer(const std::string& id) {
  auto it = workers_.find(id);
  if (it == workers_.end()) return;
  Worker& w = it->second;
  w.misses = 0;
  ++w.answered;
  // A result from the bound participant is as good a sign of life as a heartbeat.
  if (w.alive) w.last_seen = now_();
}

double WorkerTable::OnMissed(const std::string& id, double timeout_s, Clock::time_point now) {
  auto it = workers_.find(id);
  if (it == workers_.end()) return 0;
  Worker& w = it->second;
  if (w.in_flight > 0) --w.in_flight;
  // The missed deadline's length (the sim or the robot timeout) * 2^(misses - 1), capped; one
  // probe task after it.
  ++w.misses;
  const double backoff =
      std::min(options_.max_backoff_s,
               timeout_s * std::ldexp(1.0, static_cast<int>(std::min(w.misses - 1, 30u))));
  w.backoff_until =
      now + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(backoff));
  return backoff;
}

void WorkerTable::Release(const std::string& id) {
  auto it = workers_.find(id);
  if (it != workers_.end() && it->second.in_flight > 0) --it->second.in_flight;
}

int64_t WorkerTable::FreeCapacity(const std::string& id, const Worker& w, const pb::Task& task,
                                  Clock::time_point now) const {
  if (!w.alive || !TaskServedBy(w.status.backend(), task) || !bindings_.confirmed(id)) return 0;
  int64_t capacity =
      static_cast<int64_t>(std::max<uint32_t>(w.status.slots(), 1)) * options_.tasks_per_slot;
  // A robot runs one trial at a time; a second one queued would wait out its deadline there.
  if (w.status.backend() == pb::BACKEND_ROBOT) capacity = 1;
  if (w.misses > 0) {
    if (now < w.backoff_until) return 0;  // backed off after a missed deadline
    capacity = 1;                         // then probed with one task at a time
  } else if (w.answered == 0) {
    capacity = 1;  // not answered yet: one task until it does
  }
  return std::max<int64_t>(capacity - static_cast<int64_t>(w.in_flight), 0);
}

std::vector<WorkerTable::Candidate> WorkerTable::LiveWorkers() {
  std::vector<Candidate> live;
  std::map<wire::ParticipantKey, int64_t> ids_of_participant;
  std::vector<std::optional<wire::ParticipantKey>> of;
  for (auto& [id, w] : workers_) {
    if (!w.alive) continue;
    live.push_back(Candidate{&id, &w, 1});
    of.push_back(bindings_.participant(id));
    if (of.back().has_value()) ++ids_of_participant[*of.back()];
  }
  for (size_t k = 0; k < live.size(); ++k) {
    if (of[k].has_value()) live[k].sharing = ids_of_participant[*of[k]];
  }
  return live;
}

WorkerTable::Clock::time_point WorkerTable::NextEvent(bool tasks_wait) const {
  auto next = Clock::time_point::max();
  const auto now = now_();
  const auto silent = SteadySeconds(options_.worker_timeout_s);
  const auto forget = SteadySeconds(options_.forget_after_s);
  for (const auto& [id, w] : workers_) {
    if (!w.alive) {
      next = std::min(next, w.gone_since + forget);
      continue;
    }
    next = std::min(next, w.last_seen + silent);
    if (tasks_wait && w.misses > 0 && w.backoff_until > now) next = std::min(next, w.backoff_until);
  }
  return next;
}

const WorkerTable::Worker* WorkerTable::find(const std::string& id) const {
  auto it = workers_.find(id);
  return it == workers_.end() ? nullptr : &it->second;
}

bool WorkerTable::live(const std::string& id) const {
  const Worker* w = find(id);
  return w != nullptr && w->alive;
}

bool WorkerTable::Serves(const Worker& w) const {
  return options_.objective == pb::OBJECTIVE_UNSPECIFIED ||
         BackendServes(w.status.backend(), options_.objective);
}

uint32_t WorkerTable::live_workers() const {
  uint32_t n = 0;
  for (const auto& [id, w] : workers_) n += w.alive && bindings_.confirmed(id) ? 1 : 0;
  return n;
}

uint32_t WorkerTable::serving_workers() const {
  uint32_t n = 0;
  for (const auto& [id, w] : workers_) n += w.alive && bindings_.confirmed(id) && Serves(w) ? 1 : 0;
  return n;
}

uint32_t WorkerTable::robot_workers() const {
  uint32_t n = 0;
  for (const auto& [id, w] : workers_) {
    n += w.alive && bindings_.confirmed(id) && w.status.backend() == pb::BACKEND_ROBOT ? 1 : 0;
  }
  return n;
}

std::string WorkerTable::LiveBackends() const {
  std::map<std::string, uint32_t> by_backend;
  for (const auto& [id, w] : workers_) {
    if (w.alive) ++by_backend[pb::BackendKind_Name(w.status.backend())];
  }
  std::string out;
  for (const auto& [name, n] : by_backend)
    out += (out.empty() ? "" : ", ") + std::to_string(n) + " " + name;
  return out.empty() ? "none" : out;
}

}  // namespace ramone::coordinator
