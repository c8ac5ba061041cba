#pragma once
// The scenario language: Lua globals scenario{}, mark{}, at(), every(), the live parameter
// tables (cpg, gait, discrete, decision) and read-only sim state. It collects the
// configuration while the script loads, then drives timers while the simulation runs.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "LuaSandbox.h"
#include "control/Mark.h"
#include "control/Parameters.h"
#include "sim/RunSummary.h"

namespace crawlsim {

class Simulation;

struct ScenarioConfig {
  std::string name;
  std::string file;
  double duration = 20.0;   // s
  std::uint64_t seed = 1;
  std::string model = "icub_crawler";
  double log_dt = 0.01;     // s between trajectory.csv rows
  double step = 0.001;      // s, physics step
};

class ScenarioApi {
 public:
  ScenarioApi(LuaSandbox& lua, ControllerParams& params);
  ~ScenarioApi();

  // Runs the scenario file's top level (the configuration phase). Throws LuaError.
  void load(const std::string& path);
  ScenarioConfig& config() { return config_; }
  const std::vector<Mark>& pendingMarks() const { return pending_marks_; }

  // Attaches the running simulation: marks added from now on go straight to it.
  void attach(Simulation* sim);
  // Runs every at()/every() callback due at the simulation's current time.
  void runDue();
  bool hasTimers() const { return !timers_.empty(); }
  // A --seed given on the command line wins over scenario{seed=}.
  void setSeedOverride(std::uint64_t seed) { seed_override_ = seed; }
  std::optional<std::uint64_t> seedOverride() const { return seed_override_; }
  // Checks every expect.* claim against the finished run.
  std::vector<Expectation> evaluateExpectations(bool ran_to_end);

  // A claim of the scenario, checked at the end of the run.
  struct ExpectSpec {
    enum class Kind { Reached, NoFall, SpeedAtLeast, DistanceAtLeast, Predicate } kind;
    std::string mark;
    double value = 0;
    int ref = 0;
    std::string text;
  };
  void addExpectation(ExpectSpec e) { expects_.push_back(std::move(e)); }

  // Hooks for the C functions (public so that the static callbacks reach them).
  struct Timer {
    double next = 0, period = 0;  // period 0 = once
    long count = 0;
    double first = 0;
    int ref = 0;
    long seq = 0;
  };
  void addTimer(double first, double period, int ref);
  void addMark(const Mark& m);
  Simulation* simulation() { return sim_; }
  ControllerParams& params() { return params_; }
  LuaSandbox& lua() { return lua_; }
  bool loading() const { return loading_; }
  double currentTime() const;

 private:
  void installGlobals();
  void installParamTable(const std::string& group);

  LuaSandbox& lua_;
  ControllerParams& params_;
  ScenarioConfig config_;
  std::vector<Mark> pending_marks_;
  std::vector<Timer> timers_;
  std::vector<ExpectSpec> expects_;
  std::optional<std::uint64_t> seed_override_;
  double next_due_ = 1e300;
  long seq_ = 0;
  Simulation* sim_ = nullptr;
  bool loading_ = false;
};

}  // namespace crawlsim
