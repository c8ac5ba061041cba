#include "ScenarioApi.h"

#include <lauxlib.h>
#include <lua.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "ApiNames.h"
#include "ModelLoader.h"
#include "TableReader.h"
#include "params/ParamRegistry.h"
#include "sim/Simulation.h"

namespace crawlsim {
namespace {

ScenarioApi& api(lua_State* L) {
  return *static_cast<ScenarioApi*>(lua_touserdata(L, lua_upvalueindex(1)));
}

std::string fmtNumber(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// scenario{ name=, duration=, seed=, model=, log_dt=, step= }
int l_scenario(lua_State* L) {
  auto& a = api(L);
  if (a.simulation())
    return luaL_error(L, "scenario{} sets up a run: call it at the top level of a scenario file, not once the run started");
  luaL_checktype(L, 1, LUA_TTABLE);
  auto& c = a.config();
  try {
    TableReader t(L, 1, "scenario{}");
    c.name = t.string("name", c.name);
    c.duration = t.number("duration", c.duration);
    double seed = t.number("seed", static_cast<double>(c.seed));
    c.model = t.string("model", c.model);
    c.log_dt = t.number("log_dt", c.log_dt);
    c.step = t.number("step", c.step);
    t.string("description", "");
    t.rejectUnknown();
    if (c.duration <= 0 || c.duration > 3600) t.fail("duration", "must be in (0, 3600] s, got " + fmtNumber(c.duration));
    if (seed < 0 || seed != std::floor(seed) || seed > 9.007e15) t.fail("seed", "must be a non-negative integer");
    c.seed = static_cast<std::uint64_t>(seed);
    if (!a.seedOverride()) sandboxOf(L).seedRandom(c.seed);
    if (c.log_dt < 0.001 || c.log_dt > 10) t.fail("log_dt", "must be in [0.001, 10] s");
    if (c.step < 1e-5 || c.step > 0.005) t.fail("step", "must be in [1e-05, 0.005] s");
    if (c.name.empty()) t.fail("name", "must not be empty");
    if (const std::string why = checkModelName(c.model, c.file); !why.empty()) t.fail("model", why);
  } catch (const LuaError& e) {
    return luaL_error(L, "%s", e.what());
  }
  return 0;
}

// mark{ id=, x=, y=, radius=0.03, hand="left"|"right", from=0 }
int l_mark(lua_State* L) {
  auto& a = api(L);
  if (a.inRule()) return luaL_error(L, "mark{} cannot be called inside a decision rule (use at() or on())");
  luaL_checktype(L, 1, LUA_TTABLE);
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
    if (m.radius <= 0 || m.radius > 0.5) t.fail("radius", "must be in (0, 0.5] m, got " + fmtNumber(m.radius));
    if (!std::isfinite(from) || from < 0) t.fail("from", "must be a finite time >= 0 s, got " + fmtNumber(from));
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

int l_param_index(lua_State* L) {
  auto& a = api(L);
  const char* group = lua_tostring(L, lua_upvalueindex(2));
  const ParamSpec* spec = lookupParam(L, group);
  lua_pushnumber(L, spec->ref(a.params()));
  return 1;
}

int l_param_newindex(lua_State* L) {
  auto& a = api(L);
  const char* group = lua_tostring(L, lua_upvalueindex(2));
  const ParamSpec* spec = lookupParam(L, group);
  double v = 0;
  if (spec->integral && lua_isboolean(L, 3)) {
    v = lua_toboolean(L, 3) ? 1 : 0;
  } else if (lua_type(L, 3) == LUA_TNUMBER) {
    v = lua_tonumber(L, 3);
  } else {
    return luaL_error(L, "%s.%s must be a number in [%f, %f] %s, got %s", group, spec->name.c_str(), spec->min, spec->max,
                      spec->unit.c_str(), luaL_typename(L, 3));
  }
  std::string err = setParam(a.params(), *spec, v);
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
  lua_pushnumber(L, findParam(group, names[i])->ref(api(L).params()));
  return 2;
}

int l_param_pairs(lua_State* L) {
  lua_pushvalue(L, lua_upvalueindex(3));  // next function
  lua_pushvalue(L, 1);
  lua_pushnil(L);
  return 3;
}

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
  auto* sim = api(L).simulation();
  const std::string name = luaL_checkstring(L, 1);
  for (int l = 0; l < kNumLimbs; ++l) {
    if (kLimbNames[l] != name) continue;
    const OscillatorState o = sim ? sim->controller().getCpgState()[l] : OscillatorState{};
    lua_createtable(L, 0, 4);
    lua_pushnumber(L, o.x), lua_setfield(L, -2, "x");
    lua_pushnumber(L, o.y), lua_setfield(L, -2, "y");
    lua_pushnumber(L, sim ? sim->controller().calcPhase(limbAt(l)) : 0.0), lua_setfield(L, -2, "phase");
    lua_pushboolean(L, Cpg::inStance(o)), lua_setfield(L, -2, "stance");
    return 1;
  }
  return luaL_error(L, "sim.limb: unknown limb '%s' (left_arm, right_arm, left_leg, right_leg)", name.c_str());
}

// sim.hand(name) -> {x, y, z, contact, force}: hand contact centre (ground frame) and contact.
int l_sim_hand(lua_State* L) {
  auto* sim = api(L).simulation();
  const std::string name = luaL_checkstring(L, 1);
  if (name != "left" && name != "right") return luaL_error(L, "sim.hand: hand must be \"left\" or \"right\", got '%s'", name.c_str());
  const int h = name == "left" ? 0 : 1;
  lua_createtable(L, 0, 5);
  if (sim) {
    const auto& s = sim->getSensors();
    lua_pushnumber(L, s.hand_position[h].x()), lua_setfield(L, -2, "x");
    lua_pushnumber(L, s.hand_position[h].y()), lua_setfield(L, -2, "y");
    lua_pushnumber(L, s.hand_position[h].z()), lua_setfield(L, -2, "z");
    lua_pushboolean(L, s.contact[h].touching), lua_setfield(L, -2, "contact");
    lua_pushnumber(L, s.contact[h].normal_force), lua_setfield(L, -2, "force");
  }
  return 1;
}

int l_sim_torso(lua_State* L) {
  auto* sim = api(L).simulation();
  lua_createtable(L, 0, 3);
  const double p[3] = {sim ? sim->getSensors().torso_position.x() : 0.0, sim ? sim->getSensors().torso_position.y() : 0.0,
                       sim ? sim->getSensors().torso_position.z() : 0.0};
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
  const std::vector<Mark>& marks = a.simulation() ? a.simulation()->controller().decision().marks() : a.pendingMarks();
  for (const auto& m : marks) {
    if (m.id != id) continue;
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
  auto* sim = api(L).simulation();
  lua_pushboolean(L, sim && sim->metrics().fell());
  return 1;
}

int l_sim_distance(lua_State* L) {
  auto* sim = api(L).simulation();
  lua_pushnumber(L, sim ? sim->metrics().distance() : 0.0);
  return 1;
}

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
      e.text = "mark " + e.mark + " reached within " + fmtNumber(e.value) + " m";
      break;
    case K::NoFall:
      e.text = "no fall";
      break;
    case K::SpeedAtLeast:
      e.value = luaL_checknumber(L, 1);
      e.text = "mean speed >= " + fmtNumber(e.value) + " m/s";
      break;
    case K::DistanceAtLeast:
      e.value = luaL_checknumber(L, 1);
      e.text = "distance >= " + fmtNumber(e.value) + " m";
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

int ruleIndexOf(lua_State* L, const std::string& key) {
  const auto& names = ScenarioApi::ruleNames();
  for (int i = 0; i < ScenarioApi::kNumRules; ++i)
    if (key == names[i]) return i;
  std::vector<std::string> known(names.begin(), names.end());
  std::string hint = nearestName(key, known);
  return luaL_error(L, "unknown rule rules.%s%s (known: can_start_reach, choose_hand, is_reachable, release)", key.c_str(),
                    hint.empty() ? "" : (" (did you mean rules." + hint + "?)").c_str());
}

// rules.NAME -> the Lua function that replaced the rule, or nil (the default).
int l_rules_index(lua_State* L) {
  auto& a = api(L);
  const int r = ruleIndexOf(L, luaL_checkstring(L, 2));
  if (a.ruleRef(r) == LUA_NOREF) lua_pushnil(L);
  else lua_rawgeti(L, LUA_REGISTRYINDEX, a.ruleRef(r));
  return 1;
}

// rules.NAME = fn | nil
int l_rules_newindex(lua_State* L) {
  auto& a = api(L);
  const char* key = luaL_checkstring(L, 2);
  const int r = ruleIndexOf(L, key);
  if (lua_isnil(L, 3)) {
    a.setRule(r, LUA_NOREF);
    return 0;
  }
  if (lua_type(L, 3) != LUA_TFUNCTION)
    return luaL_error(L, "rules.%s must be a function or nil (the default rule), got %s", key, luaL_typename(L, 3));
  lua_pushvalue(L, 3);
  a.setRule(r, luaL_ref(L, LUA_REGISTRYINDEX));
  return 0;
}

int l_readonly(lua_State* L) {
  return luaL_error(L, "sim.%s is read-only", luaL_checkstring(L, 2));
}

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

ScenarioApi::ScenarioApi(LuaSandbox& lua, ControllerParams& params) : lua_(lua), params_(params) {
  run_.rule_refs.fill(LUA_NOREF);
  installGlobals();
}

ScenarioApi::~ScenarioApi() = default;

void ScenarioApi::installGlobals() {
  lua_State* L = lua_.get();
  const std::pair<const char*, lua_CFunction> fns[] = {
      {"scenario", l_scenario}, {"mark", l_mark}, {"at", l_at}, {"every", l_every}, {"on", l_on},
      {"remove_mark", l_remove_mark}};
  for (auto [name, fn] : fns) {
    requireApiName(name);
    lua_pushlightuserdata(L, this);
    lua_pushcclosure(L, fn, 1);
    lua_setglobal(L, name);
  }
  for (const auto& g : paramGroups()) {
    requireApiName(g);
    installParamTable(g);
  }
  // sim
  lua_newtable(L);
  lua_newtable(L);
  lua_pushlightuserdata(L, this);
  lua_pushcclosure(L, l_sim_index, 1);
  lua_setfield(L, -2, "__index");
  lua_pushcfunction(L, l_readonly);
  lua_setfield(L, -2, "__newindex");
  lua_pushstring(L, "sim");
  lua_setfield(L, -2, "__metatable");
  lua_setmetatable(L, -2);
  lua_setglobal(L, "sim");
  lua_newtable(L);  // sim's functions, looked up by l_sim_index
  const std::pair<const char*, lua_CFunction> simFns[] = {
      {"torso", l_sim_torso}, {"limb", l_sim_limb}, {"hand", l_sim_hand}, {"mark", l_sim_mark}, {"fell", l_sim_fell}, {"distance", l_sim_distance},
      {"events", l_sim_events}};
  for (auto [name, fn] : simFns) {
    requireApiName(std::string("sim.") + name);
    lua_pushlightuserdata(L, this);
    lua_pushcclosure(L, fn, 1);
    lua_setfield(L, -2, name);
  }
  lua_setfield(L, LUA_REGISTRYINDEX, "crawlsim.simfns");
  // expect.*
  lua_newtable(L);
  const std::pair<const char*, ExpectSpec::Kind> kinds[] = {{"reached", ExpectSpec::Kind::Reached},
                                                          {"no_fall", ExpectSpec::Kind::NoFall},
                                                          {"speed_at_least", ExpectSpec::Kind::SpeedAtLeast},
                                                          {"distance_at_least", ExpectSpec::Kind::DistanceAtLeast},
                                                          {"that", ExpectSpec::Kind::Predicate}};
  for (auto [name, kind] : kinds) {
    requireApiName(std::string("expect.") + name);
    lua_pushlightuserdata(L, this);
    lua_pushinteger(L, static_cast<int>(kind));
    lua_pushcclosure(L, l_expect, 2);
    lua_setfield(L, -2, name);
  }
  lua_setglobal(L, "expect");
  // rules: replaceable decision rules
  lua_newtable(L);
  lua_newtable(L);
  lua_pushlightuserdata(L, this);
  lua_pushcclosure(L, l_rules_index, 1);
  lua_setfield(L, -2, "__index");
  lua_pushlightuserdata(L, this);
  lua_pushcclosure(L, l_rules_newindex, 1);
  lua_setfield(L, -2, "__newindex");
  lua_pushstring(L, "rules");
  lua_setfield(L, -2, "__metatable");
  lua_setmetatable(L, -2);
  lua_setglobal(L, "rules");
  protectGlobals();
}

void ScenarioApi::protectGlobals() {
  lua_State* L = lua_.get();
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

std::vector<Expectation> ScenarioApi::evaluateExpectations(bool ran_to_end) {
  std::vector<Expectation> out;
  using K = ExpectSpec::Kind;
  for (const auto& e : run_.expects) {
    Expectation r{e.text, false, ""};
    if (!sim_) {
      r.detail = "the run did not start";
      out.push_back(r);
      continue;
    }
    const auto& met = sim_->metrics();
    switch (e.kind) {
      case K::Reached: {
        const Mark* found = nullptr;
        for (const auto& m : sim_->controller().decision().marks())
          if (m.id == e.mark) found = &m;
        if (!found) {
          r.detail = "no mark with id '" + e.mark + "'";
        } else if (!found->reached) {
          r.detail = found->attempts ? "not reached (" + std::to_string(found->attempts) + " attempts)" : "never reached for";
        } else {
          r.passed = found->error_m && *found->error_m <= e.value;
          r.detail = "error " + fmtNumber(found->error_m.value_or(-1)) + " m";
        }
        break;
      }
      case K::NoFall:
        r.passed = !met.fell();
        if (met.fell()) r.detail = "fell at t=" + fmtNumber(*met.fallTime()) + " s: " + met.fallReason();
        break;
      case K::SpeedAtLeast: {
        const double v = sim_->getTime() > 0 ? met.distance() / sim_->getTime() : 0;
        r.passed = v >= e.value;
        r.detail = "mean speed " + fmtNumber(v) + " m/s";
        break;
      }
      case K::DistanceAtLeast:
        r.passed = met.distance() >= e.value;
        r.detail = "distance " + fmtNumber(met.distance()) + " m";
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

void ScenarioApi::installParamTable(const std::string& group) {
  lua_State* L = lua_.get();
  lua_newtable(L);  // proxy (always empty)
  lua_newtable(L);  // metatable
  lua_pushlightuserdata(L, this);
  lua_pushstring(L, group.c_str());
  lua_pushcclosure(L, l_param_index, 2);
  lua_setfield(L, -2, "__index");
  lua_pushlightuserdata(L, this);
  lua_pushstring(L, group.c_str());
  lua_pushcclosure(L, l_param_newindex, 2);
  lua_setfield(L, -2, "__newindex");
  lua_pushlightuserdata(L, this);
  lua_pushstring(L, group.c_str());
  lua_pushlightuserdata(L, this);
  lua_pushstring(L, group.c_str());
  lua_pushcclosure(L, l_param_pairs_next, 2);
  lua_pushcclosure(L, l_param_pairs, 3);
  lua_setfield(L, -2, "__pairs");
  lua_pushstring(L, group.c_str());
  lua_setfield(L, -2, "__metatable");
  lua_setmetatable(L, -2);
  lua_setglobal(L, group.c_str());
}

void ScenarioApi::load(const std::string& path) {
  config_.file = path;
  if (config_.name.empty()) {
    std::string stem = path.substr(path.find_last_of('/') + 1);
    if (stem.size() > 4 && stem.substr(stem.size() - 4) == ".lua") stem.resize(stem.size() - 4);
    config_.name = stem;
  }
  loading_ = true;
  try {
    lua_.runFile(path, 0);
  } catch (...) {
    loading_ = false;
    throw;
  }
  loading_ = false;
}

double ScenarioApi::currentTime() const { return sim_ ? sim_->getTime() : 0.0; }

void ScenarioApi::attach(Simulation* sim) {
  sim_ = sim;
  if (sim_) {
    for (const auto& m : pending_marks_) sim_->controller().decision().addMark(m);
    installRules();
  }
}

void ScenarioApi::addMark(const Mark& in, double from) {
  Mark m = in;
  const std::size_t n = sim_ ? sim_->controller().decision().marks().size() : pending_marks_.size();
  if (m.id.empty()) m.id = "m" + std::to_string(n + 1);
  // Ids are looked up in a hash (MarkIndex), not by a scan: laying n marks costs O(n).
  bool taken = false;
  if (sim_) {
    taken = sim_->controller().decision().findMark(m.id) >= 0;
  } else {
    pending_index_.sync(pending_marks_);
    taken = pending_index_.findId(m.id) >= 0;
  }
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
  if (sim_) sim_->controller().decision().addMark(m);
  else pending_marks_.push_back(m);
}

void ScenarioApi::enterDueMarks() {
  const double now = currentTime() + 1e-9;
  if (!sim_ || now < run_.timed_next) return;
  std::vector<Mark> later;
  std::vector<double> laterFrom;
  double next = 1e300;
  for (std::size_t i = 0; i < run_.timed_marks.size(); ++i) {
    if (run_.timed_from[i] <= now) {
      sim_->controller().decision().addMark(run_.timed_marks[i]);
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
  if (sim_) return sim_->controller().decision().removeMark(id);
  for (auto it = pending_marks_.begin(); it != pending_marks_.end(); ++it)
    if (it->id == id) {
      pending_marks_.erase(it);
      return true;
    }
  return false;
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

namespace {

void pushMarkTable(lua_State* L, const Mark& m) {
  lua_createtable(L, 0, 5);
  lua_pushstring(L, m.id.c_str()), lua_setfield(L, -2, "id");
  lua_pushnumber(L, m.x), lua_setfield(L, -2, "x");
  lua_pushnumber(L, m.y), lua_setfield(L, -2, "y");
  lua_pushnumber(L, m.radius), lua_setfield(L, -2, "radius");
  if (m.hand) lua_pushstring(L, std::string(handName(*m.hand)).c_str()), lua_setfield(L, -2, "hand");
}

void pushHand(lua_State* L, Hand h) { lua_pushstring(L, std::string(handName(h)).c_str()); }

// A boolean rule's result: true/false, or nil = ask the default rule.
std::optional<bool> popBoolResult(lua_State* L, double t, const char* rule) {
  std::optional<bool> out;
  if (lua_isboolean(L, -1)) {
    out = lua_toboolean(L, -1) != 0;
  } else if (!lua_isnil(L, -1)) {
    const std::string type = luaL_typename(L, -1);
    lua_pop(L, 1);
    throw LuaError(formatTimeContext(std::string("rules.") + rule, t) + ": rules." + rule + " must return a boolean (or nil for the default rule), got " + type);
  }
  lua_pop(L, 1);
  return out;
}

}  // namespace

const std::vector<std::string>& ScenarioApi::eventNames() {
  static const std::vector<std::string> names = {"stance",  "swing",   "reach_start", "touchdown",
                                                 "reached", "released", "skipped_unsafe", "missed", "fall"};
  return names;
}

const std::array<const char*, ScenarioApi::kNumRules>& ScenarioApi::ruleNames() {
  static const std::array<const char*, kNumRules> names = {"can_start_reach", "choose_hand", "is_reachable", "release"};
  return names;
}

void ScenarioApi::setRule(int rule, int ref) {
  run_.rule_refs[rule] = ref;  // the old function stays referenced: a restored state may use it
  if (sim_ && rule == kRelease) sim_->controller().decision().release_before_reached = ref != LUA_NOREF;
}

std::optional<double> ScenarioApi::releasedAt(const std::string& mark) const {
  auto it = run_.released_s.find(mark);
  if (it == run_.released_s.end()) return std::nullopt;
  return it->second;
}

void ScenarioApi::callRule(int nargs, const char* what, double t) {
  in_rule_ = true;
  try {
    lua_.protectedCall(nargs, 1, what, t);
  } catch (...) {
    in_rule_ = false;
    throw;
  }
  in_rule_ = false;
}

void ScenarioApi::installRules() {
  using Ctx = DecisionLayer::Context;
  DecisionLayer& d = sim_->controller().decision();
  d.release_before_reached = run_.rule_refs[kRelease] != LUA_NOREF;
  auto defCan = d.canStartReach;
  auto defChoose = d.chooseHand;
  auto defReachable = d.isReachable;
  auto defRelease = d.shouldRelease;
  d.canStartReach = [this, defCan, &d](const Ctx& ctx, Hand h) {
    const int ref = run_.rule_refs[kCanStartReach];
    if (ref == LUA_NOREF) return defCan(ctx, h);
    lua_State* L = lua_.get();
    lua_rawgeti(L, LUA_REGISTRYINDEX, ref);
    pushHand(L, h);
    lua_pushnumber(L, d.calcSwingProgress(ctx, h));
    callRule(2, "rules.can_start_reach", ctx.t);
    auto r = popBoolResult(L, ctx.t, "can_start_reach");
    return r ? *r : defCan(ctx, h);
  };
  d.chooseHand = [this, defChoose](const Ctx& ctx, const Mark& m) {
    const int ref = run_.rule_refs[kChooseHand];
    if (ref == LUA_NOREF) return defChoose(ctx, m);
    lua_State* L = lua_.get();
    lua_rawgeti(L, LUA_REGISTRYINDEX, ref);
    pushMarkTable(L, m);
    callRule(1, "rules.choose_hand", ctx.t);
    if (lua_isnil(L, -1)) {
      lua_pop(L, 1);
      return defChoose(ctx, m);
    }
    const char* s = lua_type(L, -1) == LUA_TSTRING ? lua_tostring(L, -1) : nullptr;
    const std::string v = s ? s : "";
    const std::string type = luaL_typename(L, -1);
    lua_pop(L, 1);
    if (v == "left") return Hand::Left;
    if (v == "right") return Hand::Right;
    throw LuaError(formatTimeContext("rules.choose_hand", ctx.t) + ": rules.choose_hand must return \"left\", \"right\" or nil (the default rule), got " +
                   (s ? "\"" + v + "\"" : type));
  };
  d.isReachable = [this, defReachable](const Ctx& ctx, const Mark& m, Hand h) {
    const int ref = run_.rule_refs[kIsReachable];
    if (ref == LUA_NOREF) return defReachable(ctx, m, h);
    lua_State* L = lua_.get();
    lua_rawgeti(L, LUA_REGISTRYINDEX, ref);
    pushMarkTable(L, m);
    pushHand(L, h);
    callRule(2, "rules.is_reachable", ctx.t);
    auto r = popBoolResult(L, ctx.t, "is_reachable");
    return r ? *r : defReachable(ctx, m, h);
  };
  d.shouldRelease = [this, defRelease](const Ctx& ctx, const Mark& m, Hand h, const DecisionLayer::HandTask& task) {
    const int ref = run_.rule_refs[kRelease];
    if (ref == LUA_NOREF) return defRelease(ctx, m, h, task);
    lua_State* L = lua_.get();
    lua_rawgeti(L, LUA_REGISTRYINDEX, ref);
    pushMarkTable(L, m);
    pushHand(L, h);
    lua_pushnumber(L, task.contact_time);
    callRule(3, "rules.release", ctx.t);
    auto r = popBoolResult(L, ctx.t, "release");
    if (r) return *r;
    return m.reached && defRelease(ctx, m, h, task);  // the default only once reached
  };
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

void ScenarioApi::onStart(const Simulation&) {
  runDue();
  enterDueMarks();
}

void ScenarioApi::onStep(const Simulation&, const std::vector<ReachEvent>& evs) {
  dispatchEvents(evs);
  runDue();
  enterDueMarks();
}

void ScenarioApi::dispatchEvents(const std::vector<ReachEvent>& evs) {
  for (const auto& e : evs) {
    run_.events.push_back(e);
    if (e.kind == ReachEvent::Kind::Released) run_.released_s[e.mark] = e.t;
  }
  if (!sim_) return;
  for (const auto& e : evs) {
    callHandlers(toString(e.kind), [&e](lua_State* L) {
      lua_pushstring(L, e.mark.c_str());
      pushHand(L, e.hand);
      lua_pushnumber(L, e.error_m);
      return 3;
    });
  }
  const CpgState& cs = sim_->controller().getCpgState();
  for (int i = 0; i < kNumLimbs; ++i) {
    const bool stance = Cpg::inStance(cs[i]);
    const bool changed = run_.stance_known && stance != run_.was_stance[i];
    run_.was_stance[i] = stance;
    if (!changed) continue;
    callHandlers(stance ? "stance" : "swing", [i](lua_State* L) {
      lua_pushstring(L, std::string(kLimbNames[i]).c_str());
      return 1;
    });
  }
  run_.stance_known = true;
  const auto& met = sim_->metrics();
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
