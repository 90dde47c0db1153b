#include "sim/simulation.h"

#include <ode/ode.h>
#include <ode/threading_impl.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <stdexcept>

#include "sim/actuator.h"
#include "sim/contacts.h"
#include "sim/electrics.h"

namespace ramone::sim {
namespace {

// Collision shapes besides the feet (they only decide what touches the ground), m.
constexpr double kMainBoxWidth = 0.12;   // along x
constexpr double kMainBoxHeight = 0.30;  // along the body's up axis
constexpr double kMainBoxDepth = 0.10;   // along z
constexpr double kMainBoxBelowHip = 0.03;
constexpr double kThighRadius = 0.02;
constexpr double kShankRadius = 0.015;
constexpr double kShankEndAboveFoot = 0.03;  // the shank capsule stops short of the foot

// Bounds of a sane state (Simulation's contract): m, m/s, rad/s.
constexpr double kMaxPosition = 1e3;
constexpr double kMaxSpeed = 1e3;
constexpr double kMaxRate = 1e4;

constexpr int kNumGeoms = 7;  // main box, 2 thigh capsules, 2 shank capsules, 2 feet
constexpr int kMaxContactsPerGeom = 4;
constexpr int kMaxContacts = kNumGeoms * kMaxContactsPerGeom;
// Fixed-bound re-solves of a step before the frictionless last resort, and of that.
constexpr int kFixedBoundPasses = 4;
constexpr int kLastResortPasses = 2;

std::once_flag ode_init_once;

double WrapAngle(double a) { return std::remainder(a, 2.0 * M_PI); }

// Pitch of a body held in the plane: its rotation about z.
double BodyAngle(dBodyID body) {
  const dReal* q = dBodyGetQuaternion(body);
  return 2.0 * std::atan2(q[3], q[0]);
}

void SetBodyState(dBodyID body, const BodyState& s) {
  dBodySetPosition(body, s.position.x, s.position.y, 0.0);
  dQuaternion q = {std::cos(0.5 * s.angle), 0.0, 0.0, std::sin(0.5 * s.angle)};
  dBodySetQuaternion(body, q);
  dBodySetLinearVel(body, s.velocity.x, s.velocity.y, 0.0);
  dBodySetAngularVel(body, 0.0, 0.0, s.angular_velocity);
  dBodySetForce(body, 0.0, 0.0, 0.0);
  dBodySetTorque(body, 0.0, 0.0, 0.0);
}

// A capsule geom lying along the body's y axis (ODE capsules lie along z).
dGeomID CreateYCapsule(dBodyID body, double radius, double length, double offset_y) {
  dGeomID g = dCreateCapsule(nullptr, radius, length);
  dGeomSetBody(g, body);
  dMatrix3 r;
  dRFromAxisAndAngle(r, 1.0, 0.0, 0.0, M_PI / 2.0);
  dGeomSetOffsetRotation(g, r);
  dGeomSetOffsetPosition(g, 0.0, offset_y, 0.0);
  return g;
}

bool AllFinite(const ActuatorArray& a) {
  for (double v : a) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

bool Finite(const Configuration& c) {
  return std::isfinite(c.x) && std::isfinite(c.y) && std::isfinite(c.pitch) && AllFinite(c.joint);
}

bool AllBelow(const ActuatorArray& a, double bound) {
  for (double v : a) {
    if (!(std::abs(v) < bound)) return false;
  }
  return true;
}

// Finite and inside the range ODE can still integrate (a state beyond it is diverging).
bool Sane(const Configuration& q, const Configuration& q_dot, const ActuatorArray& motor,
          const ActuatorArray& motor_rate) {
  return Finite(q) && std::abs(q.x) < kMaxPosition && std::abs(q.y) < kMaxPosition &&
         Finite(q_dot) && std::abs(q_dot.x) < kMaxSpeed && std::abs(q_dot.y) < kMaxSpeed &&
         std::abs(q_dot.pitch) < kMaxRate && AllBelow(q_dot.joint, kMaxRate) &&
         AllBelow(motor, kMaxPosition) && AllBelow(motor_rate, kMaxRate);
}

}  // namespace

struct Simulation::World {
  dWorldID world = nullptr;
  // ODE's default stepper threading is one process-wide object; a world of its own keeps
  // Simulations on different threads apart.
  dThreadingImplementationID threading = nullptr;
  dJointGroupID contact_group = nullptr;
  dGeomID ground = nullptr;
  std::array<dBodyID, kNumBodies> bodies{};
  std::array<dJointID, kNumBodies> planes{};  // legacy configuration only
  // The model: ball joints (three rows each; the planar reset holds the rest) with the joint
  // limits on one-axis angular motors. The legacy configuration: hinges about z.
  std::array<dJointID, kNumActuators> joints{};
  std::array<dJointID, kNumActuators> stops{};  // null without joint limits or in legacy
  std::array<dBodyID, kNumActuators> child{};
  std::array<dBodyID, kNumActuators> parent{};
  dJointID fixed = nullptr;
  std::array<dGeomID, kNumGeoms> geoms{};
  std::array<Body, kNumGeoms> geom_body{};
  std::array<int, kNumGeoms> geom_foot{};  // leg index for feet, -1 otherwise
  // Farthest point of each geom from its body's origin (COM), m: a geom whose body is higher
  // than this above the ground cannot touch it, and is not collided.
  std::array<double, kNumGeoms> geom_reach{};
  SoftContact soft;

