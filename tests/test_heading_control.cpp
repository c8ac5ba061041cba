// HeadingControl (control/HeadingControl.h): the steer settles at gain x the heading error
// (bounded by max_steer), at heading.gain for heading.target and at heading.follow_gain for
// the course guide's yaw, and stays exactly 0 while not engaged.
#include <gtest/gtest.h>

#include <cmath>

#include "control/HeadingControl.h"

namespace crawlsim {
namespace {

// Runs the hold for `seconds` at a constant measured yaw of 0 (the start heading).
double settledSteer(const HeadingParams& p, bool engaged, std::optional<double> course_yaw, double seconds = 10) {
  HeadingControl c(&p);
  const double dt = 0.003;
  for (int k = 0; k < std::lround(seconds / dt); ++k) c.update(0.0, dt, engaged, course_yaw);
  return c.getSteer();
}

TEST(HeadingControl, TheCourseGuidesYawIsSteeredAtItsOwnGain) {
  HeadingParams p;
  p.gain = 1.0, p.follow_gain = 2.0, p.max_steer = 0.3;
  p.target = 5.0;  // deg
  const double err = 5.0 * M_PI / 180.0;
  // Constant yaw: the filtered heading is 0, so the error is the target itself.
  EXPECT_NEAR(settledSteer(p, true, std::nullopt), 1.0 * err, 1e-9);
  EXPECT_NEAR(settledSteer(p, true, 0.1), 2.0 * 0.1, 1e-9);
  EXPECT_NEAR(settledSteer(p, true, -0.3), -0.3, 1e-9) << "bounded by max_steer";
  EXPECT_EQ(settledSteer(p, false, 0.1), 0.0) << "not engaged: exactly 0";
  p.follow_gain = 0.0;
  EXPECT_EQ(settledSteer(p, true, 0.1), 0.0) << "follow_gain 0: the guide does not steer";
}

TEST(HeadingControl, TheSteerChangesNoFasterThanItsRate) {
  HeadingParams p;
  p.follow_gain = 2.0, p.max_steer = 0.3, p.max_steer_rate = 1.0;
  HeadingControl c(&p);
  const double dt = 0.003;
  double last = 0;
  for (int k = 0; k < 200; ++k) {
    c.update(0.0, dt, true, 0.1);
    EXPECT_LE(std::abs(c.getSteer() - last), p.max_steer_rate * dt + 1e-12);
    last = c.getSteer();
  }
  EXPECT_NEAR(last, 0.2, 1e-9) << "0.6 s at 1/s: settled at follow_gain x 0.1";
}

}  // namespace
}  // namespace crawlsim
