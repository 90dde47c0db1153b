// One 0.5 ms step of the full RAMone model (physics, SEAs, contacts, energy account) against a
// bare ODE loop with the same five bodies, hinges, planar joints and ground contacts, and a
// whole 7 s episode (14,000 steps). The robot stands on both feet with its motors holding
// the pose, so both contacts are active in every step.
//
// Variants (argument 0 / 1): the model as it is, and the configuration before the constraint
// clean-up kept for comparison (SimOptions::legacy_constraints: a Plane2D joint on all five
// bodies, three rows per contact, no friction check; the knee linear, k1 = k2 and b1 = b2, as
// the knee spring was). Compare the two in one run: BM_ModelStep/0 over BM_ModelStep/1.
#include <benchmark/benchmark.h>
#include <ode/ode.h>

#include <array>
#include <cmath>

#include "sim/kinematics.h"
#include "sim/simulation.h"
#include "sim/standing.h"

namespace ramone::sim {
namespace {

constexpr double kSpread = 0.2;
constexpr double kKnee = -0.4;

// Settles the model standing so the measured steps are steady-state ones.
void Stand(Simulation* sim, ActuatorArray* ref) {
  const Configuration q = StandingPose(sim->params(), kSpread, kKnee);
  sim->Reset(RobotState::WithMotorsAtJoints(q, Configuration{}));
  *ref = q.joint;
  for (int k = 0; k < 2000; ++k) sim->Step(HoldTorque(sim->sensors(), *ref, HoldGains{}));
}

ModelParams VariantParams(bool legacy) {
  ModelParams p;
  if (legacy) {
    p.knee_spring.stiffness_small = p.knee.spring_stiffness;
    p.knee_spring.damping_small = p.knee.spring_damping;
  }
  return p;
}

SimOptions VariantOptions(bool legacy) {
  SimOptions o;
  o.legacy_constraints = legacy;
  return o;
}

void BM_ModelStep(benchmark::State& state) {
  const bool legacy = state.range(0) != 0;
  Simulation sim(VariantParams(legacy), VariantOptions(legacy));
  ActuatorArray ref{};
  Stand(&sim, &ref);
  for (auto _ : state) {
    const StepReport r = sim.Step(HoldTorque(sim.sensors(), ref, HoldGains{}));
    benchmark::DoNotOptimize(r);
    if (!r.ok()) state.SkipWithError("robot fell");
  }
  state.counters["steps/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ModelStep)->Arg(0)->Arg(1);

// The same world in plain ODE: bodies, Plane2D joints, hinges with limits, sphere feet and the
// other collision shapes against the plane, joint PD torques to keep it standing, dWorldStep and
// the planar quaternion fix. No SEA, no motor limits, no energy account, no sensors.
class BareOde {
 public:
  BareOde() {
    const ModelParams p;
    dInitODE2(0);
    dAllocateODEDataForThread(dAllocateMaskAll);
    world_ = dWorldCreate();
    dWorldSetGravity(world_, 0.0, -p.gravity, 0.0);
    dWorldSetERP(world_, 0.2);
    dWorldSetCFM(world_, 1e-9);
    group_ = dJointGroupCreate(0);
    ground_ = dCreatePlane(nullptr, 0.0, 1.0, 0.0, 0.0);
    const double h = p.time_step;
    erp_ = h * p.ground_stiffness / (h * p.ground_stiffness + p.ground_damping);
    cfm_ = 1.0 / (h * p.ground_stiffness + p.ground_damping);

    Configuration zero;
    zero.y = 1.0;
    const auto bodies = BodyStates(p, zero, Configuration{});
    const double masses[kNumBodies] = {p.main_body_mass, p.thigh_mass, p.shank_mass, p.thigh_mass,
                                       p.shank_mass};
    const double inertias[kNumBodies] = {p.main_body_inertia, p.thigh_inertia, p.shank_inertia,
                                         p.thigh_inertia, p.shank_inertia};
    for (int i = 0; i < kNumBodies; ++i) {
      body_[i] = dBodyCreate(world_);
      dMass m;
      dMassSetParameters(&m, masses[i], 0, 0, 0, inertias[i], inertias[i], inertias[i], 0, 0, 0);
      dBodySetMass(body_[i], &m);
      dBodySetPosition(body_[i], bodies[i].position.x, bodies[i].position.y, 0.0);
      dJointID plane = dJointCreatePlane2D(world_, nullptr);
      dJointAttach(plane, body_[i], nullptr);
    }
    for (int leg = 0; leg < kNumLegs; ++leg) {
      const LegPoints pts = LegGeometry(p, zero, leg);
      const int pairs[2][2] = {{ThighIndex(leg), kMainBodyIndex},
                               {ShankIndex(leg), ThighIndex(leg)}};
      const Vec2 anchors[2] = {pts.hip, pts.knee};
      for (int j = 0; j < 2; ++j) {
        dJointID hinge = dJointCreateHinge(world_, nullptr);
        dJointAttach(hinge, body_[pairs[j][0]], body_[pairs[j][1]]);
        dJointSetHingeAnchor(hinge, anchors[j].x, anchors[j].y, 0.0);
        dJointSetHingeAxis(hinge, 0.0, 0.0, 1.0);
        dJointSetHingeParam(hinge, dParamLoStop, j == 0 ? p.hip_min : p.knee_min);
        dJointSetHingeParam(hinge, dParamHiStop, j == 0 ? p.hip_max : p.knee_max);
        hinge_[ActuatorIndex(leg, j)] = hinge;
      }
      dMatrix3 r;
      dRFromAxisAndAngle(r, 1.0, 0.0, 0.0, M_PI / 2.0);
      geoms_[3 * leg] = dCreateCapsule(nullptr, 0.02, p.thigh_length);
      dGeomSetBody(geoms_[3 * leg], body_[ThighIndex(leg)]);
      dGeomSetOffsetRotation(geoms_[3 * leg], r);
      geoms_[3 * leg + 1] = dCreateCapsule(nullptr, 0.015, p.shank_length - 0.03);
      dGeomSetBody(geoms_[3 * leg + 1], body_[ShankIndex(leg)]);
      dGeomSetOffsetRotation(geoms_[3 * leg + 1], r);
      geoms_[3 * leg + 2] = dCreateSphere(nullptr, p.foot_radius);
      dGeomSetBody(geoms_[3 * leg + 2], body_[ShankIndex(leg)]);
      dGeomSetOffsetPosition(geoms_[3 * leg + 2], 0.0, p.shank_com_below_knee - p.shank_length,
                             0.0);
    }
    geoms_[6] = dCreateBox(nullptr, 0.12, 0.30, 0.10);
    dGeomSetBody(geoms_[6], body_[kMainBodyIndex]);

    // Place it standing, like the model.
    const Configuration q = StandingPose(p, kSpread, kKnee);
    ref_ = q.joint;
    const auto stand = BodyStates(p, q, Configuration{});
    for (int i = 0; i < kNumBodies; ++i) {
      dBodySetPosition(body_[i], stand[i].position.x, stand[i].position.y, 0.0);
      dQuaternion quat = {std::cos(0.5 * stand[i].angle), 0, 0, std::sin(0.5 * stand[i].angle)};
      dBodySetQuaternion(body_[i], quat);
    }
    for (int k = 0; k < 2000; ++k) Step();
  }
  ~BareOde() {
    for (dGeomID g : geoms_) dGeomDestroy(g);
    dGeomDestroy(ground_);
    dJointGroupDestroy(group_);
    dWorldDestroy(world_);
  }

  int Step() {
    for (int i = 0; i < kNumActuators; ++i) {
      const double a = dJointGetHingeAngle(hinge_[i]);
      const double w = dJointGetHingeAngleRate(hinge_[i]);
      dJointAddHingeTorque(hinge_[i], 150.0 * (ref_[i] - a) - 3.0 * w);
    }
    int contacts = 0;
    for (dGeomID g : geoms_) {
      dContact c[4];
      const int n = dCollide(g, ground_, 4, &c[0].geom, sizeof(dContact));
      for (int k = 0; k < n; ++k) {
        c[k].surface.mode = dContactSoftERP | dContactSoftCFM | dContactApprox1 | dContactFDir1;
        c[k].surface.mu = 1.0;
        c[k].surface.soft_erp = erp_;
        c[k].surface.soft_cfm = cfm_;
        c[k].fdir1[0] = 1.0;
        c[k].fdir1[1] = 0.0;
        c[k].fdir1[2] = 0.0;
        dJointID j = dJointCreateContact(world_, group_, &c[k]);
        dJointAttach(j, dGeomGetBody(g), nullptr);
      }
      contacts += n;
    }
    dWorldStep(world_, 0.0005);
    dJointGroupEmpty(group_);
    for (dBodyID b : body_) {
      const dReal* q = dBodyGetQuaternion(b);
      const double norm = std::hypot(q[0], q[3]);
      dQuaternion planar = {q[0] / norm, 0, 0, q[3] / norm};
      dBodySetQuaternion(b, planar);
      const dReal* w = dBodyGetAngularVel(b);
      dBodySetAngularVel(b, 0, 0, w[2]);
    }
    return contacts;
  }

 private:
  dWorldID world_;
  dJointGroupID group_;
  dGeomID ground_;
  std::array<dBodyID, kNumBodies> body_{};
  std::array<dJointID, kNumActuators> hinge_{};
  std::array<dGeomID, 7> geoms_{};
  ActuatorArray ref_{};
  double erp_ = 0.0;
  double cfm_ = 0.0;
};

void BM_BareOdeStep(benchmark::State& state) {
  BareOde bare;
  int contacts = 0;
  for (auto _ : state) {
    contacts = bare.Step();
    benchmark::DoNotOptimize(contacts);
  }
  if (contacts != 2) state.SkipWithError("bare robot is not standing on both feet");
  state.counters["steps/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_BareOdeStep);

// A whole 7 s episode (14,000 steps) of the model from Reset, motors holding a standing pose.
void BM_Episode7s(benchmark::State& state) {
  const bool legacy = state.range(0) != 0;
  Simulation sim(VariantParams(legacy), VariantOptions(legacy));
  const Configuration q = StandingPose(sim.params(), kSpread, kKnee);
  const RobotState start = RobotState::WithMotorsAtJoints(q, Configuration{});
  const int steps = static_cast<int>(std::lround(7.0 / sim.params().time_step));
  for (auto _ : state) {
    sim.Reset(start);
    for (int k = 0; k < steps; ++k) {
      const StepReport r = sim.Step(HoldTorque(sim.sensors(), q.joint, HoldGains{}));
      benchmark::DoNotOptimize(r);
    }
  }
  if (!sim.sensors().contact[0].touching || !sim.sensors().contact[1].touching) {
    state.SkipWithError("robot did not stand");
  }
}
BENCHMARK(BM_Episode7s)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace ramone::sim

BENCHMARK_MAIN();
