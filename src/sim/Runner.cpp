#include "sim/Runner.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace crawlsim {

void Runner::addObserver(RunObserver* observer, bool first) {
  observers_.insert(first ? observers_.begin() : observers_.end(), observer);
  observer_seconds_.assign(observers_.size(), 0.0);
}

void Runner::removeObserver(RunObserver* observer) {
  observers_.erase(std::remove(observers_.begin(), observers_.end(), observer), observers_.end());
  observer_seconds_.assign(observers_.size(), 0.0);
}

void Runner::start() {
  for (RunObserver* o : observers_) o->onStart(sim_);
}

void Runner::step() {
  sim_.step();
  const std::vector<ReachEvent> events = sim_.controller().decision().takeEvents();
  if (!timing_) {
    for (RunObserver* o : observers_) o->onStep(sim_, events);
    return;
  }
  using Clock = std::chrono::steady_clock;
  for (std::size_t i = 0; i < observers_.size(); ++i) {
    const auto t0 = Clock::now();
    observers_[i]->onStep(sim_, events);
    observer_seconds_[i] += std::chrono::duration<double>(Clock::now() - t0).count();
  }
}

bool Runner::runUntil(double t_end) {
  const long last = std::lround(t_end / sim_.getStepSize());
  bool stopped = false;
  while (sim_.getStepCount() < last) {
    if (stopRequested()) {
      stopped = true;
      break;
    }
    step();
  }
  stop_.store(false, std::memory_order_relaxed);
  return !stopped;
}

void Runner::finish() {
  const std::vector<ReachEvent> undelivered = sim_.controller().decision().takeEvents();
  for (RunObserver* o : observers_) o->onFinish(sim_, undelivered);
}

}  // namespace crawlsim
