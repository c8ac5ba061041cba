#pragma once
// The global `sim`: the running simulation seen read-only from Lua (sim.time, sim.torso(),
// sim.limb(), sim.hand(), sim.mark(), sim.fell(), sim.distance(), sim.events()). The REPL
// adds its own functions (sim.step, ...) to the same table.
struct lua_State;

namespace crawlsim {

class ScenarioApi;

void installSimView(lua_State* L, ScenarioApi& api);

}  // namespace crawlsim
