#pragma once
// Holds the crawl's heading (issue 12): a reach turns the robot, and nothing in eqs. 1-4
// turns it back. The mechanism is the legs': a left/right asymmetry of their stride (the hip
// flexion amplitude of one side raised and the other's lowered by heading.flex_stride x
// `steer`) and a sway of the hips' abduction through stance (heading.hip_sway x `steer`).
// The CPG and the arms are untouched, so the hand-placement predictions stay the rhythm's.
// Header-only (no build-file change).
#include <algorithm>
#include <cmath>
#include <optional>

#include "control/Parameters.h"

namespace crawlsim {

class HeadingControl {
 public:
  explicit HeadingControl(const HeadingParams* p) : p_(p) {}

  // Back to the start: the first yaw given to update() is the heading 0 that
  // heading.target is relative to (with heading.keep_prior, until the hold engages).
  void reset();
  // Advances by dt with the torso's current yaw (rad). engaged = false keeps steer at 0
  // exactly (the measured heading is still filtered). course_yaw: a world yaw to steer to
  // instead of heading.target (the course guide's), at heading.follow_gain. cycle_limb_in_stance:
  // the limb whose stance onsets start the gait cycles is in stance (heading.keep_prior).
  void update(double yaw, double dt, bool engaged, std::optional<double> course_yaw = std::nullopt,
              bool cycle_limb_in_stance = false);

  // Fraction added to the right hip's flexion amplitude and taken off the left's
  // (> 0 turns left). Exactly 0 while not engaged.
  double getSteer() const { return steer_; }
  // Heading relative to the start (rad, unwrapped, low-passed over half a cycle).
  double getFilteredHeading() const { return yaw_filt_; }
  double getHeading() const { return yaw_rel_; }
  // The heading heading.target is relative to (rad, from the start's): 0, or with
  // heading.keep_prior the mean over the last whole gait cycle before the hold engaged.
  double getReference() const { return reference_; }

 private:
  const HeadingParams* p_;
  double yaw0_ = 0, yaw_rel_ = 0, yaw_filt_ = 0, steer_ = 0;
  bool started_ = false;
  // heading.keep_prior: the heading integrated over the cycle under way, its time, the mean
  // over the last whole one; the reference, frozen at the step the hold engages.
  double cycle_sum_ = 0, cycle_time_ = 0, last_cycle_mean_ = 0, reference_ = 0;
  bool cycle_seen_ = false, whole_cycle_ = false, was_engaged_ = false, limb_was_in_stance_ = false;
};

inline void HeadingControl::reset() {
  yaw0_ = yaw_rel_ = yaw_filt_ = steer_ = 0;
  cycle_sum_ = cycle_time_ = last_cycle_mean_ = reference_ = 0;
  started_ = cycle_seen_ = whole_cycle_ = was_engaged_ = limb_was_in_stance_ = false;
}

inline void HeadingControl::update(double yaw, double dt, bool engaged, std::optional<double> course_yaw,
                                   bool cycle_limb_in_stance) {
  if (!started_) yaw0_ = yaw, started_ = true;
  // Unwrap against the last reading: a heading can turn past +-180 deg.
  double rel = yaw - yaw0_;
  rel += 2 * M_PI * std::round((yaw_rel_ - rel) / (2 * M_PI));
  yaw_rel_ = rel;
  // The trot wobbles the torso's yaw within each cycle; a first-order filter over
  // heading.filter_time keeps the steer from chasing the wobble.
  yaw_filt_ += (yaw_rel_ - yaw_filt_) * std::min(1.0, dt / std::max(p_->filter_time, 1e-6));
  // The wobble is periodic in the gait cycle: its mean over a whole cycle is the heading
  // the crawl goes on (the filter's value swings ~1.5 deg with the wobble's phase).
  const bool cycleBegins = cycle_limb_in_stance && !limb_was_in_stance_;
  limb_was_in_stance_ = cycle_limb_in_stance;
  if (cycleBegins) {
    if (cycle_seen_ && cycle_time_ > 0) last_cycle_mean_ = cycle_sum_ / cycle_time_, whole_cycle_ = true;
    cycle_seen_ = true, cycle_sum_ = cycle_time_ = 0;
  }
  if (cycle_seen_) cycle_sum_ += yaw_rel_ * dt, cycle_time_ += dt;
  if (engaged && !was_engaged_ && p_->keep_prior && whole_cycle_) reference_ = last_cycle_mean_;
  was_engaged_ = was_engaged_ || engaged;
  if (!engaged) {
    steer_ = 0;
    return;
  }
  const double target = course_yaw ? *course_yaw - yaw0_ : reference_ + p_->target * M_PI / 180.0;
  double err = target - yaw_filt_;
  err -= 2 * M_PI * std::round(err / (2 * M_PI));
  const double gain = course_yaw ? p_->follow_gain : p_->gain;  // the course guide's loop has its own
  const double want = std::clamp(gain * err, -p_->max_steer, p_->max_steer);
  // Rate-limited: the stride asymmetry changes smoothly (no step in the joint targets).
  const double maxStep = p_->max_steer_rate * dt;
  steer_ += std::clamp(want - steer_, -maxStep, maxStep);
}

}  // namespace crawlsim
