// `crawlsim sweep`: every point independent and deterministic, so the number of jobs and
// the sharding never change results.csv; finished points are skipped on resume, but only
// when their key says this very sweep made them; bad axes stop the sweep before it runs.
#include <gtest/gtest.h>

#include "support/Process.h"
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <map>
#include <filesystem>
#include <fstream>
#include <functional>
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

void writeFile(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

// results.csv as rows of column -> cell; a quoted cell (the error and reason columns, whose
// texts hold commas) is read to its closing quote and unquoted.
std::vector<std::map<std::string, std::string>> readCsv(const fs::path& p) {
  auto split = [](const std::string& line) {
    std::vector<std::string> cells(1);
    bool quoted = false;
    for (std::size_t i = 0; i < line.size(); ++i) {
      const char c = line[i];
      if (quoted && c == '"' && i + 1 < line.size() && line[i + 1] == '"') cells.back() += '"', ++i;
      else if (c == '"') quoted = !quoted;
      else if (c == ',' && !quoted) cells.emplace_back();
      else cells.back() += c;
    }
    return cells;
  };
  std::istringstream csv(slurp(p));
  std::string header, line;
  std::getline(csv, header);
  const std::vector<std::string> names = split(header);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(csv, line)) {
    const auto cells = split(line);
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < names.size(); ++i) row[names[i]] = i < cells.size() ? cells[i] : "";
    rows.push_back(row);
  }
  return rows;
}

std::size_t pointFiles(const fs::path& out) {
  if (!fs::is_directory(out / "points")) return 0;
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(out / "points")) n += e.path().extension() == ".json";
  return n;
}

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

// A sweep of its own in a temporary folder: base scenario, its lib/ and the sweep script,
// each of which the test then changes. A changed input is never served a stored point.
class ChangedSweep : public ::testing::Test {
 protected:
  void SetUp() override {
    // Each test its own folders: ctest runs the tests of this fixture in parallel.
    name_ = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    dir_ = fresh(name_ + "_src");
    writeFile(dir_ / "lib" / "offsets.lua", "-- v1\nreturn { forward = 0.0 }\n");
    writeFile(dir_ / "base.lua", "scenario{ name = 'base', duration = 10, seed = 1 }\n");
    writeSweep(2.5);
  }
  void writeSweep(double duration) {
    writeFile(dir_ / "sweep.lua",
              "sweep{ name = 'changed', base = 'base.lua', duration = " + std::to_string(duration) +
                  ",\n  axes = { { name = 'dx', values = { 0.0, 0.05 } } },\n"
                  "  setup = function(p) mark{ id = 'm', x = 0.4 + p.dx + require('offsets').forward, y = 0.2, hand = 'left' } end }\n");
  }
  Result sweep(const fs::path& out, const std::string& extra = "") {
    return runCrawlsim("sweep " + (dir_ / "sweep.lua").string() + " --out " + out.string() + " --jobs 2 --quiet" + extra);
  }
  // results.csv of a fresh run of the sweep as it is now.
  std::string reference() {
    const fs::path ref = fresh(name_ + "_ref");
    auto r = sweep(ref);
    EXPECT_EQ(r.code, 0) << r.output;
    return slurp(ref / "results.csv");
  }
  std::string name_;
  fs::path dir_;
};

