#pragma once
// What watches a run: the scripting layer (on() handlers, at()/every() timers), the logs,
// the 3D view, a progress line, the benchmark. The Runner calls every observer after each
// step, in the order they were added.
#include <vector>

#include "control/Mark.h"

namespace crawlsim {

class Simulation;

class RunObserver {
 public:
  virtual ~RunObserver() = default;
  // Before the first step (t = 0, or the time a run was restored to).
  virtual void onStart(const Simulation& sim) {}
  // After each step, with the decision layer's events of that step.
  virtual void onStep(const Simulation& sim, const std::vector<ReachEvent>& events) {}
  // The run ends, normally or by an error: `undelivered` are events no onStep saw (those
  // of a step that failed).
  virtual void onFinish(const Simulation& sim, const std::vector<ReachEvent>& undelivered) {}
};

}  // namespace crawlsim
