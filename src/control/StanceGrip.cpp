#include "control/StanceGrip.h"

#include <algorithm>
#include <utility>

namespace crawlsim {

namespace {
constexpr LimbJoint kGripped[2] = {LimbJoint::Flex, LimbJoint::Abd};
// m: the least lever used (the shoulder is 0.15-0.2 m above a planted hand; a body lying
// on its hand would otherwise get no bound at all).
constexpr double kMinLever = 0.05;
}  // namespace

StanceGrip::StanceGrip(const RobotModel& model)
    : model_(&model), arms_{calcArmGeometry(model, Hand::Left), calcArmGeometry(model, Hand::Right)} {}

void StanceGrip::update(const DecisionParams& p, const RobotSensors& sensors, const std::array<bool, 2>& on_mark,
                        const std::array<bool, 2>& in_stance) {
  const RobotModel& model = *model_;
  for (int hi = 0; hi < 2; ++hi) {
    HandGrip& g = hands_[hi];
    const ContactReading& c = sensors.contact[hi];  // sites 0, 1 are the hands
    if (p.grip <= 0 || !in_stance[hi]) g.gripping = false;
    else if (on_mark[hi] && c.touching) g.gripping = true;  // held until the swing, past the touch time
    if (!g.gripping) {
      g.rested = g.hovering = false;
      continue;
    }
    const Hand hand = static_cast<Hand>(hi);
    if (p.hover_hold > 0) updateHover(p.hover_hold, sensors, hand, g);
    else g.rested = g.hovering = false;  // turned off live: the grip's bound again
    // Both axes are about level through stance: a horizontal force at the contact acts on
    // them through the shoulder's height above it.
    const Eigen::Vector3d shoulder = sensors.torso_position + sensors.torso_rotation * arms_[hi].shoulder;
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

void StanceGrip::updateHover(double threshold, const RobotSensors& sensors, Hand hand, HandGrip& g) const {
  const int hi = static_cast<int>(hand);
  const ContactReading& c = sensors.contact[hi];
  if (c.touching && c.normal_force > threshold) {
    g.rest = sensors.hand_position[hi], g.rested = true, g.hovering = false;
    return;
  }
  if (!g.rested) return;
  // The rest point in the torso frame: its exact IK, or, for a point no posture inside the
  // joint ranges meets, the nearest one from the posture the arm has now.
  const Eigen::Vector3d target = sensors.torso_rotation.transpose() * (g.rest - sensors.torso_position);
  const ArmIkResult exact = solveArmIk(arms_[hi], target);
  if (exact.reachable) {
    g.hold = exact.angles;
  } else {
    g.hold = solveArmIkNearest(arms_[hi], target, getMeasuredArmAngles(sensors, hand));
  }
  g.hovering = true;
}

void StanceGrip::apply(JointCommand& command) const {
  for (int hi = 0; hi < 2; ++hi) {
    const HandGrip& g = hands_[hi];
    if (!g.gripping) continue;
    const Limb arm = armOf(static_cast<Hand>(hi));
    if (g.hovering) {  // all three joints to the rest point's posture, at rest
      const std::array<std::pair<LimbJoint, double>, 3> held{
          {{LimbJoint::Flex, g.hold.flex}, {LimbJoint::Abd, g.hold.abd}, {LimbJoint::Distal, g.hold.elbow}}};
      for (const auto& [j, angle] : held) {
        command.target[jointIndex(arm, j)] = angle;
        command.target_rate[jointIndex(arm, j)] = 0;
      }
      continue;
    }
    for (int j = 0; j < 2; ++j) {
      const int n = jointIndex(arm, kGripped[j]);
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
