#include "app/RunCommand.h"
#include "app/ScenarioSession.h"

#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>
#include <iostream>

#include "LuaSandbox.h"
#include "ScenarioApi.h"
#include "ModelLoader.h"
#include "sim/RunSummary.h"
#include "sim/Simulation.h"
#include "sim/EventLog.h"
#include "sim/TrajectoryLog.h"
#include "viz/CrawlerView.h"

namespace fs = std::filesystem;

namespace crawlsim {
namespace {

// SIGINT: the runner stops at the end of its step; a script that is running stops too.
volatile std::sig_atomic_t g_interrupted = 0;
Runner* g_runner = nullptr;
LuaSandbox* g_sandbox = nullptr;

void onSigint(int) {
  g_interrupted = 1;
  if (g_runner) g_runner->requestStop();
  if (g_sandbox) g_sandbox->requestInterrupt();
}

// Ctrl-C from the scenario's top level to the end of the run: the running script stops
// with an error, the step loop ends; either way the exit code is 130.
class SigintScope {
 public:
  explicit SigintScope(LuaSandbox& lua) {
    g_sandbox = &lua;
    g_interrupted = 0;
    previous_ = std::signal(SIGINT, onSigint);
  }
  ~SigintScope() {
    std::signal(SIGINT, previous_);
    g_sandbox = nullptr;
    g_runner = nullptr;
  }
  SigintScope(const SigintScope&) = delete;
  SigintScope& operator=(const SigintScope&) = delete;

 private:
  void (*previous_)(int) = SIG_DFL;
};

// The progress line on stderr (a terminal only), as an observer: every 256 steps it looks
// at the wall clock, at most 4 updates a second.
class ProgressLine : public RunObserver {
 public:
  ProgressLine(bool on, double duration)
      : on_(on && isatty(STDERR_FILENO)), duration_(duration), wall0_(std::chrono::steady_clock::now()) {}
  void onStep(const Simulation& sim, const std::vector<ReachEvent>&) override {
    if (on_ && (sim.getStepCount() & 255) == 0)
      update(sim, std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count());
  }
  void onFinish(const Simulation&, const std::vector<ReachEvent>&) override {
    if (shown_) std::fprintf(stderr, "\r%80s\r", "");
    shown_ = false;
  }

 private:
  void update(const Simulation& sim, double wall) {
    if (wall < next_) return;
    next_ = wall + 0.25;
    int reached = 0, total = 0;
    for (const auto& m : sim.controller().decision().marks()) total++, reached += m.reached ? 1 : 0;
    std::fprintf(stderr, "\r  t = %6.2f / %.2f s   RTF %6.1f   marks %d/%d reached   ", sim.getTime(), duration_,
                 wall > 0 ? sim.getTime() / wall : 0.0, reached, total);
    std::fflush(stderr);
    shown_ = true;
  }
  bool on_;
  double duration_;
  std::chrono::steady_clock::time_point wall0_;
  bool shown_ = false;
  double next_ = 0.25;
};

}  // namespace

std::string scenarioDir(const std::string& file) {
  fs::path p(file);
  return p.has_parent_path() ? p.parent_path().string() : std::string(".");
}

std::string resolveModelPath(const std::string& model, const std::string& scenario_file) {
  const bool isPath = model.find('/') != std::string::npos || (model.size() > 4 && model.substr(model.size() - 4) == ".lua");
  if (isPath) {
    if (fs::exists(model)) return model;
    fs::path rel = fs::path(scenarioDir(scenario_file)) / model;
    if (fs::exists(rel)) return rel.string();
    return model;
  }
  const std::string file = model + ".lua";
  for (const fs::path& dir : {fs::path(scenarioDir(scenario_file)) / ".." / "models", fs::path("models"),
                              fs::path(CRAWLSIM_MODEL_DIR)}) {
    if (fs::exists(dir / file)) return (dir / file).lexically_normal().string();
  }
  return (fs::path(CRAWLSIM_MODEL_DIR) / file).string();
}

// --viz: frames at ~30 Hz of simulated time (Sampling mode drops what the viewer can't show).
class ViewObserver : public RunObserver {
 public:
  explicit ViewObserver(Simulation& sim) : view_(sim) {}
  void onStep(const Simulation& sim, const std::vector<ReachEvent>&) override { view_.reportAt(sim.getTime()); }

