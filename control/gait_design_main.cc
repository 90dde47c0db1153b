// ramone-gait-design: designs the reference gait library, one gait per speed.
//
// For each speed the gait is built analytically from ten design parameters
// (control/gait_design.h) and the parameters are searched with a small CMA-ES (Hansen's
// tutorial, default population) on their box scaled to [0, 1], for the lowest
//   episode cost with the hand-tuned gains (or --gains)
//   + 50 when the episode is not `walking`
//   + 1000 per metre that the lowest per-step peak swing-foot clearance (from the third step
//     on) falls short of 2.5 cm.
// The search starts at the first speed of --speeds from DefaultDesign (or --from's design)
// and continues to each next speed from the nearest finished speed's best design, its step
// length and speed scaled. The best design's periodic initial state is then taken from its
// own walking (the state at the touchdown that begins step 5) when that scores at least as
// well. Deterministic for a seed; the library is written after every speed.
#include <google/protobuf/text_format.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "control/episode.h"
#include "control/gait_design.h"
#include "control/gait_library.h"
#include "control/hzd_controller.h"
#include "sim/simulation.h"
#include "sim/trace_writer.h"

namespace {

using ramone::control::Gains;
namespace pb = ramone::pb;

constexpr int kDim = 10;
constexpr double kNotWalkingPenalty = 50.0;
// A swing foot must clear the ground: the lowest per-step peak clearance (from the third step
// on) below kMinClearance costs kClearancePenalty per metre missing.
constexpr double kMinClearance = 0.025;
constexpr double kClearancePenalty = 1000.0;

// Box of the design parameters for speed v, in the order of pb::GaitDesign's fields.
struct Box {
  std::array<double, kDim> lo, hi;
};

Box BoxFor(double v) {
  const double l0 = ramone::control::DefaultDesign(v).step_length();
  return {{-0.35, -1.1, -1.1, -1.1, 0.0, 0.3, -0.3, -0.15, 0.5 * l0, 0.4 * v},
          {0.05, -0.1, -0.1, -0.1, 1.2, 0.8, 0.3, 0.35, 1.7 * l0, 1.8 * v}};
}

std::array<double, kDim> ToArray(const pb::GaitDesign& d) {
  return {d.pitch(),           d.stance_knee_start(), d.stance_knee_mid(), d.stance_knee_end(),
          d.swing_knee_lift(), d.swing_knee_peak(),   d.swing_leg_shape(), d.swing_leg_retraction(),
          d.step_length(),     d.initial_speed()};
}

pb::GaitDesign FromArray(const std::array<double, kDim>& a) {
  pb::GaitDesign d;
  d.set_pitch(a[0]);
  d.set_stance_knee_start(a[1]);
  d.set_stance_knee_mid(a[2]);
  d.set_stance_knee_end(a[3]);
  d.set_swing_knee_lift(a[4]);
  d.set_swing_knee_peak(a[5]);
  d.set_swing_leg_shape(a[6]);
  d.set_swing_leg_retraction(a[7]);
  d.set_step_length(a[8]);
  d.set_initial_speed(a[9]);
  return d;
}

struct Scored {
  pb::Gait gait;
  pb::EpisodeResult result;
  double score = 1e9;
  double clearance = 0.0;  // m, lowest per-step peak swing-foot clearance
};

// Episode of a designed gait with the hand-tuned gains; optionally records the state at the
// fourth touchdown.
struct Evaluator {
  ramone::sim::Simulation* sim;
  Gains gains;
  ramone::control::EpisodeParams params;

