// A seeded fuzz target (issue 4): ~300 malformed scripts from a fixed std::mt19937 seed
// (random tokens, truncated and byte-mutated valid scenarios, wrong types, NaN and huge
// numbers in scenario{}/mark{}/parameter tables/rules/on(), deep nesting) go through
// LuaSandbox + ScenarioApi::load in-process, without simulation. Each must end normally or
// with a LuaError (no other exception, no crash, no hang: small SandboxLimits bound it).
#include <gtest/gtest.h>

#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "LuaSandbox.h"
#include "ScenarioApi.h"
#include "ModelLoader.h"
#include "control/Parameters.h"
#include "support/PlainCrawl.h"

namespace fs = std::filesystem;

namespace {

// A valid scenario to truncate and mutate; its mark 3 cm outside the left hand's natural
// landing (the first after 4.5 s) of a plain crawl, taken from that crawl.
std::string validScenario() {
  static const crawlsim::Touchdown land =
      crawlsim::test::findPlainCrawlTouchdown(crawlsim::loadRobotModel(CRAWLSIM_MODEL_DIR "/icub_crawler.lua"), "left_arm", 4.5);
  return "scenario{ name = \"fuzz\", duration = 5.0, seed = 3, log_dt = 0.02 }\n" +
         fmt::format("mark{{ id = \"m1\", x = {:.17g}, y = {:.17g}, hand = \"left\", radius = 0.03 }}\n", land.x, land.y + 0.03) +
         "cpg.mu = 0.25 decision.touch_time = 0.4\n"
         "at(1.0, function() cpg.k_stance = 30 end)\n"
         "every(0.5, function() if sim.fell() then print(sim.time) end end)\n"
         "on(\"reached\", function(id, hand, err) print(id, hand, err) end)\n"
         "rules.choose_hand = function(mark) return \"left\" end\n"
         "local h = require \"helpers\"\n"
         "expect.reached(\"m1\", 0.03)\n"
         "expect.that(\"ok\", function() return h.near(1, 1, 0) end)\n";
}

const std::vector<std::string> kTokens = {
    "scenario", "mark", "at", "every", "on", "rules", "expect", "sim", "cpg", "gait", "discrete", "decision",
    "{", "}", "(", ")", "[", "]", "=", "==", ",", ".", "..", "...", ":", ";", "function", "end", "local", "if",
    "then", "else", "while", "do", "for", "in", "return", "nil", "true", "false", "not", "and", "or", "#",
    "\"x\"", "'m1'", "[[long]]", "1", "0", "-1", "1e308", "0/0", "math.huge", "-math.huge", "\"\\27Lua\"",
    "id", "x", "y", "radius", "hand", "name", "duration", "seed", "mu", "choose_hand", "release", "goto", "::l::",
    "require", "load", "pcall", "error", "setmetatable", "string.rep", "\n", " ", "--", "--[[", "]]"};

const std::vector<std::string> kValues = {
    "nil", "true", "false", "0", "-1", "1e308", "-1e308", "0/0", "-(0/0)", "math.huge", "-math.huge", "1e-320",
    "9007199254740993", "math.mininteger", "math.maxinteger", "\"\"", "\"left\"", "\"right\"", "\"up\"",
    "string.rep('x', 1000)", "{}", "{1, 2, 3}", "{x = 1}", "function() end", "print", "coroutine.create(print)",
    "setmetatable({}, {__index = function() error('meta') end})", "setmetatable({}, {__tostring = function() return 1 end})",
    "0.5", "3", "\"1\"", "1.5e3"};

const std::vector<std::string> kScenarioFields = {"name", "duration", "seed", "model", "log_dt", "step", "description", "nme", "1"};
const std::vector<std::string> kMarkFields = {"id", "x", "y", "radius", "hand", "hnd", "z"};
const std::vector<std::string> kParams = {"cpg.mu", "cpg.k_stance", "gait.arm_scale", "discrete.gamma",
                                          "decision.hold_through_stance", "decision.touch_time", "cpg.nope", "sim.time"};

template <class T>
const T& pick(std::mt19937& rng, const std::vector<T>& v) {
  return v[std::uniform_int_distribution<std::size_t>(0, v.size() - 1)(rng)];
}

int uniform(std::mt19937& rng, int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); }

std::string table(std::mt19937& rng, const std::vector<std::string>& fields) {
  std::string s = "{";
  const int n = uniform(rng, 0, 5);
  for (int i = 0; i < n; ++i) {
    s += (uniform(rng, 0, 5) == 0 ? "[" + pick(rng, kValues) + "]" : pick(rng, fields)) + " = " + pick(rng, kValues);
    s += i + 1 < n ? ", " : "";
  }
  return s + "}";
}

