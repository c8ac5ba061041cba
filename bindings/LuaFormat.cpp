#include "LuaFormat.h"

#include <lauxlib.h>
#include <lua.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace crawlsim {
namespace {

constexpr int kMaxDepth = 3;      // deeper tables print as {...}
constexpr int kMaxEntries = 40;   // longer tables end with ", ..."

std::string formatNumber(lua_State* L, int index) {
  if (lua_isinteger(L, index)) return std::to_string(lua_tointeger(L, index));
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", lua_tonumber(L, index));
  return buf;
}

bool isIdentifier(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  return std::all_of(s.begin(), s.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
}

std::string format(lua_State* L, int index, int depth, bool nested);

std::string formatTable(lua_State* L, int index, int depth) {
  if (depth >= kMaxDepth) return "{...}";
  const int protectedAs = luaL_getmetafield(L, index, "__metatable");  // a proxy (cpg, sim, ...)
  if (protectedAs != LUA_TNIL) {
    std::string name = protectedAs == LUA_TSTRING ? lua_tostring(L, -1) : "table";
    lua_pop(L, 1);
    return "<" + name + ">";
  }
  const lua_Integer n = static_cast<lua_Integer>(lua_rawlen(L, index));
  std::vector<std::string> parts;
  for (lua_Integer i = 1; i <= n && static_cast<int>(parts.size()) < kMaxEntries; ++i) {
    lua_rawgeti(L, index, i);
    parts.push_back(format(L, -1, depth + 1, true));
    lua_pop(L, 1);
  }
  std::vector<std::pair<std::string, std::string>> keyed;
  lua_pushnil(L);
  while (lua_next(L, index) != 0) {
    const bool inArray = lua_isinteger(L, -2) && lua_tointeger(L, -2) >= 1 && lua_tointeger(L, -2) <= n;
    if (!inArray) {
      std::string key;
      if (lua_type(L, -2) == LUA_TSTRING) {
        key = lua_tostring(L, -2);
        if (!isIdentifier(key)) key = "[\"" + key + "\"]";
      } else {
        lua_pushvalue(L, -2);
        key = "[" + format(L, -1, kMaxDepth, true) + "]";
        lua_pop(L, 1);
      }
      keyed.emplace_back(key, format(L, -1, depth + 1, true));
    }
    lua_pop(L, 1);
  }
  std::sort(keyed.begin(), keyed.end());
  for (const auto& [k, v] : keyed) {
    if (static_cast<int>(parts.size()) >= kMaxEntries) break;
    parts.push_back(k + " = " + v);
  }
  const bool more = static_cast<lua_Integer>(parts.size()) < n + static_cast<lua_Integer>(keyed.size());
  std::string out = "{";
  for (std::size_t i = 0; i < parts.size(); ++i) out += (i ? ", " : "") + parts[i];
  if (more) out += ", ...";
  return out + "}";
}

std::string format(lua_State* L, int index, int depth, bool nested) {
  index = lua_absindex(L, index);
  switch (lua_type(L, index)) {
    case LUA_TNUMBER:
      if (nested) return formatNumber(L, index);
      break;  // alone, as Lua writes it (15.0, 0.3)
    case LUA_TSTRING: {
      std::string s = lua_tostring(L, index);
      return nested ? "\"" + s + "\"" : s;
    }
    case LUA_TTABLE:
      if (luaL_getmetafield(L, index, "__tostring") != LUA_TNIL) {
        lua_pop(L, 1);
        break;
      }
      return formatTable(L, index, depth);
    default:
      break;
  }
  size_t len = 0;
  const char* s = luaL_tolstring(L, index, &len);
  std::string out(s, len);
  lua_pop(L, 1);
  return out;
}

}  // namespace

std::string formatLuaValue(lua_State* L, int index) { return format(L, index, 0, false); }

std::string formatMessageNumber(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace crawlsim
