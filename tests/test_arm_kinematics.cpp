// Oracle tests of the arm kinematics (the paper's arm: shoulder flexion, abduction, elbow): IK against FK over the
// workspace, unreachable targets, the Jacobian against finite differences, and FK against
// the Simbody multibody model.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "control/ArmKinematics.h"
#include "model/Limb.h"
#include "ModelLoader.h"
#include "physics/CrawlerSystem.h"

using namespace crawlsim;

namespace {

const RobotModel& model() {
  static const RobotModel m = loadRobotModel(CRAWLSIM_MODEL_DIR "/icub_crawler.lua");
  return m;
}

constexpr Hand kHands[] = {Hand::Left, Hand::Right};

bool finite(const ArmAngles& q) {
  return std::isfinite(q.flex) && std::isfinite(q.abd) && std::isfinite(q.elbow);
}

// Interior grid point k of n over [lo, hi].
double gridAt(double lo, double hi, int k, int n) { return lo + (hi - lo) * (k + 0.5) / n; }

struct GridStats {
  int points = 0, unreachable = 0;
  double worstError = 0;
  std::string firstFailure;
};

// FK(IK(FK(q))) == FK(q) over a grid of q inside the joint ranges, abduction in [lo, hi].
GridStats checkGrid(const ArmGeometry& arm, double abdLo, double abdHi, int n) {
  GridStats st;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const ArmAngles q{gridAt(arm.flex_min, arm.flex_max, i, n), gridAt(abdLo, abdHi, j, n),
                          gridAt(arm.elbow_min, arm.elbow_max, k, n)};
        const Eigen::Vector3d target = calcArmForwardKinematics(arm, q);
        const ArmIkResult ik = solveArmIk(arm, target);
        ++st.points;
        const double err = (calcArmForwardKinematics(arm, ik.angles) - target).norm();
        if (!ik.reachable || !(err < 1e-3)) {
          if (st.unreachable++ == 0) {
            char buf[256];
            std::snprintf(buf, sizeof buf,
                          "q = (%.4f, %.4f, %.4f) rad -> reachable=%d reason='%s' ik = (%.4f, %.4f, %.4f) err %.3g m",
                          q.flex, q.abd, q.elbow, ik.reachable, ik.reason.c_str(), ik.angles.flex, ik.angles.abd,
                          ik.angles.elbow, err);
            st.firstFailure = buf;
          }
        } else {
          st.worstError = std::max(st.worstError, err);
        }
      }
  return st;
}

}  // namespace

TEST(ArmKinematics, GeometryFromModel) {
  const RobotModel& m = model();
  for (Hand h : kHands) {
    const ArmGeometry a = calcArmGeometry(m, h);
    const double side = h == Hand::Left ? 1.0 : -1.0;
    EXPECT_DOUBLE_EQ(a.side, side);
    EXPECT_DOUBLE_EQ(a.shoulder.x(), m.torso.shoulder_height);
    EXPECT_DOUBLE_EQ(a.shoulder.y(), side * m.torso.shoulder_lateral);
    EXPECT_DOUBLE_EQ(a.shoulder.z(), 0.0);
    EXPECT_DOUBLE_EQ(a.upper, m.upper_arm.length);
    EXPECT_DOUBLE_EQ(a.lower, m.contact.hand_offset);
    const Limb l = armOf(h);
    EXPECT_DOUBLE_EQ(a.flex_min, m.joint(l, LimbJoint::Flex).min);
    EXPECT_DOUBLE_EQ(a.flex_max, m.joint(l, LimbJoint::Flex).max);
    EXPECT_DOUBLE_EQ(a.abd_min, m.joint(l, LimbJoint::Abd).min);
    EXPECT_DOUBLE_EQ(a.abd_max, m.joint(l, LimbJoint::Abd).max);
    EXPECT_DOUBLE_EQ(a.elbow_min, m.joint(l, LimbJoint::Distal).min);
    EXPECT_DOUBLE_EQ(a.elbow_max, m.joint(l, LimbJoint::Distal).max);
    EXPECT_LT(a.flex_min, a.flex_max);
    // Zero pose: the straight arm along -x of the torso.
    const Eigen::Vector3d p = calcArmForwardKinematics(a, {0, 0, 0});
    EXPECT_NEAR((p - (a.shoulder - Eigen::Vector3d(a.upper + a.lower, 0, 0))).norm(), 0.0, 1e-15);
  }
}

