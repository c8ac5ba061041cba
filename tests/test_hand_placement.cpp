// The paper's hand-placement claims on the closed-loop Simbody crawler (issue: hand
// placement): speed recovery after a reach, two marks in a row, and robustness to where
// the mark lies relative to the natural landing.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <optional>
#include <tuple>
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

RunResult run(const std::vector<Mark>& marks, double seconds, ControllerParams params = {}) {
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
  const auto land = naturalLanding(plain, "left_arm", 4.5);
  const RunResult r = run({makeMark("m1", land.first, land.second + 0.03, Hand::Left)}, 15.0);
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
  const auto left = naturalLanding(plainCrawl(), "left_arm", 4.5), right = naturalLanding(plainCrawl(), "right_arm", 5.0);
  const RunResult r = run({makeMark("left_mark", left.first, left.second + 0.03, Hand::Left),
                           makeMark("right_mark", right.first, right.second - 0.03, Hand::Right)},
                          10.0);
  ASSERT_EQ(r.marks.size(), 2u);
  for (const auto& m : r.marks) {
    EXPECT_TRUE(m.reached) << m.id;
    ASSERT_TRUE(m.error_m.has_value()) << m.id;
    EXPECT_LE(*m.error_m, 0.03) << m.id;
    std::printf("[ measured ] %s error %.4f m\n", m.id.c_str(), *m.error_m);
  }
  EXPECT_FALSE(r.fell);
}

