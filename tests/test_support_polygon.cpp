// The reach safety check: the support-polygon geometry against closed-form cases, and the
// check itself on the crawler (a reach that makes the robot fall is refused).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "control/SupportPolygon.h"
#include "ModelLoader.h"
#include "sim/Simulation.h"
#include "support/PlainCrawl.h"

namespace crawlsim {
namespace {

TEST(SupportPolygon, HullOfASquareDropsInnerAndCollinearPoints) {
  const auto hull = calcConvexHull({{0, 0}, {1, 0}, {0.5, 0}, {1, 1}, {0, 1}, {0.5, 0.5}, {0.2, 0.7}, {1, 0}});
  ASSERT_EQ(hull.size(), 4u);
  // Counter-clockwise: every turn is to the left.
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Point2 a = hull[i], b = hull[(i + 1) % 4], c = hull[(i + 2) % 4];
    EXPECT_GT((b - a).x() * (c - b).y() - (b - a).y() * (c - b).x(), 0);
  }
}

TEST(SupportPolygon, MarginIsTheSignedDistanceToTheBoundary) {
  const auto sq = calcConvexHull({{0, 0}, {1, 0}, {1, 1}, {0, 1}});
  EXPECT_NEAR(calcSupportMargin(sq, {0.5, 0.5}), 0.5, 1e-15);
  EXPECT_NEAR(calcSupportMargin(sq, {0.5, 0.1}), 0.1, 1e-15);
  EXPECT_NEAR(calcSupportMargin(sq, {2.0, 0.5}), -1.0, 1e-15);
  EXPECT_NEAR(calcSupportMargin(sq, {2.0, 2.0}), -std::sqrt(2.0), 1e-15);  // nearest: a corner
  EXPECT_NEAR(calcSupportMargin(sq, {1.0, 0.3}), 0.0, 1e-15);
  // Triangle (0,0) (4,0) (0,3): inradius = area / semiperimeter = 6 / 6 = 1 at (1, 1).
  const auto tri = calcConvexHull({{0, 0}, {4, 0}, {0, 3}});
  EXPECT_NEAR(calcSupportMargin(tri, {1, 1}), 1.0, 1e-15);
  // Degenerate hulls have no inside.
  const auto seg = calcConvexHull({{0, 0}, {2, 0}});
  ASSERT_EQ(seg.size(), 2u);
  EXPECT_NEAR(calcSupportMargin(seg, {1, 0.5}), -0.5, 1e-15);
  EXPECT_NEAR(calcSupportMargin(seg, {3, 0}), -1.0, 1e-15);
  EXPECT_NEAR(calcSupportMargin(calcConvexHull({{1, 1}}), {1, 2}), -1.0, 1e-15);
}

TEST(SupportPolygon, RandomHullsContainTheirPoints) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<Point2> pts(3 + trial % 20);
    for (auto& p : pts) p = {u(rng), u(rng)};
    const auto hull = calcConvexHull(pts);
    ASSERT_GE(hull.size(), 3u);
    for (const auto& p : pts) EXPECT_GE(calcSupportMargin(hull, p), -1e-12);
    for (const auto& v : hull) EXPECT_NEAR(calcSupportMargin(hull, v), 0.0, 1e-12);
    // Centroid of the vertices is inside a convex polygon.
    Point2 c = Point2::Zero();
    for (const auto& v : hull) c += v;
    EXPECT_GT(calcSupportMargin(hull, c / static_cast<double>(hull.size())), 0);
  }
}

