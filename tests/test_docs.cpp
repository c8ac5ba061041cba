// docs/scenarios.md stays true: its parameter table is the registry's (regenerate with
// CRAWLSIM_UPDATE_DOCS=1 build/tests/crawlsim_tests --gtest_filter='Docs.*'), it names
// every API function, event and rule, and each ```lua example in it runs with exit 0.
#include <gtest/gtest.h>

#include "support/Process.h"
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "ApiNames.h"
#include "ScenarioApi.h"
#include "params/ParamRegistry.h"

namespace fs = std::filesystem;

namespace {

const fs::path kDoc = fs::path(CRAWLSIM_SOURCE_DIR) / "docs" / "scenarios.md";
const std::string kBegin = "<!-- params:begin (generated from the registry by tests/test_docs.cpp) -->\n";
const std::string kEnd = "<!-- params:end -->";

using crawlsim::test::slurp;

std::string fmt(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::string generatedTable() {
  crawlsim::ControllerParams defaults;
  std::string out = "| name | type | unit | range | default | meaning |\n|---|---|---|---|---|---|\n";
  for (const auto& p : crawlsim::paramRegistry()) {
    const std::string range = p.isBoolean() ? "true, false" : "[" + fmt(p.min) + ", " + fmt(p.max) + "]";
    out += "| `" + p.fullName() + "` | " + p.typeName() + " | " + (p.unit.empty() ? "" : p.unit + " ") + "| " + range + " | " +
           crawlsim::formatParamValue(p, defaults) + " | " + p.description + " |\n";
  }
  return out;
}

struct Example {
  int line = 0;
  std::string code;
  std::string args;  // extra crawlsim run arguments from a preceding <!-- run: ... --> comment
};

std::vector<Example> examples() {
  std::vector<Example> out;
  std::istringstream in(slurp(kDoc));
  std::string line, pendingArgs;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.rfind("<!-- run:", 0) == 0) {
      pendingArgs = line.substr(9, line.find("-->") - 9);
      continue;
    }
    if (line == "```lua") {
      Example e;
      e.line = n;
      e.args = pendingArgs;
      pendingArgs.clear();
      while (std::getline(in, line) && line != "```") ++n, e.code += line + "\n";
      ++n;
      out.push_back(e);
    } else if (!line.empty()) {
      pendingArgs.clear();
    }
  }
  return out;
}

class DocExample : public ::testing::TestWithParam<Example> {};

}  // namespace

TEST(Docs, ParameterTableIsTheRegistry) {
  std::string doc = slurp(kDoc);
  const auto b = doc.find(kBegin), e = doc.find(kEnd);
  ASSERT_NE(b, std::string::npos) << "docs/scenarios.md lacks the params:begin marker";
  ASSERT_NE(e, std::string::npos);
  const std::string table = generatedTable();
  if (std::getenv("CRAWLSIM_UPDATE_DOCS")) {
    doc.replace(b + kBegin.size(), e - b - kBegin.size(), table);
    std::ofstream(kDoc, std::ios::binary) << doc;
    return;
  }
  EXPECT_EQ(doc.substr(b + kBegin.size(), e - b - kBegin.size()), table)
      << "regenerate: CRAWLSIM_UPDATE_DOCS=1 build/tests/crawlsim_tests --gtest_filter=Docs.ParameterTableIsTheRegistry";
}

TEST(Docs, NamesEveryFunctionEventAndRule) {
  const std::string doc = slurp(kDoc);
  std::vector<std::string> names = {"scenario{", "mark{", "at(", "every(", "on(", "remove_mark(", "sim.time",
                                    "sim.torso()", "sim.mark(", "sim.fell()", "sim.distance()", "sim.events()",
                                    "expect.reached(", "expect.no_fall()", "expect.speed_at_least(",
                                    "expect.distance_at_least(", "expect.that(", "require", "math.random"};
  for (const auto& ev : crawlsim::ScenarioApi::eventNames()) names.push_back("`\"" + ev + "\"`");
  for (const char* r : crawlsim::ScenarioApi::ruleNames()) names.push_back(std::string("rules.") + r);
  for (const char* f : {"name", "duration", "seed", "model", "log_dt", "step", "description", "id", "x", "y",
                        "radius", "hand", "reached_s", "released_s", "touchdown_s", "reach_start_s", "error_m",
                        "attempts", "active"})
    names.push_back("`" + std::string(f) + "`");
  for (const auto& n : names) EXPECT_NE(doc.find(n), std::string::npos) << n << " is not documented";
}

// The one name table (bindings/ApiNames.cpp): the scenario language's names are in
// docs/scenarios.md, the REPL's own in the README's REPL section.
TEST(Docs, NamesEveryEntryOfTheApiTable) {
  const std::string doc = slurp(kDoc);
  const std::string readme = slurp(fs::path(CRAWLSIM_SOURCE_DIR) / "README.md");
  for (const auto& n : crawlsim::apiNames()) {
    const std::string name(n.name);
    const std::string& text = n.repl_only ? readme : doc;
    const bool found = text.find("`" + name) != std::string::npos || text.find(name + "(") != std::string::npos ||
                       text.find(name + "{") != std::string::npos || text.find(name + ".") != std::string::npos;
    EXPECT_TRUE(found) << name << " is not documented in " << (n.repl_only ? "README.md" : "docs/scenarios.md");
  }
}

TEST(Docs, HasExamples) { EXPECT_GE(examples().size(), 8u); }

TEST_P(DocExample, RunsWithExit0) {
  const Example& e = GetParam();
  const fs::path d = fs::temp_directory_path() / ("crawlsim_doc_example_" + std::to_string(e.line));
  fs::remove_all(d);
  fs::create_directories(d);
  fs::copy(fs::path(CRAWLSIM_SOURCE_DIR) / "scenarios" / "lib", d / "lib", fs::copy_options::recursive);
  std::ofstream(d / "example.lua") << e.code;
  const std::string args = e.args.empty() ? " --duration 0.3" : " " + e.args;
  const std::string cmd = std::string(CRAWLSIM_EXE) + " run " + (d / "example.lua").string() + " --quiet --out " +
                          (d / "out").string() + args;
  const auto r = crawlsim::test::runShell(cmd);
  EXPECT_EQ(r.code, 0) << "docs/scenarios.md:" << e.line << " example failed:\n" << e.code << "\n---\n" << r.output;
}

INSTANTIATE_TEST_SUITE_P(Docs, DocExample, ::testing::ValuesIn(examples()),
                         [](const ::testing::TestParamInfo<Example>& info) { return "example" + std::to_string(info.index); });
