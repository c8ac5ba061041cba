// The paper's hand-placement claims on the closed-loop Simbody crawler (issue: hand
// placement): speed recovery after a reach, two marks in a row, and robustness to where
// the mark lies relative to the natural landing.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <optional>
#include <vector>

#include "ModelLoader.h"
#include "sim/Simulation.h"

namespace crawlsim {
namespace {

const RobotModel& model() {
  static const RobotModel m = loadRobotModel(CRAWLSIM_MODEL_DIR "/icub_crawler.lua");
  return m;
}

struct RunResult {
  std::vector<Mark> marks;
  bool fell = false;
  std::vector<Touchdown> touchdowns;
  GaitMetrics metrics;
};

RunResult run(const std::vector<Mark>& marks, double seconds) {
  ControllerParams params;
  Simulation sim(model(), &params, PhysicsOptions{});
  sim.initialize();
  for (const auto& m : marks) sim.controller().decision().addMark(m);
  const long n = std::lround(seconds / sim.getStepSize());
  for (long k = 0; k < n; ++k) sim.step();
  return {sim.controller().decision().marks(), sim.metrics().fell(), sim.metrics().touchdowns(), sim.metrics()};
}

Mark makeMark(const char* id, double x, double y, Hand h) {
  Mark m;
  m.id = id, m.x = x, m.y = y, m.hand = h;
  return m;
}

// Natural landing of `limb`'s first touchdown after t0 in a plain crawl.
std::pair<double, double> naturalLanding(const RunResult& plain, const char* limb, double t0) {
  for (const auto& td : plain.touchdowns)
    if (td.limb == limb && td.t > t0) return {td.x, td.y};
  ADD_FAILURE() << "no touchdown of " << limb << " after " << t0;
  return {0, 0};
}

const RunResult& plainCrawl() {
  static const RunResult r = run({}, 15.0);
  return r;
}

// single_mark.lua: reached within 3 cm, no fall, and the mean forward speed over the 5 s
// after the reach within 20 % of the same interval of the plain crawl.
TEST(HandPlacement, SingleMarkSpeedRecovers) {
  const RunResult& plain = plainCrawl();
  const RunResult r = run({makeMark("m1", 1.442, 0.234, Hand::Left)}, 15.0);
  ASSERT_EQ(r.marks.size(), 1u);
  const Mark& m = r.marks[0];
  ASSERT_TRUE(m.reached);
  ASSERT_TRUE(m.error_m.has_value());
  EXPECT_LE(*m.error_m, 0.03);
  EXPECT_FALSE(r.fell);
  const double t0 = *m.reached_s, t1 = t0 + 5.0;
  const double vReach = r.metrics.distanceBetween(t0, t1) / 5.0;
  const double vPlain = plain.metrics.distanceBetween(t0, t1) / 5.0;
  std::printf("[ measured ] error %.4f m, speed after reach %.4f m/s vs plain %.4f m/s (ratio %.3f)\n", *m.error_m,
              vReach, vPlain, vReach / vPlain);
  EXPECT_GT(vPlain, 0.1);
  EXPECT_NEAR(vReach / vPlain, 1.0, 0.2);
}

// two_marks.lua: left then right at the very next step, both within 3 cm, no fall.
TEST(HandPlacement, TwoMarksInARow) {
  const RunResult r =
      run({makeMark("left_mark", 1.442, 0.234, Hand::Left), makeMark("right_mark", 1.597, -0.105, Hand::Right)}, 10.0);
  ASSERT_EQ(r.marks.size(), 2u);
  for (const auto& m : r.marks) {
    EXPECT_TRUE(m.reached) << m.id;
    ASSERT_TRUE(m.error_m.has_value()) << m.id;
    EXPECT_LE(*m.error_m, 0.03) << m.id;
    std::printf("[ measured ] %s error %.4f m\n", m.id.c_str(), *m.error_m);
  }
  EXPECT_FALSE(r.fell);
}

// Robustness: 18 marks, each in its own run, offset by -3, 0, +3 cm forward and sideways
// from where each hand lands in the plain crawl (fifth left and right landings). At least
// 10 must be reached within 3 cm without a fall. The marks are not tuned; the controller is.
TEST(HandPlacement, RobustToMarkOffsets) {
  const RunResult& plain = plainCrawl();
  struct Case {
    Hand hand;
    double dx, dy;
  };
  std::vector<Case> cases;
  for (Hand h : {Hand::Left, Hand::Right})
    for (double dx : {-0.03, 0.0, 0.03})
      for (double dy : {-0.03, 0.0, 0.03}) cases.push_back({h, dx, dy});
  const auto left = naturalLanding(plain, "left_arm", 4.5);
  const auto right = naturalLanding(plain, "right_arm", 5.0);
  int ok = 0;
  for (const auto& c : cases) {
    const auto base = c.hand == Hand::Left ? left : right;
    const RunResult r = run({makeMark("m", base.first + c.dx, base.second + c.dy, c.hand)}, 8.0);
    const Mark& m = r.marks[0];
    const bool good = m.reached && m.error_m && *m.error_m <= 0.03 && !r.fell;
    ok += good ? 1 : 0;
    std::printf("[ measured ] %-5s dx %+.2f dy %+.2f: reached %d error %s fell %d%s\n",
                std::string(handName(c.hand)).c_str(), c.dx, c.dy, m.reached ? 1 : 0,
                m.error_m ? std::to_string(*m.error_m).c_str() : "none", r.fell ? 1 : 0, good ? "" : "  <-- miss");
  }
  std::printf("[ measured ] %d of %zu reached within 3 cm without a fall\n", ok, cases.size());
  EXPECT_GE(cases.size(), 12u);
  EXPECT_GE(ok, 10);
}

}  // namespace
}  // namespace crawlsim