  Scored Evaluate(const pb::Gait& proto, double speed, ramone::sim::RobotState* periodic = nullptr,
                  int* periodic_leg = nullptr) const {
    Scored out;
    out.gait = proto;
    ramone::control::Gait gait;
    try {
      gait = ramone::control::GaitFromProto(proto);
    } catch (const std::invalid_argument&) {
      return out;
    }
    struct Capture {
      const ramone::sim::Simulation* sim;
      ramone::sim::RobotState* state;
      int* leg;
      double foot_radius;
      double peak = 0.0;         // this step's highest swing-foot clearance
      double lowest_peak = 1.0;  // lowest of the steps' peaks, from the third step on
    } capture{sim, periodic, periodic_leg, sim->params().foot_radius};
    ramone::control::EpisodeHooks hooks;
    hooks.user = &capture;
    hooks.on_touchdown = [](void* user, const ramone::control::Sensors&, int steps, int leg) {
      auto* c = static_cast<Capture*>(user);
      if (steps >= 3) c->lowest_peak = std::min(c->lowest_peak, c->peak);
      c->peak = 0.0;
      if (steps == 4 && c->state) {
        *c->state = c->sim->state();
        *c->leg = leg;
      }
    };
    hooks.override_commands = [](void* user, const ramone::control::Sensors& s, int stance,
                                 ramone::sim::ActuatorArray*) {
      auto* c = static_cast<Capture*>(user);
      c->peak = std::max(c->peak, s.foot[1 - stance].y - c->foot_radius);
    };
    out.result = ramone::control::RunEpisode(sim, gait, gains, speed, params, hooks);
    out.score = out.result.cost() + (out.result.walking() ? 0.0 : kNotWalkingPenalty) +
                kClearancePenalty * std::max(0.0, kMinClearance - capture.lowest_peak);
    out.clearance = capture.lowest_peak;
    return out;
  }
};

// A compact (mu/mu_w, lambda)-CMA-ES on the box mapped to [0, 1]^n (Hansen's tutorial,
// default parameters); candidates outside the box are clamped and penalised by their squared
// distance to it.
Scored Search(const Evaluator& eval, double speed, const pb::GaitDesign& start, int evaluations,
              std::uint64_t seed) {
  const Box box = BoxFor(speed);
  const int n = kDim;
  const int lambda = 4 + static_cast<int>(std::floor(3.0 * std::log(n)));
  const int mu = lambda / 2;
  Eigen::VectorXd w(mu);
  for (int i = 0; i < mu; ++i) w(i) = std::log(mu + 0.5) - std::log(i + 1.0);
  w /= w.sum();
  const double mueff = 1.0 / w.squaredNorm();
  const double cc = (4.0 + mueff / n) / (n + 4.0 + 2.0 * mueff / n);
  const double cs = (mueff + 2.0) / (n + mueff + 5.0);
  const double c1 = 2.0 / ((n + 1.3) * (n + 1.3) + mueff);
  const double cmu =
      std::min(1.0 - c1, 2.0 * (mueff - 2.0 + 1.0 / mueff) / ((n + 2) * (n + 2) + mueff));
  const double damps = 1.0 + 2.0 * std::max(0.0, std::sqrt((mueff - 1.0) / (n + 1.0)) - 1.0) + cs;
  const double chin =
      std::sqrt(static_cast<double>(n)) * (1.0 - 1.0 / (4.0 * n) + 1.0 / (21.0 * n * n));

  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  Eigen::VectorXd mean(n);
  const auto a0 = ToArray(start);
  for (int i = 0; i < n; ++i) {
    mean(i) = std::clamp((a0[i] - box.lo[i]) / (box.hi[i] - box.lo[i]), 0.0, 1.0);
  }
  double sigma = 0.15;
  Eigen::MatrixXd c = Eigen::MatrixXd::Identity(n, n), b = c;
  Eigen::VectorXd dvec = Eigen::VectorXd::Ones(n), pc = Eigen::VectorXd::Zero(n),
                  ps = Eigen::VectorXd::Zero(n);

  const ramone::sim::ModelParams& model = eval.sim->params();
  auto decode = [&](const Eigen::VectorXd& z, double* penalty) {
    std::array<double, kDim> a{};
    *penalty = 0.0;
    for (int i = 0; i < n; ++i) {
      const double zc = std::clamp(z(i), 0.0, 1.0);
      *penalty += 100.0 * (z(i) - zc) * (z(i) - zc);
      a[i] = box.lo[i] + zc * (box.hi[i] - box.lo[i]);
    }
    return FromArray(a);
  };

  Scored best;
  {
    double pen = 0.0;
    try {
      best = eval.Evaluate(ramone::control::DesignGait(model, decode(mean, &pen), speed), speed);
    } catch (const std::invalid_argument&) {
    }
  }
  spdlog::info("v={:.1f} start: cost {:.3f} walking {} steps {} speed {:.3f}", speed,
               best.result.cost(), best.result.walking(), best.result.steps(),
               best.result.mean_speed());
  int used = 1;
  for (int gen = 0; used < evaluations; ++gen) {
    std::vector<Eigen::VectorXd> ys(lambda), zs(lambda);
    std::vector<double> f(lambda);
    for (int k = 0; k < lambda; ++k) {
      Eigen::VectorXd r(n);
      for (int i = 0; i < n; ++i) r(i) = normal(rng);
      ys[k] = b * dvec.asDiagonal() * r;
      zs[k] = mean + sigma * ys[k];
      double pen = 0.0;
      const pb::GaitDesign d = decode(zs[k], &pen);
      Scored s;
      try {
        s = eval.Evaluate(ramone::control::DesignGait(model, d, speed), speed);
      } catch (const std::invalid_argument&) {
        s.score = 1e6;
      }
      f[k] = s.score + pen;
      ++used;
      if (s.score < best.score) best = s;
    }
    std::vector<int> order(lambda);
    for (int k = 0; k < lambda; ++k) order[k] = k;
    std::stable_sort(order.begin(), order.end(), [&](int i, int j) { return f[i] < f[j]; });
    Eigen::VectorXd yw = Eigen::VectorXd::Zero(n);
    for (int i = 0; i < mu; ++i) yw += w(i) * ys[order[i]];
    mean += sigma * yw;
    const Eigen::MatrixXd cinvsqrt = b * dvec.cwiseInverse().asDiagonal() * b.transpose();
    ps = (1.0 - cs) * ps + std::sqrt(cs * (2.0 - cs) * mueff) * cinvsqrt * yw;
    const double hs = ps.norm() / std::sqrt(1.0 - std::pow(1.0 - cs, 2.0 * (gen + 1))) / chin <
                              1.4 + 2.0 / (n + 1.0)
                          ? 1.0
                          : 0.0;
    pc = (1.0 - cc) * pc + hs * std::sqrt(cc * (2.0 - cc) * mueff) * yw;
    Eigen::MatrixXd rank_mu = Eigen::MatrixXd::Zero(n, n);
    for (int i = 0; i < mu; ++i) rank_mu += w(i) * ys[order[i]] * ys[order[i]].transpose();
    c = (1.0 - c1 - cmu) * c + c1 * (pc * pc.transpose() + (1.0 - hs) * cc * (2.0 - cc) * c) +
        cmu * rank_mu;
    sigma *= std::exp((cs / damps) * (ps.norm() / chin - 1.0));
    sigma = std::min(sigma, 0.5);
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (c + c.transpose()));
    b = es.eigenvectors();
    dvec = es.eigenvalues().cwiseMax(1e-20).cwiseSqrt();
    spdlog::info(
        "v={:.1f} gen {} evals {} sigma {:.3f} gen-best {:.3f} best {:.3f} (walking {}, "
        "steps {}, speed {:.3f}, cot {:.3f}, clearance {:.3f})",
        speed, gen, used, sigma, f[order[0]], best.score, best.result.walking(),
        best.result.steps(), best.result.mean_speed(), best.result.cot(), best.clearance);
  }
  return best;
}

