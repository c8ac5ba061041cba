// crawlsim_marks_bench: what a course of many marks costs (issue 14, part 5).
//
// Lays N marks along a course N / 500 m long starting at the robot (500 marks per m:
// 100 000 marks over 200 m) from the scenario's top level with mark{} as a script does,
// then runs the crawl for 10 s. The course is one the robot can crawl:
//  - two lanes on the hands' own landings: a mark on each touchdown of the left and the
//    right hand in the run without marks (its GaitMetrics touchdowns, after the first
//    second), then on at that hand's mean stride, same y, to the course's end: a hand comes
//    down on a mark about every swing and reaches it with a small correction;
//  - the rest (N minus those) beside the path, 1.0 to 2.0 m to either side of it (x
//    seeded random along the course): out of every hand's reach and beyond the decision
//    layer's judge radius, as the marks of a long course the robot passes by are.
// (The earlier course, two +-1 cm lanes of a mark every 4 mm on the natural tracks, drew a
// reach every swing toward marks off the landing once the closest-posture IK was added,
// and the robot fell at every N.) Prints, per N:
//  - load: wall time of ScenarioSession::open (the Lua top level laying the marks, the
//    model, the simulation, its start state) and the process's peak RSS after it;
//  - run: the real-time factor of the 10 s run (the Runner's loop alone), median of the
//    rounds, against the same run without marks, interleaved round by round;
//  - how many marks the robot reached and whether it fell.
// The bar (issue 14): 100 000 marks along 200 m load in under 1 s, and the 10 s run's RTF
// is within 20 % of the run without marks. Also a short course of the same density
// (1 000 marks over 2 m): a long course costs per step what a short one does.
//
//   build/bench/crawlsim_marks_bench [--repeat N] [--counts 1000,100000] [--duration S] [--keep DIR]
// (--keep DIR: the scenarios are written into DIR and kept, to rerun them with crawlsim run)
//
// Wall-clock numbers are for this benchmark only; nothing in the tests depends on them.
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "app/ScenarioSession.h"

namespace fs = std::filesystem;
using namespace crawlsim;

namespace {

using Clock = std::chrono::steady_clock;
double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

double peakRssMb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // ru_maxrss is in kB on Linux
}

// The hands' landings in the run without marks: (x, y) per hand, in time order.
struct Landings {
  std::vector<std::pair<double, double>> left, right;
};

// The scenario: a plain crawl plus `count` marks over the course (see the top).
fs::path writeScenario(const fs::path& dir, long count, double duration, const Landings& land) {
  fs::create_directories(dir);
  const fs::path f = dir / fmt::format("marks_{}.lua", count);
  std::ofstream out(f);
  out << fmt::format("scenario{{ name = \"marks_{}\", duration = {}, seed = 1 }}\n", count, duration);
  if (count == 0) return f;
  const double length = static_cast<double>(count) / 500.0;
  long laid = 0;
  auto lane = [&](const std::vector<std::pair<double, double>>& l, const char* hand) {
    if (l.size() < 2) return;
    const double stride = (l.back().first - l.front().first) / static_cast<double>(l.size() - 1);
    for (const auto& [x, y] : l) {
      if (x > length || laid >= count) return;
      out << fmt::format("mark{{ x = {:.6f}, y = {:.6f}, hand = \"{}\" }}\n", x, y, hand);
      ++laid;
    }
    for (double x = l.back().first + stride; x <= length && laid < count; x += stride, ++laid)
      out << fmt::format("mark{{ x = {:.6f}, y = {:.6f}, hand = \"{}\" }}\n", x, l.back().second, hand);
  };
  lane(land.left, "left");
  lane(land.right, "right");
  // The rest beside the path, out of reach: |y| in [1.0, 2.0] m from the path's middle.
  const double mid = land.left.empty() || land.right.empty() ? 0.05 : 0.5 * (land.left[0].second + land.right[0].second);
  out << fmt::format("local n, length, mid = {}, {}, {}\n", count - laid, length, mid);
  out << "for i = 1, n do\n"
         "  local side = i % 2 == 0 and 1 or -1\n"
         "  mark{ x = math.random() * length, y = mid + side * (1.0 + 1.0 * math.random()) }\n"
         "end\n";
  return f;
}

struct Result {
  bool ok = false;
  std::string error;
  double load_s = 0, run_wall_s = 0, sim_s = 0;
  long reached = 0, marks = 0;
  bool fell = false;
};

