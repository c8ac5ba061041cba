// The command line contract (names and codes scripts outside rely on): exit codes, messages that name the file and
// line or the field, logs kept on failure, determinism.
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
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

namespace fs = std::filesystem;

namespace {

using Result = crawlsim::test::CommandResult;

using crawlsim::test::runCrawlsim;

std::string data(const std::string& name) { return std::string(CRAWLSIM_SOURCE_DIR) + "/tests/data/" + name; }
std::string scenario(const std::string& name) { return std::string(CRAWLSIM_SOURCE_DIR) + "/scenarios/" + name; }

// A scenario beside a copy of the default model with one edit (from -> to), so the test
// data never drifts from models/icub_crawler.lua.
std::string scenarioWithModelEdit(const std::string& name, const std::string& from, const std::string& to,
                                  const std::string& options = "") {
  const fs::path d = fs::temp_directory_path() / ("crawlsim_cli_model_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  std::string model = crawlsim::test::slurp(fs::path(CRAWLSIM_MODEL_DIR) / "icub_crawler.lua");
  const auto at = model.find(from);
  EXPECT_NE(at, std::string::npos) << "the model no longer holds '" << from << "'";
  if (at != std::string::npos) model.replace(at, from.size(), to);
  std::ofstream(d / "model.lua") << model;
  std::ofstream(d / (name + ".lua")) << "scenario{ name = \"" << name << "\", duration = 3.0, model = \"model.lua\"" << options
                                      << " }\n";
  return (d / (name + ".lua")).string();
}

fs::path outDir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("crawlsim_cli_" + name);
  fs::remove_all(d);
  return d;
}

using crawlsim::test::slurp;

}  // namespace

TEST(Cli, HelpAndVersion) {
  auto h = runCrawlsim("--help");
  EXPECT_EQ(h.code, 0);
  EXPECT_NE(h.output.find("run"), std::string::npos);
  auto rh = runCrawlsim("run --help");
  EXPECT_EQ(rh.code, 0);
  EXPECT_NE(rh.output.find("--duration"), std::string::npos);
  auto v = runCrawlsim("--version");
  EXPECT_EQ(v.code, 0);
  EXPECT_NE(v.output.find("crawlsim "), std::string::npos);
}

TEST(Cli, BadOptionIsExit2) {
  auto r = runCrawlsim("run " + scenario("crawl.lua") + " --duration -5");
  EXPECT_EQ(r.code, 2) << r.output;
  auto m = runCrawlsim("run /nonexistent/file.lua");
  EXPECT_EQ(m.code, 2) << m.output;
  EXPECT_NE(m.output.find("/nonexistent/file.lua"), std::string::npos);
}

