// The sandbox (issue 4, item 3): nothing escapes it (no os, io, package, debug, dofile,
// loadfile, string.dump, bytecode), runaway scripts end with the budget error (top level
// and callbacks), the allocator cap ends a memory hog, require loads only from the
// scenario library folder.
#include <gtest/gtest.h>

#include "support/Process.h"
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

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
  EXPECT_NE(r.output.find("at t=0.500 s"), std::string::npos) << r.output;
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
                         "assert(h.natural_landing.left.x == 1.442)\n"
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
