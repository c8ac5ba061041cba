#pragma once
// Names of limbs and actuated joints, shared by every layer (no Simbody, no Lua).
#include <array>
#include <string_view>

namespace crawlsim {

enum class Limb : int { LeftArm = 0, RightArm = 1, LeftLeg = 2, RightLeg = 3 };
constexpr int kNumLimbs = 4;
constexpr int kJointsPerLimb = 3;
constexpr int kNumJoints = kNumLimbs * kJointsPerLimb;

// Joint slot inside a limb: flexion and abduction of the shoulder/hip, then elbow/knee.
enum class LimbJoint : int { Flex = 0, Abd = 1, Distal = 2 };

constexpr std::array<std::string_view, kNumLimbs> kLimbNames = {
    "left_arm", "right_arm", "left_leg", "right_leg"};

constexpr std::array<std::string_view, kNumJoints> kJointNames = {
    "left_shoulder_flex",  "left_shoulder_abd",  "left_elbow",
    "right_shoulder_flex", "right_shoulder_abd", "right_elbow",
    "left_hip_flex",       "left_hip_abd",       "left_knee",
    "right_hip_flex",      "right_hip_abd",      "right_knee"};

constexpr int index(Limb l) { return static_cast<int>(l); }
constexpr int jointIndex(Limb l, LimbJoint j) {
  return index(l) * kJointsPerLimb + static_cast<int>(j);
}
constexpr bool isArm(Limb l) { return l == Limb::LeftArm || l == Limb::RightArm; }
constexpr bool isLeft(Limb l) { return l == Limb::LeftArm || l == Limb::LeftLeg; }
constexpr Limb limbAt(int i) { return static_cast<Limb>(i); }

// Couplings of eq. 2: j = contralateral (same girdle), l = diagonal.
constexpr Limb contralateral(Limb l) {
  switch (l) {
    case Limb::LeftArm: return Limb::RightArm;
    case Limb::RightArm: return Limb::LeftArm;
    case Limb::LeftLeg: return Limb::RightLeg;
    default: return Limb::LeftLeg;
  }
}
constexpr Limb diagonal(Limb l) {
  switch (l) {
    case Limb::LeftArm: return Limb::RightLeg;
    case Limb::RightArm: return Limb::LeftLeg;
    case Limb::LeftLeg: return Limb::RightArm;
    default: return Limb::LeftArm;
  }
}

// Hands are the two arms: 0 = left, 1 = right.
enum class Hand : int { Left = 0, Right = 1 };
constexpr Limb armOf(Hand h) { return h == Hand::Left ? Limb::LeftArm : Limb::RightArm; }
constexpr std::string_view handName(Hand h) { return h == Hand::Left ? "left" : "right"; }

}  // namespace crawlsim
