#include "ProtectedGlobals.h"

#include <lauxlib.h>
#include <lua.h>

#include <string>

#include "ApiNames.h"

namespace crawlsim {
namespace {

// _G's __index once the API is protected: the API table first, then the sandbox's own.
int l_globals_index(lua_State* L) {
  lua_pushvalue(L, 2);
  if (lua_rawget(L, lua_upvalueindex(1)) != LUA_TNIL) return 1;
  lua_pop(L, 1);
  if (lua_isnil(L, lua_upvalueindex(2))) return 0;
  lua_pushvalue(L, lua_upvalueindex(2));
  lua_pushvalue(L, 1);
  lua_pushvalue(L, 2);
  lua_call(L, 2, 1);
  return 1;
}

// _G's __newindex: an API name cannot be replaced (`cpg = nil` would silently break the
// scenario); any other global is set as usual.
int l_globals_newindex(lua_State* L) {
  lua_pushvalue(L, 2);
  if (lua_rawget(L, lua_upvalueindex(1)) != LUA_TNIL) {
    const char* key = lua_tostring(L, 2);
    const ApiName* api = key ? findApiName(key) : nullptr;
    return luaL_error(L, "'%s' is part of the scenario API (%s) and cannot be assigned; use another name",
                      key ? key : "?", api ? std::string(api->signature).c_str() : "crawlsim");
  }
  lua_pop(L, 1);
  lua_rawset(L, 1);
  return 0;
}

}  // namespace

void protectApiGlobals(lua_State* L) {
  lua_pushglobaltable(L);
  if (lua_getfield(L, LUA_REGISTRYINDEX, "crawlsim.api") != LUA_TTABLE) {
    lua_pop(L, 1);
    lua_newtable(L);
    lua_pushvalue(L, -1);
    lua_setfield(L, LUA_REGISTRYINDEX, "crawlsim.api");
    // _G's metatable (the sandbox gave it one) gets the API table in front of its __index.
    if (!lua_getmetatable(L, -2)) lua_newtable(L);
    lua_pushvalue(L, -2);
    lua_getfield(L, -2, "__index");
    lua_pushcclosure(L, l_globals_index, 2);
    lua_setfield(L, -2, "__index");
    lua_pushvalue(L, -2);
    lua_pushcclosure(L, l_globals_newindex, 1);
    lua_setfield(L, -2, "__newindex");
    lua_setmetatable(L, -3);
  }
  // Every top-level API name now in _G moves into the API table.
  for (const auto& n : apiNames()) {
    if (n.name.find('.') != std::string_view::npos) continue;
    const std::string name(n.name);
    lua_pushstring(L, name.c_str());
    if (lua_rawget(L, -3) == LUA_TNIL) {  // not (or no longer) in _G itself
      lua_pop(L, 1);
      continue;
    }
    lua_setfield(L, -2, name.c_str());
    lua_pushstring(L, name.c_str());
    lua_pushnil(L);
    lua_rawset(L, -4);
  }
  lua_pop(L, 2);
}

}  // namespace crawlsim
