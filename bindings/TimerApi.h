#pragma once
// at() and every(): Lua functions run when the simulated time reaches a given time, once
// or periodically. ScenarioApi::addTimer and runDue are defined beside them (TimerApi.cpp).
struct lua_State;

namespace crawlsim {

class ScenarioApi;

// One at()/every() callback.
struct ScenarioTimer {
  double next = 0, period = 0;  // period 0 = once
  long count = 0;
  double first = 0;
  int ref = 0;
  long seq = 0;
};

// The globals at(t, fn) and every(dt, fn).
void installTimerApi(lua_State* L, ScenarioApi& api);

}  // namespace crawlsim
