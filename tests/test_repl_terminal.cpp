// The terminal REPL as a person uses it: driven in a real terminal (tmux from Debian,
// send-keys to type, capture-pane to read the screen).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cctype>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <functional>
#include <string>
#include <thread>

#include "support/Process.h"

namespace fs = std::filesystem;
using crawlsim::test::runShell;
using crawlsim::test::slurp;
using Clock = std::chrono::steady_clock;

namespace {

std::string quote(const std::string& s) { return "'" + s + "'"; }

class TerminalRepl : public ::testing::Test {
 protected:
  void SetUp() override {
    socket_ = "crawlsim_test_" + std::to_string(getpid());
    home_ = fs::temp_directory_path() / socket_;
    fs::remove_all(home_);
    fs::create_directories(home_);
    const std::string cmd = "env HOME=" + home_.string() + " TERM=xterm-256color " + CRAWLSIM_EXE + " repl " +
                            CRAWLSIM_SOURCE_DIR + "/scenarios/crawl.lua";
    const auto r = tmux("new-session -d -s repl -x 120 -y 50 " + quote(cmd));
    ASSERT_EQ(r.code, 0) << "tmux did not start (is the tmux package installed? tools/setup.sh installs it): " << r.output;
    ASSERT_TRUE(waitFor([&] { return countPrompts(screen()) > 0; }, 20.0)) << screen();
  }
  void TearDown() override {
    tmux("kill-server");
    fs::remove_all(home_);
  }
  crawlsim::test::CommandResult tmux(const std::string& args) {
    return runShell("TERM=xterm-256color tmux -L " + socket_ + " " + args);
  }
  void keys(const std::string& k) { ASSERT_EQ(tmux("send-keys -t repl " + k).code, 0); }
  std::string screen() { return tmux("capture-pane -p -t repl").output; }
  static bool waitFor(const std::function<bool()>& ok, double seconds) {
    const auto end = Clock::now() + std::chrono::duration<double>(seconds);
    while (Clock::now() < end) {
      if (ok()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return ok();
  }
  // Lines of the screen that are a prompt (capture-pane drops the trailing blank of "> ").
  static int countPrompts(const std::string& s) {
    int n = 0;
    std::istringstream in(s);
    for (std::string line; std::getline(in, line);) n += line == ">" || line.rfind("> ", 0) == 0;
    return n;
  }
  std::string socket_;
  fs::path home_;
};

TEST_F(TerminalRepl, ResultOnceAfterItsLineCompletionHistoryCtrlCAndCtrlD) {
  // 1. A typed expression's result appears once, after its line and before the next prompt.
  keys("'2 + 40' Enter");
  ASSERT_TRUE(waitFor([&] { return screen().find("> 2 + 40\n42\n>") != std::string::npos; }, 10)) << screen();
  const std::string s1 = screen();
  EXPECT_EQ(std::count(s1.begin(), s1.end(), '4') >= 1, true);
  EXPECT_EQ(s1.find("42"), s1.rfind("42")) << "the result is shown twice:\n" << s1;
  EXPECT_EQ(s1.find("2 + 40"), s1.rfind("2 + 40")) << "the line is echoed twice:\n" << s1;

  // 2. Tab completes cpg.k_st to cpg.k_stance; Tab-Tab after cpg. lists the candidates.
  keys("'cpg.k_st' Tab");
  ASSERT_TRUE(waitFor([&] { return screen().find("> cpg.k_stance") != std::string::npos; }, 5)) << screen();
  keys("Enter");
  ASSERT_TRUE(waitFor([&] { return screen().find("> cpg.k_stance\n27.4\n") != std::string::npos; }, 5)) << screen();
  keys("'cpg.' Tab Tab");
  ASSERT_TRUE(waitFor([&] {
    const std::string s = screen();
    return s.find("cpg.k_swing") != std::string::npos && s.find("cpg.sigma") != std::string::npos;
  }, 5)) << screen();
  keys("C-u");

  // 3. Up recalls the previous line.
  keys("Up");
  ASSERT_TRUE(waitFor([&] { return screen().rfind("> cpg.k_stance") > screen().find("cpg.sigma"); }, 5)) << screen();
  keys("C-u");

  // 4. Ctrl-C during sim.step(300) returns to the prompt within 1 s; sim.time advances after.
  keys("'t0 = sim.time' Enter");
  keys("'sim.step(300)' Enter");
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const int promptsBefore = countPrompts(screen());
  const auto sent = Clock::now();
  keys("C-c");
  ASSERT_TRUE(waitFor([&] { return countPrompts(screen()) > promptsBefore; }, 5)) << screen();
  const double took = std::chrono::duration<double>(Clock::now() - sent).count();
  std::printf("[ measured ] Ctrl-C during sim.step(300): back at the prompt in %.2f s\n", took);
  EXPECT_LT(took, 1.0);
  keys("'print(\"t1\", sim.time)' Enter");
  std::this_thread::sleep_for(std::chrono::milliseconds(800));
  keys("'print(\"t2\", sim.time, t0)' Enter");
  std::smatch m;
  std::string s4;
  ASSERT_TRUE(waitFor([&] {
    s4 = screen();
    return std::regex_search(s4, m, std::regex("t1\\s+([0-9.]+)[\\s\\S]*t2\\s+([0-9.]+)\\s+([0-9.]+)"));
  }, 10)) << s4;
  const double t1 = std::stod(m[1]), t2 = std::stod(m[2]), t0 = std::stod(m[3]);
  EXPECT_GT(t1, t0);           // sim.step ran until the interrupt
  EXPECT_LT(t1, t0 + 300.0);   // ... and not to its end
  EXPECT_GT(t2, t1);           // the crawl goes on in real time afterwards

  // 5. Ctrl-D leaves; the history file holds the session.
  keys("C-d");
  ASSERT_TRUE(waitFor([&] { return tmux("has-session -t repl").code != 0; }, 10)) << screen();
  // libedit writes the history vis(3)-encoded: "\\040" for a blank, and so on.
  std::string history;
  const std::string raw = slurp(home_ / ".crawlsim_history");
  for (std::size_t i = 0; i < raw.size(); ++i) {
    if (raw[i] == '\\' && i + 3 < raw.size() && std::isdigit(static_cast<unsigned char>(raw[i + 1]))) {
      history += static_cast<char>(std::stoi(raw.substr(i + 1, 3), nullptr, 8));
      i += 3;
    } else {
      history += raw[i];
    }
  }
  EXPECT_NE(history.find("2 + 40"), std::string::npos) << history;
  EXPECT_NE(history.find("sim.step(300)"), std::string::npos) << history;
  EXPECT_NE(history.find("print(\"t2\", sim.time, t0)"), std::string::npos) << history;
}

TEST_F(TerminalRepl, CtrlCAtThePromptClearsTheLine) {
  keys("'this is not sent'");
  ASSERT_TRUE(waitFor([&] { return screen().find("this is not sent") != std::string::npos; }, 5)) << screen();
  keys("C-c");
  ASSERT_TRUE(waitFor([&] { return screen().find("this is not sent") == std::string::npos; }, 5)) << screen();
  keys("'1 + 1' Enter");
  ASSERT_TRUE(waitFor([&] { return screen().find("> 1 + 1\n2\n") != std::string::npos; }, 5)) << screen();
  EXPECT_EQ(tmux("has-session -t repl").code, 0);  // still running
}

}  // namespace
