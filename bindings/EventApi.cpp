#include "EventApi.h"

#include <lauxlib.h>
#include <lua.h>

#include <algorithm>

#include "BindingSupport.h"
#include "ScenarioApi.h"
#include "TableReader.h"

namespace crawlsim {
namespace {

// on(event, fn)
int l_on(lua_State* L) {
  auto& a = api(L);
  std::string name = luaL_checkstring(L, 1);
  const auto& names = ScenarioApi::eventNames();
  if (std::find(names.begin(), names.end(), name) == names.end()) {
    std::string hint = nearestName(name, names);
    std::string known;
    for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
    return luaL_error(L, "on(): unknown event \"%s\"%s (known: %s)", name.c_str(),
                      hint.empty() ? "" : (" (did you mean \"" + hint + "\"?)").c_str(), known.c_str());
  }
  luaL_checktype(L, 2, LUA_TFUNCTION);
  lua_pushvalue(L, 2);
  a.addHandler(name, luaL_ref(L, LUA_REGISTRYINDEX));
  return 0;
}

}  // namespace

void installEventApi(lua_State* L, ScenarioApi& api) { setApiGlobal(L, api, "on", l_on); }

const std::vector<std::string>& ScenarioApi::eventNames() {
  static const std::vector<std::string> names = {"stance",  "swing",   "reach_start", "touchdown",
                                                 "reached", "released", "skipped_unsafe", "missed", "fall"};
  return names;
}

std::optional<double> ScenarioApi::releasedAt(const std::string& mark) const {
  auto it = run_.released_s.find(mark);
  if (it == run_.released_s.end()) return std::nullopt;
  return it->second;
}

void ScenarioApi::callHandlers(const std::string& event, const std::function<int(lua_State*)>& push) {
  auto it = run_.handlers.find(event);
  if (it == run_.handlers.end()) return;
  const std::vector<int> refs = it->second;  // a handler may add handlers
  lua_State* L = lua_.get();
  const std::string what = "on(\"" + event + "\")";
  for (int ref : refs) {
    lua_rawgeti(L, LUA_REGISTRYINDEX, ref);
    const int n = push(L);
    lua_.protectedCall(n, 0, what.c_str(), currentTime());
  }
}

void ScenarioApi::dispatchEvents(const std::vector<ReachEvent>& evs) {
  for (const auto& e : evs) {
    run_.events.push_back(e);
    if (e.kind == ReachEvent::Kind::Released) run_.released_s[e.mark] = e.t;
  }
  if (!port_.isRunning()) return;
  for (const auto& e : evs) {
    callHandlers(toString(e.kind), [&e](lua_State* L) {
      lua_pushstring(L, e.mark.c_str());
      pushHand(L, e.hand);
      lua_pushnumber(L, e.error_m);
      return 3;
    });
  }
  for (int i = 0; i < kNumLimbs; ++i) {
    const bool stance = port_.isInStance(limbAt(i));
    const bool changed = run_.stance_known && stance != run_.was_stance[i];
    run_.was_stance[i] = stance;
    if (!changed) continue;
    callHandlers(stance ? "stance" : "swing", [i](lua_State* L) {
      lua_pushstring(L, std::string(kLimbNames[i]).c_str());
      return 1;
    });
  }
  run_.stance_known = true;
  const auto& met = port_.getMetrics();
  if (!run_.fall_fired && met.fell()) {
    run_.fall_fired = true;
    callHandlers("fall", [&met](lua_State* L) {
      lua_pushnumber(L, met.fallTime().value_or(0.0));
      lua_pushstring(L, met.fallReason().c_str());
      return 2;
    });
  }
}

}  // namespace crawlsim