TEST_F(ChangedSweep, IsNeverServedStale) {
  const fs::path out = fresh("changed_out");
  auto r = sweep(out);
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string v1 = slurp(out / "results.csv");
  r = sweep(out);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("2 points in this shard (2 already done, 0 run)"), std::string::npos) << r.output;
  EXPECT_EQ(slurp(out / "results.csv"), v1);

  // Each input in turn: the sweep script, a file of the base's lib/, the base scenario.
  struct Change {
    std::string what;
    std::function<void()> apply;
  };
  const std::vector<Change> changes = {
      {"sweep", [&] { writeSweep(3.0); }},
      {"lib/offsets.lua", [&] { writeFile(dir_ / "lib" / "offsets.lua", "-- v2\nreturn { forward = 0.0 }\n"); }},
      {"base", [&] { writeFile(dir_ / "base.lua", "scenario{ name = 'base', duration = 10, seed = 2 }\n"); }},
  };
  std::string previous = v1;
  for (const auto& c : changes) {
    c.apply();
    r = sweep(out);
    ASSERT_EQ(r.code, 0) << r.output;
    EXPECT_NE(r.output.find("2 points in this shard (0 already done, 2 run)"), std::string::npos) << c.what << "\n" << r.output;
    EXPECT_NE(r.output.find("changed: " + c.what), std::string::npos) << c.what << "\n" << r.output;
    const std::string now = slurp(out / "results.csv");
    EXPECT_EQ(now, reference()) << "after changing " << c.what << ", results.csv differs from a fresh run";
    if (c.what == "sweep") {
      EXPECT_NE(now, previous) << "a 3 s sweep gave the 2.5 s results";
    }
    previous = now;
  }

  // The manifest names the inputs and every point's key, the same key the point carries.
  const std::string manifest = slurp(out / "manifest.json");
  for (const char* field : {"\"inputs_key\"", "\"sweep\"", "\"base\"", "\"lib/offsets.lua\"", "\"model\"", "\"binary_sha256\""})
    EXPECT_NE(manifest.find(field), std::string::npos) << field << " missing from\n" << manifest;
  const std::string point = slurp(out / "points" / "000001.json");
  const auto k = point.find("\"key\": \"");
  ASSERT_NE(k, std::string::npos) << point;
  EXPECT_NE(manifest.find("\"000001.json\": \"" + point.substr(k + 8, 64) + "\""), std::string::npos) << manifest;
}

// A model that names a base (models/icub_crawler_palm.lua's kind): the base's file is an
// input of the sweep too, so a changed base is never served the old model's points.
TEST_F(ChangedSweep, AChangedBaseOfItsModelIsAChangedSweep) {
  const std::string text = slurp(fs::path(CRAWLSIM_SOURCE_DIR) / "models" / "icub_crawler.lua");
  writeFile(dir_ / "models" / "mybase.lua", text);
  writeFile(dir_ / "models" / "mine.lua", "return { base = 'mybase', name = 'mine' }\n");
  writeFile(dir_ / "base.lua",
            "scenario{ name = 'base', duration = 10, seed = 1, model = '" + (dir_ / "models" / "mine.lua").string() + "' }\n");
  const fs::path out = fresh("changed_model_base");
  auto r = sweep(out);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(slurp(out / "manifest.json").find("mybase.lua"), std::string::npos);
  r = sweep(out);
  EXPECT_NE(r.output.find("(2 already done, 0 run)"), std::string::npos) << r.output;
  writeFile(dir_ / "models" / "mybase.lua", text + "-- v2\n");
  r = sweep(out);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("(0 already done, 2 run)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("changed: model_input_1"), std::string::npos) << r.output;
}

TEST_F(ChangedSweep, AShardOfAChangedSweepKeepsNoStaleRow) {
  const fs::path out = fresh("changed_shard");
  ASSERT_EQ(sweep(out).code, 0);
  writeSweep(3.0);
  auto r = sweep(out, " --shard 2/2");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("1 points in this shard (0 already done, 1 run)"), std::string::npos) << r.output;
  // Point 0 belongs to shard 1 and was made by the old sweep: it is gone, not listed.
  EXPECT_EQ(pointFiles(out), 1u);
  const auto rows = readCsv(out / "results.csv");
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].at("index"), "1");
}

TEST_F(ChangedSweep, MergeRefusesShardsOfDifferentSweeps) {
  const fs::path a = fresh("merge_a"), b = fresh("merge_b");
  ASSERT_EQ(sweep(a, " --shard 1/2").code, 0);
  writeSweep(3.0);
  ASSERT_EQ(sweep(b, " --shard 2/2").code, 0);
  auto m = runCrawlsim("sweep-merge " + a.string() + " " + b.string() + " --out " + fresh("merge_ab").string());
  EXPECT_EQ(m.code, 2) << m.output;
  EXPECT_NE(m.output.find("not shards of the same sweep (differ in: sweep)"), std::string::npos) << m.output;
  // An edited point (its values no longer those its key was made for) is refused too.
  const fs::path p = b / "points" / "000001.json";
  std::string text = slurp(p);
  const auto at = text.find("\"dx\": 0.05");
  ASSERT_NE(at, std::string::npos) << text;
  writeFile(p, text.replace(at, 10, "\"dx\": 0.06"));
  m = runCrawlsim("sweep-merge " + b.string() + " --out " + fresh("merge_b2").string());
  EXPECT_EQ(m.code, 2) << m.output;
  EXPECT_NE(m.output.find("its key does not match"), std::string::npos) << m.output;
}

