// HandContactDetector (control/HandContactEdges.h): a contact begins at the step the hand
// touches after a step it did not, and that start is a landing only in stance or in the
// last fifth of swing (earlier it is the lifting hand scuffing the ground).
#include <gtest/gtest.h>

#include "control/HandContactEdges.h"

namespace crawlsim {
namespace {

RobotSensors touching(bool left, bool right) {
  RobotSensors s;
  s.contact[0].touching = left, s.contact[1].touching = right;
  return s;
}

TEST(HandContactEdges, ABeginningIsTheFirstTouchingStepAndALandingIsNotAScuff) {
  HandContactDetector d;
  const std::array<bool, 2> stance{true, false};
  const std::array<double, 2> swing{-1.0, 0.3};  // the right hand early in its swing
  const auto progress = [&swing](int h) { return swing[h]; };
  auto e = d.update(touching(true, true), stance, progress);
  EXPECT_TRUE(e.began[0]);
  EXPECT_TRUE(e.landed[0]);
  EXPECT_TRUE(e.began[1]);
  EXPECT_FALSE(e.landed[1]);  // a scuff at 30 % of the swing
  e = d.update(touching(true, true), stance, progress);
  EXPECT_FALSE(e.began[0]);  // still down: no new start
  EXPECT_FALSE(e.began[1]);
  e = d.update(touching(false, false), stance, progress);
  EXPECT_FALSE(e.began[0] || e.began[1] || e.landed[0] || e.landed[1]);
  const std::array<double, 2> late{0.5, kLandingSwingProgress + 0.01};
  e = d.update(touching(false, true), {false, false}, [&late](int h) { return late[h]; });
  EXPECT_TRUE(e.began[1]);
  EXPECT_TRUE(e.landed[1]);  // late in swing: a landing
  d.reset();
  EXPECT_TRUE(d.update(touching(false, true), stance, progress).began[1]);  // reset forgets the last contact
}

}  // namespace
}  // namespace crawlsim
