#include "model/UrdfCrawlerSpec.h"

#include <Eigen/Geometry>

namespace crawlsim {

std::vector<Placement> calcUrdfFramePlacements(const UrdfCrawlerSpec& spec,
                                               const std::array<double, kNumJoints>& drive_angles) {
  const UrdfModel& m = spec.urdf;
  std::vector<double> q(m.joints.size(), 0.0);
  for (const UrdfHeldJoint& h : spec.held) q.at(h.joint) = h.angle;
  for (int n = 0; n < kNumJoints; ++n) q.at(spec.drive[n].joint) = drive_angles[n];
  std::vector<Eigen::Isometry3d> body(m.bodies.size(), Eigen::Isometry3d::Identity());
  for (size_t j = 0; j < m.joints.size(); ++j) {  // a parent body comes before its children
    const UrdfJoint& J = m.joints[j];
    Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
    origin.linear() = J.origin.rotation;
    origin.translation() = J.origin.position;
    Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
    if (J.type == UrdfJointType::Prismatic) motion.translation() = q[j] * J.axis;
    else motion.linear() = Eigen::AngleAxisd(q[j], J.axis).toRotationMatrix();
    body.at(J.child_body) = body.at(J.parent_body) * origin * motion;
  }
  std::vector<Placement> out(m.frames.size());
  for (size_t f = 0; f < m.frames.size(); ++f) {
    const UrdfFrame& F = m.frames[f];
    const Eigen::Isometry3d& B = body.at(F.body);
    out[f].rotation = B.linear() * F.placement.rotation;
    out[f].position = B.linear() * F.placement.position + B.translation();
  }
  return out;
}

}  // namespace crawlsim
