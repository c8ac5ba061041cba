#pragma once
// Simbody's visualizer of a CrawlerSystem behind a Simbody-free interface: the robot
// (segments as cylinders, contact sites as spheres, red while touching, the torso as three
// ellipsoids), the marks of the frame as discs on the ground (reached ones green) and a
// camera that follows the torso. It belongs to the physics layer because it draws the
// Simbody system itself; the 3D view (viz/CrawlerView) feeds it what the run knows.
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "model/ContactSite.h"
#include "physics/CrawlerSystem.h"

namespace crawlsim {

struct VisualMark {
  double x = 0, y = 0, radius = 0;
  bool reached = false, active = true;
};

// What a frame shows besides the robot's pose.
struct VisualFrame {
  std::vector<VisualMark> marks;
  std::array<bool, kNumContactSites> touching{};
};

struct VisualizerOptions {
  std::string title = "crawlsim";
  bool sampling = true;     // drop frames beyond frame_rate (else every report is drawn)
  double frame_rate = 30;   // frames per second sent to the viewer
  bool show_sim_time = true;
};

class CrawlerVisualizer {
 public:
  // Starts the viewer process (needs an X display). Throws std::exception if it cannot.
  CrawlerVisualizer(CrawlerSystem& system, const VisualizerOptions& options);
  ~CrawlerVisualizer();  // shuts the viewer process down
  CrawlerVisualizer(const CrawlerVisualizer&) = delete;
  CrawlerVisualizer& operator=(const CrawlerVisualizer&) = delete;

  void report(const VisualFrame& frame);   // subject to Sampling mode's dropping
  void drawNow(const VisualFrame& frame);  // at once, whatever the mode

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace crawlsim
