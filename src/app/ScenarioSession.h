#pragma once
// One scenario opened the way every command needs it, in one place: the Lua sandbox with
// the scenario's lib/ folder for require, the scenario API over the live parameters, the
// script's top level, the command's overrides, then the model it names, the simulation at
// t = 0 and its Runner with the scenario as first observer. `crawlsim run`, `repl`,
// `snapshot`, `sweep` and the benchmark all open scenarios and run them here.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "LuaSandbox.h"
#include "ScenarioApi.h"
#include "app/ExitCode.h"
#include "control/Parameters.h"
#include "model/RobotModel.h"
#include "sim/Runner.h"
#include "sim/Simulation.h"

namespace crawlsim {

struct OpenOptions {
  std::optional<double> duration, step;
  // The physics' integrator (crawlsim_bench --integrator); unset: scenario{ integrator = }.
  std::optional<Integrator> integrator;
  std::optional<std::uint64_t> seed;      // --seed: wins over scenario{seed=}
  std::string name_without_file = "repl";  // the name when no scenario file is given
  // Runs between the script's top level and the start (a sweep point's axes and setup).
  // May throw LuaError.
  std::function<void(class ScenarioSession&)> before_start;
  // false: load and configure only (a sweep's dry run of its setup); sim() is not there.
  bool start_simulation = true;
};

// A run's whole state: the simulation's and the scripting layer's.
struct SessionSnapshot {
  SimulationSnapshot sim;
  ScenarioApi::RunState script;
};

// How a run ended: the exit code and, unless it ran to the end, why.
struct RunOutcome {
  int exit_code = kExitOk;
  std::optional<std::string> error;
};

class ScenarioSession {
 public:
  // `file` may be empty (the REPL without a scenario): then nothing is loaded and the
  // defaults of scenario{} apply.
  explicit ScenarioSession(const std::string& file, std::uint64_t seed = 1);
  ScenarioSession(const ScenarioSession&) = delete;
  ScenarioSession& operator=(const ScenarioSession&) = delete;

  // Loads, configures and starts. kExitOk, or kExitBadInput with the message in `error`
  // ("file:line: ..." for the script, "model: ..." for the model).
  int open(const OpenOptions& options, std::string& error);

  // Runs from now to the scenario's duration through the runner (start() first, finish()
  // last, whatever happens): a Lua error ends it with 2, a divergence with 3, a stop
  // request (SIGINT) with 130.
  RunOutcome runToEnd();
  // The same from the state the run is in now, without starting the runner again (no
  // onStart: a run branched from a snapshot of another point's prefix goes on as it was).
  RunOutcome continueToEnd();

  // The state of the run now / put back; reset() = back to the state right after open()
  // and the runner started again (at(0) timers, logs' first rows).
  SessionSnapshot saveState() const;
  void restoreState(const SessionSnapshot& snapshot);
  void reset();

  LuaSandbox& lua() { return lua_; }
  ScenarioApi& api() { return api_; }
  ScenarioConfig& config() { return api_.config(); }
  Simulation& sim() { return *sim_; }  // after open()
  Runner& runner() { return *runner_; }  // after open()
  const std::string& file() const { return file_; }

 private:
  // From now (start: the runner started first) to the duration, failures mapped to codes.
  RunOutcome runGuarded(bool start);
  void load();   // throws LuaError
  void start();  // throws ModelError
  PhysicsOptions physicsOptions();  // scenario{}'s step and integrator, as overridden

  std::string file_;
  ControllerParams params_;
  LuaSandbox lua_;
  ScenarioApi api_;
  RobotModel model_;  // the simulation keeps a reference to it
  std::unique_ptr<Simulation> sim_;
  std::unique_ptr<Runner> runner_;
  std::optional<SessionSnapshot> start_;
};

}  // namespace crawlsim
