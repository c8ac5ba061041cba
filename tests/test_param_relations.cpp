// Cross-field checks of the parameter registry (issue 11): relations two live parameters
// must keep that their ranges cannot say (decision.reach_window_start <= _end), refused
// with a message naming both fields, from the registry, scenario scripts, the REPL and
// sweeps; and the scenario options (scenario{}) with their ranges in one table.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "ScenarioSetup.h"
#include "params/ParamRegistry.h"
#include "params/ScenarioOptions.h"
#include "support/Process.h"
#include "support/RequireParam.h"
#include "support/ScratchFiles.h"

namespace fs = std::filesystem;

namespace {

using crawlsim::test::CommandResult;

fs::path scratch(const std::string& name) { return crawlsim::test::makeScratch("relations", name); }
using crawlsim::test::has;
using crawlsim::test::writeIn;

const crawlsim::ParamSpec& spec(const char* group, const char* name) { return crawlsim::test::requireParam(group, name); }

}  // namespace

TEST(ParamRelations, ReachWindowStartAfterItsEndIsRefusedNamingBoth) {
  crawlsim::ControllerParams p;  // window [0.15, 0.4]
  const auto& start = spec("decision", "reach_window_start");
  const auto& end = spec("decision", "reach_window_end");
  const std::string err = crawlsim::setParam(p, start, 0.9);
  EXPECT_NE(err.find("decision.reach_window_start = 0.9 must not exceed decision.reach_window_end = 0.4"), std::string::npos)
      << err;
  EXPECT_NE(err.find("set decision.reach_window_end first"), std::string::npos) << err;
  EXPECT_EQ(p.decision.reach_window_start, 0.15) << "a refused write leaves the value";
  const std::string errEnd = crawlsim::setParam(p, end, 0.1);
  EXPECT_NE(errEnd.find("decision.reach_window_start = 0.15 must not exceed decision.reach_window_end = 0.1"), std::string::npos)
      << errEnd;
  EXPECT_EQ(p.decision.reach_window_end, 0.4);
  // Moving the window in the order the message says works; start == end is a valid window.
  EXPECT_EQ(crawlsim::setParam(p, end, 0.95), "");
  EXPECT_EQ(crawlsim::setParam(p, start, 0.95), "");
  EXPECT_EQ(p.decision.reach_window_start, 0.95);
  EXPECT_EQ(crawlsim::checkParamRelations(p), "");
  p.decision.reach_window_end = 0.5;  // written around the registry
  EXPECT_NE(crawlsim::checkParamRelations(p).find("decision.reach_window_start = 0.95 must not exceed"), std::string::npos);
  // Every relation names two registered fields.
  for (const auto& r : crawlsim::paramRelations()) {
    for (const std::string& full : {r.lower, r.upper}) {
      const auto dot = full.find('.');
      EXPECT_NE(crawlsim::findParam(full.substr(0, dot), full.substr(dot + 1)), nullptr) << full;
    }
  }
}

