#pragma once
// Whole-run measurements for summary.json: fall, travel, heading, duty factors, hand
// touchdowns. Fed one sensor sample per physics step.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "model/RobotSensors.h"

namespace crawlsim {

struct Touchdown {
  std::string limb;
  double t = 0, x = 0, y = 0;
};

class GaitMetrics {
 public:
  explicit GaitMetrics(double warmup_s = 2.0) : warmup_(warmup_s) {}
  void start(const RobotSensors& s);
  void add(const RobotSensors& s, double dt);

  bool fell() const { return fall_time_.has_value(); }
  std::optional<double> fallTime() const { return fall_time_; }
  const std::string& fallReason() const { return fall_reason_; }
  double distance() const;             // along the initial heading
  double heading() const;              // rad, torso heading in the ground plane
  double headingChangeDeg() const;
  double dutyFactor(int limb) const;   // arms: hands; legs: knees
  const std::vector<Touchdown>& touchdowns() const { return touchdowns_; }
  // Torso travel between two times (linear in the stored 10 ms samples).
  double distanceBetween(double t0, double t1) const;

  static double calcTiltDeg(const RobotSensors& s);

 private:
  double warmup_;
  Eigen::Vector3d p0_ = Eigen::Vector3d::Zero(), p_ = Eigen::Vector3d::Zero();
  double yaw0_ = 0, yaw_ = 0, t_ = 0;
  std::array<double, 4> contact_time_{};
  double counted_time_ = 0;
  std::array<bool, 2> hand_down_{};
  std::array<double, 2> hand_up_since_{};
  std::optional<double> fall_time_;
  std::string fall_reason_;
  std::vector<std::pair<double, double>> travel_;  // (t, distance) every 10 ms
  std::vector<Touchdown> touchdowns_;
  double next_sample_ = 0;
};

}  // namespace crawlsim
