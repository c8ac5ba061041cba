#pragma once
// summary.json: the keys scripts outside the repository rely on (never renamed), written at the end of every run that got past
// loading (also after exit 1 or 3).
#include <optional>
#include <string>
#include <vector>

namespace crawlsim {

class Simulation;
struct Mark;

struct Expectation {
  std::string text;
  bool passed = false;
  std::string detail;
};

struct RunSummaryInfo {
  std::string scenario;
  unsigned long long seed = 0;
  std::string integrator;  // scenario{ integrator = }: the physics' scheme
  double wall_time_s = 0;
  std::optional<std::string> error;    // set when the run ended in exit 2 or 3
  int exit_code = 0;
  std::vector<Expectation> expectations;
};

void writeRunSummary(const std::string& path, const Simulation& sim, const RunSummaryInfo& info);

// Why mark m of this run was not reached, as summary.json's marks[].reason and a sweep's
// `reason` column word it ("" for a reached mark).
std::string describeMiss(const Simulation& sim, const Mark& m);

}  // namespace crawlsim
