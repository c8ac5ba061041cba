#include "sim/TrajectoryLog.h"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "params/ParamRegistry.h"
#include "sim/Simulation.h"

namespace crawlsim {
namespace {
constexpr std::size_t kFlushBytes = 1 << 16;
constexpr ContactSite kLoggedSites[] = {ContactSite::LeftHand, ContactSite::RightHand, ContactSite::LeftKnee,
                                        ContactSite::RightKnee, ContactSite::LeftFoot, ContactSite::RightFoot};
}  // namespace

std::vector<std::string> TrajectoryLog::columnNames() {
  std::vector<std::string> c = {"t", "torso_x", "torso_y", "torso_z", "torso_roll", "torso_pitch", "torso_yaw"};
  for (auto limb : kLimbNames) {
    c.push_back(std::string(limb) + "_osc_x");
    c.push_back(std::string(limb) + "_osc_y");
    c.push_back(std::string(limb) + "_phase");
  }
  for (auto j : kJointNames) {
    c.push_back(std::string(j) + "_target");
    c.push_back(std::string(j) + "_angle");
    c.push_back(std::string(j) + "_rhythmic");
    c.push_back(std::string(j) + "_discrete");
  }
  for (auto s : kLoggedSites) c.push_back(std::string(kContactSiteNames[index(s)]) + "_contact");
  for (auto s : kLoggedSites) c.push_back(std::string(kContactSiteNames[index(s)]) + "_force");
  for (auto h : {"left_hand", "right_hand"})
    for (auto a : {"_x", "_y", "_z"}) c.push_back(std::string(h) + a);
  // Every live parameter, from the registry, so online changes show in the log.
  for (const auto& spec : paramRegistry()) c.push_back(spec.fullName());
  return c;
}

TrajectoryLog::~TrajectoryLog() { close(); }

void TrajectoryLog::open(const std::string& path) {
  close();
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_) throw std::runtime_error("cannot write " + path);
  const auto cols = columnNames();
  for (std::size_t i = 0; i < cols.size(); ++i) {
    buffer_ += cols[i];
    buffer_ += i + 1 < cols.size() ? ',' : '\n';
  }
  flush();
}

void TrajectoryLog::append(const Simulation& sim) {
  const auto& s = sim.getSensors();
  const auto& ctl = sim.controller();
  auto out = std::back_inserter(buffer_);
  const auto& R = s.torso_rotation;
  // Z-Y-X (yaw, pitch, roll) angles of the torso; pitch > 0 is nose up.
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  const double pitch = std::asin(std::clamp(R(2, 0), -1.0, 1.0));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  fmt::format_to(out, "{:.4f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f}", s.time, s.torso_position.x(),
                 s.torso_position.y(), s.torso_position.z(), roll, pitch, yaw);
  const auto& cpg = ctl.getCpgState();
  for (int l = 0; l < kNumLimbs; ++l)
    fmt::format_to(out, ",{:.6f},{:.6f},{:.5f}", cpg[l].x, cpg[l].y, ctl.calcPhase(limbAt(l)));
  const auto& cmd = ctl.getCommand();
  for (int n = 0; n < kNumJoints; ++n)
    fmt::format_to(out, ",{:.6f},{:.6f},{:.6f},{:.6f}", cmd.target[n], s.q[n], ctl.calcRhythmicTarget(n),
                   ctl.getDiscrete(n));
  for (auto site : kLoggedSites) fmt::format_to(out, ",{}", s.contact[index(site)].touching ? 1 : 0);
  for (auto site : kLoggedSites) fmt::format_to(out, ",{:.3f}", s.contact[index(site)].normal_force);
  for (const auto& p : s.hand_position) fmt::format_to(out, ",{:.6f},{:.6f},{:.6f}", p.x(), p.y(), p.z());
  // The registry's accessor is written for writes; here it is only read.
  auto& params = const_cast<ControllerParams&>(ctl.params());
  for (const auto& spec : paramRegistry()) fmt::format_to(out, ",{:.6g}", spec.ref(params));
  buffer_ += '\n';
  if (buffer_.size() > kFlushBytes) flush();
}

void TrajectoryLog::flush() {
  if (file_ && !buffer_.empty()) {
    std::fwrite(buffer_.data(), 1, buffer_.size(), file_);
    std::fflush(file_);
  }
  buffer_.clear();
}

void TrajectoryLog::close() {
  flush();
  if (file_) std::fclose(file_);
  file_ = nullptr;
}

}  // namespace crawlsim
