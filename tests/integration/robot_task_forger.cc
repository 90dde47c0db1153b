// robot_task_forger: a foreign participant on a job's domain that sends robot trials to a
// robot worker, for the integration tests (what DDS without Security lets anyone do).
//
//   robot_task_forger --domain D --job ID --worker W [--timeout S]
//
// Publishes, in W's task partition, the tasks a coordinator would send for the hand-tuned gains
// at 0.4 m/s (a 7 s standing-start trial, 1 ms period, with a passed sim-gate record for its own
// settings), each forged one way:
//   101 ungated gains   k_hip = k_knee = 2 N m/rad, the gate record claiming they passed
//   102 duration        1e6 s (and a gate record for it)
//   103 gains 1e300     k_hip = 1e300 (and a gate record for it)
//   104 other settings  the gate record is for a 0.5 s episode
//   105 stall           stall_time_s 1e6 s
//   106 speed           50 m/s (and a gate record for it)
// and, with --control, last, 199: the task unforged (it must run). Prints one line per result,
// "result <task id> aborted=<0|1> error=<error>", in the order they arrive, and exits 0 once all
// came back (1 on timeout or a DDS failure, 2 for a bad command line).
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <map>
#include <thread>

#include "control/episode_params.h"
#include "control/gains.h"
#include "control/gait_library.h"
#include "proto/dds_channel.h"
#include "proto/dds_config.h"
#include "proto/dds_participant.h"
#include "proto/job.pb.h"
#include "proto/task.pb.h"
#include "sim/model_params.h"

namespace {

using namespace ramone;

pb::Task Trial(const std::string& job, const std::string& worker, std::uint64_t id) {
  pb::Task t;
  t.set_task_id(id);
  t.set_job_id(job);
  t.set_worker_id(worker);
  t.set_objective(pb::OBJECTIVE_EPISODE);
  for (double v : control::GainValues(control::HandTunedGains())) t.add_x(v);
  t.set_speed(0.4);
  control::EpisodeParams e;
  e.start = pb::START_STANDING;
  e.control_period_s = 0.001;
  *t.mutable_episode() = control::ToTaskProto(e);
  *t.mutable_model() = sim::ToProto(sim::ModelParams{});
  t.set_gait_library(control::DefaultGaitLibrary().content_hash());
  return t;
}

// The gate record a coordinator would attach for the task's own settings.
void Gate(pb::Task* t) {
  pb::SimGate* g = t->mutable_sim_gate();
  g->Clear();
  g->set_passed(true);
  g->set_speed(t->speed());
  for (double v : t->x()) g->add_gains(v);
  g->set_start(t->episode().start());
  *g->mutable_episode() = t->episode();
  g->set_gait_library(t->gait_library());
  *g->mutable_model() = t->model();
  g->set_min_walking(1.0);
  g->set_evidence("forged");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"robot_task_forger: forged robot trials to a robot worker"};
  uint32_t domain = 0;
  std::string job, worker;
  double timeout = 120;
  bool control_task = false;
  app.add_option("--domain", domain)->required();
  app.add_option("--job", job)->required();
  app.add_option("--worker", worker)->required();
  app.add_option("--timeout", timeout, "seconds to wait for every result");
  app.add_flag("--control", control_task, "also send the task unforged, last");
  CLI11_PARSE(app, argc, argv);
  try {
    wire::UseLoopbackConfigByDefault();
    wire::Participant p(domain);
    wire::EnvelopeReader results(p, wire::Channel::kResult, wire::WorkerPartitions(job));
    wire::EnvelopeWriter tasks(p, wire::Channel::kTask, wire::WorkerPartition(job, worker));
    std::vector<pb::Task> out;
    auto add = [&](std::uint64_t id, void (*forge)(pb::Task*)) {
      pb::Task t = Trial(job, worker, id);
      forge(&t);
      out.push_back(t);
    };
    add(101, [](pb::Task* t) {
      t->set_x(2, 2.0);
      t->set_x(3, 2.0);
      Gate(t);
    });
    add(102, [](pb::Task* t) {
      t->mutable_episode()->set_duration_s(1e6);
      Gate(t);
    });
    add(103, [](pb::Task* t) {
      t->set_x(2, 1e300);
      Gate(t);
    });
    add(104, [](pb::Task* t) {
      Gate(t);
      t->mutable_sim_gate()->mutable_episode()->set_duration_s(0.5);
    });
    add(105, [](pb::Task* t) {
      t->mutable_episode()->set_stall_time_s(1e6);
      Gate(t);
    });
    add(106, [](pb::Task* t) {
      t->set_speed(50.0);
      Gate(t);
    });
    add(107, [](pb::Task* t) {
      t->mutable_episode()->set_step_recovery(1.5);
      Gate(t);
    });
    add(108, [](pb::Task* t) {
      t->mutable_episode()->set_start_push(4.0);
      Gate(t);
    });
    add(109, [](pb::Task* t) {
      // A co-design task's gait-orbit gains, the four gains in x as a robot task has them.
      t->mutable_codesign()->add_parameters("pitch");
      for (int i = 0; i < 4; ++i) t->add_design_gains(t->x(i));
      Gate(t);
    });
    add(110, [](pb::Task* t) {
      t->mutable_episode()->set_foot_placement(static_cast<pb::FootPlacementSpeed>(7));
      Gate(t);
    });
    add(111, [](pb::Task* t) {
      t->mutable_episode()->set_restart_max_speed(0.2);
      Gate(t);
    });
    if (control_task) add(199, [](pb::Task* t) { Gate(t); });

    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
    // The worker's task reader must be matched before the first task (reliable, keep-all from
    // then on); the worker announces itself once this reader of results is matched.
    while (tasks.MatchedReaders() == 0) {
      if (std::chrono::steady_clock::now() > until) {
        spdlog::error("robot_task_forger: worker {}'s task reader never matched", worker);
        return 1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    for (const pb::Task& t : out) tasks.Send(worker, t.task_id(), job, t);
    std::map<std::uint64_t, bool> pending;
    for (const pb::Task& t : out) pending[t.task_id()] = true;
    while (!pending.empty()) {
      if (std::chrono::steady_clock::now() > until) {
        spdlog::error("robot_task_forger: {} result(s) missing", pending.size());
        return 1;
      }
      for (const auto& r : results.Take<pb::Result>()) {
        if (!r.has_data || !r.parsed || pending.erase(r.body.task_id()) == 0) continue;
        std::printf("result %llu aborted=%d error=%s\n",
                    static_cast<unsigned long long>(r.body.task_id()),
                    r.body.episode().aborted() ? 1 : 0, r.body.error().c_str());
        std::fflush(stdout);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  } catch (const std::exception& e) {
    spdlog::error("robot_task_forger: {}", e.what());
    return 1;
  }
  return 0;
}
