// The stance grip (control/StanceGrip.h) against an independent computation: the bound on
// a gripped joint's servo error is the error whose torque kp e equals grip x mu x the hand's
// normal force x the shoulder's height above the contact, and a command is clamped to it
// about the measured angle. Plus when it holds: from touchdown on a mark to the swing.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "control/StanceGrip.h"

namespace crawlsim {
namespace {

RobotModel gripModel() {
  RobotModel m;
  m.torso.shoulder_height = 0.12, m.torso.shoulder_lateral = 0.07;
  m.contact.friction = 0.8;
  for (int n = 0; n < kNumJoints; ++n) m.joints[n].kp = 100.0 + 10.0 * n;  // every joint its own gain
  return m;
}

RobotSensors handDown(double fn, double torsoZ, double pitch) {
  RobotSensors s;
  s.torso_position = Eigen::Vector3d(1.0, 0.2, torsoZ);
  s.torso_rotation = Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()).toRotationMatrix();
  for (int h = 0; h < 2; ++h) {
    s.contact[h].touching = fn > 0;
    s.contact[h].normal_force = fn;
    s.contact[h].point = Eigen::Vector3d(1.1, h == 0 ? 0.3 : 0.1, 0.0);
  }
  for (int n = 0; n < kNumJoints; ++n) s.q[n] = 0.01 * n, s.qdot[n] = -0.1 * n;
  return s;
}

TEST(StanceGrip, BoundIsTheErrorWhoseTorquePushesTheHandWithGripTimesTheFrictionCone) {
  const RobotModel m = gripModel();
  DecisionParams p;
  p.grip = 0.4;
  const double pitch = -0.2, torsoZ = 0.25, fn = 60;
  const RobotSensors s = handDown(fn, torsoZ, pitch);
  StanceGrip grip(m);
  grip.update(p, s, {true, true}, {true, true});
  // The shoulder sits shoulder_height along the pitched torso's x axis: z = torsoZ - h sin(pitch).
  const double lever = torsoZ - m.torso.shoulder_height * std::sin(pitch);
  for (Hand h : {Hand::Left, Hand::Right})
    for (LimbJoint j : {LimbJoint::Flex, LimbJoint::Abd}) {
      ASSERT_TRUE(grip.isGripping(h));
      const double kp = m.joints[jointIndex(armOf(h), j)].kp;
      EXPECT_NEAR(grip.getBound(h, j) * kp, 0.4 * 0.8 * fn * lever, 1e-12);
    }
}

TEST(StanceGrip, ClampsTheShoulderAboutTheMeasuredAngleAndLeavesTheRest) {
  const RobotModel m = gripModel();
  DecisionParams p;
  p.grip = 0.4;
  const RobotSensors s = handDown(60, 0.25, 0.0);
  StanceGrip grip(m);
  grip.update(p, s, {true, false}, {true, true});  // the left hand on a mark only
  JointCommand c;
  for (int n = 0; n < kNumJoints; ++n) c.target[n] = s.q[n] - 0.5, c.target_rate[n] = 7.0;
  const JointCommand before = c;
  grip.apply(c);
  for (int n = 0; n < kNumJoints; ++n) {
    const bool gripped = n == jointIndex(Limb::LeftArm, LimbJoint::Flex) || n == jointIndex(Limb::LeftArm, LimbJoint::Abd);
    if (!gripped) {
      EXPECT_EQ(c.target[n], before.target[n]) << n;
      EXPECT_EQ(c.target_rate[n], before.target_rate[n]) << n;
      continue;
    }
    const double e = grip.getBound(Hand::Left, n == jointIndex(Limb::LeftArm, LimbJoint::Flex) ? LimbJoint::Flex : LimbJoint::Abd);
    ASSERT_LT(e, 0.5);
    EXPECT_NEAR(c.target[n], s.q[n] - e, 1e-15) << n;  // the servo pushes with kp e at most
    EXPECT_EQ(c.target_rate[n], s.qdot[n]) << n;        // its damping acts on the joint's own rate
  }
  // A target within the bound is the primitives' own.
  JointCommand inside;
  for (int n = 0; n < kNumJoints; ++n) inside.target[n] = s.q[n] + 1e-4, inside.target_rate[n] = 3.0;
  const JointCommand kept = inside;
  grip.apply(inside);
  for (int n = 0; n < kNumJoints; ++n) EXPECT_EQ(inside.target[n], kept.target[n]) << n;
}

TEST(StanceGrip, HoldsFromTouchdownOnAMarkToTheSwingAndNeverWhenOff) {
  const RobotModel m = gripModel();
  DecisionParams p;
  p.grip = 0.4;
  StanceGrip grip(m);
  grip.update(p, handDown(0, 0.25, 0), {true, false}, {true, true});
  EXPECT_FALSE(grip.isGripping(Hand::Left));  // on its mark's task, not yet down
  grip.update(p, handDown(50, 0.25, 0), {true, false}, {true, true});
  EXPECT_TRUE(grip.isGripping(Hand::Left));
  EXPECT_FALSE(grip.isGripping(Hand::Right));  // no mark
  grip.update(p, handDown(0, 0.25, 0), {false, false}, {true, true});
  EXPECT_TRUE(grip.isGripping(Hand::Left));  // task released after the touch time, load gone: still in stance
  EXPECT_EQ(grip.getBound(Hand::Left, LimbJoint::Flex), 0.0);  // no load, no push
  grip.update(p, handDown(50, 0.25, 0), {false, false}, {false, true});
  EXPECT_FALSE(grip.isGripping(Hand::Left));  // the swing began
  grip.update(p, handDown(50, 0.25, 0), {false, false}, {true, true});
  EXPECT_FALSE(grip.isGripping(Hand::Left));  // the next stance without a mark

  p.grip = 0;
  grip.update(p, handDown(50, 0.25, 0), {true, true}, {true, true});
  EXPECT_FALSE(grip.isGripping(Hand::Left));
  EXPECT_FALSE(grip.isGripping(Hand::Right));
}

}  // namespace
}  // namespace crawlsim
