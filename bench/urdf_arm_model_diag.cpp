// urdf_arm_model_diag: the controller's arm model (ArmKinematics, geometry taken from the
// URDF at load) against the URDF's own forward kinematics, at a few arm postures of the
// crawl, left arm of models/icub_v1.lua (issue 15). A measurement, not a test.
//   build/bench/urdf_arm_model_diag
#include <cstdio>
#include "ModelLoader.h"
#include "control/ArmKinematics.h"
using namespace crawlsim;

int main() {
  RobotModel m = loadRobotModel(CRAWLSIM_MODEL_DIR "/icub_v1.lua");
  const UrdfCrawlerSpec& spec = *m.urdf;
  ArmGeometry arm = calcArmGeometry(m, Hand::Left);
  printf("shoulder %.4f %.4f %.4f upper %.4f lower %.4f\n", arm.shoulder.x(), arm.shoulder.y(), arm.shoulder.z(), arm.upper, arm.lower);
  // flexion, abduction, elbow (crawler angles, rad)
  const double cases[][3] = {{0,0,0},{1.15,0.14,0.44},{1.15,0,0},{0,0.3,0},{0,0,1.0},{1.15,0.14,1.2},{0.7,0.14,0.44},{1.5,0.14,0.44},{1.15,0.4,0.44}};
  for (const auto& cs : cases) {
    std::array<double, kNumJoints> c{};
    for (int n = 0; n < kNumJoints; ++n) c[n] = m.joints[n].posture;
    c[0]=cs[0]; c[1]=cs[1]; c[2]=cs[2];
    std::array<double, kNumJoints> q{};
    for (int n = 0; n < kNumJoints; ++n) q[n] = spec.drive[n].offset + spec.drive[n].sign * c[n];
    auto fk = calcUrdfFramePlacements(spec, q);
    const UrdfSiteSpec& site = spec.sites[0];
    Eigen::Vector3d p = spec.R_root_torso.transpose() * (fk[site.frame].rotation * site.offset + fk[site.frame].position);
    Eigen::Vector3d a = calcArmForwardKinematics(arm, {cs[0], cs[1], cs[2]});
    printf("f %.2f a %.2f e %.2f urdf %.4f %.4f %.4f model %.4f %.4f %.4f err %.4f\n", cs[0], cs[1], cs[2], p.x(), p.y(), p.z(), a.x(), a.y(), a.z(), (p-a).norm());
  }
}
