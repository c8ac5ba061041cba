// Issue 11's typed options: on/off live parameters are booleans end to end (registry, Lua,
// REPL, sweeps), the physics' integrator is a scenario{} option (an enumerated one, with
// "did you mean"), scenario options keep their cross-field relation (log_dt >= step), and
// the physics' whole state is its SimTK::State (the held servo command and the friction
// stretch are discrete variables in it: a State copy restored alone replays the run).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ModelLoader.h"
#include "ScenarioSetup.h"
#include "app/ScenarioSession.h"
#include "params/ParamRegistry.h"
#include "params/ScenarioOptions.h"
#include "physics/CrawlerSystemImpl.h"
#include "support/Process.h"
#include "support/RequireParam.h"
#include "support/ScratchFiles.h"

namespace fs = std::filesystem;

namespace crawlsim {
// The physics' Simbody objects (CrawlerSystem befriends this struct; the same definition as
// tests/test_integrator.cpp's).
struct CrawlerSystemTestAccess {
  static CrawlerSystem::Impl& impl(CrawlerSystem& s) { return *s.impl_; }
};
}  // namespace crawlsim

namespace {

using crawlsim::test::CommandResult;
using crawlsim::test::slurp;

fs::path scratch(const std::string& name) { return crawlsim::test::makeScratch("typed", name); }
using crawlsim::test::has;
using crawlsim::test::writeIn;

const crawlsim::ParamSpec& spec(const char* group, const char* name) { return crawlsim::test::requireParam(group, name); }

// --- Booleans ---

// Every on/off switch the controller tests is a boolean of the registry.
TEST(TypedParams, TheSwitchesAreBooleans) {
  for (const char* full : {"decision.freeze_on_touchdown", "decision.anchor_stance", "decision.anchor_nominal",
                           "decision.aim_at_ground", "decision.safety_check", "decision.landing_calibration",
                           "decision.hold_through_stance", "heading.hold", "planner.enabled"}) {
    const std::string f(full);
    const auto dot = f.find('.');
    const crawlsim::ParamSpec* s = crawlsim::findParam(f.substr(0, dot), f.substr(dot + 1));
    ASSERT_NE(s, nullptr) << f;
    EXPECT_TRUE(s->isBoolean()) << f;
    EXPECT_STREQ(s->typeName(), "boolean") << f;
  }
  EXPECT_FALSE(spec("cpg", "mu").isBoolean());
}

TEST(TypedParams, ANumberForABooleanIsRefusedNamingItAndTheReverse) {
  crawlsim::ControllerParams p;
  EXPECT_EQ(crawlsim::setParam(p, spec("decision", "safety_check"), 0.0),
            "decision.safety_check is a boolean: set it to true or false, not the number 0");
  EXPECT_TRUE(p.decision.safety_check) << "a refused write changed the parameter";
  EXPECT_EQ(crawlsim::setParam(p, spec("cpg", "mu"), true), "cpg.mu is a number in [0.02, 0.8] rad, not the boolean true");
  EXPECT_EQ(p.cpg.mu, crawlsim::ControllerParams{}.cpg.mu);
  EXPECT_EQ(crawlsim::setParam(p, spec("decision", "safety_check"), false), "");
  EXPECT_FALSE(p.decision.safety_check);
  EXPECT_FALSE(crawlsim::sameParams(p, crawlsim::ControllerParams{}));
}

// From a scenario file: exit 2, the message names the parameter (file:line first).
TEST(TypedParams, LuaNumberForABooleanIsExit2NamingIt) {
  const fs::path d = scratch("lua_number");
  const fs::path file = writeIn(d, "num.lua", "scenario{ name = \"num\", duration = 0.1 }\ndecision.safety_check = 0\n");
  const CommandResult r = crawlsim::test::runCrawlsim("run " + file.string() + " --quiet --out " + (d / "out").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(has(r, "num.lua:2: decision.safety_check is a boolean: set it to true or false, not the number 0")) << r.output;

  const fs::path back = writeIn(d, "bool.lua", "scenario{ name = \"bool\", duration = 0.1 }\ncpg.mu = true\n");
  const CommandResult r2 = crawlsim::test::runCrawlsim("run " + back.string() + " --quiet --out " + (d / "out2").string());
  EXPECT_EQ(r2.code, 2) << r2.output;
  EXPECT_TRUE(has(r2, "bool.lua:2: cpg.mu is a number in [0.02, 0.8] rad, not the boolean true")) << r2.output;

  const fs::path str = writeIn(d, "str.lua", "scenario{ name = \"str\", duration = 0.1 }\nplanner.enabled = \"yes\"\n");
  const CommandResult r3 = crawlsim::test::runCrawlsim("run " + str.string() + " --quiet --out " + (d / "out3").string());
  EXPECT_EQ(r3.code, 2) << r3.output;
  EXPECT_TRUE(has(r3, "str.lua:2: planner.enabled is a boolean: set it to true or false, got string")) << r3.output;
}

// true/false written from Lua reach the controller's parameters and read back as booleans.
TEST(TypedParams, TrueFalseRoundTripThroughLua) {
  const fs::path d = scratch("roundtrip");
  const fs::path file = writeIn(d, "rt.lua",
                                "scenario{ name = \"rt\", duration = 0.1 }\n"
                                "decision.safety_check = false\n"
                                "heading.hold = true\n"
                                "assert(decision.safety_check == false and type(decision.safety_check) == 'boolean')\n"
                                "assert(heading.hold == true)\n"
                                "local seen = {}\n"
                                "for k, v in pairs(planner) do seen[k] = v end\n"
                                "assert(seen.enabled == false and type(seen.horizon) == 'number')\n");
  crawlsim::ScenarioSession session(file.string());
  std::string error;
  ASSERT_EQ(session.open(crawlsim::OpenOptions{}, error), 0) << error;
  EXPECT_FALSE(session.api().params().decision.safety_check);
  EXPECT_TRUE(session.api().params().heading.hold);
  EXPECT_FALSE(session.api().params().planner.enabled);
}

TEST(TypedParams, TrueFalseRoundTripThroughTheReplWithTheTypeInHelpAndParams) {
  const fs::path d = scratch("repl");
  const fs::path in = writeIn(d, "in.lua",
                              "decision.safety_check = false\n"
                              "print('v1', decision.safety_check, type(decision.safety_check))\n"
                              "decision.safety_check = true\n"
                              "print('v2', decision.safety_check)\n"
                              "decision.safety_check = 1\n"
                              "help('decision.safety_check')\n"
                              "help('cpg.mu')\n"
                              "print(params())\n");
  const CommandResult r = crawlsim::test::runShell(std::string(CRAWLSIM_EXE) + " repl " + CRAWLSIM_SOURCE_DIR +
                                                   "/scenarios/crawl.lua < " + in.string());
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(has(r, "v1\tfalse\tboolean\n")) << r.output;
  EXPECT_TRUE(has(r, "v2\ttrue\n")) << r.output;
  EXPECT_TRUE(has(r, "decision.safety_check is a boolean: set it to true or false, not the number 1")) << r.output;
  EXPECT_TRUE(has(r, "decision.safety_check  boolean (true or false)\n")) << r.output;
  EXPECT_TRUE(has(r, "cpg.mu  number [0.02, 0.8] rad\n")) << r.output;
  EXPECT_TRUE(has(r, "decision.safety_check          = true       boolean")) << r.output;
  EXPECT_TRUE(has(r, "cpg.mu                         = 0.3        number [0.02, 0.8] rad")) << r.output;
}

// A sweep axis over a boolean takes true/false; numbers are refused before anything runs.
TEST(TypedParams, SweepAxisOverABooleanTakesBooleansOnly) {
  const fs::path d = scratch("sweep");
  const std::string base = std::string(CRAWLSIM_SOURCE_DIR) + "/scenarios/crawl.lua";
  const fs::path bad = writeIn(d, "bad.lua",
                               "sweep{ name = \"bad\", base = \"" + base + "\", duration = 0.2,\n"
                               "  axes = { { name = \"decision.safety_check\", values = { 0, 1 } } } }\n");
  const CommandResult r = crawlsim::test::runCrawlsim("sweep " + bad.string() + " --out " + (d / "bad").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(has(r, "'decision.safety_check': value 1 (0): decision.safety_check is a boolean: set it to true or false")) << r.output;

  const fs::path good = writeIn(d, "good.lua",
                                "sweep{ name = \"good\", base = \"" + base + "\", duration = 0.2,\n"
                                "  axes = { { name = \"decision.safety_check\", values = { false, true } } } }\n");
  const CommandResult g = crawlsim::test::runCrawlsim("sweep " + good.string() + " --jobs 1 --out " + (d / "good").string());
  EXPECT_EQ(g.code, 0) << g.output;
  const std::string csv = slurp(d / "good" / "results.csv");
  EXPECT_EQ(csv.rfind("index,decision.safety_check,", 0), 0u) << csv;
  EXPECT_NE(csv.find("\n0,0,"), std::string::npos) << csv;  // false as 0, like the stored sweeps' CSVs
  EXPECT_NE(csv.find("\n1,1,"), std::string::npos) << csv;
}

// --- scenario{ integrator = } and the options' relation ---

TEST(ScenarioIntegrator, ChoicesAreThePhysicsNamesAndTheDefaultIsPhysicsOptions) {
  const crawlsim::OptionSpec& o = crawlsim::scenarioOption("integrator");
  ASSERT_TRUE(o.isChoice());
  std::vector<std::string> physics;
  for (crawlsim::Integrator i : {crawlsim::Integrator::SemiExplicitEuler, crawlsim::Integrator::ImplicitDamping,
                                 crawlsim::Integrator::ImplicitSpringDamper, crawlsim::Integrator::ImplicitContact})
    physics.emplace_back(crawlsim::getIntegratorName(i));
  EXPECT_EQ(o.choices, physics);
  EXPECT_EQ(o.default_choice, crawlsim::getIntegratorName(crawlsim::PhysicsOptions{}.integrator));
  EXPECT_EQ(crawlsim::scenarioOption("step").default_value, crawlsim::PhysicsOptions{}.step);
  EXPECT_EQ(crawlsim::ScenarioConfig{}.integrator, o.default_choice);
}

nlohmann::json runAndReadSummary(const fs::path& d, const std::string& scenario, int expected_code) {
  const fs::path file = writeIn(d, "s.lua", scenario);
  const CommandResult r = crawlsim::test::runCrawlsim("run " + file.string() + " --quiet --out " + (d / "out").string());
  EXPECT_EQ(r.code, expected_code) << r.output;
  return nlohmann::json::parse(slurp(d / "out" / "summary.json"));
}

TEST(ScenarioIntegrator, ImplicitSpringDamperRunsAndSummaryRecordsIt) {
  const auto j = runAndReadSummary(scratch("isd"),
                                   "scenario{ name = \"isd\", duration = 1.0, integrator = \"implicit-spring-damper\" }\n"
                                   "expect.no_fall()\n",
                                   0);
  EXPECT_EQ(j["physics"]["integrator"], "implicit-spring-damper");
  EXPECT_EQ(j["physics"]["step_s"], 0.003);
  EXPECT_GT(j["distance_m"].get<double>(), 0.0);
  const auto def = runAndReadSummary(scratch("default"), "scenario{ name = \"def\", duration = 0.2 }\n", 0);
  EXPECT_EQ(def["physics"]["integrator"], "implicit-contact");
}

TEST(ScenarioIntegrator, AMisspelledNameIsExit2WithDidYouMean) {
  const fs::path d = scratch("typo");
  const fs::path file = writeIn(d, "typo.lua", "scenario{ name = \"typo\", integrator = \"implict-spring-damper\" }\n");
  const CommandResult r = crawlsim::test::runCrawlsim("run " + file.string() + " --quiet --out " + (d / "out").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(has(r, "typo.lua:1: scenario{}: field 'integrator' must be one of semi-explicit-euler, implicit-damping, "
                     "implicit-spring-damper, implicit-contact, got 'implict-spring-damper' (did you mean "
                     "'implicit-spring-damper'?)"))
      << r.output;
  const fs::path num = writeIn(d, "num.lua", "scenario{ name = \"num\", integrator = 2 }\n");
  const CommandResult r2 = crawlsim::test::runCrawlsim("run " + num.string() + " --quiet --out " + (d / "out2").string());
  EXPECT_EQ(r2.code, 2) << r2.output;
  EXPECT_TRUE(has(r2, "field 'integrator' must be a string, got number")) << r2.output;
}

TEST(ScenarioOptions, LogDtBelowTheStepIsExit2NamingBoth) {
  const fs::path d = scratch("logdt");
  const fs::path file = writeIn(d, "fine.lua", "scenario{ name = \"fine\", log_dt = 0.001, step = 0.002 }\n");
  const CommandResult r = crawlsim::test::runCrawlsim("run " + file.string() + " --quiet --out " + (d / "out").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(has(r, "fine.lua:1: scenario{}: field 'log_dt' log_dt = 0.001 must not be less than step = 0.002")) << r.output;
  // Equal is fine: a row every step.
  const fs::path ok = writeIn(d, "ok.lua", "scenario{ name = \"ok\", duration = 0.01, log_dt = 0.002, step = 0.002 }\n");
  EXPECT_EQ(crawlsim::test::runCrawlsim("run " + ok.string() + " --quiet --out " + (d / "ok").string()).code, 0);
}

// --- The physics' state is its SimTK::State ---

// A command the servos hold: the posture with the shoulders and hips swinging (not the
// controller: this is the physics alone), so the hands slide and the friction springs stretch.
crawlsim::JointCommand scriptedCommand(const crawlsim::JointCommand& posture, long k) {
  crawlsim::JointCommand c = posture;
  const double t = 0.002 * static_cast<double>(k);
  for (int n = 0; n < crawlsim::kNumJoints; ++n) c.target[n] += 0.25 * std::sin(2 * M_PI * t + n);
  return c;
}

// The sensors' bytes after each of `steps` steps from where `sys` is, commanding as the
// scripted run does from step k on.
std::string runOn(crawlsim::CrawlerSystem& sys, long k, long steps) {
  std::string bytes;
  crawlsim::RobotSensors s;
  for (long i = 0; i < steps; ++i, ++k) {
    sys.step();
    sys.readSensors(s);
    bytes.append(reinterpret_cast<const char*>(s.q.data()), sizeof(double) * s.q.size());
    bytes.append(reinterpret_cast<const char*>(s.qdot.data()), sizeof(double) * s.qdot.size());
    bytes.append(reinterpret_cast<const char*>(s.torso_position.data()), sizeof(double) * 3);
    for (const auto& c : s.contact) bytes.append(reinterpret_cast<const char*>(&c.normal_force), sizeof(double));
    sys.setCommand(scriptedCommand(sys.getInitialCommand(), k + 1));
  }
  return bytes;
}

TEST(PhysicsState, AStateCopyRestoredAloneReproducesTheTrajectory) {
  using crawlsim::Integrator;
  const crawlsim::RobotModel model = crawlsim::loadRobotModel(CRAWLSIM_MODEL_DIR "/icub_crawler.lua");
  for (Integrator integrator : {Integrator::SemiExplicitEuler, Integrator::ImplicitDamping, Integrator::ImplicitSpringDamper}) {
    SCOPED_TRACE(crawlsim::getIntegratorName(integrator));
    crawlsim::PhysicsOptions opt;
    opt.integrator = integrator;
    crawlsim::CrawlerSystem a(model, opt);
    a.initialize();
    const long n = 400;  // 0.8 s: on hands and knees, sliding
    runOn(a, 0, n);
    // The State alone, copied: no command, no stretch, no step count beside it.
    crawlsim::CrawlerSystem::Impl& ia = crawlsim::CrawlerSystemTestAccess::impl(a);
    const SimTK::State copy = ia.getState();
    // What the copy must carry for the test to mean anything: a held command that is not
    // the posture and friction springs stretched.
    EXPECT_NE(ia.getCommand(copy).target[0], a.getInitialCommand().target[0]);
    double stretch = 0;
    for (const auto& v : ia.getStretch(copy)) stretch += v.norm();
    EXPECT_GT(stretch, 0.0) << "no friction spring stretched at the copy";
    const std::string expected = runOn(a, n, 300);

    crawlsim::CrawlerSystem b(model, opt);  // another system: nothing of a's beside the State
    b.initialize();
    auto data = std::make_shared<crawlsim::PhysicsSnapshot::Data>();
    data->state = copy;
    b.restoreState(crawlsim::PhysicsSnapshot(std::move(data)));
    EXPECT_EQ(b.getStepCount(), n);
    const std::string replayed = runOn(b, n, 300);
    ASSERT_EQ(replayed.size(), expected.size());
    EXPECT_TRUE(std::memcmp(replayed.data(), expected.data(), expected.size()) == 0)
        << "the run from the restored State differs from the run it was copied from";
  }
}

}  // namespace