  // Ground contacts of the current pose (found after every step and at Reset).
  std::array<dContactGeom, kMaxContacts> contacts{};
  std::array<int, kMaxContacts> contact_geom{};
  std::array<dJointFeedback, kMaxContacts> feedback{};
  int num_contacts = 0;
  std::array<double, kMaxContacts> bound{};  // fixed friction bounds of a re-solve, N

  // Body states at the start of a step, for re-solving it.
  struct Saved {
    dReal pos[3], quat[4], vel[3], omega[3];
  };
  std::array<Saved, kNumBodies> saved{};
  long friction_resolves = 0;
  long friction_removed = 0;

  ActuatorArray phi{};
  ActuatorArray phi_dot{};
  EnergyAccount energy;
  bool non_finite = false;

  ~World() {
    for (dGeomID g : geoms) {
      if (g != nullptr) dGeomDestroy(g);
    }
    if (ground != nullptr) dGeomDestroy(ground);
    if (contact_group != nullptr) dJointGroupDestroy(contact_group);
    if (world != nullptr) dWorldDestroy(world);  // destroys bodies and joints
    if (threading != nullptr) dThreadingFreeImplementation(threading);
  }
};

Simulation::Simulation(const ModelParams& params, const SimOptions& options)
    : params_(params), options_(options), world_(new World) {
  Validate(params_);
  std::call_once(ode_init_once, [] { dInitODE2(0); });
  dAllocateODEDataForThread(dAllocateMaskAll);

  World& w = *world_;
  const ModelParams& p = params_;
  w.world = dWorldCreate();
  w.threading = dThreadingAllocateSelfThreadedImplementation();
  if (w.threading == nullptr)
    throw std::runtime_error("dThreadingAllocateSelfThreadedImplementation failed");
  dWorldSetStepThreadingImplementation(w.world, dThreadingImplementationGetFunctions(w.threading),
                                       w.threading);
  dWorldSetGravity(w.world, 0.0, -p.gravity, 0.0);
  dWorldSetERP(w.world, 0.2);
  dWorldSetCFM(w.world, 1e-9);
  w.contact_group = dJointGroupCreate(0);
  w.ground = dCreatePlane(nullptr, 0.0, 1.0, 0.0, 0.0);
  w.soft = ErpCfm(p.ground_stiffness, p.ground_damping, p.time_step);

  // Bodies, built in the zero configuration so that every hinge angle starts at 0.
  const double masses[kNumBodies] = {p.main_body_mass, p.thigh_mass, p.shank_mass, p.thigh_mass,
                                     p.shank_mass};
  const double inertias[kNumBodies] = {p.main_body_inertia, p.thigh_inertia, p.shank_inertia,
                                       p.thigh_inertia, p.shank_inertia};
  Configuration zero;
  zero.y = 1.0;
  const auto zero_states = BodyStates(p, zero, Configuration{});
  for (int i = 0; i < kNumBodies; ++i) {
    w.bodies[i] = dBodyCreate(w.world);
    dMass m;
    dMassSetParameters(&m, masses[i], 0.0, 0.0, 0.0, inertias[i], inertias[i], inertias[i], 0.0,
                       0.0, 0.0);
    dBodySetMass(w.bodies[i], &m);
    SetBodyState(w.bodies[i], zero_states[i]);
    // Plane2D joints only in the legacy configuration: the after-step planar reset holds the
    // plane (see the class comment).
    if (!options_.legacy_constraints) continue;
    if (i == kMainBodyIndex && p.fixed_base) continue;
    w.planes[i] = dJointCreatePlane2D(w.world, nullptr);
    dJointAttach(w.planes[i], w.bodies[i], nullptr);
  }
  if (p.fixed_base) {
    w.fixed = dJointCreateFixed(w.world, nullptr);
    dJointAttach(w.fixed, w.bodies[kMainBodyIndex], nullptr);
    dJointSetFixed(w.fixed);
  }

  // Joints attach (child, parent) so that the angle is child minus parent, counter-clockwise.
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const LegPoints pts = LegGeometry(p, zero, leg);
    const int hip = ActuatorIndex(leg, kHip);
    const int knee = ActuatorIndex(leg, kKnee);
    w.child[hip] = w.bodies[ThighIndex(leg)];
    w.parent[hip] = w.bodies[kMainBodyIndex];
    w.child[knee] = w.bodies[ShankIndex(leg)];
    w.parent[knee] = w.bodies[ThighIndex(leg)];
    const Vec2 anchors[2] = {pts.hip, pts.knee};
    const double lo[2] = {p.hip_min, p.knee_min};
    const double hi[2] = {p.hip_max, p.knee_max};
    for (int j : {hip, knee}) {
      const Vec2& anchor = anchors[j % 2];
      if (options_.legacy_constraints) {
        w.joints[j] = dJointCreateHinge(w.world, nullptr);
        dJointAttach(w.joints[j], w.child[j], w.parent[j]);
        dJointSetHingeAnchor(w.joints[j], anchor.x, anchor.y, 0.0);
        dJointSetHingeAxis(w.joints[j], 0.0, 0.0, 1.0);
        if (p.joint_limits) {
          dJointSetHingeParam(w.joints[j], dParamLoStop, lo[j % 2]);
          dJointSetHingeParam(w.joints[j], dParamHiStop, hi[j % 2]);
          dJointSetHingeParam(w.joints[j], dParamBounce, 0.0);
        }
        continue;
      }
      w.joints[j] = dJointCreateBall(w.world, nullptr);
      dJointAttach(w.joints[j], w.child[j], w.parent[j]);
      dJointSetBallAnchor(w.joints[j], anchor.x, anchor.y, 0.0);
      if (!p.joint_limits) continue;
      // The hinge's limit law on an angular motor about z: ODE's joint-limit rows (the same
      // dxJointLimitMotor, stop ERP and CFM as a hinge's), with the angle given before each solve
      // (user mode), and no rows while the joint is inside its range.
      w.stops[j] = dJointCreateAMotor(w.world, nullptr);
      dJointAttach(w.stops[j], w.child[j], w.parent[j]);
      dJointSetAMotorMode(w.stops[j], dAMotorUser);
      dJointSetAMotorNumAxes(w.stops[j], 1);
      dJointSetAMotorAxis(w.stops[j], 0, 1, 0.0, 0.0, 1.0);
      dJointSetAMotorParam(w.stops[j], dParamLoStop, lo[j % 2]);
      dJointSetAMotorParam(w.stops[j], dParamHiStop, hi[j % 2]);
      dJointSetAMotorParam(w.stops[j], dParamBounce, 0.0);
    }
  }