// The left hand put 19 cm behind its fifth natural landing (scenarios/lib/helpers.lua), a
// reach allowed by widening decision.reach_distance: without the check the robot tips
// over the planted hand once the right hand lifts; with it the reach is refused.
struct SafetyRun {
  bool fell = false;
  Mark mark;
};
// The left hand's fifth landing (the first after 4.5 s) in a plain crawl.
const Touchdown& fifthLeftLanding() {
  static const RobotModel model = loadRobotModel(CRAWLSIM_MODEL_DIR "/icub_crawler.lua");
  static const Touchdown land = test::findPlainCrawlTouchdown(model, "left_arm", 4.5);
  return land;
}
SafetyRun runFarBehindReach(bool check) {
  static const RobotModel model = loadRobotModel(CRAWLSIM_MODEL_DIR "/icub_crawler.lua");
  ControllerParams params;
  params.decision.reach_distance = 0.3;
  params.decision.safety_check = check ? 1 : 0;
  Simulation sim(model, &params, PhysicsOptions{});
  sim.initialize();
  Mark m;
  const Touchdown& land = fifthLeftLanding();
  m.id = "behind", m.x = land.x - 0.19, m.y = land.y, m.hand = Hand::Left;
  sim.controller().decision().addMark(m);
  const long n = std::lround(8.0 / sim.getStepSize());
  for (long k = 0; k < n && !sim.metrics().fell(); ++k) sim.step();
  return {sim.metrics().fell(), sim.controller().decision().marks().front()};
}

TEST(SafetyCheck, RefusesTheFarBehindReachThatFalls) {
  const SafetyRun without = runFarBehindReach(false);
  const SafetyRun with = runFarBehindReach(true);
  std::printf("[ measured ] 19 cm behind: without the check fell=%d attempts=%d; with it fell=%d attempts=%d "
              "unsafe_skips=%d\n", without.fell, without.mark.attempts, with.fell, with.mark.attempts, with.mark.unsafe_skips);
  EXPECT_TRUE(without.fell) << "the premise: this reach topples the robot";
  EXPECT_GE(without.mark.attempts, 1);
  EXPECT_FALSE(with.fell);
  EXPECT_GE(with.mark.unsafe_skips, 1);
  EXPECT_FALSE(with.mark.reached);
}

// A refusal is per mark: the same swing still takes a safe mark the hand is further from
// (the far-behind one is closer to the swinging hand, so it is judged first).
TEST(SafetyCheck, RefusalLeavesOtherMarksOpen) {
  static const RobotModel model = loadRobotModel(CRAWLSIM_MODEL_DIR "/icub_crawler.lua");
  ControllerParams params;
  params.decision.reach_distance = 0.3;
  Simulation sim(model, &params, PhysicsOptions{});
  sim.initialize();
  Mark behind, natural;
  const Touchdown& land = fifthLeftLanding();
  behind.id = "behind", behind.x = land.x - 0.19, behind.y = land.y, behind.hand = Hand::Left;
  natural.id = "natural", natural.x = land.x, natural.y = land.y + 0.01, natural.hand = Hand::Left;
  sim.controller().decision().addMark(behind);
  sim.controller().decision().addMark(natural);
  std::vector<ReachEvent> events;
  const long n = std::lround(6.0 / sim.getStepSize());
  for (long k = 0; k < n; ++k) {
    sim.step();
    for (auto& e : sim.controller().decision().takeEvents()) events.push_back(e);
  }
  const auto& marks = sim.controller().decision().marks();
  EXPECT_FALSE(sim.metrics().fell());
  EXPECT_GE(marks[0].unsafe_skips, 1);
  EXPECT_EQ(marks[0].attempts, 0);
  EXPECT_TRUE(marks[1].reached);
  // Refused, then the other mark started in the same swing.
  ASSERT_GE(events.size(), 2u);
  EXPECT_EQ(events[0].kind, ReachEvent::Kind::SkippedUnsafe);
  EXPECT_EQ(events[0].mark, "behind");
  EXPECT_EQ(events[1].kind, ReachEvent::Kind::ReachStart);
  EXPECT_EQ(events[1].mark, "natural");
  EXPECT_NEAR(events[1].t, events[0].t, 0.3);
}

}  // namespace
}  // namespace crawlsim
