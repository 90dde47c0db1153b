#include "sim/model_params.h"

#include <stdexcept>

#include "proto/field_ranges.h"
#include "proto/textproto.h"

namespace ramone::sim {
namespace {

ActuatorParams ActuatorFromProto(ActuatorParams a, const pb::ActuatorParams& p) {
  if (p.has_spring_stiffness()) a.spring_stiffness = p.spring_stiffness();
  if (p.has_spring_damping()) a.spring_damping = p.spring_damping();
  if (p.has_motor_inertia()) a.motor_inertia = p.motor_inertia();
  if (p.has_no_load_speed()) a.no_load_speed = p.no_load_speed();
  if (p.has_motor_power()) a.motor_power = p.motor_power();
  if (p.has_c_lim()) a.c_lim = p.c_lim();
  return a;
}

KneeSpring KneeSpringFromProto(KneeSpring s, const pb::KneeSpringParams& p) {
  if (p.has_stiffness_small()) s.stiffness_small = p.stiffness_small();
  if (p.has_damping_small()) s.damping_small = p.damping_small();
  if (p.has_small_deflection()) s.small_deflection = p.small_deflection();
  if (p.has_sigma()) s.sigma = p.sigma();
  return s;
}

void ActuatorToProto(const ActuatorParams& a, pb::ActuatorParams* p) {
  p->set_spring_stiffness(a.spring_stiffness);
  p->set_spring_damping(a.spring_damping);
  p->set_motor_inertia(a.motor_inertia);
  p->set_no_load_speed(a.no_load_speed);
  p->set_motor_power(a.motor_power);
  p->set_c_lim(a.c_lim);
}

}  // namespace

void Validate(const ModelParams& p) { wire::CheckModel(ToProto(p)); }

ModelParams FromProto(const pb::ModelParams& m) {
  ModelParams p;
  if (m.has_main_body_mass()) p.main_body_mass = m.main_body_mass();
  if (m.has_main_body_inertia()) p.main_body_inertia = m.main_body_inertia();
  if (m.has_main_body_com_above_hip()) p.main_body_com_above_hip = m.main_body_com_above_hip();
  if (m.has_thigh_length()) p.thigh_length = m.thigh_length();
  if (m.has_thigh_mass()) p.thigh_mass = m.thigh_mass();
  if (m.has_thigh_inertia()) p.thigh_inertia = m.thigh_inertia();
  if (m.has_thigh_com_below_hip()) p.thigh_com_below_hip = m.thigh_com_below_hip();
  if (m.has_shank_length()) p.shank_length = m.shank_length();
  if (m.has_shank_mass()) p.shank_mass = m.shank_mass();
  if (m.has_shank_inertia()) p.shank_inertia = m.shank_inertia();
  if (m.has_shank_com_below_knee()) p.shank_com_below_knee = m.shank_com_below_knee();
  if (m.has_foot_radius()) p.foot_radius = m.foot_radius();
  if (m.has_hip_min()) p.hip_min = m.hip_min();
  if (m.has_hip_max()) p.hip_max = m.hip_max();
  if (m.has_knee_min()) p.knee_min = m.knee_min();
  if (m.has_knee_max()) p.knee_max = m.knee_max();
  if (m.has_hip()) p.hip = ActuatorFromProto(p.hip, m.hip());
  if (m.has_knee()) p.knee = ActuatorFromProto(p.knee, m.knee());
  if (m.has_knee_spring()) p.knee_spring = KneeSpringFromProto(p.knee_spring, m.knee_spring());
  if (m.has_gravity()) p.gravity = m.gravity();
  if (m.has_time_step()) p.time_step = m.time_step();
  if (m.has_ground_stiffness()) p.ground_stiffness = m.ground_stiffness();
  if (m.has_ground_damping()) p.ground_damping = m.ground_damping();
  if (m.has_friction()) p.friction = m.friction();
  if (m.has_joint_limits()) p.joint_limits = m.joint_limits();
  if (m.has_ground_contact()) p.ground_contact = m.ground_contact();
  if (m.has_fixed_base()) p.fixed_base = m.fixed_base();
  Validate(p);
  return p;
}

pb::ModelParams ToProto(const ModelParams& p) {
  pb::ModelParams m;
  m.set_main_body_mass(p.main_body_mass);
  m.set_main_body_inertia(p.main_body_inertia);
  m.set_main_body_com_above_hip(p.main_body_com_above_hip);
  m.set_thigh_length(p.thigh_length);
  m.set_thigh_mass(p.thigh_mass);
  m.set_thigh_inertia(p.thigh_inertia);
  m.set_thigh_com_below_hip(p.thigh_com_below_hip);
  m.set_shank_length(p.shank_length);
  m.set_shank_mass(p.shank_mass);
  m.set_shank_inertia(p.shank_inertia);
  m.set_shank_com_below_knee(p.shank_com_below_knee);
  m.set_foot_radius(p.foot_radius);
  m.set_hip_min(p.hip_min);
  m.set_hip_max(p.hip_max);
  m.set_knee_min(p.knee_min);
  m.set_knee_max(p.knee_max);
  ActuatorToProto(p.hip, m.mutable_hip());
  ActuatorToProto(p.knee, m.mutable_knee());
  pb::KneeSpringParams* ks = m.mutable_knee_spring();
  ks->set_stiffness_small(p.knee_spring.stiffness_small);
  ks->set_damping_small(p.knee_spring.damping_small);
  ks->set_small_deflection(p.knee_spring.small_deflection);
  ks->set_sigma(p.knee_spring.sigma);
  m.set_gravity(p.gravity);
  m.set_time_step(p.time_step);
  m.set_ground_stiffness(p.ground_stiffness);
  m.set_ground_damping(p.ground_damping);
  m.set_friction(p.friction);
  m.set_joint_limits(p.joint_limits);
  m.set_ground_contact(p.ground_contact);
  m.set_fixed_base(p.fixed_base);
  return m;
}

ModelParams LoadModelParams(const std::string& path) {
  return FromProto(ReadModelParamsFile(path));
}

pb::ModelParams ReadModelParamsFile(const std::string& path) {
  const std::string text = wire::ReadInputFile(path);
  pb::ModelParams proto;
  const std::string error = wire::ParseTextproto(text, &proto);
  if (!error.empty()) {
    throw std::invalid_argument("model params: cannot parse " + path + ": " + error);
  }
  // An empty file (or comments only) would silently run the defaults.
  if (proto.ByteSizeLong() == 0) {
    throw std::invalid_argument("model params: " + path +
                                " sets no field (empty or comments only)");
  }
  return proto;
}

}  // namespace ramone::sim
