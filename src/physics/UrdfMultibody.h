#pragma once
// A Simbody MultibodySystem built from a UrdfModel: a free-floating root body, a Pin
// mobilizer about the URDF axis for each revolute/continuous joint, a Slider along it for
// each prismatic joint, and gravity (-z, 9.81 m/s^2). Kinematics and dynamics only: no
// servos, stops or contact yet (the crawl on this model is a later step). Separate from
// CrawlerSystem, which the hand-made model keeps.
#include <Simbody.h>

#include <map>
#include <vector>

#include "model/UrdfModel.h"

namespace crawlsim {

// Adds the URDF's bodies to `matter`: the root on a Free mobilizer from Ground, each
// revolute/continuous joint a Pin about its axis, each prismatic one a Slider, except the
// joints in `welded` (joint index -> URDF position), which become Welds at that position.
// Returns the mobilized body of each UrdfModel::bodies entry.
std::vector<SimTK::MobilizedBodyIndex> addUrdfBodies(SimTK::SimbodyMatterSubsystem& matter, const UrdfModel& model,
                                                     const std::map<int, double>& welded);
// A URDF link frame's placement as a Simbody transform.
SimTK::Transform toSimbodyTransform(const Placement& placement);

class UrdfMultibody {
 public:
  explicit UrdfMultibody(const UrdfModel& model);
  UrdfMultibody(const UrdfMultibody&) = delete;
  UrdfMultibody& operator=(const UrdfMultibody&) = delete;

  const UrdfModel& getModel() const { return model_; }
  const SimTK::MultibodySystem& getSystem() const { return system_; }
  const SimTK::SimbodyMatterSubsystem& getMatter() const { return matter_; }
  // Root at the ground origin with identity orientation, every joint at 0.
  const SimTK::State& getDefaultState() const { return system_.getDefaultState(); }

  const SimTK::MobilizedBody& getBody(int body) const;
  // The mobilizer of UrdfModel::joints[joint] (its child body).
  const SimTK::MobilizedBody& getJointMobilizer(int joint) const;
  void setJointPosition(SimTK::State& state, int joint, double q) const;
  double getJointPosition(const SimTK::State& state, int joint) const;
  void setRootTransform(SimTK::State& state, const SimTK::Transform& X_GR) const;

  // A URDF link frame (UrdfModel::frames[frame]) in Ground; state realized to Position.
  SimTK::Transform calcFrameTransformInGround(const SimTK::State& state, int frame) const;

 private:
  UrdfModel model_;
  SimTK::MultibodySystem system_;
  SimTK::SimbodyMatterSubsystem matter_;
  SimTK::GeneralForceSubsystem forces_;
  std::vector<SimTK::MobilizedBodyIndex> bodyIndex_;
};

}  // namespace crawlsim
