// crawlsim_marks_bench: what a course of many marks costs (issue 14, part 5).
//
// Lays N marks along a course N / 500 m long starting at the robot (500 marks per m:
// 100 000 marks over 200 m), in two lanes on the hands' natural tracks (left hand y = 0.2 m,
// right y = -0.1 m, +-1 cm, x seeded random), from the scenario's top level with mark{} as
// a script does, then runs the crawl for 10 s. (Marks strewn over the whole width instead
// make the robot fall within 3 s: a reach every swing.) Prints, per N:
//  - load: wall time of ScenarioSession::open (the Lua top level laying the marks, the
//    model, the simulation, its start state) and the process's peak RSS after it;
//  - run: the real-time factor of the 10 s run (the Runner's loop alone), median of the
//    rounds, against the same run without marks, interleaved round by round;
//  - how many marks the robot reached (the marks are on its path: it does reach them).
// The bar (issue 14): 100 000 marks along 200 m load in under 1 s, and the 10 s run's RTF
// is within 20 % of the run without marks. Also a short course of the same density
// (1 000 marks over 2 m): a long course costs per step what a short one does.
//
//   build/bench/crawlsim_marks_bench [--repeat N] [--counts 1000,100000] [--duration S]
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

// The scenario: a plain crawl plus `count` marks over the course.
fs::path writeScenario(const fs::path& dir, long count, double duration) {
  fs::create_directories(dir);
  const fs::path f = dir / fmt::format("marks_{}.lua", count);
  std::ofstream out(f);
  out << fmt::format("scenario{{ name = \"marks_{}\", duration = {}, seed = 1 }}\n", count, duration);
  out << fmt::format("local n, length = {}, {} / 500\n", count, count);
  out << "for i = 1, n do\n"
         "  local left = i % 2 == 0\n"
         "  mark{ x = math.random() * length, y = (left and 0.2 or -0.1) + 0.02 * (math.random() - 0.5),\n"
         "        hand = left and \"left\" or \"right\" }\n"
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

Result runOnce(const fs::path& scenario) {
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
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--repeat" && i + 1 < argc) repeat = std::max(1, std::atoi(argv[++i]));
    else if (a == "--duration" && i + 1 < argc) duration = std::atof(argv[++i]);
    else if (a == "--counts" && i + 1 < argc) counts = parseCounts(argv[++i]);
    else {
      std::fprintf(stderr,
                   "usage: crawlsim_marks_bench [--repeat N] [--counts N1,N2,...] [--duration S]\n"
                   "  N marks over a course N/500 m long and 1 m wide; each N's run interleaved with the\n"
                   "  run without marks, --repeat rounds (default 3), medians reported\n");
      return 2;
    }
  }
  const fs::path dir = fs::temp_directory_path() / fmt::format("crawlsim_marks_bench_{}", ::getpid());
  const fs::path plain = writeScenario(dir, 0, duration);
  std::printf("%8s %9s %9s %9s %8s %8s %9s %8s %5s\n", "marks", "course_m", "load_s", "rss_MB", "RTF", "RTF_0",
              "RTF/RTF_0", "reached", "fell");
  for (long n : counts) {
    const fs::path f = writeScenario(dir, n, duration);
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
  fs::remove_all(dir);
  return 0;
}
