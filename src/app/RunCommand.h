#pragma once
// `crawlsim run`: load a scenario, simulate headless at full speed, write the outputs.
#include <cstdint>
#include <optional>
#include <string>

namespace crawlsim {

enum ExitCode : int { kExitOk = 0, kExitExpectation = 1, kExitBadInput = 2, kExitSimFailed = 3, kExitInterrupted = 130 };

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