std::vector<double> ParseSpeeds(const std::string& text) {
  std::vector<double> v;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t end = std::min(text.find(',', pos), text.size());
    v.push_back(std::stod(text.substr(pos, end - pos)));
    pos = end + 1;
  }
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  spdlog::set_default_logger(spdlog::stderr_color_st("ramone-gait-design"));
  CLI::App app{"Designs RAMone's reference gait library (control/gaits/gaits.textproto)."};
  std::string out_path, speeds_text = "0.4,0.3,0.2,0.1,0.5,0.6,0.7,0.8,0.9,1.0", from_path;
  int evaluations = 400;
  std::uint64_t seed = 1;
  app.add_option("--out", out_path, "gait library textproto to write")->required();
  app.add_option("--speeds", speeds_text,
                 "speeds in search order; each starts from the previous speed's best design");
  app.add_option("--evaluations", evaluations, "episodes per speed")->check(CLI::Range(1, 100000));
  app.add_option("--seed", seed, "search seed");
  std::string trace_path, gains_text;
  app.add_option("--trace", trace_path, "write a CSV trace of the last speed's best gait");
  app.add_option("--gains", gains_text,
                 "k_fc,k_fp,k_hip,k_knee to design with instead of the hand-tuned gains");
  app.add_option("--from", from_path,
                 "start each speed from this library's design and keep its gaits for the "
                 "speeds not re-run");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "ramone-gait-design: %s\n", e.what());
    return 2;
  }
  std::vector<double> speeds;
  try {
    speeds = ParseSpeeds(speeds_text);
    for (double v : speeds) {
      if (!std::isfinite(v) || v < 0.05 || v > 1.5) throw std::invalid_argument("speed");
    }
  } catch (const std::exception&) {
    std::fprintf(stderr, "ramone-gait-design: --speeds must be numbers within 0.05 ... 1.5\n");
    return 2;
  }
  std::map<long, pb::GaitDesign> starts;
  std::map<long, pb::Gait> kept;  // --from's gaits: written back unless a speed is re-run
  std::string from_generated_by;
  if (!from_path.empty()) {
    try {
      const auto lib = ramone::control::LoadGaitLibrary(from_path);
      for (const auto& g : lib.gaits()) {
        starts[std::lround(g.speed * 100)] = g.proto.design();
        kept[std::lround(g.speed * 100)] = g.proto;
      }
      from_generated_by = lib.proto().generated_by();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "ramone-gait-design: --from: %s\n", e.what());
      return 2;
    }
  }

  Gains gains = ramone::control::HandTunedGains();
  if (!gains_text.empty()) {
    double g[4];
    if (std::sscanf(gains_text.c_str(), "%lf,%lf,%lf,%lf", &g[0], &g[1], &g[2], &g[3]) != 4) {
      std::fprintf(stderr, "ramone-gait-design: --gains needs k_fc,k_fp,k_hip,k_knee\n");
      return 2;
    }
    gains = ramone::control::GainsFromValues(g);
  }
  ramone::sim::Simulation sim{ramone::sim::ModelParams{}};
  const Evaluator eval{&sim, gains, ramone::control::ResolveEpisodeParams(pb::EpisodeConfig{})};
  std::map<long, pb::Gait> done;
  std::string command = "ramone-gait-design --out " + out_path + " --speeds " + speeds_text +
                        " --evaluations " + std::to_string(evaluations) + " --seed " +
                        std::to_string(seed);
  if (!gains_text.empty()) command += " --gains " + gains_text;
  if (!from_path.empty()) {
    command += " --from " + from_path;
    if (!from_generated_by.empty()) command = from_generated_by + "; then " + command;
  }
  const pb::GaitDesign* previous = nullptr;
  double previous_speed = 0.0;
  pb::GaitDesign carried;
  for (std::size_t i = 0; i < speeds.size(); ++i) {
    const double v = speeds[i];
    pb::GaitDesign start = ramone::control::DefaultDesign(v);
    if (auto it = starts.find(std::lround(v * 100)); it != starts.end()) {
      start = it->second;
    } else if (previous) {
      // The neighbour's best, its step length and speed scaled to this speed.
      const double nearest = [&] {
        double best_v = previous_speed;
        for (const auto& [key, g] : done) {
          if (std::abs(g.speed() - v) < std::abs(best_v - v)) best_v = g.speed();
        }
        return best_v;
      }();
      start = done[std::lround(nearest * 100)].design();
      const double scale = ramone::control::DefaultDesign(v).step_length() /
                           ramone::control::DefaultDesign(nearest).step_length();
      start.set_step_length(start.step_length() * scale);
      start.set_initial_speed(start.initial_speed() * v / nearest);
    }
    Scored best = Search(eval, v, start, evaluations, seed + i);
    // Periodic initial state from the best gait's own walking.
    ramone::sim::RobotState periodic;
    int leg = -1;
    eval.Evaluate(best.gait, v, &periodic, &leg);
    if (leg >= 0) {
      pb::Gait with_periodic = best.gait;
      *with_periodic.mutable_initial() = ramone::control::ToGaitInitialState(periodic, leg);
      Scored p = eval.Evaluate(with_periodic, v);
      spdlog::info("v={:.1f} periodic initial state: cost {:.3f} walking {} (designed: {:.3f})", v,
                   p.result.cost(), p.result.walking(), best.result.cost());
      if (p.score <= best.score) best = p;
    }
    best.gait.set_design_cost(best.result.cost());
    best.gait.set_design_cot(best.result.cot());
    best.gait.set_design_mean_speed(best.result.mean_speed());
    done[std::lround(v * 100)] = best.gait;
    carried = best.gait.design();
    previous = &carried;
    previous_speed = v;

    // Write after every speed, gaits sorted by speed.
    pb::GaitLibrary lib;
    lib.set_generated_by(command);
    std::map<long, pb::Gait> all = kept;
    for (const auto& [key, g] : done) all[key] = g;
    for (const auto& [key, g] : all) *lib.add_gaits() = g;
    std::string text;
    google::protobuf::TextFormat::PrintToString(lib, &text);
    std::ofstream out(out_path);
    out << "# Generated by control/gait_design_main.cc; do not edit by hand.\n" << text;
    if (!out) {
      spdlog::error("cannot write {}", out_path);
      return 1;
    }
    spdlog::info("v={:.1f} done: cost {:.3f} walking {} steps {} speed {:.3f} cot {:.3f}", v,
                 best.result.cost(), best.result.walking(), best.result.steps(),
                 best.result.mean_speed(), best.result.cot());
    if (i + 1 == speeds.size() && !trace_path.empty()) {
      ramone::sim::TraceWriter trace(trace_path);
      ramone::control::EpisodeHooks hooks;
      hooks.trace = &trace;
      ramone::control::RunEpisode(&sim, ramone::control::GaitFromProto(best.gait), gains, v,
                                  eval.params, hooks);
      trace.Close();
    }
  }
  return 0;
}
