// The torso's ground-plane heading and the side of its axis a point lies on
// (model/RobotSensors.h), against closed forms: a torso yawed by psi and pitched or rolled
// faces (cos psi, sin psi) once projected, and a point is on the left exactly when it lies
// at a positive angle from that heading.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "model/RobotSensors.h"

namespace crawlsim {
namespace {

RobotSensors torsoAt(double x, double y, double yaw, double pitch, double roll) {
  RobotSensors s;
  s.torso_position = Eigen::Vector3d(x, y, 0.3);
  s.torso_rotation = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                      Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                         .toRotationMatrix();
  return s;
}

TEST(SensorGeometry, TorsoForwardIsTheYawOfAPitchedAndRolledTorso) {
  for (double yaw : {-3.0, -1.2, 0.0, 0.4, 2.5})
    for (double pitch : {-0.3, 0.0, 0.25})
      for (double roll : {-0.2, 0.0, 0.15}) {
        const Eigen::Vector2d f = calcTorsoForward(torsoAt(0.5, -0.2, yaw, pitch, roll));
        EXPECT_NEAR(f.norm(), 1.0, 1e-12);
        EXPECT_NEAR(f.x(), std::cos(yaw), 1e-12) << yaw << " " << pitch << " " << roll;
        EXPECT_NEAR(f.y(), std::sin(yaw), 1e-12) << yaw << " " << pitch << " " << roll;
      }
}

TEST(SensorGeometry, SideOfTheTorsoAxisFollowsTheAngleFromTheHeading) {
  for (double yaw : {-2.0, 0.0, 0.7, 3.0}) {
    const RobotSensors s = torsoAt(1.0, 2.0, yaw, 0.2, -0.1);
    for (double angle : {-2.5, -1.0, -0.1, 0.1, 1.0, 2.5}) {  // from the heading, > 0 to the left
      const double x = 1.0 + 0.4 * std::cos(yaw + angle), y = 2.0 + 0.4 * std::sin(yaw + angle);
      EXPECT_EQ(calcSideOf(s, x, y), angle > 0 ? Hand::Left : Hand::Right) << yaw << " " << angle;
    }
  }
}

}  // namespace
}  // namespace crawlsim
