#pragma once
// Runs for issue 12's course tests (tests/test_course.cpp, tests/pending/test_course.cpp):
// a crawl with marks, its torso samples, and each reach's slide from its touchdown point
// until the hand leaves the ground.
#include <array>
#include <cmath>
#include <cstdint>
#include <utility>
#include <stdexcept>
#include <string>
#include <vector>

#include "ModelLoader.h"
#include "sim/Simulation.h"

namespace crawlsim::course {

inline const RobotModel& model() {
  static const RobotModel m = loadRobotModel(CRAWLSIM_MODEL_DIR "/icub_crawler.lua");
  return m;
}
// The same crawler with a palm (contact.palm_length): its hands do not roll.
inline const RobotModel& palmModel() {
  static const RobotModel m = loadRobotModel(CRAWLSIM_MODEL_DIR "/icub_crawler_palm.lua");
  return m;
}

// The palm crawler with a firm stick-slip spring (models/icub_crawler_palm_firm.lua).
inline const RobotModel& palmFirmModel() {
  static const RobotModel m = loadRobotModel(CRAWLSIM_MODEL_DIR "/icub_crawler_palm_firm.lua");
  return m;
}

inline double yawOf(const RobotSensors& s) { return std::atan2(s.torso_rotation(1, 0), s.torso_rotation(0, 0)); }

constexpr double kLiftOff = 0.005;  // m above the ground
constexpr double kLanding = 0.05;   // s after touchdown: the landing's transient

struct Reach {
  std::string mark;      // the mark's id
  Hand hand = Hand::Left;
  double t = 0;          // s, touchdown
  Eigen::Vector2d contact = Eigen::Vector2d::Zero();  // ground (x, y) of the contact point at touchdown
  double yaw = 0;        // rad, the torso's heading at touchdown
  double max_slide = 0;  // m, the hand centre from its touchdown point until the hand leaves the ground
  // m, the largest |integral of the contact's slip velocity| over the same time: how far the
  // hand slid on the ground, without how far the sphere rolled (max_slide has both).
  double max_slip = 0;
  // m, the hand centre from its touchdown point at the steps it touches the ground: where it
  // rests, without where it moves once its load is gone before the swing lifts it clear.
  double max_shift = 0;
  // m, |integral of the slip velocity| from touchdown to the arm's stance onset: the skid of a
  // hand that lands while its arm still swings forward (at 0.9-1.3 m/s on the ground).
  double skid_before_stance = 0;
  // m, max_slide over the first kLanding after touchdown (-1: the hand left earlier): the
  // landing's share of the slide.
  double landing_shift = -1;
  // m, the contact's stuck patch (its point less the friction spring's stretch) from where it
  // was at touchdown, at the steps the hand touches: how far the contact moved on the ground,
  // sliding or rolling, without the pad's elastic give (max_shift has that too).
  double max_patch = 0;
  int contact_losses = 0;  // times the contact broke while the hand stayed within kLiftOff of the ground
  double max_gap_lost = 0;  // m, largest height above the ground reached while contact was broken
};

struct CourseRun {
  std::vector<Mark> marks;
  std::vector<Reach> reaches;
  std::vector<double> t, x, y, yaw;  // torso samples every step
  bool fell = false;
};

// A course's configuration: the step planner on and the heading following the marks
// (both off by default), as scenarios/stepping_stones.lua sets them.
inline ControllerParams courseParams() {
  ControllerParams p;
  p.planner.enabled = true;
  p.heading.follow_marks = true;
  return p;
}

inline CourseRun run(const std::vector<Mark>& marks, double seconds, const ControllerParams& given = {},
                     const RobotModel& robot = model(), const PhysicsOptions& physics = {}) {
  ControllerParams params = given;
  Simulation sim(robot, &params, physics);
  sim.initialize();
  for (const auto& m : marks) sim.controller().decision().addMark(m);
  CourseRun r;
  std::array<bool, 2> tracking{};
  std::array<Eigen::Vector2d, 2> start{}, slip{}, patch{};
  std::array<int, 2> slot{};
  std::array<bool, 2> in_stance{}, was_touching{};  // the hand's arm has entered stance since its touchdown
  const long n = std::lround(seconds / sim.getStepSize());
  for (long k = 0; k < n; ++k) {
    sim.step();
    const auto& s = sim.getSensors();
    for (const auto& e : sim.controller().decision().takeEvents()) {
      if (e.kind != ReachEvent::Kind::Touchdown) continue;
      const int h = static_cast<int>(e.hand);
      tracking[h] = true;
      in_stance[h] = false;
      start[h] = s.hand_position[h].head<2>();
      patch[h] = (s.contact[h].point - s.contact[h].stretch).head<2>();
      slip[h].setZero();
      slot[h] = static_cast<int>(r.reaches.size());
      Reach reach;
      reach.mark = e.mark, reach.hand = e.hand, reach.t = s.time;
      reach.contact = s.contact[h].point.head<2>(), reach.yaw = yawOf(s);
      r.reaches.push_back(reach);
      was_touching[h] = true;
    }
    for (int h = 0; h < 2; ++h) {
      if (!tracking[h]) continue;
      // Lift-off: the arm's swing begins, or the hand is clear of the ground (its load
      // passes through ~0 mid-stance while the hand still rests, so contact alone would
      // end the measure early).
      const bool stance = Cpg::inStance(sim.controller().getCpgState()[index(armOf(static_cast<Hand>(h)))]);
      const bool swingBegan = in_stance[h] && !stance;
      in_stance[h] = in_stance[h] || stance;
      if (swingBegan || (!s.contact[h].touching && s.hand_position[h].z() - robot.contact.hand_radius > kLiftOff)) {
        tracking[h] = false;
        continue;
      }
      auto& reach = r.reaches[slot[h]];
      if (!s.contact[h].touching) {
        if (was_touching[h]) ++reach.contact_losses;
        reach.max_gap_lost = std::max(reach.max_gap_lost, s.hand_position[h].z() - robot.contact.hand_radius);
      }
      was_touching[h] = s.contact[h].touching;
      reach.max_slide = std::max(reach.max_slide, (s.hand_position[h].head<2>() - start[h]).norm());
      if (reach.landing_shift < 0 && s.time >= reach.t + kLanding) reach.landing_shift = reach.max_slide;
      if (s.contact[h].touching) slip[h] += sim.getStepSize() * s.contact[h].slip_velocity.head<2>();
      reach.max_slip = std::max(reach.max_slip, slip[h].norm());
      if (!in_stance[h]) reach.skid_before_stance = slip[h].norm();
      if (s.contact[h].touching) {
        reach.max_shift = std::max(reach.max_shift, (s.hand_position[h].head<2>() - start[h]).norm());
        reach.max_patch = std::max(reach.max_patch, ((s.contact[h].point - s.contact[h].stretch).head<2>() - patch[h]).norm());
      }
    }
    r.t.push_back(s.time), r.x.push_back(s.torso_position.x()), r.y.push_back(s.torso_position.y()), r.yaw.push_back(yawOf(s));
  }
  r.marks = sim.controller().decision().marks();
  r.fell = sim.metrics().fell();
  return r;
}

// scenarios/lib/helpers.lua's helpers.course, the same generator (Course.LuaAndCppLayTheSameCourse):
// n marks for alternating hands from startX, each next one 0.30-0.55 m further along x,
// each up to 6 cm either side of its hand's track.
inline std::uint32_t mixSeed(std::uint32_t s) {
  s ^= s >> 16, s *= 0x7feb352du;
  s ^= s >> 15, s *= 0x846ca68bu;
  return s ^ (s >> 16);
}

inline std::vector<Mark> layCourse(unsigned seed, double startX, double leftY, double rightY, int n = 8) {
  std::uint64_t state = mixSeed(seed);
  auto uniform = [&state](double lo, double hi) {  // Numerical Recipes' 32-bit LCG
    state = (1664525ull * state + 1013904223ull) % 4294967296ull;
    return lo + (hi - lo) * static_cast<double>(state) / 4294967296.0;
  };
  std::vector<Mark> out;
  double x = startX;
  Hand h = Hand::Left;
  for (int i = 1; i <= n; ++i) {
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

// Natural landings of a plain crawl: the fifth (t > 4.5 s left, 5.0 s right), ground (x, y).
// With the physics of the runs they lay marks for: the firm palm's plain crawl at the 3 ms
// default lands its hands ~0.1 m to the right of where its 1 ms crawl does (left y 0.105 /
// 0.208 m, right -0.203 / -0.085 m), so a course laid on the 3 ms tracks for a 1 ms run
// lay ~0.1 m off its hands' natural tracks.
inline std::array<Eigen::Vector2d, 2> naturalLandings(const RobotModel& robot = model(), const PhysicsOptions& physics = {}) {
  ControllerParams params;
  Simulation sim(robot, &params, physics);
  sim.initialize();
  const long n = std::lround(6.0 / sim.getStepSize());
  for (long k = 0; k < n; ++k) sim.step();
  std::array<Eigen::Vector2d, 2> at{};
  bool l = false, r = false;
  for (const auto& td : sim.metrics().touchdowns()) {
    if (!l && td.limb == "left_arm" && td.t > 4.5) at[0] = {td.x, td.y}, l = true;
    if (!r && td.limb == "right_arm" && td.t > 5.0) at[1] = {td.x, td.y}, r = true;
  }
  if (!(l && r)) throw std::runtime_error("the plain crawl made no fifth landing of both hands");
  return at;
}

// Natural tracks of a plain crawl: the y of those landings, and the left one's x.
inline std::pair<double, double> naturalTrack(double* startX, const RobotModel& robot = model(), const PhysicsOptions& physics = {}) {
  const auto at = naturalLandings(robot, physics);
  *startX = at[0].x();
  return {at[0].y(), at[1].y()};
}

// The firm palm configuration (README "The firm palm's steering"): the course parameters
// with the hover hold at 2 N, the swing on unloading and the legs steering by their hips'
// sway alone, on models/icub_crawler_palm_firm.lua at a 1 ms step.
inline ControllerParams firmCourseParams() {
  ControllerParams p = courseParams();
  p.decision.hover_hold = 2, p.decision.swing_on_unload = true, p.heading.flex_stride = 0;
  p.heading.keep_prior = true;
  return p;
}
inline PhysicsOptions firmPhysics() {
  PhysicsOptions o;
  o.step = 0.001;
  return o;
}

// After a single reach on a mark `outward` m outward of the left hand's natural landing:
// the heading 1-4 cycles (1.024 s each) after it against a plain crawl's at the same time
// (deg, heading_deg[c]), and the speed over the next 5 s against the plain crawl's.
struct SingleReachRecovery {
  bool reached = false;
  std::array<double, 5> heading_deg{};  // [c]: c cycles after the reach ([0] unused)
  double speed_ratio = 0;
};
inline SingleReachRecovery measureSingleReach(const ControllerParams& params = {}, const RobotModel& robot = model(),
                                              const PhysicsOptions& physics = {}, double outward = 0.03) {
  double startX = 0;
  const auto [leftY, rightY] = naturalTrack(&startX, robot, physics);
  (void)rightY;
  Mark m;
  m.id = "m", m.x = startX, m.y = leftY + outward, m.hand = Hand::Left;
  const CourseRun r = run({m}, 15.0, params, robot, physics);
  const CourseRun plain = run({}, 15.0, params, robot, physics);
  SingleReachRecovery out;
  out.reached = r.marks[0].reached;
  if (!out.reached) return out;
  const double t0 = *r.marks[0].reached_s;
  auto at = [](const CourseRun& c, const std::vector<double>& v, double t) {
    std::size_t i = 0;
    while (i + 1 < c.t.size() && c.t[i] < t) ++i;
    return v[i];
  };
  for (int c = 1; c <= 4; ++c)
    out.heading_deg[c] = (at(r, r.yaw, t0 + c * 1.024) - at(plain, plain.yaw, t0 + c * 1.024)) * 180 / M_PI;
  const double v = (at(r, r.x, t0 + 5) - at(r, r.x, t0)) / 5, vPlain = (at(plain, plain.x, t0 + 5) - at(plain, plain.x, t0)) / 5;
  out.speed_ratio = v / vPlain;
  return out;
}

// Issue 12's ten seeded courses (seeds 1-10, 8 marks each, 25 s), laid on the tracks of a
// plain crawl with the same model and physics, and what the course bars read on them.
struct TenCourses {
  int reached = 0, total = 0;  // marks reached within their 3 cm radius
  int reaches = 0, held = 0;   // reaches; those whose centre stayed within 1 cm until lift-off
  int slid = 0, shifted = 0, skidded = 0, landed = 0, patched = 0;  // reaches over 1 cm by each measure
  std::vector<unsigned> fell;  // seeds that fell
  std::vector<std::pair<unsigned, double>> headings;  // each seed's final |heading|, deg off +x
  std::vector<int> per_seed;   // marks reached on each
};
inline TenCourses runTenCourses(const RobotModel& robot, const ControllerParams& params, const PhysicsOptions& physics) {
  double startX = 0;
  const auto [leftY, rightY] = naturalTrack(&startX, robot, physics);
  TenCourses t;
  for (unsigned seed = 1; seed <= 10; ++seed) {
    const CourseRun r = run(layCourse(seed, startX, leftY, rightY), 25.0, params, robot, physics);
    int ok = 0;
    for (const auto& m : r.marks)
      if (m.reached && m.error_m && *m.error_m <= 0.03) ++ok;
    t.reached += ok, t.total += static_cast<int>(r.marks.size());
    t.per_seed.push_back(ok);
    for (const auto& reach : r.reaches)
      t.held += reach.max_slide <= 0.01 ? 1 : 0, t.slid += reach.max_slip > 0.01 ? 1 : 0,
      t.shifted += reach.max_shift > 0.01 ? 1 : 0, t.skidded += reach.skid_before_stance > 0.01 ? 1 : 0,
      t.landed += reach.landing_shift > 0.01 ? 1 : 0, t.patched += reach.max_patch > 0.01 ? 1 : 0;
    t.reaches += static_cast<int>(r.reaches.size());
    if (r.fell) t.fell.push_back(seed);
    t.headings.emplace_back(seed, std::abs(r.yaw.back()) * 180 / M_PI);
  }
  return t;
}

}  // namespace crawlsim::course
