#pragma once
// The 3D view of a running Simulation: Simbody's visualizer showing the robot (segments as
// cylinders, contact sites as spheres, the torso as three ellipsoids), the marks as thin
// discs on the ground (reached ones green) and a camera that follows the torso.
// Simbody stays behind the pimpl. With no X display (DISPLAY unset or empty) it prints one
// line, "crawlsim: no display; running headless", and does nothing: the visualizer would
// abort the process (Simbody 3.7's Visualizer throws from its listener thread). The viewer process is shut down in the destructor.
#include <memory>
#include <string>

namespace crawlsim {

class Simulation;

struct CrawlerViewOptions {
  std::string title = "crawlsim";
  // Sampling: the simulation runs at full speed and frames beyond the frame rate are
  // dropped (crawlsim run). Otherwise every report() is drawn (REPL, snapshots).
  bool sampling = true;
  double frame_rate = 30;  // frames per second sent to the viewer
  bool show_sim_time = true;
};

class CrawlerView {
 public:
  explicit CrawlerView(Simulation& sim, const CrawlerViewOptions& options = {});
  ~CrawlerView();
  CrawlerView(const CrawlerView&) = delete;
  CrawlerView& operator=(const CrawlerView&) = delete;

  // True when a display was found and the viewer started.
  bool active() const;
  // Whether an X display is named in the environment.
  static bool displayAvailable();

  // Reports a frame when `clock` (simulated or wall seconds, the caller's choice) has
  // passed the next frame time, 1 / frame_rate after the previous one; a clock that goes
  // back (sim.reset()) restarts the schedule. No-op when headless.
  void reportAt(double clock);
  // Reports the current state now (subject to Sampling mode's dropping).
  void report();
  // Draws the current state at once, whatever the mode (snapshots).
  void drawNow();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace crawlsim