Result runOnce(const fs::path& scenario, Landings* landings = nullptr) {
  Result r;
  ScenarioSession session(scenario.string());
  const auto t0 = Clock::now();
  if (session.open(OpenOptions{}, r.error) != kExitOk) return r;
  const auto t1 = Clock::now();
  const RunOutcome outcome = session.runToEnd();
  const auto t2 = Clock::now();
  if (outcome.error) {
    r.error = *outcome.error;
    return r;
  }
  r.ok = true;
  r.load_s = seconds(t1 - t0);
  r.run_wall_s = seconds(t2 - t1);
  r.sim_s = session.sim().getTime();
  for (const auto& m : session.sim().controller().decision().marks()) r.reached += m.reached ? 1 : 0;
  r.marks = static_cast<long>(session.sim().controller().decision().marks().size());
  r.fell = session.sim().metrics().fell();
  if (landings)
    for (const auto& td : session.sim().metrics().touchdowns()) {
      if (td.t < 1.0) continue;  // the gait grows in during the first second
      if (td.limb == "left_arm") landings->left.emplace_back(td.x, td.y);
      if (td.limb == "right_arm") landings->right.emplace_back(td.x, td.y);
    }
  return r;
}

std::vector<long> parseCounts(const std::string& s) {
  std::vector<long> v;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, ',');) v.push_back(std::atol(item.c_str()));
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  int repeat = 3;
  double duration = 10.0;
  std::vector<long> counts = {1000, 2000, 8000, 32000, 100000, 200000};
  std::string keep;  // --keep DIR: the scenarios are written there and kept
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--repeat" && i + 1 < argc) repeat = std::max(1, std::atoi(argv[++i]));
    else if (a == "--duration" && i + 1 < argc) duration = std::atof(argv[++i]);
    else if (a == "--counts" && i + 1 < argc) counts = parseCounts(argv[++i]);
    else if (a == "--keep" && i + 1 < argc) keep = argv[++i];
    else {
      std::fprintf(stderr,
                   "usage: crawlsim_marks_bench [--repeat N] [--counts N1,N2,...] [--duration S] [--keep DIR]\n"
                   "  N marks over a course N/500 m long (lanes on the hands' landings, the rest beside the path);\n  each N's run interleaved with the\n"
                   "  run without marks, --repeat rounds (default 3), medians reported\n");
      return 2;
    }
  }
  const fs::path dir = keep.empty() ? fs::temp_directory_path() / fmt::format("crawlsim_marks_bench_{}", ::getpid()) : fs::path(keep);
  const fs::path plain = writeScenario(dir, 0, duration, {});
  Landings landings;
  if (const Result first = runOnce(plain, &landings); !first.ok) {
    std::fprintf(stderr, "crawlsim_marks_bench: %s\n", first.error.c_str());
    return 1;
  }
  std::printf("landings in the run without marks (after 1 s): %zu left, %zu right\n", landings.left.size(),
              landings.right.size());
  std::printf("%8s %9s %9s %9s %8s %8s %9s %8s %5s\n", "marks", "course_m", "load_s", "rss_MB", "RTF", "RTF_0",
              "RTF/RTF_0", "reached", "fell");
  for (long n : counts) {
    const fs::path f = writeScenario(dir, n, duration, landings);
    std::vector<double> load, rtf, rtf0;
    Result last;
    for (int k = 0; k < repeat; ++k) {
      const Result with = runOnce(f);
      const Result without = runOnce(plain);
      if (!with.ok || !without.ok) {
        std::fprintf(stderr, "crawlsim_marks_bench: %s\n", (with.ok ? without.error : with.error).c_str());
        return 1;
      }
      load.push_back(with.load_s);
      rtf.push_back(with.sim_s / with.run_wall_s);
      rtf0.push_back(without.sim_s / without.run_wall_s);
      last = with;
    }
    const double ratio = median(rtf) / median(rtf0);
    std::printf("%8ld %9.1f %9.3f %9.1f %8.1f %8.1f %9.3f %8ld %5s\n", n, static_cast<double>(n) / 500.0, median(load),
                peakRssMb(), median(rtf), median(rtf0), ratio, last.reached, last.fell ? "yes" : "no");
    std::fflush(stdout);
  }
  if (keep.empty()) fs::remove_all(dir);
  return 0;
}
