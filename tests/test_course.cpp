// Issue 12's bar after a single reach, which this revision meets: the heading back within
// 3 deg of the plain crawl's within 3 cycles and the speed over the next 5 s at least 0.9
// of it. (The course bars are in tests/pending/test_course.cpp: not reached yet; the parts
// of them met are built below.)
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "CourseRun.h"
#include "control/ArmKinematics.h"
#include "params/ParamRegistry.h"
#include "support/Process.h"

namespace crawlsim {
namespace {
using namespace course;

// After a single reach (a mark 3 cm outward of the left hand's natural landing): the heading
// back within 3 deg of the plain crawl's within 3 cycles, and the speed over the next 5 s at
// least 0.9 of the plain crawl's.
TEST(Course, SingleReachHeadingAndSpeedRecover) {
  const SingleReachRecovery r = measureSingleReach();
  ASSERT_TRUE(r.reached);
  std::printf("[ measured ] heading 3 cycles after the reach %.2f deg off the plain crawl's; speed ratio %.3f\n", r.heading_deg[3],
              r.speed_ratio);
  EXPECT_LE(std::abs(r.heading_deg[3]), 3.0);
  EXPECT_GE(r.speed_ratio, 0.9);
}

// The same bar on the configuration that meets the course bars together (the firm palm at
// 1 ms, course::firmCourseParams): its crawl goes on at +3.9 deg from its t = 0 heading, so
// the hold keeps the heading of the last cycle before the reach (heading.keep_prior; held to
// the t = 0 heading it ended 5.7 deg off the plain crawl's).
TEST(Course, SingleReachHeadingAndSpeedRecoverOnTheFirmPalm) {
  const SingleReachRecovery r = measureSingleReach(firmCourseParams(), palmFirmModel(), firmPhysics());
  ASSERT_TRUE(r.reached);
  std::printf("[ measured ] firm palm: heading 3 cycles after the reach %.2f deg off the plain crawl's; speed ratio %.3f\n",
              r.heading_deg[3], r.speed_ratio);
  EXPECT_LE(std::abs(r.heading_deg[3]), 3.0);
  EXPECT_GE(r.speed_ratio, 0.9);
}

// A fresh temporary folder with scenarios/lib/helpers.lua in its lib/, for scenarios
// written by a test that `require "helpers"`.
std::filesystem::path makeHelpersFolder(const std::string& name) {
  namespace fs = std::filesystem;
  const fs::path d = fs::temp_directory_path() / name;
  fs::remove_all(d);
  fs::create_directories(d / "lib");
  fs::copy_file(fs::path(CRAWLSIM_SOURCE_DIR) / "scenarios" / "lib" / "helpers.lua", d / "lib" / "helpers.lua");
  return d;
}

// The course tests lay their courses in C++; scenarios lay them with helpers.course. Both
// must lay the same marks, to the last bit, for the same seed.
TEST(Course, LuaAndCppLayTheSameCourse) {
  const std::filesystem::path d = makeHelpersFolder("crawlsim_course_generator");
  std::size_t compared = 0;
  for (const unsigned seed : {1u, 7u, 123456789u}) {
    std::ofstream(d / "course.lua") << "local helpers = require \"helpers\"\n"
                                       "scenario{ name = \"course\", duration = 0.01 }\n"
                                       "for _, m in ipairs(helpers.course{ seed = " << seed << ", start_x = 1.5, left_y = 0.2, right_y = -0.08 }) do\n"
                                       "  print(string.format(\"stone %s %.17g %.17g %s\", m.id, m.x, m.y, m.hand))\n"
                                       "end\n";
    const auto r = test::runShell(std::string(CRAWLSIM_EXE) + " run " + (d / "course.lua").string() + " --quiet --out " +
                                  (d / "out").string());
    ASSERT_EQ(r.code, 0) << r.output;
    const auto marks = layCourse(seed, 1.5, 0.2, -0.08);
    std::istringstream lines(r.output);
    std::string word, id, hand;
    double x = 0, y = 0;
    while (lines >> word) {
      if (word != "stone") continue;
      lines >> id >> x >> y >> hand;
      const std::size_t i = std::stoul(id.substr(5)) - 1;
      ASSERT_LT(i, marks.size());
      EXPECT_EQ(marks[i].x, x) << seed << " " << id;
      EXPECT_EQ(marks[i].y, y) << seed << " " << id;
      EXPECT_EQ(std::string(marks[i].hand == Hand::Left ? "left" : "right"), hand) << seed << " " << id;
      ++compared;
    }
  }
  EXPECT_EQ(compared, 24u);
}

// helpers.firm_palm_course (scenarios) and course::firmCourseParams (these tests) set the
// same configuration: every parameter of the registry, read back in Lua after the helper.
TEST(Course, LuaAndCppSetTheSameFirmPalmConfiguration) {
  const std::filesystem::path d = makeHelpersFolder("crawlsim_firm_palm_course");
  std::ofstream lua(d / "firm.lua");
  lua << "local helpers = require \"helpers\"\n"
         "scenario{ name = \"firm\", duration = 0.01 }\n"
         "helpers.firm_palm_course()\n";
  for (const ParamSpec& spec : paramRegistry())
    lua << "print(\"param " << spec.group << "." << spec.name << " \" .. string.format(\"%.17g\", " << spec.group << "."
        << spec.name << (spec.isBoolean() ? " and 1 or 0" : "") << "))\n";
  lua.close();
  const auto r = test::runShell(std::string(CRAWLSIM_EXE) + " run " + (d / "firm.lua").string() + " --quiet --out " +
                                (d / "out").string());
  ASSERT_EQ(r.code, 0) << r.output;
  const ControllerParams want = firmCourseParams();
  std::istringstream lines(r.output);
  std::string word, name;
  std::size_t compared = 0, differ = 0;
  while (lines >> word) {
    if (word != "param") continue;
    double v = 0;
    lines >> name >> v;
    const auto dot = name.find('.');
    const ParamSpec* spec = findParam(name.substr(0, dot), name.substr(dot + 1));
    ASSERT_NE(spec, nullptr) << name;
    const double expected = spec->isBoolean() ? (getParamFlag(*spec, want) ? 1.0 : 0.0) : getParamAsNumber(*spec, want);
    EXPECT_EQ(v, expected) << name;
    differ += v != getParamAsNumber(*spec, ControllerParams{}) && !spec->isBoolean() ? 1 : 0;
    ++compared;
  }
  EXPECT_EQ(compared, paramRegistry().size());
  EXPECT_GT(differ, 0u) << "the configuration changes no number from the defaults: the check checks little";
}

// Ten seeds lay ten different courses: the first stone's offset from its track spreads over
// at least half of the +-6 cm range (seeded straight into the LCG, consecutive seeds gave
// 4.7-5.5 cm inward for every first stone).
TEST(Course, SeedsLayIndependentCourses) {
  double lo = 1, hi = -1;
  for (unsigned seed = 1; seed <= 10; ++seed) {
    const double dy = layCourse(seed, 0, 0, 0)[0].y;
    lo = std::min(lo, dy), hi = std::max(hi, dy);
  }
  std::printf("[ measured ] first stones of seeds 1-10 between %+.3f and %+.3f m of the track\n", lo, hi);
  EXPECT_GE(hi - lo, 0.06);
}


// The steering mechanism (heading.hip_sway): at the full steer (heading.hold, a target 90 deg
// to the right) the legs' sideways sway turns the crawl at least twice as fast as their
// flexion asymmetry alone (the mechanism before; measured ~1 deg/s, too weak to bring the
// heading back after a reach turned it by 10-25 deg).
TEST(Course, HipSwayTurnsTheCrawlFasterThanTheStrideAsymmetryAlone) {
  auto turnOver10s = [](double sway) {
    ControllerParams p;
    p.heading.hold = true, p.heading.target = -90, p.heading.hip_sway = sway;
    const CourseRun r = run({}, 12.0, p);
    auto at = [&](double t) {
      std::size_t i = 0;
      while (i + 1 < r.t.size() && r.t[i] < t) ++i;
      return r.yaw[i] * 180 / M_PI;
    };
    EXPECT_FALSE(r.fell) << sway;
    return at(12.0) - at(2.0);
  };
  const double strideOnly = turnOver10s(0.0), withSway = turnOver10s(ControllerParams{}.heading.hip_sway);
  std::printf("[ measured ] turned from 2 s to 12 s at the full steer: %.1f deg with the flexion asymmetry alone, %.1f deg with the hip sway\n",
              strideOnly, withSway);
  EXPECT_LT(withSway, 0.0) << "turns right, as steered";
  EXPECT_LE(withSway, 2.0 * std::min(strideOnly, 0.0));
}

// heading.flex_stride: on the firm palm crawler (models/icub_crawler_palm_firm.lua, 1 ms) the
// legs' flexion stride turns the crawl against the steer, and the hips' sway alone turns it
// the way it is steered. Steer +0.1 (heading.hold, a target 90 deg to the left,
// heading.max_steer 0.1), the mean heading over the cycle from 3 s against the one from 8 s,
// with the flexion stride (and the sway) and with the sway alone: what the stride adds is
// to the right. The heading hold on this crawler with the stride on (its pad at 1e5 N/m then)
// settled ~8 deg off its target, the steer held near -0.14, and walked the torso 0.59 m to
// the side in 9 s.
TEST(Course, OnTheFirmPalmTheHipSwayAloneTurnsTheCrawlTheWayItIsSteered) {
  auto turn = [](double flexStride) {
    ControllerParams p;
    p.heading.hold = true, p.heading.target = 90, p.heading.max_steer = 0.1, p.heading.flex_stride = flexStride;
    PhysicsOptions physics;
    physics.step = 0.001;
    const CourseRun r = run({}, 9.3, p, palmFirmModel(), physics);
    EXPECT_FALSE(r.fell) << flexStride;
    auto meanYaw = [&](double t0) {  // over one gait cycle (~1.2 s)
      double sum = 0;
      int n = 0;
      for (std::size_t i = 0; i < r.t.size(); ++i)
        if (r.t[i] >= t0 && r.t[i] < t0 + 1.2) sum += r.yaw[i], ++n;
      return n ? sum / n * 180 / M_PI : NAN;
    };
    return meanYaw(8.0) - meanYaw(3.0);
  };
  const double withStride = turn(1.0), swayAlone = turn(0.0);
  std::printf("[ measured ] firm palm, steer +0.1, heading change from the cycle at 3 s to the one at 8 s: %.1f deg with the flexion stride, %.1f deg with the hip sway alone\n",
              withStride, swayAlone);
  EXPECT_GT(swayAlone, 0.0) << "the hip sway alone turns it left, as steered";
  EXPECT_LT(withStride - swayAlone, 0.0) << "the flexion stride turned the firm palm crawler the way it was steered";
}

// The crab step (heading.crab, control/CrabStep.h) is a sideways actuator: held at 0.1 rad
// on a plain crawl with its heading held, it moves the torso to the side it names by at
// least 1 cm a cycle (a mark a few cm beyond an arm's inward reach is one or two cycles
// ahead on a course), at >= 0.9 of the forward speed, without turning the crawl by more
// than 5 deg more than the held crawl does.
TEST(Course, TheCrabStepMovesTheTorsoSidewaysAtTheCrawlsSpeed) {
  struct Moved {
    double dx, dy, dyaw;
  };
  auto crawl = [](double crab) {
    ControllerParams p;
    p.heading.hold = true, p.heading.crab = crab;
    const CourseRun r = run({}, 14.0, p);
    EXPECT_FALSE(r.fell) << crab;
    auto at = [&](double t) {
      std::size_t i = 0;
      while (i + 1 < r.t.size() && r.t[i] < t) ++i;
      return i;
    };
    const std::size_t a = at(4.0), b = at(14.0);
    return Moved{r.x[b] - r.x[a], r.y[b] - r.y[a], (r.yaw[b] - r.yaw[a]) * 180 / M_PI};
  };
  const Moved held = crawl(0.0), left = crawl(0.1), right = crawl(-0.1);
  std::printf("[ measured ] 4-14 s, heading held: no crab dx %.3f dy %+.3f m yaw %+.1f deg; crab +0.1: %.3f %+.3f %+.1f; -0.1: %.3f %+.3f %+.1f\n",
              held.dx, held.dy, held.dyaw, left.dx, left.dy, left.dyaw, right.dx, right.dy, right.dyaw);
  const double cycles = 10.0 / 1.024;  // crawl_only.lua's cycle (decision.touch_time's note)
  EXPECT_GE(left.dy - held.dy, 0.01 * cycles);
  EXPECT_LE(right.dy - held.dy, -0.01 * cycles);
  for (const Moved& m : {left, right}) {
    EXPECT_GE(m.dx, 0.9 * held.dx);
    EXPECT_LE(std::abs(m.dyaw - held.dyaw), 5.0);
  }
}

// A course that bends is followed by turning (heading.follow_marks): 8 marks for alternating
// hands on the hands' tracks around a centre line that turns 30 deg left over 3.4 m. At the
// end the heading is within 15 deg of the course's (issue 12's course bar); with the planner
// alone (no guide) the heading hold brings the crawl back to its start heading instead.
TEST(Course, ABendingCourseIsFollowedByTurning) {
  double startX = 0;
  const auto [leftY, rightY] = naturalTrack(&startX);
  const double centre = 0.5 * (leftY + rightY), turn = 30 * M_PI / 180, length = 3.4, spacing = 0.42;
  std::vector<Mark> marks;
  for (int i = 0; i < 8; ++i) {
    const double sArc = spacing * i, a = turn * sArc / length, radius = length / turn;
    const Eigen::Vector2d c(startX + radius * std::sin(a), centre + radius * (1 - std::cos(a)));
    const Eigen::Vector2d left(-std::sin(a), std::cos(a));
    Mark m;
    m.id = "bend" + std::to_string(i + 1);
    m.hand = i % 2 == 0 ? Hand::Left : Hand::Right;
    const Eigen::Vector2d at = c + left * ((m.hand == Hand::Left ? leftY : rightY) - centre);
    m.x = at.x(), m.y = at.y();
    marks.push_back(m);
  }
  const CourseRun followed = run(marks, 25.0, courseParams());
  ControllerParams plannerOnly = courseParams();
  plannerOnly.heading.follow_marks = false;
  const CourseRun straight = run(marks, 25.0, plannerOnly);
  const double endFollowed = followed.yaw.back() * 180 / M_PI, endStraight = straight.yaw.back() * 180 / M_PI;
  int reached = 0;
  for (const auto& m : followed.marks) reached += m.reached;
  std::printf("[ measured ] final heading %.1f deg following the course (%d of 8 reached), %.1f deg without the guide; the course ends at 30 deg\n",
              endFollowed, reached, endStraight);
  EXPECT_FALSE(followed.fell);
  EXPECT_LE(std::abs(endFollowed - 30.0), 15.0);
  EXPECT_GT(std::abs(endStraight - 30.0), 15.0) << "the premise: without the guide the crawl does not turn with the course";
}


// Issue 12's course bar: on the 10 seeded courses of 8 marks (alternating hands, 0.30-0.55 m
// apart, up to 6 cm either side of each hand's natural track, all known from the start), at
// least 90 % of the marks reached within their 3 cm radius, no fall, and every final heading
// within 15 deg of the course's (+x). tests/pending/test_course.cpp keeps the bar not met on
// the same runs: each hand held within 1 cm of its touchdown point until lift-off.
TEST(Course, TenSeededCoursesReachedWithoutAFallAndTheHeadingHeld) {
  double startX = 0;
  const auto [leftY, rightY] = naturalTrack(&startX);
  double worst = 0;
  int reached = 0, total = 0;
  for (unsigned seed = 1; seed <= 10; ++seed) {
    const CourseRun r = run(layCourse(seed, startX, leftY, rightY), 25.0, courseParams());
    EXPECT_FALSE(r.fell) << "seed " << seed;
    const double yaw = std::abs(r.yaw.back()) * 180 / M_PI;
    EXPECT_LE(yaw, 15.0) << "seed " << seed;
    worst = std::max(worst, yaw);
    for (const auto& m : r.marks) reached += m.reached && m.error_m && *m.error_m <= 0.03 ? 1 : 0;
    total += static_cast<int>(r.marks.size());
  }
  std::printf("[ measured ] %d of %d marks reached within 3 cm; worst final heading over the 10 courses: %.1f deg off the course's\n",
              reached, total, worst);
  EXPECT_GE(reached, 0.9 * total);
}

// Issue 12's course bars together, on the firm palm configuration (firmCourseParams(),
// models/icub_crawler_palm_firm.lua at 1 ms; README "The firm palm's steering"): on the ten
// seeded courses at least 90 % of the marks reached within 3 cm, no fall, every final
// heading within 15 deg of the course's, and at least 95 % of the reaches holding the hand's
// centre within 1 cm of its touchdown point until lift-off. (On the default ball hand the
// centre rolls: tests/pending/test_course.cpp.)
TEST(Course, TenSeededCoursesHoldEachHandOnItsMarkOnTheFirmPalm) {
  const TenCourses t = runTenCourses(palmFirmModel(), firmCourseParams(), firmPhysics());
  for (const unsigned seed : t.fell) ADD_FAILURE() << "seed " << seed << " fell";
  double worst = 0;
  for (const auto& [seed, heading] : t.headings) {
    EXPECT_LE(heading, 15.0) << "seed " << seed;
    worst = std::max(worst, heading);
  }
  std::printf("[ measured ] firm palm: %d of %d marks reached within 3 cm; %d of %d reaches held within 1 cm until lift-off; "
              "%d slid more than 1 cm on the ground; worst final heading %.1f deg\n",
              t.reached, t.total, t.held, t.reaches, t.slid, worst);
  EXPECT_GE(t.reached, 0.9 * t.total);
  ASSERT_GT(t.reaches, 0);
  EXPECT_GE(t.held, 0.95 * t.reaches);
}

// Issue 12, item 1: a hand on a mark stays where it lands. One mark on each hand's natural
// landing (the plain crawl's fifth): from touchdown to lift-off the hand slides (the integral
// of its contact's material-point velocity, apart from the sphere's rolling) 1 cm at most.
// With the grip off the same reaches slide more than that: the measure sees the slide and
// the grip is what stops it (off, every stance of a plain crawl slides ~2.3 cm).
TEST(Course, AHandOnAMarkOnItsNaturalLandingDoesNotSlide) {
  const auto landing = naturalLandings();
  ControllerParams off;
  off.decision.grip = 0;
  for (const Hand hand : {Hand::Left, Hand::Right}) {
    Mark m;
    m.id = "m", m.hand = hand;
    m.x = landing[static_cast<int>(hand)].x(), m.y = landing[static_cast<int>(hand)].y();
    for (const bool grip : {true, false}) {
      const CourseRun r = run({m}, 8.0, grip ? ControllerParams{} : off);
      ASSERT_FALSE(r.reaches.empty()) << handName(hand) << ": no touchdown on the mark";
      const Reach& reach = r.reaches.front();
      std::printf("[ measured ] %s hand, grip %s: slid %.4f m (centre moved %.4f m while touching)\n",
                  std::string(handName(hand)).c_str(), grip ? "on" : "off", reach.max_slip, reach.max_shift);
      if (grip) {
        EXPECT_LE(reach.max_slip, 0.01) << handName(hand);
        EXPECT_TRUE(r.marks[0].reached) << handName(hand) << ": " << r.marks[0].miss;
      } else {
        EXPECT_GT(reach.max_slip, 0.01) << handName(hand);
      }
      EXPECT_FALSE(r.fell);
    }
  }
}

// A reach on a hand's natural landing, over its first continuous contact (the grip on):
// how far the hand's centre moved from its touchdown point, how far it slid (its contact's
// slip velocity integrated), and how far a ball turning with the forearm would have rolled
// (z_c times the forearm's turn: v = omega x z_c z, z_c the centre's height).
struct PlantedContact {
  double seconds = 0;
  double moved = 0;        // m, largest |centre - touchdown point|
  double slip = 0;         // m, |slip| at the end
  double forearm_roll = 0; // m, largest |roll| a ball fixed on the forearm would have made
  double gap = 0;          // m, largest |centre - (touchdown + slip + forearm roll)|
  double roll = 0;         // m, largest |centre - (touchdown + slip)|: the hand's own roll
  double max_slip = 0;     // m, largest |slip|
};

PlantedContact measurePlantedContact(const RobotModel& robot, Hand hand) {
  const int h = static_cast<int>(hand);
  const auto landing = naturalLandings(robot);
  Mark m;
  m.id = "m", m.hand = hand, m.x = landing[h].x(), m.y = landing[h].y();
  ControllerParams params;
  Simulation sim(robot, &params, PhysicsOptions{});
  sim.initialize();
  sim.controller().decision().addMark(m);
  // The forearm's frame in the ground: its axis (elbow to hand) and the elbow's pin axis
  // (normal to upper arm and forearm), from the arm's forward kinematics; the elbow and
  // the shoulder are those of an arm without forearm and without either segment.
  const ArmGeometry arm = calcArmGeometry(robot, hand);
  ArmGeometry toElbow = arm;
  toElbow.lower = 0;
  ArmGeometry toShoulder = toElbow;
  toShoulder.upper = 0;
  const Limb limb = armOf(hand);
  auto forearmFrame = [&](const RobotSensors& s) {
    const ArmAngles q{s.q[jointIndex(limb, LimbJoint::Flex)], s.q[jointIndex(limb, LimbJoint::Abd)],
                      s.q[jointIndex(limb, LimbJoint::Distal)]};
    const Eigen::Vector3d shoulder = calcArmForwardKinematics(toShoulder, q), elbow = calcArmForwardKinematics(toElbow, q);
    const Eigen::Vector3d d = (calcArmForwardKinematics(arm, q) - elbow).normalized();
    const Eigen::Vector3d n = (elbow - shoulder).cross(d).normalized();
    Eigen::Matrix3d R;
    R << d, n, d.cross(n);
    return Eigen::Matrix3d(s.torso_rotation * R);
  };
  const double dt = sim.getStepSize();
  PlantedContact out;
  bool tracking = false;
  Eigen::Vector3d c0 = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R0 = Eigen::Matrix3d::Identity();
  Eigen::Vector2d slip = Eigen::Vector2d::Zero(), roll = Eigen::Vector2d::Zero();
  for (long k = 0, n = std::lround(8.0 / dt); k < n; ++k) {
    sim.step();
    const RobotSensors& s = sim.getSensors();
    for (const auto& e : sim.controller().decision().takeEvents())
      if (e.kind == ReachEvent::Kind::Touchdown && e.hand == hand && !tracking)
        tracking = true, c0 = s.hand_position[h], R0 = forearmFrame(s);
    if (!tracking || (s.hand_position[h] - c0).norm() == 0) continue;  // from the step after touchdown
    if (!s.contact[h].touching) break;
    // Over each step: the slip at the step's end velocity (the integrator moves positions
    // by the end velocity, and the friction spring stretches by it), the forearm's angular
    // velocity from its frame's turn (R R0^T = I + [omega dt]x to first order).
    const Eigen::Matrix3d R = forearmFrame(s), W = R * R0.transpose();
    const Eigen::Vector3d omega = Eigen::Vector3d(W(2, 1) - W(1, 2), W(0, 2) - W(2, 0), W(1, 0) - W(0, 1)) / (2 * dt);
    R0 = R;
    slip += dt * s.contact[h].slip_velocity.head<2>();
    roll += dt * s.hand_position[h].z() * Eigen::Vector2d(omega.y(), -omega.x());
    out.seconds += dt;
    const Eigen::Vector2d moved = (s.hand_position[h] - c0).head<2>();
    out.moved = std::max(out.moved, moved.norm());
    out.forearm_roll = std::max(out.forearm_roll, roll.norm());
    out.gap = std::max(out.gap, (moved - slip - roll).norm());
    out.roll = std::max(out.roll, (moved - slip).norm());
    out.max_slip = std::max(out.max_slip, slip.norm());
  }
  out.slip = slip.norm();
  if (!tracking) throw std::runtime_error(std::string(handName(hand)) + ": no touchdown on the mark");
  std::printf("[ measured ] %s, %s hand, %.3f s in contact: centre moved %.4f m, slid %.4f m (%.4f at most), "
              "rolled %.4f m; a ball on the forearm rolls %.4f m; centre - (touchdown + slip + that roll) %.4f m at most\n",
              robot.name.c_str(), std::string(handName(hand)).c_str(), out.seconds, out.moved, out.slip, out.max_slip, out.roll,
              out.forearm_roll, out.gap);
  return out;
}

// Why issue 12's held bar (the hand's centre within 1 cm of its touchdown point until
// lift-off) is not met on the hand-made model: its hand is a rigid ball on the forearm, so
// its centre moves by its slip plus its roll (closed form), and with the hand planted the
// forearm's turn is fixed by where the shoulder goes (three joints, no wrist): the roll is
// not the controller's to remove. Centre = touchdown + slip + roll within 0.5 mm (measured
// 0.1 / 0.2 mm), the roll alone over 1 cm (1.32 / 1.34 cm).
TEST(Course, APlantedHandsCentreMovesByItsSlipPlusItsRoll) {
  for (const Hand hand : {Hand::Left, Hand::Right}) {
    const PlantedContact c = measurePlantedContact(model(), hand);
    EXPECT_GT(c.seconds, 0.3) << handName(hand);  // a stance's contact, not a bounce
    EXPECT_LT(c.gap, 0.0005) << handName(hand);
    EXPECT_GT(c.forearm_roll, 0.01) << handName(hand);
  }
}

// The palm (models/icub_crawler_palm.lua) takes the roll away: the same reach, the forearm
// turning as much (a ball on it would roll over 1 cm), and the hand's centre moves no more
// than its slip and the palm's give. Its own roll (centre - touchdown - slip) within half
// of what a ball on the forearm rolls.
TEST(Course, APalmKeepsAPlantedHandFromRolling) {
  for (const Hand hand : {Hand::Left, Hand::Right}) {
    const PlantedContact c = measurePlantedContact(palmModel(), hand);
    EXPECT_GT(c.seconds, 0.3) << handName(hand);
    EXPECT_GT(c.forearm_roll, 0.01) << handName(hand);
    EXPECT_LT(c.roll, 0.5 * c.forearm_roll) << handName(hand);
  }
}

// The step planner measures the strides ahead of a hand from its last landing. A landing
// that carried a reach lies where the arm put it (here 5 cm behind the rhythm's), and the
// next landings follow the rhythm, not the reach: a mark three natural strides beyond the
// natural landing is three strides away, not four. Both marks for the left hand, the
// planner on and the course guide off (so the heading is the plain hold's).
TEST(Course, APlanAfterAReachStartsFromTheNaturalLanding) {
  ControllerParams params;
  Simulation plain(model(), &params, PhysicsOptions{});
  plain.initialize();
  for (long k = 0, n = std::lround(9.0 / plain.getStepSize()); k < n; ++k) plain.step();
  std::vector<Eigen::Vector2d> left;  // the left hand's landings after 4.5 s
  for (const auto& td : plain.metrics().touchdowns())
    if (td.limb == "left_arm" && td.t > 4.5) left.emplace_back(td.x, td.y);
  ASSERT_GE(left.size(), 3u);
  const double stride = left[1].x() - left[0].x();
  Mark a, b;
  a.id = "a", a.hand = Hand::Left, a.x = left[0].x() - 0.05, a.y = left[0].y();
  b.id = "b", b.hand = Hand::Left, b.x = left[0].x() + 3 * stride, b.y = left[0].y();
  params.planner.enabled = true;
  params.planner.forecast = false;  // the plan's own model, made at touchdowns only
  Simulation sim(model(), &params, PhysicsOptions{});
  sim.initialize();
  sim.controller().decision().addMark(a);
  sim.controller().decision().addMark(b);
  int stepsPlanned = -1;
  for (long k = 0, n = std::lround(14.0 / sim.getStepSize()); k < n && stepsPlanned < 0; ++k) {
    sim.step();
    const Mark& ma = sim.controller().decision().marks()[0];
    const auto& plan = sim.controller().planner().getPlan();
    // The first plan made after mark a's touchdown.
    if (ma.touchdown_s && sim.getSensors().time > *ma.touchdown_s && plan.mark == 1) stepsPlanned = plan.steps;
  }
  const Mark& ma = sim.controller().decision().marks()[0];
  ASSERT_TRUE(ma.touchdown_s) << "mark a: " << explainMiss(ma, params.decision.reach_distance);
  std::printf("[ measured ] natural stride %.3f m; after the reach 5 cm behind the landing, mark b planned %d strides ahead\n",
              stride, stepsPlanned);
  EXPECT_EQ(stepsPlanned, 3);
}

// The step planner takes each mark with one landing of its hand (StepPlanner::plan), and the
// decision layer used to reach for it a landing early when that one came within
// reach_distance: on seeded course 1 stones 2 and 3 lay 5-13 cm ahead of such a landing and
// touched down 4-13 cm short. A mark planned for a later landing now waits for it while it
// lies ahead of this one by more than planner.forward_reach. Checked on the rule's answers
// over ten seeded courses: the wait arises, and no mark is judged reachable in it; a mark
// lost while waiting says so (summary.json reason), not "a rule declined it".
TEST(Course, AMarkPlannedForALaterLandingWaitsForIt) {
  double startX = 0;
  const auto [leftY, rightY] = naturalTrack(&startX);
  ControllerParams params = courseParams();
  int waiting = 0, acceptedWaiting = 0, acceptedNext = 0, waitedMisses = 0;
  for (unsigned seed = 1; seed <= 10; ++seed) {
    Simulation sim(model(), &params, PhysicsOptions{});
    sim.initialize();
    for (const auto& m : layCourse(seed, startX, leftY, rightY)) sim.controller().decision().addMark(m);
    auto& rules = sim.controller().decision().updRules();
    rules.isReachable = [base = rules.isReachable, &params, &waiting, &acceptedWaiting, &acceptedNext](
                            const DecisionLayer::Context& ctx, const Mark& m, Hand h) {
      const bool ok = base(ctx, m, h);
      const DecisionLayer& d = *ctx.layer;
      const Eigen::Vector2d landing = d.predictNaturalLanding(ctx, h).head<2>() + d.getLandingBias(ctx, h);
      const double ahead = calcTorsoForward(*ctx.sensors).dot(Eigen::Vector2d(m.x, m.y) - landing);
      const bool wait = m.planned_landing > 1 && ahead > params.planner.forward_reach;
      const bool near = (Eigen::Vector2d(m.x, m.y) - landing).norm() <= params.decision.reach_distance;
      waiting += wait && near;
      acceptedWaiting += wait && ok;
      acceptedNext += m.planned_landing == 1 && ok;
      return ok;
    };
    for (long k = 0, n = std::lround(25.0 / sim.getStepSize()); k < n; ++k) sim.step();
    for (const Mark& m : sim.controller().decision().marks()) {
      const std::string why = explainMiss(m, params.decision.reach_distance);
      waitedMisses += why.rfind("waited", 0) == 0;
      EXPECT_EQ(why.find("a rule declined"), std::string::npos) << "seed " << seed << " " << m.id << ": " << why;
    }
  }
  std::printf("[ measured ] misses that waited for their planned landing: %d\n", waitedMisses);
  std::printf("[ measured ] rule calls within reach_distance while planned for a later landing: %d, reachable in them: %d; "
              "reachable when planned for this landing: %d\n",
              waiting, acceptedWaiting, acceptedNext);
  EXPECT_GT(waiting, 0) << "the case never arose: the check checks nothing";
  EXPECT_EQ(acceptedWaiting, 0);
  EXPECT_GT(acceptedNext, 0);
}

// decision.swing_on_unload: a hand whose mark is reached and whose load has gone (the hover
// hold's below decision.hover_hold) in its stance's second half does not hover there while
// the body moves on: its arm is in swing at the next step. Firm palm, 1 ms step, a seeded
// course's first 12 s. Off, the same hands hover there for many steps (the late-stance
// slides start there, README "A swing on unloading").
struct UnloadRun {
  long hover_steps = 0;      // steps ending with a reached hand hovering in its stance's second half
  long repeated = 0;         // ... that had also ended so the step before
  int swings = 0;            // swings that began right after such a step
  int reached = 0;
};
UnloadRun runUnloading(bool on) {
  ControllerParams params = courseParams();
  params.decision.hover_hold = 2;
  params.decision.swing_on_unload = on;
  PhysicsOptions physics;
  physics.step = 0.001;
  double startX = 0;
  const auto [leftY, rightY] = naturalTrack(&startX, palmFirmModel(), physics);
  Simulation sim(palmFirmModel(), &params, physics);
  sim.initialize();
  for (const auto& m : layCourse(1, startX, leftY, rightY)) sim.controller().decision().addMark(m);
  UnloadRun r;
  std::array<bool, 2> was{};
  const long n = std::lround(12.0 / sim.getStepSize());
  for (long k = 0; k < n; ++k) {
    sim.step();
    const Controller& c = sim.controller();
    for (int h = 0; h < 2; ++h) {
      const Hand hand = static_cast<Hand>(h);
      const OscillatorState& o = c.getCpgState()[index(armOf(hand))];
      if (was[h] && !Cpg::inStance(o)) ++r.swings;
      const bool now = c.grip().isHovering(hand) && c.decision().getTask(hand).phase == DecisionLayer::TaskPhase::Idle &&
                       Cpg::inStance(o) && o.x > 0;
      r.hover_steps += now, r.repeated += now && was[h];
      was[h] = now;
    }
  }
  for (const auto& m : sim.controller().decision().marks()) r.reached += m.reached;
  return r;
}

TEST(Course, AReachedHandThatUnloadsLateInItsStanceSwingsInsteadOfHovering) {
  const UnloadRun on = runUnloading(true), off = runUnloading(false);
  std::printf("[ measured ] on: %ld hovering steps, %ld repeated, %d swings begun from them, %d reached; off: %ld steps, "
              "%ld repeated, %d swings, %d reached\n",
              on.hover_steps, on.repeated, on.swings, on.reached, off.hover_steps, off.repeated, off.swings, off.reached);
  EXPECT_GT(on.reached, 0);
  EXPECT_GT(on.hover_steps, 0);  // it happened
  EXPECT_EQ(on.repeated, 0);     // and never lasted past a step
  EXPECT_EQ(on.swings, on.hover_steps);
  EXPECT_GT(off.repeated, 0);    // off, hands hover there past a step (not a vacuous pass)
}

}  // namespace
}  // namespace crawlsim
