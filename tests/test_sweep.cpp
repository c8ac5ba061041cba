// `crawlsim sweep`: every point independent and deterministic, so the number of jobs and
// the sharding never change results.csv; finished points are skipped on resume.
#include <gtest/gtest.h>

#include "support/Process.h"
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

using Result = crawlsim::test::CommandResult;

using crawlsim::test::runCrawlsim;

using crawlsim::test::slurp;

fs::path fresh(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("crawlsim_sweep_" + name);
  fs::remove_all(d);
  return d;
}

const std::string kSweep = std::string(CRAWLSIM_SOURCE_DIR) + "/tests/data/tiny_sweep.lua";

}  // namespace

TEST(Sweep, JobsAndShardsGiveTheSameResults) {
  const fs::path one = fresh("jobs1"), two = fresh("jobs2");
  auto r1 = runCrawlsim("sweep " + kSweep + " --out " + one.string() + " --jobs 1 --quiet");
  ASSERT_EQ(r1.code, 0) << r1.output;
  auto r2 = runCrawlsim("sweep " + kSweep + " --out " + two.string() + " --jobs 2 --quiet");
  ASSERT_EQ(r2.code, 0) << r2.output;
  const std::string whole = slurp(one / "results.csv");
  EXPECT_EQ(std::count(whole.begin(), whole.end(), '\n'), 7) << whole;  // header + 6 points
  EXPECT_NE(whole.find("reached"), std::string::npos);
  EXPECT_TRUE(whole == slurp(two / "results.csv")) << "--jobs 2 changed results.csv";

  std::string dirs;
  for (int i = 1; i <= 3; ++i) {
    const fs::path d = fresh("shard" + std::to_string(i));
    auto r = runCrawlsim("sweep " + kSweep + " --out " + d.string() + " --jobs 1 --quiet --shard " + std::to_string(i) + "/3");
    ASSERT_EQ(r.code, 0) << r.output;
    const std::string part = slurp(d / "results.csv");
    EXPECT_EQ(std::count(part.begin(), part.end(), '\n'), 3) << part;  // header + 2 points
    dirs += " " + d.string();
  }
  const fs::path merged = fresh("merged");
  auto m = runCrawlsim("sweep-merge" + dirs + " --out " + merged.string());
  ASSERT_EQ(m.code, 0) << m.output;
  EXPECT_TRUE(whole == slurp(merged / "results.csv")) << "merged shards differ from the whole sweep";
}

// The outcome columns of a reached mark: recovery within the run, no refusal, no fall.
TEST(Sweep, OutcomeColumnsOfAReachedMark) {
  const fs::path d = fresh("recovery");
  auto r = runCrawlsim("sweep " + std::string(CRAWLSIM_SOURCE_DIR) + "/tests/data/recovery_sweep.lua --out " +
                       d.string() + " --jobs 1 --quiet");
  ASSERT_EQ(r.code, 0) << r.output;
  std::istringstream csv(slurp(d / "results.csv"));
  std::string header, row;
  std::getline(csv, header);
  std::getline(csv, row);
  auto split = [](const std::string& line) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    return cells;
  };
  const auto names = split(header), cells = split(row);
  ASSERT_EQ(names.size(), cells.size()) << header << "\n" << row;
  auto cell = [&](const std::string& name) {
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == name) return cells[i];
    ADD_FAILURE() << "no column " << name << " in " << header;
    return std::string();
  };
  EXPECT_EQ(cell("reached"), "1");
  EXPECT_EQ(cell("fell"), "0");
  EXPECT_EQ(cell("unsafe_skips"), "0");
  const std::string rec = cell("recovery_time_s");
  ASSERT_FALSE(rec.empty()) << "the gait never recovered within the run: " << row;
  const double t = std::stod(rec);
  EXPECT_GE(t, 0.0);
  EXPECT_LE(t, 11.0 - 1.0);  // the 1 s window ends within the run
  EXPECT_GT(std::stod(cell("recovery_ratio")), 0.8);
}

TEST(Sweep, ResumeSkipsFinishedPoints) {
  const fs::path d = fresh("resume");
  ASSERT_EQ(runCrawlsim("sweep " + kSweep + " --out " + d.string() + " --jobs 2 --quiet --shard 1/2").code, 0);
  const std::string before = slurp(d / "results.csv");
  // Run the whole sweep into the same folder: the 3 finished points are not redone.
  auto r = runCrawlsim("sweep " + kSweep + " --out " + d.string() + " --jobs 2 --quiet");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("6 points in this shard (3 already done, 3 run)"), std::string::npos) << r.output;
  const fs::path ref = fresh("resume_ref");
  ASSERT_EQ(runCrawlsim("sweep " + kSweep + " --out " + ref.string() + " --jobs 2 --quiet").code, 0);
  EXPECT_TRUE(slurp(d / "results.csv") == slurp(ref / "results.csv"));
  EXPECT_NE(before, slurp(d / "results.csv"));
}

TEST(Sweep, BadSweepFileIsExit2) {
  const fs::path f = fs::temp_directory_path() / "crawlsim_bad_sweep.lua";
  std::ofstream(f) << "sweep{ name = 'x', base = '" << CRAWLSIM_SOURCE_DIR << "/scenarios/crawl.lua', axes = {}, stepz = 1 }\n";
  auto r = runCrawlsim("sweep " + f.string() + " --out " + fresh("bad").string());
  EXPECT_EQ(r.code, 2) << r.output;
  auto s = runCrawlsim("sweep " + kSweep + " --out " + fresh("badshard").string() + " --shard 4/3");
  EXPECT_EQ(s.code, 2) << s.output;
}
