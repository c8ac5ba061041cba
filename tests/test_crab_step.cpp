// The crab step (control/CrabStep.h): the sweep's signs push the torso the way the crab
// says, and the control settles at crab_gain x the distance to the line (bounded by
// crab_max), changes no faster than crab_rate, and is exactly 0 while not engaged.
#include <gtest/gtest.h>

#include <cmath>

#include "control/CrabStep.h"

namespace crawlsim {
namespace {

// Through a stance x rises; a planted limb whose abduction rises pushes its girdle away
// from its own side (the hand or knee stays, the shoulder or hip moves inward of it).
TEST(CrabStep, ALeftwardCrabAbductsTheRightLimbsAndAdductsTheLeftOnesThroughStance) {
  const double crab = 0.1, legs = 0.3, xOnset = -0.5, xEnd = 0.5;
  for (int n = 0; n < kNumLimbs; ++n) {
    const Limb l = limbAt(n);
    const double change = calcCrabSway(l, crab, legs, xEnd) - calcCrabSway(l, crab, legs, xOnset);
    const double share = isArm(l) ? 1.0 : legs;
    EXPECT_NEAR(change, (isLeft(l) ? -1.0 : 1.0) * crab * share * (xEnd - xOnset), 1e-15) << kLimbNames[n];
    EXPECT_EQ(calcCrabSway(l, 0.0, legs, xEnd), 0.0) << "no crab: nothing added";
  }
  // A crab the other way mirrors it.
  EXPECT_EQ(calcCrabSway(Limb::LeftArm, -crab, legs, xEnd), -calcCrabSway(Limb::LeftArm, crab, legs, xEnd));
}

double settledCrab(const HeadingParams& p, std::optional<double> across, bool engaged, double seconds = 5) {
  CrabControl c(&p);
  const double dt = 0.003;
  for (int k = 0; k < std::lround(seconds / dt); ++k) c.update(across, dt, engaged);
  return c.getCrab();
}

TEST(CrabStep, TheCrabSettlesAtItsGainTimesTheDistanceBoundedByItsMaximum) {
  HeadingParams p;
  p.crab_gain = 2.0, p.crab_max = 0.25, p.crab_rate = 2.0;
  EXPECT_NEAR(settledCrab(p, 0.05, true), 0.1, 1e-12);
  EXPECT_NEAR(settledCrab(p, -0.05, true), -0.1, 1e-12);
  EXPECT_NEAR(settledCrab(p, 0.5, true), 0.25, 1e-12) << "bounded by crab_max";
  EXPECT_EQ(settledCrab(p, 0.05, false), 0.0) << "not engaged: exactly 0";
  EXPECT_EQ(settledCrab(p, std::nullopt, true), 0.0) << "no line to follow: exactly 0";
  p.crab_gain = 0;
  EXPECT_EQ(settledCrab(p, 0.05, true), 0.0) << "crab_gain 0: off";
}

TEST(CrabStep, TheCrabChangesNoFasterThanItsRateAndReturnsToExactlyZero) {
  HeadingParams p;
  p.crab_gain = 2.0, p.crab_max = 0.25, p.crab_rate = 0.5;
  CrabControl c(&p);
  const double dt = 0.003;
  double last = 0;
  for (int k = 0; k < 1000; ++k) {
    c.update(k < 500 ? std::optional<double>(0.1) : std::nullopt, dt, true);
    EXPECT_LE(std::abs(c.getCrab() - last), p.crab_rate * dt + 1e-12);
    last = c.getCrab();
  }
  EXPECT_EQ(last, 0.0) << "1.5 s at 0.5 rad/s brought 0.2 back to exactly 0";
}

}  // namespace
}  // namespace crawlsim