// The paper's hand choice: a mark that names no hand is taken by the hand closer to it
// (DecisionLayer's default chooseHand). A mark 1 cm outside each hand's natural landing,
// each in its own run with no hand named: taken and reached by that hand.
TEST(HandPlacement, UnnamedMarkIsTakenByTheCloserHand) {
  const auto left = naturalLanding(plainCrawl(), "left_arm", 4.5), right = naturalLanding(plainCrawl(), "right_arm", 5.0);
  for (const auto& [land, side, want] : {std::tuple{left, 1.0, Hand::Left}, std::tuple{right, -1.0, Hand::Right}}) {
    Mark m;
    m.id = want == Hand::Left ? "near_left" : "near_right";
    m.x = land.first, m.y = land.second + side * 0.01;  // no m.hand
    const RunResult r = run({m}, 8.0);
    ASSERT_EQ(r.marks.size(), 1u);
    const Mark& got = r.marks[0];
    ASSERT_TRUE(got.used_hand.has_value()) << got.id << ": " << got.miss;
    EXPECT_EQ(*got.used_hand, want) << got.id;
    EXPECT_TRUE(got.reached) << got.id << ": " << got.miss;
    std::printf("[ measured ] %s taken by the %s hand, error %.4f m\n", got.id.c_str(),
                *got.used_hand == Hand::Left ? "left" : "right", got.error_m.value_or(-1));
  }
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

// A mark inward of a hand's track lies beyond the abduction stop (0 rad): no posture meets
// it exactly. Aimed at the closest posture within the ranges, the hand touches down inside
// the mark (3 cm radius); with the tolerance off, the exact IK refuses it and the miss says
// so. (Whether it then stays the touch time is the planted hand's slide, issue 12: the
// right hand measured here touched down 1.8 cm off and slid out after 0.31 s.)
TEST(HandPlacement, InwardOfTheAbductionStopIsAimedAtTheClosestPosture) {
  const RunResult& plain = plainCrawl();
  struct Case {
    Hand hand;
    const char* limb;
    double t0, inward;  // inward: +y for the right hand, -y for the left
  };
  // Inward of the stop, by less than ik_tolerance: on the default 3 ms step the right hand
  // lands ~1 cm further out than on the 2 ms explicit one, and 5 cm inward was met exactly.
  for (const Case& c : {Case{Hand::Left, "left_arm", 4.5, -0.05}, Case{Hand::Right, "right_arm", 5.0, 0.06}}) {
    const auto land = naturalLanding(plain, c.limb, c.t0);
    const Mark mark = makeMark("m", land.first, land.second + c.inward, c.hand);
    const RunResult r = run({mark}, 8.0);
    ASSERT_TRUE(r.marks[0].error_m) << c.limb << ": " << r.marks[0].miss;
    std::printf("[ measured ] %s %.0f cm inward: reached %d, touched down %.3f m off\n", c.limb, 100 * std::abs(c.inward),
                r.marks[0].reached ? 1 : 0, *r.marks[0].error_m);
    EXPECT_LE(*r.marks[0].error_m, r.marks[0].radius) << c.limb;
    EXPECT_FALSE(r.fell) << c.limb;

    ControllerParams exact;
    exact.decision.ik_tolerance = 0;
    const RunResult refused = run({mark}, 8.0, exact);
    EXPECT_FALSE(refused.marks[0].reached) << c.limb;
    // The exact IK refuses it: no reach starts, and at the closest landing the IK found no
    // posture. (The miss names the run's last encounter: on a 3 ms step a later natural
    // touchdown came 3.0 cm from this mark and left it, which is what it then says.)
    EXPECT_FALSE(refused.marks[0].reach_start_s) << c.limb << ": " << refused.marks[0].miss;
    EXPECT_FALSE(refused.marks[0].ik_reachable_at_closest) << c.limb << ": " << refused.marks[0].miss;
  }
}

// The closest-posture IK against forward kinematics: targets inward of the abduction stop
// come back with every angle inside its range and the hand where FK of those angles puts it,
// no farther from the target than the tolerance allows; targets beyond it stay refused.
TEST(HandPlacement, ClosestPostureIkAgreesWithForwardKinematics) {
  ControllerParams params;
  const DecisionLayer d(model(), &params);
  for (Hand h : {Hand::Left, Hand::Right}) {
    const ArmGeometry& a = d.arm(h);
    const double side = h == Hand::Left ? 1.0 : -1.0;  // +y is outward for the left arm
    // A reachable posture with abduction at its stop, then targets moved inward of it.
    const ArmAngles onStop{0.5 * (a.flex_min + a.flex_max), a.abd_min, 0.5 * (a.elbow_min + a.elbow_max)};
    const Eigen::Vector3d base = calcArmForwardKinematics(a, onStop);
    int accepted = 0;
    for (double inward : {0.005, 0.01, 0.014, 0.02, 0.04}) {
      const Eigen::Vector3d target = base - side * inward * Eigen::Vector3d::UnitY();
      const ArmIkResult ik = d.solveReachIk(h, target);
      if (!ik.reachable) {
        EXPECT_GT(inward, params.decision.ik_tolerance) << "refused at " << inward;
        continue;
      }
      ++accepted;
      EXPECT_GE(ik.angles.abd, a.abd_min - 1e-12);
      EXPECT_LE(ik.angles.flex, a.flex_max + 1e-12);
      EXPECT_GE(ik.angles.flex, a.flex_min - 1e-12);
      EXPECT_LE(ik.angles.elbow, a.elbow_max + 1e-12);
      EXPECT_GE(ik.angles.elbow, a.elbow_min - 1e-12);
      EXPECT_LE((calcArmForwardKinematics(a, ik.angles) - target).norm(), params.decision.ik_tolerance + 1e-9) << inward;
    }
    EXPECT_GE(accepted, 3) << "targets within the tolerance inward of the stop are aimed at";
  }
}

// Gait adaptation (planner.*): a mark half a stride beyond a natural landing is out of the
// reach of both that landing and the next (reach_distance 0.12 m). With the step planner the
// strides before it shorten so a later landing of its hand comes onto it (touchdown inside
// the mark); without, no reach starts. (Measured: touched down 13 and 4 mm off, then slid
// out before the touch time — the planted hand's slide is still open, issue 12.)
TEST(HandPlacement, PlannerShortensTheStridesOntoAMarkBetweenLandings) {
  const RunResult& plain = plainCrawl();
  for (const auto& [hand, limb, t0] : {std::tuple{Hand::Left, "left_arm", 4.5}, std::tuple{Hand::Right, "right_arm", 5.0}}) {
    const auto land = naturalLanding(plain, limb, t0);
    const Mark mark = makeMark("m", land.first + 0.14, land.second, hand);
    ControllerParams off;
    const RunResult without = run({mark}, 10.0, off);
    ControllerParams on;
    on.planner.enabled = 1;
    const RunResult with = run({mark}, 10.0, on);
    std::printf("[ measured ] %s mark 0.14 m beyond a landing: planner off reached %d (%s), on reached %d error %.3f\n", limb,
                without.marks[0].reached ? 1 : 0, without.marks[0].miss.c_str(), with.marks[0].reached ? 1 : 0,
                with.marks[0].error_m.value_or(-1));
    EXPECT_FALSE(without.marks[0].reached) << limb;
    EXPECT_FALSE(without.marks[0].touchdown_s) << limb << ": no reach starts without the planner";
    ASSERT_TRUE(with.marks[0].error_m) << limb << ": " << with.marks[0].miss;
    EXPECT_LE(*with.marks[0].error_m, with.marks[0].radius) << limb;
    EXPECT_FALSE(with.fell) << limb;
  }
}

}  // namespace
}  // namespace crawlsim
