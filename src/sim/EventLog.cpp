#include "sim/EventLog.h"

#include <fmt/format.h>

namespace crawlsim {

void EventLog::open(const std::string& path) {
  close();
  file_ = std::fopen(path.c_str(), "wb");
  if (file_) std::fputs("t,event,mark,hand,error_m,detail\n", file_);
}

void EventLog::append(const std::vector<ReachEvent>& events) {
  if (!file_) return;
  for (const auto& e : events)
    std::fputs(fmt::format("{:.4f},{},{},{},{:.5f},{}\n", e.t, toString(e.kind), e.mark, handName(e.hand), e.error_m,
                           e.detail).c_str(), file_);
}

void EventLog::close() {
  if (file_) std::fclose(file_);
  file_ = nullptr;
}

}  // namespace crawlsim