TEST(ParamRelations, ScenarioScriptBreakingTheWindowIsExit2WithFileAndLine) {
  const fs::path d = scratch("script");
  const fs::path file = writeIn(d, "bad_window.lua",
                                "scenario{ name = \"bad_window\", duration = 0.2 }\n"
                                "decision.reach_window_end = 0.1\n");
  const CommandResult r = crawlsim::test::runCrawlsim("run " + file.string() + " --quiet --out " + (d / "out").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(has(r, "bad_window.lua:2:")) << r.output;
  EXPECT_TRUE(has(r, "decision.reach_window_start = 0.15 must not exceed decision.reach_window_end = 0.1")) << r.output;

  const fs::path good = writeIn(d, "moved_window.lua",
                                "scenario{ name = \"moved_window\", duration = 0.2 }\n"
                                "decision.reach_window_end = 0.95\n"
                                "decision.reach_window_start = 0.9\n");
  const CommandResult ok = crawlsim::test::runCrawlsim("run " + good.string() + " --quiet --out " + (d / "out2").string());
  EXPECT_EQ(ok.code, 0) << ok.output;
}

TEST(ParamRelations, ReplPrintsTheErrorAndKeepsTheValue) {
  const fs::path d = scratch("repl");
  const fs::path in = writeIn(d, "input.lua",
                              "decision.reach_window_start = 0.9\n"
                              "print('start', decision.reach_window_start)\n");
  const CommandResult r = crawlsim::test::runShell(std::string(CRAWLSIM_EXE) + " repl < " + in.string());
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(has(r, "decision.reach_window_start = 0.9 must not exceed decision.reach_window_end = 0.4")) << r.output;
  EXPECT_TRUE(has(r, "start\t0.15")) << r.output;
}

TEST(ParamRelations, SweepChecksEachPointsValuesTogether) {
  const fs::path d = scratch("sweep");
  const std::string base = std::string(CRAWLSIM_SOURCE_DIR) + "/scenarios/crawl_only.lua";
  // start 0.9 with the default end (0.4) breaks the window, with end 0.95 it does not:
  // the axes are applied together, so their order does not matter.
  auto sweepWithEnd = [&](const std::string& name, const std::string& end) {
    const fs::path file = writeIn(d, name + ".lua",
                                  "sweep{ name = \"w\", base = \"" + base + "\", duration = 0.2, axes = {\n"
                                  "  { name = \"decision.reach_window_start\", values = { 0.9 } },\n"
                                  "  { name = \"decision.reach_window_end\", values = { " + end + " } } } }\n");
    return crawlsim::test::runCrawlsim("sweep " + file.string() + " --quiet --out " + (d / name).string());
  };
  const CommandResult ok = sweepWithEnd("good", "0.95");
  EXPECT_EQ(ok.code, 0) << ok.output;
  const CommandResult no = sweepWithEnd("bad", "0.5");
  EXPECT_EQ(no.code, 2) << no.output;
  EXPECT_TRUE(has(no, "decision.reach_window_start = 0.9 must not exceed decision.reach_window_end = 0.5")) << no.output;
}

TEST(ParamRelations, DocsStateEachRelation) {
  const std::string doc = crawlsim::test::slurp(std::string(CRAWLSIM_SOURCE_DIR) + "/docs/scenarios.md");
  for (const auto& r : crawlsim::paramRelations()) {
    const std::string line = "`" + r.lower + "` ≤ `" + r.upper + "`";
    EXPECT_NE(doc.find(line), std::string::npos) << line << " is not in docs/scenarios.md";
  }
}

TEST(ScenarioOptions, RangesAreCheckedAtTheirEdges) {
  using crawlsim::checkOption;
  using crawlsim::scenarioOption;
  EXPECT_NE(checkOption(scenarioOption("duration"), 0), "") << "duration's range is open at 0";
  EXPECT_EQ(checkOption(scenarioOption("duration"), 3600), "");
  EXPECT_EQ(checkOption(scenarioOption("duration"), 3600.5), "must be a number in (0, 3600] s, got 3600.5");
  EXPECT_EQ(checkOption(scenarioOption("seed"), 0), "");
  EXPECT_NE(checkOption(scenarioOption("seed"), 1.5), "");
  EXPECT_EQ(checkOption(scenarioOption("seed"), 9007199254740991.0), "");
  EXPECT_NE(checkOption(scenarioOption("seed"), 9007199254740992.0), "");
  EXPECT_NE(checkOption(scenarioOption("log_dt"), std::nan("")), "");
  EXPECT_EQ(checkOption(scenarioOption("step"), 0.005), "");
  EXPECT_EQ(checkOption(scenarioOption("step"), 0.0051), "must be a number in [1e-05, 0.005] s, got 0.0051");
  EXPECT_THROW(scenarioOption("no_such_option"), std::logic_error);
}

TEST(ScenarioOptions, DefaultsAreScenarioConfigsAndTheDocsTableSaysTheSame) {
  const crawlsim::ScenarioConfig config;
  EXPECT_EQ(crawlsim::scenarioOption("duration").default_value, config.duration);
  EXPECT_EQ(crawlsim::scenarioOption("seed").default_value, static_cast<double>(config.seed));
  EXPECT_EQ(crawlsim::scenarioOption("log_dt").default_value, config.log_dt);
  EXPECT_EQ(crawlsim::scenarioOption("step").default_value, config.step);
  const std::string doc = crawlsim::test::slurp(std::string(CRAWLSIM_SOURCE_DIR) + "/docs/scenarios.md");
  for (const auto& o : crawlsim::scenarioOptions()) {
    // | `duration` | number | s | (0, 3600] | 20 | ...
    std::ostringstream row;
    row << "| `" << o.name << "` | " << o.typeName() << " | " << o.unit << (o.unit.empty() ? "" : " ")
        << "| " << o.rangeText(false) << " | " << o.defaultText() << " |";
    EXPECT_NE(doc.find(row.str()), std::string::npos) << row.str() << " is not in docs/scenarios.md";
  }
}

TEST(ScenarioOptions, ScenarioFieldOutOfRangeIsExit2NamingTheRange) {
  const fs::path d = scratch("options");
  const fs::path file = writeIn(d, "long.lua", "scenario{ name = \"long\", log_dt = 20 }\n");
  const CommandResult r = crawlsim::test::runCrawlsim("run " + file.string() + " --quiet --out " + (d / "out").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(has(r, "long.lua:1: scenario{}: field 'log_dt' must be a number in [0.001, 10] s, got 20")) << r.output;
}
