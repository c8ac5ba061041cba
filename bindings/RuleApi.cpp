#include "RuleApi.h"

#include <lauxlib.h>
#include <lua.h>

#include <optional>
#include <string>
#include <vector>

#include "BindingSupport.h"
#include "ScenarioApi.h"
#include "TableReader.h"

namespace crawlsim {
namespace {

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

void pushMarkTable(lua_State* L, const Mark& m) {
  lua_createtable(L, 0, 5);
  lua_pushstring(L, m.id.c_str()), lua_setfield(L, -2, "id");
  lua_pushnumber(L, m.x), lua_setfield(L, -2, "x");
  lua_pushnumber(L, m.y), lua_setfield(L, -2, "y");
  lua_pushnumber(L, m.radius), lua_setfield(L, -2, "radius");
  if (m.hand) lua_pushstring(L, std::string(handName(*m.hand)).c_str()), lua_setfield(L, -2, "hand");
}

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

void installRuleTable(lua_State* L, ScenarioApi& api) { setProxyGlobal(L, api, "rules", l_rules_index, l_rules_newindex); }

const std::array<const char*, ScenarioApi::kNumRules>& ScenarioApi::ruleNames() {
  static const std::array<const char*, kNumRules> names = {"can_start_reach", "choose_hand", "is_reachable", "release"};
  return names;
}

void ScenarioApi::setRule(int rule, int ref) {
  run_.rule_refs[rule] = ref;  // the old function stays referenced: a restored state may use it
  if (!port_.isRunning()) return;
  DecisionRules& d = port_.updRules();
  if (rule == kRelease) d.release_before_reached = ref != LUA_NOREF;
  declarePurityOfRules();
}

// The wrappers call Lua only for a rule a script set; with none set they are the defaults,
// and the step planner may branch the run to forecast (a Lua rule's effects would repeat).
void ScenarioApi::declarePurityOfRules() {
  for (const int ref : run_.rule_refs)
    if (ref != LUA_NOREF) return;
  port_.declareRulesPure();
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
  DecisionRules& d = port_.updRules();
  d.release_before_reached = run_.rule_refs[kRelease] != LUA_NOREF;
  auto defCan = d.canStartReach;
  auto defChoose = d.chooseHand;
  auto defReachable = d.isReachable;
  auto defRelease = d.shouldRelease;
  d.canStartReach = [this, defCan](const Ctx& ctx, Hand h) {
    const int ref = run_.rule_refs[kCanStartReach];
    if (ref == LUA_NOREF) return defCan(ctx, h);
    lua_State* L = lua_.get();
    lua_rawgeti(L, LUA_REGISTRYINDEX, ref);
    pushHand(L, h);
    lua_pushnumber(L, port_.calcSwingProgress(ctx, h));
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
  declarePurityOfRules();
}

}  // namespace crawlsim