// One baseline per live-parameter combination: each mu's mark sits on its own natural
// landing, so the hand comes down on it (with one shared mu = 0.30 baseline the mark for
// mu = 0.22 lies 19 cm ahead of where that crawl's hand lands).
TEST(Sweep, MarksOnEachMusOwnNaturalLanding) {
  const fs::path d = fresh("mu_landing");
  auto r = runCrawlsim("sweep " + std::string(CRAWLSIM_SOURCE_DIR) + "/tests/data/mu_landing_sweep.lua --out " +
                       d.string() + " --jobs 2 --quiet");
  ASSERT_EQ(r.code, 0) << r.output;
  const auto rows = readCsv(d / "results.csv");
  ASSERT_EQ(rows.size(), 3u);
  const char* mus[] = {"0.22", "0.3", "0.38"};
  for (std::size_t i = 0; i < rows.size(); ++i) {
    SCOPED_TRACE(std::string("cpg.mu = ") + mus[i]);
    EXPECT_EQ(rows[i].at("cpg.mu"), mus[i]);
    ASSERT_FALSE(rows[i].at("error_m").empty()) << "the hand never touched down on the mark";
    EXPECT_LE(std::stod(rows[i].at("error_m")), 0.03);
    EXPECT_EQ(rows[i].at("fell"), "0");
    // At 0.38 the hand slid out of the disc before the touch time until the stance grip
    // (control/StanceGrip.h) held it.
    EXPECT_EQ(rows[i].at("reached"), "1");
  }
}

// Every axis must reach a live parameter or setup(point), with valid values, and the
// sweep says which axis and value is wrong before it runs anything.
TEST(Sweep, BadAxesAreRejectedBeforeAnyRun) {
  const fs::path dir = fresh("bad_axes");
  // The base prints when a run starts: no run may start for the first cases.
  writeFile(dir / "base.lua", "scenario{ name = 'base', duration = 3, seed = 1 }\nat(0.0, function() print('RUN STARTED') end)\n");
  const std::string setup = "setup = function(p) mark{ id = 'm', x = 0.5 + (p.dx or 0), y = 0.2 } end";
  struct Case {
    std::string axes, extra, message;
  };
  const std::vector<Case> cases = {
      {"{ name = 'dx', values = { 0, 0.01 } }", "", "axes[1] 'dx': reaches nothing"},
      {"{ name = 'cpg.mu', values = range(0.2, 0.9, 0.1) }", "",
       "axes[1] 'cpg.mu': value 8 (0.9): cpg.mu = 0.9 is out of range [0.02, 0.8]"},
      {"{ name = 'cpg.mux', values = { 0.3 } }", "", "axes[1] 'cpg.mux': no live parameter of that name (did you mean 'cpg.mu'?)"},
      {"{ name = 'cpg.mu', values = { 0.3, 'big' } }", "", "axes[1] 'cpg.mu': value 2 (\"big\") must be a number"},
      {"{ name = 'dx', values = { 0 } }, { name = 'dx', values = { 1 } }", setup, "axes[2] 'dx': declared twice"},
      {"{ name = 'reached', values = { 0 } }", setup, "axes[1] 'reached': the name of an output column"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.axes);
    const fs::path out = fresh("bad_axes_out");
    writeFile(dir / "sweep.lua", "sweep{ base = 'base.lua', axes = { " + c.axes + " }" + (c.extra.empty() ? "" : ", " + c.extra) + " }\n");
    auto r = runCrawlsim("sweep " + (dir / "sweep.lua").string() + " --out " + out.string() + " --quiet");
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find(c.message), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("RUN STARTED"), std::string::npos) << r.output;
    EXPECT_EQ(pointFiles(out), 0u);
  }
  // An axis setup never reads: found after the plain-crawl baseline, before any point runs.
  const fs::path out = fresh("bad_axes_unread");
  writeFile(dir / "sweep.lua", "sweep{ base = 'base.lua', axes = { { name = 'dx', values = { 0, 0.01 } }, "
                               "{ name = 'dy', values = { 0, 0.01 } } }, " + setup + " }\n");
  auto r = runCrawlsim("sweep " + (dir / "sweep.lua").string() + " --out " + out.string() + " --quiet");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("axis 'dy' reaches nothing: setup(point) never reads point.dy"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("(nothing was run)"), std::string::npos) << r.output;
  std::size_t runs = 0;
  for (auto at = r.output.find("RUN STARTED"); at != std::string::npos; at = r.output.find("RUN STARTED", at + 1)) ++runs;
  EXPECT_EQ(runs, 1u) << "only the baseline may have run:\n" << r.output;
  EXPECT_EQ(pointFiles(out), 0u);
}

