#pragma once
// Test support: run a shell command (stdout + stderr captured), read a file whole.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace crawlsim::test {

struct CommandResult {
  int code = -1;       // exit status, -1 if the command did not exit normally
  std::string output;  // stdout + stderr
};

inline CommandResult runShell(const std::string& cmd) {
  CommandResult r;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), p)) r.output += buf.data();
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// The crawlsim executable under test with these arguments.
inline CommandResult runCrawlsim(const std::string& args) { return runShell(std::string(CRAWLSIM_EXE) + " " + args); }

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace crawlsim::test
