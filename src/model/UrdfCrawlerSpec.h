#pragma once
// The crawler's topology as data for a URDF robot (issue 15): which URDF joint is each
// limb's flexion, abduction and distal joint (with the sign and offset from the crawler's
// anatomical angle), which URDF joints are held (welded at an angle), and on which URDF
// link each contact sphere sits. Read from an overlay (models/icub_v1.lua) by
// bindings/ModelLoader; CrawlerSystem builds its multibody from it.
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "model/ContactSite.h"
#include "model/Limb.h"
#include "model/UrdfModel.h"

namespace crawlsim {

// URDF angle = offset + sign * crawler angle (sign is +1 or -1).
struct UrdfDrive {
  int joint = -1;  // index into UrdfModel::joints
  double sign = 1, offset = 0;
};

// A URDF joint that does not take part in the crawl: welded at this URDF angle.
struct UrdfHeldJoint {
  int joint = -1;
  double angle = 0;  // rad
};

// A contact sphere: centre at `offset` in the frame of URDF link `frame`.
struct UrdfSiteSpec {
  int frame = -1;  // index into UrdfModel::frames
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  double radius = 0;
  double friction = 0;
};

struct UrdfCrawlerSpec {
  UrdfModel urdf;
  std::array<UrdfDrive, kNumJoints> drive{};  // order of kJointNames
  std::vector<UrdfHeldJoint> held;            // every other URDF joint
  std::array<UrdfSiteSpec, kNumContactSites> sites{};
  // The crawler's torso frame (x toward the head, y to the left, z to the back) on the
  // root body: its rotation from the root link's frame; its origin is the root link's.
  Eigen::Matrix3d R_root_torso = Eigen::Matrix3d::Identity();
};

// Each URDF link frame in the root link's frame with the drive joints at `drive_angles`
// (URDF angles, order of kJointNames) and the held joints at theirs: forward kinematics
// on the URDF's numbers alone (no Simbody), for the geometry the controller takes at load.
std::vector<Placement> calcUrdfFramePlacements(const UrdfCrawlerSpec& spec,
                                               const std::array<double, kNumJoints>& drive_angles);

}  // namespace crawlsim
