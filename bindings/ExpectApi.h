#pragma once
// expect.*: the claims of a scenario, collected while it loads and checked against the
// finished run (ScenarioApi::evaluateExpectations, defined beside them in ExpectApi.cpp).
#include <string>

struct lua_State;

namespace crawlsim {

class ScenarioApi;

// One claim.
struct ExpectSpec {
  enum class Kind { Reached, NoFall, SpeedAtLeast, DistanceAtLeast, Predicate } kind;
  std::string mark;
  double value = 0;
  int ref = 0;
  std::string text;
};

// The global table expect: reached(id [, max_error]), no_fall(), speed_at_least(v),
// distance_at_least(d), that(text, fn).
void installExpectApi(lua_State* L, ScenarioApi& api);

}  // namespace crawlsim