// (a) FK(IK(target)) is within 1 mm of the target over the workspace, for abduction below
// 90 degrees (16^3 = 4096 targets per hand), where the closed-form branch covers the
// joint ranges.
TEST(ArmKinematics, IkRoundTripOverWorkspace) {
  for (Hand h : kHands) {
    const ArmGeometry arm = calcArmGeometry(model(), h);
    const GridStats st = checkGrid(arm, arm.abd_min, std::min(arm.abd_max, M_PI / 2 - 1e-3), 16);
    std::printf("[ measured ] %s hand, abd < 90 deg: %d targets, %d failures, worst |FK(IK) - target| %.3g m\n",
                std::string(handName(h)).c_str(), st.points, st.unreachable, st.worstError);
    EXPECT_GE(st.points, 1000);
    EXPECT_EQ(st.unreachable, 0) << handName(h) << " first failure: " << st.firstFailure;
    EXPECT_LT(st.worstError, 1e-3);
  }
}

// (a, full range) The same over the whole abduction range 0..160.8 deg. Beyond 90 deg the
// targets are reachable (they are FK of in-range angles) but need the second IK branch
// abd' = pi - abd (with another flexion), which solveArmIk never tries.
TEST(ArmKinematics, IkRoundTripOverFullAbductionRange) {
  for (Hand h : kHands) {
    const ArmGeometry arm = calcArmGeometry(model(), h);
    const GridStats st = checkGrid(arm, arm.abd_min, arm.abd_max, 16);
    std::printf("[ measured ] %s hand, full abd range: %d targets, %d failures, worst |FK(IK) - target| %.3g m\n",
                std::string(handName(h)).c_str(), st.points, st.unreachable, st.worstError);
    EXPECT_GE(st.points, 1000);
    EXPECT_EQ(st.unreachable, 0) << handName(h) << " first failure: " << st.firstFailure;
  }
}

// (a, uniqueness) The IK returns the positive-elbow solution: for in-range angles with
// abduction below 90 degrees it gives back the very angles.
TEST(ArmKinematics, IkRecoversAnglesBelowNinetyDegreesAbduction) {
  std::mt19937 rng(5u);
  for (Hand h : kHands) {
    const ArmGeometry arm = calcArmGeometry(model(), h);
    std::uniform_real_distribution<double> f(arm.flex_min, arm.flex_max), a(arm.abd_min, 1.5),
        e(arm.elbow_min, arm.elbow_max);
    for (int n = 0; n < 500; ++n) {
      const ArmAngles q{f(rng), a(rng), e(rng)};
      const ArmIkResult ik = solveArmIk(arm, calcArmForwardKinematics(arm, q));
      ASSERT_TRUE(ik.reachable) << ik.reason;
      EXPECT_NEAR(ik.angles.flex, q.flex, 1e-7);
      EXPECT_NEAR(ik.angles.abd, q.abd, 1e-7);
      EXPECT_NEAR(ik.angles.elbow, q.elbow, 1e-7);
      EXPECT_NEAR(ik.distance, (calcArmForwardKinematics(arm, q) - arm.shoulder).norm(), 1e-12);
      EXPECT_EQ(ik.excess, 0.0);
      EXPECT_TRUE(ik.reason.empty()) << ik.reason;
    }
  }
}

// (b) Unreachable targets: reachable = false, a reason, a positive excess, finite angles.
TEST(ArmKinematics, UnreachableTargetsAreReported) {
  for (Hand h : kHands) {
    const ArmGeometry arm = calcArmGeometry(model(), h);
    const double side = arm.side;
    const double reach = arm.upper + arm.lower;
    struct Probe {
      const char* what;
      Eigen::Vector3d target;
      const char* reasonContains;
    };
    const Probe probes[] = {
        {"too far", arm.shoulder + Eigen::Vector3d(-1.0, 0.0, -1.0), "too far"},
        {"just too far", arm.shoulder + Eigen::Vector3d(0, 0, -(reach + 1e-4)), "too far"},
        {"too close (at the shoulder)", arm.shoulder, "too close"},
        {"too close", arm.shoulder + Eigen::Vector3d(-0.01, 0, -0.01), "too close"},
        {"out of the abduction plane", arm.shoulder + Eigen::Vector3d(-0.02, side * 0.3, -0.02), "abduction"},
        {"NaN", Eigen::Vector3d(NAN, 0.0, 0.0), ""},
        {"NaN everywhere", Eigen::Vector3d(NAN, NAN, NAN), ""},
        {"infinite", Eigen::Vector3d(0.1, INFINITY, 0.0), ""},
    };
    for (const Probe& p : probes) {
      const ArmIkResult ik = solveArmIk(arm, p.target);
      EXPECT_FALSE(ik.reachable) << handName(h) << ": " << p.what;
      EXPECT_FALSE(ik.reason.empty()) << handName(h) << ": " << p.what;
      EXPECT_NE(ik.reason.find(p.reasonContains), std::string::npos)
          << handName(h) << ": " << p.what << " gave reason '" << ik.reason << "'";
      EXPECT_TRUE(finite(ik.angles)) << handName(h) << ": " << p.what;
      EXPECT_GT(ik.excess, 0.0) << handName(h) << ": " << p.what;
      EXPECT_FALSE(std::isnan(ik.excess)) << handName(h) << ": " << p.what;
    }
  }
}

