#pragma once
// Where each hand's contact begins, found once per control step for the layers that read it:
// the decision layer (landing calibration), the step planner (measured strides) and the
// course guide (lateral offsets). Each of them used to keep its own copy of the last contact.
// Header-only.
#include <array>

#include "model/RobotSensors.h"

namespace crawlsim {

// Swing progress past which a hand's first contact is its landing: earlier in swing a touch
// is the lifting hand scuffing the ground (the lift fades in the last fifth).
constexpr double kLandingSwingProgress = 0.8;

struct HandContactEdges {
  std::array<bool, 2> began{};   // the hand's contact began at this step
  std::array<bool, 2> landed{};  // ... in stance or in the last fifth of swing: a landing, not a scuff
  // ... the first landing since the arm's swing began: the step's touchdown. A hand's load
  // passes through zero mid-stance and its contact can break and begin again (a landing,
  // but not a new step): on 100 seeded courses 11 % of the landings were such re-touches.
  std::array<bool, 2> touchdown{};
};

class HandContactDetector {
 public:
  void reset() { was_touching_ = {}, was_stance_ = {}, stepped_ = {{true, true}}, edges_ = {}; }
  // in_stance[h]: hand h's arm oscillator is in stance; swing_progress(h): its progress
  // 0..1 through the swing, asked only when a contact begins in swing (it costs a phase).
  template <class SwingProgress>
  const HandContactEdges& update(const RobotSensors& s, const std::array<bool, 2>& in_stance,
                                 SwingProgress&& swing_progress) {
    for (int hi = 0; hi < 2; ++hi) {
      const bool touching = s.contact[hi].touching;  // LeftHand, RightHand are sites 0, 1
      edges_.began[hi] = touching && !was_touching_[hi];
      edges_.landed[hi] = edges_.began[hi] && (in_stance[hi] || swing_progress(hi) > kLandingSwingProgress);
      was_touching_[hi] = touching;
      if (was_stance_[hi] && !in_stance[hi]) stepped_[hi] = true;  // a swing began: the next landing is a step's
      was_stance_[hi] = in_stance[hi];
      edges_.touchdown[hi] = edges_.landed[hi] && stepped_[hi];
      if (edges_.touchdown[hi]) stepped_[hi] = false;
    }
    return edges_;
  }

 private:
  std::array<bool, 2> was_touching_{}, was_stance_{};
  std::array<bool, 2> stepped_{{true, true}};  // no touchdown since the arm's last swing began (the first counts)
  HandContactEdges edges_;
};

}  // namespace crawlsim
