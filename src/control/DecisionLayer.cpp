#include "control/DecisionLayer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace crawlsim {
namespace {
constexpr double kPredictStep = 0.002;   // s, CPG copy integrated to find stance onset
constexpr double kPredictHorizon = 3.0;  // s, longer than any cycle we allow
constexpr double kVelocityTau = 0.5;     // s, low-pass of the torso velocity (half a cycle)
}  // namespace

DecisionLayer::DecisionLayer(const RobotModel& model, const ControllerParams* params)
    : model_(&model), p_(params) {
  arms_[0] = calcArmGeometry(model, Hand::Left);
  arms_[1] = calcArmGeometry(model, Hand::Right);

  canStartReach = [this](const Context& ctx, Hand h) {
    const double s = calcSwingProgress(ctx, h);
    return s >= p_->decision.reach_window_start && s <= p_->decision.reach_window_end;
  };
  chooseHand = [](const Context& ctx, const Mark& m) {
    if (m.hand) return *m.hand;
    const auto& hp = ctx.sensors->hand_position;
    const double dl = std::hypot(hp[0].x() - m.x, hp[0].y() - m.y);
    const double dr = std::hypot(hp[1].x() - m.x, hp[1].y() - m.y);
    return dl <= dr ? Hand::Left : Hand::Right;
  };
  isReachable = [this](const Context& ctx, const Mark& m, Hand h) {
    const ArmIkResult ik = solveReachIk(h, calcMarkInTorso(ctx, m, h));
    const Eigen::Vector3d land = predictNaturalLanding(ctx, h);
    const Eigen::Vector2d bias = getLandingBias(ctx, h);
    if (!ik.reachable) return false;
    return std::hypot(land.x() + bias.x() - m.x, land.y() + bias.y() - m.y) <= p_->decision.reach_distance;
  };
  shouldRelease = [this](const Context& ctx, const Mark&, Hand h, const HandTask& task) {
    if (p_->decision.hold_through_stance > 0.5) return calcSwingProgress(ctx, h) >= 0;
    return task.contact_time >= p_->decision.touch_time;
  };
}

void DecisionLayer::reset() {
  tasks_ = {};
  was_stance_ = {};
  velocity_avg_.setZero();
  for (auto& arm : landing_bias_) arm.fill(Eigen::Vector2d::Zero());
  pending_valid_ = {};
  hand_down_ = {};
  for (auto& r : refused_this_swing_) r.clear();
  calibrated_steps_ = {};
  onset_cache_t_ = {-1, -1};
  events_.clear();
  for (auto& m : marks_) {
    Mark fresh;
    fresh.id = m.id, fresh.x = m.x, fresh.y = m.y, fresh.radius = m.radius, fresh.hand = m.hand;
    m = fresh;
  }
}

int DecisionLayer::addMark(const Mark& m) {
  marks_.push_back(m);
  return static_cast<int>(marks_.size()) - 1;
}

bool DecisionLayer::removeMark(const std::string& id) {
  for (std::size_t i = 0; i < marks_.size(); ++i) {
    if (marks_[i].id != id) continue;
    for (auto& t : tasks_)
      if (t.mark == static_cast<int>(i)) t = HandTask{};
    marks_[i].active = false;
    return true;
  }
  return false;
}

std::vector<ReachEvent> DecisionLayer::takeEvents() {
  std::vector<ReachEvent> out;
  out.swap(events_);
  return out;
}

void DecisionLayer::emit(ReachEvent::Kind k, double t, const Mark& m, Hand h, double err, std::string detail) {
  events_.push_back({k, t, m.id, h, err, std::move(detail)});
}

Eigen::Vector3d DecisionLayer::calcMarkInTorso(const Context& ctx, const Mark& m, Hand h, bool predicted) const {
  const auto& s = *ctx.sensors;
  if (!predicted) {  // hand on the ground now (holding through stance)
    const Eigen::Vector3d world(m.x, m.y, model_->contact.hand_radius - p_->decision.press_depth);
    return s.torso_rotation.transpose() * (world - s.torso_position);
  }
  // Aim at the mark's horizontal position at the height the rhythmic movement alone
  // would bring the hand to at stance onset: the shoulder's height at touchdown is set
  // by the whole gait and is not known in swing, but the natural landing height is
  // consistent with it, so the hand meets the ground when it naturally would.
  const Eigen::Vector3d land = predictNaturalLanding(ctx, h);
  const Eigen::Vector2d bias = getLandingBias(ctx, h);
  const double z = p_->decision.aim_at_ground > 0.5 ? model_->contact.hand_radius - p_->decision.press_depth : land.z();
  const Eigen::Vector3d world(m.x - bias.x(), m.y - bias.y(), z);
  return s.torso_rotation.transpose() * (world - predictTorsoPosition(ctx, h));
}

