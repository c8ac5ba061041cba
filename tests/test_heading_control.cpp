// HeadingControl (control/HeadingControl.h): the steer settles at gain x the heading error
// (bounded by max_steer), at heading.gain for heading.target and at heading.follow_gain for
// the course guide's yaw, and stays exactly 0 while not engaged; with heading.keep_prior the
// heading held is the mean over the last whole gait cycle before the hold engaged.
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

// A trot's yaw: a heading c plus a wobble of one gait cycle (period T, the cycle limb in
// stance over its first 60 %). Engaged mid-cycle, the reference is c (the mean over the last
// whole cycle, to the rectangle rule's error), not the yaw of that instant, not the start's.
TEST(HeadingControl, KeepPriorHoldsTheMeanHeadingOfTheLastWholeCycle) {
  const double c = 0.07, A = 0.09, T = 1.024, dt = 0.001;
  auto yawAt = [&](double t) { return c * std::min(1.0, t / 2.0) + A * std::sin(2 * M_PI * t / T + 0.4); };
  for (const bool keep : {true, false}) {
    HeadingParams p;
    p.keep_prior = keep;
    p.gain = 1.0;
    HeadingControl hc(&p);
    const double tEngage = 5.3;  // mid-cycle: the wobble is at -0.05 rad there
    double t = 0;
    for (; t < tEngage; t += dt) hc.update(yawAt(t), dt, false, std::nullopt, std::fmod(t, T) < 0.6 * T);
    EXPECT_EQ(hc.getReference(), 0.0) << "not yet engaged";
    const double yaw0 = yawAt(0);
    hc.update(yawAt(t), dt, true, std::nullopt, std::fmod(t, T) < 0.6 * T);
    if (keep) {
      EXPECT_NEAR(hc.getReference(), c - yaw0, 2e-4) << "the mean over the last whole cycle, from the start's heading";
      EXPECT_GT(std::abs(yawAt(t) - yaw0 - (c - yaw0)), 0.03) << "the instant's yaw would be this far off";
    } else {
      EXPECT_EQ(hc.getReference(), 0.0) << "keep_prior off: the start's heading";
    }
    // The hold then steers toward the reference: at the mean heading the error is 0, so the
    // steer's mean over a whole cycle is ~0 with keep_prior, and -gain x the offset without.
    const double ref = hc.getReference();
    double sum = 0;
    const int n = static_cast<int>(std::lround(4 * T / dt));
    for (int k = 0; k < n; ++k, t += dt) {
      hc.update(yawAt(t), dt, true, std::nullopt, std::fmod(t, T) < 0.6 * T);
      sum += hc.getSteer();
    }
    EXPECT_NEAR(hc.getReference(), ref, 0.0) << "frozen once engaged";
    EXPECT_NEAR(sum / n, keep ? 0.0 : -(c - yaw0), 0.01);
  }
}

}  // namespace
}  // namespace crawlsim
