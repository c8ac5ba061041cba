#pragma once
// `crawlsim run`: load a scenario, simulate headless at full speed, write the outputs.
#include <cstdint>
#include <optional>
#include <string>

#include "app/ExitCode.h"

namespace crawlsim {

struct RunRequest {
  std::string scenario;
  std::optional<std::string> out_dir;
  std::optional<double> duration;
  std::optional<std::uint64_t> seed;
  bool quiet = false;
  bool viz = false;
};

int runScenario(const RunRequest& request);

// Folder of a scenario file ("." for a bare file name): its lib/ and ../models are found from it.
std::string scenarioDir(const std::string& file);

// Model file for a scenario's `model` field: a path, or a name in models/.
std::string resolveModelPath(const std::string& model, const std::string& scenario_file);

}  // namespace crawlsim