// (b, limits) Targets that are FK of angles with exactly one joint out of its range: the
// reason names that joint and the excess is how far out it is.
TEST(ArmKinematics, OutOfRangeTargetsNameTheJoint) {
  for (Hand h : kHands) {
    const ArmGeometry arm = calcArmGeometry(model(), h);
    struct Probe {
      ArmAngles q;
      const char* reasonContains;
      double excess;
    };
    // Abduction 0.02 rad: the other IK branch (pi - 0.02) is out of range by more than
    // each probe's excess, so the expected excess holds whichever branch an IK tries.
    ASSERT_GT(M_PI - 0.02 - arm.abd_max, 0.3);
    const Probe probes[] = {
        {{arm.flex_min - 0.3, 0.02, 0.8}, "shoulder_flex", 0.3},
        {{arm.flex_max + 0.2, 0.02, 0.8}, "shoulder_flex", 0.2},
        {{0.5, arm.abd_min - 0.25, 0.8}, "shoulder_abd", 0.25},
        {{0.5, 0.02, arm.elbow_max + 0.3}, "elbow", 0.3},   // target too near the shoulder
        {{0.5, 0.02, arm.elbow_min - 0.05}, "elbow", 0.05},  // arm too straight
    };
    for (const Probe& p : probes) {
      const ArmIkResult ik = solveArmIk(arm, calcArmForwardKinematics(arm, p.q));
      EXPECT_FALSE(ik.reachable) << handName(h) << " " << p.reasonContains;
      EXPECT_NE(ik.reason.find(p.reasonContains), std::string::npos)
          << handName(h) << ": expected '" << p.reasonContains << "', got '" << ik.reason << "'";
      EXPECT_NEAR(ik.excess, p.excess, 1e-7) << handName(h) << " " << p.reasonContains;
      EXPECT_TRUE(finite(ik.angles));
    }
  }
}

// (b, sweep) Random targets anywhere in a 1.2 m box: never NaN, and reachable only if FK
// of the returned angles lands on the target inside the joint ranges.
TEST(ArmKinematics, RandomTargetsNeverNaN) {
  std::mt19937 rng(9u);
  std::uniform_real_distribution<double> u(-0.6, 0.6);
  for (Hand h : kHands) {
    const ArmGeometry arm = calcArmGeometry(model(), h);
    int reachable = 0;
    for (int n = 0; n < 5000; ++n) {
      const Eigen::Vector3d t = arm.shoulder + Eigen::Vector3d(u(rng), u(rng), u(rng));
      const ArmIkResult ik = solveArmIk(arm, t);
      ASSERT_TRUE(finite(ik.angles));
      ASSERT_TRUE(std::isfinite(ik.excess));
      if (ik.reachable) {
        ++reachable;
        EXPECT_LT((calcArmForwardKinematics(arm, ik.angles) - t).norm(), 1e-9);
        EXPECT_GE(ik.angles.flex, arm.flex_min);
        EXPECT_LE(ik.angles.flex, arm.flex_max);
        EXPECT_GE(ik.angles.abd, arm.abd_min);
        EXPECT_LE(ik.angles.abd, arm.abd_max);
        EXPECT_GE(ik.angles.elbow, arm.elbow_min);
        EXPECT_LE(ik.angles.elbow, arm.elbow_max);
      } else {
        EXPECT_FALSE(ik.reason.empty());
      }
    }
    EXPECT_GT(reachable, 0);
  }
}

