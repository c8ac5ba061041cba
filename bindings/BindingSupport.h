#pragma once
// What the scenario API's C functions share: the ScenarioApi they belong to (the
// closure's first upvalue) and how a function closed over it is registered.
#include <lua.h>

#include <string>

#include "ApiNames.h"
#include "model/Limb.h"

namespace crawlsim {

class ScenarioApi;

inline ScenarioApi& api(lua_State* L) {
  return *static_cast<ScenarioApi*>(lua_touserdata(L, lua_upvalueindex(1)));
}

// The global `name` = fn closed over the api (the name must be in ApiNames).
inline void setApiGlobal(lua_State* L, ScenarioApi& a, const char* name, lua_CFunction fn) {
  requireApiName(name);
  lua_pushlightuserdata(L, &a);
  lua_pushcclosure(L, fn, 1);
  lua_setglobal(L, name);
}

// Field `name` of the table on top of the stack = fn closed over the api; `table` is the
// table's global name as ApiNames lists its members ("sim" -> "sim.torso").
inline void setApiField(lua_State* L, ScenarioApi& a, const char* table, const char* name, lua_CFunction fn) {
  requireApiName(std::string(table) + "." + name);
  lua_pushlightuserdata(L, &a);
  lua_pushcclosure(L, fn, 1);
  lua_setfield(L, -2, name);
}

// The global `name` = an empty proxy table: reads go to index, writes to newindex (both
// closed over the api), and its metatable is locked (getmetatable returns `name`).
inline void setProxyGlobal(lua_State* L, ScenarioApi& a, const char* name, lua_CFunction index, lua_CFunction newindex) {
  lua_newtable(L);
  lua_newtable(L);
  lua_pushlightuserdata(L, &a);
  lua_pushcclosure(L, index, 1);
  lua_setfield(L, -2, "__index");
  lua_pushlightuserdata(L, &a);
  lua_pushcclosure(L, newindex, 1);
  lua_setfield(L, -2, "__newindex");
  lua_pushstring(L, name);
  lua_setfield(L, -2, "__metatable");
  lua_setmetatable(L, -2);
  lua_setglobal(L, name);
}

inline void pushHand(lua_State* L, Hand h) { lua_pushstring(L, std::string(handName(h)).c_str()); }

}  // namespace crawlsim
