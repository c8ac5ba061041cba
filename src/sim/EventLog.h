#pragma once
// events.csv: one row per decision-layer event (reach start, touchdown with its placement
// error, reached, released). Written as the run goes, so a failed run keeps its events.
#include <cstdio>
#include <string>
#include <vector>

#include "control/Mark.h"
#include "sim/RunObserver.h"

namespace crawlsim {

// As an observer: each step's events as they come, the undelivered ones and the close at
// the end of the run.
class EventLog : public RunObserver {
 public:
  EventLog() = default;
  ~EventLog() { close(); }
  EventLog(const EventLog&) = delete;
  EventLog& operator=(const EventLog&) = delete;

  // Opens (and truncates) the file; a file that cannot be opened leaves the log off.
  void open(const std::string& path);
  void append(const std::vector<ReachEvent>& events);
  void close();

  void onStep(const Simulation&, const std::vector<ReachEvent>& events) override { append(events); }
  void onFinish(const Simulation&, const std::vector<ReachEvent>& undelivered) override {
    append(undelivered);
    close();
  }

 private:
  std::FILE* file_ = nullptr;
};

}  // namespace crawlsim
