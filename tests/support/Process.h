#pragma once
// Test support: run a shell command (stdout + stderr captured), read a file whole, run a
// child that a test can signal (Ctrl-C) while it runs.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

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

// A child process (argv[0] is an executable path) with stdout + stderr on one pipe.
class ChildProcess {
 public:
  explicit ChildProcess(const std::vector<std::string>& argv) {
    int fds[2];
    if (pipe(fds) != 0) return;
    pid_ = fork();
    if (pid_ == 0) {
      dup2(fds[1], STDOUT_FILENO);
      dup2(fds[1], STDERR_FILENO);
      close(fds[0]);
      close(fds[1]);
      std::vector<char*> args;
      for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
      args.push_back(nullptr);
      execv(args[0], args.data());
      _exit(127);
    }
    close(fds[1]);
    out_ = fds[0];
    fcntl(out_, F_SETFL, O_NONBLOCK);
  }
  ~ChildProcess() {
    if (pid_ > 0 && !status_) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    if (out_ >= 0) close(out_);
  }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  bool started() const { return pid_ > 0; }
  void signal(int sig) const {
    if (pid_ > 0 && !status_) kill(pid_, sig);
  }
  // Reads output until it holds `text`; false after timeout_s seconds or at end of output.
  bool waitForOutput(const std::string& text, double timeout_s) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (output_.find(text) == std::string::npos) {
      if (std::chrono::steady_clock::now() >= end || !readSome(20)) return output_.find(text) != std::string::npos;
    }
    return true;
  }
  // The exit code (-1 if killed by a signal), or nothing if still running after timeout_s.
  std::optional<int> waitExit(double timeout_s) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (!status_) {
      int st = 0;
      if (waitpid(pid_, &st, WNOHANG) == pid_) {
        status_ = st;
        break;
      }
      if (std::chrono::steady_clock::now() >= end) return std::nullopt;
      readSome(5);
    }
    while (readSome(0)) {
    }
    return WIFEXITED(*status_) ? WEXITSTATUS(*status_) : -1;
  }
  const std::string& output() const { return output_; }

 private:
  // Waits up to timeout_ms for output; false at end of output (or on error).
  bool readSome(int timeout_ms) {
    if (out_ < 0) return false;
    pollfd p{out_, POLLIN, 0};
    if (poll(&p, 1, timeout_ms) <= 0) return p.revents == 0 && !status_;
    char buf[4096];
    const ssize_t n = read(out_, buf, sizeof buf);
    if (n > 0) output_.append(buf, static_cast<std::size_t>(n));
    return n > 0 || (n < 0 && errno == EAGAIN);
  }
  pid_t pid_ = -1;
  int out_ = -1;
  std::optional<int> status_;
  std::string output_;
};

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace crawlsim::test
