#pragma once
// The REPL's line editing in a thread of its own (libedit's readline: arrows, history and
// its search, Tab completion that lists candidates, Ctrl-L). The thread that owns Lua and
// the simulation asks for a line, keeps simulating while the person types, and takes the
// finished line; it prints nothing while a line is being edited, so output never
// interleaves with the prompt. Only the editor thread calls libedit.
#include <condition_variable>
#include <chrono>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace crawlsim {

class LineEditor {
 public:
  // `words`: completion candidates; `history_file`: read at start, written after every
  // line (so every way out keeps the session's history).
  LineEditor(std::vector<std::string> words, std::string history_file);
  ~LineEditor();
  LineEditor(const LineEditor&) = delete;
  LineEditor& operator=(const LineEditor&) = delete;

  // Shows `prompt` and edits one line.
  void requestLine(const std::string& prompt);
  // Whether a line is being edited now (the owner must not print).
  bool editing() const;
  enum class Got { Nothing, Line, End };
  // The finished line, End (Ctrl-D), or Nothing after `timeout`.
  Got poll(std::string& line, std::chrono::milliseconds timeout);
  // Async-signal-safe: Ctrl-C while a line is edited clears that line.
  void clearLineFromSignal();

 private:
  void run();

  std::vector<std::string> words_;
  std::string history_file_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  bool requested_ = false, editing_ = false, have_line_ = false, ended_ = false, stopping_ = false;
  std::string prompt_, line_;
  int wake_[2] = {-1, -1};  // pipe: 'c' = clear the line, 'q' = stop
  std::thread thread_;
};

}  // namespace crawlsim
