#pragma once
// The crab step (issue 12): a sideways actuator for the course guide. The heading hold
// moves the torso across only by turning it, ~7 deg/s at full steer, too slow to shift the
// hands a few cm within a step; and a shoulder cannot adduct past 0 deg, so a mark more
// than ~4.3 cm inward of a hand's natural landing is out of its arm's reach (57 of 800 seeded
// marks lay more than 6 cm inward, 2 were reached). The crab sweeps every limb's abduction
// through its stance the same way across the body: the planted hands and knees push the
// torso sideways, and each swinging hand lands shifted the same way. Held heading, plain
// crawl from 4 s to 14 s: a crab of +0.1 / -0.1 rad moved the torso 0.30 / 0.31 m to that
// side at the same forward speed (legs' share 0.3; Course.TheCrabStepMovesTheTorsoSidewaysAtTheCrawlsSpeed).
// Without the heading held, 0.05 rad for 10 s turned the crawl -10.8 deg with the legs'
// share 1 and +9.0 deg with the arms alone: the share balances the two. The
// controller runs it on the course guide's distance from the start of a run, and the
// decision layer predicts landings and sets abduction goals with the sweep in them.
// Header-only, a free-standing layer like HeadingControl; exactly 0 while not engaged.
#include <algorithm>
#include <cmath>
#include <optional>

#include "control/Parameters.h"
#include "model/Limb.h"

namespace crawlsim {

// rad added to a limb's abduction target for a crab `crab` (> 0 moves the torso to its
// left) at its oscillator's x: the stance (x rising) abducts the right limbs and adducts the
// left ones, so the planted ones push the torso left.
inline double calcCrabSway(Limb limb, double crab, double legShare, double x) {
  const double c = isArm(limb) ? crab : crab * legShare;
  return (isLeft(limb) ? -c : c) * x;
}

class CrabControl {
 public:
  explicit CrabControl(const HeadingParams* p) : p_(p) {}
  void reset() { crab_ = 0; }
  // Advances by dt toward the crab that closes `across` (m, > 0: the torso must move to
  // its left; none: no course to follow). engaged = false, or none, or heading.crab_gain 0,
  // brings it back to 0 at the same rate (exactly 0 once there). heading.crab, when not 0,
  // is held instead, engaged or not (a sideways step asked for by hand).
  void update(std::optional<double> across, double dt, bool engaged) {
    double want = 0;
    if (p_->crab != 0)
      want = p_->crab;
    else if (engaged && across && p_->crab_gain > 0)
      want = p_->crab_gain * *across;
    want = std::clamp(want, -p_->crab_max, p_->crab_max);
    const double maxStep = p_->crab_rate * dt;
    crab_ += std::clamp(want - crab_, -maxStep, maxStep);
    if (want == 0 && std::abs(crab_) < 1e-12) crab_ = 0;
  }
  double getCrab() const { return crab_; }

 private:
  const HeadingParams* p_;
  double crab_ = 0;
};

}  // namespace crawlsim
