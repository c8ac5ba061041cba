// The one loop (sim/Runner) and run state as data: every command steps through the same
// Runner, so the REPL sees the events `run` sees; a run resets exactly to its start and
// a snapshot taken at t branches into identical runs.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>

#include "app/ScenarioSession.h"
#include "sim/TrajectoryLog.h"
#include "support/Process.h"

namespace fs = std::filesystem;
using crawlsim::test::runCrawlsim;
using crawlsim::test::runShell;
using crawlsim::test::slurp;

namespace crawlsim {
namespace {

const std::string kData = std::string(CRAWLSIM_SOURCE_DIR) + "/tests/data/";

fs::path tempDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("crawlsim_runner_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

long countAfter(const std::string& out, const std::string& key) {
  std::smatch m;
  if (!std::regex_search(out, m, std::regex(key + "\\s+([0-9]+)"))) return -1;
  return std::stol(m[1]);
}

TEST(Runner, ReplFiresEventCallbacksExactlyAsRun) {
  const fs::path dir = tempDir("stance");
  const auto run = runCrawlsim("run " + kData + "stance_count.lua --quiet --out " + dir.string());
  ASSERT_EQ(run.code, 0) << run.output;
  const long inRun = countAfter(run.output, "stance_events");
  std::ofstream(dir / "input.lua") << "sim.step(5)\nprint('repl_stance_events', stance_events)\n";
  const auto repl = runShell(std::string(CRAWLSIM_EXE) + " repl " + kData + "stance_count.lua < " + (dir / "input.lua").string());
  ASSERT_EQ(repl.code, 0) << repl.output;
  const long inRepl = countAfter(repl.output, "repl_stance_events");
  std::printf("[ measured ] stance events in 5 s: run %ld, repl %ld\n", inRun, inRepl);
  EXPECT_GE(inRun, 8) << run.output;  // four limbs, a stride of ~1.4 s: ~3.5 onsets each
  EXPECT_EQ(inRepl, inRun) << repl.output;
}


std::unique_ptr<ScenarioSession> openOrFail(const std::string& file) {
  auto s = std::make_unique<ScenarioSession>(file);
  std::string error;
  EXPECT_EQ(s->open(OpenOptions{}, error), kExitOk) << error;
  return s;
}

TEST(Runner, ResetThenRunWritesTheBytesOfAFreshRun) {
  const fs::path dir = tempDir("reset");
  const std::string file = kData + "reset_probe.lua";
  const double T = 4.0;
  {  // a fresh run
    auto s = openOrFail(file);
    TrajectoryLog log;
    log.open((dir / "fresh.csv").string());
    log.setEverySteps(5);
    s->runner().addObserver(&log);
    s->runner().start();
    ASSERT_TRUE(s->runner().runUntil(T));
    s->runner().finish();
  }
  {  // a run that changes everything it can, then sim.reset() and the same run
    auto s = openOrFail(file);
    s->runner().start();
    ASSERT_TRUE(s->runner().runUntil(2.5));
    s->lua().runString("cpg.k_stance = 20; discrete.gamma = 10; mark{ id = 'extra', x = 0.9, y = 0.0 }; "
                       "at(3.0, function() cpg.mu = 0.4 end); on('stance', function() cpg.nu = 0.5 end)",
                       "=test");
    ASSERT_TRUE(s->runner().runUntil(3.5));
    TrajectoryLog log;
    log.open((dir / "reset.csv").string());
    log.setEverySteps(5);
    s->runner().addObserver(&log);
    s->reset();
    EXPECT_EQ(s->sim().getTime(), 0.0);
    EXPECT_EQ(s->sim().controller().decision().marks().size(), 1u);
    ASSERT_TRUE(s->runner().runUntil(T));
    s->runner().finish();
  }
  const std::string fresh = slurp(dir / "fresh.csv"), reset = slurp(dir / "reset.csv");
  ASSERT_GT(fresh.size(), 10000u);
  EXPECT_TRUE(fresh == reset) << "sizes " << fresh.size() << " vs " << reset.size();
}

TEST(Runner, SnapshotAtTBranchesIntoIdenticalRuns) {
  const fs::path dir = tempDir("branch");
  auto s = openOrFail(kData + "reset_probe.lua");
  Runner& runner = s->runner();
  runner.start();
  ASSERT_TRUE(runner.runUntil(1.5));
  const SessionSnapshot at = s->saveState();
  std::string bytes[2];
  for (int k = 0; k < 2; ++k) {
    if (k == 1) s->restoreState(at);
    TrajectoryLog log;
    log.open((dir / ("branch" + std::to_string(k) + ".csv")).string());
    runner.addObserver(&log);
    ASSERT_TRUE(runner.runUntil(6.5));  // t + 5 s, past the at(1.0) timer and a reach window
    runner.removeObserver(&log);
    log.close();
    bytes[k] = slurp(dir / ("branch" + std::to_string(k) + ".csv"));
  }
  ASSERT_GT(bytes[0].size(), 10000u);
  EXPECT_TRUE(bytes[0] == bytes[1]) << "sizes " << bytes[0].size() << " vs " << bytes[1].size();
}

TEST(Runner, StopRequestEndsRunUntilAtTheNextStep) {
  auto s = openOrFail(kData + "reset_probe.lua");
  s->runner().start();
  s->runner().requestStop();
  EXPECT_FALSE(s->runner().runUntil(1.0));
  EXPECT_EQ(s->sim().getStepCount(), 0);
  EXPECT_TRUE(s->runner().runUntil(0.1));  // the request was consumed
  EXPECT_EQ(s->sim().getStepCount(), std::lround(0.1 / s->sim().getStepSize()));
}

// A crawl of 600 s goes past 100 m: distance is not divergence.
TEST(Runner, LongCrawlPast100mIsNoDivergence) {
  const fs::path dir = tempDir("long");
  const auto r = runCrawlsim("run " + kData + "long_crawl.lua --quiet --out " + dir.string());
  EXPECT_EQ(r.code, 0) << r.output;
  const auto j = nlohmann::json::parse(slurp(dir / "summary.json"));
  std::printf("[ measured ] 600 s crawl: %.1f m, exit %d\n", j["distance_m"].get<double>(), r.code);
  EXPECT_GT(j["distance_m"].get<double>(), 100.0);
  EXPECT_NEAR(j["sim_time_s"].get<double>(), 600.0, 1e-6);
}

}  // namespace
}  // namespace crawlsim
