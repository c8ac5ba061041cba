// NOT BUILT (tests/CMakeLists.txt globs tests/test_*.cpp only): issue 12's bars for hand
// placement along a course, not reached on this revision. Measured by copying this file to
// tests/ and running --gtest_filter='Course.Ten*' (revision 56f0eec, 10 courses x 8 marks):
//   defaults (planner off, decision.ik_tolerance 0.015):        7 of 80 reached, 6 of 27 reaches held within 1 cm
//   planner.enabled = 1:                                         15 of 80, 3 of 34, no fall
//   decision.anchor_stance = 1, anchor_nominal = 0:              17 of 80, 13 of 23, 2 of 10 fell
//   both:                                                         9 of 80, 2 of 23
// (bar: 72 of 80, 95 % held). The single-reach bar is met and built: tests/test_course.cpp.
// Move this test to tests/ once the controller reaches the bars; never lower them.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

#include "model/ModelLoader.h"
#include "sim/Simulation.h"

namespace crawlsim {
namespace {

const RobotModel& model() {
  static const RobotModel m = loadRobotModel(CRAWLSIM_MODEL_DIR "/icub_crawler.lua");
  return m;
}

double yawOf(const RobotSensors& s) { return std::atan2(s.torso_rotation(1, 0), s.torso_rotation(0, 0)); }

struct Reach {
  double max_slide = 0;  // m, from the touchdown point until the hand leaves the ground
};

struct CourseRun {
  std::vector<Mark> marks;
  std::vector<Reach> reaches;
  std::vector<double> t, x, yaw;  // torso samples every step
  bool fell = false;
};

CourseRun run(const std::vector<Mark>& marks, double seconds) {
  ControllerParams params;
  Simulation sim(model(), &params, PhysicsOptions{});
  sim.initialize();
  for (const auto& m : marks) sim.controller().decision().addMark(m);
  CourseRun r;
  std::array<bool, 2> tracking{};
  std::array<Eigen::Vector2d, 2> start{};
  std::array<int, 2> slot{};
  const long n = std::lround(seconds / sim.getStepSize());
  for (long k = 0; k < n; ++k) {
    sim.step();
    const auto& s = sim.getSensors();
    for (const auto& e : sim.controller().decision().takeEvents()) {
      if (e.kind != ReachEvent::Kind::Touchdown) continue;
      const int h = static_cast<int>(e.hand);
      tracking[h] = true;
      start[h] = s.hand_position[h].head<2>();
      slot[h] = static_cast<int>(r.reaches.size());
      r.reaches.push_back({});
    }
    for (int h = 0; h < 2; ++h) {
      if (!tracking[h]) continue;
      if (!s.contact[h].touching) {
        tracking[h] = false;
        continue;
      }
      auto& reach = r.reaches[slot[h]];
      reach.max_slide = std::max(reach.max_slide, (s.hand_position[h].head<2>() - start[h]).norm());
    }
    r.t.push_back(s.time), r.x.push_back(s.torso_position.x()), r.yaw.push_back(yawOf(s));
  }
  r.marks = sim.controller().decision().marks();
  r.fell = sim.metrics().fell();
  return r;
}

// scenarios/lib/helpers.lua's helpers.course, the same generator.
std::vector<Mark> layCourse(unsigned seed, double startX, double leftY, double rightY) {
  std::uint64_t state = (static_cast<std::uint64_t>(seed) * 2654435761ull + 12345ull) % 4294967296ull;
  auto uniform = [&state](double lo, double hi) {
    state = (1664525ull * state + 1013904223ull) % 4294967296ull;
    return lo + (hi - lo) * static_cast<double>(state) / 4294967296.0;
  };
  std::vector<Mark> out;
  double x = startX;
  Hand h = Hand::Left;
  for (int i = 1; i <= 8; ++i) {
    Mark m;
    m.id = "stone" + std::to_string(i);
    m.x = x;
    m.y = (h == Hand::Left ? leftY : rightY) + uniform(-0.06, 0.06);
    m.hand = h;
    out.push_back(m);
    x += uniform(0.30, 0.55);
    h = h == Hand::Left ? Hand::Right : Hand::Left;
  }
  return out;
}

const CourseRun& plainCrawl() {
  static const CourseRun r = run({}, 20.0);
  return r;
}

// Natural tracks of a plain crawl: the fifth landings (t > 4.5 s left, 5.0 s right).
std::pair<double, double> naturalTrack(double* startX) {
  ControllerParams params;
  Simulation sim(model(), &params, PhysicsOptions{});
  sim.initialize();
  const long n = std::lround(6.0 / sim.getStepSize());
  for (long k = 0; k < n; ++k) sim.step();
  double ly = 0, ry = 0;
  bool l = false, r = false;
  for (const auto& td : sim.metrics().touchdowns()) {
    if (!l && td.limb == "left_arm" && td.t > 4.5) ly = td.y, *startX = td.x, l = true;
    if (!r && td.limb == "right_arm" && td.t > 5.0) ry = td.y, r = true;
  }
  EXPECT_TRUE(l && r);
  return {ly, ry};
}

TEST(Course, TenSeededCoursesReachedWithTheHeadingHeld) {
  double startX = 0;
  const auto [leftY, rightY] = naturalTrack(&startX);
  int reached = 0, total = 0, held = 0, reaches = 0;
  for (unsigned seed = 1; seed <= 10; ++seed) {
    const CourseRun r = run(layCourse(seed, startX, leftY, rightY), 25.0);
    int ok = 0;
    for (const auto& m : r.marks)
      if (m.reached && m.error_m && *m.error_m <= 0.03) ++ok;
    reached += ok, total += static_cast<int>(r.marks.size());
    for (const auto& reach : r.reaches) held += reach.max_slide <= 0.01 ? 1 : 0;
    reaches += static_cast<int>(r.reaches.size());
    EXPECT_FALSE(r.fell) << "seed " << seed;
    // The course runs along +x: the heading at the end within 15 deg of it.
    EXPECT_LE(std::abs(r.yaw.back()) * 180 / M_PI, 15.0) << "seed " << seed;
    std::printf("[ measured ] seed %u: %d of %zu reached\n", seed, ok, r.marks.size());
  }
  std::printf("[ measured ] %d of %d reached within 3 cm; %d of %d reaches within 1 cm until lift-off\n", reached, total,
              held, reaches);
  EXPECT_GE(reached, 0.9 * total);
  ASSERT_GT(reaches, 0);
  EXPECT_GE(held, 0.95 * reaches);
}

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
