#pragma once
// The one simulation loop. Every command (run, repl, sweep, snapshot) and the benchmark
// advance a Simulation only through a Runner: step -> take the step's events -> every
// observer in order (the scenario's handlers and timers come first, then logs, view,
// progress). MuJoCo's testspeed habit: the benchmark times this loop, not a copy of it.
#include <atomic>
#include <cmath>
#include <cstddef>
#include <vector>

#include "sim/RunObserver.h"
#include "sim/Simulation.h"

namespace crawlsim {

class Runner {
 public:
  explicit Runner(Simulation& sim) : sim_(sim) {}
  Runner(const Runner&) = delete;
  Runner& operator=(const Runner&) = delete;

  // Observers are not owned. `first` puts one before those already added.
  void addObserver(RunObserver* observer, bool first = false);
  void removeObserver(RunObserver* observer);

  // onStart of every observer (the scenario's at(0) timers, the log's t = 0 row).
  void start();
  // One step. Throws SimulationDiverged, or what an observer throws (a LuaError).
  void step();
  // Steps until the simulated time reaches t_end (whole steps, rounded) or a stop is
  // requested; returns false when stopped early. A stop request is cleared on return.
  bool runUntil(double t_end);
  // Successive calls add up exactly: 100 calls of 0.01 s on a 3 ms step end where one call
  // of 1 s does (0.999 s, the step nearest 1 s), not at 0.9 s (each from the step's time would lose up to half a step). A time that
  // moved otherwise (a reset, a restored state) starts the count again.
  bool runFor(double seconds) {
    const double t = sim_.getTime();
    const double from = std::abs(requested_t_ - t) <= 0.5 * sim_.getStepSize() ? requested_t_ : t;
    requested_t_ = from + seconds;
    return runUntil(requested_t_);
  }
  // onFinish of every observer, with the events no onStep delivered.
  void finish();

  // From a signal handler or another thread: the running runUntil() returns at the end
  // of the current step.
  void requestStop() { stop_.store(true, std::memory_order_relaxed); }
  bool stopRequested() const { return stop_.load(std::memory_order_relaxed); }
  void clearStop() { stop_.store(false, std::memory_order_relaxed); }

  // Wall-clock seconds spent in each observer (in the order added), while timing is on:
  // the benchmark's split. Off by default (no clock reads per step).
  void setTiming(bool on) { timing_ = on; }
  const std::vector<double>& getObserverSeconds() const { return observer_seconds_; }

  Simulation& simulation() { return sim_; }

 private:
  Simulation& sim_;
  std::vector<RunObserver*> observers_;
  std::vector<double> observer_seconds_;
  std::atomic<bool> stop_{false};
  bool timing_ = false;
  double requested_t_ = 0;  // s, where the last runFor() was asked to end
};

}  // namespace crawlsim
