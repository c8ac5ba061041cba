#include "physics/CrawlerVisualizer.h"

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <mutex>
#include <vector>

#include "physics/CrawlerSystemImpl.h"

using namespace SimTK;

namespace crawlsim {
namespace {

// The frame being drawn: copied on the simulation thread at each report (the visualizer may
// draw from its own thread).
struct SharedFrame {
  std::mutex mutex;
  VisualFrame frame;
};

const Vec3 kTorsoColour(0.75, 0.78, 0.85), kArmColour(0.95, 0.75, 0.45), kLegColour(0.55, 0.7, 0.95);
const Vec3 kHandColour(0.95, 0.45, 0.1), kSupportColour(0.25, 0.4, 0.85), kTouchColour(0.85, 0.1, 0.1);
const Vec3 kMarkColour(1.0, 0.85, 0.0), kReachedColour(0.1, 0.75, 0.2), kInactiveColour(0.5, 0.5, 0.5);

Vec3 toVec3(const Vec3d& v) { return Vec3(v.x, v.y, v.z); }

// The robot and the marks, all in the ground frame.
class CrawlerDecorations : public DecorationGenerator {
 public:
  CrawlerDecorations(const CrawlerSystem::Impl& sys, SharedFrame& shared) : sys_(sys), shared_(shared) {}

  void generateDecorations(const State& state, Array_<DecorativeGeometry>& geometry) override {
    const RobotModel& m = sys_.model;
    // Torso: pelvis, trunk and head as the ellipsoids its inertia is made of.
    const Transform X_GT = sys_.torso.getBodyTransform(state);
    const TorsoSpec& t = m.torso;
    const std::pair<Vec3d, double> parts[] = {{t.pelvis_com, t.pelvis_radius}, {t.trunk_com, t.trunk_radius},
                                              {t.head_com, t.head_radius}};
    for (const auto& [c, r] : parts) {
      DecorativeSphere e(1.0);  // scaled: DecorativeEllipsoid rendered with a hole here
      e.setScaleFactors(Vec3(r, 1.3 * r, 0.8 * r));
      e.setTransform(X_GT * Transform(toVec3(c))).setColor(kTorsoColour).setResolution(3);
      geometry.push_back(e);
    }
    // Segments: cylinders from the proximal joint along -x of each body frame. A
    // DecorativeCylinder's axis is its y axis; a -90 deg turn about z puts it along x.
    const Rotation R_alongX(-Pi / 2, ZAxis);
    for (int n = 0; n < kNumLimbs; ++n) {
      const bool arm = isArm(limbAt(n));
      const SegmentSpec& prox = arm ? m.upper_arm : m.thigh;
      const SegmentSpec& dist = arm ? m.forearm : m.shank;
      const std::pair<const MobilizedBody*, const SegmentSpec*> segs[] = {{&sys_.proximal[n], &prox},
                                                                          {&sys_.distal[n], &dist}};
      for (const auto& [body, spec] : segs) {
        DecorativeCylinder c(spec->radius, 0.5 * spec->length);
        c.setTransform(body->getBodyTransform(state) * Transform(R_alongX, Vec3(-0.5 * spec->length, 0, 0)));
        c.setColor(arm ? kArmColour : kLegColour).setResolution(3);
        geometry.push_back(c);
      }
    }
    std::lock_guard<std::mutex> lock(shared_.mutex);
    // Contact sites carrying the robot: spheres, red while touching the ground.
    for (int i = 0; i < kNumContactSites; ++i) {
      const auto site = static_cast<ContactSite>(i);
      if (!isSupportSite(site)) continue;
      const SphereSite& s = sys_.sites[i];
      const MobilizedBody& body = sys_.matter.getMobilizedBody(s.body);
      const bool hand = site == ContactSite::LeftHand || site == ContactSite::RightHand;
      DecorativeSphere sphere(s.radius);
      sphere.setTransform(body.getBodyTransform(state) * Transform(s.station)).setResolution(3);
      sphere.setColor(shared_.frame.touching[i] ? kTouchColour : hand ? kHandColour : kSupportColour);
      geometry.push_back(sphere);
    }
    // Marks: thin discs just above the ground (the cylinder's y axis turned to z).
    const Rotation R_alongZ(Pi / 2, XAxis);
    for (const auto& mk : shared_.frame.marks) {
      DecorativeCylinder disc(mk.radius, 0.0015);
      disc.setTransform(Transform(R_alongZ, Vec3(mk.x, mk.y, 0.0015))).setResolution(4);
      disc.setColor(mk.reached ? kReachedColour : mk.active ? kMarkColour : kInactiveColour);
      geometry.push_back(disc);
    }
  }

