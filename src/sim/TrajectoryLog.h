#pragma once
// trajectory.csv: a header row, then one row per logged sample. Written through a buffer
// so logging costs little per step; flushed on every close path so a failed run keeps
// what was logged.
#include <cstdio>
#include <string>
#include <vector>

namespace crawlsim {

class Simulation;

class TrajectoryLog {
 public:
  TrajectoryLog() = default;
  ~TrajectoryLog();
  TrajectoryLog(const TrajectoryLog&) = delete;
  TrajectoryLog& operator=(const TrajectoryLog&) = delete;

  void open(const std::string& path);  // throws std::runtime_error
  void append(const Simulation& sim);
  void flush();
  void close();
  bool isOpen() const { return file_ != nullptr; }

  static std::vector<std::string> columnNames();

 private:
  std::FILE* file_ = nullptr;
  std::string buffer_;
};

}  // namespace crawlsim
