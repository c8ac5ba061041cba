#pragma once
// mark{} and remove_mark(): the marks a scenario lays, before the run (pending), during it,
// or entering it at a declared time (mark{ from = t }). ScenarioApi::addMark, enterDueMarks
// and removeMark are defined beside them (MarkApi.cpp).
struct lua_State;

namespace crawlsim {

class ScenarioApi;

// The globals mark{ id=, x=, y=, radius=, hand=, from= }, remove_mark(id) and
// natural_landing(hand [, after]).
void installMarkApi(lua_State* L, ScenarioApi& api);

}  // namespace crawlsim
