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
#include "model/ModelLoader.h"
#include "sim/RunSummary.h"
#include "sim/Simulation.h"
#include "sim/EventLog.h"
#include "sim/TrajectoryLog.h"
#include "viz/CrawlerView.h"

namespace fs = std::filesystem;

namespace crawlsim {
namespace {

volatile std::sig_atomic_t g_interrupted = 0;
LuaSandbox* g_sandbox = nullptr;

void onSigint(int) {
  g_interrupted = 1;
  if (g_sandbox) g_sandbox->requestInterrupt();
}

// Ctrl-C from the scenario's top level to the end of the run (a second one while the logs
// are written is ignored): the running script stops with an error, the step loop ends.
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
  }
  SigintScope(const SigintScope&) = delete;
  SigintScope& operator=(const SigintScope&) = delete;

 private:
  void (*previous_)(int) = SIG_DFL;
};

class ProgressLine {
 public:
  explicit ProgressLine(bool on) : on_(on && isatty(STDERR_FILENO)) {}
  void update(const Simulation& sim, double duration, double wall) {
    if (!on_ || wall < next_) return;
    next_ = wall + 0.25;
    int reached = 0, total = 0;
    for (const auto& m : sim.controller().decision().marks()) total++, reached += m.reached ? 1 : 0;
    std::fprintf(stderr, "\r  t = %6.2f / %.2f s   RTF %6.1f   marks %d/%d reached   ", sim.getTime(), duration,
                 wall > 0 ? sim.getTime() / wall : 0.0, reached, total);
    std::fflush(stderr);
    shown_ = true;
  }
  void finish() {
    if (shown_) std::fprintf(stderr, "\r%80s\r", "");
  }

 private:
  bool on_;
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

int runScenario(const RunRequest& req) {
  ScenarioSession session(req.scenario, req.seed.value_or(1));
  if (req.seed) session.api().setSeedOverride(*req.seed);
  SigintScope sigint(session.lua());
  // 1. Configuration phase: the script's top level.
  try {
    session.load();
  } catch (const LuaError& e) {
    std::cerr << "crawlsim: " << e.what() << "\n";
    return g_interrupted ? kExitInterrupted : kExitBadInput;
  }
  ScenarioConfig& cfg = session.config();
  if (req.duration) cfg.duration = *req.duration;
  if (req.seed) cfg.seed = *req.seed;

  // 2. The model and the simulation at t = 0.
  try {
    session.start();
  } catch (const ModelError& e) {
    std::cerr << "crawlsim: model: " << e.what() << "\n";
    return kExitBadInput;
  }
  const fs::path out = req.out_dir ? fs::path(*req.out_dir) : fs::path("out") / cfg.name;
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) {
    std::cerr << "crawlsim: cannot create output folder " << out << ": " << ec.message() << "\n";
    return kExitBadInput;
  }

  // 3. Simulation phase.
  Simulation& sim = session.sim();
  ScenarioApi& api = session.api();
  TrajectoryLog log;
  RunSummaryInfo info;
  info.scenario = cfg.name;
  info.seed = cfg.seed;
  // --viz: frames at ~30 Hz of simulated time, Sampling mode drops what the viewer can't show.
  std::unique_ptr<CrawlerView> view;
  if (req.viz) view = std::make_unique<CrawlerView>(sim);
  EventLog events;
  events.open((out / "events.csv").string());
  // The decision layer's events go to events.csv and, during the run, to the scenario
  // (sim.events(), on() callbacks, stance/swing/fall detection).
  auto writeEvents = [&](bool dispatch) {
    const auto evs = sim.controller().decision().takeEvents();
    events.append(evs);
    if (dispatch) api.onStep(evs);
  };
  try {
    log.open((out / "trajectory.csv").string());
  } catch (const std::exception& e) {
    std::cerr << "crawlsim: " << e.what() << "\n";
    return kExitBadInput;
  }

  ProgressLine progress(!req.quiet);
  const auto wall0 = std::chrono::steady_clock::now();
  auto wall = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count(); };
  int code = kExitOk;
  const long logEvery = std::max(1L, std::lround(cfg.log_dt / cfg.step));
  const long totalSteps = std::lround(cfg.duration / cfg.step);
  try {
    api.runDue();  // at(0, ...)
    log.append(sim);
    for (long n = 1; n <= totalSteps && !g_interrupted; ++n) {
      sim.step();
      writeEvents(true);
      api.runDue();
      if (n % logEvery == 0) log.append(sim);
      if (view) view->reportAt(sim.getTime());
      if ((n & 255) == 0) progress.update(sim, cfg.duration, wall());
    }
    if (g_interrupted) {
      info.error = fmt::format("interrupted at t={:.3f} s", sim.getTime());
      code = kExitInterrupted;
    }
  } catch (const LuaError& e) {
    info.error = e.what();
    code = g_interrupted ? kExitInterrupted : kExitBadInput;  // Ctrl-C in a callback
  } catch (const SimulationDiverged& e) {
    info.error = e.what();
    code = kExitSimFailed;
  }
  info.wall_time_s = wall();
  progress.finish();
  log.close();
  writeEvents(false);
  events.close();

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
  for (const auto& m : sim.controller().decision().marks()) total++, reached += m.reached ? 1 : 0;
  const auto& met = sim.metrics();
  std::cout << fmt::format("{}: {:.2f} s simulated in {:.2f} s (RTF {:.1f}), distance {:.3f} m, fell {}, marks {}/{} reached -> {}",
                           cfg.name, sim.getTime(), info.wall_time_s, info.wall_time_s > 0 ? sim.getTime() / info.wall_time_s : 0.0,
                           met.distance(), met.fell() ? fmt::format("at {:.2f} s", *met.fallTime()) : "no", reached, total,
                           out.string())
            << std::endl;
  return code;
}

}  // namespace crawlsim
