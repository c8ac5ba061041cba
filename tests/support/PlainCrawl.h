#pragma once
// Natural landings for tests: where a plain crawl (no marks) puts a hand down. Tests that
// lay a mark on or near a natural landing take it from here, never typed coordinates.
#include <stdexcept>
#include <string>

#include "sim/Simulation.h"

namespace crawlsim::test {

// The first touchdown of `limb` ("left_arm", "right_arm") after after_s in a plain crawl
// of `model` with default parameters and physics; throws if none within 3 s after it.
inline Touchdown findPlainCrawlTouchdown(const RobotModel& model, const std::string& limb, double after_s) {
  ControllerParams params;
  Simulation sim(model, &params, PhysicsOptions{});
  sim.initialize();
  while (sim.getTime() < after_s + 3.0 - 1e-9) sim.step();
  for (const auto& td : sim.metrics().touchdowns())
    if (td.limb == limb && td.t > after_s) return td;
  throw std::runtime_error("a plain crawl made no " + limb + " touchdown within 3 s after " + std::to_string(after_s) + " s");
}

}  // namespace crawlsim::test
