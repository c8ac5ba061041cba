#include "app/LineEditor.h"

#include <editline/readline.h>
#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace crawlsim {
namespace {

LineEditor* g_editor = nullptr;  // libedit's callbacks are plain functions
int g_wake_fd = -1;
const std::vector<std::string>* g_words = nullptr;

constexpr int kKillLine = 0x15;  // ^U: libedit's emacs binding that empties the line

// libedit reads every key through here: the keyboard, or a byte on the wake pipe.
int editorGetc(FILE*) {
  for (;;) {
    pollfd fds[2] = {{STDIN_FILENO, POLLIN, 0}, {g_wake_fd, POLLIN, 0}};
    if (poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;
      return EOF;
    }
    if (fds[1].revents & POLLIN) {
      char c = 0;
      if (read(g_wake_fd, &c, 1) == 1) {
        if (c == 'c') return kKillLine;
        if (c == 'q') return EOF;
      }
      continue;
    }
    unsigned char c = 0;
    const ssize_t n = read(STDIN_FILENO, &c, 1);
    if (n == 1) return c == 3 ? kKillLine : c;  // ^C as a key (no ISIG in raw mode) clears too
    if (n == 0) return EOF;
    if (errno != EINTR) return EOF;
  }
}

char* completionGenerator(const char* text, int state) {
  static std::size_t next = 0;
  if (state == 0) next = 0;
  const std::string prefix = text;
  while (next < g_words->size()) {
    const std::string& w = (*g_words)[next++];
    if (w.compare(0, prefix.size(), prefix) == 0) return strdup(w.c_str());
  }
  return nullptr;
}

char** complete(const char* text, int, int) {
  rl_attempted_completion_over = 1;  // no file-name completion
  return rl_completion_matches(text, completionGenerator);
}

}  // namespace

LineEditor::LineEditor(std::vector<std::string> words, std::string history_file)
    : words_(std::move(words)), history_file_(std::move(history_file)) {
  if (pipe(wake_) != 0) wake_[0] = wake_[1] = -1;
  if (wake_[0] >= 0) fcntl(wake_[0], F_SETFL, fcntl(wake_[0], F_GETFL) | O_NONBLOCK);
  g_editor = this;
  g_wake_fd = wake_[0];
  g_words = &words_;
  thread_ = std::thread([this] { run(); });
}

LineEditor::~LineEditor() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  cv_.notify_all();
  if (wake_[1] >= 0) {
    const char q = 'q';
    (void)!write(wake_[1], &q, 1);  // ends a readline() in progress
  }
  if (thread_.joinable()) thread_.join();
  for (int fd : wake_)
    if (fd >= 0) close(fd);
  g_editor = nullptr;
  g_wake_fd = -1;
  g_words = nullptr;
}

void LineEditor::run() {
  // SIGINT goes to the thread that runs Lua and the simulation, never this one.
  sigset_t block;
  sigemptyset(&block);
  sigaddset(&block, SIGINT);
  pthread_sigmask(SIG_BLOCK, &block, nullptr);

  rl_catch_signals = 0;  // libedit must not install its own handlers over ours
  rl_getc_function = editorGetc;
  rl_attempted_completion_function = complete;
  rl_basic_word_break_characters = const_cast<char*>(" \t\n\"\\'`@$><=;|&{(,+-*/");
  using_history();
  read_history(history_file_.c_str());
  for (;;) {
    std::string prompt;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      cv_.wait(lock, [&] { return requested_ || stopping_; });
      if (stopping_) return;
      requested_ = false;
      editing_ = true;
      prompt = prompt_;
    }
    // A Ctrl-C that came after the last line was finished is not for this one.
    for (char c; read(wake_[0], &c, 1) == 1;) {
      if (c == 'q') return;
    }
    char* raw = readline(prompt.c_str());
    std::string line = raw ? raw : "";
    if (raw && *raw) {
      add_history(raw);
      // libedit's write_history() writes only into an existing file.
      if (!std::filesystem::exists(history_file_)) std::ofstream(history_file_).close();
      write_history(history_file_.c_str());
    }
    std::free(raw);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      editing_ = false;
      if (raw == nullptr) ended_ = true;
      else have_line_ = true, line_ = line;
    }
    cv_.notify_all();
    if (raw == nullptr) return;
  }
}

void LineEditor::requestLine(const std::string& prompt) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    prompt_ = prompt;
    requested_ = true;
    editing_ = true;  // from now on the owner must not print
  }
  cv_.notify_all();
}

bool LineEditor::editing() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return editing_;
}

LineEditor::Got LineEditor::poll(std::string& line, std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mutex_);
  cv_.wait_for(lock, timeout, [&] { return have_line_ || ended_; });
  if (have_line_) {
    have_line_ = false;
    line = std::move(line_);
    return Got::Line;
  }
  return ended_ ? Got::End : Got::Nothing;
}

void LineEditor::clearLineFromSignal() {
  if (wake_[1] < 0) return;
  const char c = 'c';
  (void)!write(wake_[1], &c, 1);
}

}  // namespace crawlsim