 private:
  const CrawlerSystem::Impl& sys_;
  SharedFrame& shared_;
};

// Camera at a fixed offset (ground frame) from a point near the ground under the torso,
// looking at it, z up: the robot stays in view whatever its heading does.
class TorsoFollower : public Visualizer::FrameController {
 public:
  TorsoFollower(const MobilizedBody& torso, Vec3 offset) : torso_(torso), offset_(offset) {}
  void generateControls(const Visualizer& viz, const State& state, Array_<DecorativeGeometry>&) override {
    const Vec3 p = torso_.getBodyOriginLocation(state);
    const Vec3 target(p[0] + 0.05, p[1], 0.12);
    const Vec3 eye = target + offset_;
    const Rotation R_GC(UnitVec3(eye - target), ZAxis, Vec3(0, 0, 1), YAxis);
    viz.setCameraTransform(Transform(R_GC, eye));
  }

 private:
  const MobilizedBody& torso_;
  Vec3 offset_;
};

// The viewer process inherits our file descriptors: give it /dev/null for stdout and
// stderr so that it never holds a caller's pipe open (popen, $(...)).
class QuietChildOutput {
 public:
  QuietChildOutput() {
    std::fflush(stdout), std::fflush(stderr), std::cout.flush(), std::cerr.flush();
    const int null = open("/dev/null", O_WRONLY | O_CLOEXEC);
    if (null < 0) return;
    out_ = dup(STDOUT_FILENO), err_ = dup(STDERR_FILENO);
    if (out_ >= 0) dup2(null, STDOUT_FILENO);
    if (err_ >= 0) dup2(null, STDERR_FILENO);
    close(null);
  }
  ~QuietChildOutput() {
    if (out_ >= 0) dup2(out_, STDOUT_FILENO), close(out_);
    if (err_ >= 0) dup2(err_, STDERR_FILENO), close(err_);
  }

 private:
  int out_ = -1, err_ = -1;
};

}  // namespace

struct CrawlerVisualizer::Impl {
  CrawlerSystem::Impl& sys;
  SharedFrame shared;
  std::unique_ptr<Visualizer> viz;

  explicit Impl(CrawlerSystem::Impl& s) : sys(s) {}
  void copy(const VisualFrame& frame) {
    std::lock_guard<std::mutex> lock(shared.mutex);
    shared.frame = frame;
  }
  // The stepper owns the current state.
  const State& state() const { return sys.getState(); }
};

CrawlerVisualizer::CrawlerVisualizer(CrawlerSystem& system, const VisualizerOptions& options)
    : impl_(std::make_unique<Impl>(*system.impl_)) {
  // Debian's library is built without NDEBUG and looks for the debug name by default.
  setenv("SIMBODY_VISUALIZER_NAME", "simbody-visualizer", 0);
  CrawlerSystem::Impl& sys = impl_->sys;
  {
    QuietChildOutput quiet;
    impl_->viz = std::make_unique<Visualizer>(sys.system);
  }
  Visualizer& v = *impl_->viz;
  // No body-frame axes and mobilizer lines: the decorations below draw the robot.
  sys.matter.setShowDefaultGeometry(false);
  v.setShutdownWhenDestructed(true);
  v.setSystemUpDirection(ZAxis);
  v.setGroundHeight(0);
  v.setBackgroundType(Visualizer::GroundAndSky);
  v.setWindowTitle(options.title);
  v.setShowSimTime(options.show_sim_time);
  v.setShowFrameRate(false);
  v.setShowFrameNumber(false);
  v.setMode(options.sampling ? Visualizer::Sampling : Visualizer::PassThrough);
  v.setDesiredFrameRate(options.frame_rate);
  v.setCameraFieldOfView(0.8);
  v.setCameraClippingPlanes(0.02, 50);  // the default near plane cut the torso at this distance
  v.addDecorationGenerator(new CrawlerDecorations(sys, impl_->shared));
  v.addFrameController(new TorsoFollower(sys.torso, Vec3(0.6, 0.85, 0.55)));
}

CrawlerVisualizer::~CrawlerVisualizer() {
  try {
    impl_->viz->shutdown();  // the viewer would otherwise outlive us
  } catch (...) {
  }
}

void CrawlerVisualizer::report(const VisualFrame& frame) {
  impl_->copy(frame);
  impl_->viz->report(impl_->state());
}

void CrawlerVisualizer::drawNow(const VisualFrame& frame) {
  impl_->copy(frame);
  impl_->viz->drawFrameNow(impl_->state());
}

}  // namespace crawlsim