  // Collision geoms; offsets are relative to each body's COM.
  w.geoms[0] = dCreateBox(nullptr, kMainBoxWidth, kMainBoxHeight, kMainBoxDepth);
  dGeomSetBody(w.geoms[0], w.bodies[kMainBodyIndex]);
  dGeomSetOffsetPosition(w.geoms[0], 0.0,
                         0.5 * kMainBoxHeight - kMainBoxBelowHip - p.main_body_com_above_hip, 0.0);
  w.geom_body[0] = Body::kMainBody;
  w.geom_foot[0] = -1;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const int thigh_geom = 1 + 3 * leg;
    const int shank_geom = 2 + 3 * leg;
    const int foot_geom = 3 + 3 * leg;
    w.geoms[thigh_geom] = CreateYCapsule(w.bodies[ThighIndex(leg)], kThighRadius, p.thigh_length,
                                         p.thigh_com_below_hip - 0.5 * p.thigh_length);
    const double shank_len = p.shank_length - kShankEndAboveFoot;
    w.geoms[shank_geom] = CreateYCapsule(w.bodies[ShankIndex(leg)], kShankRadius, shank_len,
                                         p.shank_com_below_knee - 0.5 * shank_len);
    w.geoms[foot_geom] = dCreateSphere(nullptr, p.foot_radius);
    dGeomSetBody(w.geoms[foot_geom], w.bodies[ShankIndex(leg)]);
    dGeomSetOffsetPosition(w.geoms[foot_geom], 0.0, p.shank_com_below_knee - p.shank_length, 0.0);
    w.geom_body[thigh_geom] = leg == 0 ? Body::kThigh0 : Body::kThigh1;
    w.geom_body[shank_geom] = leg == 0 ? Body::kShank0 : Body::kShank1;
    w.geom_body[foot_geom] = w.geom_body[shank_geom];
    w.geom_foot[thigh_geom] = -1;
    w.geom_foot[shank_geom] = -1;
    w.geom_foot[foot_geom] = leg;
  }

