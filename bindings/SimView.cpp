#include "SimView.h"

#include <lauxlib.h>
#include <lua.h>

#include <string>
#include <vector>

#include "BindingSupport.h"
#include "ScenarioApi.h"
#include "TableReader.h"

namespace crawlsim {
namespace {

// sim.time and friends (read-only).
int l_sim_index(lua_State* L) {
  auto& a = api(L);
  std::string key = luaL_checkstring(L, 2);
  if (key == "time") {
    lua_pushnumber(L, a.currentTime());
    return 1;
  }
  lua_getfield(L, LUA_REGISTRYINDEX, "crawlsim.simfns");
  if (lua_getfield(L, -1, key.c_str()) != LUA_TNIL) return 1;
  lua_pop(L, 1);
  // The names this state has: sim.time and every registered function (the REPL adds some).
  std::vector<std::string> known = {"time"};
  for (const auto& name : apiMembers("sim", true)) {
    if (lua_getfield(L, -1, name.c_str()) != LUA_TNIL) known.push_back(name);
    lua_pop(L, 1);
  }
  std::string list;
  for (const auto& n : known) list += (list.empty() ? "" : ", ") + n;
  const std::string hint = nearestName(key, known);
  return luaL_error(L, "unknown field sim.%s%s (known: %s)", key.c_str(),
                    hint.empty() ? "" : (" (did you mean sim." + hint + "?)").c_str(), list.c_str());
}

// sim.torso() -> {x, y, z}; sim.mark(id) -> table or nil; sim.fell(); sim.distance()
// sim.limb(name) -> {x, y, phase, stance}: the limb's oscillator state (eqs. 1-2) and phase.
int l_sim_limb(lua_State* L) {
  const ScenarioPort& run = api(L).port();
  const std::string name = luaL_checkstring(L, 1);
  for (int l = 0; l < kNumLimbs; ++l) {
    if (kLimbNames[l] != name) continue;
    const OscillatorState o = run.isRunning() ? run.getOscillator(limbAt(l)) : OscillatorState{};
    lua_createtable(L, 0, 4);
    lua_pushnumber(L, o.x), lua_setfield(L, -2, "x");
    lua_pushnumber(L, o.y), lua_setfield(L, -2, "y");
    lua_pushnumber(L, run.isRunning() ? run.calcPhase(limbAt(l)) : 0.0), lua_setfield(L, -2, "phase");
    lua_pushboolean(L, Cpg::inStance(o)), lua_setfield(L, -2, "stance");
    return 1;
  }
  return luaL_error(L, "sim.limb: unknown limb '%s' (left_arm, right_arm, left_leg, right_leg)", name.c_str());
}

// sim.hand(name) -> {x, y, z, contact, force}: hand contact centre (ground frame) and contact.
int l_sim_hand(lua_State* L) {
  const ScenarioPort& run = api(L).port();
  const std::string name = luaL_checkstring(L, 1);
  if (name != "left" && name != "right") return luaL_error(L, "sim.hand: hand must be \"left\" or \"right\", got '%s'", name.c_str());
  const int h = name == "left" ? 0 : 1;
  lua_createtable(L, 0, 5);
  if (run.isRunning()) {
    const auto& s = run.getSensors();
    lua_pushnumber(L, s.hand_position[h].x()), lua_setfield(L, -2, "x");
    lua_pushnumber(L, s.hand_position[h].y()), lua_setfield(L, -2, "y");
    lua_pushnumber(L, s.hand_position[h].z()), lua_setfield(L, -2, "z");
    lua_pushboolean(L, s.contact[h].touching), lua_setfield(L, -2, "contact");
    lua_pushnumber(L, s.contact[h].normal_force), lua_setfield(L, -2, "force");
  }
  return 1;
}

int l_sim_torso(lua_State* L) {
  const ScenarioPort& run = api(L).port();
  lua_createtable(L, 0, 3);
  const Eigen::Vector3d torso = run.isRunning() ? run.getSensors().torso_position : Eigen::Vector3d::Zero();
  const double p[3] = {torso.x(), torso.y(), torso.z()};
  const char* k[3] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) {
    lua_pushnumber(L, p[i]);
    lua_setfield(L, -2, k[i]);
  }
  return 1;
}

int l_sim_mark(lua_State* L) {
  auto& a = api(L);
  std::string id = luaL_checkstring(L, 1);
  if (const Mark* found = a.port().findMark(id)) {
    const Mark& m = *found;
    lua_createtable(L, 0, 8);
    lua_pushstring(L, m.id.c_str()), lua_setfield(L, -2, "id");
    lua_pushnumber(L, m.x), lua_setfield(L, -2, "x");
    lua_pushnumber(L, m.y), lua_setfield(L, -2, "y");
    lua_pushboolean(L, m.reached), lua_setfield(L, -2, "reached");
    lua_pushboolean(L, m.active), lua_setfield(L, -2, "active");
    if (m.used_hand) lua_pushstring(L, std::string(handName(*m.used_hand)).c_str()), lua_setfield(L, -2, "hand");
    if (m.error_m) lua_pushnumber(L, *m.error_m), lua_setfield(L, -2, "error_m");
    if (m.touchdown_s) lua_pushnumber(L, *m.touchdown_s), lua_setfield(L, -2, "touchdown_s");
    if (m.reach_start_s) lua_pushnumber(L, *m.reach_start_s), lua_setfield(L, -2, "reach_start_s");
    if (m.reached_s) lua_pushnumber(L, *m.reached_s), lua_setfield(L, -2, "reached_s");
    if (auto r = a.releasedAt(m.id)) lua_pushnumber(L, *r), lua_setfield(L, -2, "released_s");
    lua_pushnumber(L, m.radius), lua_setfield(L, -2, "radius");
    lua_pushinteger(L, m.attempts), lua_setfield(L, -2, "attempts");
    lua_pushinteger(L, m.unsafe_skips), lua_setfield(L, -2, "unsafe_skips");
    return 1;
  }
  lua_pushnil(L);
  return 1;
}

int l_sim_fell(lua_State* L) {
  const ScenarioPort& run = api(L).port();
  lua_pushboolean(L, run.isRunning() && run.getMetrics().fell());
  return 1;
}

int l_sim_distance(lua_State* L) {
  const ScenarioPort& run = api(L).port();
  lua_pushnumber(L, run.isRunning() ? run.getMetrics().distance() : 0.0);
  return 1;
}

// sim.events() -> { {t=, event=, mark=, hand=, error_m=, detail=}, ... } in order.
int l_sim_events(lua_State* L) {
  const auto& evs = api(L).events();
  lua_createtable(L, static_cast<int>(evs.size()), 0);
  lua_Integer i = 1;
  for (const auto& e : evs) {
    lua_createtable(L, 0, 6);
    lua_pushnumber(L, e.t), lua_setfield(L, -2, "t");
    lua_pushstring(L, toString(e.kind)), lua_setfield(L, -2, "event");
    lua_pushstring(L, e.mark.c_str()), lua_setfield(L, -2, "mark");
    lua_pushstring(L, std::string(handName(e.hand)).c_str()), lua_setfield(L, -2, "hand");
    lua_pushnumber(L, e.error_m), lua_setfield(L, -2, "error_m");
    lua_pushstring(L, e.detail.c_str()), lua_setfield(L, -2, "detail");
    lua_rawseti(L, -2, i++);
  }
  return 1;
}

int l_readonly(lua_State* L) {
  return luaL_error(L, "sim.%s is read-only", luaL_checkstring(L, 2));
}

}  // namespace

void installSimView(lua_State* L, ScenarioApi& api) {
  setProxyGlobal(L, api, "sim", l_sim_index, l_readonly);
  lua_newtable(L);  // sim's functions, looked up by l_sim_index
  const std::pair<const char*, lua_CFunction> simFns[] = {
      {"torso", l_sim_torso}, {"limb", l_sim_limb}, {"hand", l_sim_hand}, {"mark", l_sim_mark}, {"fell", l_sim_fell}, {"distance", l_sim_distance},
      {"events", l_sim_events}};
  for (auto [name, fn] : simFns) setApiField(L, api, "sim", name, fn);
  lua_setfield(L, LUA_REGISTRYINDEX, "crawlsim.simfns");
}

}  // namespace crawlsim
