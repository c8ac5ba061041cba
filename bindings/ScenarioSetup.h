#pragma once
// scenario{}: the run's configuration, collected while the script loads.
#include <cstdint>
#include <string>

struct lua_State;

namespace crawlsim {

class ScenarioApi;

// The numeric fields' units, ranges and defaults: params/ScenarioOptions.h (a test keeps
// these defaults equal to its).
struct ScenarioConfig {
  std::string name;
  std::string file;
  double duration = 20.0;   // s
  std::uint64_t seed = 1;
  std::string model = "icub_crawler";
  double log_dt = 0.01;     // s between trajectory.csv rows
  double step = 0.002;      // s, physics step (accuracy: bench/RESULTS.md)
};

// The global scenario{ name=, duration=, seed=, model=, log_dt=, step=, description= }.
void installScenarioSetup(lua_State* L, ScenarioApi& api);

}  // namespace crawlsim
