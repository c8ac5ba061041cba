#include "ScenarioSetup.h"

#include <lauxlib.h>
#include <lua.h>

#include <cmath>
#include <stdexcept>

#include "BindingSupport.h"
#include "ModelLoader.h"
#include "ScenarioApi.h"
#include "TableReader.h"
#include "params/ScenarioOptions.h"

namespace crawlsim {
namespace {

// scenario{ name=, duration=, seed=, model=, log_dt=, step=, integrator= }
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
    c.integrator = t.string("integrator", c.integrator);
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
    const OptionSpec& integrator = scenarioOption("integrator");
    if (const std::string why = checkOptionChoice(integrator, c.integrator); !why.empty()) {
      const std::string hint = nearestName(c.integrator, integrator.choices);
      t.fail("integrator", why + (hint.empty() ? "" : " (did you mean '" + hint + "'?)"));
    }
    if (const std::string why = checkScenarioRelations(c); !why.empty()) t.fail("log_dt", why);
    if (c.name.empty()) t.fail("name", "must not be empty");
    if (const std::string why = checkModelName(c.model, c.file); !why.empty()) t.fail("model", why);
  } catch (const LuaError& e) {
    return luaL_error(L, "%s", e.what());
  }
  return 0;
}

}  // namespace

std::string checkScenarioRelations(const ScenarioConfig& c) {
  return checkOptionRelations([&c](const std::string& name) {
    if (name == "duration") return c.duration;
    if (name == "seed") return static_cast<double>(c.seed);
    if (name == "log_dt") return c.log_dt;
    if (name == "step") return c.step;
    throw std::logic_error("scenario option '" + name + "' is no number of ScenarioConfig");
  });
}

void installScenarioSetup(lua_State* L, ScenarioApi& api) { setApiGlobal(L, api, "scenario", l_scenario); }

}  // namespace crawlsim
