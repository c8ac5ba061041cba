#pragma once
// Runs for issue 12's course tests (tests/test_course.cpp, tests/pending/test_course.cpp):
// a crawl with marks, its torso samples, and each reach's slide from its touchdown point
// until the hand leaves the ground.
#include <array>
#include <cmath>
#include <utility>
#include <stdexcept>
#include <vector>

#include "ModelLoader.h"
#include "sim/Simulation.h"

namespace crawlsim::course {

inline const RobotModel& model() {
  static const RobotModel m = loadRobotModel(CRAWLSIM_MODEL_DIR "/icub_crawler.lua");
  return m;
}

inline double yawOf(const RobotSensors& s) { return std::atan2(s.torso_rotation(1, 0), s.torso_rotation(0, 0)); }

struct Reach {
  double max_slide = 0;  // m, from the touchdown point until the hand leaves the ground
};

struct CourseRun {
  std::vector<Mark> marks;
  std::vector<Reach> reaches;
  std::vector<double> t, x, yaw;  // torso samples every step
  bool fell = false;
};

inline CourseRun run(const std::vector<Mark>& marks, double seconds) {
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

inline const CourseRun& plainCrawl() {
  static const CourseRun r = run({}, 20.0);
  return r;
}

// Natural tracks of a plain crawl: the fifth landings (t > 4.5 s left, 5.0 s right).
inline std::pair<double, double> naturalTrack(double* startX) {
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
  if (!(l && r)) throw std::runtime_error("the plain crawl made no fifth landing of both hands");
  return {ly, ry};
}

}  // namespace crawlsim::course
