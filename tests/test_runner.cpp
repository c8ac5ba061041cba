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

namespace crawlsim {
namespace {

// A 10 ms log_dt on the default 3 ms step (not a whole number of steps): one row at the
// first step at or after each multiple of 10 ms (100 a second, never more than 12 ms
// apart); and 100 sim.step(0.01) calls in the REPL end where sim.step(1) does, not at
// 0.9 s (3 steps each).
TEST(Runner, RowsAndReplStepsKeepTimeOnAStepThatDoesNotDivideThem) {
  const fs::path dir = tempDir("grid");
  std::ofstream(dir / "s.lua") << "scenario{ name = 'grid', duration = 1.0, log_dt = 0.01 }\n";
  const auto run = runCrawlsim("run " + (dir / "s.lua").string() + " --quiet --out " + (dir / "out").string());
  ASSERT_EQ(run.code, 0) << run.output;
  std::ifstream csv(dir / "out" / "trajectory.csv");
  std::string line;
  std::getline(csv, line);  // header
  std::vector<double> t;
  while (std::getline(csv, line)) t.push_back(std::stod(line.substr(0, line.find(','))));
  ASSERT_EQ(t.size(), 100u);  // t = 0 and one per 10 ms: the run ends at 0.999 s, the step nearest 1 s
  for (std::size_t k = 1; k < t.size(); ++k) {
    EXPECT_GE(t[k], 0.01 * static_cast<double>(k) - 1e-9) << k;
    EXPECT_LT(t[k], 0.01 * static_cast<double>(k) + 0.003) << k;
  }
  std::ofstream(dir / "in.lua") << "for i = 1, 100 do sim.step(0.01) end\nprint('after_small', sim.time)\n"
                                   "sim.reset()\nsim.step(1)\nprint('after_one', sim.time)\n";
  const auto repl = runShell(std::string(CRAWLSIM_EXE) + " repl " + (dir / "s.lua").string() + " < " +
                             (dir / "in.lua").string());
  ASSERT_EQ(repl.code, 0) << repl.output;
  std::smatch a, b;
  ASSERT_TRUE(std::regex_search(repl.output, a, std::regex("after_small\\s+([0-9.]+)"))) << repl.output;
  ASSERT_TRUE(std::regex_search(repl.output, b, std::regex("after_one\\s+([0-9.]+)"))) << repl.output;
  EXPECT_NEAR(std::stod(a[1]), 1.0, 0.0015) << repl.output;
  EXPECT_EQ(a[1].str(), b[1].str());
}

}  // namespace
}  // namespace crawlsim
