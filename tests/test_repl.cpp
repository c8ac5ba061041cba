// `crawlsim repl` driven through a pipe (the contract: non-terminal stdin runs statements
// line by line, prints results and errors, never paces to real time, exits 0 at the end).
#include <gtest/gtest.h>

#include "support/Process.h"
#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

namespace {

using Result = crawlsim::test::CommandResult;

Result repl(const std::string& script, const std::string& args) {
  // One input file per test: ctest runs the tests of this file in parallel processes.
  const std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
  const auto path = std::filesystem::temp_directory_path() / ("crawlsim_repl_" + test + ".lua");
  std::ofstream(path) << script;
  const std::string cmd = std::string(CRAWLSIM_EXE) + " repl " + args + " < " + path.string();
  return crawlsim::test::runShell(cmd);
}

double valueAfter(const std::string& out, const std::string& key) {
  std::smatch m;
  if (!std::regex_search(out, m, std::regex(key + "\\s+([-0-9.eE+]+)"))) return NAN;
  return std::stod(m[1]);
}

}  // namespace

TEST(Repl, HalvingMuShrinksTheShoulderAmplitudeAndErrorsDoNotEndTheSession) {
  const std::string measure =
      "lo, hi = 10, -10\n"
      "for i = 1, 300 do\n"
      "  sim.step(0.01)\n"
      "  local v = sim.joint(\"left_shoulder_flex\").target\n"
      "  lo = math.min(lo, v); hi = math.max(hi, v)\n"
      "end\n";
  const std::string script = "sim.step(6)\n" + measure + "print(\"amp_before\", hi - lo)\n" +
                             "cpg.mu = cpg.mu / 2\n"
                             "cpg.mu = 'half'\n"      // invalid assignment: error printed, session goes on
                             "x = = 1\n"              // syntax error: printed, session goes on
                             "sim.step(6)\n" +
                             measure + "print(\"amp_after\", hi - lo)\n" +
                             "cpg.mu\n"               // an expression prints its value
                             "sim.time\n"
                             "print(params())\n";
  const Result r = repl(script, std::string(CRAWLSIM_SOURCE_DIR) + "/scenarios/crawl.lua");
  EXPECT_EQ(r.code, 0) << r.output;
  const double before = valueAfter(r.output, "amp_before"), after = valueAfter(r.output, "amp_after");
  std::printf("[ measured ] shoulder flexion target amplitude: %.4f rad at mu 0.3, %.4f rad at mu 0.15 (ratio %.3f)\n",
              before, after, after / before);
  ASSERT_TRUE(std::isfinite(before) && std::isfinite(after)) << r.output;
  EXPECT_GT(before, 0.4);
  EXPECT_LT(after, 0.8 * before);
  EXPECT_NE(r.output.find("cpg.mu must be a number"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("unexpected symbol near '='"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("\n0.15\n"), std::string::npos) << r.output;   // cpg.mu printed
  EXPECT_NE(r.output.find("\n15.0\n"), std::string::npos) << r.output;   // sim.time printed
  EXPECT_NE(r.output.find("cpg.k_stance"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("discrete.gamma"), std::string::npos) << r.output;
}

TEST(Repl, RuntimeErrorPrintsAndTheSessionContinues) {
  const Result r = repl("error('boom')\nprint('still here')\n", "");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("boom"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("still here"), std::string::npos) << r.output;
}
