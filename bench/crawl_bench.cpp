// crawlsim_bench: a testspeed-style benchmark of the crawl scenario (issue 6).
//
// Runs a scenario (default scenarios/crawl.lua, 10 s) through the same code path as
// `crawlsim run` -- ScenarioApi + Simulation + TrajectoryLog, events.csv, logging on at the
// scenario's log_dt -- and prints steps/s, the real-time factor and the microseconds per
// step split into dynamics (Simbody step + sensor read), controller (CPG, IK, decision layer,
// set points, metrics), scripting (event dispatch + api.runDue(), i.e. Lua timers and
// on() handlers) and logging (TrajectoryLog::append).
//
// Then:
//  - scripting overhead: the same run with an extra `every(0.001, function() end)` against
//    none, interleaved, median wall time of each, ratio (issue 4 asks < 10 % slower);
//  - accuracy: the same run (same integrator) at a 0.2 ms step (--fine-step), difference in
//    torso travel (%; issue 14 asks <= 1 %), in the final joint angles (max abs, rad), in
//    where the hands land (each touchdown of the fine run against the same hand's touchdown
//    nearest in time, within 0.25 s: max and mean distance in the ground plane, touchdowns
//    unmatched) and in the final heading (deg).
//
// --integrator and --step choose the physics' step (PhysicsOptions::integrator, the
// scenario's step otherwise); --duration the simulated time.
//
// Wall-clock numbers are for this benchmark only; nothing in the tests depends on them.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "LuaSandbox.h"
#include "ScenarioApi.h"
#include "app/RunCommand.h"
#include "app/ScenarioSession.h"
#include "ModelLoader.h"
#include "sim/Runner.h"
#include "sim/Simulation.h"
#include "sim/EventLog.h"
#include "sim/TrajectoryLog.h"

namespace fs = std::filesystem;
using namespace crawlsim;

namespace {

using Clock = std::chrono::steady_clock;
double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

struct RunResult {
  bool ok = false;
  std::string error;
  double sim_s = 0, wall_s = 0;
  long steps = 0;
  double step = 0;
  double dynamics_s = 0, controller_s = 0, scripting_s = 0, logging_s = 0;
  double distance = 0;
  bool fell = false;
  std::array<double, kNumJoints> q{};
  std::vector<Touchdown> touchdowns;
  double heading_deg = 0;
};

// Where the hands land, against a reference run: each reference touchdown paired with the
// same hand's touchdown nearest in time (a pair more than kMaxDt apart counts as unmatched).
struct LandingDiff {
  int matched = 0, unmatched = 0;
  double max_m = 0, mean_m = 0;
  double max_t = 0;  // time of the worst pair (reference touchdown)
};
LandingDiff compareLandings(const std::vector<Touchdown>& run, const std::vector<Touchdown>& ref, bool print) {
  constexpr double kMaxDt = 0.25;  // s, a quarter of a gait cycle
  LandingDiff d;
  double sum = 0;
  for (const Touchdown& r : ref) {
    const Touchdown* best = nullptr;
    for (const Touchdown& c : run)
      if (c.limb == r.limb && (!best || std::abs(c.t - r.t) < std::abs(best->t - r.t))) best = &c;
    if (!best || std::abs(best->t - r.t) > kMaxDt) {
      ++d.unmatched;
      continue;
    }
    const double e = std::hypot(best->x - r.x, best->y - r.y);
    if (print)
      std::printf("    %-9s t %6.3f / %6.3f s  x %7.4f / %7.4f  y %7.4f / %7.4f m  off %.4f m\n", r.limb.c_str(), best->t, r.t,
                  best->x, r.x, best->y, r.y, e);
    ++d.matched;
    sum += e;
    if (e > d.max_m) d.max_m = e, d.max_t = r.t;
  }
  d.mean_m = d.matched ? sum / d.matched : 0;
  return d;
}

struct RunOptions {
  std::string scenario;
  fs::path out;
  double step = 0;  // 0 = the scenario's
  double duration = 0;  // 0 = the scenario's
  std::optional<Integrator> integrator;
};

// A run as `crawlsim run` makes it: the session's Runner with the scenario, events.csv and
// trajectory.csv as observers, timing each observer (the real loop, not a copy of it).
RunResult runOnce(const RunOptions& o) {
  RunResult r;
  ScenarioSession session(o.scenario);
  OpenOptions open;
  if (o.step > 0) open.step = o.step;
  if (o.duration > 0) open.duration = o.duration;
  open.integrator = o.integrator;
  if (session.open(open, r.error) != kExitOk) return r;
  const ScenarioConfig& cfg = session.config();
  Simulation& sim = session.sim();
  Runner& runner = session.runner();
  fs::create_directories(o.out);
  EventLog events;
  events.open((o.out / "events.csv").string());
  TrajectoryLog log;
  log.open((o.out / "trajectory.csv").string());
  log.setInterval(cfg.log_dt, cfg.step);
  runner.addObserver(&events, /*first=*/true);  // observer 0: events.csv; 1: the scenario
  runner.addObserver(&log);                     // 2: trajectory.csv
  runner.setTiming(true);

  const auto wall0 = Clock::now();
  const RunOutcome outcome = session.runToEnd();
  r.wall_s = seconds(Clock::now() - wall0);
  r.ok = outcome.exit_code == kExitOk;
  if (outcome.error) r.error = *outcome.error;
  const auto& split = runner.getObserverSeconds();

  r.sim_s = sim.getTime();
  r.steps = sim.timing().steps;
  r.step = cfg.step;
  r.dynamics_s = sim.timing().dynamics_s;
  r.controller_s = sim.timing().controller_s;
  r.scripting_s = split[0] + split[1];  // event records and the scenario's handlers and timers
  r.logging_s = split[2];
  r.distance = sim.metrics().distance();
  r.fell = sim.metrics().fell();
  r.q = sim.getSensors().q;
  r.touchdowns = sim.metrics().touchdowns();
  r.heading_deg = sim.metrics().headingChangeDeg();
  return r;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

const RunResult& medianRun(const std::vector<RunResult>& runs) {
  std::vector<std::size_t> idx(runs.size());
  for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
  std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return runs[a].wall_s < runs[b].wall_s; });
  return runs[idx[(idx.size() - 1) / 2]];
}

