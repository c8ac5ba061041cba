#pragma once
// The scenario API's top-level names (cpg, sim, mark, ...) protected in _G: reading them
// works as before, assigning one is an error naming it (`cpg = nil` would otherwise break
// the scenario silently).
struct lua_State;

namespace crawlsim {

// Moves every top-level API name (ApiNames.h) now in _G into a protected table. Called
// again after the REPL adds its functions.
void protectApiGlobals(lua_State* L);

}  // namespace crawlsim
