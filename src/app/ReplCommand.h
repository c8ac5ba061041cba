#pragma once
// `crawlsim repl [SCENARIO.lua]`: a Lua prompt in the scenario's environment beside the
// simulation, with the habits of Lua's own lua.c (expressions print, an incomplete
// statement continues on the next line, errors print and the session goes on).
#include <string>

namespace crawlsim {

struct ReplRequest {
  std::string scenario;  // optional
  bool viz = false;
};

int runRepl(const ReplRequest& request);

}  // namespace crawlsim