 private:
  CrawlerView view_;
};

int runScenario(const RunRequest& req) {
  ScenarioSession session(req.scenario, req.seed.value_or(1));
  OpenOptions open;
  open.duration = req.duration;
  open.seed = req.seed;
  std::string error;
  SigintScope sigint(session.lua());
  if (session.open(open, error) != kExitOk) {
    std::cerr << "crawlsim: " << error << "\n";
    return g_interrupted ? kExitInterrupted : kExitBadInput;
  }
  const ScenarioConfig& cfg = session.config();
  const fs::path out = req.out_dir ? fs::path(*req.out_dir) : fs::path("out") / cfg.name;
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) {
    std::cerr << "crawlsim: cannot create output folder " << out << ": " << ec.message() << "\n";
    return kExitBadInput;
  }

  // The run: the scenario (first), events.csv, trajectory.csv, the view, the progress line.
  Simulation& sim = session.sim();
  ScenarioApi& api = session.api();
  Runner& runner = session.runner();
  EventLog events;
  events.open((out / "events.csv").string());
  TrajectoryLog log;
  try {
    log.open((out / "trajectory.csv").string());
  } catch (const std::exception& e) {
    std::cerr << "crawlsim: " << e.what() << "\n";
    return kExitBadInput;
  }
  log.setInterval(cfg.log_dt, cfg.step);
  runner.addObserver(&events, /*first=*/true);  // an event is on disk before its handler runs
  runner.addObserver(&log);
  std::unique_ptr<ViewObserver> view;
  if (req.viz) {
    view = std::make_unique<ViewObserver>(sim);
    runner.addObserver(view.get());
  }
  ProgressLine progress(!req.quiet, cfg.duration);
  runner.addObserver(&progress);

  g_runner = &runner;
  const auto wall0 = std::chrono::steady_clock::now();
  const RunOutcome outcome = session.runToEnd();
  RunSummaryInfo info;
  info.scenario = cfg.name;
  info.seed = cfg.seed;
  info.integrator = cfg.integrator;
  info.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  info.error = outcome.error;
  // A Ctrl-C inside a callback surfaces as the script's "interrupted" error: still 130.
  int code = outcome.exit_code == kExitBadInput && g_interrupted ? kExitInterrupted : outcome.exit_code;

  // 3. Outputs.
  info.expectations = api.evaluateExpectations(code == kExitOk);
  if (code == kExitOk)
    for (const auto& e : info.expectations)
      if (!e.passed) code = kExitExpectation;
  info.exit_code = code;
  try {
    writeRunSummary((out / "summary.json").string(), sim, info);
  } catch (const std::exception& e) {
    std::cerr << "crawlsim: " << e.what() << "\n";
  }
  if (info.error) std::cerr << "crawlsim: " << *info.error << "\n";
  if (code == kExitExpectation) {
    std::cerr << "crawlsim: expectations failed:\n";
    for (const auto& e : info.expectations)
      if (!e.passed) std::cerr << "  FAILED " << e.text << (e.detail.empty() ? "" : ": " + e.detail) << "\n";
  }
  int reached = 0, total = 0;
  for (const auto& m : api.port().getMarks()) total++, reached += m.reached ? 1 : 0;
  const auto& met = sim.metrics();
  std::cout << fmt::format("{}: {:.2f} s simulated in {:.2f} s (RTF {:.1f}), distance {:.3f} m, fell {}, marks {}/{} reached -> {}",
                           cfg.name, sim.getTime(), info.wall_time_s, info.wall_time_s > 0 ? sim.getTime() / info.wall_time_s : 0.0,
                           met.distance(), met.fell() ? fmt::format("at {:.2f} s", *met.fallTime()) : "no", reached, total,
                           out.string())
            << std::endl;
  return code;
}

}  // namespace crawlsim