  for (int g = 0; g < kNumGeoms; ++g) {
    const dReal* off = dGeomGetOffsetPosition(w.geoms[g]);
    double extent = 0.0;
    switch (dGeomGetClass(w.geoms[g])) {
      case dBoxClass: {
        dVector3 sides;
        dGeomBoxGetLengths(w.geoms[g], sides);
        extent = 0.5 * std::sqrt(sides[0] * sides[0] + sides[1] * sides[1] + sides[2] * sides[2]);
        break;
      }
      case dCapsuleClass: {
        dReal radius = 0.0, length = 0.0;
        dGeomCapsuleGetParams(w.geoms[g], &radius, &length);
        extent = radius + 0.5 * length;
        break;
      }
      default:
        extent = dGeomSphereGetRadius(w.geoms[g]);
    }
    w.geom_reach[g] = std::sqrt(off[0] * off[0] + off[1] * off[1] + off[2] * off[2]) + extent;
  }

  // A valid state from the start: standing straight with the feet on the ground.
  Configuration stand;
  stand.y = HipHeightForFootOnGround(p, stand, 0);
  Reset(RobotState::WithMotorsAtJoints(stand, Configuration{}));
}

Simulation::~Simulation() = default;

void Simulation::Reset(const RobotState& s) {
  external_force_x_ = 0.0;
  if (!Sane(s.q, s.q_dot, s.motor, s.motor_rate)) {
    throw std::invalid_argument(
        "Simulation::Reset: state is not finite or out of range (|x|, |y|, |angle| < 1e3, "
        "|speed| < 1e3 m/s, |rate| < 1e4 rad/s)");
  }
  World& w = *world_;
  const auto states = BodyStates(params_, s.q, s.q_dot);
  for (int i = 0; i < kNumBodies; ++i) SetBodyState(w.bodies[i], states[i]);
  if (w.fixed != nullptr) dJointSetFixed(w.fixed);
  dJointGroupEmpty(w.contact_group);
  w.phi = s.motor;
  w.phi_dot = s.motor_rate;
  w.energy.Reset();
  w.non_finite = false;
  w.num_contacts = 0;
  w.friction_resolves = 0;
  w.friction_removed = 0;
  sensors_ = Sensors{};
  sensors_.motor_torque = {};
  UpdateSensors();
  for (auto& c : sensors_.contact) c.force = Vec2{};
  x0_ = sensors_.q.x;
}

