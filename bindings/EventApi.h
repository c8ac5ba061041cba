#pragma once
// on(event, fn): Lua handlers of the run's events, fired after each step (reach events,
// stance/swing per limb, fall). ScenarioApi::dispatchEvents, callHandlers, eventNames and
// releasedAt are defined beside it (EventApi.cpp).
struct lua_State;

namespace crawlsim {

class ScenarioApi;

// The global on(event, fn).
void installEventApi(lua_State* L, ScenarioApi& api);

}  // namespace crawlsim
