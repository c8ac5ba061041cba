// Issue 12's bar after a single reach, which this revision meets: the heading back within
// 3 deg of the plain crawl's within 3 cycles and the speed over the next 5 s at least 0.9
// of it. (The course bars are in tests/pending/test_course.cpp: not reached yet.)
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

#include "CourseRun.h"

namespace crawlsim {
namespace {
using namespace course;

// After a single reach: the heading back within 3 deg of the plain crawl's within 3 cycles
// (1.024 s each), and the speed over the next 5 s at least 0.9 of the plain crawl's.
TEST(Course, SingleReachHeadingAndSpeedRecover) {
  double startX = 0;
  const auto [leftY, rightY] = naturalTrack(&startX);
  (void)rightY;
  Mark m;
  m.id = "m", m.x = startX, m.y = leftY + 0.03, m.hand = Hand::Left;
  const CourseRun r = run({m}, 15.0);
  const CourseRun& plain = plainCrawl();
  ASSERT_TRUE(r.marks[0].reached);
  const double t0 = *r.marks[0].reached_s;
  auto at = [](const CourseRun& c, const std::vector<double>& v, double t) {
    std::size_t i = 0;
    while (i + 1 < c.t.size() && c.t[i] < t) ++i;
    return v[i];
  };
  const double dYaw = (at(r, r.yaw, t0 + 3 * 1.024) - at(plain, plain.yaw, t0 + 3 * 1.024)) * 180 / M_PI;
  const double v = (at(r, r.x, t0 + 5) - at(r, r.x, t0)) / 5, vPlain = (at(plain, plain.x, t0 + 5) - at(plain, plain.x, t0)) / 5;
  std::printf("[ measured ] heading 3 cycles after the reach %.2f deg off the plain crawl's; speed ratio %.3f\n", dYaw,
              v / vPlain);
  EXPECT_LE(std::abs(dYaw), 3.0);
  EXPECT_GE(v / vPlain, 0.9);
}

}  // namespace
}  // namespace crawlsim
