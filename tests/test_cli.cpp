// The command line contract (names and codes scripts outside rely on): exit codes, messages that name the file and
// line or the field, logs kept on failure, determinism.
#include <gtest/gtest.h>

#include "support/Process.h"
#include <sys/wait.h>

#include <array>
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
std::string scenarioWithModelEdit(const std::string& name, const std::string& from, const std::string& to) {
  const fs::path d = fs::temp_directory_path() / ("crawlsim_cli_model_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  std::string model = crawlsim::test::slurp(fs::path(CRAWLSIM_MODEL_DIR) / "icub_crawler.lua");
  const auto at = model.find(from);
  EXPECT_NE(at, std::string::npos) << "the model no longer holds '" << from << "'";
  if (at != std::string::npos) model.replace(at, from.size(), to);
  std::ofstream(d / "model.lua") << model;
  std::ofstream(d / (name + ".lua")) << "scenario{ name = \"" << name << "\", duration = 3.0, model = \"model.lua\" }\n";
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
  EXPECT_NE(r.output.find("at t=1.000 s"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("callback_error.lua:4:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("stack traceback"), std::string::npos) << r.output;
  ASSERT_TRUE(fs::exists(out / "trajectory.csv"));
  ASSERT_TRUE(fs::exists(out / "summary.json"));
  auto j = nlohmann::json::parse(slurp(out / "summary.json"));
  EXPECT_NEAR(j["sim_time_s"].get<double>(), 1.0, 0.002);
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
  // A ground contact 1e5 times too stiff for the 2 ms explicit step: the run blows up.
  const std::string file = scenarioWithModelEdit("diverge", "stiffness = 2.0e4,", "stiffness = 2.0e9,");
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
