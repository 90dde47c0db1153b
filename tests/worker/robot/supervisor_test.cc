#include "worker/robot/supervisor.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "control/drive_electrics.h"
#include "control/episode.h"
#include "control/episode_params.h"
#include "control/gains.h"
#include "control/gait_library.h"
#include "control/mock_robot.h"
#include "control/sim_robot.h"
#include "control/standing_start.h"
#include "sim/standing.h"
#include "worker/robot/udp_robot.h"

namespace ramone::robot {
namespace {

using control::MockRobot;
using control::StatusCode;

class SupervisorTest : public ::testing::Test {
 protected:
  sim::ModelParams model;
  MockRobot robot{0.001};
  std::atomic<bool> estop{false};
  std::array<double, 4> kt{};
  void SetUp() override {
    for (int i = 0; i < 4; ++i) {
      kt[i] = control::TorqueConstant(control::ActuatorOf(model, i), 48.0);
    }
    robot.state.q = sim::StandingPose(model, 0.2, -0.4);
    robot.state.motor = robot.state.q.joint;  // springs relaxed
    ASSERT_TRUE(robot.Init().ok());
  }
  SafetySupervisor Make() { return SafetySupervisor(&robot, model, SafetyLimits{}, &estop, kt); }
  // Runs n good periods with a non-zero command.
  void Run(SafetySupervisor* s, int n) {
    control::Commands c;
    c.torque = {1.0, 1.0, 1.0, 1.0};
    control::Sensors x;
    for (int i = 0; i < n; ++i) {
      ASSERT_TRUE(s->Read(&x).ok());
      ASSERT_TRUE(s->Write(c).ok());
    }
  }
};

// A joint past its range: the same Read writes zero torque and disables the motors, and the
// trial cannot go on.
TEST_F(SupervisorTest, JointLimitStopsTheMotorsAtOnce) {
  SafetySupervisor s = Make();
  ASSERT_TRUE(s.Enable().ok());
  Run(&s, 5);
  robot.state.q.joint[1] = model.knee_max + 0.2;
  control::Sensors x;
  const control::Status st = s.Read(&x);
  EXPECT_EQ(st.code, StatusCode::kFault);
  EXPECT_FALSE(robot.enabled());
  ASSERT_EQ(robot.written().size(), 6u);
  EXPECT_EQ(robot.written().back().torque, (sim::ActuatorArray{0, 0, 0, 0}));
  ASSERT_EQ(s.events().size(), 1u);
  EXPECT_EQ(s.events()[0].kind, SafetyEventKind::kJointLimit);
  EXPECT_EQ(s.events()[0].actuator, 1);
  EXPECT_TRUE(s.stopped());
  // Later calls fail without reaching the robot; a new Enable starts a new trial.
  EXPECT_EQ(s.Write({}).code, StatusCode::kFault);
  EXPECT_EQ(s.Read(&x).code, StatusCode::kFault);
  EXPECT_EQ(robot.written().size(), 6u);
  robot.state.q.joint[1] = -0.4;
  ASSERT_TRUE(s.Enable().ok());
  EXPECT_FALSE(s.stopped());
  EXPECT_TRUE(s.events().empty());
}

TEST_F(SupervisorTest, CurrentAndPitchLimits) {
  SafetySupervisor s = Make();
  ASSERT_TRUE(s.Enable().ok());
  control::Sensors x;
  robot.state.current[2] = 1.3 * model.hip.torque_limit() / kt[2];
  EXPECT_EQ(s.Read(&x).code, StatusCode::kFault);
  ASSERT_EQ(s.events().size(), 1u);
  EXPECT_EQ(s.events()[0].kind, SafetyEventKind::kCurrentLimit);
  EXPECT_EQ(s.events()[0].actuator, 2);
  robot.state.current[2] = 0.0;
  robot.state.q.pitch = 1.3;
  ASSERT_TRUE(s.Enable().ok());
  EXPECT_EQ(s.Read(&x).code, StatusCode::kFault);
  EXPECT_EQ(s.events()[0].kind, SafetyEventKind::kPitchLimit);
  EXPECT_FALSE(robot.enabled());
}

// The link's timeout is the watchdog: motors off, the status passed on (the episode aborts).
TEST_F(SupervisorTest, WatchdogStopsTheMotors) {
  SafetySupervisor s = Make();
  ASSERT_TRUE(s.Enable().ok());
  Run(&s, 3);
  robot.fail_read_at = robot.reads() + 1;
  control::Sensors x;
  EXPECT_EQ(s.Read(&x).code, StatusCode::kTimeout);
  EXPECT_EQ(s.events().at(0).kind, SafetyEventKind::kWatchdog);
  EXPECT_FALSE(robot.enabled());
  EXPECT_EQ(robot.written().back().torque, (sim::ActuatorArray{0, 0, 0, 0}));
}

// The emergency-stop flag (a signal handler or a key sets it) stops at the next Read, and an
// engaged stop refuses Enable.
TEST_F(SupervisorTest, EmergencyStop) {
  SafetySupervisor s = Make();
  ASSERT_TRUE(s.Enable().ok());
  Run(&s, 2);
  estop = true;
  control::Sensors x;
  EXPECT_EQ(s.Read(&x).code, StatusCode::kFault);
  EXPECT_EQ(s.events().at(0).kind, SafetyEventKind::kEmergencyStop);
  EXPECT_FALSE(robot.enabled());
  EXPECT_EQ(s.Enable().code, StatusCode::kFault);
  EXPECT_FALSE(robot.enabled());
}

// Commands above the motors' torque limit are clipped to it and recorded once.
TEST_F(SupervisorTest, CommandsAreClippedToTheLimit) {
  SafetySupervisor s = Make();
  ASSERT_TRUE(s.Enable().ok());
  control::Sensors x;
  ASSERT_TRUE(s.Read(&x).ok());
  control::Commands c;
  c.torque = {100.0, -3.0, -100.0, 0.0};
  ASSERT_TRUE(s.Write(c).ok());
  ASSERT_TRUE(s.Write(c).ok());
  EXPECT_DOUBLE_EQ(robot.written().back().torque[0], model.hip.torque_limit());
  EXPECT_DOUBLE_EQ(robot.written().back().torque[1], -3.0);
  EXPECT_DOUBLE_EQ(robot.written().back().torque[2], -model.hip.torque_limit());
  EXPECT_EQ(s.events().size(), 2u);  // motors 0 and 2, once each
  EXPECT_FALSE(s.stopped());
}

// The limits derived from the model, as the header states them.
TEST_F(SupervisorTest, BoundsComeFromTheModel) {
  const SafetyLimits l;
  const SafetyBounds b = BoundsFor(model, l);
  const double leg = model.thigh_length + model.shank_length + model.foot_radius;
  EXPECT_DOUBLE_EQ(b.min_height, 0.4 * leg);
  EXPECT_DOUBLE_EQ(b.max_height, leg + 0.05);
  EXPECT_DOUBLE_EQ(b.max_joint_rate[0], 2.0 * model.hip.no_load_speed);
  EXPECT_DOUBLE_EQ(b.max_joint_rate[3], 2.0 * model.knee.no_load_speed);
  EXPECT_DOUBLE_EQ(b.max_deflection[2], model.hip.torque_limit() / model.hip.spring_stiffness);
  // The knee: 80 N m/rad for the first 0.05 rad, 36 beyond.
  EXPECT_NEAR(b.max_deflection[1], (0.05 + (model.knee.torque_limit() - 4.0) / 36.0), 1e-12);
  EXPECT_DOUBLE_EQ(b.joint_hi[1], model.knee_max + 0.1);
  SafetyLimits bad;
  bad.min_height_fraction = 1.0;
  EXPECT_THROW(BoundsFor(model, bad), std::invalid_argument);
  bad = {};
  bad.joint_rate_factor = std::nan("");
  EXPECT_THROW(BoundsFor(model, bad), std::invalid_argument);
  // The link's current clamp: the torque limit's current at 48 V, times current_factor.
  const std::array<double, 4> amps =
      DefaultMaxCurrents(model, control::kNominalBusVoltage, l.current_factor);
  EXPECT_DOUBLE_EQ(amps[0], 1.25 * model.hip.torque_limit() / kt[0]);
  EXPECT_DOUBLE_EQ(amps[1], 1.25 * model.knee.torque_limit() / kt[1]);
}

// Body height, joint rates and spring deflection: each broken limit stops the motors in the
// Read that saw it (zero command, then Disable) and is recorded with the actuator and value.
TEST_F(SupervisorTest, HeightJointRateAndDeflectionLimitsStopTheMotorsAtOnce) {
  const SafetyBounds b = BoundsFor(model, SafetyLimits{});
  struct Case {
    const char* name;
    void (*apply)(control::Sensors*, const SafetyBounds&);
    SafetyEventKind kind;
    int actuator;
  };
  const Case cases[] = {
      {"too low",
       [](control::Sensors* x, const SafetyBounds& lim) { x->q.y = lim.min_height - 0.01; },
       SafetyEventKind::kHeightLimit, -1},
      {"lifted",
       [](control::Sensors* x, const SafetyBounds& lim) { x->q.y = lim.max_height + 0.01; },
       SafetyEventKind::kHeightLimit, -1},
      {"height NaN", [](control::Sensors* x, const SafetyBounds&) { x->q.y = std::nan(""); },
       SafetyEventKind::kHeightLimit, -1},
      {"knee rate",
       [](control::Sensors* x, const SafetyBounds& lim) {
         x->q_dot.joint[3] = -1.01 * lim.max_joint_rate[3];
       },
       SafetyEventKind::kJointRateLimit, 3},
      {"hip deflection",
       [](control::Sensors* x, const SafetyBounds& lim) {
         x->motor[0] = x->q.joint[0] + 1.01 * lim.max_deflection[0];
       },
       SafetyEventKind::kDeflectionLimit, 0},
      {"knee deflection",
       [](control::Sensors* x, const SafetyBounds& lim) {
         x->motor[1] = x->q.joint[1] - 1.01 * lim.max_deflection[1];
       },
       SafetyEventKind::kDeflectionLimit, 1},
  };
  const control::Sensors good = robot.state;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    robot.state = good;
    SafetySupervisor s = Make();
    ASSERT_TRUE(s.Enable().ok());
    Run(&s, 3);
    const std::size_t written = robot.written().size();
    c.apply(&robot.state, b);
    control::Sensors x;
    EXPECT_EQ(s.Read(&x).code, StatusCode::kFault);
    EXPECT_FALSE(robot.enabled());
    ASSERT_EQ(robot.written().size(), written + 1);  // the stop's zero command only
    EXPECT_EQ(robot.written().back().torque, (sim::ActuatorArray{0, 0, 0, 0}));
    ASSERT_EQ(s.events().size(), 1u);
    EXPECT_EQ(s.events()[0].kind, c.kind);
    EXPECT_EQ(s.events()[0].actuator, c.actuator);
    EXPECT_EQ(s.Write({}).code, StatusCode::kFault);
    EXPECT_EQ(robot.written().size(), written + 1);
  }
}

// The limits leave walking alone: the standing-start episodes the robot stage runs, at the
// slow and fast ends, on the model behind the supervisor at the robot's 1 ms period, trip none
// of them (commands may be clipped; that is not a stop). Prints the closest approach to each.
TEST_F(SupervisorTest, WalkingFromStandingStaysWithinEveryLimit) {
  const control::GaitLibrary lib = control::DefaultGaitLibrary();
  const SafetyBounds b = BoundsFor(model, SafetyLimits{});
  for (double speed : {0.2, 0.4, 0.7, 1.0}) {
    SCOPED_TRACE(speed);
    sim::Simulation sim{model};
    sim.Reset(control::StandingStartState(
        control::PlanStandingStart(model, control::StandingStartGait(lib, speed))));
    control::SimRobot inner(&sim, 2);
    ASSERT_TRUE(inner.Init().ok());
    SafetySupervisor s(&inner, model, SafetyLimits{}, &estop, kt);
    control::EpisodeParams p;
    p.start = pb::START_STANDING;
    p.control_period_s = 0.001;
    struct Peak {
      const SafetyBounds* b;
      double rate = 0, deflection = 0, low = 1e9, high = 0;
      static void After(void* self, const control::Sensors& x, long, bool) {
        auto* p = static_cast<Peak*>(self);
        for (int i = 0; i < 4; ++i) {
          p->rate = std::max(p->rate, std::abs(x.q_dot.joint[i]) / p->b->max_joint_rate[i]);
          p->deflection = std::max(p->deflection,
                                   std::abs(x.motor[i] - x.q.joint[i]) / p->b->max_deflection[i]);
        }
        p->low = std::min(p->low, x.q.y);
        p->high = std::max(p->high, x.q.y);
      }
    } peak{&b};
    control::EpisodeHooks hooks;
    hooks.user = &peak;
    hooks.after_step = &Peak::After;
    const pb::EpisodeResult e =
        control::RunEpisode(&s, model, lib, control::HandTunedGains(), speed, p, hooks);
    std::printf(
        "%.1f m/s: %s, %d steps; peak joint rate %.0f %% and deflection %.0f %% of the limit, "
        "hip height %.3f-%.3f m (limits %.3f-%.3f)\n",
        speed, e.walking() ? "walks" : "does not walk", e.steps(), 100 * peak.rate,
        100 * peak.deflection, peak.low, peak.high, b.min_height, b.max_height);
    EXPECT_TRUE(e.walking()) << e.fall_reason();
    EXPECT_FALSE(e.aborted()) << e.abort_reason();
    for (const SafetyEvent& ev : s.events()) {
      EXPECT_EQ(ev.kind, SafetyEventKind::kCommandClipped) << SafetyEventName(ev.kind);
    }
  }
}

}  // namespace
}  // namespace ramone::robot
