#include "control/StanceGrip.h"

#include <algorithm>

#include "control/ArmKinematics.h"

namespace crawlsim {

namespace {
constexpr LimbJoint kGripped[2] = {LimbJoint::Flex, LimbJoint::Abd};
// m: the least lever used (the shoulder is 0.15-0.2 m above a planted hand; a body lying
// on its hand would otherwise get no bound at all).
constexpr double kMinLever = 0.05;
}  // namespace

StanceGrip::StanceGrip(const RobotModel& model)
    : model_(&model),
      shoulder_{calcArmGeometry(model, Hand::Left).shoulder, calcArmGeometry(model, Hand::Right).shoulder} {}

void StanceGrip::update(const DecisionParams& p, const RobotSensors& sensors, const std::array<bool, 2>& on_mark,
                        const std::array<bool, 2>& in_stance) {
  const RobotModel& model = *model_;
  for (int hi = 0; hi < 2; ++hi) {
    HandGrip& g = hands_[hi];
    const ContactReading& c = sensors.contact[hi];  // sites 0, 1 are the hands
    if (p.grip <= 0 || !in_stance[hi]) g.gripping = false;
    else if (on_mark[hi] && c.touching) g.gripping = true;  // held until the swing, past the touch time
    if (!g.gripping) continue;
    // Both axes are about level through stance: a horizontal force at the contact acts on
    // them through the shoulder's height above it.
    const Hand hand = static_cast<Hand>(hi);
    const Eigen::Vector3d shoulder = sensors.torso_position + sensors.torso_rotation * shoulder_[hi];
    const double lever = std::max(shoulder.z() - c.point.z(), kMinLever);
    const double torque = p.grip * model.contact.friction * c.normal_force * lever;
    for (int j = 0; j < 2; ++j) {
      const int n = jointIndex(armOf(hand), kGripped[j]);
      g.bound[j] = torque / model.joints[n].kp;
      g.q[j] = sensors.q[n];
      g.qdot[j] = sensors.qdot[n];
    }
  }
}

void StanceGrip::apply(JointCommand& command) const {
  for (int hi = 0; hi < 2; ++hi) {
    const HandGrip& g = hands_[hi];
    if (!g.gripping) continue;
    for (int j = 0; j < 2; ++j) {
      const int n = jointIndex(armOf(static_cast<Hand>(hi)), kGripped[j]);
      const double bounded = std::clamp(command.target[n], g.q[j] - g.bound[j], g.q[j] + g.bound[j]);
      if (bounded == command.target[n]) continue;
      // The servo's torque is then kp x bound at most: its damping term acts on the joint's
      // own rate (a target rate from the jump onto the bound would kick the arm).
      command.target[n] = bounded;
      command.target_rate[n] = g.qdot[j];
    }
  }
}

}  // namespace crawlsim