int DecisionLayer::progressBin(double progress) {
  return std::clamp(static_cast<int>(progress * kBins), 0, kBins - 1);
}

Eigen::Vector2d DecisionLayer::getLandingBias(const Context& ctx, Hand h) const {
  if (p_->decision.landing_calibration < 0.5) return Eigen::Vector2d::Zero();
  const double progress = calcSwingProgress(ctx, h);
  return landing_bias_[static_cast<int>(h)][progressBin(std::max(progress, 0.0))];
}

ArmIkResult DecisionLayer::solveReachIk(Hand h, const Eigen::Vector3d& target) const {
  const ArmGeometry& a = arm(h);
  ArmIkResult ik = solveArmIk(a, target);
  if (ik.reachable || !target.allFinite()) return ik;
  // Slightly out of reach: aim along the same direction at the longest arm the elbow's
  // range allows. The hand then lands a little later, when the shoulder has come down.
  const double eMin = std::max(a.elbow_min, 1e-3);
  const double dReach = std::sqrt(a.upper * a.upper + a.lower * a.lower + 2 * a.upper * a.lower * std::cos(eMin)) - 1e-6;
  const Eigen::Vector3d rel = target - a.shoulder;
  const double d = rel.norm();
  if (d > dReach && d - dReach <= p_->decision.reach_slack) {
    ArmIkResult pulled = solveArmIk(a, a.shoulder + rel * (dReach / d));
    if (pulled.reachable) return pulled;
  }
  return ik;
}

const Cpg::StanceOnset& DecisionLayer::stanceOnset(const Context& ctx, Hand h) const {
  const int i = static_cast<int>(h);
  if (onset_cache_t_[i] != ctx.t) {
    onset_cache_[i] = ctx.cpg->predictStanceOnset(*ctx.cpg_state, armOf(h), kPredictStep, kPredictHorizon);
    onset_cache_t_[i] = ctx.t;
  }
  return onset_cache_[i];
}

DecisionLayer::ReachSupport DecisionLayer::calcReachSupport(const Context& ctx, const Mark& m, Hand h) const {
  const auto& s = *ctx.sensors;
  const Hand other = h == Hand::Left ? Hand::Right : Hand::Left;
  const Cpg::StanceOnset next =
      ctx.cpg->predictStanceOnset(*ctx.cpg_state, armOf(other), kPredictStep, kPredictHorizon);
  ReachSupport r;
  r.horizon = next.found ? next.time : stanceOnset(ctx, h).time;
  const Eigen::Vector2d v = velocity_avg_.head<2>();
  r.com = s.com_position.head<2>() + v * r.horizon;
  // The knees move on with the body on average (each steps about once in that time).
  const Point2 lk = s.contact[index(ContactSite::LeftKnee)].point.head<2>() + v * r.horizon;
  const Point2 rk = s.contact[index(ContactSite::RightKnee)].point.head<2>() + v * r.horizon;
  r.polygon = calcConvexHull({Point2(m.x, m.y), lk, rk});
  r.margin = calcSupportMargin(r.polygon, r.com);
  return r;
}

Eigen::Vector3d DecisionLayer::predictTorsoPosition(const Context& ctx, Hand h) const {
  const auto& onset = stanceOnset(ctx, h);
  return ctx.sensors->torso_position + velocity_avg_ * (onset.found ? onset.time : 0.0);
}

double DecisionLayer::calcSwingProgress(const Context& ctx, Hand h) const {
  const double phase = ctx.cpg->calcPhase(*ctx.cpg_state, armOf(h));
  return phase < 0.5 ? -1.0 : (phase - 0.5) / 0.5;
}

double DecisionLayer::predictRhythmicFlexAtStanceOnset(const Context& ctx, Hand h) const {
  const Limb limb = armOf(h);
  const auto& onset = stanceOnset(ctx, h);
  const double x = onset.found ? onset.x : -ctx.cpg->params().mu;
  return model_->joint(limb, LimbJoint::Flex).posture - p_->gait.arm_scale * x;
}

