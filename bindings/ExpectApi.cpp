#include "ExpectApi.h"

#include <lauxlib.h>
#include <lua.h>

#include <cmath>

#include "BindingSupport.h"
#include "LuaFormat.h"
#include "ScenarioApi.h"

namespace crawlsim {
namespace {

// expect.reached(id [, max_error]), expect.no_fall(), expect.speed_at_least(v),
// expect.distance_at_least(d), expect.that(text, fn)
int l_expect(lua_State* L) {
  auto& a = api(L);
  const int kind = static_cast<int>(lua_tointeger(L, lua_upvalueindex(2)));
  ScenarioApi::ExpectSpec e{static_cast<ScenarioApi::ExpectSpec::Kind>(kind), "", 0, 0, ""};
  using K = ScenarioApi::ExpectSpec::Kind;
  switch (e.kind) {
    case K::Reached:
      e.mark = luaL_checkstring(L, 1);
      e.value = luaL_optnumber(L, 2, 0.03);
      e.text = "mark " + e.mark + " reached within " + formatMessageNumber(e.value) + " m";
      break;
    case K::NoFall:
      e.text = "no fall";
      break;
    case K::SpeedAtLeast:
      e.value = luaL_checknumber(L, 1);
      e.text = "mean speed >= " + formatMessageNumber(e.value) + " m/s";
      break;
    case K::DistanceAtLeast:
      e.value = luaL_checknumber(L, 1);
      e.text = "distance >= " + formatMessageNumber(e.value) + " m";
      break;
    case K::Predicate:
      e.text = luaL_checkstring(L, 1);
      luaL_checktype(L, 2, LUA_TFUNCTION);
      lua_pushvalue(L, 2);
      e.ref = luaL_ref(L, LUA_REGISTRYINDEX);
      break;
  }
  if (!std::isfinite(e.value)) return luaL_error(L, "expect: the value must be finite");
  a.addExpectation(e);
  return 0;
}

}  // namespace

void installExpectApi(lua_State* L, ScenarioApi& api) {
  lua_newtable(L);
  const std::pair<const char*, ExpectSpec::Kind> kinds[] = {{"reached", ExpectSpec::Kind::Reached},
                                                          {"no_fall", ExpectSpec::Kind::NoFall},
                                                          {"speed_at_least", ExpectSpec::Kind::SpeedAtLeast},
                                                          {"distance_at_least", ExpectSpec::Kind::DistanceAtLeast},
                                                          {"that", ExpectSpec::Kind::Predicate}};
  for (auto [name, kind] : kinds) {
    requireApiName(std::string("expect.") + name);
    lua_pushlightuserdata(L, &api);
    lua_pushinteger(L, static_cast<int>(kind));
    lua_pushcclosure(L, l_expect, 2);
    lua_setfield(L, -2, name);
  }
  lua_setglobal(L, "expect");
}

std::vector<Expectation> ScenarioApi::evaluateExpectations(bool ran_to_end) {
  std::vector<Expectation> out;
  using K = ExpectSpec::Kind;
  for (const auto& e : run_.expects) {
    Expectation r{e.text, false, ""};
    if (!port_.isRunning()) {
      r.detail = "the run did not start";
      out.push_back(r);
      continue;
    }
    const auto& met = port_.getMetrics();
    switch (e.kind) {
      case K::Reached: {
        const Mark* found = port_.findMark(e.mark);
        if (!found) {
          r.detail = "no mark with id '" + e.mark + "'";
        } else if (!found->reached) {
          r.detail = found->attempts ? "not reached (" + std::to_string(found->attempts) + " attempts)" : "never reached for";
        } else {
          r.passed = found->error_m && *found->error_m <= e.value;
          r.detail = "error " + formatMessageNumber(found->error_m.value_or(-1)) + " m";
        }
        break;
      }
      case K::NoFall:
        r.passed = !met.fell();
        if (met.fell()) r.detail = "fell at t=" + formatMessageNumber(*met.fallTime()) + " s: " + met.fallReason();
        break;
      case K::SpeedAtLeast: {
        const double v = port_.getTime() > 0 ? met.distance() / port_.getTime() : 0;
        r.passed = v >= e.value;
        r.detail = "mean speed " + formatMessageNumber(v) + " m/s";
        break;
      }
      case K::DistanceAtLeast:
        r.passed = met.distance() >= e.value;
        r.detail = "distance " + formatMessageNumber(met.distance()) + " m";
        break;
      case K::Predicate: {
        lua_State* L = lua_.get();
        lua_rawgeti(L, LUA_REGISTRYINDEX, e.ref);
        try {
          lua_.protectedCall(0, 1, "expect.that(\"" + e.text + "\")");
          r.passed = lua_toboolean(L, -1);
          lua_pop(L, 1);
        } catch (const LuaError& err) {
          r.detail = err.what();
        }
        break;
      }
    }
    if (!ran_to_end && r.passed) r.detail += r.detail.empty() ? "run ended early" : "; run ended early";
    out.push_back(r);
  }
  return out;
}

}  // namespace crawlsim
