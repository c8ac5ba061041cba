#include "app/ReplCommand.h"
#include "app/ScenarioSession.h"

#include <lauxlib.h>
#include <lua.h>
#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdlib>

#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>
#include <cstring>

#include "ApiNames.h"
#include "LuaFormat.h"
#include "LuaSandbox.h"
#include "ScenarioApi.h"
#include "TableReader.h"
#include "app/LineEditor.h"
#include "app/RunCommand.h"
#include "ModelLoader.h"
#include "params/ParamRegistry.h"
#include "sim/Simulation.h"
#include "viz/CrawlerView.h"

namespace fs = std::filesystem;

namespace crawlsim {
namespace {

// Where the REPL's output goes: straight to stdout, except while a line is being edited
// (terminal mode), when it waits in `pending` until the person presses Enter.
struct ReplOutput {
  LineEditor* editor = nullptr;
  std::string pending;
  void write(const std::string& text) {
    if (editor && editor->editing()) {
      pending += text;
    } else {
      std::cout << text << std::flush;
    }
  }
  void flushPending() {
    std::cout << pending << std::flush;
    pending.clear();
  }
};
ReplOutput g_out;

// print(...): as Lua's, through ReplOutput so it never lands inside the prompt.
int l_print(lua_State* L) {
  std::string line;
  const int n = lua_gettop(L);
  for (int i = 1; i <= n; ++i) {
    size_t len = 0;
    const char* s = luaL_tolstring(L, i, &len);
    line.append(s, len);
    lua_pop(L, 1);
    if (i < n) line += "\t";
  }
  g_out.write(line + "\n");
  return 0;
}

// Everything the REPL's Lua functions reach, through one upvalue.
struct ReplSession {
  ScenarioSession* scenario = nullptr;
  ScenarioApi* api = nullptr;  // the run through api->port(), the scripting layer's one door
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
  const double seconds = luaL_optnumber(L, 1, s.api->port().getStepSize());
  if (!(seconds >= 0) || seconds > s.step_limit)
    return luaL_error(L, "sim.step(seconds): seconds must be in [0, %f], got %f", s.step_limit, seconds);
  try {
    s.runner->runFor(seconds);
  } catch (const SimulationDiverged& e) {
    return luaL_error(L, "%s", e.what());
  }
  lua_pushnumber(L, s.api->port().getTime());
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
    const ScenarioPort::JointReading j = s.api->port().readJoint(n);
    lua_createtable(L, 0, 4);
    lua_pushnumber(L, j.target), lua_setfield(L, -2, "target");
    lua_pushnumber(L, j.angle), lua_setfield(L, -2, "angle");
    lua_pushnumber(L, j.rhythmic), lua_setfield(L, -2, "rhythmic");
    lua_pushnumber(L, j.discrete), lua_setfield(L, -2, "discrete");
    return 1;
  }
  std::vector<std::string> names(kJointNames.begin(), kJointNames.end());
  const std::string hint = nearestName(name, names);
  return luaL_error(L, "unknown joint '%s'%s", name.c_str(), hint.empty() ? "" : (" (did you mean '" + hint + "'?)").c_str());
}

// params(): every tunable with its value, type, range, unit and a one-line description.
int l_params(lua_State* L) {
  auto& s = session(L);
  std::string out;
  for (const auto& spec : paramRegistry()) {
    const std::string value = formatParamValue(spec, s.api->params());
    if (spec.isBoolean())
      out += fmt::format("{:<30} = {:<10} boolean  {}\n", spec.fullName(), value, spec.description);
    else
      out += fmt::format("{:<30} = {:<10} number [{:g}, {:g}] {:<8} {}\n", spec.fullName(), value, spec.min, spec.max,
                         spec.unit, spec.description);
  }
  lua_pushstring(L, out.c_str());
  return 1;
}

// One parameter's line of help(): its name, type and range ("cpg.mu  number [0.02, 0.8] rad").
std::string describeParam(const ParamSpec& p) {
  if (p.isBoolean()) return p.fullName() + "  boolean (true or false)";
  return p.fullName() + "  number [" + fmt::format("{:g}, {:g}", p.min, p.max) + "] " + p.unit;
}

// help([name]): the names of bindings/ApiNames.cpp, or one name's call form and help.
int l_help(lua_State* L) {
  std::string out;
  if (lua_isnoneornil(L, 1)) {
    for (const auto& n : apiNames()) {
      char line[256];
      std::snprintf(line, sizeof line, "  %-58s %s\n", std::string(n.signature).c_str(), std::string(n.help).c_str());
      out += line;
    }
    out += "  help(\"name\") for one; params() for the live parameters' values and ranges\n";
  } else {
    const std::string name = luaL_checkstring(L, 1);
    if (const ApiName* n = findApiName(name)) {
      out = std::string(n->signature) + "\n  " + std::string(n->help) + "\n";
    } else if (const ParamSpec* p = findParam(name.substr(0, name.find('.')), name.substr(name.find('.') + 1))) {
      out = describeParam(*p) + "\n  " + p->description + "\n";
    } else {
      std::vector<std::string> all;
      for (const auto& n : apiNames()) all.emplace_back(n.name);
      for (const auto& p : paramRegistry()) all.push_back(p.fullName());
      const std::string hint = nearestName(name, all);
      return luaL_error(L, "help: no name '%s'%s", name.c_str(), hint.empty() ? "" : (" (did you mean '" + hint + "'?)").c_str());
    }
  }
  g_out.write(out);
  return 0;
}

// expectations(): every expect.* claim checked now, as the end of a run would.
int l_expectations(lua_State* L) {
  auto& s = session(L);
  const auto results = s.api->evaluateExpectations(true);
  std::string out;
  for (const auto& e : results)
    out += std::string(e.passed ? "  ok     " : "  FAILED ") + e.text + (e.detail.empty() ? "" : ": " + e.detail) + "\n";
  if (results.empty()) out = "  no expectations (expect.reached, expect.no_fall, ... add them)\n";
  g_out.write(out);
  lua_pushboolean(L, std::all_of(results.begin(), results.end(), [](const Expectation& e) { return e.passed; }));
  return 1;
}

void installReplFunctions(lua_State* L, ReplSession* s) {
  lua_getfield(L, LUA_REGISTRYINDEX, "crawlsim.simfns");  // looked up by sim.__index
  const std::pair<const char*, lua_CFunction> fns[] = {{"step", l_step},     {"reset", l_reset}, {"joint", l_joint},
                                                       {"pause", l_pause},   {"resume", l_resume}, {"speed", l_speed}};
  for (auto [name, fn] : fns) {
    requireApiName(std::string("sim.") + name);
    lua_pushlightuserdata(L, s);
    lua_pushcclosure(L, fn, 1);
    lua_setfield(L, -2, name);
  }
  lua_pop(L, 1);
  const std::pair<const char*, lua_CFunction> globals[] = {{"params", l_params}, {"help", l_help}, {"expectations", l_expectations}};
  for (auto [name, fn] : globals) {
    requireApiName(name);
    lua_pushlightuserdata(L, s);
    lua_pushcclosure(L, fn, 1);
    lua_setglobal(L, name);
  }
  lua_register(L, "print", l_print);
  s->api->protectGlobals();
}

// Prints the values a chunk returned, like lua.c, tables readably.
void printResults(lua_State* L, int n) {
  if (n <= 0) return;
  std::string line;
  for (int i = -n; i < 0; ++i) {
    line += formatLuaValue(L, i);
    if (i < -1) line += "\t";
  }
  lua_pop(L, n);
  g_out.write(line + "\n");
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

// Runs `buffer` as a chunk once it is complete (else keeps it for the next line).
void runChunk(LuaSandbox& lua, std::string& buffer, bool& incomplete) {
  lua_State* L = lua.get();
  std::string error;
  const int top = lua_gettop(L);
  const Chunk c = compileLine(L, buffer, error);
  incomplete = c == Chunk::Incomplete;
  if (incomplete) return;
  if (c == Chunk::Error) {
    g_out.write(error + "\n");
  } else {
    try {
      lua.protectedCall(0, LUA_MULTRET, "");
      printResults(L, lua_gettop(L) - top);
    } catch (const LuaError& e) {
      g_out.write(std::string(e.what()) + "\n");
    }
  }
  lua_settop(L, top);
  buffer.clear();
}

// --- Terminal mode. Two threads: the line editor's (LineEditor: libedit, which blocks
// while the person types) and this one, which owns Lua and the simulation and keeps the
// robot crawling in real time. A finished line comes over to this thread and runs
// between two simulation steps, so nothing races; nothing prints while a line is edited.
// Ctrl-C: while a statement runs, the runner stops at the end of its step and the script
// is interrupted (the simulation is intact); at the prompt, the line is cleared.
std::atomic<bool> g_executing{false};
std::atomic<bool> g_quit{false};
Runner* g_runner = nullptr;
LuaSandbox* g_lua = nullptr;
LineEditor* g_editor = nullptr;

void onTerminalSigint(int) {
  if (g_executing.load()) {
    if (g_runner) g_runner->requestStop();
    if (g_lua) g_lua->requestInterrupt();
  } else if (g_editor) {
    g_editor->clearLineFromSignal();
  }
}

// quit(): leaves the session.
int l_quit(lua_State*) {
  g_quit = true;
  return 0;
}

std::vector<std::string> completionWords(lua_State* L) {
  std::vector<std::string> w;
  for (const auto& n : apiNames()) w.emplace_back(n.name);
  for (const auto& s : paramRegistry()) w.push_back(s.fullName());
  for (const auto& r : ScenarioApi::ruleNames()) w.push_back(std::string("rules.") + r);
  for (auto j : kJointNames) w.push_back("\"" + std::string(j) + "\"");
  for (auto l : kLimbNames) w.push_back("\"" + std::string(l) + "\"");
  std::sort(w.begin(), w.end());
  w.erase(std::unique(w.begin(), w.end()), w.end());
  return w;
}

int runTerminal(LuaSandbox& lua, ReplSession& s) {
  const char* home = std::getenv("HOME");
  const std::string historyFile = std::string(home ? home : ".") + "/.crawlsim_history";
  std::cout << "crawlsim repl: Lua 5.4 beside the simulation, running in real time.\n"
               "  help() lists the names; Tab completes them; Up/Down and Ctrl-R search the history;\n"
               "  Ctrl-C stops a running statement; Ctrl-D or quit() leaves.\n"
            << std::flush;
  requireApiName("quit");
  lua_register(lua.get(), "quit", l_quit);
  s.api->protectGlobals();
  LineEditor editor(completionWords(lua.get()), historyFile);
  g_out.editor = &editor;
  g_runner = s.runner;
  g_lua = &lua;
  g_editor = &editor;
  auto previous = std::signal(SIGINT, onTerminalSigint);

  using Clock = std::chrono::steady_clock;
  auto last = Clock::now();
  const auto start = last;
  double owed = 0;  // simulated seconds the real-time clock asks for
  std::string buffer;
  bool incomplete = false;
  editor.requestLine("> ");
  while (!g_quit) {
    std::string line;
    const LineEditor::Got got = editor.poll(line, std::chrono::milliseconds(5));
    if (got == LineEditor::Got::End) break;
    if (got == LineEditor::Got::Line) {
      g_out.flushPending();  // what the crawl printed while the person typed
      buffer += buffer.empty() ? line : "\n" + line;
      g_executing = true;
      runChunk(lua, buffer, incomplete);
      g_executing = false;
      lua.clearInterrupt();
      s.runner->clearStop();
      last = Clock::now();  // the statement's own time is not owed to the clock
      if (!g_quit) editor.requestLine(incomplete ? ">> " : "> ");
      continue;
    }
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
      const double h = s.api->port().getStepSize();
      while (owed >= h) {
        s.runner->step();
        owed -= h;
      }
    } catch (const std::exception& e) {
      g_out.write(std::string(e.what()) + "\nsimulation paused; sim.reset() starts again\n");
      s.paused = true;
    }
  }
  std::signal(SIGINT, previous);
  g_editor = nullptr;
  g_runner = nullptr;
  g_lua = nullptr;
  g_out.editor = nullptr;
  g_out.flushPending();
  std::cout << std::endl;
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
  LuaSandbox& lua = session.lua();
  ReplSession s{&session, &session.api(), &session.runner(), 3600};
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
    view = std::make_unique<CrawlerView>(session.sim(), vo);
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