TEST(Cli, SyntaxErrorNamesFileAndLine) {
  auto r = runCrawlsim("run " + data("syntax_error.lua") + " --out " + outDir("syntax").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("syntax_error.lua:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("'}' expected"), std::string::npos) << r.output;
}

TEST(Cli, UnknownFieldSuggestsNearest) {
  auto r = runCrawlsim("run " + data("unknown_field.lua") + " --out " + outDir("unknown").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("unknown_field.lua:1:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("unknown field 'duraton'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("did you mean 'duration'"), std::string::npos) << r.output;
}

TEST(Cli, InvalidParameterValues) {
  auto nan = runCrawlsim("run " + data("nan_param.lua") + " --out " + outDir("nan").string());
  EXPECT_EQ(nan.code, 2) << nan.output;
  EXPECT_NE(nan.output.find("nan_param.lua:2:"), std::string::npos) << nan.output;
  EXPECT_NE(nan.output.find("cpg.mu must be a finite number"), std::string::npos) << nan.output;

  auto unk = runCrawlsim("run " + data("unknown_param.lua") + " --out " + outDir("unkp").string());
  EXPECT_EQ(unk.code, 2) << unk.output;
  EXPECT_NE(unk.output.find("unknown parameter cpg.k_stanse (did you mean cpg.k_stance?)"), std::string::npos)
      << unk.output;

  auto range = runCrawlsim("run " + data("range_param.lua") + " --out " + outDir("range").string());
  EXPECT_EQ(range.code, 2) << range.output;
  EXPECT_NE(range.output.find("out of range [0.02, 0.8]"), std::string::npos) << range.output;
}

TEST(Cli, CallbackErrorKeepsLogsAndNamesTime) {
  const auto out = outDir("callback");
  auto r = runCrawlsim("run " + data("callback_error.lua") + " --quiet --out " + out.string());
  EXPECT_EQ(r.code, 2) << r.output;
  // at(1.0) runs at the first step at or after 1 s: 334 steps of the default 3 ms.
  EXPECT_NE(r.output.find("at t=1.002 s"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("callback_error.lua:4:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("stack traceback"), std::string::npos) << r.output;
  ASSERT_TRUE(fs::exists(out / "trajectory.csv"));
  ASSERT_TRUE(fs::exists(out / "summary.json"));
  auto j = nlohmann::json::parse(slurp(out / "summary.json"));
  EXPECT_NEAR(j["sim_time_s"].get<double>(), 1.002, 1e-9);
  EXPECT_EQ(j["exit_code"].get<int>(), 2);
  // The log holds the rows up to the error (100 Hz from t = 0).
  const std::string csv = slurp(out / "trajectory.csv");
  const auto rows = std::count(csv.begin(), csv.end(), '\n');
  EXPECT_GE(rows, 100);
  EXPECT_LE(rows, 103);
}

TEST(Cli, RunawayCallbackEndsWithBudgetError) {
  auto r = runCrawlsim("run " + data("runaway.lua") + " --quiet --out " + outDir("runaway").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("instruction budget exceeded"), std::string::npos) << r.output;
}

TEST(Cli, DivergenceIsExit3WithLogs) {
  const auto out = outDir("diverge");
  // A ground contact 1e5 times too stiff for the 2 ms explicit step: the run blows up
  // (the default implicit-contact takes the contact spring at the step's end and does not).
  const std::string file = scenarioWithModelEdit("diverge", "stiffness = 2.0e4,", "stiffness = 2.0e9,",
                                                  ", integrator = \"semi-explicit-euler\", step = 0.002");
  auto r = runCrawlsim("run " + file + " --quiet --out " + out.string());
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("diverged"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("at t="), std::string::npos) << r.output;
  ASSERT_TRUE(fs::exists(out / "summary.json"));
  auto j = nlohmann::json::parse(slurp(out / "summary.json"));
  EXPECT_EQ(j["exit_code"].get<int>(), 3);
  EXPECT_LT(j["sim_time_s"].get<double>(), 3.0);
  EXPECT_TRUE(fs::exists(out / "trajectory.csv"));
}

TEST(Cli, BadModelNamesField) {
  const std::string file = scenarioWithModelEdit("bad_model", "upper_arm = { mass = 0.85,", "upper_arm = { mass = -0.85,");
  auto r = runCrawlsim("run " + file + " --quiet --out " + outDir("badmodel").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("upper_arm.mass"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("must be > 0"), std::string::npos) << r.output;
}

TEST(Cli, FailedExpectationIsExit1WithReport) {
  const auto out = outDir("expect");
  auto r = runCrawlsim("run " + data("expect_fail.lua") + " --quiet --out " + out.string());
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("FAILED distance >= 100 m"), std::string::npos) << r.output;
  auto j = nlohmann::json::parse(slurp(out / "summary.json"));
  ASSERT_EQ(j["expectations"].size(), 1u);
  EXPECT_FALSE(j["expectations"][0]["passed"].get<bool>());
}

TEST(Cli, SummaryHasContractKeys) {
  const auto out = outDir("keys");
  auto r = runCrawlsim("run " + scenario("crawl.lua") + " --duration 3 --quiet --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  auto j = nlohmann::json::parse(slurp(out / "summary.json"));
  for (const char* k : {"scenario", "seed", "sim_time_s", "wall_time_s", "real_time_factor", "fell", "fall_time_s",
                        "distance_m", "mean_speed_mps", "heading_change_deg", "duty_factor", "touchdowns", "marks",
                        "expectations"})
    EXPECT_TRUE(j.contains(k)) << k;
  for (const char* l : {"left_arm", "right_arm", "left_leg", "right_leg"}) EXPECT_TRUE(j["duty_factor"].contains(l));
  EXPECT_NEAR(j["sim_time_s"].get<double>(), 3.0, 1e-9);
  const std::string csv = slurp(out / "trajectory.csv");
  const std::string header = csv.substr(0, csv.find('\n'));
  for (const char* c : {"t,", "torso_x", "torso_y", "torso_z", "left_arm_osc_x", "left_arm_phase",
                        "left_shoulder_flex_target", "left_shoulder_flex_angle", "right_knee_angle"})
    EXPECT_NE(header.find(c), std::string::npos) << c;
  EXPECT_EQ(header.rfind("t,", 0), 0u);
}

TEST(Cli, SameSeedGivesByteIdenticalTrajectory) {
  const auto a = outDir("det_a"), b = outDir("det_b");
  ASSERT_EQ(runCrawlsim("run " + scenario("single_mark.lua") + " --duration 6 --quiet --out " + a.string()).code, 0);
  ASSERT_EQ(runCrawlsim("run " + scenario("single_mark.lua") + " --duration 6 --quiet --out " + b.string()).code, 0);
  const std::string ta = slurp(a / "trajectory.csv"), tb = slurp(b / "trajectory.csv");
  EXPECT_GT(ta.size(), 1000u);
  EXPECT_TRUE(ta == tb) << "trajectory.csv differs between two runs of the same scenario and seed";
  EXPECT_TRUE(slurp(a / "events.csv") == slurp(b / "events.csv"));
}

TEST(Cli, SeedChangesRandomScenario) {
  const auto a = outDir("seed_a"), b = outDir("seed_b"), c = outDir("seed_c");
  ASSERT_EQ(runCrawlsim("run " + data("random_seed.lua") + " --quiet --out " + a.string()).code, 0);
  ASSERT_EQ(runCrawlsim("run " + data("random_seed.lua") + " --quiet --out " + b.string()).code, 0);
  ASSERT_EQ(runCrawlsim("run " + data("random_seed.lua") + " --seed 8 --quiet --out " + c.string()).code, 0);
  EXPECT_TRUE(slurp(a / "trajectory.csv") == slurp(b / "trajectory.csv"));
  EXPECT_FALSE(slurp(a / "trajectory.csv") == slurp(c / "trajectory.csv"));
  auto j = nlohmann::json::parse(slurp(c / "summary.json"));
  EXPECT_EQ(j["seed"].get<int>(), 8);
}

// Issue 13: a command line that says what is wrong.
TEST(Cli, ScenarioThatIsNoLuaFileIsExit2NamingIt) {
  const fs::path d = outDir("not_a_scenario");
  fs::create_directories(d / "folder.lua");
  std::ofstream(d / "notes.txt") << "scenario{}\n";
  const std::string folder = (d / "folder.lua").string(), missing = (d / "missing.lua").string(),
                    text = (d / "notes.txt").string();
  for (const std::string& cmd : {std::string("run"), std::string("repl"), std::string("snapshot --at 1 --out ") + d.string()}) {
    SCOPED_TRACE(cmd);
    auto f = runCrawlsim(cmd + " " + folder);
    EXPECT_EQ(f.code, 2) << f.output;
    EXPECT_NE(f.output.find(folder + " is a folder, not a scenario file"), std::string::npos) << f.output;
    auto m = runCrawlsim(cmd + " " + missing);
    EXPECT_EQ(m.code, 2) << m.output;
    EXPECT_NE(m.output.find(missing + ": no such scenario file"), std::string::npos) << m.output;
    auto t = runCrawlsim(cmd + " " + text);
    EXPECT_EQ(t.code, 2) << t.output;
    EXPECT_NE(t.output.find(text + " is not a Lua script"), std::string::npos) << t.output;
  }
  auto s = runCrawlsim("sweep " + folder + " --out " + (d / "out").string());
  EXPECT_EQ(s.code, 2) << s.output;
  EXPECT_NE(s.output.find(folder + " is a folder, not a sweep file"), std::string::npos) << s.output;
  EXPECT_FALSE(fs::exists(d / "out")) << "a folder given as scenario still ran";
}

// The typo is named, with its suggestion, before the field it hides is called missing.
TEST(Cli, UnknownFieldIsNamedBeforeAnyMissingOne) {
  const fs::path d = outDir("mark_typo");
  fs::create_directories(d);
  std::ofstream(d / "mark_typo.lua") << "scenario{ name = 'mark_typo', duration = 1 }\n"
                                        "mark{ id = \"a\", x = 1, yy = 0 }\n";
  auto r = runCrawlsim("run " + (d / "mark_typo.lua").string() + " --quiet --out " + (d / "out").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("mark_typo.lua:2:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("unknown field 'yy' (did you mean 'y'?)"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("missing"), std::string::npos) << r.output;
  // With no typo, the missing field is still named.
  std::ofstream(d / "mark_missing.lua") << "mark{ id = \"a\", x = 1 }\n";
  auto m = runCrawlsim("run " + (d / "mark_missing.lua").string() + " --quiet --out " + (d / "out").string());
  EXPECT_EQ(m.code, 2) << m.output;
  EXPECT_NE(m.output.find("field 'y' is missing"), std::string::npos) << m.output;
}

// Negative and non-numeric values: refused with the option's name and its range.
TEST(Cli, BadOptionValuesNameTheOptionAndItsRange) {
  const std::string crawl = scenario("crawl.lua"), sweep = data("tiny_sweep.lua");
  const std::string out = " --out " + outDir("badvalues").string();
  struct Case {
    std::string args, message;
  };
  const Case cases[] = {
      {"run " + crawl + " --seed -1", "--seed: -1 is out of range; give a whole number in [0, 9007199254740991]"},
      {"run " + crawl + " --seed 1.5", "--seed: '1.5' is not a whole number; give one in [0, 9007199254740991]"},
      {"run " + crawl + " --seed x", "--seed: 'x' is not a whole number"},
      {"run " + crawl + " --duration abc", "--duration: 'abc' is not a number; give a number in [0.001, 3600] s"},
      {"run " + crawl + " --duration -5", "--duration: -5 is out of range; give a number in [0.001, 3600] s"},
      {"run " + crawl + " --duration nan", "--duration: 'nan' is not a number"},
      {"sweep " + sweep + out + " --jobs -2", "--jobs: -2 is out of range; give a whole number in [1, 256]"},
      {"sweep " + sweep + out + " --jobs many", "--jobs: 'many' is not a whole number; give one in [1, 256]"},
      {"sweep " + sweep + out + " --shard -1/3", "--shard: must be I/N with whole numbers 1 <= I <= N"},
      {"sweep " + sweep + out + " --shard 4/3", "--shard: must be I/N with whole numbers 1 <= I <= N"},
      {"sweep " + sweep + out + " --shard a", "--shard: must be I/N"},
      {"snapshot " + crawl + out + " --at -1", "--at: -1 is out of range; give a number in [0, 3600] s"},
      {"snapshot " + crawl + out + " --at 1,x", "--at: 'x' is not a number"},
      {"figure-data discrete --out x.csv --gamma -3", "--gamma: -3 is out of range; give a number in [0.5, 200] 1/s"},
  };
  for (const auto& c : cases) {
    auto r = runCrawlsim(c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.message), std::string::npos) << c.args << "\n" << r.output;
  }
}

TEST(Cli, UnknownCommandSuggestsTheNearest) {
  auto r = runCrawlsim("rnu " + scenario("crawl.lua"));
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("unknown command 'rnu' (did you mean 'run'?)"), std::string::npos) << r.output;
  auto s = runCrawlsim("swep x.lua");
  EXPECT_EQ(s.code, 2) << s.output;
  EXPECT_NE(s.output.find("(did you mean 'sweep'?)"), std::string::npos) << s.output;
  auto n = runCrawlsim("zzzzzzzz");
  EXPECT_EQ(n.code, 2) << n.output;
  EXPECT_NE(n.output.find("unknown command 'zzzzzzzz'; the commands are run, repl"), std::string::npos) << n.output;
}

// Exit 130 (interrupt) is documented where exit codes are: --help, README, docs/scenarios.md.
TEST(Cli, InterruptExitCodeIsDocumented) {
  auto h = runCrawlsim("--help");
  EXPECT_EQ(h.code, 0);
  EXPECT_NE(h.output.find("130 interrupted (Ctrl-C)"), std::string::npos) << h.output;
  for (const char* doc : {"README.md", "docs/scenarios.md"}) {
    const std::string text = slurp(fs::path(CRAWLSIM_SOURCE_DIR) / doc);
    EXPECT_NE(text.find("130 interrupted (Ctrl-C)"), std::string::npos) << doc;
  }
}

// Ctrl-C during a sweep: exit 130 at once, how many points are done, and the command that
// resumes it; that command finishes the sweep, running only the points left.
TEST(Cli, InterruptedSweepSaysHowToResume) {
  const fs::path out = outDir("sweep_sigint");
  crawlsim::test::ChildProcess child({CRAWLSIM_EXE, "sweep", data("slow_sweep.lua"), "--out", out.string(), "--jobs", "1"});
  ASSERT_TRUE(child.started());
  // Wait for the first finished point.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  auto donePoints = [&] {
    int n = 0;
    std::error_code ec;
    for (fs::directory_iterator it(out / "points", ec), end; !ec && it != end; it.increment(ec))
      n += it->path().extension() == ".json" ? 1 : 0;
    return n;
  };
  while (donePoints() == 0 && std::chrono::steady_clock::now() < deadline && !child.waitExit(0.01)) {
  }
  ASSERT_GT(donePoints(), 0) << child.output();
  child.signal(SIGINT);
  const auto t0 = std::chrono::steady_clock::now();
  const auto code = child.waitExit(1.0);
  ASSERT_TRUE(code.has_value()) << "still running 1 s after SIGINT:\n" << child.output();
  EXPECT_LE(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0);
  EXPECT_EQ(*code, 130) << child.output();
  const int done = donePoints();
  ASSERT_LT(done, 6) << "the sweep finished before the signal";
  EXPECT_NE(child.output().find("sweep interrupted: " + std::to_string(done) + " of 6 points of this shard done"),
            std::string::npos)
      << child.output();
  const std::string key = "resume with: ";
  const auto at = child.output().find(key);
  ASSERT_NE(at, std::string::npos) << child.output();
  const std::string resume = child.output().substr(at + key.size(), child.output().find('\n', at) - at - key.size());
  EXPECT_NE(resume.find(" sweep " + data("slow_sweep.lua") + " --out " + out.string() + " --jobs 1"), std::string::npos)
      << resume;
  auto r = crawlsim::test::runShell(resume);
  ASSERT_EQ(r.code, 0) << resume << "\n" << r.output;
  EXPECT_NE(r.output.find("6 points in this shard (" + std::to_string(done) + " already done"), std::string::npos)
      << r.output;
  const std::string csv = slurp(out / "results.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 7) << csv;  // header + 6 points
}
