#include "TimerApi.h"

#include <lauxlib.h>
#include <lua.h>

#include <algorithm>
#include <cmath>

#include "BindingSupport.h"
#include "ScenarioApi.h"

namespace crawlsim {
namespace {

// at(t, fn): fn runs once when simulated time reaches t.
int l_at(lua_State* L) {
  auto& a = api(L);
  double t = luaL_checknumber(L, 1);
  luaL_checktype(L, 2, LUA_TFUNCTION);
  if (!std::isfinite(t) || t < 0) return luaL_error(L, "at(t, fn): t must be a finite time >= 0 s, got %f", t);
  lua_pushvalue(L, 2);
  int ref = luaL_ref(L, LUA_REGISTRYINDEX);
  a.addTimer(t, 0, ref);
  return 0;
}

// every(dt, fn): fn runs at dt, 2 dt, ... from now.
int l_every(lua_State* L) {
  auto& a = api(L);
  double dt = luaL_checknumber(L, 1);
  luaL_checktype(L, 2, LUA_TFUNCTION);
  if (!std::isfinite(dt) || dt < 1e-4) return luaL_error(L, "every(dt, fn): dt must be >= 0.0001 s, got %f", dt);
  lua_pushvalue(L, 2);
  int ref = luaL_ref(L, LUA_REGISTRYINDEX);
  a.addTimer(a.currentTime() + dt, dt, ref);
  return 0;
}

}  // namespace

void installTimerApi(lua_State* L, ScenarioApi& api) {
  setApiGlobal(L, api, "at", l_at);
  setApiGlobal(L, api, "every", l_every);
}

void ScenarioApi::addTimer(double first, double period, int ref) {
  Timer t;
  t.first = t.next = first;
  t.period = period;
  t.ref = ref;
  t.seq = run_.seq++;
  run_.timers.push_back(t);
  run_.next_due = std::min(run_.next_due, first);
}

void ScenarioApi::runDue() {
  const double now = currentTime() + 1e-9;
  if (now < run_.next_due) return;
  lua_State* L = lua_.get();
  for (;;) {
    // Earliest due timer, ties by creation order: deterministic.
    int best = -1;
    for (std::size_t i = 0; i < run_.timers.size(); ++i) {
      if (run_.timers[i].next > now) continue;
      if (best < 0 || run_.timers[i].next < run_.timers[best].next ||
          (run_.timers[i].next == run_.timers[best].next && run_.timers[i].seq < run_.timers[best].seq))
        best = static_cast<int>(i);
    }
    if (best < 0) break;
    Timer t = run_.timers[best];
    if (t.period > 0) {
      run_.timers[best].count++;
      run_.timers[best].next = t.first + static_cast<double>(run_.timers[best].count) * t.period;
    } else {
      run_.timers.erase(run_.timers.begin() + best);
    }
    lua_rawgeti(L, LUA_REGISTRYINDEX, t.ref);  // kept: a restored state may fire it again
    lua_.protectedCall(0, 0, "", currentTime());
  }
  run_.next_due = 1e300;
  for (const auto& t : run_.timers) run_.next_due = std::min(run_.next_due, t.next);
}

}  // namespace crawlsim