StepReport Simulation::Step(const ActuatorArray& u) {
  StepReport report;
  World& w = *world_;
  if (w.non_finite) {
    report.non_finite = true;
    return report;
  }
  const double h = params_.time_step;

  // Motor limits and series springs; the spring torque acts on the joint and the motor alike.
  ActuatorArray u_applied{};
  ActuatorArray tau_s{};
  for (int i = 0; i < kNumActuators; ++i) {
    const bool hip = i % 2 == kHip;
    const ActuatorParams& a = hip ? params_.hip : params_.knee;
    bool limited = false;
    u_applied[i] = LimitTorque(a, std::isfinite(u[i]) ? u[i] : 0.0, w.phi_dot[i], &limited);
    report.torque_limited = report.torque_limited || limited || !std::isfinite(u[i]);
    const double alpha = sensors_.q.joint[i];
    const double alpha_dot = sensors_.q_dot.joint[i];
    tau_s[i] =
        hip ? SpringTorque(a, w.phi[i], w.phi_dot[i], alpha, alpha_dot)
            : KneeSpringTorque(a, params_.knee_spring, w.phi[i], w.phi_dot[i], alpha, alpha_dot);
  }

  // The step, solved again with fixed friction bounds while a contact breaks |Fx| <= mu Fy.
  const bool check = !options_.legacy_constraints && w.num_contacts > 0 && params_.friction > 0.0;
  if (check) {
    for (int i = 0; i < kNumBodies; ++i) {
      World::Saved& sv = w.saved[i];
      const dReal* pos = dBodyGetPosition(w.bodies[i]);
      const dReal* quat = dBodyGetQuaternion(w.bodies[i]);
      const dReal* vel = dBodyGetLinearVel(w.bodies[i]);
      const dReal* omega = dBodyGetAngularVel(w.bodies[i]);
      std::copy(pos, pos + 3, sv.pos);
      std::copy(quat, quat + 4, sv.quat);
      std::copy(vel, vel + 3, sv.vel);
      std::copy(omega, omega + 3, sv.omega);
    }
  }
  SolveStep(tau_s, nullptr);
  if (check) {
    auto any_violated = [&] {
      for (int c = 0; c < w.num_contacts; ++c) {
        if (FrictionViolated(c)) return true;
      }
      return false;
    };
    bool first = true;
    for (int pass = 0; pass < kFixedBoundPasses + kLastResortPasses && any_violated(); ++pass) {
      const bool last_resort = pass >= kFixedBoundPasses;
      for (int c = 0; c < w.num_contacts; ++c) {
        const double allowed = params_.friction * std::max(0.0, w.feedback[c].f1[1]);
        // Bounds never grow from one solve to the next (the first from the Approx1 solve).
        w.bound[c] = first ? allowed : std::min(w.bound[c], allowed);
        if (last_resort && FrictionViolated(c)) w.bound[c] = 0.0;
      }
      first = false;
      for (int i = 0; i < kNumBodies; ++i) {
        const World::Saved& sv = w.saved[i];
        dBodySetPosition(w.bodies[i], sv.pos[0], sv.pos[1], sv.pos[2]);
        dBodySetQuaternion(w.bodies[i], sv.quat);
        dBodySetLinearVel(w.bodies[i], sv.vel[0], sv.vel[1], sv.vel[2]);
        dBodySetAngularVel(w.bodies[i], sv.omega[0], sv.omega[1], sv.omega[2]);
      }
      SolveStep(tau_s, w.bound.data());
      if (pass == 0) ++w.friction_resolves;
      if (pass == kFixedBoundPasses) ++w.friction_removed;
    }
  }

  // Contact forces of this step, per foot.
  for (auto& fc : sensors_.contact) fc.force = Vec2{};
  for (int c = 0; c < w.num_contacts; ++c) {
    const int leg = w.geom_foot[w.contact_geom[c]];
    if (leg < 0) continue;
    sensors_.contact[leg].force.x += w.feedback[c].f1[0];
    sensors_.contact[leg].force.y += w.feedback[c].f1[1];
  }

  // Motor sides (semi-implicit Euler) and the energy account with the work u dphi / h.
  for (int i = 0; i < kNumActuators; ++i) {
    const ActuatorParams& a = (i % 2 == kHip) ? params_.hip : params_.knee;
    StepMotor(a, u_applied[i], tau_s[i], h, &w.phi[i], &w.phi_dot[i]);
  }
  const double power = ElectricalPower(params_, u_applied, w.phi_dot);
  w.energy.Add(power, h);

  // Keep every body in the plane: z position and velocity, roll and yaw.
  for (dBodyID b : w.bodies) {
    if (!options_.legacy_constraints) {  // (a no-op skipped: the values are already planar)
      const dReal* pos = dBodyGetPosition(b);
      if (pos[2] != 0.0) dBodySetPosition(b, pos[0], pos[1], 0.0);
      const dReal* vel = dBodyGetLinearVel(b);
      if (vel[2] != 0.0) dBodySetLinearVel(b, vel[0], vel[1], 0.0);
    }
    const dReal* q = dBodyGetQuaternion(b);
    const double norm = std::hypot(q[0], q[3]);
    if (norm > 0.0 && std::isfinite(norm)) {
      dQuaternion planar = {q[0] / norm, 0.0, 0.0, q[3] / norm};
      dBodySetQuaternion(b, planar);
    }
    const dReal* omega = dBodyGetAngularVel(b);
    if (omega[0] != 0.0 || omega[1] != 0.0) dBodySetAngularVel(b, 0.0, 0.0, omega[2]);
  }

  sensors_.time += h;
  sensors_.motor_torque = u_applied;
  sensors_.spring_torque = tau_s;
  sensors_.electrical_power = power;
  UpdateSensors();
  if (w.non_finite) report.non_finite = true;
  // Anything but a foot on the ground in the new pose is a fall.
  for (int c = 0; c < w.num_contacts; ++c) {
    const int g = w.contact_geom[c];
    if (w.geom_foot[g] < 0) {
      report.illegal_contact = true;
      report.illegal_body = w.geom_body[g];
      break;
    }
  }
  return report;
}

