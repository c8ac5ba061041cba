// NOT BUILT (tests/CMakeLists.txt globs tests/test_*.cpp only): the controller's arm model
// against the URDF iCub v1 (issue 15: "the IK takes the arm's geometry from the model at
// load time ... checked against forward kinematics"). Not reached on this revision:
// measured by copying this file to tests/test_icub_arm_tmp.cpp (wt-icub): worst 0.0392 m
// over the crawl's arm workspace (bar 0.03, the hand-placement tolerance) with the
// model's four numbers fitted to the URDF (models/icub_v1.lua arm_model_fit_deg), 0.0694 m
// with the zero-pose numbers. The planar model (calcArmGeometry: shoulder in the torso's x-y plane, pitch axis along the
// torso's y) cannot hold the iCub's shoulder pitch axis, turned 15 deg about the back
// axis: at 66 deg of flexion the URDF hand is 6.9 cm nearer the midline than the model's
// (build/bench/urdf_arm_model_diag). Needs ArmGeometry to carry the pitch axis (src/control)
// or a numerical IK over the multibody; then move this file to tests/.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <random>

#include "ModelLoader.h"
#include "control/ArmKinematics.h"

namespace crawlsim {
namespace {

const RobotModel& icubV1() {
  static const RobotModel m = loadRobotModel(CRAWLSIM_MODEL_DIR "/icub_v1.lua");
  return m;
}

std::array<double, kNumJoints> toUrdfAngles(const UrdfCrawlerSpec& spec, const std::array<double, kNumJoints>& c) {
  std::array<double, kNumJoints> q{};
  for (int n = 0; n < kNumJoints; ++n) q[n] = spec.drive[n].offset + spec.drive[n].sign * c[n];
  return q;
}

// The controller's arm model (ArmKinematics: two segments from a shoulder in the torso's
// x-y plane, the geometry taken from the URDF at load) against the URDF's forward
// kinematics over the crawl's arm workspace. The hand-placement bar is 3 cm (issue 15):
// an arm model off by more could not place a hand there open-loop.
TEST(IcubV1Multibody, ControllerArmModelWithinPlacementToleranceOfUrdf) {
  const RobotModel& m = icubV1();
  const UrdfCrawlerSpec& spec = *m.urdf;
  std::mt19937 rng(15);
  double worst = 0;
  for (Hand h : {Hand::Left, Hand::Right}) {
    const Limb limb = armOf(h);
    const ArmGeometry arm = calcArmGeometry(m, h);
    std::uniform_real_distribution<double> flex(0.6, 1.5), abd(0.0, 0.4), elbow(0.2, 1.5);  // rad, the crawl's range
    for (int trial = 0; trial < 200; ++trial) {
      std::array<double, kNumJoints> c{};
      for (int n = 0; n < kNumJoints; ++n) c[n] = m.joints[n].posture;
      const ArmAngles q{flex(rng), abd(rng), elbow(rng)};
      c[jointIndex(limb, LimbJoint::Flex)] = q.flex;
      c[jointIndex(limb, LimbJoint::Abd)] = q.abd;
      c[jointIndex(limb, LimbJoint::Distal)] = q.elbow;
      const std::vector<Placement> fk = calcUrdfFramePlacements(spec, toUrdfAngles(spec, c));
      const UrdfSiteSpec& site = spec.sites[index(h == Hand::Left ? ContactSite::LeftHand : ContactSite::RightHand)];
      const Eigen::Vector3d pTorso =
          spec.R_root_torso.transpose() * (fk[site.frame].rotation * site.offset + fk[site.frame].position);
      worst = std::max(worst, (calcArmForwardKinematics(arm, q) - pTorso).norm());
    }
  }
  std::printf("[ measured ] worst hand position, controller arm model vs URDF: %.4f m\n", worst);
  EXPECT_LE(worst, 0.03);
}

}  // namespace
}  // namespace crawlsim
