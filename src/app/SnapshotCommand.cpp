#include "app/SnapshotCommand.h"
#include "app/ScenarioSession.h"

#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

#include "LuaSandbox.h"
#include "ScenarioApi.h"
#include "app/OptionChecks.h"
#include "app/RunCommand.h"
#include "ModelLoader.h"
#include "sim/Simulation.h"
#include "viz/CrawlerView.h"

namespace fs = std::filesystem;

namespace crawlsim {
namespace {

constexpr const char* kXvfbGuard = "CRAWLSIM_SNAPSHOT_XVFB";

bool parseSize(const std::string& s, int& w, int& h) {
  char x = 0, extra = 0;
  return std::sscanf(s.c_str(), "%d%c%d%c", &w, &x, &h, &extra) == 3 && (x == 'x' || x == 'X') && w >= 16 && h >= 16 &&
         w <= 4096 && h <= 4096;
}

std::string findInPath(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::stringstream ss(path ? path : "/usr/bin:/bin");
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    const fs::path p = fs::path(dir.empty() ? "." : dir) / name;
    if (access(p.c_str(), X_OK) == 0) return p.string();
  }
  return {};
}

// Re-runs this very command under xvfb-run, on a screen that holds a width x height
// window; returns only if that cannot be done.
int reexecUnderXvfb(int argc, char** argv, int width, int height) {
  const std::string xvfbRun = findInPath("xvfb-run");
  if (xvfbRun.empty()) {
    std::cerr << "crawlsim: snapshot: no display (DISPLAY is unset) and no xvfb-run to make one; "
                 "install the xvfb and xauth packages (tools/setup.sh does)\n";
    return kExitBadInput;
  }
  std::error_code ec;
  const std::string self = fs::read_symlink("/proc/self/exe", ec).string();
  const std::string screen = fmt::format("-screen 0 {}x{}x24", std::max(width, 1280), std::max(height, 1024));
  std::vector<std::string> args = {xvfbRun, "-a", "-s", screen, ec ? std::string(argv[0]) : self};
  for (int i = 1; i < argc; ++i) args.emplace_back(argv[i]);
  std::vector<char*> cargs;
  for (auto& a : args) cargs.push_back(a.data());
  cargs.push_back(nullptr);
  setenv(kXvfbGuard, "1", 1);
  std::cout.flush(), std::cerr.flush();
  execv(xvfbRun.c_str(), cargs.data());
  std::cerr << "crawlsim: snapshot: cannot run " << xvfbRun << ": " << std::strerror(errno) << "\n";
  return kExitBadInput;
}

int shell(const std::string& cmd) {
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Grabs the viewer window (found by its title) as XWD bytes; empty if it is not there yet.
std::string grabWindow(const std::string& title, const fs::path& tmp) {
  fs::remove(tmp);
  if (shell("xwd -silent -name " + quote(title) + " -out " + quote(tmp.string()) + " 2>/dev/null") != 0) return {};
  return slurp(tmp);
}

// Width and height of an XWD image, from its header (big-endian 32-bit fields: header
// size, version, format, depth, width, height, ...); false if it is too short.
bool xwdSize(const std::string& xwd, int& width, int& height) {
  if (xwd.size() < 24) return false;
  auto field = [&](std::size_t at) {
    const auto* b = reinterpret_cast<const unsigned char*>(xwd.data()) + at;
    return static_cast<int>((b[0] << 24) | (b[1] << 16) | (b[2] << 8) | b[3]);
  };
  width = field(16), height = field(20);
  return true;
}

// Makes the viewer's window width x height at the screen's top-left corner: the viewer
// opens at 800x600 and has no call to change that, so X does it (xdotool); the viewer
// then draws the scene, its time label and View menu at that size.
bool resizeWindow(const std::string& title, int width, int height) {
  return shell(fmt::format("xdotool search --name {} windowsize %@ {} {} windowmove %@ 0 0 >/dev/null 2>&1", quote("^" + title + "$"),
                           width, height)) == 0;
}

void sleepFor(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }

}  // namespace

CLI::App* addSnapshotSubcommand(CLI::App& app, SnapshotRequest& req) {
  auto* cmd = app.add_subcommand("snapshot", "Write the 3D view at given simulated times as PNGs (under Xvfb without a display)");
  cmd->add_option("scenario", req.scenario, "Scenario script (Lua 5.4)")->required()->check(luaScript("scenario"));
  cmd->add_option("--at", req.times, "Simulated times, comma-separated (s)")
      ->required()
      ->delimiter(',')
      ->check(numberIn(0.0, 3600.0, "s"));
  cmd->add_option("--out", req.out_dir, "Output folder")->required();
  cmd->add_option("--size", req.size, "Image size WxH (default 800x600)");
  return cmd;
}

int runSnapshot(const SnapshotRequest& req, int argc, char** argv) {
  int width = 0, height = 0;
  if (!parseSize(req.size, width, height)) {
    std::cerr << "crawlsim: snapshot: --size must be WxH with 16 <= W, H <= 4096, got '" << req.size << "'\n";
    return kExitBadInput;
  }
  if (!fs::exists(req.scenario)) {
    std::cerr << "crawlsim: " << req.scenario << ": no such scenario file\n";
    return kExitBadInput;
  }
  if (!CrawlerView::displayAvailable()) {
    if (std::getenv(kXvfbGuard)) {
      std::cerr << "crawlsim: snapshot: xvfb-run gave no DISPLAY\n";
      return kExitSimFailed;
    }
    return reexecUnderXvfb(argc, argv, width, height);
  }
  for (const char* tool : {"xwd", "convert", "xdotool"})
    if (findInPath(tool).empty()) {
      std::cerr << "crawlsim: snapshot: '" << tool
                << "' not found; install x11-apps, imagemagick and xdotool (tools/setup.sh does)\n";
      return kExitBadInput;
    }

  // The scenario, as `crawlsim run` loads it (outputs aside).
  ScenarioSession session(req.scenario);
  std::string error;
  if (session.open(OpenOptions{}, error) != kExitOk) {
    std::cerr << "crawlsim: " << error << "\n";
    return kExitBadInput;
  }
  std::error_code ec;
  fs::create_directories(req.out_dir, ec);
  if (ec) {
    std::cerr << "crawlsim: cannot create output folder " << req.out_dir << ": " << ec.message() << "\n";
    return kExitBadInput;
  }
  Simulation& sim = session.sim();
  Runner& runner = session.runner();

  CrawlerViewOptions vo;
  vo.title = fmt::format("crawlsim snapshot {}", getpid());
  vo.sampling = false;
  CrawlerView view(sim, vo);
  if (!view.active()) return kExitSimFailed;

  std::vector<double> times = req.times;
  std::sort(times.begin(), times.end());
  const fs::path tmp = fs::path(req.out_dir) / fmt::format(".snapshot_{}.xwd", getpid());
  std::string previous;
  int code = kExitOk;
  try {
    runner.start();
    view.drawNow();
    // The window at the size asked, once the viewer has opened it under its title.
    bool sized = false;
    for (int attempt = 0; attempt < 40 && !sized; ++attempt) {
      sleepFor(0.25);
      sized = resizeWindow(vo.title, width, height);
    }
    if (!sized) {
      std::cerr << "crawlsim: snapshot: the viewer window did not appear (or could not be resized)\n";
      times.clear();
      code = kExitSimFailed;
    }
    for (double t : times) {
      runner.runUntil(t);
      view.drawNow();
      // Wait until the viewer shows the new frame at the size asked: two equal grabs in a
      // row that differ from the previous snapshot (the sim time is drawn, so every frame
      // differs).
      std::string grab;
      bool ok = false;
      int gw = 0, gh = 0;
      sleepFor(previous.empty() ? 1.0 : 0.3);
      for (int attempt = 0; attempt < 40 && !ok; ++attempt) {
        const std::string a = grabWindow(vo.title, tmp);
        if (!a.empty() && a != previous && xwdSize(a, gw, gh) && gw == width && gh == height) {
          sleepFor(0.15);
          grab = grabWindow(vo.title, tmp);
          ok = grab == a;
        }
        if (!ok) {
          sleepFor(0.25);
          if (attempt % 8 == 7) view.drawNow();
        }
      }
      if (!ok) {
        std::cerr << fmt::format("crawlsim: snapshot: the viewer did not show the frame at t = {:.3f} s at {}x{} "
                                 "(last grab {}x{})\n",
                                 t, width, height, gw, gh);
        code = kExitSimFailed;
        break;
      }
      previous = grab;
      const fs::path png = fs::path(req.out_dir) / fmt::format("snapshot_{:.3f}.png", t);
      // The window's pixels as they are: no rescale, no crop.
      if (shell("convert " + quote("xwd:" + tmp.string()) + " " + quote("png:" + png.string())) != 0) {
        std::cerr << "crawlsim: snapshot: convert failed for " << png << "\n";
        code = kExitSimFailed;
        break;
      }
      std::cout << fmt::format("t = {:.3f} s -> {}", sim.getTime(), png.string()) << std::endl;
    }
  } catch (const LuaError& e) {
    std::cerr << "crawlsim: " << e.what() << "\n";
    code = kExitBadInput;
  } catch (const SimulationDiverged& e) {
    std::cerr << "crawlsim: " << e.what() << "\n";
    code = kExitSimFailed;
  }
  fs::remove(tmp, ec);
  return code;
}

}  // namespace crawlsim