Eigen::Vector3d DecisionLayer::predictNaturalLanding(const Context& ctx, Hand h) const {
  const Limb limb = armOf(h);
  const auto& s = *ctx.sensors;
  const auto& onset = stanceOnset(ctx, h);
  ArmAngles q{model_->joint(limb, LimbJoint::Flex).posture -
                  p_->gait.arm_scale * (onset.found ? onset.x : -ctx.cpg->params().mu),
              model_->joint(limb, LimbJoint::Abd).posture, model_->joint(limb, LimbJoint::Distal).posture};
  return s.torso_rotation * calcArmForwardKinematics(arm(h), q) + predictTorsoPosition(ctx, h);
}

void DecisionLayer::startReach(const Context& ctx, Hand h, int mi, const std::string& detail) {
  auto& task = tasks_[static_cast<int>(h)];
  Mark& m = marks_[mi];
  task = HandTask{};
  task.mark = mi;
  task.phase = TaskPhase::Swing;
  task.next_update = ctx.t;
  m.attempts++;
  if (!m.reach_start_s) m.reach_start_s = ctx.t;
  m.used_hand = h;
  emit(ReachEvent::Kind::ReachStart, ctx.t, m, h, 0, detail);
  updateGoal(ctx, h, false);
}

void DecisionLayer::updateGoal(const Context& ctx, Hand h, bool holding) {
  auto& task = tasks_[static_cast<int>(h)];
  const Mark& m = marks_[task.mark];
  const ArmIkResult ik = solveReachIk(h, calcMarkInTorso(ctx, m, h, !holding));
  if (!ik.reachable) return;  // keep the last goal: the shoulder moves on, it may come back
  const Limb limb = armOf(h);
  // Flexion: the discrete part only adds what the rhythmic part lacks at stance onset
  // (paper section IV, Fig. 6). When holding through stance, what it lacks now.
  const double flexRhythmic = holding
      ? model_->joint(limb, LimbJoint::Flex).posture - p_->gait.arm_scale * (*ctx.cpg_state)[index(limb)].x
      : predictRhythmicFlexAtStanceOnset(ctx, h);
  task.goal.active = true;
  task.goal.flex = ik.angles.flex - flexRhythmic;
  task.goal.abd = ik.angles.abd - model_->joint(limb, LimbJoint::Abd).posture;
  task.goal.elbow = ik.angles.elbow - model_->joint(limb, LimbJoint::Distal).posture;
}

void DecisionLayer::release(const Context& ctx, Hand h, const char* why) {
  auto& task = tasks_[static_cast<int>(h)];
  if (task.mark >= 0) emit(ReachEvent::Kind::Released, ctx.t, marks_[task.mark], h, 0, why);
  task = HandTask{};
}