void Simulation::SolveStep(const ActuatorArray& tau_s, const double* bounds) {
  World& w = *world_;
  // Joint torques act on child and parent in opposite directions about z; the stops get the
  // joint angles of the pose this step starts from.
  for (int i = 0; i < kNumActuators; ++i) {
    dBodyAddTorque(w.child[i], 0.0, 0.0, tau_s[i]);
    dBodyAddTorque(w.parent[i], 0.0, 0.0, -tau_s[i]);
    // sensors_.q.joint is that pose's angle (UpdateSensors; a re-solve restores the same pose).
    if (w.stops[i] != nullptr) dJointSetAMotorAngle(w.stops[i], 0, sensors_.q.joint[i]);
  }
  // Ground contacts found for the current pose become soft contact joints for this step.
  for (int c = 0; c < w.num_contacts; ++c) {
    const int g = w.contact_geom[c];
    dContact contact{};
    contact.geom = w.contacts[c];
    contact.surface.mode = dContactSoftERP | dContactSoftCFM | dContactFDir1;
    if (bounds == nullptr) {
      contact.surface.mode |= dContactApprox1;
      contact.surface.mu = params_.friction;
    } else {
      contact.surface.mu = bounds[c];  // a force, N, without Approx1
    }
    if (!options_.legacy_constraints) contact.surface.mode |= dContactMu2;  // mu2 = 0: no z row
    contact.surface.soft_erp = w.soft.erp;
    contact.surface.soft_cfm = w.soft.cfm;
    contact.fdir1[0] = 1.0;
    dJointID j = dJointCreateContact(w.world, w.contact_group, &contact);
    dJointAttach(j, dGeomGetBody(w.geoms[g]), nullptr);
    dJointSetFeedback(j, &w.feedback[c]);
  }
  // An external horizontal force on the main body (a push), at its COM; ODE clears the force
  // accumulators after each step, so every solve of this step gets it once.
  if (external_force_x_ != 0.0) dBodyAddForce(w.bodies[kMainBodyIndex], external_force_x_, 0, 0);
  dWorldStep(w.world, params_.time_step);
  dJointGroupEmpty(w.contact_group);
}

