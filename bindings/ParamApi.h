#pragma once
// The live parameter tables (cpg, gait, discrete, decision, ...): proxies whose reads and
// writes go through the parameter registry (range checks, "did you mean" hints).
struct lua_State;

namespace crawlsim {

class ScenarioApi;

// One global table per registry group (paramGroups()), over api.params().
void installParamTables(lua_State* L, ScenarioApi& api);

}  // namespace crawlsim
