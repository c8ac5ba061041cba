// Oracle tests of the controller running in closed loop with the Simbody crawler
// (crawlsim::Simulation, default model, default PhysicsOptions and ControllerParams).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include "support/Bits.h"
#include "ModelLoader.h"
#include "sim/Simulation.h"
#include "support/PlainCrawl.h"

namespace crawlsim {
namespace {

const RobotModel& defaultModel() {
  static const RobotModel m = loadRobotModel(CRAWLSIM_MODEL_DIR "/icub_crawler.lua");
  return m;
}


long stepsFor(const Simulation& sim, double seconds) { return std::lround(seconds / sim.getStepSize()); }

constexpr std::array<int, 6> kArmJoints = {
    jointIndex(Limb::LeftArm, LimbJoint::Flex),  jointIndex(Limb::LeftArm, LimbJoint::Abd),
    jointIndex(Limb::LeftArm, LimbJoint::Distal), jointIndex(Limb::RightArm, LimbJoint::Flex),
    jointIndex(Limb::RightArm, LimbJoint::Abd),   jointIndex(Limb::RightArm, LimbJoint::Distal)};

// scenarios/single_mark.lua: the left hand onto a mark 3 cm outside its fifth landing.
// scenarios/single_mark.lua's mark: 3 cm outside the left hand's fifth landing (the first
// after 4.5 s) in a plain crawl, taken from that crawl.
Mark singleMark() {
  static const Touchdown land = test::findPlainCrawlTouchdown(defaultModel(), "left_arm", 4.5);
  Mark m;
  m.id = "m1";
  m.x = land.x;
  m.y = land.y + 0.03;
  m.hand = Hand::Left;
  return m;
}

// 5. Without marks the decision layer never switches a discrete primitive on: every
// discrete output stays exactly 0, so target = rhythmic + 0 is the rhythmic target bit
// for bit (and the command really is what the controller reports).
TEST(Controller, NoMarkTargetIsPurelyRhythmic) {
  ControllerParams params;
  params.planner.enabled = 1;  // switched on, the step planner must still be idle without marks
  // and so must the hands' holds and the swing on unloading (they act on hands on a mark):
  // the rhythm itself is the one of a run with them off, bit for bit.
  params.decision.hover_hold = 5;
  params.decision.swing_on_unload = true;
  ControllerParams plainParams;
  Simulation sim(defaultModel(), &params, PhysicsOptions{}), plain(defaultModel(), &plainParams, PhysicsOptions{});
  sim.initialize();
  plain.initialize();
  const long n = stepsFor(sim, 3.0);
  long mismatches = 0, nonzero = 0, offPlain = 0;
  for (long k = 0; k <= n; ++k) {
    if (k > 0) sim.step(), plain.step();
    const Controller& c = sim.controller();
    for (int j = 0; j < kNumJoints; ++j)
      if (bits(c.getCommand().target[j]) != bits(plain.controller().getCommand().target[j]) && offPlain++ < 5)
        ADD_FAILURE() << "t=" << sim.getTime() << " " << kJointNames[j] << ": target " << c.getCommand().target[j]
                      << " != the plain run's " << plain.controller().getCommand().target[j];
    for (int j = 0; j < kNumJoints; ++j) {
      if (bits(c.getCommand().target[j]) != bits(c.calcRhythmicTarget(j))) {
        if (mismatches++ < 5)
          ADD_FAILURE() << "t=" << sim.getTime() << " " << kJointNames[j] << ": target " << c.getCommand().target[j]
                        << " != rhythmic " << c.calcRhythmicTarget(j);
      }
      if (c.getDiscrete(j) != 0.0 && nonzero++ < 5)
        ADD_FAILURE() << "t=" << sim.getTime() << " " << kJointNames[j] << ": discrete " << c.getDiscrete(j);
    }
    for (int h = 0; h < 2; ++h) EXPECT_FALSE(c.decision().getGoal(static_cast<Hand>(h)).active);
    // The heading hold and the step planner are idle without marks: no stride asymmetry,
    // mu as set (issue 12: with no mark the joint targets are the rhythmic ones).
    EXPECT_EQ(c.heading().getSteer(), 0.0);
    EXPECT_EQ(c.planner().getMuScale(), 1.0);
    EXPECT_EQ(bits(c.getCpg().params().mu), bits(params.cpg.mu));
  }
  EXPECT_EQ(mismatches, 0);
  EXPECT_EQ(nonzero, 0);
  EXPECT_EQ(offPlain, 0);
  EXPECT_NEAR(sim.getTime(), 3.0, 1e-9);
  // It did crawl (the test is not vacuous): the rhythmic targets moved.
  EXPECT_GT(sim.getSensors().torso_position.x(), 0.2);
}

// 6. One mark (scenarios/single_mark.lua): reached within 3 cm; once the goal is released
// the discrete primitives decay (critically damped, gamma = 25 1/s: from 0.6 rad,
// 0.6 (1 + 13.75) exp(-13.75) = 1e-5 rad after 1.1 s), so within one gait cycle the arm
// targets are back on their rhythmic values.
TEST(Controller, SingleMarkReachedAndReleased) {
  ControllerParams params;
  Simulation sim(defaultModel(), &params, PhysicsOptions{});
  sim.controller().decision().addMark(singleMark());
  sim.initialize();
  const long n = stepsFor(sim, 8.0);
  std::optional<double> tRelease;
  double maxDiscreteAfter = 0, maxOffsetAfter = 0, maxDiscreteEver = 0, tLastBig = -1;
  long checkedSteps = 0;
  for (long k = 0; k < n; ++k) {
    sim.step();
    const double t = sim.getTime();
    for (const ReachEvent& e : sim.controller().decision().takeEvents()) {
      std::printf("  t=%.3f %s %s hand=%s err=%.4f %s\n", e.t, toString(e.kind), e.mark.c_str(),
                  std::string(handName(e.hand)).c_str(), e.error_m, e.detail.c_str());
      if (e.kind == ReachEvent::Kind::Released && !tRelease) tRelease = e.t;
      if (e.kind == ReachEvent::Kind::ReachStart && tRelease)
        ADD_FAILURE() << "a new reach started at " << e.t << " after the release";
    }
    const Controller& c = sim.controller();
    for (int j : kArmJoints) {
      const double d = std::abs(c.getDiscrete(j));
      maxDiscreteEver = std::max(maxDiscreteEver, d);
      if (tRelease && d >= 1e-3) tLastBig = t;
      if (tRelease && t >= *tRelease + 1.1 - 1e-9) {
        maxDiscreteAfter = std::max(maxDiscreteAfter, d);
        maxOffsetAfter = std::max(maxOffsetAfter, std::abs(c.getCommand().target[j] - c.calcRhythmicTarget(j)));
        ++checkedSteps;
      }
    }
  }
  const Mark& m = sim.controller().decision().marks().at(0);
  std::printf("single mark: reached=%d error=%.4f m reached_s=%.3f; release at %.3f s, discrete >= 1e-3 until "
              "%.3f s (%.3f s after); after release + 1.1 s: max |discrete| %.3e, max |target - rhythmic| %.3e "
              "(max |discrete| during the reach %.3f rad)\n",
              m.reached, m.error_m.value_or(-1), m.reached_s.value_or(-1), tRelease.value_or(-1), tLastBig,
              tRelease ? tLastBig - *tRelease : -1, maxDiscreteAfter, maxOffsetAfter, maxDiscreteEver);
  EXPECT_TRUE(m.reached);
  ASSERT_TRUE(m.error_m.has_value());
  EXPECT_LE(*m.error_m, 0.03);
  ASSERT_TRUE(m.used_hand.has_value());
  EXPECT_EQ(*m.used_hand, Hand::Left);
  ASSERT_TRUE(tRelease.has_value()) << "the goal was never released";
  EXPECT_GT(maxDiscreteEver, 0.05);  // the discrete primitive did act
  ASSERT_GT(checkedSteps, 0) << "the release came too late to check a full cycle after it";
  EXPECT_LT(maxDiscreteAfter, 1e-3);
  EXPECT_LT(maxOffsetAfter, 1e-3);
}

// 7. Determinism: same model, same parameters, same mark give the same trajectory bit
// for bit, whether two simulations run side by side or one is re-initialized. 6 s, so
// that the reach (starts at 4.5 s) and the decision layer's state are part of it.
struct Sample {
  Eigen::Vector3d torso;
  std::array<double, kNumJoints> q;
};
bool sameBits(const Sample& a, const Sample& b) {
  for (int r = 0; r < 3; ++r)
    if (bits(a.torso[r]) != bits(b.torso[r])) return false;
  for (int j = 0; j < kNumJoints; ++j)
    if (bits(a.q[j]) != bits(b.q[j])) return false;
  return true;
}
Sample sample(const Simulation& s) { return {s.getSensors().torso_position, s.getSensors().q}; }

TEST(Controller, DeterministicSideBySide) {
  ControllerParams pa, pb;
  Simulation a(defaultModel(), &pa, PhysicsOptions{}), b(defaultModel(), &pb, PhysicsOptions{});
  a.controller().decision().addMark(singleMark());
  b.controller().decision().addMark(singleMark());
  a.initialize();
  b.initialize();
  const long n = stepsFor(a, 6.0);
  long firstDiff = -1;
  for (long k = 0; k <= n && firstDiff < 0; ++k) {
    if (k > 0) {
      a.step();
      b.step();
    }
    if (!sameBits(sample(a), sample(b)) || bits(a.getTime()) != bits(b.getTime())) firstDiff = k;
  }
  EXPECT_EQ(firstDiff, -1) << "trajectories differ from step " << firstDiff;
  const Mark& m = a.controller().decision().marks().at(0);
  std::printf("determinism: %ld steps bitwise identical; reach started: %s\n", n,
              m.reach_start_s ? std::to_string(*m.reach_start_s).c_str() : "no (decision layer idle)");
  EXPECT_GT(a.getSensors().torso_position.x(), 0.2);
}

TEST(Controller, DeterministicAfterReinitialize) {
  ControllerParams params;
  Simulation sim(defaultModel(), &params, PhysicsOptions{});
  sim.controller().decision().addMark(singleMark());
  sim.initialize();
  const long n = stepsFor(sim, 6.0);
  std::vector<Sample> first;
  first.reserve(n + 1);
  first.push_back(sample(sim));
  for (long k = 0; k < n; ++k) {
    sim.step();
    first.push_back(sample(sim));
  }
  sim.initialize();
  long firstDiff = -1;
  for (long k = 0; k <= n && firstDiff < 0; ++k) {
    if (k > 0) sim.step();
    if (!sameBits(sample(sim), first[k])) firstDiff = k;
  }
  EXPECT_EQ(firstDiff, -1) << "the second run differs from step " << firstDiff;
}

// 8. Changing mu online (3 s into a 9 s run, 0.3 -> 0.2). The CPG state is continuous and
// mu only enters its derivative, so the shoulder flexion target (posture - x) cannot jump:
// its largest one-step change in the 0.1 s after the change stays below 1.5x the largest
// of the second before.
// Amplitude: not proportional to mu. In trot the couplings of eq. 2 add
// -c1 y_j + c2 y_l = (c1 + c2) y_i, a mu-independent negative damping, so the orbit is
// wider than mu and shrinks less than mu does (x amplitude 0.363 at mu = 0.3, 0.297 at
// 0.2, still 0.242 at 0.1; docs/fig4_modulation.png shows the same ~18 %). So: smaller by
// at least 15 % (a 20 % bound fails at 18.2 %), and the same orbit as a CPG started at
// mu = 0.2 (the change leaves no memory), within 1 %.
struct SeriesStats {
  double maxStep = 0, lo = 1e9, hi = -1e9;
  void add(double v) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  double amplitude() const { return 0.5 * (hi - lo); }
};
TEST(Controller, OnlineMuChangeIsSmooth) {
  ControllerParams params;
  Simulation sim(defaultModel(), &params, PhysicsOptions{});
  sim.initialize();
  const double h = sim.getStepSize();
  const long n = stepsFor(sim, 9.0), nChange = stepsFor(sim, 3.0);
  const std::array<int, 2> flex = {jointIndex(Limb::LeftArm, LimbJoint::Flex), jointIndex(Limb::RightArm, LimbJoint::Flex)};
  std::array<SeriesStats, 2> before, after, early, late;
  std::array<double, 2> prev{};
  for (int i = 0; i < 2; ++i) prev[i] = sim.controller().getCommand().target[flex[i]];
  for (long k = 1; k <= n; ++k) {
    if (k == nChange + 1) params.cpg.mu = 0.2;  // takes effect on this step
    sim.step();
    const double t = k * h;
    for (int i = 0; i < 2; ++i) {
      const double target = sim.controller().getCommand().target[flex[i]];
      const double d = std::abs(target - prev[i]);
      prev[i] = target;
      if (k > nChange - stepsFor(sim, 1.0) && k <= nChange) before[i].maxStep = std::max(before[i].maxStep, d);
      if (k > nChange && k <= nChange + stepsFor(sim, 0.1)) after[i].maxStep = std::max(after[i].maxStep, d);
      if (t > 3.0 - 2.2 - 1e-9 && k <= nChange) early[i].add(target);
      if (t > 9.0 - 2.2 - 1e-9) late[i].add(target);
    }
  }
  // Reference: the CPG alone (it runs open loop in Controller) started at mu = 0.2,
  // amplitude of the left arm's x over 2.2 s after 10 s.
  double reference = 0;
  {
    CpgParams p = params.cpg;
    const Cpg cpg(&p);
    CpgState s = Cpg::trotStart(p);
    SeriesStats x;
    for (long k = 1; k <= stepsFor(sim, 12.2); ++k) {
      cpg.step(s, h);
      if (k > stepsFor(sim, 10.0)) x.add(s[index(Limb::LeftArm)].x);
    }
    reference = x.amplitude();
  }
  for (int i = 0; i < 2; ++i) {
    std::printf("mu 0.3 -> 0.2 at 3 s, %s target: max one-step change %.3e rad in the 0.1 s after, %.3e in the 1 s "
                "before (ratio %.3f); amplitude %.4f rad before, %.4f over the last 2.2 s (ratio %.3f; CPG at mu 0.2: %.4f)\n",
                std::string(kJointNames[flex[i]]).c_str(), after[i].maxStep, before[i].maxStep,
                after[i].maxStep / before[i].maxStep, early[i].amplitude(), late[i].amplitude(),
                late[i].amplitude() / early[i].amplitude(), reference);
    EXPECT_GT(before[i].maxStep, 0.0);
    EXPECT_LT(after[i].maxStep, 1.5 * before[i].maxStep) << kJointNames[flex[i]];
    EXPECT_LT(late[i].amplitude(), 0.85 * early[i].amplitude()) << kJointNames[flex[i]];
    EXPECT_NEAR(late[i].amplitude(), params.gait.arm_scale * reference, 0.01 * reference) << kJointNames[flex[i]];
    EXPECT_GT(late[i].amplitude(), 0.05) << kJointNames[flex[i]] << ": the gait stopped";
  }
}

// Every mark not reached says why (issue 12, summary.json `reason`) and gets a "missed"
// event once both hands have passed it: a mark 0.5 m to the side of the path is never
// within decision.reach_distance of a natural landing.
TEST(Controller, MissedMarkHasAReasonAndAnEvent) {
  ControllerParams params;
  Simulation sim(defaultModel(), &params, PhysicsOptions{});
  sim.initialize();
  Mark far;
  far.id = "far";
  far.x = 1.0;
  far.y = 0.7;
  far.hand = Hand::Left;
  sim.controller().decision().addMark(far);
  std::vector<ReachEvent> events;
  const long n = stepsFor(sim, 6.0);
  for (long k = 0; k < n; ++k) {
    sim.step();
    for (auto& e : sim.controller().decision().takeEvents()) events.push_back(e);
  }
  const Mark& m = sim.controller().decision().marks()[0];
  EXPECT_FALSE(m.reached);
  EXPECT_TRUE(m.passed);
  const std::string reason = explainMiss(m, params.decision.reach_distance);
  std::printf("[ measured ] reason: %s\n", reason.c_str());
  EXPECT_NE(reason.find("out of reach by"), std::string::npos) << reason;
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, ReachEvent::Kind::Missed);
  EXPECT_EQ(events[0].detail, reason);
  // The torso passed 1.0 m: the mark was judged (its natural landing distance recorded).
  EXPECT_GT(m.closest_landing_m, params.decision.reach_distance);
}

// A mark the arm cannot reach says which way it fell short: 8 cm inward of the left hand's
// natural landing (inside its shoulder's line: abduction cannot go below 0) is refused by
// the IK, and the reason splits the distance to the closest natural landing into along
// and across the heading; the two make up that distance.
TEST(Controller, AnInwardMarkOutOfTheArmsReachSaysInward) {
  ControllerParams params;
  Simulation plain(defaultModel(), &params, PhysicsOptions{});
  plain.initialize();
  for (long k = 0, n = stepsFor(plain, 6.0); k < n; ++k) plain.step();
  Eigen::Vector2d landing = Eigen::Vector2d::Zero();
  bool found = false;
  for (const auto& td : plain.metrics().touchdowns())
    if (!found && td.limb == "left_arm" && td.t > 4.5) landing = {td.x, td.y}, found = true;
  ASSERT_TRUE(found);
  Simulation sim(defaultModel(), &params, PhysicsOptions{});
  sim.initialize();
  Mark in;
  in.id = "in", in.hand = Hand::Left, in.x = landing.x(), in.y = landing.y() - 0.08;
  sim.controller().decision().addMark(in);
  for (long k = 0, n = stepsFor(sim, 8.0); k < n; ++k) sim.step();
  const Mark& m = sim.controller().decision().marks()[0];
  const std::string reason = explainMiss(m, params.decision.reach_distance);
  std::printf("[ measured ] reason: %s\n", reason.c_str());
  EXPECT_FALSE(m.reached);
  EXPECT_NE(reason.find("inverse kinematics"), std::string::npos) << reason;
  EXPECT_NE(reason.find("inward"), std::string::npos) << reason;
  EXPECT_NEAR(m.closest_outward_m, -0.08, 0.02);
  EXPECT_NEAR(std::hypot(m.closest_ahead_m, m.closest_outward_m), m.closest_landing_m, 1e-9);
}

}  // namespace
}  // namespace crawlsim

