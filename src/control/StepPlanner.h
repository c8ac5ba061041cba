#pragma once
// Gait adaptation before a mark (the paper's future work, issue 12): over the steps before
// each pending mark, the planner lowers the oscillators' amplitude mu so the strides
// shorten and the chosen hand's natural landing comes onto the mark; the discrete
// primitive does the last correction. mu is the only lever: the stride saturates at
// ~0.285 m above mu = 0.3 (measured on the crawl), so a landing is moved forward by choosing a
// later step and shortening the ones before, and it shrinks in proportion with mu
// (0.195 m at 0.2). The change goes through the CPG's parameter (eqs. 1-4 smooth it) and
// the scale returns to 1 once no mark ahead needs a shorter stride (a mark the next landing
// takes is left to the reach). Idle (scale exactly 1) without marks.
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "control/DecisionLayer.h"

namespace crawlsim {

class StepPlanner {
 public:
  explicit StepPlanner(const PlannerParams* p) : p_(p) {}

  void reset() {
    scale_ = 1.0;
    plan_ = Plan{};
    last_td_ = {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
    last_td_valid_ = {};
    last_reach_ = {};
    stride_ = {kBaseStride, kBaseStride};
    onsets_ = {};
    scale_sum_ = {};
    scale_time_ = {};
    want_ = 1.0;
  }

  // Factor on cpg.mu for the next step (exactly 1 while idle).
  double getMuScale() const { return scale_; }
  struct Plan {
    int mark = -1;       // index in the decision layer's marks, -1 idle
    Hand hand = Hand::Left;
    int steps = 0;       // strides of that hand left before the landing that takes the mark
    double target_scale = 1.0;
  };
  const Plan& getPlan() const { return plan_; }

  void update(const DecisionLayer::Context& ctx, DecisionLayer& d, double dt) {
    const auto& s = *ctx.sensors;
    // Measured stride of each hand at the base amplitude (consecutive touchdowns).
    bool onsetNow = false;
    for (int hi = 0; hi < 2; ++hi) {
      // A landing (HandContactEdges: not a scuff). Its contact point is where this step
      // landed (the hand's position at the oscillator's stance onset lay up to ~0.1 m behind).
      if (!(ctx.edges && ctx.edges->landed[hi])) continue;
      onsetNow = true;
      ++onsets_[hi];
      // A landing that carries a reach lies where the arm put it, up to reach_distance off
      // the rhythm's; the next strides start from where the rhythm alone would have put the
      // hand (the decision layer's natural-landing prediction, calibrated). Taken from the
      // reach's contact point, the plans after each reach were off by the reach's correction.
      const Hand h = static_cast<Hand>(hi);
      const bool reach = d.getTask(h).phase != DecisionLayer::TaskPhase::Idle;
      const Eigen::Vector2d p = reach ? Eigen::Vector2d(d.predictNaturalLanding(ctx, h).head<2>() + d.getLandingBias(ctx, h))
                                      : Eigen::Vector2d(s.contact[hi].point.head<2>());
      // The stride at the base amplitude: each settled stride over the mean factor on mu
      // since the last landing (the stride is about proportional to mu: 0.195 m at 0.2,
      // 0.285 m at 0.3). Measured only while the factor stayed 1, the first strides from
      // rest (~0.17 m) were kept for the whole run and every plan asked for twice the steps.
      // Strides are measured between natural landings only.
      if (last_td_valid_[hi] && !reach && !last_reach_[hi] && onsets_[hi] > kSettledOnsets && scale_time_[hi] > 0) {
        const double st = (p - last_td_[hi]).norm() / (scale_sum_[hi] / scale_time_[hi]);
        if (st > 0.1 && st < 0.4) stride_[hi] = st;
      }
      last_td_[hi] = p, last_td_valid_[hi] = true, last_reach_[hi] = reach;
      scale_sum_[hi] = scale_time_[hi] = 0;
    }
    // Re-planned at each arm's stance onset (a step-to-step decision, like footstep
    // planners): predictions made mid-stance a whole stride ahead scattered by +-5 cm and
    // a plan re-solved every step flipped between landings.
    if (p_->enabled) {
      if (onsetNow) want_ = plan(ctx, d);
    } else {
      want_ = 1.0;
    }
    const double want = want_;
    // Smooth: the amplitude changes at most max_rate per second.
    const double maxStep = p_->max_rate * dt;
    scale_ += std::clamp(want - scale_, -maxStep, maxStep);
    if (std::abs(scale_ - 1.0) < 1e-12 && want == 1.0) scale_ = 1.0;
    for (int hi = 0; hi < 2; ++hi) scale_sum_[hi] += scale_ * dt, scale_time_[hi] += dt;
  }

 private:
  static constexpr double kBaseStride = 0.285;  // m at mu = 0.3 (measured on the crawl)
  // m: a mark up to this far behind the torso may still be ahead of a hand.
  static constexpr double kBehindTorso = 0.3;
  // m: a mark farther than this to the side of the torso's axis is beside the path, no
  // hand's to plan for (the hands land ~0.15 m to each side and reach ~0.05 m more).
  static constexpr double kAcrossTorso = 0.4;
  // Stance onsets of a hand before its strides are planned on: the crawl's first two
  // strides (0.17 m, then -0.04 m) are the start from rest, not its stride.
  static constexpr int kSettledOnsets = 3;

  // At an arm's stance onset: marks in order along the heading, each for its hand (named,
  // or the one on its side). Landing n of hand h after its last one lies about n strides
  // beyond it; the earliest n for which strides at a factor in [min_scale, 1] bring it
  // within [-back_reach, forward_reach] of the mark is the one planned, with the factor
  // that lands the hand aim_behind beyond the mark (the reach corrects backward more easily
  // than forward). A mark whose landing is the one the hand now swings to is committed
  // (left to the reach) and the next mark is planned for.
  double plan(const DecisionLayer::Context& ctx, DecisionLayer& d) {
    const auto& s = *ctx.sensors;
    auto& marks = d.marks();
    const Eigen::Vector2d fwd = calcTorsoForward(s);
    order_.clear();
    // Only marks within the horizon (or kBehindTorso behind) can be planned for: the index's
    // disc around the torso, so a long course costs a stance onset what a short one does.
    near_.clear();
    d.findMarksNear(s.torso_position.x(), s.torso_position.y(), std::max(p_->horizon, kBehindTorso), near_);
    for (const int i : near_) {
      const Mark& m = marks[static_cast<std::size_t>(i)];
      if (!m.active || m.reached || m.passed || m.reach_start_s) continue;
      if (d.getTask(Hand::Left).mark == i || d.getTask(Hand::Right).mark == i)
        continue;
      const Eigen::Vector2d rel = Eigen::Vector2d(m.x, m.y) - s.torso_position.head<2>();
      const double ahead = fwd.dot(rel);
      if (ahead < -kBehindTorso || ahead > p_->horizon) continue;
      if (std::abs(fwd.x() * rel.y() - fwd.y() * rel.x()) > kAcrossTorso) continue;
      order_.push_back({ahead, i});
    }
    std::sort(order_.begin(), order_.end());
    const double S = stride();
    plan_ = Plan{};
    for (const auto& [ahead, mi] : order_) {
      Mark& m = marks[mi];
      const Hand h = m.hand ? *m.hand : calcSideOf(s, m.x, m.y);
      const int hi = static_cast<int>(h);
      m.planned_hand = h;
      if (onsets_[hi] < kSettledOnsets) return 1.0;  // the gait's start: strides not yet its own
      const double D = fwd.dot(Eigen::Vector2d(m.x, m.y) - last_td_[hi]);
      const bool swinging = !Cpg::inStance((*ctx.cpg_state)[index(armOf(h))]);
      int n = std::max(1, static_cast<int>(std::ceil((D - p_->forward_reach) / S)));
      if (n * p_->min_scale * S > D + p_->back_reach) {
        // No factor lands n on it, and n - 1 strides fall short: the nearest of the two.
        if (n > 1 && (D - p_->forward_reach) - (n - 1) * S < n * p_->min_scale * S - (D + p_->back_reach)) --n;
      }
      // The landing this hand now swings to is decided: leave this mark to the reach.
      if (n == 1 && swinging) continue;
      plan_.mark = mi, plan_.hand = h, plan_.steps = n;
      // The unchanged stride already lands within the reach of it: the rhythm is left alone
      // (shortening it anyway moved marks laid on natural landings off them).
      if (n * S <= D + p_->back_reach) return plan_.target_scale = 1.0;
      plan_.target_scale = std::clamp((D + p_->aim_behind) / (n * S), p_->min_scale, 1.0);
      return plan_.target_scale;
    }
    return 1.0;
  }

  double stride() const { return 0.5 * (stride_[0] + stride_[1]); }

  const PlannerParams* p_;
  double scale_ = 1.0;
  Plan plan_;
  std::array<Eigen::Vector2d, 2> last_td_{};
  std::array<bool, 2> last_td_valid_{};
  std::array<bool, 2> last_reach_{};  // each hand's last landing carried a reach
  std::array<double, 2> stride_{{kBaseStride, kBaseStride}};
  std::array<int, 2> onsets_{};
  std::array<double, 2> scale_sum_{}, scale_time_{};  // integral of the factor, and time, since each hand's last landing
  double want_ = 1.0;
  std::vector<std::pair<double, int>> order_;  // (distance ahead of the torso, mark), scratch
  std::vector<int> near_;                      // marks near the torso, scratch
};

}  // namespace crawlsim