// A window that does not fit in the run leaves its columns empty and says why; the
// recovery time is never reported when it could not be evaluated.
TEST(Sweep, WindowsThatDoNotFitTheRunSayWhy) {
  const fs::path d = fresh("short_window");
  auto r = runCrawlsim("sweep " + std::string(CRAWLSIM_SOURCE_DIR) + "/tests/data/short_window_sweep.lua --out " +
                       d.string() + " --jobs 1 --quiet");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("does not fit in the run"), std::string::npos) << r.output;
  const auto rows = readCsv(d / "results.csv");
  ASSERT_EQ(rows.size(), 1u);
  const auto& row = rows[0];
  EXPECT_EQ(row.at("reached"), "1");
  EXPECT_FALSE(row.at("speed_before_mps").empty());
  for (const char* col : {"speed_after_mps", "speed_after_plain_mps", "recovery_ratio", "recovery_time_s"}) {
    EXPECT_TRUE(row.at(col).empty()) << col << " = " << row.at(col);
    EXPECT_NE(row.at("error").find(col), std::string::npos) << col << " not explained in: " << row.at("error");
  }
  EXPECT_NE(row.at("error").find("ends after the run (6 s)"), std::string::npos) << row.at("error");
}

// Points whose runs equal a shared mark-free prefix branch from one snapshot of it (issue
// 14, part 4): results.csv is byte for byte the one of running every point from t = 0
// (--no-branch), the prefix is really shared (branch times after the first steps), and a
// point whose run calls Lua is not branched.
TEST(Sweep, BranchedPointsGiveTheResultsOfUnbranchedRuns) {
  const std::string sweep = std::string(CRAWLSIM_SOURCE_DIR) + "/tests/data/branch_sweep.lua";
  const fs::path plain = fresh("branch_plain"), branched = fresh("branch_shared");
  auto a = runCrawlsim("sweep " + sweep + " --out " + plain.string() + " --jobs 2 --no-branch");
  ASSERT_EQ(a.code, 0) << a.output;
  EXPECT_EQ(a.output.find("branched"), std::string::npos) << a.output;
  auto b = runCrawlsim("sweep " + sweep + " --out " + branched.string() + " --jobs 2");
  ASSERT_EQ(b.code, 0) << b.output;
  EXPECT_NE(b.output.find("27 of 28 point(s) branched from 2 shared prefix(es)"), std::string::npos) << b.output;
  EXPECT_NE(b.output.find("1 from t = 0: its run calls Lua (an at() or every() timer)"), std::string::npos) << b.output;
  // The earliest branch is well into the run: the prefix is shared work, not t = 0.
  const auto at = b.output.find("at t = ");
  ASSERT_NE(at, std::string::npos) << b.output;
  EXPECT_GT(std::stod(b.output.substr(at + 7)), 3.0) << b.output;
  const std::string want = slurp(plain / "results.csv"), got = slurp(branched / "results.csv");
  EXPECT_EQ(got, want);
  // The comparison covers reached marks, missed ones and the windows' reasons.
  const auto rows = readCsv(branched / "results.csv");
  ASSERT_EQ(rows.size(), 28u);
  long reached = 0, missed = 0;
  for (const auto& r : rows) (r.at("reached") == "1" ? reached : missed)++;
  EXPECT_GT(reached, 0);
  EXPECT_GT(missed, 0);
}