bool Simulation::FrictionViolated(int c) const {
  const dJointFeedback& f = world_->feedback[c];
  const double allowed = params_.friction * std::max(0.0, static_cast<double>(f.f1[1]));
  return std::abs(f.f1[0]) > allowed + kFrictionTolerance * (1.0 + allowed);
}

long Simulation::friction_resolves() const { return world_->friction_resolves; }
long Simulation::friction_removed() const { return world_->friction_removed; }

void Simulation::UpdateSensors() {
  World& w = *world_;
  const ModelParams& p = params_;
  Sensors& s = sensors_;

  double angle[kNumBodies];
  double rate[kNumBodies];
  for (int i = 0; i < kNumBodies; ++i) {
    angle[i] = BodyAngle(w.bodies[i]);
    rate[i] = dBodyGetAngularVel(w.bodies[i])[2];
  }
  // Hip point: main body COM minus the COM offset, and its velocity.
  const dReal* com = dBodyGetPosition(w.bodies[kMainBodyIndex]);
  const dReal* v = dBodyGetLinearVel(w.bodies[kMainBodyIndex]);
  const double rx = -p.main_body_com_above_hip * std::sin(angle[kMainBodyIndex]);
  const double ry = p.main_body_com_above_hip * std::cos(angle[kMainBodyIndex]);
  const double w_main = rate[kMainBodyIndex];
  s.q.x = com[0] - rx;
  s.q.y = com[1] - ry;
  s.q.pitch = WrapAngle(angle[kMainBodyIndex]);
  s.q_dot.x = v[0] + w_main * ry;
  s.q_dot.y = v[1] - w_main * rx;
  s.q_dot.pitch = w_main;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const int hip = ActuatorIndex(leg, kHip);
    const int knee = ActuatorIndex(leg, kKnee);
    s.q.joint[hip] = WrapAngle(angle[ThighIndex(leg)] - angle[kMainBodyIndex]);
    s.q.joint[knee] = WrapAngle(angle[ShankIndex(leg)] - angle[ThighIndex(leg)]);
    s.q_dot.joint[hip] = rate[ThighIndex(leg)] - rate[kMainBodyIndex];
    s.q_dot.joint[knee] = rate[ShankIndex(leg)] - rate[ThighIndex(leg)];
    const dReal* foot = dGeomGetPosition(w.geoms[3 + 3 * leg]);
    s.foot[leg] = Vec2{foot[0], foot[1]};
  }
  s.motor = w.phi;
  s.motor_rate = w.phi_dot;

  if (!Sane(s.q, s.q_dot, s.motor, s.motor_rate)) {
    w.non_finite = true;
    w.num_contacts = 0;
    return;
  }

  // Ground contacts of the new pose: robot geoms against the plane only (no self-collision).
  w.num_contacts = 0;
  for (auto& c : s.contact) {
    c.touching = false;
    c.penetration = 0.0;
  }
  if (!p.ground_contact) return;
  for (int g = 0; g < kNumGeoms; ++g) {
    // Out of reach of the ground: dCollide would find nothing.
    if (dBodyGetPosition(dGeomGetBody(w.geoms[g]))[1] - w.geom_reach[g] > 1e-6) continue;
    dContactGeom* out = &w.contacts[w.num_contacts];
    const int n = dCollide(w.geoms[g], w.ground, kMaxContactsPerGeom, out, sizeof(dContactGeom));
    for (int k = 0; k < n; ++k) {
      w.contact_geom[w.num_contacts + k] = g;
      const int leg = w.geom_foot[g];
      if (leg >= 0) {
        FootContact& fc = s.contact[leg];
        fc.touching = true;
        fc.point = Vec2{out[k].pos[0], out[k].pos[1]};
        fc.penetration = std::max(fc.penetration, static_cast<double>(out[k].depth));
      }
    }
    w.num_contacts += n;
  }
}

