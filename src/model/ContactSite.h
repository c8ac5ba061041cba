#pragma once
// The contact spheres of the crawler. Hands, knees and feet carry the robot; the others
// must never touch the ground (their touching is a fall).
#include <array>
#include <string_view>

namespace crawlsim {

enum class ContactSite : int {
  LeftHand, RightHand, LeftKnee, RightKnee, LeftFoot, RightFoot,
  Pelvis, Trunk, Head, LeftUpperArm, RightUpperArm
};
constexpr int kNumContactSites = 11;
constexpr std::array<std::string_view, kNumContactSites> kContactSiteNames = {
    "left_hand", "right_hand", "left_knee", "right_knee", "left_foot", "right_foot",
    "pelvis", "trunk", "head", "left_upper_arm", "right_upper_arm"};
constexpr bool isSupportSite(ContactSite s) { return static_cast<int>(s) < 6; }
constexpr int index(ContactSite s) { return static_cast<int>(s); }

}  // namespace crawlsim
