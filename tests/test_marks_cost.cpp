// What makes many marks cheap must not change a result (issue 14, part 5): the arm's reach
// bound before the closest-posture IK (calcArmMaxReach), the default isReachable testing
// the landing distance before the IK, the skip of the landing prediction when no mark
// still to be taken can be a candidate, and mark{}'s one-pass reader. Each is checked
// against the full computation it stands for.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "support/Bits.h"
#include "ModelLoader.h"
#include "control/ArmKinematics.h"
#include "control/DecisionLayer.h"
#include "sim/Simulation.h"
#include "support/Process.h"

namespace crawlsim {
namespace {

const RobotModel& model() {
  static const RobotModel m = loadRobotModel(CRAWLSIM_MODEL_DIR "/icub_crawler.lua");
  return m;
}


// DecisionLayer::solveReachIk as it was before the reach bound: the closest-posture search
// for every target the exact and the pulled IK miss (30 iterations, kNearestIkIterations).
ArmIkResult fullReachIk(const DecisionLayer& d, const ControllerParams& p, Hand h, const Eigen::Vector3d& target) {
  const ArmGeometry& a = d.arm(h);
  ArmIkResult ik = solveArmIk(a, target);
  if (ik.reachable || !target.allFinite()) return ik;
  const double eMin = std::max(a.elbow_min, 1e-3);
  const double dReach = std::sqrt(a.upper * a.upper + a.lower * a.lower + 2 * a.upper * a.lower * std::cos(eMin)) - 1e-6;
  const Eigen::Vector3d rel = target - a.shoulder;
  const double dist = rel.norm();
  if (dist > dReach && dist - dReach <= p.decision.reach_slack) {
    ArmIkResult pulled = solveArmIk(a, a.shoulder + rel * (dReach / dist));
    if (pulled.reachable) return pulled;
  }
  if (p.decision.ik_tolerance > 0) {
    const Limb limb = armOf(h);
    const ArmAngles seed{model().joint(limb, LimbJoint::Flex).posture, model().joint(limb, LimbJoint::Abd).posture,
                         model().joint(limb, LimbJoint::Distal).posture};
    const ArmAngles q = solveArmIkNearest(a, target, seed, 30);
    if ((calcArmForwardKinematics(a, q) - target).norm() <= p.decision.ik_tolerance) {
      ik.reachable = true;
      ik.angles = q;
      ik.excess = 0;
    }
  }
  return ik;
}

}  // namespace

// |FK(q) - shoulder| <= calcArmMaxReach for every posture with the elbow in range, and the
// bound is reached (it is the arm's, not a guess); a range holding 0 gives L1 + L2.
TEST(MarksCost, ArmMaxReachBoundsEveryPostureAndIsReached) {
  std::mt19937_64 rng(5);
  for (const Hand h : {Hand::Left, Hand::Right}) {
    const ArmGeometry a = calcArmGeometry(model(), h);
    const double bound = calcArmMaxReach(a);
    EXPECT_LT(bound, a.upper + a.lower);  // the model's elbow range starts at 5.5 deg
    std::uniform_real_distribution<double> any(-4, 4), elbow(a.elbow_min, a.elbow_max);
    double most = 0;
    for (int k = 0; k < 200000; ++k) {
      const ArmAngles q{any(rng), any(rng), elbow(rng)};
      const double r = (calcArmForwardKinematics(a, q) - a.shoulder).norm();
      ASSERT_LE(r, bound + 1e-12) << "flex " << q.flex << " abd " << q.abd << " elbow " << q.elbow;
      most = std::max(most, r);
    }
    const double atMin = (calcArmForwardKinematics(a, {0.3, 0.2, a.elbow_min}) - a.shoulder).norm();
    EXPECT_NEAR(atMin, bound, 1e-12);
    EXPECT_GT(most, bound - 1e-3);
  }
  ArmGeometry g;
  g.upper = 0.2, g.lower = 0.1, g.elbow_min = -0.5, g.elbow_max = 1.0;
  EXPECT_DOUBLE_EQ(calcArmMaxReach(g), 0.3);
  g.elbow_min = 2 * M_PI - 0.1, g.elbow_max = 2 * M_PI + 0.2;  // holds 2 pi
  EXPECT_DOUBLE_EQ(calcArmMaxReach(g), 0.3);
  g.elbow_min = -2.0, g.elbow_max = -1.0;  // largest cos at -1
  EXPECT_NEAR(calcArmMaxReach(g), std::sqrt(0.05 + 0.04 * std::cos(-1.0)), 1e-15);
}

// The culled solveReachIk gives the answer of the full search, bit for bit, on a grid of
// targets around each shoulder reaching past the arm's reach plus the tolerance, for the
// default tolerance and slack and for wider ones; the grid holds targets of every kind.
TEST(MarksCost, CulledReachIkEqualsTheFullSearchOnAGrid) {
  for (const double tolerance : {0.015, 0.05}) {
    for (const double slack : {0.03, 0.1}) {
      ControllerParams p;
      p.decision.ik_tolerance = tolerance;
      p.decision.reach_slack = slack;
      const DecisionLayer d(model(), &p);
      long exact = 0, nearest = 0, culled = 0, searchedMiss = 0;
      for (const Hand h : {Hand::Left, Hand::Right}) {
        const ArmGeometry& a = d.arm(h);
        const double cut = calcArmMaxReach(a) + tolerance;
        for (int i = -15; i <= 15; ++i)
          for (int j = -15; j <= 15; ++j)
            for (int k = -15; k <= 15; ++k) {
              const Eigen::Vector3d target = a.shoulder + 0.03 * Eigen::Vector3d(i, j, k);
              const ArmIkResult got = d.solveReachIk(h, target);
              const ArmIkResult want = fullReachIk(d, p, h, target);
              ASSERT_EQ(got.reachable, want.reachable) << i << " " << j << " " << k;
              ASSERT_EQ(bits(got.angles.flex), bits(want.angles.flex));
              ASSERT_EQ(bits(got.angles.abd), bits(want.angles.abd));
              ASSERT_EQ(bits(got.angles.elbow), bits(want.angles.elbow));
              ASSERT_EQ(bits(got.excess), bits(want.excess));
              ASSERT_EQ(got.reason, want.reason);
              const double dist = (target - a.shoulder).norm();
              if (solveArmIk(a, target).reachable) ++exact;
              else if (got.reachable && dist > calcArmMaxReach(a)) ++nearest;  // accepted within the tolerance, past the arm
              else if (dist > cut) ++culled;
              else if (!got.reachable) ++searchedMiss;
            }
        // Just past the cut, along a few directions: the closest posture's hand is farther
        // than the tolerance (what the bound proves), and both answers agree.
        for (const Eigen::Vector3d& dir : {Eigen::Vector3d(-1, 0, 0), Eigen::Vector3d(0, a.side, 0),
                                           Eigen::Vector3d(-1, 0, -1).normalized(), Eigen::Vector3d(1, 0, -1).normalized()}) {
          const Eigen::Vector3d target = a.shoulder + dir * (cut + 1e-6);
          const Limb limb = armOf(h);
          const ArmAngles seed{model().joint(limb, LimbJoint::Flex).posture, model().joint(limb, LimbJoint::Abd).posture,
                               model().joint(limb, LimbJoint::Distal).posture};
          EXPECT_GT((calcArmForwardKinematics(a, solveArmIkNearest(a, target, seed, 30)) - target).norm(), tolerance);
          EXPECT_EQ(fullReachIk(d, p, h, target).reachable, d.solveReachIk(h, target).reachable);
        }
      }
      EXPECT_GT(exact, 1000);
      EXPECT_GT(nearest, 10) << "no target accepted by the closest posture past the arm's reach";
      EXPECT_GT(culled, 20000);
      EXPECT_GT(searchedMiss, 1000);
    }
  }
}

namespace {

struct Trace {
  std::vector<std::uint64_t> state;  // torso position and joint angles, every step
  std::vector<std::string> events;
};

// A run of `seconds` with these marks; `fullRule`: the default isReachable as it was (IK
// first, the full search) instead of the current one.
Trace runWith(const std::vector<Mark>& marks, double seconds, bool fullRule) {
  ControllerParams params;
  Simulation sim(model(), &params, PhysicsOptions{});
  sim.initialize();
  for (const auto& m : marks) sim.controller().decision().addMark(m);
  if (fullRule) {
    const ControllerParams* p = &params;
    sim.controller().decision().updRules().isReachable = [p](const DecisionLayer::Context& ctx, const Mark& m, Hand h) {
      const DecisionLayer& d = *ctx.layer;
      const ArmIkResult ik = fullReachIk(d, *p, h, d.calcMarkInTorso(ctx, m, h));
      const Eigen::Vector3d land = d.predictNaturalLanding(ctx, h);
      const Eigen::Vector2d bias = d.getLandingBias(ctx, h);
      if (!ik.reachable) return false;
      return std::hypot(land.x() + bias.x() - m.x, land.y() + bias.y() - m.y) <= p->decision.reach_distance;
    };
  }
  Trace t;
  const long n = std::lround(seconds / sim.getStepSize());
  for (long k = 0; k < n; ++k) {
    sim.step();
    const auto& s = sim.getSensors();
    for (int i = 0; i < 3; ++i) t.state.push_back(bits(s.torso_position[i]));
    for (const double q : s.q) t.state.push_back(bits(q));
    for (const auto& e : sim.controller().decision().takeEvents())
      t.events.push_back(std::string(toString(e.kind)) + " " + e.mark + " " + std::to_string(bits(e.t)) + " " +
                         std::to_string(bits(e.error_m)) + " " + e.detail);
  }
  return t;
}

}  // namespace

// A grid of marks every 5 cm around the hands' path (every reach path: exact IK, pulled,
// closest posture, culled): the run with the current rule and the run with the rule as it
// was give the same states at every step and the same events.
TEST(MarksCost, DefaultIsReachableDecidesAsTheFullRuleOnAGridCourse) {
  std::vector<Mark> marks;
  for (int i = 0; i <= 54; ++i)
    for (int j = 0; j <= 22; ++j) {
      Mark m;
      m.id = "g" + std::to_string(i) + "_" + std::to_string(j);
      m.x = 0.3 + 0.05 * i, m.y = -0.5 + 0.05 * j;
      marks.push_back(m);
    }
  const Trace now = runWith(marks, 8.0, false), before = runWith(marks, 8.0, true);
  // The rule said yes on this course and the reaches ran to touchdown. (On the 2 ms
  // explicit step one of them also stayed on its mark; on the 3 ms default none of the 8 in
  // 8 s does, nor any in 12 s: they touch down 2-8 cm off on this 5 cm grid. Not this test's
  // question.)
  long starts = 0, touchdowns = 0;
  for (const auto& e : now.events) starts += e.rfind("reach_start ", 0) == 0, touchdowns += e.rfind("touchdown ", 0) == 0;
  EXPECT_GE(starts, 3) << touchdowns;
  EXPECT_GE(touchdowns, 3) << starts;
  EXPECT_EQ(now.events, before.events);
  ASSERT_EQ(now.state.size(), before.state.size());
  EXPECT_TRUE(now.state == before.state) << "the states differ";
}

// 20 000 marks 1-2 m beside the path (inside the prediction's bound, never a candidate):
// the run is the run without them, bit for bit, and no reach starts.
TEST(MarksCost, FarMarksLeaveTheRunAsWithoutThem) {
  std::mt19937_64 rng(14);
  std::uniform_real_distribution<double> x(-1, 12), off(1.0, 2.0);
  std::vector<Mark> far;
  for (int i = 0; i < 20000; ++i) {
    Mark m;
    m.id = "f" + std::to_string(i);
    m.x = x(rng), m.y = 0.05 + (i % 2 == 0 ? 1 : -1) * off(rng);
    far.push_back(m);
  }
  const Trace with = runWith(far, 10.0, false), without = runWith({}, 10.0, false);
  for (const auto& e : with.events) EXPECT_NE(e.rfind("reach_start", 0), 0u) << e;
  ASSERT_EQ(with.state.size(), without.state.size());
  EXPECT_TRUE(with.state == without.state) << "far marks changed the run";
}

// The prediction skip's bound holds on a run: at every scan (a reach window of either
// hand) the predicted landing + bias lies within calcCandidateRadius minus the judge radius
// of the torso, so no candidate can lie beyond it; and the bound is not vacuous (within 3x).
TEST(MarksCost, CandidateRadiusBoundsEveryScansCandidates) {
  ControllerParams params;
  params.decision.reach_window_end = 0.85;  // scans over most of the swing, not only the default window's start
  Simulation sim(model(), &params, PhysicsOptions{});
  sim.initialize();
  for (int i = 0; i <= 20; ++i) {
    Mark m;
    m.id = "g" + std::to_string(i);
    m.x = 0.4 + 0.15 * i, m.y = (i % 3 - 1) * 0.12;
    sim.controller().decision().addMark(m);
  }
  DecisionLayer::Rules& rules = sim.controller().decision().updRules();
  const auto canStart = rules.canStartReach;
  long scans = 0;
  double worst = 0, slackest = 1e9;
  rules.canStartReach = [&](const DecisionLayer::Context& ctx, Hand h) {
    const bool yes = canStart(ctx, h);
    if (!yes) return yes;
    const DecisionLayer& d = *ctx.layer;
    const Eigen::Vector3d land = d.predictNaturalLanding(ctx, h);
    const Eigen::Vector2d bias = d.getLandingBias(ctx, h);
    const Eigen::Vector2d centre(land.x() + bias.x(), land.y() + bias.y());
    const double far = (centre - ctx.sensors->torso_position.head<2>()).norm() + d.calcJudgeRadius();
    const double bound = d.calcCandidateRadius(ctx, h);
    EXPECT_LE(far, bound) << "t = " << ctx.t;
    worst = std::max(worst, far / bound), slackest = std::min(slackest, bound / far);
    ++scans;
    return yes;
  };
  for (long k = 0; k < std::lround(10.0 / sim.getStepSize()); ++k) sim.step();
  std::printf("[ measured ] %ld scans: farthest candidate reach / bound up to %.3f (bound / farthest >= %.3f)\n", scans,
              worst, slackest);
  EXPECT_GT(scans, 500);
  EXPECT_LT(slackest, 3.0);
}

// The scan's kept state (the live-mark witness, the marks dropped from the front as met)
// is run state like the rest: a snapshot taken on a course with marks behind, near and
// beside the path branches into identical runs, and a reset run repeats the fresh one.
TEST(MarksCost, SnapshotOnAManyMarkCourseBranchesIntoIdenticalRuns) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> x(-1, 8), off(1.0, 2.0);
  std::vector<Mark> marks;
  for (int i = 0; i < 5000; ++i) {
    Mark m;
    m.id = "f" + std::to_string(i);
    m.x = x(rng), m.y = 0.05 + (i % 2 == 0 ? 1 : -1) * off(rng);
    marks.push_back(m);
  }
  for (int i = 0; i <= 40; ++i)
    for (int j = 0; j <= 10; ++j) {
      Mark m;
      m.id = "g" + std::to_string(i) + "_" + std::to_string(j);
      m.x = 0.3 + 0.07 * i, m.y = -0.35 + 0.07 * j;
      marks.push_back(m);
    }
  ControllerParams params;
  Simulation sim(model(), &params, PhysicsOptions{});
  sim.initialize();
  for (const auto& m : marks) sim.controller().decision().addMark(m);
  const SimulationSnapshot start = sim.saveState();
  auto runTo = [&sim](double t) {
    std::vector<std::uint64_t> out;
    std::vector<std::string> events;
    while (sim.getTime() < t - 1e-9) {
      sim.step();
      const auto& s = sim.getSensors();
      for (int i = 0; i < 3; ++i) out.push_back(bits(s.torso_position[i]));
      for (const double q : s.q) out.push_back(bits(q));
      for (const auto& e : sim.controller().decision().takeEvents())
        events.push_back(std::string(toString(e.kind)) + " " + e.mark + " " + std::to_string(bits(e.t)));
    }
    return std::make_pair(out, events);
  };
  const auto fresh = runTo(4.0);
  const SimulationSnapshot at = sim.saveState();
  const auto a = runTo(8.0);
  sim.restoreState(at);
  const auto b = runTo(8.0);
  long missed = 0;
  for (const auto& e : a.second) missed += e.rfind("missed ", 0) == 0;
  EXPECT_GT(missed, 100);  // marks were passed (and dropped from the front) after the snapshot
  EXPECT_EQ(a.second, b.second);
  EXPECT_TRUE(a.first == b.first) << "the branches differ";
  sim.restoreState(start);
  const auto again = runTo(4.0);
  EXPECT_EQ(fresh.second, again.second);
  EXPECT_TRUE(fresh.first == again.first) << "the run from the start snapshot differs";
}