// (c) The analytic Jacobian matches central finite differences of FK.
TEST(ArmKinematics, JacobianMatchesFiniteDifferences) {
  std::mt19937 rng(13u);
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  const double eps = 1e-6;
  for (Hand h : kHands) {
    const ArmGeometry arm = calcArmGeometry(model(), h);
    for (int n = 0; n < 200; ++n) {
      const ArmAngles q{u(rng), u(rng), u(rng)};
      const Eigen::Matrix3d J = calcArmJacobian(arm, q);
      Eigen::Matrix3d Jfd;
      for (int c = 0; c < 3; ++c) {
        ArmAngles qp = q, qm = q;
        double* dp = c == 0 ? &qp.flex : (c == 1 ? &qp.abd : &qp.elbow);
        double* dm = c == 0 ? &qm.flex : (c == 1 ? &qm.abd : &qm.elbow);
        *dp += eps, *dm -= eps;
        Jfd.col(c) = (calcArmForwardKinematics(arm, qp) - calcArmForwardKinematics(arm, qm)) / (2 * eps);
      }
      EXPECT_LT((J - Jfd).cwiseAbs().maxCoeff(), 1e-6) << handName(h) << "\nJ =\n" << J << "\nFD =\n" << Jfd;
    }
  }
}

namespace {

// hand_position[h] == R_GT FK(q_arm) + p_GT, from the sensors of the Simbody model.
double fkVsSimbody(const RobotSensors& s, const RobotModel& m, Hand h) {
  const Limb l = armOf(h);
  const ArmAngles q{s.q[jointIndex(l, LimbJoint::Flex)], s.q[jointIndex(l, LimbJoint::Abd)],
                    s.q[jointIndex(l, LimbJoint::Distal)]};
  const Eigen::Vector3d p = s.torso_rotation * calcArmForwardKinematics(calcArmGeometry(m, h), q) + s.torso_position;
  return (p - s.hand_position[static_cast<int>(h)]).norm();
}

}  // namespace

// (d) FK agrees with Simbody: at the initial crawl posture, and after driving the arms to
// other configurations with the servos.
TEST(ArmKinematics, ForwardKinematicsMatchesSimbody) {
  const RobotModel& m = model();
  CrawlerSystem sys(m, PhysicsOptions{});
  sys.initialize();
  RobotSensors s;
  sys.readSensors(s);
  for (Hand h : kHands) {
    const Limb l = armOf(h);
    // The state really is the posture (so the test is not vacuous at q = 0).
    EXPECT_NEAR(s.q[jointIndex(l, LimbJoint::Flex)], m.joint(l, LimbJoint::Flex).posture, 1e-12);
    EXPECT_NEAR(s.q[jointIndex(l, LimbJoint::Distal)], m.joint(l, LimbJoint::Distal).posture, 1e-12);
    EXPECT_LT(fkVsSimbody(s, m, h), 1e-9) << handName(h) << " at the initial posture";
  }
  // Asymmetric, in-range targets for the two arms; 300 steps (0.6 s at the default 2 ms) move the joints.
  JointCommand cmd = sys.getInitialCommand();
  cmd.target[jointIndex(Limb::LeftArm, LimbJoint::Flex)] = 0.4;
  cmd.target[jointIndex(Limb::LeftArm, LimbJoint::Abd)] = 0.6;
  cmd.target[jointIndex(Limb::LeftArm, LimbJoint::Distal)] = 1.2;
  cmd.target[jointIndex(Limb::RightArm, LimbJoint::Flex)] = 1.5;
  cmd.target[jointIndex(Limb::RightArm, LimbJoint::Abd)] = 0.3;
  cmd.target[jointIndex(Limb::RightArm, LimbJoint::Distal)] = 0.5;
  sys.setCommand(cmd);
  for (int k = 0; k < 300; ++k) {
    sys.step();
    if (k % 50 != 49) continue;
    sys.readSensors(s);
    for (Hand h : kHands) EXPECT_LT(fkVsSimbody(s, m, h), 1e-9) << handName(h) << " at step " << k;
  }
  // The arms did move away from the posture.
  EXPECT_GT(std::abs(s.q[jointIndex(Limb::LeftArm, LimbJoint::Abd)] - m.joint(Limb::LeftArm, LimbJoint::Abd).posture), 0.1);
  EXPECT_GT(std::abs(s.q[jointIndex(Limb::RightArm, LimbJoint::Flex)] - m.joint(Limb::RightArm, LimbJoint::Flex).posture), 0.1);
}
