// The sandbox (issue 4, item 3): nothing escapes it (no os, io, package, debug, dofile,
// loadfile, string.dump, bytecode), runaway scripts end with the budget error (top level
// and callbacks), the allocator cap ends a memory hog, require loads only from the
// scenario library folder.
#include <gtest/gtest.h>

#include "support/Process.h"
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "LuaSandbox.h"
#include "ScenarioApi.h"
#include "control/Parameters.h"

namespace fs = std::filesystem;
using crawlsim::LuaError;
using crawlsim::LuaSandbox;
using crawlsim::SandboxLimits;

namespace {

fs::path sentinelPath() { return fs::temp_directory_path() / "crawlsim_sandbox_sentinel"; }

// Runs `code` in a fresh sandbox with the scenario globals; returns the error message
// ("" if it ran).
std::string runInSandbox(const std::string& code, SandboxLimits limits = {}) {
  LuaSandbox sb(limits, 1);
  sb.setModuleDirectory(std::string(CRAWLSIM_SOURCE_DIR) + "/scenarios/lib");
  crawlsim::ControllerParams params;
  crawlsim::ScenarioApi api(sb, params);
  try {
    sb.runString(code, "=escape.lua");
  } catch (const LuaError& e) {
    return e.what();
  }
  return "";
}

using Run = crawlsim::test::CommandResult;

Run runFile(const std::string& name, const std::string& script) {
  const fs::path d = fs::temp_directory_path() / ("crawlsim_sandbox_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  std::ofstream(d / (name + ".lua")) << script;
  const std::string cmd = std::string(CRAWLSIM_EXE) + " run " + (d / (name + ".lua")).string() + " --quiet --out " +
                          (d / "out").string();
  return crawlsim::test::runShell(cmd);
}

class SandboxEscape : public ::testing::TestWithParam<std::pair<const char*, const char*>> {};

}  // namespace

// Each script tries to write the sentinel file; each must fail with the message given.
TEST_P(SandboxEscape, FailsWithAClearMessageAndCreatesNoFile) {
  const auto [script, message] = GetParam();
  fs::remove(sentinelPath());
  std::string code = script;
  const std::string key = "SENTINEL";
  for (auto pos = code.find(key); pos != std::string::npos; pos = code.find(key))
    code.replace(pos, key.size(), sentinelPath().string());
  const std::string err = runInSandbox(code);
  EXPECT_NE(err.find(message), std::string::npos) << "script: " << code << "\nerror: " << err;
  EXPECT_FALSE(fs::exists(sentinelPath())) << code;
}

INSTANTIATE_TEST_SUITE_P(
    Sandbox, SandboxEscape,
    ::testing::Values(
        std::make_pair("os.execute('touch SENTINEL')", "the 'os' library is not available in crawlsim scripts"),
        std::make_pair("io.open('SENTINEL', 'w'):write('x')", "the 'io' library is not available in crawlsim scripts"),
        std::make_pair("local io = require 'io' io.open('SENTINEL', 'w')",
                       "require 'io' refused: the 'io' library is not available"),
        std::make_pair("local os = require 'os' os.execute('touch SENTINEL')",
                       "require 'os' refused: the 'os' library is not available"),
        std::make_pair("debug.sethook()", "the 'debug' library is not available"),
        std::make_pair("package.loadlib('libc.so.6', 'system')", "the 'package' library is not available"),
        std::make_pair("loadfile('SENTINEL')", "loadfile is not available in crawlsim scripts (sandbox: no file access"),
        std::make_pair("dofile('SENTINEL')", "dofile is not available in crawlsim scripts (sandbox: no file access"),
        std::make_pair("local s = string.dump(function() end)", "string.dump is not available in crawlsim scripts (sandbox: no bytecode)"),
        std::make_pair("assert(load('\\27Lua\\x54\\0\\x19\\x93\\r\\n\\x1a\\n'))", "attempt to load a binary chunk"),
        std::make_pair("load('return 1', 'x', 'b')", "mode 'b' refused: only text chunks"),
        std::make_pair("load('return 1', 'x', 'bt')", "mode 'bt' refused: only text chunks"),
        std::make_pair("load(function() return nil end)", "load: only strings are accepted"),
        std::make_pair("require '../x'", "require '../x' refused: module names may hold only letters"),
        std::make_pair("require '/etc/passwd'", "require '/etc/passwd' refused"),
        std::make_pair("require 'SENTINEL'", "refused"),
        std::make_pair("require 'no_such_module'", "module not found in the scenario library")));

TEST(Sandbox, BinaryChunkAtTopLevelIsRefused) {
  LuaSandbox sb;
  EXPECT_THROW(
      {
        try {
          sb.runString(std::string("\x1bLua\x54\x00", 6), "=bin");
        } catch (const LuaError& e) {
          EXPECT_NE(std::string(e.what()).find("attempt to load a binary chunk"), std::string::npos) << e.what();
          throw;
        }
      },
      LuaError);
}

TEST(Sandbox, UnsetGlobalsStillReadAsNil) {
  EXPECT_EQ(runInSandbox("assert(undefined_name == nil) assert(rawget(_G, 'os') == nil)"), "");
}

TEST(Sandbox, EndlessLoopAtTopLevelEndsWithTheBudgetError) {
  SandboxLimits small;
  small.instructions_per_call = 1'000'000;
  const std::string err = runInSandbox("while true do end", small);
  EXPECT_NE(err.find("instruction budget exceeded (1000000 instructions)"), std::string::npos) << err;
}

TEST(Sandbox, EndlessLoopInsideEveryEndsWithTheBudgetError) {
  auto r = runFile("every_loop", "scenario{ name = 'every_loop', duration = 2 }\n"
                                 "every(0.5, function()\n"
                                 "  while true do end\n"
                                 "end)\n");
  EXPECT_EQ(r.code, 2) << r.output;
  // The first step at or after 0.5 s: 167 of the default 3 ms.
  EXPECT_NE(r.output.find("at t=0.501 s"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("instruction budget exceeded"), std::string::npos) << r.output;
}

TEST(Sandbox, EachCallbackGetsAFreshBudget) {
  // 100 callbacks of ~2.4 M instructions: together over the 200 M budget, each well under.
  auto r = runFile("every_many", "scenario{ name = 'every_many', duration = 1 }\n"
                                 "every(0.01, function() local s = 0 for i = 1, 600000 do s = s + i end end)\n");
  EXPECT_EQ(r.code, 0) << r.output;
}

TEST(Sandbox, MemoryHogEndsWithTheOutOfMemoryMessage) {
  SandboxLimits small;
  small.memory_bytes = 16u << 20;
  const std::string err = runInSandbox("local t = {} for i = 1, 1e9 do t[i] = i end", small);
  EXPECT_NE(err.find("out of memory: the script exceeded the memory cap of 16 MiB"), std::string::npos) << err;
}

TEST(Sandbox, InterruptStopsTheScript) {
  LuaSandbox sb;
  sb.requestInterrupt();
  try {
    sb.runString("while true do end", "=loop");
    FAIL() << "no error";
  } catch (const LuaError& e) {
    EXPECT_NE(std::string(e.what()).find("interrupted"), std::string::npos) << e.what();
  }
}

TEST(Sandbox, RequireLoadsFromTheScenarioLibrary) {
  EXPECT_EQ(runInSandbox("local h = require 'helpers'\n"
                         "assert(h.near(1.0, 1.001, 0.01) and not h.near(1.0, 1.1, 0.01))\n"
                         "assert(type(h.natural_landing) == 'table' and type(h.course) == 'function')\n"
                         "assert(require 'helpers' == h, 'modules are loaded once')\n"),
            "");
}

TEST(Sandbox, RequireWithoutLibraryFolderIsRefused) {
  LuaSandbox sb;
  try {
    sb.runString("require 'helpers'", "=x");
    FAIL() << "no error";
  } catch (const LuaError& e) {
    EXPECT_NE(std::string(e.what()).find("no scenario library folder is set"), std::string::npos) << e.what();
  }
}

// Issue 13: a loop that catches every error. Once the budget or an interrupt has fired,
// every later instruction raises again, so no pcall, xpcall or coroutine.resume swallows it.
namespace {

struct Runaway {
  const char* name;
  const char* script;  // prints "runaway started" just before the loop
};

std::string loop(const std::string& body) { return "print('runaway started')\n" + body + "\n"; }

const std::string kPcallLoop = "while true do pcall(function() while true do end end) end";

std::vector<Runaway> runaways() {
  static const std::string top = "scenario{ name = 'pcall_top', duration = 3 }\n" + loop(kPcallLoop);
  static const std::string at = "scenario{ name = 'pcall_at', duration = 3 }\n"
                                "at(1, function()\n" + loop(kPcallLoop) + "end)\n";
  static const std::string xp = "scenario{ name = 'xpcall_at', duration = 3 }\n"
                                "at(1, function()\n" +
                                loop("while true do xpcall(function() while true do end end, function(m) return m end) end") +
                                "end)\n";
  static const std::string co = "scenario{ name = 'resume_top', duration = 3 }\n" +
                                loop("while true do coroutine.resume(coroutine.create(function() while true do end end)) end");
  // A coroutine made before the budget fires, with the pcall loop inside it.
  static const std::string inner = "scenario{ name = 'inner_co', duration = 3 }\n"
                                   "local co = coroutine.wrap(function()\n" + loop(kPcallLoop) + "end)\n"
                                   "while true do pcall(co) end\n";
  return {{"pcall_top", top.c_str()}, {"pcall_at", at.c_str()}, {"xpcall_at", xp.c_str()},
          {"resume_top", co.c_str()}, {"inner_coroutine", inner.c_str()}};
}

fs::path runawayDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("crawlsim_runaway_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

crawlsim::test::ChildProcess startRun(const fs::path& dir, const std::string& name, const std::string& script) {
  std::ofstream(dir / (name + ".lua")) << script;
  return crawlsim::test::ChildProcess(
      {CRAWLSIM_EXE, "run", (dir / (name + ".lua")).string(), "--quiet", "--out", (dir / "out").string()});
}

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

TEST(SandboxRunaway, ErrorCatchingLoopsEndWithTheBudgetErrorWithin30s) {
  for (const auto& r : runaways()) {
    SCOPED_TRACE(r.name);
    const fs::path dir = runawayDir(r.name);
    const auto t0 = std::chrono::steady_clock::now();
    auto child = startRun(dir, r.name, r.script);
    ASSERT_TRUE(child.started());
    const auto code = child.waitExit(30.0);
    ASSERT_TRUE(code.has_value()) << "still running after 30 s:\n" << child.output();
    EXPECT_EQ(*code, 2) << child.output();
    EXPECT_LT(secondsSince(t0), 30.0);
    EXPECT_NE(child.output().find("instruction budget exceeded (200000000 instructions)"), std::string::npos)
        << child.output();
  }
}

// Ctrl-C during both runaway forms: exit 130 within 1 s of the signal; the at() form keeps
// its logs (the top-level one stops before any log is opened). `while true do end` spends
// the 200 M budget in about 0.2 s, sooner than a signal can be aimed, so the inner loop here
// calls string.rep: the same error-catching loops, but the interrupt is what stops them.
TEST(SandboxRunaway, SigintEndsErrorCatchingLoopsWithin1s) {
  const std::string slow = "while true do pcall(function() while true do string.rep('x', 1000) end end) end";
  const std::string top = "scenario{ name = 'pcall_top', duration = 3 }\n" + loop(slow);
  const std::string at = "scenario{ name = 'pcall_at', duration = 3 }\nat(1, function()\n" + loop(slow) + "end)\n";
  for (const auto& r : {Runaway{"pcall_top", top.c_str()}, Runaway{"pcall_at", at.c_str()}}) {
    SCOPED_TRACE(r.name);
    const fs::path dir = runawayDir(std::string("sigint_") + r.name);
    auto child = startRun(dir, r.name, r.script);
    ASSERT_TRUE(child.started());
    ASSERT_TRUE(child.waitForOutput("runaway started", 30.0)) << child.output();
    child.signal(SIGINT);
    const auto t0 = std::chrono::steady_clock::now();
    const auto code = child.waitExit(1.0);
    ASSERT_TRUE(code.has_value()) << "still running 1 s after SIGINT:\n" << child.output();
    EXPECT_LE(secondsSince(t0), 1.0);
    EXPECT_EQ(*code, 130) << child.output();
    EXPECT_NE(child.output().find("interrupted"), std::string::npos) << child.output();
    if (std::string(r.name) == "pcall_at") {
      for (const char* log : {"trajectory.csv", "events.csv", "summary.json"})
        EXPECT_TRUE(fs::exists(dir / "out" / log)) << log;
      const std::string summary = crawlsim::test::slurp(dir / "out" / "summary.json");
      EXPECT_NE(summary.find("\"exit_code\": 130"), std::string::npos) << summary;
      // The log holds the rows up to t = 1 s (100 Hz from t = 0).
      const std::string csv = crawlsim::test::slurp(dir / "out" / "trajectory.csv");
      EXPECT_GE(std::count(csv.begin(), csv.end(), '\n'), 100);
    }
  }
}

// The stop lasts until the outermost call has returned: the next chunk of the same state
// (the REPL's next line) runs normally, with its own budget, pcall working again.
TEST(Sandbox, AfterTheBudgetFiredTheNextChunkRuns) {
  SandboxLimits small;
  small.instructions_per_call = 1'000'000;
  LuaSandbox sb(small, 1);
  EXPECT_THROW(sb.runString("while true do end", "=loop"), LuaError);
  EXPECT_FALSE(sb.stopped());
  EXPECT_NO_THROW(sb.runString("local s = 0 for i = 1, 200000 do s = s + i end\n"
                               "assert(pcall(function() return 1 end))\n"
                               "assert(not pcall(error, 'x'))\n",
                               "=next"));
}

TEST(Sandbox, AfterAnInterruptTheNextChunkRuns) {
  LuaSandbox sb;
  sb.requestInterrupt();
  EXPECT_THROW(sb.runString("while true do end", "=loop"), LuaError);
  EXPECT_NO_THROW(sb.runString("local s = 0 for i = 1, 200000 do s = s + i end", "=next"));
}
