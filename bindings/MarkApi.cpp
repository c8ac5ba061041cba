#include "MarkApi.h"

#include <lauxlib.h>
#include <lua.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <optional>
#include <string>

#include "BindingSupport.h"
#include "LuaFormat.h"
#include "ScenarioApi.h"
#include "TableReader.h"

namespace crawlsim {
namespace {

// s: the latest time a natural landing may be asked after (each call runs a plain crawl
// that long plus ScenarioPort::kNaturalLandingWindow, ~1 s of compute per 80 s).
constexpr double kMaxNaturalLandingAfter = 600;

// Whether the key of length len is `name` (bytes and length: a key with a NUL inside is
// none of them).
bool isKey(const char* key, std::size_t len, const char* name) {
  return len == std::strlen(name) && std::memcmp(key, name, len) == 0;
}

// mark{}'s table read in one pass (issue 14: a course of 100 000 marks laid from Lua loads
// in well under a second): true when it is the common case, every key one of the six
// with a value of its type, x and y there, every value valid, no metatable. Then m and
// from hold what the TableReader path reads. Anything else returns false and that path
// reads the table again, wording the error as it always has.
bool readMarkFast(lua_State* L, Mark& m, double& from) {
  if (lua_getmetatable(L, 1)) {  // fields may come from __index: lua_getfield's path
    lua_pop(L, 1);
    return false;
  }
  bool hasX = false, hasY = false, ok = true;
  lua_pushnil(L);
  while (ok && lua_next(L, 1) != 0) {  // key at -2, value at -1
    if (lua_type(L, -2) != LUA_TSTRING) {
      ok = false;
    } else {
      std::size_t len = 0;
      const char* k = lua_tolstring(L, -2, &len);
      const int type = lua_type(L, -1);
      if (type == LUA_TNUMBER) {
        const double v = lua_tonumber(L, -1);
        ok = std::isfinite(v);
        if (isKey(k, len, "x")) m.x = v, hasX = true;
        else if (isKey(k, len, "y")) m.y = v, hasY = true;
        else if (isKey(k, len, "radius")) m.radius = v;
        else if (isKey(k, len, "from")) from = v;
        else ok = false;
      } else if (type == LUA_TSTRING) {
        const char* v = lua_tostring(L, -1);  // as std::string(lua_tostring()) reads it: up to a NUL
        if (isKey(k, len, "id")) {
          m.id = v;
        } else if (isKey(k, len, "hand")) {
          if (std::strcmp(v, "left") == 0) m.hand = Hand::Left;
          else if (std::strcmp(v, "right") == 0) m.hand = Hand::Right;
          else ok = v[0] == '\0';  // "" names no hand
        } else {
          ok = false;
        }
      } else {
        ok = false;
      }
    }
    lua_pop(L, ok ? 1 : 2);  // the value; on a way out the key too
  }
  return ok && hasX && hasY && m.radius > 0 && m.radius <= 0.5 && from >= 0;
}

// mark{ id=, x=, y=, radius=0.03, hand="left"|"right", from=0 }
int l_mark(lua_State* L) {
  auto& a = api(L);
  if (a.inRule()) return luaL_error(L, "mark{} cannot be called inside a decision rule (use at() or on())");
  luaL_checktype(L, 1, LUA_TTABLE);
  {
    Mark m;
    double from = 0;
    if (readMarkFast(L, m, from)) {
      a.addMark(m, from);
      return 0;
    }
  }
  Mark m;
  double from = 0;
  try {
    TableReader t(L, 1, "mark{}");
    m.id = t.string("id", "");
    m.x = t.number("x");
    m.y = t.number("y");
    m.radius = t.number("radius", 0.03);
    std::string hand = t.string("hand", "");
    from = t.number("from", 0.0);
    t.rejectUnknown();
    if (m.radius <= 0 || m.radius > 0.5) t.fail("radius", "must be in (0, 0.5] m, got " + formatMessageNumber(m.radius));
    if (!std::isfinite(from) || from < 0) t.fail("from", "must be a finite time >= 0 s, got " + formatMessageNumber(from));
    if (hand == "left") m.hand = Hand::Left;
    else if (hand == "right") m.hand = Hand::Right;
    else if (!hand.empty()) t.fail("hand", "must be \"left\" or \"right\", got \"" + hand + "\"");
  } catch (const LuaError& e) {
    return luaL_error(L, "%s", e.what());
  }
  a.addMark(m, from);
  return 0;
}

// remove_mark(id) -> true if a mark with that id was pending or active (it becomes inactive).
int l_remove_mark(lua_State* L) {
  auto& a = api(L);
  const std::string id = luaL_checkstring(L, 1);
  if (a.inRule()) return luaL_error(L, "remove_mark() cannot be called inside a decision rule (use at() or on())");
  lua_pushboolean(L, a.removeMark(id));
  return 1;
}

// natural_landing(hand [, after=0]) -> x, y, t: where a plain crawl of this scenario (its
// model, the parameters as set so far, no marks) first puts that hand down after `after` s.
// Marks laid on natural landings take them from here, not from typed coordinates.
int l_natural_landing(lua_State* L) {
  auto& a = api(L);
  if (a.inRule()) return luaL_error(L, "natural_landing() cannot be called inside a decision rule (use at() or on())");
  const std::string hand = luaL_checkstring(L, 1);
  if (hand != "left" && hand != "right")
    return luaL_error(L, "natural_landing: hand must be \"left\" or \"right\", got \"%s\"", hand.c_str());
  const double after = luaL_optnumber(L, 2, 0.0);
  if (!std::isfinite(after) || after < 0 || after > kMaxNaturalLandingAfter)
    return luaL_error(L, "natural_landing: after must be in [0, %g] s, got %s", kMaxNaturalLandingAfter,
                      formatMessageNumber(after).c_str());
  std::optional<Touchdown> td;
  try {
    td = a.port().findNaturalLanding(hand + "_arm", after);
  } catch (const std::exception& e) {
    return luaL_error(L, "natural_landing: %s", e.what());
  }
  if (!td)
    return luaL_error(L, "natural_landing: a plain crawl put the %s hand down nowhere within %g s after t = %s s",
                      hand.c_str(), ScenarioPort::kNaturalLandingWindow, formatMessageNumber(after).c_str());
  lua_pushnumber(L, td->x);
  lua_pushnumber(L, td->y);
  lua_pushnumber(L, td->t);
  return 3;
}

}  // namespace

void installMarkApi(lua_State* L, ScenarioApi& api) {
  setApiGlobal(L, api, "mark", l_mark);
  setApiGlobal(L, api, "remove_mark", l_remove_mark);
  setApiGlobal(L, api, "natural_landing", l_natural_landing);
}

void ScenarioApi::addMark(const Mark& in, double from) {
  Mark m = in;
  const std::size_t n = port_.getMarks().size();
  if (m.id.empty()) m.id = "m" + std::to_string(n + 1);
  // Ids are looked up in a hash (MarkIndex), not by a scan: laying n marks costs O(n).
  bool taken = port_.findMark(m.id) != nullptr;
  timed_index_.sync(run_.timed_marks);
  taken = taken || timed_index_.findId(m.id) >= 0;
  if (taken) {
    lua_State* L = lua_.get();
    luaL_error(L, "mark{}: id '%s' is used twice", m.id.c_str());
  }
  if (from > currentTime() + 1e-9) {  // enters later (enterDueMarks), the same test as at()'s
    run_.timed_marks.push_back(m);
    run_.timed_from.push_back(from);
    run_.timed_next = std::min(run_.timed_next, from);
    return;
  }
  port_.addMark(m);
}

void ScenarioApi::enterDueMarks() {
  const double now = currentTime() + 1e-9;
  if (!port_.isRunning() || now < run_.timed_next) return;
  std::vector<Mark> later;
  std::vector<double> laterFrom;
  double next = 1e300;
  for (std::size_t i = 0; i < run_.timed_marks.size(); ++i) {
    if (run_.timed_from[i] <= now) {
      port_.addMark(run_.timed_marks[i]);
    } else {
      later.push_back(std::move(run_.timed_marks[i]));
      laterFrom.push_back(run_.timed_from[i]);
      next = std::min(next, run_.timed_from[i]);
    }
  }
  run_.timed_marks = std::move(later);
  run_.timed_from = std::move(laterFrom);
  run_.timed_next = next;
}

bool ScenarioApi::removeMark(const std::string& id) {
  for (std::size_t i = 0; i < run_.timed_marks.size(); ++i)  // not entered yet: it never will
    if (run_.timed_marks[i].id == id) {
      run_.timed_marks.erase(run_.timed_marks.begin() + static_cast<std::ptrdiff_t>(i));
      run_.timed_from.erase(run_.timed_from.begin() + static_cast<std::ptrdiff_t>(i));
      return true;
    }
  return port_.removeMark(id);
}

}  // namespace crawlsim
