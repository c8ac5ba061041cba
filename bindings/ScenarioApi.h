#pragma once
// The scenario language: Lua globals scenario{}, mark{}, at(), every(), the live parameter
// tables (cpg, gait, discrete, decision) and read-only sim state. It collects the
// configuration while the script loads, then drives timers while the simulation runs.
#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <functional>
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
  double step = 0.002;      // s, physics step (accuracy: bench/RESULTS.md)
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
  // After each simulation step: the decision layer's events of that step (RunCommand
  // drains takeEvents() and hands them here as well as to events.csv). Records them for
  // sim.events(), then fires the on() callbacks: reach events, stance/swing per limb
  // (sign change of the CPG's y), fall (once). Throws LuaError.
  void onStep(const std::vector<ReachEvent>& events);
  // Every event recorded so far (sim.events()).
  const std::vector<ReachEvent>& events() const { return events_; }

  // Event names accepted by on().
  static const std::vector<std::string>& eventNames();
  void addHandler(const std::string& event, int ref) { handlers_[event].push_back(ref); }
  bool hasHandlers() const { return !handlers_.empty(); }

  // Decision rules replaced from Lua (rules.choose_hand = fn); LUA_NOREF = the default.
  enum Rule { kCanStartReach = 0, kChooseHand, kIsReachable, kRelease, kNumRules };
  static const std::array<const char*, kNumRules>& ruleNames();
  void setRule(int rule, int ref);  // ref LUA_NOREF restores the default
  int ruleRef(int rule) const { return rule_refs_[rule]; }
  bool inRule() const { return in_rule_; }
  // Calls the Lua function below nargs arguments as decision rule `what` (flags in_rule_).
  void callRule(int nargs, const char* what, double t);
  // The release time of a mark's last release event, if any.
  std::optional<double> releasedAt(const std::string& mark) const;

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
  bool removeMark(const std::string& id);
  Simulation* simulation() { return sim_; }
  ControllerParams& params() { return params_; }
  LuaSandbox& lua() { return lua_; }
  bool loading() const { return loading_; }
  double currentTime() const;

 private:
  void installGlobals();
  void installParamTable(const std::string& group);
  void installRules();   // wraps the decision layer's rules (attach)
  void callHandlers(const std::string& event, const std::function<int(lua_State*)>& push);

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
  bool in_rule_ = false;  // a decision rule runs: the marks must not change under it
  std::vector<ReachEvent> events_;
  std::map<std::string, double> released_s_;
  std::map<std::string, std::vector<int>> handlers_;
  std::array<int, kNumRules> rule_refs_{};
  std::array<bool, kNumLimbs> was_stance_{};
  bool stance_known_ = false;
  bool fall_fired_ = false;
};

}  // namespace crawlsim
