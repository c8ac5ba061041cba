// Issue 12's bar after a single reach, which this revision meets: the heading back within
// 3 deg of the plain crawl's within 3 cycles and the speed over the next 5 s at least 0.9
// of it. (The course bars are in tests/pending/test_course.cpp: not reached yet.)
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

#include "ModelLoader.h"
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
