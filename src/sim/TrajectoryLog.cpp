#include "sim/TrajectoryLog.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>

#include "params/ParamRegistry.h"
#include "sim/Simulation.h"

namespace crawlsim {
namespace {
constexpr std::size_t kFlushBytes = 1 << 16;

// ",<v>" as printf's "%.*f" (fixed) or "%.*g" (general) writes it. std::to_chars parses no
// format string and reads no locale: a row of ~115 numbers costs a third of what
// fmt::format_to did (bench/RESULTS.md).
void appendNumber(std::string& out, double v, std::chars_format how, int precision) {
  char buf[128];
  buf[0] = ',';
  const auto r = std::to_chars(buf + 1, buf + sizeof buf, v, how, precision);
  if (r.ec == std::errc{}) {
    out.append(buf, r.ptr);
  } else {  // |v| too large for the buffer in fixed notation: a diverged run's last row
    out += ',';
    fmt::format_to(std::back_inserter(out), "{:.{}g}", v, precision);
  }
}
// ",<v>" as appendNumber(v, fixed, digits) writes it, for digits <= 6, without its general
// algorithm where the answer is certain: v * 10^digits rounded to the nearest integer is
// the correctly rounded fixed decimal of v unless the product lies within its own rounding
// error (|p| 2^-52) of a half; those, and |p| >= 1e15, NaN and inf, go to std::to_chars.
// A negative v (-0 too) keeps its sign even when it rounds to zero, as to_chars does.
void appendFixed(std::string& out, double v, int digits) {
  static constexpr double kScale[] = {1, 10, 100, 1e3, 1e4, 1e5, 1e6};
  const double a = std::abs(v) * kScale[digits];
  if (!(a < 1e15)) return appendNumber(out, v, std::chars_format::fixed, digits);
  const double whole = std::floor(a), frac = a - whole;
  if (std::abs(frac - 0.5) <= a * 0x1p-52 + 0x1p-60) return appendNumber(out, v, std::chars_format::fixed, digits);
  auto n = static_cast<std::uint64_t>(whole) + (frac > 0.5 ? 1 : 0);
  char buf[32];
  char* end = buf + sizeof buf;
  char* p = end;
  for (int d = 0; d < digits; ++d, n /= 10) *--p = static_cast<char>('0' + n % 10);
  if (digits > 0) *--p = '.';
  do *--p = static_cast<char>('0' + n % 10); while (n /= 10);
  if (std::signbit(v)) *--p = '-';
  *--p = ',';
  out.append(p, end);
}
constexpr ContactSite kLoggedSites[] = {ContactSite::LeftHand, ContactSite::RightHand, ContactSite::LeftKnee,
                                        ContactSite::RightKnee, ContactSite::LeftFoot, ContactSite::RightFoot};
}  // namespace

void TrajectoryLog::onStep(const Simulation& sim, const std::vector<ReachEvent>&) {
  // Row k at the first step n with n >= k * every_steps_ (1e-9: a whole ratio stays exact).
  const auto row = [this](long n) { return std::floor(static_cast<double>(n) / every_steps_ + 1e-9); };
  const long n = sim.getStepCount();
  if (row(n) > row(n - 1)) append(sim);
}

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
  const auto& R = s.torso_rotation;
  // Z-Y-X (yaw, pitch, roll) angles of the torso; pitch > 0 is nose up.
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  const double pitch = std::asin(std::clamp(R(2, 0), -1.0, 1.0));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  // The time first, without a leading comma.
  char t[64];
  buffer_.append(t, std::to_chars(t, t + sizeof t, s.time, std::chars_format::fixed, 4).ptr);
  for (double v : {s.torso_position.x(), s.torso_position.y(), s.torso_position.z(), roll, pitch, yaw})
    appendFixed(buffer_, v, 6);
  const auto& cpg = ctl.getCpgState();
  for (int l = 0; l < kNumLimbs; ++l) {
    appendFixed(buffer_, cpg[l].x, 6);
    appendFixed(buffer_, cpg[l].y, 6);
    appendFixed(buffer_, ctl.calcPhase(limbAt(l)), 5);
  }
  const auto& cmd = ctl.getCommand();
  for (int n = 0; n < kNumJoints; ++n)
    for (double v : {cmd.target[n], s.q[n], ctl.calcRhythmicTarget(n), ctl.getDiscrete(n)}) appendFixed(buffer_, v, 6);
  for (auto site : kLoggedSites) buffer_ += s.contact[index(site)].touching ? ",1" : ",0";
  for (auto site : kLoggedSites) appendFixed(buffer_, s.contact[index(site)].normal_force, 3);
  for (const auto& p : s.hand_position)
    for (double v : {p.x(), p.y(), p.z()}) appendFixed(buffer_, v, 6);
  // The registry's accessor is written for writes; here it is only read.
  auto& params = const_cast<ControllerParams&>(ctl.params());
  // The parameters change seldom: their text is kept and written again while every value
  // is the same, bit for bit, as when it was made.
  const auto& registry = paramRegistry();
  param_values_.resize(registry.size());
  bool same = !param_text_.empty() || registry.empty();
  for (std::size_t i = 0; i < registry.size(); ++i) {
    const double v = getParamAsNumber(registry[i], params);
    if (std::memcmp(&v, &param_values_[i], sizeof v) != 0) same = false;
    param_values_[i] = v;
  }
  if (!same) {
    param_text_.clear();
    for (double v : param_values_) appendNumber(param_text_, v, std::chars_format::general, 6);
  }
  buffer_ += param_text_;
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
