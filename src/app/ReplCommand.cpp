#include "app/ReplCommand.h"

#include <lauxlib.h>
#include <lua.h>
#include <unistd.h>

#include <filesystem>
#include <iostream>
#include <string>

#include "LuaSandbox.h"
#include "ScenarioApi.h"
#include "TableReader.h"
#include "app/RunCommand.h"
#include "model/ModelLoader.h"
#include "params/ParamRegistry.h"
#include "sim/Simulation.h"

namespace fs = std::filesystem;

namespace crawlsim {
namespace {

// Everything the REPL's Lua functions reach, through one upvalue.
struct ReplSession {
  ScenarioApi* api = nullptr;
  Simulation* sim = nullptr;
  double step_limit = 3600;  // s per sim.step call
};

ReplSession& session(lua_State* L) { return *static_cast<ReplSession*>(lua_touserdata(L, lua_upvalueindex(1))); }

// sim.step(seconds): advance the simulation, running at()/every() callbacks on the way.
int l_step(lua_State* L) {
  auto& s = session(L);
  const double seconds = luaL_optnumber(L, 1, s.sim->getStepSize());
  if (!(seconds >= 0) || seconds > s.step_limit)
    return luaL_error(L, "sim.step(seconds): seconds must be in [0, %f], got %f", s.step_limit, seconds);
  const long n = std::lround(seconds / s.sim->getStepSize());
  try {
    for (long k = 0; k < n; ++k) {
      s.sim->step();
      s.sim->controller().decision().takeEvents();
      s.api->runDue();
    }
  } catch (const SimulationDiverged& e) {
    return luaL_error(L, "%s", e.what());
  }
  lua_pushnumber(L, s.sim->getTime());
  return 1;
}

// sim.reset(): back to t = 0 with the current parameters.
int l_reset(lua_State* L) {
  auto& s = session(L);
  s.sim->initialize();
  return 0;
}

// sim.joint(name) -> {target=, angle=, rhythmic=, discrete=}
int l_joint(lua_State* L) {
  auto& s = session(L);
  const std::string name = luaL_checkstring(L, 1);
  for (int n = 0; n < kNumJoints; ++n) {
    if (kJointNames[n] != name) continue;
    lua_createtable(L, 0, 4);
    lua_pushnumber(L, s.sim->controller().getCommand().target[n]), lua_setfield(L, -2, "target");
    lua_pushnumber(L, s.sim->getSensors().q[n]), lua_setfield(L, -2, "angle");
    lua_pushnumber(L, s.sim->controller().calcRhythmicTarget(n)), lua_setfield(L, -2, "rhythmic");
    lua_pushnumber(L, s.sim->controller().getDiscrete(n)), lua_setfield(L, -2, "discrete");
    return 1;
  }
  std::vector<std::string> names(kJointNames.begin(), kJointNames.end());
  const std::string hint = nearestName(name, names);
  return luaL_error(L, "unknown joint '%s'%s", name.c_str(), hint.empty() ? "" : (" (did you mean '" + hint + "'?)").c_str());
}

// params(): every tunable with its value, range, unit and a one-line description.
int l_params(lua_State* L) {
  auto& s = session(L);
  std::string out;
  for (const auto& spec : paramRegistry()) {
    char line[512];
    std::snprintf(line, sizeof line, "%-30s = %-10.6g [%g, %g] %-8s %s\n", spec.fullName().c_str(),
                  spec.ref(s.api->params()), spec.min, spec.max, spec.unit.c_str(), spec.description.c_str());
    out += line;
  }
  lua_pushstring(L, out.c_str());
  return 1;
}

void installReplFunctions(lua_State* L, ReplSession* s) {
  lua_getfield(L, LUA_REGISTRYINDEX, "crawlsim.simfns");  // looked up by sim.__index
  const std::pair<const char*, lua_CFunction> fns[] = {{"step", l_step}, {"reset", l_reset}, {"joint", l_joint}};
  for (auto [name, fn] : fns) {
    lua_pushlightuserdata(L, s);
    lua_pushcclosure(L, fn, 1);
    lua_setfield(L, -2, name);
  }
  lua_pop(L, 1);
  lua_pushlightuserdata(L, s);
  lua_pushcclosure(L, l_params, 1);
  lua_setglobal(L, "params");
}

// Prints the values a chunk returned, like lua.c.
void printResults(lua_State* L, int n) {
  if (n <= 0) return;
  std::string line;
  for (int i = -n; i < 0; ++i) {
    size_t len = 0;
    const char* s = luaL_tolstring(L, i, &len);
    line.append(s, len);
    lua_pop(L, 1);
    if (i < -1) line += "\t";
  }
  lua_pop(L, n);
  std::cout << line << std::endl;
}

enum class Chunk { Complete, Incomplete, Error };

// Compiles `code` as an expression first (so `cpg.mu` prints), then as statements.
Chunk compileLine(lua_State* L, const std::string& code, std::string& error) {
  const std::string expr = "return " + code + ";";
  if (luaL_loadbufferx(L, expr.data(), expr.size(), "=stdin", "t") == LUA_OK) return Chunk::Complete;
  lua_pop(L, 1);
  if (luaL_loadbufferx(L, code.data(), code.size(), "=stdin", "t") == LUA_OK) return Chunk::Complete;
  error = lua_tostring(L, -1);
  lua_pop(L, 1);
  const std::string eof = "<eof>";
  if (error.size() >= eof.size() && error.compare(error.size() - eof.size(), eof.size(), eof) == 0)
    return Chunk::Incomplete;
  return Chunk::Error;
}

}  // namespace

int runRepl(const ReplRequest& req) {
  ControllerParams params;
  LuaSandbox lua({}, 1);
  ScenarioApi api(lua, params);
  std::string scenarioFile = req.scenario;
  if (!scenarioFile.empty()) {
    lua.setModuleDirectory((fs::path(scenarioFile).parent_path() / "lib").string());
    if (!fs::exists(scenarioFile)) {
      std::cerr << "crawlsim: " << scenarioFile << ": no such scenario file\n";
      return kExitBadInput;
    }
    try {
      api.load(scenarioFile);
    } catch (const LuaError& e) {
      std::cerr << "crawlsim: " << e.what() << "\n";
      return kExitBadInput;
    }
  } else {
    api.config().name = "repl";
  }
  RobotModel model;
  try {
    model = loadRobotModel(resolveModelPath(api.config().model, scenarioFile.empty() ? "scenarios/repl.lua" : scenarioFile));
  } catch (const ModelError& e) {
    std::cerr << "crawlsim: model: " << e.what() << "\n";
    return kExitBadInput;
  }
  PhysicsOptions physics;
  physics.step = api.config().step;
  Simulation sim(model, &params, physics);
  sim.initialize();
  api.attach(&sim);
  ReplSession s{&api, &sim, 3600};
  lua_State* L = lua.get();
  installReplFunctions(L, &s);

  const bool tty = isatty(STDIN_FILENO);
  if (tty && req.viz) std::cerr << "crawlsim: --viz is not available yet; carrying on without the 3D view\n";
  if (tty) std::cout << "crawlsim repl: Lua 5.4 beside the simulation (t = 0). sim.step(s), params(), cpg.mu = ...\n";
  std::string buffer, line;
  for (;;) {
    if (tty) std::cout << (buffer.empty() ? "> " : ">> ") << std::flush;
    if (!std::getline(std::cin, line)) break;
    buffer += buffer.empty() ? line : "\n" + line;
    std::string error;
    const int top = lua_gettop(L);
    const Chunk c = compileLine(L, buffer, error);
    if (c == Chunk::Incomplete) continue;
    if (c == Chunk::Error) {
      std::cout << error << std::endl;
      buffer.clear();
      continue;
    }
    buffer.clear();
    try {
      lua.protectedCall(0, LUA_MULTRET, "");
      printResults(L, lua_gettop(L) - top);
    } catch (const LuaError& e) {
      std::cout << e.what() << std::endl;
    }
    lua_settop(L, top);
  }
  if (!buffer.empty()) {
    std::string error;
    if (compileLine(L, buffer, error) != Chunk::Complete) std::cout << error << std::endl;
  }
  return kExitOk;
}

}  // namespace crawlsim
