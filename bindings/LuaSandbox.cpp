#include "LuaSandbox.h"

#include <lauxlib.h>
#include <lua.h>
#include <lualib.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

namespace crawlsim {
namespace {

constexpr int kHookEvery = 1000;  // instructions between budget checks

// Stand-in for a function the sandbox removed: a clear error instead of "call a nil value".
int refused(lua_State* L) {
  return luaL_error(L, "%s is not available in crawlsim scripts (sandbox: %s)", lua_tostring(L, lua_upvalueindex(1)),
                    lua_tostring(L, lua_upvalueindex(2)));
}

void pushRefused(lua_State* L, const char* name, const char* why) {
  lua_pushstring(L, name);
  lua_pushstring(L, why);
  lua_pushcclosure(L, refused, 2);
}

// Libraries the sandbox leaves out. Reading one of these globals raises an error that
// says so (any other unset global still reads as nil).
constexpr const char* kAbsentLibs[] = {"io", "os", "package", "debug"};

int globalsIndex(lua_State* L) {
  if (lua_type(L, 2) == LUA_TSTRING) {
    const char* k = lua_tostring(L, 2);
    for (const char* lib : kAbsentLibs)
      if (std::strcmp(k, lib) == 0)
        return luaL_error(L, "the '%s' library is not available in crawlsim scripts (sandbox: only base, table, "
                             "string, math, utf8 and coroutine)", k);
  }
  return 0;
}


int messageHandler(lua_State* L) {
  const char* msg = lua_tostring(L, 1);
  if (msg == nullptr) {
    if (luaL_callmeta(L, 1, "__tostring") && lua_type(L, -1) == LUA_TSTRING) return 1;
    msg = lua_pushfstring(L, "(error object is a %s value)", luaL_typename(L, 1));
  }
  luaL_traceback(L, L, msg, 1);
  return 1;
}

// `load` restricted to text chunks and the sandbox's own environment.
int safeLoad(lua_State* L) {
  size_t len = 0;
  const char* chunk = nullptr;
  if (lua_type(L, 1) == LUA_TSTRING) {
    chunk = lua_tolstring(L, 1, &len);
  } else {
    return luaL_error(L, "load: only strings are accepted in crawlsim scripts");
  }
  const char* name = luaL_optstring(L, 2, "=(load)");
  const char* mode = luaL_optstring(L, 3, "t");
  if (std::strcmp(mode, "t") != 0)
    return luaL_error(L, "load: mode '%s' refused: only text chunks (\"t\") are allowed", mode);
  int status = luaL_loadbufferx(L, chunk, len, name, "t");
  if (status != LUA_OK) {
    lua_pushnil(L);
    lua_insert(L, -2);
    return 2;
  }
  if (!lua_isnone(L, 4)) {  // optional env
    lua_pushvalue(L, 4);
    if (!lua_setupvalue(L, -2, 1)) lua_pop(L, 1);
  }
  return 1;
}

// `require` that only finds NAME.lua in the scenario library folder.
int safeRequire(lua_State* L) {
  const char* name = luaL_checkstring(L, 1);
  auto& sb = sandboxOf(L);
  lua_getfield(L, LUA_REGISTRYINDEX, "crawlsim.loaded");
  lua_getfield(L, -1, name);
  if (!lua_isnil(L, -1)) return 1;
  lua_pop(L, 1);
  for (const char* p = name; *p; ++p) {
    char c = *p;
    bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
    if (!ok)
      return luaL_error(L, "require '%s' refused: module names may hold only letters, digits and '_' (no paths: "
                           "modules come from the scenario library folder only)", name);
  }
  for (const char* lib : kAbsentLibs)
    if (std::strcmp(name, lib) == 0)
      return luaL_error(L, "require '%s' refused: the '%s' library is not available in crawlsim scripts (sandbox)", name, name);
  lua_getfield(L, LUA_REGISTRYINDEX, "crawlsim.moddir");
  const char* dir = lua_tostring(L, -1);
  lua_pop(L, 1);
  if (dir == nullptr || *dir == '\0')
    return luaL_error(L, "require '%s': no scenario library folder is set", name);
  std::string path = std::string(dir) + "/" + name + ".lua";
  std::ifstream in(path, std::ios::binary);
  if (!in)
    return luaL_error(L, "require '%s': module not found in the scenario library (%s)", name, path.c_str());
  std::stringstream ss;
  ss << in.rdbuf();
  std::string code = ss.str();
  std::string chunkname = "@" + path;
  if (luaL_loadbufferx(L, code.data(), code.size(), chunkname.c_str(), "t") != LUA_OK)
    return lua_error(L);
  lua_pushstring(L, name);
  lua_call(L, 1, 1);
  if (lua_isnil(L, -1)) {
    lua_pop(L, 1);
    lua_pushboolean(L, 1);
  }
  lua_pushvalue(L, -1);
  lua_setfield(L, -3, name);
  (void)sb;
  return 1;
}

}  // namespace

LuaSandbox& sandboxOf(lua_State* L) {
  return **static_cast<LuaSandbox**>(lua_getextraspace(L));
}

void* LuaSandbox::allocate(void* ud, void* ptr, std::size_t osize, std::size_t nsize) {
  auto* self = static_cast<LuaSandbox*>(ud);
  std::size_t old = ptr ? osize : 0;
  if (nsize == 0) {
    self->used_ -= old;
    std::free(ptr);
    return nullptr;
  }
  if (nsize > old && self->used_ - old + nsize > self->limits_.memory_bytes) return nullptr;
  void* p = std::realloc(ptr, nsize);
  if (p != nullptr) self->used_ = self->used_ - old + nsize;
  return p;
}

void LuaSandbox::countHook(lua_State* L, lua_Debug*) {
  auto& sb = sandboxOf(L);
  if (sb.stop_ == Stop::None) {
    const int ran = lua_gethookcount(L);  // instructions since the previous call of this hook
    if (sb.interrupt_) {
      sb.stop_ = Stop::Interrupt;
    } else if ((sb.budget_left_ -= ran) < 0) {
      sb.stop_ = Stop::Budget;
    } else {
      // A thread left at every instruction by an earlier stop goes back to the budget pace.
      if (ran != kHookEvery) lua_sethook(L, &LuaSandbox::countHook, LUA_MASKCOUNT, kHookEvery);
      return;
    }
  }
  // Stopped: this thread (the main one or a coroutine) now raises at every instruction, so
  // an error caught by a pcall is raised again by the first instruction after it.
  lua_sethook(L, &LuaSandbox::countHook, LUA_MASKCOUNT, 1);
  sb.raiseStop(L);
}

void LuaSandbox::raiseStop(lua_State* L) const {
  luaL_where(L, 0);  // inside the hook, level 0 is the running Lua function: the loop's line
  if (stop_ == Stop::Interrupt) lua_pushliteral(L, "interrupted");
  else lua_pushfstring(L, "instruction budget exceeded (%I instructions): is there an endless loop?",
                       static_cast<lua_Integer>(limits_.instructions_per_call));
  lua_concat(L, 2);
  lua_error(L);
  std::abort();  // lua_error does not return
}

// After the outermost protected call: the stop has done its work; the main thread goes
// back to the budget pace (coroutines do so at their next hook).
void LuaSandbox::endStop() {
  if (stop_ == Stop::Interrupt) interrupt_ = false;
  stop_ = Stop::None;
  lua_sethook(L_, &LuaSandbox::countHook, LUA_MASKCOUNT, kHookEvery);
}

void LuaSandbox::clearInterrupt() {
  interrupt_ = false;
  if (depth_ == 0 && stop_ != Stop::None) endStop();
}

LuaSandbox::LuaSandbox(SandboxLimits limits, std::uint64_t seed) : limits_(limits) {
  L_ = lua_newstate(&LuaSandbox::allocate, this);
  if (L_ == nullptr) throw LuaError("cannot create a Lua state (memory cap too small?)");
  *static_cast<LuaSandbox**>(lua_getextraspace(L_)) = this;

  static const luaL_Reg kSafeLibs[] = {{LUA_GNAME, luaopen_base},
                                       {LUA_TABLIBNAME, luaopen_table},
                                       {LUA_STRLIBNAME, luaopen_string},
                                       {LUA_MATHLIBNAME, luaopen_math},
                                       {LUA_UTF8LIBNAME, luaopen_utf8},
                                       {LUA_COLIBNAME, luaopen_coroutine}};
  for (const auto& lib : kSafeLibs) {
    luaL_requiref(L_, lib.name, lib.func, 1);
    lua_pop(L_, 1);
  }
  // Base functions that reach the file system or load bytecode go.
  for (const char* name : {"dofile", "loadfile"}) {
    pushRefused(L_, name, "no file access; use require for helper modules of the scenario library");
    lua_setglobal(L_, name);
  }
  lua_pushglobaltable(L_);
  lua_newtable(L_);
  lua_pushcfunction(L_, globalsIndex);
  lua_setfield(L_, -2, "__index");
  lua_setmetatable(L_, -2);
  lua_pop(L_, 1);
  lua_pushcfunction(L_, safeLoad);
  lua_setglobal(L_, "load");
  lua_newtable(L_);
  lua_setfield(L_, LUA_REGISTRYINDEX, "crawlsim.loaded");
  lua_pushstring(L_, "");
  lua_setfield(L_, LUA_REGISTRYINDEX, "crawlsim.moddir");
  lua_pushcfunction(L_, safeRequire);
  lua_setglobal(L_, "require");
  // string.dump would hand out bytecode: remove it.
  lua_getglobal(L_, "string");
  pushRefused(L_, "string.dump", "no bytecode");
  lua_setfield(L_, -2, "dump");
  lua_pop(L_, 1);
  seedRandom(seed);
  lua_sethook(L_, &LuaSandbox::countHook, LUA_MASKCOUNT, kHookEvery);
}

LuaSandbox::~LuaSandbox() {
  if (L_) lua_close(L_);
}

void LuaSandbox::seedRandom(std::uint64_t seed) {
  lua_getglobal(L_, "math");
  lua_getfield(L_, -1, "randomseed");
  lua_pushinteger(L_, static_cast<lua_Integer>(seed));
  lua_call(L_, 1, 0);
  lua_pop(L_, 1);
}

void LuaSandbox::setModuleDirectory(const std::string& dir) {
  lua_pushstring(L_, dir.c_str());
  lua_setfield(L_, LUA_REGISTRYINDEX, "crawlsim.moddir");
}

void LuaSandbox::armBudget() {
  budget_left_ = limits_.instructions_per_call;
}

std::optional<std::string> LuaSandbox::callWithHandler(int nargs, int nresults) {
  int base = lua_gettop(L_) - nargs;  // index of the function
  lua_pushcfunction(L_, messageHandler);
  lua_insert(L_, base);
  armBudget();
  // The depth is restored whatever leaves lua_pcall; a stop ends with the outermost call.
  struct Depth {
    LuaSandbox& sb;
    explicit Depth(LuaSandbox& s) : sb(s) { ++sb.depth_; }
    ~Depth() {
      if (--sb.depth_ == 0 && sb.stop_ != Stop::None) sb.endStop();
    }
  } depth(*this);
  int status = lua_pcall(L_, nargs, nresults, base);
  if (status != LUA_OK) {
    std::string msg = lua_tostring(L_, -1) ? lua_tostring(L_, -1) : "(error without message)";
    if (status == LUA_ERRMEM) msg = "out of memory: the script exceeded the memory cap of " +
                                    std::to_string(limits_.memory_bytes >> 20) + " MiB";
    lua_pop(L_, 2);  // message + handler
    return msg;
  }
  lua_remove(L_, base);
  return std::nullopt;
}

void LuaSandbox::protectedCall(int nargs, int nresults, const std::string& context) {
  if (auto msg = callWithHandler(nargs, nresults)) throw LuaError(context.empty() ? *msg : context + ": " + *msg);
}

void LuaSandbox::protectedCall(int nargs, int nresults, const char* what, double t) {
  if (auto msg = callWithHandler(nargs, nresults)) throw LuaError(formatTimeContext(what, t) + ": " + *msg);
}

std::string formatTimeContext(const std::string& what, double t) {
  char at[64];
  std::snprintf(at, sizeof at, "at t=%.3f s", t);
  return what.empty() ? std::string(at) : what + " " + at;
}

int LuaSandbox::runString(const std::string& code, const std::string& chunkname, int nresults) {
  int top = lua_gettop(L_);
  int status = luaL_loadbufferx(L_, code.data(), code.size(), chunkname.c_str(), "t");
  if (status != LUA_OK) {
    std::string msg = lua_tostring(L_, -1);
    lua_pop(L_, 1);
    throw LuaError(msg);
  }
  protectedCall(0, nresults, "");
  return lua_gettop(L_) - top;
}

int LuaSandbox::runFile(const std::string& path, int nresults) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw LuaError(path + ": cannot open file");
  std::stringstream ss;
  ss << in.rdbuf();
  return runString(ss.str(), "@" + path, nresults);
}

}  // namespace crawlsim
