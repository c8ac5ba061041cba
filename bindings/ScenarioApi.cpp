#include "ScenarioApi.h"

#include <lauxlib.h>
#include <lua.h>

#include "EventApi.h"
#include "ExpectApi.h"
#include "MarkApi.h"
#include "ParamApi.h"
#include "ProtectedGlobals.h"
#include "RuleApi.h"
#include "SimView.h"
#include "TimerApi.h"

namespace crawlsim {

ScenarioApi::ScenarioApi(LuaSandbox& lua, ControllerParams& params) : lua_(lua), port_(params) {
  run_.rule_refs.fill(LUA_NOREF);
  installGlobals();
}

ScenarioApi::~ScenarioApi() = default;

void ScenarioApi::installGlobals() {
  lua_State* L = lua_.get();
  installScenarioSetup(L, *this);
  installMarkApi(L, *this);
  installTimerApi(L, *this);
  installEventApi(L, *this);
  installParamTables(L, *this);
  installSimView(L, *this);
  installExpectApi(L, *this);
  installRuleTable(L, *this);
  protectGlobals();
}

void ScenarioApi::protectGlobals() { protectApiGlobals(lua_.get()); }

void ScenarioApi::load(const std::string& path) {
  config_.file = path;
  if (config_.name.empty()) {
    std::string stem = path.substr(path.find_last_of('/') + 1);
    if (stem.size() > 4 && stem.substr(stem.size() - 4) == ".lua") stem.resize(stem.size() - 4);
    config_.name = stem;
  }
  lua_.runFile(path, 0);
}

void ScenarioApi::attach(Simulation* sim) {
  port_.attach(sim);
  if (port_.isRunning()) installRules();
}

void ScenarioApi::onStart(const Simulation&) {
  runDue();
  enterDueMarks();
}

void ScenarioApi::onStep(const Simulation&, const std::vector<ReachEvent>& evs) {
  dispatchEvents(evs);
  runDue();
  enterDueMarks();
}

}  // namespace crawlsim
