#pragma once
// The crawler's numbers as plain data: what models/*.lua describes. Immutable once loaded
// (MuJoCo's mjModel habit); the Simbody system and the controller are built from it.
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "model/Limb.h"
#include "model/UrdfCrawlerSpec.h"

namespace crawlsim {

struct Vec3d {
  double x = 0, y = 0, z = 0;
};

// One actuated joint: range, servo and posture, all in radians / N·m.
struct JointSpec {
  double min = 0, max = 0;      // joint-limit stops
  double torque_limit = 0;      // servo saturation
  double kp = 0, kd = 0;        // position servo gains (N·m/rad, N·m·s/rad)
  double posture = 0;           // crawl posture (rhythmic offset for flexion joints)
};

// One rigid segment hanging from its proximal joint along -x of its body frame in the
// zero pose (the iCub standing pose: limbs along the trunk, toward the feet).
struct SegmentSpec {
  double mass = 0;
  double length = 0;            // proximal joint to distal joint (or to contact centre)
  double radius = 0;            // for inertia and drawing
  double com_fraction = 0.5;    // centre of mass along the segment
};

struct ContactSpec {
  double stiffness = 0;          // N/m, linear normal spring
  double dissipation = 0;        // N·s/m, normal damper (force clamped at >= 0)
  double friction = 0;           // Coulomb coefficient (hands, feet, body)
  double knee_friction = 0;      // Coulomb coefficient of the knee pads
  double transition_velocity = 0;  // m/s, slip speed below which friction is viscous
  // Stick-slip friction: a tangential spring-damper on the slip integrated since touchdown,
  // capped at the Coulomb force (0 stiffness = regularised Coulomb with transition_velocity).
  double tangential_stiffness = 0;    // N/m
  double tangential_dissipation = 0;  // N·s/m
  double hand_radius = 0, knee_radius = 0, foot_radius = 0;
  double hand_offset = 0;        // elbow to hand contact centre, m
  double foot_offset = 0;        // knee to foot contact centre, m
  // m. 0: each hand is a ball fixed on its forearm, which rolls as the forearm turns over
  // it. > 0: the ball hangs from a free (ball) wrist at its centre and is a palm that resists
  // turning against the ground, up to palm_length / 2 x its load: a planted hand stays put
  // while the forearm pivots over it.
  double palm_length = 0;
  double hand_mass = 0;          // kg, of forearm.mass, the hand's own body (palm_length > 0)
  bool hasPalm() const { return palm_length > 0; }
};

struct TorsoSpec {
  double pelvis_mass = 0, trunk_mass = 0, head_mass = 0;
  Vec3d pelvis_com, trunk_com, head_com;  // torso frame: x to head, y left, z back
  double pelvis_radius = 0, trunk_radius = 0, head_radius = 0;  // contact (fall) spheres
  double shoulder_height = 0, shoulder_lateral = 0;  // above torso base, to the side
  double hip_depth = 0, hip_lateral = 0;             // below torso base, to the side
};

struct RobotModel {
  std::string name;
  std::string source_file;
  // Every file it was read from: the model file, then the model it names as `base`, the
  // URDF it overlays (a sweep keys its results by their contents).
  std::vector<std::string> input_files;
  double gravity = 0;  // m/s^2, along -z of the ground frame: the model file's world
  TorsoSpec torso;
  SegmentSpec upper_arm, forearm, thigh, shank;
  ContactSpec contact;
  std::array<JointSpec, kNumJoints> joints{};  // order of kJointNames
  // Set for a URDF robot (models/icub_v1.lua): the multibody comes from it, and the
  // segment and torso numbers above are its geometry as the controller sees it.
  std::shared_ptr<const UrdfCrawlerSpec> urdf;

  const JointSpec& joint(Limb l, LimbJoint j) const { return joints[jointIndex(l, j)]; }
  double totalMass() const;
};

}  // namespace crawlsim