namespace crawlsim {
namespace {

// A copied controller (a run's snapshot) is a run of its own: fed the same sensors it gives
// the commands of the run it was copied from, bit for bit, reaches included, after that
// run is gone. Two identical runs: the copy is taken from the first, which is then
// destroyed, and is fed the second's sensors. (Default decision rules that captured the
// layer they were made in read the destroyed run: a heap-use-after-free under ASan.)
TEST(Controller, CopyRunsOnAfterTheOriginalIsGone) {
  ControllerParams paramsA, paramsB;
  auto runA = std::make_unique<Simulation>(defaultModel(), &paramsA, PhysicsOptions{});
  Simulation runB(defaultModel(), &paramsB, PhysicsOptions{});
  for (Simulation* sim : {runA.get(), &runB}) {
    sim->initialize();
    sim->controller().decision().addMark(singleMark());
    for (long k = 0; k < stepsFor(*sim, 3.0); ++k) sim->step();
  }
  Controller copy(runA->controller());
  runA.reset();
  int reaches = 0;
  long mismatches = 0;
  for (long k = 0; k < stepsFor(runB, 3.0); ++k) {
    runB.step();
    copy.advance(runB.getStepSize(), runB.getSensors());
    for (int j = 0; j < kNumJoints; ++j)
      if (bits(copy.getCommand().target[j]) != bits(runB.controller().getCommand().target[j])) ++mismatches;
    for (const auto& e : copy.decision().takeEvents()) reaches += e.kind == ReachEvent::Kind::ReachStart;
  }
  EXPECT_EQ(mismatches, 0);
  EXPECT_EQ(reaches, 1) << "the copy's rules started the reach the run's did";
}

}  // namespace
}  // namespace crawlsim
