#pragma once
// rules.*: the decision layer's rules replaced from Lua (rules.choose_hand = fn; nil
// restores the default). ScenarioApi::installRules, setRule, callRule and ruleNames are
// defined beside it (RuleApi.cpp).
struct lua_State;

namespace crawlsim {

class ScenarioApi;

// The global table rules.
void installRuleTable(lua_State* L, ScenarioApi& api);

}  // namespace crawlsim
