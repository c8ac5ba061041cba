#pragma once
// scenario{}: the run's configuration, collected while the script loads.
#include <cstdint>
#include <string>

#include "params/ScenarioOptions.h"

struct lua_State;

namespace crawlsim {

class ScenarioApi;

// The fields' units, ranges, choices and defaults: params/ScenarioOptions.h, whose table is
// the one place of the defaults.
struct ScenarioConfig {
  std::string name;
  std::string file;
  double duration = scenarioOption("duration").default_value;  // s
  std::uint64_t seed = static_cast<std::uint64_t>(scenarioOption("seed").default_value);
  std::string model = "icub_crawler";
  double log_dt = scenarioOption("log_dt").default_value;  // s between trajectory.csv rows
  double step = scenarioOption("step").default_value;      // s, physics step (accuracy: bench/RESULTS.md)
  std::string integrator = scenarioOption("integrator").default_choice;  // physics/CrawlerSystem.h's names
};

// "" or a message naming the fields of the first relation c breaks (log_dt >= step).
std::string checkScenarioRelations(const ScenarioConfig& c);

// The global scenario{ name=, duration=, seed=, model=, log_dt=, step=, integrator=, description= }.
void installScenarioSetup(lua_State* L, ScenarioApi& api);

}  // namespace crawlsim