double us(double s, long steps) { return steps > 0 ? 1e6 * s / static_cast<double>(steps) : 0.0; }

void printRun(const char* label, const RunResult& r) {
  const double other = r.wall_s - r.dynamics_s - r.controller_s - r.scripting_s - r.logging_s;
  std::printf("  %-10s wall %7.3f s  RTF %6.2f  steps/s %8.0f  us/step %6.2f = dyn %6.2f + ctl %5.2f + lua %5.2f + log %5.2f + other %5.2f  travel %.4f m%s\n",
              label, r.wall_s, r.sim_s / r.wall_s, r.steps / r.wall_s, us(r.wall_s, r.steps), us(r.dynamics_s, r.steps),
              us(r.controller_s, r.steps), us(r.scripting_s, r.steps), us(r.logging_s, r.steps), us(other, r.steps),
              r.distance, r.fell ? "  FELL" : "");
  std::fflush(stdout);
}

[[noreturn]] void usage(int code) {
  std::fprintf(code ? stderr : stdout,
               "usage: crawlsim_bench [SCENARIO.lua] [--repeat N] [--out DIR] [--no-overhead] [--no-accuracy]\n"
               "                      [--integrator NAME] [--step S] [--duration S] [--fine-step S] [--fine-integrator NAME] [--landings]\n"
               "  SCENARIO     default %s/scenarios/crawl.lua\n"
               "  --repeat N   interleaved rounds of the timed runs (default 3); the median is reported\n"
               "  --out DIR    where the runs write trajectory.csv/events.csv (default a temp folder)\n"
               "  --no-overhead  skip the every(0.001) scripting-overhead runs\n"
               "  --no-accuracy  skip the accuracy run at the fine step\n"
               "  --integrator NAME  semi-explicit-euler (default), implicit-damping, implicit-spring-damper, implicit-contact\n"
               "  --step S     physics step in s (default: the scenario's)\n"
               "  --duration S simulated time in s (default: the scenario's)\n"
               "  --fine-step S  the accuracy run's step (default 0.0002 s)\n"
               "  --fine-integrator NAME  the accuracy run's integrator (default: the timed runs')\n"
               "  --landings   print each touchdown of the accuracy comparison (run / fine)\n",
               CRAWLSIM_SOURCE_DIR);
  std::exit(code);
}

}  // namespace

