#include "ParamApi.h"

#include <lauxlib.h>
#include <lua.h>

#include <algorithm>
#include <string>

#include "BindingSupport.h"
#include "ScenarioApi.h"
#include "TableReader.h"
#include "params/ParamRegistry.h"

namespace crawlsim {
namespace {

// Parameter tables: __index / __newindex go through the registry.
// The spec of t[key] (key at stack index 2), or a Lua error naming the nearest valid name.
const ParamSpec* lookupParam(lua_State* L, const char* group) {
  const char* key = luaL_checkstring(L, 2);
  const ParamSpec* spec = findParam(group, key);
  if (!spec) {
    std::string hint = nearestName(key, paramNames(group));
    luaL_error(L, "unknown parameter %s.%s%s", group, key,
               hint.empty() ? "" : (" (did you mean " + std::string(group) + "." + hint + "?)").c_str());
  }
  return spec;
}

// A parameter's value as Lua sees it: a boolean for an on/off switch, else a number.
void pushParam(lua_State* L, const ParamSpec& spec, const ControllerParams& params) {
  if (spec.isBoolean()) lua_pushboolean(L, getParamFlag(spec, params));
  else lua_pushnumber(L, getParamAsNumber(spec, params));
}

int l_param_index(lua_State* L) {
  auto& a = api(L);
  const char* group = lua_tostring(L, lua_upvalueindex(2));
  const ParamSpec* spec = lookupParam(L, group);
  pushParam(L, *spec, a.params());
  return 1;
}

// A boolean takes true/false only, a number a number only: `decision.safety_check = 0` is
// refused naming the parameter, as is `cpg.mu = true`.
int l_param_newindex(lua_State* L) {
  auto& a = api(L);
  const char* group = lua_tostring(L, lua_upvalueindex(2));
  const ParamSpec* spec = lookupParam(L, group);
  std::string err;
  if (lua_type(L, 3) == LUA_TBOOLEAN) {
    err = setParam(a.params(), *spec, static_cast<bool>(lua_toboolean(L, 3)));
  } else if (lua_type(L, 3) == LUA_TNUMBER) {
    err = setParam(a.params(), *spec, static_cast<double>(lua_tonumber(L, 3)));
  } else if (spec->isBoolean()) {
    return luaL_error(L, "%s.%s is a boolean: set it to true or false, got %s", group, spec->name.c_str(), luaL_typename(L, 3));
  } else {
    return luaL_error(L, "%s.%s must be a number in [%f, %f] %s, got %s", group, spec->name.c_str(), spec->min, spec->max,
                      spec->unit.c_str(), luaL_typename(L, 3));
  }
  if (!err.empty()) return luaL_error(L, "%s", err.c_str());
  return 0;
}

int l_param_pairs_next(lua_State* L) {
  const char* group = lua_tostring(L, lua_upvalueindex(2));
  auto names = paramNames(group);
  std::size_t i = 0;
  if (!lua_isnil(L, 2)) {
    std::string k = luaL_checkstring(L, 2);
    auto it = std::find(names.begin(), names.end(), k);
    i = it == names.end() ? names.size() : static_cast<std::size_t>(it - names.begin()) + 1;
  }
  if (i >= names.size()) return 0;
  lua_pushstring(L, names[i].c_str());
  pushParam(L, *findParam(group, names[i]), api(L).params());
  return 2;
}

int l_param_pairs(lua_State* L) {
  lua_pushvalue(L, lua_upvalueindex(3));  // next function
  lua_pushvalue(L, 1);
  lua_pushnil(L);
  return 3;
}

void installParamTable(lua_State* L, ScenarioApi* api, const std::string& group) {
  lua_newtable(L);  // proxy (always empty)
  lua_newtable(L);  // metatable
  lua_pushlightuserdata(L, api);
  lua_pushstring(L, group.c_str());
  lua_pushcclosure(L, l_param_index, 2);
  lua_setfield(L, -2, "__index");
  lua_pushlightuserdata(L, api);
  lua_pushstring(L, group.c_str());
  lua_pushcclosure(L, l_param_newindex, 2);
  lua_setfield(L, -2, "__newindex");
  lua_pushlightuserdata(L, api);
  lua_pushstring(L, group.c_str());
  lua_pushlightuserdata(L, api);
  lua_pushstring(L, group.c_str());
  lua_pushcclosure(L, l_param_pairs_next, 2);
  lua_pushcclosure(L, l_param_pairs, 3);
  lua_setfield(L, -2, "__pairs");
  lua_pushstring(L, group.c_str());
  lua_setfield(L, -2, "__metatable");
  lua_setmetatable(L, -2);
  lua_setglobal(L, group.c_str());
}

}  // namespace

void installParamTables(lua_State* L, ScenarioApi& api) {
  for (const auto& g : paramGroups()) {
    requireApiName(g);
    installParamTable(L, &api, g);
  }
}

}  // namespace crawlsim
