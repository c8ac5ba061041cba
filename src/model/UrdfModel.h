#pragma once
// A URDF robot as plain data (no Simbody): the rigid bodies left once every fixed joint is
// merged into its parent, the movable joints between them, and every URDF link kept as a
// named frame on the body it was merged into (so a site named after a welded link still
// resolves). Built by readUrdfFile (UrdfReader.h); the multibody is built from it.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace crawlsim {

// A rigid placement: a point x of the child frame is rotation * x + position in the parent.
struct Placement {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
};

enum class UrdfJointType { Revolute, Continuous, Prismatic };

// One rigid body: a URDF link with everything welded to it. Its frame is that link's frame.
struct UrdfBody {
  std::string name;                  // the link whose frame is the body frame
  int parent_joint = -1;             // index into UrdfModel::joints; -1: the floating root
  double mass = 0;                   // kg, sum over the merged links
  Eigen::Vector3d com = Eigen::Vector3d::Zero();          // m, in the body frame
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();      // kg m^2 about com, body axes
  std::vector<std::string> links;    // the merged URDF links, this one first
};

// A movable URDF joint. At q = 0 the child body frame is the joint frame.
struct UrdfJoint {
  std::string name;
  UrdfJointType type = UrdfJointType::Revolute;
  int parent_body = -1;              // index into UrdfModel::bodies
  int child_body = -1;
  Placement origin;                  // joint frame in the parent *body* (welds composed in)
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();        // unit, joint frame
  bool has_limits = false;           // false for continuous joints
  double lower = 0, upper = 0;       // rad (m for prismatic)
  double effort = 0;                 // N m (N): the URDF's <limit effort>
  double velocity = 0;               // rad/s (m/s)
  double damping = 0;                // <dynamics damping>, N m s/rad
  int line = 0;                      // of the <joint> element
};

// Every URDF link as a frame on its body.
struct UrdfFrame {
  std::string name;
  int body = -1;
  Placement placement;               // link frame in the body frame
};

struct UrdfModel {
  std::string robot_name;            // <robot name>
  std::string source;                // the file read
  std::vector<UrdfBody> bodies;      // bodies[0] is the root; a parent comes before its children
  std::vector<UrdfJoint> joints;     // in the order of their child bodies
  std::vector<UrdfFrame> frames;     // one per URDF link
  int urdf_link_count = 0;
  int urdf_fixed_joint_count = 0;

  double calcTotalMass() const;
  int getDof() const { return 6 + static_cast<int>(joints.size()); }  // 6: the free root
  // -1 when absent.
  int findJoint(const std::string& name) const;
  int findFrame(const std::string& name) const;
  int findBody(const std::string& name) const;
};

}  // namespace crawlsim
