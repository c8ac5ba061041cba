#include "TableReader.h"

#include <lauxlib.h>
#include <lua.h>

#include <algorithm>
#include <cmath>

namespace crawlsim {

std::size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0u : 1u)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::string nearestName(const std::string& name, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t bestD = 1000;
  for (const auto& c : candidates) {
    std::size_t d = editDistance(name, c);
    if (d < bestD) {
      bestD = d;
      best = c;
    }
  }
  return bestD <= std::max<std::size_t>(2, name.size() / 2) ? best : "";
}

TableReader::TableReader(lua_State* L, int idx, std::string where, std::string path)
    : L_(L), idx_(lua_absindex(L, idx)), where_(std::move(where)), path_(std::move(path)) {
  if (!lua_istable(L_, idx_))
    throw LuaError(where_ + ": " + (path_.empty() ? std::string("expected a table") :
                                    "field '" + path_ + "' must be a table"));
}

std::string TableReader::fieldPath(const char* key) const {
  return path_.empty() ? std::string(key) : path_ + "." + key;
}

void TableReader::fail(const char* key, const std::string& what) const {
  throw LuaError(where_ + ": field '" + fieldPath(key) + "' " + what);
}

int TableReader::pushField(const char* key) {
  known_.emplace_back(key);
  return lua_getfield(L_, idx_, key);
}

bool TableReader::has(const char* key) {
  int t = pushField(key);
  lua_pop(L_, 1);
  return t != LUA_TNIL;
}

// An unread key of this table one or two edits away from `key` (a typo of it), or "".
std::string TableReader::nearMiss(const char* key) const {
  const std::string want = key;
  if (want.size() <= 3) return "";  // kp / kd: too short to call anything a typo
  std::string best;
  std::size_t bestD = 3;
  lua_pushnil(L_);
  while (lua_next(L_, idx_) != 0) {
    lua_pop(L_, 1);
    if (lua_type(L_, -1) != LUA_TSTRING) continue;
    const std::string k = lua_tostring(L_, -1);
    if (std::find(known_.begin(), known_.end(), k) != known_.end()) continue;
    const std::size_t d = editDistance(k, want);
    if (d < bestD) bestD = d, best = k;
  }
  return best;
}

void TableReader::failMissing(const char* key) const {
  const std::string typo = nearMiss(key);
  if (typo.empty()) fail(key, "is missing");
  fail(key, "is missing; unknown field '" + fieldPath(typo.c_str()) + "' found (did you mean '" +
                fieldPath(key) + "'?)");
}

double TableReader::number(const char* key) {
  int t = pushField(key);
  if (t == LUA_TNIL) {
    lua_pop(L_, 1);
    if (missing_.empty()) missing_ = key;
    return std::nan("");
  }
  if (t != LUA_TNUMBER) {
    std::string tn = lua_typename(L_, t);
    lua_pop(L_, 1);
    fail(key, "must be a number, got " + tn);
  }
  double v = lua_tonumber(L_, -1);
  lua_pop(L_, 1);
  if (!std::isfinite(v)) fail(key, "must be finite, got " + std::to_string(v));
  return v;
}

double TableReader::number(const char* key, double fallback) {
  if (!has(key)) return fallback;
  return number(key);
}

std::string TableReader::string(const char* key, const std::string& fallback) {
  int t = pushField(key);
  if (t == LUA_TNIL) {
    lua_pop(L_, 1);
    return fallback;
  }
  if (t != LUA_TSTRING) {
    std::string tn = lua_typename(L_, t);
    lua_pop(L_, 1);
    fail(key, "must be a string, got " + tn);
  }
  std::string s = lua_tostring(L_, -1);
  lua_pop(L_, 1);
  return s;
}

TableReader TableReader::sub(const char* key) {
  int t = pushField(key);
  if (t == LUA_TNIL) {
    lua_pop(L_, 1);
    failMissing(key);
  }
  if (t != LUA_TTABLE) {
    lua_pop(L_, 1);
    fail(key, "must be a table");
  }
  // The sub-table stays on the stack while it is read; make room for nested ones.
  if (!lua_checkstack(L_, 4)) fail(key, "is nested too deeply");
  int absIdx = lua_gettop(L_);
  TableReader r(L_, absIdx, where_, fieldPath(key));
  return r;
}

void TableReader::rejectUnknown() {
  lua_pushnil(L_);
  while (lua_next(L_, idx_) != 0) {
    lua_pop(L_, 1);
    std::string k = lua_type(L_, -1) == LUA_TSTRING ? lua_tostring(L_, -1) : "(non-string key)";
    if (std::find(known_.begin(), known_.end(), k) == known_.end()) {
      lua_pop(L_, 1);
      std::string hint = nearestName(k, known_);
      throw LuaError(where_ + ": unknown field '" + fieldPath(k.c_str()) + "'" +
                     (hint.empty() ? std::string() : " (did you mean '" + fieldPath(hint.c_str()) + "'?)"));
    }
  }
  if (!missing_.empty()) failMissing(missing_.c_str());
}

}  // namespace crawlsim
