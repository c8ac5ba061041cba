#include "sim/GaitMetrics.h"

#include <algorithm>
#include <cmath>

#include "model/Limb.h"

namespace crawlsim {
namespace {
double yawOf(const RobotSensors& s) {
  // Heading of the torso's x axis (toward the head) projected on the ground.
  return std::atan2(s.torso_rotation(1, 0), s.torso_rotation(0, 0));
}
constexpr double kDebounce = 0.03;  // s without contact before a new touchdown counts
// s between the stored travel samples (distanceBetween): fine next to a gait cycle (~1 s).
constexpr double kTravelSampleDt = 0.01;
// deg: a torso tilted further than this has fallen over (the contract's definition of a fall).
constexpr double kFallTiltDeg = 45.0;
}  // namespace

double GaitMetrics::calcTiltDeg(const RobotSensors& s) {
  // Angle between the torso's back normal (z) and the world vertical.
  return std::acos(std::clamp(s.torso_rotation(2, 2), -1.0, 1.0)) * 180.0 / M_PI;
}

void GaitMetrics::start(const RobotSensors& s) {
  p0_ = p_ = s.torso_position;
  yaw0_ = yaw_ = yawOf(s);
  t_ = s.time;
  for (int h = 0; h < 2; ++h) {
    hand_down_[h] = s.contact[h].touching;
    hand_up_since_[h] = -1;
  }
  travel_.clear();
  travel_.emplace_back(t_, 0.0);
  next_sample_ = t_ + kTravelSampleDt;
}

void GaitMetrics::add(const RobotSensors& s, double dt) {
  t_ = s.time;
  p_ = s.torso_position;
  double y = yawOf(s);
  double dy = y - yaw_;
  while (dy > M_PI) dy -= 2 * M_PI;
  while (dy < -M_PI) dy += 2 * M_PI;
  yaw_ += dy;  // unwrapped
  if (t_ >= next_sample_) {
    travel_.emplace_back(t_, distance());
    next_sample_ += kTravelSampleDt;
  }

  if (t_ > warmup_) {
    counted_time_ += dt;
    // The contact that stands for each limb's ground phase, in Limb order.
    const ContactSite sites[kNumLimbs] = {ContactSite::LeftHand, ContactSite::RightHand, ContactSite::LeftKnee,
                                          ContactSite::RightKnee};
    for (int l = 0; l < kNumLimbs; ++l)
      if (s.contact[index(sites[l])].touching) contact_time_[l] += dt;
  }
  for (int h = 0; h < 2; ++h) {
    const bool down = s.contact[h].touching;
    if (down && !hand_down_[h] && (hand_up_since_[h] < 0 || t_ - hand_up_since_[h] >= kDebounce)) {
      touchdowns_.push_back({std::string(kLimbNames[h]), t_, s.contact[h].point.x(), s.contact[h].point.y()});
    }
    if (!down && hand_down_[h]) hand_up_since_[h] = t_;
    hand_down_[h] = down;
  }
  if (!fall_time_) {
    for (int i = 0; i < kNumContactSites; ++i) {
      if (!isSupportSite(static_cast<ContactSite>(i)) && s.contact[i].touching) {
        fall_time_ = t_;
        fall_reason_ = std::string(kContactSiteNames[i]) + " touched the ground";
        return;
      }
    }
    const double tilt = calcTiltDeg(s);
    if (tilt > kFallTiltDeg) {
      fall_time_ = t_;
      fall_reason_ = "torso tilted " + std::to_string(static_cast<int>(tilt)) + " deg";
    }
  }
}

double GaitMetrics::distance() const {
  const Eigen::Vector3d d = p_ - p0_;
  return d.x() * std::cos(yaw0_) + d.y() * std::sin(yaw0_);
}

double GaitMetrics::heading() const { return yaw_; }
double GaitMetrics::headingChangeDeg() const { return (yaw_ - yaw0_) * 180.0 / M_PI; }

double GaitMetrics::dutyFactor(int limb) const {
  return counted_time_ > 0 ? contact_time_[limb] / counted_time_ : 0.0;
}

double GaitMetrics::distanceBetween(double t0, double t1) const {
  auto at = [&](double t) {
    if (travel_.empty()) return 0.0;
    if (t <= travel_.front().first) return travel_.front().second;
    if (t >= travel_.back().first) return travel_.back().second;
    auto it = std::lower_bound(travel_.begin(), travel_.end(), std::make_pair(t, -1e300));
    auto prev = it - 1;
    double f = (t - prev->first) / (it->first - prev->first);
    return prev->second + f * (it->second - prev->second);
  };
  return at(t1) - at(t0);
}

}  // namespace crawlsim
