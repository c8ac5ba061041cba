#pragma once
// Gait adaptation before a mark (the paper's future work, issue 12): over the steps before
// each pending mark, the planner lowers the oscillators' amplitude mu so the strides
// shorten and the chosen hand's natural landing comes onto the mark; the discrete
// primitive does the last correction. mu is the only lever: the stride saturates at
// ~0.285 m above mu = 0.3 (measured on the crawl), so a landing is moved forward by choosing a
// later step and shortening the ones before, and it shrinks in proportion with mu
// (0.195 m at 0.2). The change goes through the CPG's parameter (eqs. 1-4 smooth it) and
// the scale returns to 1 once the reach has started. Idle (scale exactly 1) without marks.
#include <algorithm>
#include <cmath>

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
    stride_ = {kBaseStride, kBaseStride};
    was_stance_ = {};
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
    for (int hi = 0; hi < 2; ++hi) {
      const bool stance = Cpg::inStance((*ctx.cpg_state)[index(armOf(static_cast<Hand>(hi)))]);
      const bool onset = stance && !was_stance_[hi];
      was_stance_[hi] = stance;
      if (!onset) continue;
      const Eigen::Vector2d p = s.hand_position[hi].head<2>();
      if (last_td_valid_[hi] && scale_ == 1.0 && plan_.mark < 0) {
        const double st = (p - last_td_[hi]).norm();
        if (st > 0.1 && st < 0.4) stride_[hi] = st;
      }
      last_td_[hi] = p, last_td_valid_[hi] = true;
      if (plan_.mark >= 0 && static_cast<int>(plan_.hand) == hi && plan_.steps > 0) plan_.steps--;
    }
    double want = 1.0;
    if (p_->enabled > 0.5) want = plan(ctx, d);
    // Smooth: the amplitude changes at most max_rate per second.
    const double maxStep = p_->max_rate * dt;
    scale_ += std::clamp(want - scale_, -maxStep, maxStep);
    if (std::abs(scale_ - 1.0) < 1e-12 && want == 1.0) scale_ = 1.0;
  }

 private:
  static constexpr double kBaseStride = 0.285;  // m at mu = 0.3 (measured on the crawl)

  double plan(const DecisionLayer::Context& ctx, DecisionLayer& d) {
    const auto& s = *ctx.sensors;
    auto& marks = d.marks();
    // Drop a plan whose mark is taken (the discrete primitive is on it) or gone.
    if (plan_.mark >= 0) {
      const Mark& m = marks[plan_.mark];
      const bool busy = d.getTask(plan_.hand).mark == plan_.mark;
      if (!m.active || m.reached || m.passed || busy || m.reach_start_s) plan_ = Plan{};
    }
    const Eigen::Vector2d fwd = Eigen::Vector2d(s.torso_rotation(0, 0), s.torso_rotation(1, 0)).normalized();
    if (plan_.mark < 0) {
      // The nearest pending mark ahead along the heading, within the horizon.
      double best = INFINITY;
      for (std::size_t i = 0; i < marks.size(); ++i) {
        const Mark& m = marks[i];
        if (!m.active || m.reached || m.passed || m.reach_start_s) continue;
        if (d.getTask(Hand::Left).mark == static_cast<int>(i) || d.getTask(Hand::Right).mark == static_cast<int>(i))
          continue;
        const double ahead = fwd.dot(Eigen::Vector2d(m.x, m.y) - s.torso_position.head<2>());
        if (ahead < 0 || ahead > p_->horizon || ahead >= best) continue;
        best = ahead, plan_.mark = static_cast<int>(i);
      }
      if (plan_.mark < 0) return 1.0;
      const Mark& m = marks[plan_.mark];
      plan_.hand = m.hand ? *m.hand : sideOf(s, fwd, m);
      marks[plan_.mark].planned_hand = plan_.hand;
      // Commit to the step: the first landing of that hand at or beyond the mark minus
      // the arm's forward reach, so the strides before only ever shorten.
      const double dist = along(ctx, d, fwd, m);
      plan_.steps = std::max(0, static_cast<int>(std::ceil((dist - p_->forward_reach) / stride())));
    }
    const Mark& m = marks[plan_.mark];
    const double dist = along(ctx, d, fwd, m);
    if (plan_.steps <= 0) return scale_;  // this landing is the one: hold, the reach corrects
    // Strides of `steps` at scale f put the landing at dist - steps * f * stride: choose f
    // so that this lands the hand on the mark.
    const double f = 1.0 - (plan_.steps * stride() - dist) / (plan_.steps * stride());
    plan_.target_scale = std::clamp(f, p_->min_scale, 1.0);
    return plan_.target_scale;
  }

  double stride() const { return 0.5 * (stride_[0] + stride_[1]); }

  // How far the mark lies beyond the hand's next natural landing, along the heading.
  double along(const DecisionLayer::Context& ctx, const DecisionLayer& d, const Eigen::Vector2d& fwd,
               const Mark& m) const {
    const Eigen::Vector3d land = d.predictNaturalLanding(ctx, plan_.hand);
    return fwd.dot(Eigen::Vector2d(m.x - land.x(), m.y - land.y()));
  }

  // The hand on the mark's side of the torso's axis.
  static Hand sideOf(const RobotSensors& s, const Eigen::Vector2d& fwd, const Mark& m) {
    const Eigen::Vector2d rel(m.x - s.torso_position.x(), m.y - s.torso_position.y());
    return fwd.x() * rel.y() - fwd.y() * rel.x() >= 0 ? Hand::Left : Hand::Right;
  }

  const PlannerParams* p_;
  double scale_ = 1.0;
  Plan plan_;
  std::array<Eigen::Vector2d, 2> last_td_{};
  std::array<bool, 2> last_td_valid_{};
  std::array<double, 2> stride_{{kBaseStride, kBaseStride}};
  std::array<bool, 2> was_stance_{};
};

}  // namespace crawlsim
