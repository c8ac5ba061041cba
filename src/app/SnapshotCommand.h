#pragma once
// `crawlsim snapshot SCENARIO.lua --at 2,4,6 --out DIR [--size 800x600]`: runs the scenario
// and writes the 3D view at each time as DIR/snapshot_<t>.png. With no X display it re-runs
// itself under `xvfb-run` (package xvfb); the viewer's window is set to --size with xdotool,
// frames are grabbed with xwd and converted with ImageMagick's convert (no rescale).
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace crawlsim {

struct SnapshotRequest {
  std::string scenario;
  std::vector<double> times;  // s, simulated
  std::string out_dir;
  std::string size = "800x600";
};

// Adds the subcommand to `app`, filling `request` when parsed.
CLI::App* addSnapshotSubcommand(CLI::App& app, SnapshotRequest& request);

// `argv` is main()'s, to re-run the same command under xvfb-run.
int runSnapshot(const SnapshotRequest& request, int argc, char** argv);

}  // namespace crawlsim
