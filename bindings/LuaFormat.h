#pragma once
// A Lua value as a person reads it at the prompt: a number or string alone as Lua writes
// it; inside tables numbers with 6 significant digits and strings quoted, tables as {1, 2, x = 1.234, y = "a"} (array part first,
// then keys in sorted order, so the text is the same every time), nested to a few levels.
#include <string>

struct lua_State;

namespace crawlsim {

std::string formatLuaValue(lua_State* L, int index);

// A number as the scenario API's messages write it: the stream's default (6 significant
// digits, no trailing zeros).
std::string formatMessageNumber(double v);

}  // namespace crawlsim
