#pragma once
// What the physics reports to the controller and the logs after each step.
#include <Eigen/Dense>
#include <array>

#include "model/Limb.h"
#include "model/ContactSite.h"

namespace crawlsim {

struct ContactReading {
  bool touching = false;
  double depth = 0;          // m of penetration (> 0 when touching)
  double normal_force = 0;   // N
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // lowest point of the sphere, ground frame
  // m/s, ground x, y: velocity of the sphere's material point at the contact. Zero while it
  // rolls without slipping, so its integral over a stance is how far the hand slid, apart
  // from how far it rolled.
  Eigen::Vector3d slip_velocity = Eigen::Vector3d::Zero();
  // m, ground x, y: the stick-slip friction spring's stretch, the material point's travel
  // from where the contact holds (point - stretch: the stuck patch; zero without the spring).
  Eigen::Vector3d stretch = Eigen::Vector3d::Zero();
};

struct RobotSensors {
  double time = 0;
  Eigen::Vector3d torso_position = Eigen::Vector3d::Zero();  // torso frame origin, ground frame
  Eigen::Matrix3d torso_rotation = Eigen::Matrix3d::Identity();  // R_GT
  Eigen::Vector3d torso_velocity = Eigen::Vector3d::Zero();
  std::array<double, kNumJoints> q{}, qdot{};
  std::array<ContactReading, kNumContactSites> contact{};
  std::array<Eigen::Vector3d, 2> hand_position{};  // hand contact centres, ground frame
  // Whole-body centre of mass and its velocity, ground frame (the reach safety check).
  Eigen::Vector3d com_position = Eigen::Vector3d::Zero();
  Eigen::Vector3d com_velocity = Eigen::Vector3d::Zero();
};

// The torso's heading in the ground plane: its x axis projected, unit length.
inline Eigen::Vector2d calcTorsoForward(const RobotSensors& s) {
  return Eigen::Vector2d(s.torso_rotation(0, 0), s.torso_rotation(1, 0)).normalized();
}

// The hand on the side of the torso's axis a ground point (x, y) lies on.
inline Hand calcSideOf(const RobotSensors& s, double x, double y) {
  const Eigen::Vector2d fwd = calcTorsoForward(s);
  const Eigen::Vector2d rel(x - s.torso_position.x(), y - s.torso_position.y());
  return fwd.x() * rel.y() - fwd.y() * rel.x() >= 0 ? Hand::Left : Hand::Right;
}

// Servo set points, one per actuated joint (order of kJointNames).
struct JointCommand {
  std::array<double, kNumJoints> target{}, target_rate{};
};

}  // namespace crawlsim
