#pragma once
// The scenario language: Lua globals scenario{}, mark{}, at(), every(), on(), expect.*,
// rules.*, the live parameter tables (cpg, gait, discrete, decision) and read-only sim
// state. It collects the configuration while the script loads, then drives timers and
// handlers while the simulation runs. One file of bindings/ a concern: ScenarioSetup,
// MarkApi, TimerApi, ParamApi, SimView, ExpectApi, RuleApi, EventApi, ProtectedGlobals.
#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "ExpectApi.h"
#include "LuaSandbox.h"
#include "ScenarioSetup.h"
#include "TimerApi.h"
#include "control/Mark.h"
#include "control/MarkIndex.h"
#include "control/Parameters.h"
#include "sim/RunObserver.h"
#include "sim/RunSummary.h"
#include "sim/ScenarioPort.h"

namespace crawlsim {

class Simulation;

class ScenarioApi : public RunObserver {
 public:
  ScenarioApi(LuaSandbox& lua, ControllerParams& params);
  ~ScenarioApi();

  // Runs the scenario file's top level (the configuration phase). Throws LuaError.
  void load(const std::string& path);
  ScenarioConfig& config() { return config_; }
  const std::vector<Mark>& pendingMarks() const { return port_.getPendingMarks(); }

  // Attaches the running simulation (through the port): marks added from now on go
  // straight to it.
  void attach(Simulation* sim);
  // Runs every at()/every() callback due at the simulation's current time.
  void runDue();
  bool hasTimers() const { return !run_.timers.empty(); }
  // A --seed given on the command line wins over scenario{seed=}.
  void setSeedOverride(std::uint64_t seed) { seed_override_ = seed; }
  std::optional<std::uint64_t> seedOverride() const { return seed_override_; }
  // The scenario as an observer of the run (the Runner calls these): at start the timers
  // due at t = 0; after each step the step's events (dispatchEvents), then the timers due.
  void onStart(const Simulation& sim) override;
  void onStep(const Simulation& sim, const std::vector<ReachEvent>& events) override;
  // Records the events for sim.events(), then fires the on() callbacks: reach events,
  // stance/swing per limb (sign change of the CPG's y), fall (once). Throws LuaError.
  void dispatchEvents(const std::vector<ReachEvent>& events);
  // Every event recorded so far (sim.events()).
  const std::vector<ReachEvent>& events() const { return run_.events; }

  // Protects the top-level API names in _G (ProtectedGlobals.h). Called again after the
  // REPL adds its functions.
  void protectGlobals();

  // Event names accepted by on().
  static const std::vector<std::string>& eventNames();
  void addHandler(const std::string& event, int ref) { run_.handlers[event].push_back(ref); }
  bool hasHandlers() const { return !run_.handlers.empty(); }

  // Decision rules replaced from Lua (rules.choose_hand = fn); LUA_NOREF = the default.
  enum Rule { kCanStartReach = 0, kChooseHand, kIsReachable, kRelease, kNumRules };
  static const std::array<const char*, kNumRules>& ruleNames();
  void setRule(int rule, int ref);  // ref LUA_NOREF restores the default
  int ruleRef(int rule) const { return run_.rule_refs[rule]; }
  bool inRule() const { return in_rule_; }
  // Calls the Lua function below nargs arguments as decision rule `what` (flags in_rule_).
  void callRule(int nargs, const char* what, double t);
  // The release time of a mark's last release event, if any.
  std::optional<double> releasedAt(const std::string& mark) const;

  // Checks every expect.* claim against the finished run.
  std::vector<Expectation> evaluateExpectations(bool ran_to_end);

  using ExpectSpec = crawlsim::ExpectSpec;  // a claim of the scenario (ExpectApi.h)
  void addExpectation(ExpectSpec e) { run_.expects.push_back(std::move(e)); }

  // Hooks for the C functions (public so that the static callbacks reach them).
  using Timer = ScenarioTimer;  // an at()/every() callback (TimerApi.h)
  void addTimer(double first, double period, int ref);

  // Everything the scripting layer changes during a run, as data: saved with the
  // simulation's state and put back by a reset or a branch. Lua functions are held by
  // registry references that are never released while the session lives, so a restored
  // state's timers, handlers and rules still call the same functions. (Lua variables of
  // the script itself are the script's own and are not rewound.)
  struct RunState {
    std::vector<Timer> timers;
    std::vector<ExpectSpec> expects;
    std::vector<ReachEvent> events;
    std::map<std::string, double> released_s;
    std::map<std::string, std::vector<int>> handlers;
    std::array<int, kNumRules> rule_refs{};
    std::array<bool, kNumLimbs> was_stance{};
    bool stance_known = false;
    bool fall_fired = false;
    double next_due = 1e300;
    long seq = 0;
    // mark{ from = t }: marks that enter the run at t (in this order), not yet entered.
    // Before it a mark is not in the run at all, so the run up to t is the mark-free one.
    std::vector<Mark> timed_marks;
    std::vector<double> timed_from;
    double timed_next = 1e300;  // earliest timed_from
  };
  const RunState& getRunState() const { return run_; }
  void setRunState(const RunState& state) { run_ = state; }
  // from > now: the mark enters the run once the simulated time reaches `from`.
  void addMark(const Mark& m, double from = 0);
  // Moves the timed marks due now into the run (onStart and after each step's timers).
  void enterDueMarks();
  bool removeMark(const std::string& id);
  // The run as the bindings see it (marks, sensors, metrics, parameters, rules).
  ScenarioPort& port() { return port_; }
  const ScenarioPort& port() const { return port_; }
  ControllerParams& params() { return port_.updParams(); }
  double currentTime() const { return port_.getTime(); }

 private:
  void installGlobals();
  void installRules();   // wraps the decision layer's rules (attach)
  void declarePurityOfRules();  // pure while no Lua rule is set (DecisionLayer::declareRulesPure)
  void callHandlers(const std::string& event, const std::function<int(lua_State*)>& push);

  LuaSandbox& lua_;
  ScenarioConfig config_;
  MarkIndex timed_index_;    // ids of run_.timed_marks
  std::optional<std::uint64_t> seed_override_;
  ScenarioPort port_;
  bool in_rule_ = false;  // a decision rule runs: the marks must not change under it
  RunState run_;
};

}  // namespace crawlsim