std::string generate(std::mt19937& rng, int kind) {
  std::string s;
  switch (kind) {
    case 0: {  // random tokens
      const int n = uniform(rng, 1, 60);
      for (int i = 0; i < n; ++i) s += pick(rng, kTokens) + " ";
      break;
    }
    case 1: {  // truncated valid scenario
      const std::string v = validScenario();
      s = v.substr(0, static_cast<std::size_t>(uniform(rng, 0, static_cast<int>(v.size()))));
      break;
    }
    case 2: {  // byte mutations of a valid scenario
      s = validScenario();
      const int n = uniform(rng, 1, 8);
      for (int i = 0; i < n; ++i) s[static_cast<std::size_t>(uniform(rng, 0, static_cast<int>(s.size()) - 1))] =
                                     static_cast<char>(uniform(rng, 0, 255));
      break;
    }
    case 3: {  // wrong types and odd numbers in the API
      const int n = uniform(rng, 1, 6);
      for (int i = 0; i < n; ++i) {
        switch (uniform(rng, 0, 8)) {
          case 0: s += "scenario" + table(rng, kScenarioFields) + "\n"; break;
          case 1: s += "mark" + table(rng, kMarkFields) + "\n"; break;
          case 2: s += pick(rng, kParams) + " = " + pick(rng, kValues) + "\n"; break;
          case 3: s += "rules." + pick(rng, std::vector<std::string>{"choose_hand", "release", "is_reachable", "can_start_reach", "x"}) +
                       " = " + pick(rng, kValues) + "\n"; break;
          case 4: s += "on(" + pick(rng, kValues) + ", " + pick(rng, kValues) + ")\n"; break;
          case 5: s += "at(" + pick(rng, kValues) + ", " + pick(rng, kValues) + ")\n"; break;
          case 6: s += "every(" + pick(rng, kValues) + ", " + pick(rng, kValues) + ")\n"; break;
          case 7: s += "expect." + pick(rng, std::vector<std::string>{"reached", "no_fall", "speed_at_least", "that", "nope"}) +
                       "(" + pick(rng, kValues) + ", " + pick(rng, kValues) + ")\n"; break;
          default: s += "local v = sim." + pick(rng, std::vector<std::string>{"time", "mark('m1')", "torso()", "events()", "nope"}) + "\n";
        }
      }
      break;
    }
    default: {  // deep nesting
      const int depth = uniform(rng, 50, 400);
      const std::string open[] = {"{", "(", "function() ", "{{", "[["};
      const std::string close[] = {"}", ")", " end", "}}", "]]"};
      const int k = uniform(rng, 0, 4);
      s = "local t = ";
      for (int i = 0; i < depth; ++i) s += open[k];
      s += "1";
      const int closes = uniform(rng, 0, 1) ? depth : uniform(rng, 0, depth);
      for (int i = 0; i < closes; ++i) s += close[k];
      s += "\n";
    }
  }
  return s;
}

}  // namespace

TEST(Fuzz, MalformedScriptsEndWithLuaErrorOnly) {
  std::mt19937 rng(20070402);  // fixed seed: the same 300 scripts every run
  const fs::path dir = fs::temp_directory_path() / "crawlsim_fuzz";
  fs::remove_all(dir);
  fs::create_directories(dir);
  fs::copy(fs::path(CRAWLSIM_SOURCE_DIR) / "scenarios" / "lib", dir / "lib", fs::copy_options::recursive);
  const fs::path file = dir / "fuzz.lua";
  int errors = 0, loaded = 0;
  for (int i = 0; i < 300; ++i) {
    const std::string script = generate(rng, i % 5);
    std::ofstream(file, std::ios::binary | std::ios::trunc) << script;
    crawlsim::SandboxLimits limits;
    limits.memory_bytes = 16u << 20;
    limits.instructions_per_call = 2'000'000;
    try {
      crawlsim::LuaSandbox sb(limits, 1);
      sb.setModuleDirectory((dir / "lib").string());
      crawlsim::ControllerParams params;
      crawlsim::ScenarioApi api(sb, params);
      api.load(file.string());
      ++loaded;
    } catch (const crawlsim::LuaError& e) {
      ++errors;
      EXPECT_FALSE(std::string(e.what()).empty()) << "script " << i;
    } catch (const std::exception& e) {
      ADD_FAILURE() << "script " << i << " threw a non-Lua exception: " << e.what() << "\n" << script;
    } catch (...) {
      ADD_FAILURE() << "script " << i << " threw an unknown exception\n" << script;
    }
    // No wall-clock check (issue 6: tests never time anything): a runaway script is stopped
    // by the instruction budget (Sandbox tests), a real hang by ctest's timeout.
  }
  EXPECT_GT(errors, 100);  // malformed input mostly fails...
  EXPECT_GT(loaded, 0);    // ...but some of it is valid Lua
}
