// HandContactDetector (control/HandContactEdges.h): a contact begins at the step the hand
// touches after a step it did not, and that start is a landing only in stance or in the
// last fifth of swing (earlier it is the lifting hand scuffing the ground); the first landing
// after the arm's swing began is the step's touchdown (a re-touch in stance is not a step).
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

TEST(HandContactEdges, ATouchdownIsTheFirstLandingOfEachStep) {
  HandContactDetector d;
  const auto progress = [](int) { return kLandingSwingProgress + 0.05; };
  // Left hand: lands in stance (the first landing counts), breaks contact mid-stance and
  // touches again (a landing, not a step), then swings and lands late in the swing.
  auto e = d.update(touching(true, false), {true, true}, progress);
  EXPECT_TRUE(e.landed[0]);
  EXPECT_TRUE(e.touchdown[0]);
  d.update(touching(false, false), {true, true}, progress);
  e = d.update(touching(true, false), {true, true}, progress);
  EXPECT_TRUE(e.landed[0]);
  EXPECT_FALSE(e.touchdown[0]);  // the same stance
  d.update(touching(false, false), {false, true}, progress);  // the swing begins, the hand lifts
  e = d.update(touching(true, false), {false, true}, progress);
  EXPECT_TRUE(e.landed[0]);
  EXPECT_TRUE(e.touchdown[0]);  // late in the swing: the next step's
  // A bounce before the stance: contact broken and begun again, still the same step.
  d.update(touching(false, false), {false, true}, progress);
  e = d.update(touching(true, false), {true, true}, progress);
  EXPECT_TRUE(e.landed[0]);
  EXPECT_FALSE(e.touchdown[0]);
  EXPECT_FALSE(e.touchdown[1]);  // the right hand never touched
}

}  // namespace
}  // namespace crawlsim