void DecisionLayer::update(const Context& ctx, double dt) {
  const auto& s = *ctx.sensors;
  Eigen::Vector3d v = s.torso_velocity;
  v.z() = 0;
  velocity_avg_ += (v - velocity_avg_) * std::min(1.0, dt / kVelocityTau);
  for (int hi = 0; hi < 2; ++hi) {
    const Hand h = static_cast<Hand>(hi);
    auto& task = tasks_[hi];
    const auto& contact = s.contact[hi];  // LeftHand, RightHand are sites 0, 1
    const bool stance = Cpg::inStance((*ctx.cpg_state)[index(armOf(h))]);
    const bool swingStarted = was_stance_[hi] && !stance;
    was_stance_[hi] = stance;
    if (stance) refused_this_swing_[hi].clear();  // judged again next swing
    const bool touchdownNow = contact.touching && !hand_down_[hi];
    hand_down_[hi] = contact.touching;

    // Landing calibration from natural steps only (no reach active for this hand): the
    // first prediction made in each tenth of the swing, against where the hand landed.
    if (task.phase == TaskPhase::Idle) {
      const double progress = calcSwingProgress(ctx, h);
      if (progress >= 0) {
        const int bin = progressBin(progress);
        if (!pending_valid_[hi][bin]) {
          const Eigen::Vector3d land = predictNaturalLanding(ctx, h);
          pending_prediction_[hi][bin] = Eigen::Vector2d(land.x(), land.y());
          pending_valid_[hi][bin] = true;
        }
      }
      if (touchdownNow && (stance || progress > 0.8)) {
        const Eigen::Vector2d point(contact.point.x(), contact.point.y());
        for (int bin = 0; bin < kBins; ++bin) {
          if (!pending_valid_[hi][bin]) continue;
          const Eigen::Vector2d err = point - pending_prediction_[hi][bin];
          if (err.norm() > 0.15) continue;  // a stumble is not a calibration
          const double g = calibrated_steps_[hi][bin] == 0 ? 1.0 : p_->decision.calibration_gain;
          landing_bias_[hi][bin] += g * (err - landing_bias_[hi][bin]);
          calibrated_steps_[hi][bin]++;
        }
        pending_valid_[hi] = {};
      }
    } else {
      pending_valid_[hi] = {};
    }

    if (task.phase == TaskPhase::Idle) {
      if (!canStartReach(ctx, h)) continue;
      int best = -1;
      double bestD = INFINITY;
      for (std::size_t i = 0; i < marks_.size(); ++i) {
        const Mark& m = marks_[i];
        if (!m.active || m.reached) continue;
        if (tasks_[1 - hi].mark == static_cast<int>(i)) continue;
        const auto& refused = refused_this_swing_[hi];
        if (std::find(refused.begin(), refused.end(), static_cast<int>(i)) != refused.end()) continue;
        if (chooseHand(ctx, m) != h) continue;
        if (!isReachable(ctx, m, h)) continue;
        const double d = std::hypot(s.hand_position[hi].x() - m.x, s.hand_position[hi].y() - m.y);
        if (d < bestD) bestD = d, best = static_cast<int>(i);
      }
      if (best < 0) continue;
      std::string detail;
      if (p_->decision.safety_check > 0.5) {
        const ReachSupport support = calcReachSupport(ctx, marks_[best], h);
        char text[96];
        std::snprintf(text, sizeof text, "support margin %.3f m", support.margin);
        detail = text;
        if (support.margin < p_->decision.safety_margin) {
          refused_this_swing_[hi].push_back(best);  // the next closest mark may be safe
          std::snprintf(text, sizeof text, " < %.3f m", p_->decision.safety_margin);
          marks_[best].unsafe_skips++;
          emit(ReachEvent::Kind::SkippedUnsafe, ctx.t, marks_[best], h, 0, detail + text);
          continue;
        }
      }
      startReach(ctx, h, best, detail);
      continue;
    }

    Mark& m = marks_[task.mark];
    const double err = std::hypot(contact.point.x() - m.x, contact.point.y() - m.y);
    switch (task.phase) {
      case TaskPhase::Swing:
        if (contact.touching && (stance || calcSwingProgress(ctx, h) > 0.5)) {
          task.touched = true;
          if (!m.touchdown_s) {
            m.touchdown_s = ctx.t;
            m.error_m = err;
          }
          emit(ReachEvent::Kind::Touchdown, ctx.t, m, h, err);
          task.phase = TaskPhase::Contact;
          if (p_->decision.freeze_on_touchdown > 0.5 && p_->decision.hold_through_stance < 0.5) {
            // The hand is down: keep the posture that put it there. The primitive's
            // unfinished correction would otherwise drag the planted hand.
            const auto& u = ctx.discrete_u[hi];
            task.goal.flex = u[0], task.goal.abd = u[1], task.goal.elbow = u[2];
          }
          task.contact_time = 0;
          break;
        }
        if (stance && ctx.t >= task.next_update + 0.3) {  // landed nowhere near: give up
          release(ctx, h, "no touchdown");
          break;
        }
        if (ctx.t >= task.next_update) {
          updateGoal(ctx, h, false);
          task.next_update = ctx.t + p_->decision.update_dt;
        }
        break;
      case TaskPhase::Contact:
      case TaskPhase::Holding: {
        const bool onMark = contact.touching && err <= m.radius;
        task.contact_time = onMark ? task.contact_time + dt : 0.0;  // continuous contact
        if (!m.reached && task.contact_time >= p_->decision.touch_time) {
          m.reached = true;
          m.active = false;  // never reached twice
          m.reached_s = ctx.t;
          emit(ReachEvent::Kind::Reached, ctx.t, m, h, err);
          if (p_->decision.hold_through_stance > 0.5) task.phase = TaskPhase::Holding;
        }
        if (task.phase == TaskPhase::Holding && ctx.t >= task.next_update) {
          updateGoal(ctx, h, true);
          task.next_update = ctx.t + p_->decision.update_dt;
        }
        if ((m.reached || release_before_reached) && shouldRelease(ctx, m, h, task)) {
          release(ctx, h, m.reached ? "reached" : "released by rule");
        } else if (swingStarted) {
          release(ctx, h, m.reached ? "end of stance" : "swing began before the touch time");
        }
        break;
      }
      default:
        break;
    }
  }
}

}  // namespace crawlsim
