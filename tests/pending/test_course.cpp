// NOT BUILT (tests/CMakeLists.txt globs tests/test_*.cpp only): issue 12's bars for hand
// placement along a course on the default ball hand, not reached there on this revision (its
// centre rolls). The firm palm configuration reaches them all, in the suite:
// Course.TenSeededCoursesHoldEachHandOnItsMarkOnTheFirmPalm. Measured by copying this file to
// tests/ and running --gtest_filter='Course.Ten*' (10 courses x 8 marks, the seed hashed
// into the generator; a reach's slide from touchdown until its arm's swing begins). The
// course bar's share reached, no fall and heading are met and in the suite since the crab
// step: Course.TenSeededCoursesReachedWithoutAFallAndTheHeadingHeld (tests/test_course.cpp).
//   this revision (fd7f004 and after), with the contact patch's travel (Reach::max_patch):
//     79 of 80 reached, 0 of 79 centres and 7 of 79 patches within 1 cm (the patch rolls);
//     CRAWLSIM_PENDING_PALM=1: 73 of 80 reached, 60 of 80 centres, 73 of 80 patches
//   why the centre cannot hold on this model: Course.APlantedHandsCentreMovesByItsSlipPlusItsRoll
//     (the ball hand rolls 1.3 cm with the forearm's turn); on models/icub_crawler_palm.lua
//     (palmModel(), the hand on a free wrist, its palm resisting the turn; not retuned):
//     71 of 80 reached; 76 of 77 reaches slid <= 1 cm on the ground, 29 of 77 kept the centre
//     within 1 cm until lift-off, 39 of 77 moved it more than 1 cm within 50 ms of touchdown
//     (the landing; on the ball hand 0 of 79 did: its centre moves in stance, by the roll)
//   with the crab step (heading.crab_gain 2, engaged from the start), courseParams():
//     79 of 80 reached; 75 of 79 reaches slid <= 1 cm on the ground, 0 of 79 kept the centre
//     within 1 cm until lift-off (gated on the first reach: 76, 62 of 76, 2 of 76)
//   with the forecast's aim correction (planner.aim_gain 0.5; main 44ebd48), courseParams():
//     68 of 80 reached; 55 of 69 reaches slid <= 1 cm on the ground, 0 of 69 kept the centre
//     within 1 cm until lift-off; no fall, final headings within 15 deg (69 of 80, 60 of 74
//     at d150714, the planner's forecast without it)
//   with the joint step planner (main 12954c0), courseParams(): 48 of 80 reached; 50 of 68
//     reaches slid <= 1 cm on the ground, 1 of 68 kept the centre within 1 cm until lift-off;
//     no fall, final headings within 15 deg (the planner was judged on 200 courses as well:
//     README, "Courses")
//   with the stance grip (decision.grip 0.4; main 8fa58b5), courseParams(): 40 of 80 reached;
//     40 of 56 reaches slid <= 1 cm on the ground, 10 of 56 kept the centre within 1 cm while
//     touching (the sphere rolls ~1 cm as the arm pivots), 0 of 56 until lift-off; no fall;
//     5 of the 56 slid more than 1 cm before their arm's stance began (main 0fee763)
//   before it, on the 3 ms implicit-contact default (d2c5946), courseParams() (planner on,
//     heading.follow_marks on): 31 of 80 reached, 2 of 49 reaches held within 1 cm (44 slid more than 1 cm on the ground), no fall,
//     final headings within 15 deg
//   on the old 2 ms explicit default (b29c1ba): courseParams() 29 of 80, 0 of 47 held; defaults 20 of 80;
//     before the hip sway and the guide (d3c68c6) 20 of 80, within 14.9 deg
// (bar: 72 of 80, 95 % held, 15 deg). The single-reach bar is met and built: tests/test_course.cpp.
// Move this test to tests/ once the ball hand reaches the held bar; never lower it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "../CourseRun.h"

namespace crawlsim {
namespace {

using namespace course;


TEST(Course, TenSeededCoursesHoldEachHandOnItsMark) {
  // CRAWLSIM_PENDING_PALM=1: on the palm configuration instead (models/icub_crawler_palm.lua,
  // a 1 ms step, decision.hover_hold 5 N; README "A hover hold, and the step, for the palm").
  // The firm palm configuration meets these bars and is in the suite:
  // Course.TenSeededCoursesHoldEachHandOnItsMarkOnTheFirmPalm (tests/test_course.cpp).
  const bool palm = std::getenv("CRAWLSIM_PENDING_PALM") != nullptr;
  const RobotModel& robot = palm ? palmModel() : model();
  ControllerParams params = courseParams();
  PhysicsOptions physics;
  if (palm) params.decision.hover_hold = 5, physics.step = 0.001;
  const TenCourses t = runTenCourses(robot, params, physics);
  for (const unsigned seed : t.fell) ADD_FAILURE() << "seed " << seed << " fell";
  for (const auto& [seed, heading] : t.headings) EXPECT_LE(heading, 15.0) << "seed " << seed;
  std::printf("[ measured ] %d of %d reached within 3 cm; %d of %d reaches within 1 cm until lift-off\n", t.reached, t.total,
              t.held, t.reaches);
  // The bar is on the hand's centre (rolling and sliding); this says how many slid (the
  // contact's integrated slip velocity) more than 1 cm, for the report.
  std::printf("[ measured ] %d of %d reaches slid more than 1 cm on the ground; %d of %d moved their centre more than 1 cm while touching\n",
              t.slid, t.reaches, t.shifted, t.reaches);
  // The part of it that lands with the arm still swinging forward (before its stance onset).
  std::printf("[ measured ] %d of %d reaches slid more than 1 cm before their arm's stance began\n", t.skidded, t.reaches);
  // ... and the part within the landing's transient (kLanding after touchdown).
  std::printf("[ measured ] %d of %d reaches moved their centre more than 1 cm within %.0f ms of touchdown\n", t.landed,
              t.reaches, 1000 * kLanding);
  // ... and how many moved their contact's stuck patch (sliding or rolling, without the pad's
  // elastic give) more than 1 cm.
  std::printf("[ measured ] %d of %d reaches moved their contact patch more than 1 cm\n", t.patched, t.reaches);
  EXPECT_GE(t.reached, 0.9 * t.total);
  ASSERT_GT(t.reaches, 0);
  EXPECT_GE(t.held, 0.95 * t.reaches);
}

}  // namespace
}  // namespace crawlsim
