#include "sim/trace_writer.h"

#include <stdexcept>

#include "sim/kinematics.h"

namespace ramone::sim {
namespace {

const char* const kBodyNames[kNumBodies] = {"main", "thigh0", "shank0", "thigh1", "shank1"};
const char* const kActuatorNames[kNumActuators] = {"l0_hip", "l0_knee", "l1_hip", "l1_knee"};

}  // namespace

TraceWriter::TraceWriter(const std::string& path) : path_(path) {
  file_ = std::fopen(path.c_str(), "w");
  if (file_ == nullptr) throw std::runtime_error("trace: cannot open " + path + " for writing");
  std::fprintf(file_, "t");
  for (const char* b : kBodyNames) {
    std::fprintf(file_, ",%s_x,%s_y,%s_angle,%s_vx,%s_vy,%s_w", b, b, b, b, b, b);
  }
  std::fprintf(file_, ",hip_x,hip_y,pitch");
  for (const char* a : kActuatorNames) {
    std::fprintf(file_, ",alpha_%s,phi_%s,tau_s_%s,u_%s", a, a, a, a);
  }
  for (int leg = 0; leg < kNumLegs; ++leg) {
    std::fprintf(file_, ",knee%d_x,knee%d_y,foot%d_x,foot%d_y,contact%d,contact%d_x,fx%d,fy%d", leg,
                 leg, leg, leg, leg, leg, leg, leg);
  }
  std::fprintf(file_, ",p_el,energy,illegal\n");
}

TraceWriter::~TraceWriter() {
  if (file_ != nullptr) std::fclose(file_);
}

void TraceWriter::Write(const Simulation& sim, const StepReport& report) {
  if (file_ == nullptr) throw std::runtime_error("trace: " + path_ + " is closed");
  const Sensors& s = sim.sensors();
  std::fprintf(file_, "%.6f", s.time);
  for (const BodyState& b : sim.bodies()) {
    std::fprintf(file_, ",%.7g,%.7g,%.7g,%.7g,%.7g,%.7g", b.position.x, b.position.y, b.angle,
                 b.velocity.x, b.velocity.y, b.angular_velocity);
  }
  std::fprintf(file_, ",%.7g,%.7g,%.7g", s.q.x, s.q.y, s.q.pitch);
  for (int i = 0; i < kNumActuators; ++i) {
    std::fprintf(file_, ",%.7g,%.7g,%.7g,%.7g", s.q.joint[i], s.motor[i], s.spring_torque[i],
                 s.motor_torque[i]);
  }
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const Vec2 knee = LegGeometry(sim.params(), s.q, leg).knee;
    std::fprintf(file_, ",%.7g,%.7g,%.7g,%.7g,%d,%.7g,%.7g,%.7g", knee.x, knee.y, s.foot[leg].x,
                 s.foot[leg].y, s.contact[leg].touching ? 1 : 0, s.contact[leg].point.x,
                 s.contact[leg].force.x, s.contact[leg].force.y);
  }
  std::fprintf(file_, ",%.7g,%.7g,%d\n", s.electrical_power, sim.energy(),
               report.illegal_contact ? 1 : 0);
  if (std::ferror(file_)) throw std::runtime_error("trace: write error on " + path_);
}

void TraceWriter::Close() {
  if (file_ == nullptr) return;
  const bool failed = std::ferror(file_) != 0;
  const bool close_failed = std::fclose(file_) != 0;
  file_ = nullptr;
  if (failed || close_failed) throw std::runtime_error("trace: write error on " + path_);
}

}  // namespace ramone::sim
