#include "viz/CrawlerView.h"

#include <cstdlib>
#include <iostream>

#include "physics/CrawlerVisualizer.h"
#include "sim/Simulation.h"

namespace crawlsim {

struct CrawlerView::Impl {
  Simulation& sim;
  CrawlerViewOptions options;
  std::unique_ptr<CrawlerVisualizer> viz;
  double next_frame = -1e300;

  Impl(Simulation& s, const CrawlerViewOptions& o) : sim(s), options(o) {}
  // The marks and contacts of the run now.
  VisualFrame calcFrame() const {
    VisualFrame f;
    for (const auto& m : sim.controller().decision().marks()) f.marks.push_back({m.x, m.y, m.radius, m.reached, m.active});
    const auto& contact = sim.getSensors().contact;
    for (int i = 0; i < kNumContactSites; ++i) f.touching[i] = contact[i].touching;
    return f;
  }
};

bool CrawlerView::displayAvailable() {
  const char* d = std::getenv("DISPLAY");
  return d != nullptr && *d != '\0';
}

CrawlerView::CrawlerView(Simulation& sim, const CrawlerViewOptions& options) : impl_(std::make_unique<Impl>(sim, options)) {
  if (!displayAvailable()) {
    std::cerr << "crawlsim: no display; running headless" << std::endl;
    return;
  }
  try {
    impl_->viz = std::make_unique<CrawlerVisualizer>(
        sim.physics(), VisualizerOptions{options.title, options.sampling, options.frame_rate, options.show_sim_time});
  } catch (const std::exception& e) {
    impl_->viz.reset();
    std::cerr << "crawlsim: cannot start the 3D view (" << e.what() << "); running headless" << std::endl;
  }
}

CrawlerView::~CrawlerView() = default;

bool CrawlerView::active() const { return impl_->viz != nullptr; }

void CrawlerView::reportAt(double clock) {
  if (!impl_->viz) return;
  const double period = 1.0 / impl_->options.frame_rate;
  if (clock + period < impl_->next_frame) impl_->next_frame = clock;  // the clock went back
  if (clock < impl_->next_frame) return;
  impl_->next_frame = std::max(impl_->next_frame + period, clock);
  report();
}

void CrawlerView::report() {
  if (impl_->viz) impl_->viz->report(impl_->calcFrame());
}

void CrawlerView::drawNow() {
  if (impl_->viz) impl_->viz->drawNow(impl_->calcFrame());
}

}  // namespace crawlsim
