#pragma once
// The one table of the scenario language's names: every global and every sim.* entry
// with its call form and a line of help. The bindings register what is here (a name
// missing from it is not installed), the "did you mean" hints, the REPL's completion and
// help(), and the docs check (tests/test_docs.cpp: each name is in docs/scenarios.md) all
// read it, so the lists cannot drift apart.
#include <string>
#include <string_view>
#include <vector>

namespace crawlsim {

struct ApiName {
  std::string_view name;       // "mark", "sim.torso", "expect.no_fall"
  std::string_view signature;  // "mark{ id=, x=, y=, radius=, hand= }"
  std::string_view help;
  bool repl_only = false;      // installed by `crawlsim repl` only
};

const std::vector<ApiName>& apiNames();
// The entries under a table ("sim" -> "time", "torso", ...), the REPL's included or not.
std::vector<std::string> apiMembers(std::string_view table, bool with_repl);
const ApiName* findApiName(std::string_view name);
// Throws std::logic_error for a name the table lacks: what is installed must be listed.
void requireApiName(const std::string& name);

}  // namespace crawlsim
