#pragma once
// A Lua 5.4 state with the habits of Redis and nmap: only safe libraries, text chunks
// only, an instruction budget per call, an allocator with a cap, tracebacks on error.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>

struct lua_State;
struct lua_Debug;

namespace crawlsim {

// A Lua failure already formatted for the user ("file:line: message" + traceback).
// "WHAT at t=T s" ("at t=T s" when `what` is empty): where a callback's error happened.
std::string formatTimeContext(const std::string& what, double t);

class LuaError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct SandboxLimits {
  std::size_t memory_bytes = 256u << 20;      // allocator cap
  std::int64_t instructions_per_call = 200'000'000;  // top-level chunk and each callback
};

class LuaSandbox {
 public:
  explicit LuaSandbox(SandboxLimits limits = {}, std::uint64_t seed = 0);
  ~LuaSandbox();
  LuaSandbox(const LuaSandbox&) = delete;
  LuaSandbox& operator=(const LuaSandbox&) = delete;

  lua_State* get() const { return L_; }

  // Seeds math.random (the scenario seed makes runs reproducible).
  void seedRandom(std::uint64_t seed);

  // Loads a text chunk (binary chunks are refused) and runs it under the budget.
  // Returns the number of results left on the stack. Throws LuaError.
  int runFile(const std::string& path, int nresults = 0);
  int runString(const std::string& code, const std::string& chunkname, int nresults = 0);

  // Calls the function at the top of the stack (below its nargs arguments) under the
  // budget, with a traceback on error; `context` prefixes the message (e.g. "at t=4.000 s").
  void protectedCall(int nargs, int nresults, const std::string& context);
  // The same with the context "WHAT at t=T s" ("at t=T s" when `what` is empty), formatted
  // only if the call fails: timers and event handlers run every step.
  void protectedCall(int nargs, int nresults, const char* what, double t);

  // Asynchronous interrupt (Ctrl-C; safe in a signal handler or from another thread): the
  // running script stops with the error "interrupted". If no script runs, the next one
  // stops at once.
  void requestInterrupt() { interrupt_ = true; }
  // Drops a pending interrupt (and a stop, when no protected call is running).
  void clearInterrupt();

  // Once the budget or an interrupt has fired, every later instruction raises the same
  // error again, so that no pcall, xpcall or coroutine.resume in the script can swallow
  // it; the stop lasts until the outermost protected call has returned.
  bool stopped() const { return stop_ != Stop::None; }

  const SandboxLimits& limits() const { return limits_; }

  // Directory from which `require` may load helper modules ("" = require disabled).
  void setModuleDirectory(const std::string& dir);

 private:
  static void* allocate(void* ud, void* ptr, std::size_t osize, std::size_t nsize);
  enum class Stop { None, Budget, Interrupt };
  static void countHook(lua_State* L, ::lua_Debug* ar);
  [[noreturn]] void raiseStop(lua_State* L) const;
  void armBudget();
  void endStop();
  // lua_pcall under the budget with the traceback handler; the error message on failure.
  std::optional<std::string> callWithHandler(int nargs, int nresults);

  lua_State* L_ = nullptr;
  SandboxLimits limits_;
  std::size_t used_ = 0;
  std::int64_t budget_left_ = 0;
  std::atomic<bool> interrupt_{false};  // lock-free, so a signal handler may set it
  static_assert(std::atomic<bool>::is_always_lock_free);
  Stop stop_ = Stop::None;
  int depth_ = 0;  // protected calls running (nested ones: callbacks from C++ called by Lua)
};

// The sandbox that owns a lua_State (stored in the state's extra space).
LuaSandbox& sandboxOf(lua_State* L);

}  // namespace crawlsim
