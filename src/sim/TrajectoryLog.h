#pragma once
// trajectory.csv: a header row, then one row per logged sample. Written through a buffer
// so logging costs little per step; flushed on every close path so a failed run keeps
// what was logged.
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "sim/RunObserver.h"

namespace crawlsim {

class Simulation;

// As an observer of a run: a row at start, then every `every_steps` steps (counted from
// t = 0, so a restored run logs at the same times), closed when the run finishes.
class TrajectoryLog : public RunObserver {
 public:
  TrajectoryLog() = default;
  ~TrajectoryLog();
  TrajectoryLog(const TrajectoryLog&) = delete;
  TrajectoryLog& operator=(const TrajectoryLog&) = delete;

  void open(const std::string& path);  // throws std::runtime_error
  void append(const Simulation& sim);
  void flush();
  void close();

  void setEverySteps(long steps) { every_steps_ = steps < 1 ? 1.0 : static_cast<double>(steps); }
  // A row at the first step at or after each multiple of log_dt (a 3 ms step and a 10 ms
  // log_dt: rows 12, 9, 9, 12 ms apart, 100 a second; every 3 steps would be 111).
  void setInterval(double log_dt, double step) { every_steps_ = std::max(1.0, log_dt / step); }
  void onStart(const Simulation& sim) override { append(sim); }
  void onStep(const Simulation& sim, const std::vector<ReachEvent>&) override;
  void onFinish(const Simulation&, const std::vector<ReachEvent>&) override { close(); }

  static std::vector<std::string> columnNames();

 private:
  std::FILE* file_ = nullptr;
  std::string buffer_;
  double every_steps_ = 1;  // steps per row, not necessarily whole
  // The parameters' part of the last row: their values and text (append()).
  std::vector<double> param_values_;
  std::string param_text_;
};

}  // namespace crawlsim