int main(int argc, char** argv) {
  std::string scenario = std::string(CRAWLSIM_SOURCE_DIR) + "/scenarios/crawl.lua";
  int repeat = 3;
  bool overhead = true, accuracy = true, printLandings = false;
  double step = 0, duration = 0, fineStep = 0.0002;
  std::optional<Integrator> integrator, fineIntegrator;
  auto positive = [&](const char* flag, const char* text) {
    char* end = nullptr;
    const double v = std::strtod(text, &end);
    if (end == text || *end != '\0' || !(v > 0) || !std::isfinite(v)) {
      std::fprintf(stderr, "crawlsim_bench: %s %s: expected a positive number of seconds\n", flag, text);
      std::exit(2);
    }
    return v;
  };
  fs::path out = fs::temp_directory_path() / fmt::format("crawlsim_bench_{}", static_cast<long>(getpid()));
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") usage(0);
    else if (a == "--repeat" && i + 1 < argc) repeat = std::max(1, std::atoi(argv[++i]));
    else if (a == "--out" && i + 1 < argc) out = argv[++i];
    else if (a == "--no-overhead") overhead = false;
    else if (a == "--no-accuracy") accuracy = false;
    else if (a == "--landings") printLandings = true;
    else if (a == "--step" && i + 1 < argc) step = positive("--step", argv[++i]);
    else if (a == "--duration" && i + 1 < argc) duration = positive("--duration", argv[++i]);
    else if (a == "--fine-step" && i + 1 < argc) fineStep = positive("--fine-step", argv[++i]);
    else if ((a == "--integrator" || a == "--fine-integrator") && i + 1 < argc) {
      Integrator it;
      if (!parseIntegrator(argv[++i], it)) {
        std::fprintf(stderr, "crawlsim_bench: %s %s: expected semi-explicit-euler, implicit-damping, implicit-spring-damper or implicit-contact\n",
                     a.c_str(), argv[i]);
        return 2;
      }
      (a == "--integrator" ? integrator : fineIntegrator) = it;
    }
    else if (!a.empty() && a[0] != '-') scenario = a;
    else usage(2);
  }
  if (!fs::exists(scenario)) {
    std::fprintf(stderr, "crawlsim_bench: %s: no such scenario file\n", scenario.c_str());
    return 2;
  }

  // The overhead variant: the scenario plus one empty callback every 1 ms.
  const fs::path everyScenario = out / "with_every.lua";
  fs::create_directories(out);
  {
    std::ifstream in(scenario);
    std::stringstream text;
    text << in.rdbuf();
    std::ofstream o(everyScenario);
    o << text.str() << "\n-- crawlsim_bench: scripting overhead probe\nevery(0.001, function() end)\n";
  }

  std::printf("crawlsim_bench: %s, logging on (trajectory.csv, events.csv in %s)\n", scenario.c_str(), out.c_str());
  std::vector<RunResult> plain, every;
  for (int k = 0; k < repeat; ++k) {
    RunResult r = runOnce({scenario, out / "plain", step, duration, integrator});
    if (!r.ok) {
      std::fprintf(stderr, "crawlsim_bench: run failed: %s\n", r.error.c_str());
      return 3;
    }
    printRun(fmt::format("plain #{}", k + 1).c_str(), r);
    plain.push_back(r);
    if (overhead) {
      RunResult e = runOnce({everyScenario.string(), out / "every", step, duration, integrator});
      if (!e.ok) {
        std::fprintf(stderr, "crawlsim_bench: run with every() failed: %s\n", e.error.c_str());
        return 3;
      }
      printRun(fmt::format("every #{}", k + 1).c_str(), e);
      every.push_back(e);
    }
  }

  const RunResult& m = medianRun(plain);
  std::vector<double> wp, dyn, ctl, lua, lg;
  for (const auto& r : plain) {
    wp.push_back(r.wall_s);
    dyn.push_back(us(r.dynamics_s, r.steps));
    ctl.push_back(us(r.controller_s, r.steps));
    lua.push_back(us(r.scripting_s, r.steps));
    lg.push_back(us(r.logging_s, r.steps));
  }
  const double wall = median(wp);
  const double rtf = m.sim_s / wall;
  const double sps = static_cast<double>(m.steps) / wall;
  std::printf("\nmedian of %d: %.2f s simulated, %ld steps of %.4g s, wall %.3f s\n", repeat, m.sim_s, m.steps, m.step, wall);
  std::printf("  steps/s %.0f   real-time factor %.2f   us/step %.2f\n", sps, rtf, 1e6 * wall / m.steps);
  std::printf("  us/step split (medians): dynamics %.2f  controller %.2f  scripting %.2f  logging %.2f\n", median(dyn),
              median(ctl), median(lua), median(lg));

  double ratio = 0, luaEvery = 0;
  if (overhead) {
    std::vector<double> we, le;
    for (const auto& r : every) {
      we.push_back(r.wall_s);
      le.push_back(us(r.scripting_s, r.steps));
    }
    ratio = median(we) / wall;
    luaEvery = median(le);
    std::printf("scripting overhead, every(0.001, function() end) vs none: wall %.3f / %.3f s = %.3f (%+.1f %%; issue 4 asks < 10 %%)\n",
                median(we), wall, ratio, 100 * (ratio - 1));
    std::printf("  scripting us/step %.2f with, %.2f without (+%.2f us per callback)\n", luaEvery, median(lua),
                luaEvery - median(lua));
  }

  double travelPct = 0, dqMax = 0, fineDist = 0, headingDiff = 0;
  LandingDiff land;
  if (accuracy) {
    RunResult fine = runOnce({scenario, out / "fine", fineStep, duration, fineIntegrator ? fineIntegrator : integrator});
    if (!fine.ok) {
      std::fprintf(stderr, "crawlsim_bench: run with step %.4g failed: %s\n", fineStep, fine.error.c_str());
      return 3;
    }
    printRun("fine step", fine);
    fineDist = fine.distance;
    travelPct = 100 * std::abs(m.distance - fine.distance) / std::abs(fine.distance);
    int worst = 0;
    for (int j = 0; j < kNumJoints; ++j) {
      const double d = std::abs(m.q[j] - fine.q[j]);
      if (d > dqMax) dqMax = d, worst = j;
    }
    std::printf("accuracy, step %.4g s vs %.4g s: travel %.4f vs %.4f m -> %.2f %% (%s 1 %%), final joint angles max |dq| %.4f rad (%s)\n",
                m.step, fine.step, m.distance, fine.distance, travelPct, travelPct <= 1 ? "within" : "OUTSIDE", dqMax,
                std::string(kJointNames[worst]).c_str());
    land = compareLandings(m.touchdowns, fine.touchdowns, printLandings);
    headingDiff = m.heading_deg - fine.heading_deg;
    std::printf("  landings: %d of the fine run's hand touchdowns matched (%d unmatched): max %.4f m (at t=%.2f s), mean %.4f m; "
                "final heading %.2f vs %.2f deg (%+.2f)\n",
                land.matched, land.unmatched, land.max_m, land.max_t, land.mean_m, m.heading_deg, fine.heading_deg,
                headingDiff);
  }

  std::printf("RESULT engine=crawlsim-simbody integrator=%s dt=%g sim_s=%.3f steps=%ld repeats=%d "
              "wall_s_median=%.4f rtf=%.3f steps_per_s=%.0f us_dynamics=%.3f us_controller=%.3f us_scripting=%.3f "
              "us_logging=%.3f dx=%.4f fell=%s",
              getIntegratorName(integrator.value_or(PhysicsOptions{}.integrator)), m.step, m.sim_s, m.steps, repeat, wall, rtf, sps, median(dyn), median(ctl), median(lua), median(lg),
              m.distance, m.fell ? "yes" : "no");
  if (overhead) std::printf(" every_ratio=%.4f", ratio);
  if (accuracy)
    std::printf(" dx_fine=%.4f travel_diff_pct=%.3f dq_max_rad=%.5f landings_matched=%d landings_unmatched=%d "
                "landing_max_m=%.4f landing_mean_m=%.4f heading_deg=%.2f heading_diff_deg=%.2f",
                fineDist, travelPct, dqMax, land.matched, land.unmatched, land.max_m, land.mean_m, m.heading_deg,
                headingDiff);
  std::printf("\n");
  return 0;
}
