#pragma once
// One scenario opened the way every command needs it: the Lua sandbox with the scenario's
// lib/ folder for require, the scenario API over the live parameters, the script's top
// level run, then the model it names and the simulation at t = 0 with the API attached.
// `crawlsim run`, `repl`, `snapshot`, `sweep` and the benchmark all open scenarios here;
// each maps the two failure kinds to its own exit code and message.
#include <cstdint>
#include <memory>
#include <string>

#include "LuaSandbox.h"
#include "ScenarioApi.h"
#include "control/Parameters.h"
#include "model/RobotModel.h"
#include "sim/Simulation.h"

namespace crawlsim {

class ScenarioSession {
 public:
  // `file` may be empty (the REPL without a scenario): then nothing is loaded and the
  // defaults of scenario{} apply.
  explicit ScenarioSession(const std::string& file, std::uint64_t seed = 1);
  ScenarioSession(const ScenarioSession&) = delete;
  ScenarioSession& operator=(const ScenarioSession&) = delete;

  // Phase 1, the script's top level (scenario{}, mark{}, at(), ...). Throws LuaError
  // (also for a missing file). Between load() and start() the caller may override
  // config() fields and run more Lua (a sweep point's axes and setup).
  void load();
  // Phase 2: the model config().model names (throws ModelError, also when the posture
  // cannot be initialised), the simulation at t = 0, the API attached to it.
  Simulation& start();

  LuaSandbox& lua() { return lua_; }
  ScenarioApi& api() { return api_; }
  ScenarioConfig& config() { return api_.config(); }
  Simulation& sim() { return *sim_; }  // after start()

 private:
  std::string file_;
  ControllerParams params_;
  LuaSandbox lua_;
  ScenarioApi api_;
  RobotModel model_;  // the simulation keeps a reference to it
  std::unique_ptr<Simulation> sim_;
};

}  // namespace crawlsim
