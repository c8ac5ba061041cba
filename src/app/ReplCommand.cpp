#include "app/ReplCommand.h"
#include "app/ScenarioSession.h"

#include <editline/readline.h>
#include <lauxlib.h>
#include <lua.h>
#include <poll.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>
#include <cstring>

#include "LuaSandbox.h"
#include "ScenarioApi.h"
#include "TableReader.h"
#include "app/RunCommand.h"
#include "ModelLoader.h"
#include "params/ParamRegistry.h"
#include "sim/Simulation.h"
#include "viz/CrawlerView.h"

namespace fs = std::filesystem;

namespace crawlsim {
namespace {

// Everything the REPL's Lua functions reach, through one upvalue.
struct ReplSession {
  ScenarioSession* scenario = nullptr;
  ScenarioApi* api = nullptr;
  Simulation* sim = nullptr;
  Runner* runner = nullptr;
  double step_limit = 3600;  // s per sim.step call
  bool paused = false;       // real-time pacing (terminal mode only)
  double speed = 1.0;        // simulated seconds per wall second
  CrawlerView* view = nullptr;  // --viz (terminal mode: a frame every ~33 ms of wall time)
};

ReplSession& session(lua_State* L) { return *static_cast<ReplSession*>(lua_touserdata(L, lua_upvalueindex(1))); }

// sim.step(seconds): advance the simulation, running at()/every() callbacks on the way.
int l_step(lua_State* L) {
  auto& s = session(L);
  const double seconds = luaL_optnumber(L, 1, s.sim->getStepSize());
  if (!(seconds >= 0) || seconds > s.step_limit)
    return luaL_error(L, "sim.step(seconds): seconds must be in [0, %f], got %f", s.step_limit, seconds);
  try {
    s.runner->runFor(seconds);
  } catch (const SimulationDiverged& e) {
    return luaL_error(L, "%s", e.what());
  }
  lua_pushnumber(L, s.sim->getTime());
  return 1;
}

// sim.pause(), sim.resume(), sim.speed([factor]): the real-time pacing of a terminal session.
int l_pause(lua_State* L) {
  session(L).paused = true;
  return 0;
}
int l_resume(lua_State* L) {
  session(L).paused = false;
  return 0;
}
int l_speed(lua_State* L) {
  auto& s = session(L);
  if (!lua_isnoneornil(L, 1)) {
    const double f = luaL_checknumber(L, 1);
    if (!(f > 0 && f <= 100)) return luaL_error(L, "sim.speed(factor): factor must be in (0, 100], got %f", f);
    s.speed = f;
  }
  lua_pushnumber(L, s.speed);
  return 1;
}

// sim.reset(): back to the state right after the scenario opened (parameters, marks,
// timers, handlers, t = 0); the prompt's own Lua variables stay.
int l_reset(lua_State* L) {
  session(L).scenario->reset();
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
  const std::pair<const char*, lua_CFunction> fns[] = {{"step", l_step},     {"reset", l_reset}, {"joint", l_joint},
                                                       {"pause", l_pause},   {"resume", l_resume}, {"speed", l_speed}};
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

// --- Terminal mode: libedit line editing, history, completion; the simulation advances
// in real time between keystrokes. One thread owns Lua and the simulation: a finished
// line is run from the line handler, between simulation steps, so nothing races.
struct TerminalRepl {
  LuaSandbox* lua = nullptr;
  ReplSession* session = nullptr;
  std::string buffer;
  bool done = false;
  std::vector<std::string> words;  // completion candidates
};
TerminalRepl* g_term = nullptr;

// quit(): leaves a terminal session (libedit's callback mode does not report Ctrl-D).
int l_quit(lua_State*) {
  if (g_term) g_term->done = true;
  return 0;
}

void runChunk(LuaSandbox& lua, std::string& buffer, bool& incomplete) {
  lua_State* L = lua.get();
  std::string error;
  const int top = lua_gettop(L);
  const Chunk c = compileLine(L, buffer, error);
  incomplete = c == Chunk::Incomplete;
  if (incomplete) return;
  if (c == Chunk::Error) {
    std::cout << error << std::endl;
  } else {
    try {
      lua.protectedCall(0, LUA_MULTRET, "");
      printResults(L, lua_gettop(L) - top);
    } catch (const LuaError& e) {
      std::cout << e.what() << std::endl;
    }
  }
  lua_settop(L, top);
  buffer.clear();
}

void onLine(char* line) {
  TerminalRepl& t = *g_term;
  if (line == nullptr) {  // Ctrl-D
    t.done = true;
    return;
  }
  if (*line) add_history(line);
  t.buffer += t.buffer.empty() ? std::string(line) : "\n" + std::string(line);
  std::free(line);
  bool incomplete = false;
  runChunk(*t.lua, t.buffer, incomplete);
  rl_set_prompt(incomplete ? ">> " : "> ");
}

char* completionGenerator(const char* text, int state) {
  static std::size_t next = 0;
  if (state == 0) next = 0;
  const std::string prefix = text;
  while (next < g_term->words.size()) {
    const std::string& w = g_term->words[next++];
    if (w.compare(0, prefix.size(), prefix) == 0) return strdup(w.c_str());
  }
  return nullptr;
}

char** complete(const char* text, int, int) {
  rl_attempted_completion_over = 1;  // no file-name completion
  return rl_completion_matches(text, completionGenerator);
}

std::vector<std::string> completionWords() {
  std::vector<std::string> w = {"quit()", "scenario", "mark", "remove_mark", "at", "every", "on", "rules", "expect", "params",
                                "print", "sim.step", "sim.pause", "sim.resume", "sim.speed", "sim.reset", "sim.time",
                                "sim.torso", "sim.mark", "sim.fell", "sim.distance", "sim.joint", "sim.events",
                                "rules.choose_hand", "rules.release", "rules.can_start_reach", "rules.is_reachable",
                                "expect.reached", "expect.no_fall", "expect.speed_at_least", "expect.distance_at_least",
                                "expect.that"};
  for (const auto& g : paramGroups()) w.push_back(g);
  for (const auto& s : paramRegistry()) w.push_back(s.fullName());
  for (auto j : kJointNames) w.push_back("\"" + std::string(j) + "\"");
  return w;
}

int runTerminal(LuaSandbox& lua, ReplSession& s) {
  TerminalRepl t;
  t.lua = &lua;
  t.session = &s;
  t.words = completionWords();
  g_term = &t;
  const char* home = std::getenv("HOME");
  const std::string historyFile = std::string(home ? home : ".") + "/.crawlsim_history";
  read_history(historyFile.c_str());
  rl_attempted_completion_function = complete;
  rl_basic_word_break_characters = " \t\n\"\\'`@$><=;|&{(,+-*/";
  std::cout << "crawlsim repl: Lua 5.4 beside the simulation, running in real time.\n"
               "  sim.pause() sim.resume() sim.speed(2) sim.step(s) sim.reset() params()  cpg.mu = 0.2 ...\n"
               "  Tab completes names; quit() leaves.\n";
  lua_register(lua.get(), "quit", l_quit);
  rl_callback_handler_install("> ", onLine);
  using Clock = std::chrono::steady_clock;
  auto last = Clock::now();
  const auto start = last;
  double owed = 0;  // simulated seconds the real-time clock asks for
  while (!t.done) {
    pollfd p{STDIN_FILENO, POLLIN, 0};
    if (poll(&p, 1, 5) > 0) rl_callback_read_char();
    const auto now = Clock::now();
    if (s.view) s.view->reportAt(std::chrono::duration<double>(now - start).count());
    const double wall = std::chrono::duration<double>(now - last).count();
    last = now;
    if (s.paused) {
      owed = 0;
      continue;
    }
    owed = std::min(owed + wall * s.speed, 0.1);  // never fall behind by more than 0.1 s
    try {
      while (owed >= s.sim->getStepSize()) {
        s.runner->step();
        owed -= s.sim->getStepSize();
      }
    } catch (const std::exception& e) {
      std::cout << "\n" << e.what() << "\nsimulation paused; sim.reset() starts again" << std::endl;
      s.paused = true;
      rl_forced_update_display();
    }
  }
  rl_callback_handler_remove();
  // libedit's write_history() only writes into an existing file.
  if (!fs::exists(historyFile)) std::ofstream(historyFile).close();
  write_history(historyFile.c_str());
  std::cout << std::endl;
  g_term = nullptr;
  return kExitOk;
}

}  // namespace

int runRepl(const ReplRequest& req) {
  ScenarioSession session(req.scenario);
  std::string error;
  if (session.open(OpenOptions{}, error) != kExitOk) {
    std::cerr << "crawlsim: " << error << "\n";
    return kExitBadInput;
  }
  Simulation& sim = session.sim();
  LuaSandbox& lua = session.lua();
  ReplSession s{&session, &session.api(), &sim, &session.runner(), 3600};
  lua_State* L = lua.get();
  installReplFunctions(L, &s);
  try {
    session.runner().start();  // at(0) timers
  } catch (const LuaError& e) {
    std::cerr << "crawlsim: " << e.what() << "\n";
    return kExitBadInput;
  }

  const bool tty = isatty(STDIN_FILENO);
  std::unique_ptr<CrawlerView> view;
  if (req.viz) {
    CrawlerViewOptions vo;
    vo.title = "crawlsim repl";
    vo.sampling = false;  // frames are paced by the wall clock below
    view = std::make_unique<CrawlerView>(sim, vo);
    s.view = view.get();
  }
  if (tty) return runTerminal(lua, s);
  std::string buffer, line;
  for (;;) {
    if (!std::getline(std::cin, line)) break;
    buffer += buffer.empty() ? line : "\n" + line;
    bool incomplete = false;
    runChunk(lua, buffer, incomplete);  // keeps an incomplete statement for the next line
  }
  if (!buffer.empty()) {
    std::string error;
    if (compileLine(L, buffer, error) != Chunk::Complete) std::cout << error << std::endl;
  }
  return kExitOk;
}

}  // namespace crawlsim