// mark{}'s one-pass reader hands every unusual table to the field checks, whose messages
// stay as they were; a table whose fields come from a metatable is still read.
TEST(MarksCost, MarkReaderKeepsTheFieldMessages) {
  namespace fs = std::filesystem;
  const fs::path d = fs::temp_directory_path() / "crawlsim_marks_cost";
  fs::remove_all(d);
  fs::create_directories(d);
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"mark{ x = 1, y = 0, radus = 0.02 }", "mark{}: unknown field 'radus' (did you mean 'radius'?)"},
      {"mark{ x = \"1\", y = 0 }", "mark{}: field 'x' must be a number, got string"},
      {"mark{ x = 1, y = 0, radius = 0.6 }", "mark{}: field 'radius' must be in (0, 0.5] m, got 0.6"},
      {"mark{ x = 1, y = 0, hand = \"up\" }", "mark{}: field 'hand' must be \"left\" or \"right\", got \"up\""},
      {"mark{ x = 1 }", "mark{}: field 'y' is missing"},
      {"mark{ x = 0/0, y = 0 }", "mark{}: field 'x' must be finite"},
      {"mark{ x = 1, y = 0, [1] = 2 }", "mark{}: unknown field '(non-string key)'"},
      {"mark{ x = 1, y = 0, from = -1 }", "mark{}: field 'from' must be a finite time >= 0 s, got -1"},
      {"mark{ id = \"a\", x = 1, y = 0 } mark{ id = \"a\", x = 2, y = 0 }", "mark{}: id 'a' is used twice"},
  };
  int k = 0;
  for (const auto& [body, message] : cases) {
    const fs::path f = d / ("case" + std::to_string(k++) + ".lua");
    std::ofstream(f) << "scenario{ name = \"t\", duration = 0.1 }\n" << body << "\n";
    const auto r = test::runShell(std::string(CRAWLSIM_EXE) + " run " + f.string() + " --quiet --out " + (d / "out").string());
    EXPECT_EQ(r.code, 2) << body << "\n" << r.output;
    EXPECT_NE(r.output.find(message), std::string::npos) << body << "\n" << r.output;
  }
  const fs::path f = d / "meta.lua";
  std::ofstream(f) << "scenario{ name = \"t\", duration = 0.1 }\n"
                      "mark(setmetatable({ id = \"meta\" }, { __index = { x = 1, y = 0.5, hand = \"right\" } }))\n"
                      "mark{ id = \"plain\", x = 2, y = -0.25, radius = 0.04, hand = \"left\", from = 0 }\n"
                      "expect.that(\"marks read\", function()\n"
                      "  local a, b = sim.mark(\"meta\"), sim.mark(\"plain\")\n"
                      "  return a.x == 1 and a.y == 0.5 and a.radius == 0.03 and b.x == 2 and b.y == -0.25\n"
                      "     and b.radius == 0.04\n"
                      "end)\n";
  const auto r = test::runShell(std::string(CRAWLSIM_EXE) + " run " + f.string() + " --quiet --out " + (d / "out").string());
  EXPECT_EQ(r.code, 0) << r.output;
}

}  // namespace crawlsim
