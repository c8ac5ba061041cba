#pragma once
// Forward and inverse kinematics of one arm (shoulder flexion + abduction, elbow), as
// free functions over the model, Pinocchio style. Points are in the torso frame
// (x toward the head, y left, z toward the back) and locate the hand's contact centre.
#include <Eigen/Dense>
#include <string>

#include "model/Limb.h"
#include "model/RobotModel.h"
#include "model/RobotSensors.h"

namespace crawlsim {

struct ArmGeometry {
  Eigen::Vector3d shoulder;  // shoulder centre in the torso frame
  double upper = 0;          // shoulder to elbow
  double lower = 0;          // elbow to hand contact centre
  double side = 1;           // +1 left arm, -1 right arm (abduction moves the arm to +y*side)
  double flex_min = 0, flex_max = 0, abd_min = 0, abd_max = 0, elbow_min = 0, elbow_max = 0;
};

struct ArmAngles {
  double flex = 0, abd = 0, elbow = 0;
};

struct ArmIkResult {
  bool reachable = false;
  ArmAngles angles;
  double distance = 0;      // shoulder to target
  double excess = 0;        // how far outside the workspace / limits (m or rad), 0 if reachable
  std::string reason;       // why unreachable ("too far", "limit: elbow", ...)
};

ArmGeometry calcArmGeometry(const RobotModel& model, Hand hand);

// The hand's arm as its joint angles are measured now.
inline ArmAngles getMeasuredArmAngles(const RobotSensors& s, Hand hand) {
  const Limb arm = armOf(hand);
  return {s.q[jointIndex(arm, LimbJoint::Flex)], s.q[jointIndex(arm, LimbJoint::Abd)], s.q[jointIndex(arm, LimbJoint::Distal)]};
}

// Hand contact centre in the torso frame.
Eigen::Vector3d calcArmForwardKinematics(const ArmGeometry& arm, const ArmAngles& q);
// d(hand)/d(flex, abd, elbow): 3x3, analytic.
Eigen::Matrix3d calcArmJacobian(const ArmGeometry& arm, const ArmAngles& q);

// The largest shoulder-to-hand distance over every posture with the elbow in its range
// (flexion and abduction anywhere): |FK(q) - shoulder| = sqrt(L1^2 + L2^2 + 2 L1 L2 cos e)
// (calcArmForwardKinematics is the vector (vx, 0, vz), vx = -(L1 + L2 cos e), vz = -L2 sin e,
// turned by two rotations, which keep its length), largest where cos e is: at the elbow
// angle in range closest to a multiple of 2 pi. A target farther than this plus tol from the
// shoulder is more than tol from every posture's hand (triangle inequality).
double calcArmMaxReach(const ArmGeometry& arm);

// Closed-form IK, made unique by a positive elbow angle. Never returns NaN: a target
// out of reach or out of the joint ranges is reported with the reason.
ArmIkResult solveArmIk(const ArmGeometry& arm, const Eigen::Vector3d& target);

// The joint angles inside the ranges whose hand comes closest to target: damped least
// squares from q0 with the angles clamped to their ranges after each step (a planted hand
// whose exact IK needs a joint past its limit still gets the nearest posture).
ArmAngles solveArmIkNearest(const ArmGeometry& arm, const Eigen::Vector3d& target, ArmAngles q0, int iterations = 8);

}  // namespace crawlsim