double Simulation::energy() const { return world_->energy.energy(); }

RobotState Simulation::state() const {
  RobotState r;
  r.q = sensors_.q;
  r.q_dot = sensors_.q_dot;
  r.motor = sensors_.motor;
  r.motor_rate = sensors_.motor_rate;
  return r;
}

std::array<BodyState, kNumBodies> Simulation::bodies() const {
  std::array<BodyState, kNumBodies> out{};
  for (int i = 0; i < kNumBodies; ++i) {
    dBodyID b = world_->bodies[i];
    const dReal* pos = dBodyGetPosition(b);
    const dReal* vel = dBodyGetLinearVel(b);
    out[i] = BodyState{Vec2{pos[0], pos[1]}, BodyAngle(b), Vec2{vel[0], vel[1]},
                       dBodyGetAngularVel(b)[2]};
  }
  return out;
}

double Simulation::MaxOutOfPlane() const {
  double worst = 0.0;
  for (dBodyID b : world_->bodies) {
    const dReal* pos = dBodyGetPosition(b);
    const dReal* vel = dBodyGetLinearVel(b);
    const dReal* r = dBodyGetRotation(b);  // row-major 3x4
    // A pure z rotation has r[2] = r[6] = r[8] = r[9] = 0 (sines of roll and yaw terms).
    worst = std::max({worst, std::abs(pos[2]), std::abs(vel[2]), std::abs(r[2]), std::abs(r[6]),
                      std::abs(r[8]), std::abs(r[9])});
  }
  return worst;
}

double Simulation::MechanicalEnergy() const {
  const ModelParams& p = params_;
  const double masses[kNumBodies] = {p.main_body_mass, p.thigh_mass, p.shank_mass, p.thigh_mass,
                                     p.shank_mass};
  const double inertias[kNumBodies] = {p.main_body_inertia, p.thigh_inertia, p.shank_inertia,
                                       p.thigh_inertia, p.shank_inertia};
  const auto b = bodies();
  double e = 0.0;
  for (int i = 0; i < kNumBodies; ++i) {
    const double v2 = b[i].velocity.x * b[i].velocity.x + b[i].velocity.y * b[i].velocity.y;
    e += 0.5 * masses[i] * v2 + 0.5 * inertias[i] * b[i].angular_velocity * b[i].angular_velocity +
         masses[i] * p.gravity * b[i].position.y;
  }
  for (int i = 0; i < kNumActuators; ++i) {
    const bool hip = i % 2 == kHip;
    const ActuatorParams& a = hip ? p.hip : p.knee;
    const double d = sensors_.q.joint[i] - sensors_.motor[i];
    e += (hip ? SpringPotential(a, d) : KneeSpringPotential(a, p.knee_spring, d)) +
         0.5 * a.motor_inertia * sensors_.motor_rate[i] * sensors_.motor_rate[i];
  }
  return e;
}

}  // namespace ramone::sim
