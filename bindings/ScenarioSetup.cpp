#include "ScenarioSetup.h"

#include <lauxlib.h>
#include <lua.h>

#include <cmath>

#include "BindingSupport.h"
#include "ModelLoader.h"
#include "ScenarioApi.h"
#include "TableReader.h"
#include "params/ScenarioOptions.h"

namespace crawlsim {
namespace {

// scenario{ name=, duration=, seed=, model=, log_dt=, step= }
int l_scenario(lua_State* L) {
  auto& a = api(L);
  if (a.port().isRunning())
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
    // The numeric options' ranges: params/ScenarioOptions.h.
    auto check = [&t](const char* field, double v) {
      const std::string why = checkOption(scenarioOption(field), v);
      if (!why.empty()) t.fail(field, why);
    };
    check("duration", c.duration);
    check("seed", seed);
    c.seed = static_cast<std::uint64_t>(seed);
    if (!a.seedOverride()) sandboxOf(L).seedRandom(c.seed);
    check("log_dt", c.log_dt);
    check("step", c.step);
    if (c.name.empty()) t.fail("name", "must not be empty");
    if (const std::string why = checkModelName(c.model, c.file); !why.empty()) t.fail("model", why);
  } catch (const LuaError& e) {
    return luaL_error(L, "%s", e.what());
  }
  return 0;
}

}  // namespace

void installScenarioSetup(lua_State* L, ScenarioApi& api) { setApiGlobal(L, api, "scenario", l_scenario); }

}  // namespace crawlsim
