#pragma once
// The exit status of every command (README "Running"; scripts outside rely on these).
namespace crawlsim {

enum ExitCode : int {
  kExitOk = 0,
  kExitExpectation = 1,   // ran, an expectation failed
  kExitBadInput = 2,      // option, script, model, Lua error, instruction budget
  kExitSimFailed = 3,     // the simulation diverged
  kExitInterrupted = 130  // SIGINT (128 + 2, the shell's convention)
};

}  // namespace crawlsim
