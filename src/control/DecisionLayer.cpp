#include "control/DecisionLayer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "control/CrabStep.h"

namespace crawlsim {
namespace {
constexpr double kPredictStep = 0.002;   // s, CPG copy's step when the context has none
constexpr double kPredictHorizon = 3.0;  // s, longer than any cycle we allow
// rad: a natural step whose crab step sweep changed by more than this between a prediction
// and the landing does not calibrate that prediction. Seeded courses (tests/diag, seeds 1-100
// / 101-200): calibrated from every step 740 / 731 of 800; with this 754 / 742. (In a form
// that froze the course guide's offsets while crabbing, every step calibrating cost the
// second stones most, missed by 8-12 cm along the heading.)
constexpr double kCrabCalibrationTol = 0.02;
constexpr double kVelocityTau = 0.5;     // s, low-pass of the torso velocity (half a cycle)
// m a mark must lie behind both hands to count as passed: more than the ~0.1 m a hand
// in swing can still reach back (the crawl's stride is 0.285 m, measured).
constexpr double kPassedBehind = 0.10;
// Projected Gauss-Newton steps of the closest-posture IK: with a joint on its stop the
// free two converge within a few; 30 leave < 1e-6 m of change on the course marks.
constexpr int kNearestIkIterations = 30;
// Swing progress past which a reaching hand's contact is its touchdown on the mark: a reach
// aims the hand down in the second half of the swing, so it may land early.
constexpr double kReachTouchdownProgress = 0.5;
// m between a natural landing and its prediction beyond which the step was a stumble,
// not a sample of the prediction's bias (the bias itself stays within ~3 cm).
constexpr double kStumbleError = 0.15;
// s into stance after the last goal update before a reach that has not touched down is
// given up: longer than the primitive needs to bring the hand down (~4.7 / gamma = 0.19 s).
constexpr double kNoTouchdownGrace = 0.3;
// Heading within 60 deg of +x (cos 60 = 0.5): the passed test may bound marks by x.
constexpr double kMostlyAlongX = 0.5;
// m: rounding allowance of the reach bound before the closest-posture IK (the distances
// are ~0.3 m, computed to ~1e-16 m).
constexpr double kReachBoundSlack = 1e-9;
// m: rounding allowance of the bound on where a scan's candidates can lie (findCandidates).
constexpr double kBoundSlack = 1e-6;
constexpr double kAnchorRateTau = 0.02;  // s, low-pass of the anchored goal's rate (a few IK updates)
}  // namespace

DecisionLayer::DecisionLayer(const RobotModel& model, const ControllerParams* params)
    : model_(&model), p_(params) {
  arms_[0] = calcArmGeometry(model, Hand::Left);
  arms_[1] = calcArmGeometry(model, Hand::Right);
  max_reach_ = {calcArmMaxReach(arms_[0]), calcArmMaxReach(arms_[1])};

  rules_.canStartReach = [](const Context& ctx, Hand h) {
    const DecisionLayer& d = *ctx.layer;
    const double s = d.calcSwingProgress(ctx, h);
    return s >= d.p_->decision.reach_window_start && s <= d.p_->decision.reach_window_end;
  };
  rules_.chooseHand = [](const Context& ctx, const Mark& m) {
    if (m.hand) return *m.hand;
    if (m.planned_hand) return *m.planned_hand;  // the step planner shortened the strides for it
    const auto& hp = ctx.sensors->hand_position;
    const double dl = std::hypot(hp[0].x() - m.x, hp[0].y() - m.y);
    const double dr = std::hypot(hp[1].x() - m.x, hp[1].y() - m.y);
    return dl <= dr ? Hand::Left : Hand::Right;
  };
  rules_.isReachable = [](const Context& ctx, const Mark& m, Hand h) {
    const DecisionLayer& d = *ctx.layer;
    // Both must hold. The distance is the cheap test, so the IK is solved only for a mark
    // within reach_distance of the landing (issue 14: a scan judges every mark within the
    // judge radius, ~25x the area): the same answer as IK first, neither has side effects.
    const Eigen::Vector3d land = d.predictNaturalLanding(ctx, h);
    const Eigen::Vector2d bias = d.getLandingBias(ctx, h);
    if (!(std::hypot(land.x() + bias.x() - m.x, land.y() + bias.y() - m.y) <= d.p_->decision.reach_distance))
      return false;
    if (d.isPlannedForLaterLanding(ctx, m, h)) return false;
    return d.solveReachIk(h, d.calcMarkInTorso(ctx, m, h)).reachable;
  };
  rules_.shouldRelease = [](const Context& ctx, const Mark&, Hand h, const HandTask& task) {
    const DecisionLayer& d = *ctx.layer;
    // A planted hand is let go when its swing begins: releasing the goal in stance would
    // pull the arm back to the rhythmic path while the hand is on the ground (it slid).
    if (d.p_->decision.hold_through_stance || d.p_->decision.anchor_stance)
      return d.calcSwingProgress(ctx, h) >= 0;
    return task.contact_time >= d.p_->decision.touch_time;
  };
}

void DecisionLayer::reset() {
  tasks_ = {};
  was_stance_ = {};
  live_witness_ = {-1, -1};
  velocity_avg_.setZero();
  for (auto& arm : landing_bias_) arm.fill(Eigen::Vector2d::Zero());
  pending_valid_ = {};
  for (auto& r : refused_this_swing_) r.clear();
  calibrated_steps_ = {};
  onset_cache_t_ = {-1, -1};
  events_.clear();
  passed_front_.clear();  // every mark is to be passed again
  for (auto& m : marks_) {
    Mark fresh;
    fresh.id = m.id, fresh.x = m.x, fresh.y = m.y, fresh.radius = m.radius, fresh.hand = m.hand;
    m = fresh;
  }
}

int DecisionLayer::addMark(const Mark& m) {
  marks_.push_back(m);
  mark_index_.sync(marks_);  // O(1) per mark, at load: a run's first step does not build the index
  mark_index_.buildCells();
  passed_front_.sync(marks_);
  return static_cast<int>(marks_.size()) - 1;
}

int DecisionLayer::findMark(const std::string& id) const {
  mark_index_.sync(marks_);
  return mark_index_.findId(id);
}

void DecisionLayer::findMarksNear(double x, double y, double r, std::vector<int>& out) const {
  mark_index_.sync(marks_);
  mark_index_.queryDisc(x, y, MarkIndex::withSlack(r), out);
}

bool DecisionLayer::removeMark(const std::string& id) {
  const int i = findMark(id);
  if (i < 0) return false;
  for (auto& t : tasks_)
    if (t.mark == i) t = HandTask{};
  marks_[i].active = false;
  return true;
}

// A scan judges the marks near the robot, not the whole course (issue 14): those within
// the judge radius of the hand's predicted landing. The default isReachable takes none
// beyond decision.reach_distance, so it decides as a scan of all marks did; the radius is
// wider so that a missed mark's closest landing (its reason, explainMiss) is still
// recorded out to well past the "never near the path" distance of 2.5 reach distances.
double DecisionLayer::calcJudgeRadius() const { return std::max(0.6, 2.5 * p_->decision.reach_distance + 0.1); }

// The candidates' centre, landing + bias, is torso + R FK(q) + v t + bias
// (predictNaturalLanding, predictTorsoPosition): R keeps lengths, |FK(q)| <= |shoulder| +
// upper + lower (the arm vector's length is sqrt(L1^2 + L2^2 + 2 L1 L2 cos e),
// calcArmMaxReach), v is velocity_avg_ and the onset time t < kPredictHorizon + the
// prediction's step (Cpg::predictStanceOnset: n h < horizon, the crossing inside step
// n + 1). So every candidate lies within this plus the judge radius of the torso's ground
// point (kBoundSlack: rounding).
double DecisionLayer::calcCandidateRadius(const Context& ctx, Hand h) const {
  const ArmGeometry& a = arm(h);
  const double predictStep = ctx.step > 0 ? ctx.step : kPredictStep;
  const double reach = a.shoulder.norm() + a.upper + a.lower + velocity_avg_.norm() * (kPredictHorizon + predictStep) +
                       getLandingBias(ctx, h).norm() + kBoundSlack;
  return reach + calcJudgeRadius();
}

const std::vector<int>& DecisionLayer::findCandidates(const Context& ctx, Hand h) {
  candidates_.clear();
  mark_index_.sync(marks_);
  if (mark_index_.size() == 0) return candidates_;
  const int hi = static_cast<int>(h);
  // The landing prediction (a CPG copy integrated to the stance onset) is skipped when no
  // mark still to be taken lies within calcCandidateRadius of the torso.
  const Eigen::Vector3d& torso = ctx.sensors->torso_position;
  const double radius = calcCandidateRadius(ctx, h);
  auto live = [this](int i) {
    const Mark& m = marks_[i];
    return m.active && !m.reached && !m.passed;
  };
  // The live mark found in the disc at an earlier call usually still is one (the course's
  // next mark): tried first, with the index's own test, it spares a scan of the disc.
  const int w = live_witness_[hi];
  bool anyLive = w >= 0 && static_cast<std::size_t>(w) < marks_.size() &&
                 std::hypot(torso.x() - marks_[w].x, torso.y() - marks_[w].y) <= radius && live(w);
  if (!anyLive) {  // the marks still to be passed, those left behind dropped as met
    passed_front_.sync(marks_);
    const int found = passed_front_.findLiveInDisc(marks_, torso.x(), torso.y(), radius);
    anyLive = found >= 0;
    if (anyLive) live_witness_[hi] = found;
  }
  if (!anyLive) return candidates_;
  const Eigen::Vector3d land = predictNaturalLanding(ctx, h);
  const Eigen::Vector2d bias = getLandingBias(ctx, h);
  const Eigen::Vector2d centre(land.x() + bias.x(), land.y() + bias.y());
  scan_landing_[hi] = centre;
  scan_t_[hi] = ctx.t;
  mark_index_.queryDisc(centre.x(), centre.y(), MarkIndex::withSlack(calcJudgeRadius()), candidates_);
  return candidates_;
}

std::vector<ReachEvent> DecisionLayer::takeEvents() {
  std::vector<ReachEvent> out;
  out.swap(events_);
  return out;
}

void DecisionLayer::emit(ReachEvent::Kind k, double t, const Mark& m, Hand h, double err, std::string detail) {
  events_.push_back({k, t, m.id, h, err, std::move(detail)});
}

Eigen::Vector3d DecisionLayer::calcMarkInTorso(const Context& ctx, const Mark& m, Hand h, bool predicted, bool corrected) const {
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
  const double z = p_->decision.aim_at_ground ? model_->contact.hand_radius - p_->decision.press_depth : land.z();
  const double cx = corrected ? m.aim_dx : 0.0, cy = corrected ? m.aim_dy : 0.0;
  const Eigen::Vector3d world(m.x + cx - bias.x(), m.y + cy - bias.y(), z);
  return s.torso_rotation.transpose() * (world - predictTorsoPosition(ctx, h));
}

int DecisionLayer::progressBin(double progress) {
  return std::clamp(static_cast<int>(progress * kBins), 0, kBins - 1);
}

bool DecisionLayer::isPlannedForLaterLanding(const Context& ctx, const Mark& m, Hand h) const {
  // Reached for one landing early, a seeded course's stones 5-13 cm ahead of their landing
  // touched down 4-13 cm short (tests/test_course.cpp, AMarkPlannedForALaterLandingWaitsForIt).
  if (!p_->planner.enabled || m.planned_landing <= 1) return false;
  const Eigen::Vector2d rel = Eigen::Vector2d(m.x, m.y) - calcCalibratedLanding(ctx, h);
  return calcTorsoForward(*ctx.sensors).dot(rel) > p_->planner.forward_reach;
}

Eigen::Vector2d DecisionLayer::calcCalibratedLanding(const Context& ctx, Hand h) const {
  const int hi = static_cast<int>(h);
  if (scan_t_[hi] == ctx.t) return scan_landing_[hi];  // this step's scan (findCandidates) has it
  const Eigen::Vector3d land = predictNaturalLanding(ctx, h);
  return land.head<2>() + getLandingBias(ctx, h);
}

Eigen::Vector2d DecisionLayer::getLandingBias(const Context& ctx, Hand h) const {
  if (!p_->decision.landing_calibration) return Eigen::Vector2d::Zero();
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
  // Every posture's hand lies within the arm's maximum reach of the shoulder
  // (calcArmMaxReach), so a target farther than that plus the tolerance is never accepted
  // below: the search is not run (kReachBoundSlack covers the rounding of both distances).
  if (p_->decision.ik_tolerance > 0 &&
      d <= max_reach_[static_cast<int>(h)] + p_->decision.ik_tolerance + kReachBoundSlack) {
    // The closest posture within the ranges, from the crawl posture (the arm's usual side
    // of its workspace); accepted when the hand then lands within the tolerance.
    const Limb limb = armOf(h);
    const ArmAngles seed{model_->joint(limb, LimbJoint::Flex).posture, model_->joint(limb, LimbJoint::Abd).posture,
                         model_->joint(limb, LimbJoint::Distal).posture};
    const ArmAngles q = solveArmIkNearest(a, target, seed, kNearestIkIterations);
    if ((calcArmForwardKinematics(a, q) - target).norm() <= p_->decision.ik_tolerance) {
      ik.reachable = true;
      ik.angles = q;
      ik.excess = 0;
    }
  }
  return ik;
}

const Cpg::StanceOnset& DecisionLayer::stanceOnset(const Context& ctx, Hand h) const {
  const int i = static_cast<int>(h);
  if (onset_cache_t_[i] != ctx.t) {
    onset_cache_[i] = onset_predictor_.predict(*ctx.cpg, *ctx.cpg_state, armOf(h), ctx.step > 0 ? ctx.step : kPredictStep,
                                               kPredictHorizon);
    onset_cache_t_[i] = ctx.t;
  }
  return onset_cache_[i];
}

DecisionLayer::ReachSupport DecisionLayer::calcReachSupport(const Context& ctx, const Mark& m, Hand h) const {
  const auto& s = *ctx.sensors;
  const Hand other = h == Hand::Left ? Hand::Right : Hand::Left;
  const Cpg::StanceOnset next = stanceOnset(ctx, other);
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

double DecisionLayer::predictArmXAtStanceOnset(const Context& ctx, Hand h) const {
  const auto& onset = stanceOnset(ctx, h);
  return onset.found ? onset.x : -ctx.cpg->params().mu;
}

double DecisionLayer::predictRhythmicFlexAtStanceOnset(const Context& ctx, Hand h) const {
  return model_->joint(armOf(h), LimbJoint::Flex).posture - p_->gait.arm_scale * predictArmXAtStanceOnset(ctx, h);
}

Eigen::Vector3d DecisionLayer::predictNaturalLanding(const Context& ctx, Hand h) const {
  const Limb limb = armOf(h);
  const auto& s = *ctx.sensors;
  const double x = predictArmXAtStanceOnset(ctx, h);
  ArmAngles q{model_->joint(limb, LimbJoint::Flex).posture - p_->gait.arm_scale * x,
              model_->joint(limb, LimbJoint::Abd).posture + calcCrabSway(limb, ctx.crab, 0, x),
              model_->joint(limb, LimbJoint::Distal).posture};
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
  ArmIkResult ik = solveReachIk(h, calcMarkInTorso(ctx, m, h, !holding, true));
  // A correction past the arm's reach: the mark itself, as without it.
  if (!ik.reachable && (m.aim_dx != 0 || m.aim_dy != 0)) ik = solveReachIk(h, calcMarkInTorso(ctx, m, h, !holding));
  if (!ik.reachable) return;  // keep the last goal: the shoulder moves on, it may come back
  const Limb limb = armOf(h);
  // Flexion: the discrete part only adds what the rhythmic part lacks at stance onset
  // (paper section IV, Fig. 6). When holding through stance, what it lacks now.
  const double flexRhythmic = holding
      ? model_->joint(limb, LimbJoint::Flex).posture - p_->gait.arm_scale * (*ctx.cpg_state)[index(limb)].x
      : predictRhythmicFlexAtStanceOnset(ctx, h);
  task.goal.active = true;
  task.goal.flex = ik.angles.flex - flexRhythmic;
  // Abduction: what the crab step's sweep leaves (CrabStep.h), at stance onset or now.
  const double xAbd = holding ? (*ctx.cpg_state)[index(limb)].x : predictArmXAtStanceOnset(ctx, h);
  task.goal.abd = ik.angles.abd - model_->joint(limb, LimbJoint::Abd).posture - calcCrabSway(limb, ctx.crab, 0, xAbd);
  task.goal.elbow = ik.angles.elbow - model_->joint(limb, LimbJoint::Distal).posture;
}

void DecisionLayer::trackClosestLanding(const Context& ctx, Mark& m, Hand h) {
  const Eigen::Vector2d landing = calcCalibratedLanding(ctx, h);
  const double d = std::hypot(landing.x() - m.x, landing.y() - m.y);
  if (m.closest_landing_m >= 0 && d >= m.closest_landing_m) return;
  m.closest_landing_m = d;
  const Eigen::Vector2d fwd = calcTorsoForward(*ctx.sensors);
  const Eigen::Vector2d rel(m.x - landing.x(), m.y - landing.y());
  m.closest_ahead_m = fwd.dot(rel);
  m.closest_outward_m = (h == Hand::Left ? 1.0 : -1.0) * (fwd.x() * rel.y() - fwd.y() * rel.x());
  // explainMiss reads the IK only for a closest landing within reach: solved only then.
  m.ik_reachable_at_closest = d <= p_->decision.reach_distance && solveReachIk(h, calcMarkInTorso(ctx, m, h)).reachable;
}

void DecisionLayer::updatePassedMarks(const Context& ctx) {
  // A mark is passed once it lies kPassedBehind behind both hands along the torso's
  // heading: no natural landing can come back to it.
  const auto& s = *ctx.sensors;
  const Eigen::Vector2d fwd = calcTorsoForward(s);
  // Only marks that can be behind both hands are looked at (MarkFront): heading within
  // 60 deg of +x, those with x below a bound; otherwise those in grid cells reaching behind
  // the line fwd . p = c (a fallen torso can face anywhere).
  passed_now_.clear();
  passed_front_.sync(marks_);
  auto test = [&](int mi) {
    const Mark& m = marks_[mi];
    if (!m.active || m.reached || m.passed) return true;
    if (tasks_[0].mark == mi || tasks_[1].mark == mi) return false;
    bool behind = true;
    for (const auto& hp : s.hand_position)
      behind = behind && fwd.dot(Eigen::Vector2d(m.x - hp.x(), m.y - hp.y())) < -kPassedBehind;
    if (behind) passed_now_.push_back(mi);
    return behind;
  };
  if (fwd.x() > kMostlyAlongX) {
    double xMax = INFINITY;
    for (const auto& hp : s.hand_position)
      xMax = std::min(xMax, (-kPassedBehind + fwd.dot(hp.head<2>()) + std::abs(fwd.y()) * passed_front_.getMaxAbsY()) / fwd.x());
    xMax += 1e-9 * (1 + std::abs(xMax));  // the bound only prunes: the exact test decides
    passed_front_.visitBelow(xMax, test);
  } else {
    double c = INFINITY;
    for (const auto& hp : s.hand_position) c = std::min(c, fwd.dot(hp.head<2>()) - kPassedBehind);
    passed_front_.visitHalfPlane(fwd.x(), fwd.y(), c, test);
  }
  std::sort(passed_now_.begin(), passed_now_.end());  // events in mark order, as a scan of all gave them
  for (const int mi : passed_now_) {
    Mark& m = marks_[mi];
    m.passed = true;
    if (m.miss.empty()) m.miss = explainMiss(m, p_->decision.reach_distance);
    emit(ReachEvent::Kind::Missed, ctx.t, m, m.used_hand.value_or(m.hand.value_or(Hand::Left)), 0, m.miss);
  }
}

void DecisionLayer::updateAnchorGoal(const Context& ctx, Hand h) {
  auto& task = tasks_[static_cast<int>(h)];
  const auto& s = *ctx.sensors;
  // While the hand is planted its joint angles are fixed by where the torso is relative to
  // the touchdown point; any other target pushes the hand along the ground once its load
  // falls. Aim press_depth below the surface so it stays loaded.
  const Eigen::Vector3d world(task.anchor.x(), task.anchor.y(), model_->contact.hand_radius - p_->decision.press_depth);
  // From the measured angles, the nearest posture inside the joint ranges: an exact IK
  // that fails (abduction < 0 for a hand planted inward) must not leave a stale goal, which
  // let the rhythmic part drag the hand.
  const ArmAngles q0 = getMeasuredArmAngles(s, h);
  Eigen::Matrix3d R = s.torso_rotation;
  Eigen::Vector3d p = s.torso_position;
  if (p_->decision.anchor_nominal) {
    // Solved in the torso frame the body would have going straight on: the measured
    // frame let the arm follow every yaw of the body (a planted hand gave no restoring
    // push and one reach turned the robot by ~25 deg).
    const double yaw = std::atan2(R(1, 0), R(0, 0));
    const Eigen::Matrix3d tilt = Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * R;
    R = Eigen::AngleAxisd(task.anchor_yaw0, Eigen::Vector3d::UnitZ()).toRotationMatrix() * tilt;
    const Eigen::Vector3d v = velocity_avg_ * (ctx.t - task.anchor_t0);
    p = Eigen::Vector3d(task.anchor_p0.x() + v.x(), task.anchor_p0.y() + v.y(), s.torso_position.z());
  }
  const ArmAngles q = solveArmIkNearest(arm(h), R.transpose() * (world - p), q0);
  const auto& r = ctx.rhythmic[static_cast<int>(h)];
  const Eigen::Vector3d g(q.flex - r[0], q.abd - r[1], q.elbow - r[2]);
  // The body moves over the hand, so this goal moves; a critically damped primitive
  // trails a goal moving at rate g' by (4 / gamma) g'. That lag left the arm pushing the
  // hand backward while its load fell mid-stance: lead the goal by it.
  if (task.anchor_t >= 0 && ctx.t > task.anchor_t) {
    const Eigen::Vector3d rate = (g - task.anchor_goal) / (ctx.t - task.anchor_t);
    task.anchor_rate += (rate - task.anchor_rate) * std::min(1.0, (ctx.t - task.anchor_t) / kAnchorRateTau);
  }
  task.anchor_goal = g, task.anchor_t = ctx.t;
  const Eigen::Vector3d lead = g + task.anchor_rate * (p_->decision.anchor_lead * 4.0 / std::max(p_->discrete.gamma, 1e-6));
  task.goal.active = true;
  task.goal.flex = lead.x();
  task.goal.abd = lead.y();
  task.goal.elbow = lead.z();
}

void DecisionLayer::release(const Context& ctx, Hand h, const char* why) {
  auto& task = tasks_[static_cast<int>(h)];
  if (task.mark >= 0) {
    Mark& m = marks_[task.mark];
    std::string detail = why;
    if (!m.reached) {
      char text[200];
      const double err = m.error_m.value_or(-1);
      if (!task.touched)
        std::snprintf(text, sizeof text, "%s: the hand did not land by its stance onset", why);
      else if (err > m.radius)
        std::snprintf(text, sizeof text, "touched down %.3f m from the mark (radius %.3f m)", err, m.radius);
      else if (task.left_mark)
        std::snprintf(text, sizeof text, "touched down %.3f m off, then left the mark after %.3f s (touch time %.3f s)",
                      err, task.max_on_time, p_->decision.touch_time);
      else
        std::snprintf(text, sizeof text, "%s: %.3f s of the %.3f s touch time on the mark (touched down %.3f m off)",
                      why, task.max_on_time, p_->decision.touch_time, err);
      m.miss = text;
      detail = text;
    }
    emit(ReachEvent::Kind::Released, ctx.t, m, h, 0, detail);
  }
  task = HandTask{};
}

void DecisionLayer::update(const Context& given, double dt) {
  Context ctx = given;
  ctx.layer = this;
  const auto& s = *ctx.sensors;
  Eigen::Vector3d v = s.torso_velocity;
  v.z() = 0;
  velocity_avg_ += (v - velocity_avg_) * std::min(1.0, dt / kVelocityTau);
  updatePassedMarks(ctx);
  for (int hi = 0; hi < 2; ++hi) {
    const Hand h = static_cast<Hand>(hi);
    auto& task = tasks_[hi];
    const auto& contact = s.contact[hi];  // LeftHand, RightHand are sites 0, 1
    const bool stance = Cpg::inStance((*ctx.cpg_state)[index(armOf(h))]);
    const bool swingStarted = was_stance_[hi] && !stance;
    was_stance_[hi] = stance;
    if (stance) refused_this_swing_[hi].clear();  // judged again next swing
    const bool landedNow = ctx.edges && ctx.edges->landed[hi];

    // Landing calibration from natural steps only (no reach active for this hand): the
    // first prediction made in each tenth of the swing, against where the hand landed.
    if (task.phase == TaskPhase::Idle) {
      const double progress = calcSwingProgress(ctx, h);
      if (progress >= 0) {
        const int bin = progressBin(progress);
        if (!pending_valid_[hi][bin]) {
          const Eigen::Vector3d land = predictNaturalLanding(ctx, h);
          pending_prediction_[hi][bin] = Eigen::Vector2d(land.x(), land.y());
          pending_crab_[hi][bin] = ctx.crab;
          pending_valid_[hi][bin] = true;
        }
      }
      if (landedNow) {
        const Eigen::Vector2d point(contact.point.x(), contact.point.y());
        for (int bin = 0; bin < kBins; ++bin) {
          if (!pending_valid_[hi][bin]) continue;
          // The prediction takes the crab step's sweep as it was then; one that changed since
          // moved the landing by more than a bias (kCrabCalibrationTol).
          if (std::abs(ctx.crab - pending_crab_[hi][bin]) > kCrabCalibrationTol) continue;
          const Eigen::Vector2d err = point - pending_prediction_[hi][bin];
          if (err.norm() > kStumbleError) continue;  // a stumble is not a calibration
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
      if (!rules_.canStartReach(ctx, h)) continue;
      int best = -1;
      double bestD = INFINITY;
      for (const int i : findCandidates(ctx, h)) {
        const Mark& m = marks_[i];
        if (!m.active || m.reached || m.passed) continue;
        if (tasks_[1 - hi].mark == i) continue;
        const auto& refused = refused_this_swing_[hi];
        if (std::find(refused.begin(), refused.end(), i) != refused.end()) continue;
        if (rules_.chooseHand(ctx, m) != h) continue;
        trackClosestLanding(ctx, marks_[i], h);
        if (!rules_.isReachable(ctx, m, h)) {
          if (isPlannedForLaterLanding(ctx, m, h)) marks_[i].waited_for_plan = true;
          continue;
        }
        const double d = std::hypot(s.hand_position[hi].x() - m.x, s.hand_position[hi].y() - m.y);
        if (d < bestD) bestD = d, best = i;
      }
      if (best < 0) continue;
      std::string detail;
      if (p_->decision.safety_check) {
        const ReachSupport support = calcReachSupport(ctx, marks_[best], h);
        char text[96];
        std::snprintf(text, sizeof text, "support margin %.3f m", support.margin);
        detail = text;
        if (support.margin < p_->decision.safety_margin) {
          refused_this_swing_[hi].push_back(best);  // the next closest mark may be safe
          std::snprintf(text, sizeof text, " < %.3f m", p_->decision.safety_margin);
          marks_[best].unsafe_skips++;
          marks_[best].last_margin_m = support.margin;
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
        if (contact.touching && (stance || calcSwingProgress(ctx, h) > kReachTouchdownProgress)) {
          task.touched = true;
          if (!m.touchdown_s) {
            m.touchdown_s = ctx.t;
            m.error_m = err;
            m.touchdown_x = contact.point.x(), m.touchdown_y = contact.point.y();
          }
          emit(ReachEvent::Kind::Touchdown, ctx.t, m, h, err);
          task.phase = TaskPhase::Contact;
          task.anchor = Eigen::Vector2d(contact.point.x(), contact.point.y());
          task.anchor_p0 = s.torso_position;
          task.anchor_yaw0 = std::atan2(s.torso_rotation(1, 0), s.torso_rotation(0, 0));
          task.anchor_t0 = ctx.t;
          if (p_->decision.anchor_stance && !p_->decision.hold_through_stance) {
            updateAnchorGoal(ctx, h);
            task.next_update = ctx.t + p_->decision.update_dt;
          } else if (p_->decision.freeze_on_touchdown && !p_->decision.hold_through_stance) {
            // The hand is down: keep the posture that put it there. The primitive's
            // unfinished correction would otherwise drag the planted hand.
            const auto& u = ctx.discrete_u[hi];
            task.goal.flex = u[0], task.goal.abd = u[1], task.goal.elbow = u[2];
          }
          task.contact_time = 0;
          break;
        }
        if (stance && ctx.t >= task.next_update + kNoTouchdownGrace) {  // landed nowhere near: give up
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
        // On the mark: touching it, or resting on it within decision.rest_gap of the
        // ground. The hand's load passes through ~0 mid-stance while the other diagonal
        // carries the body, and a touch sensor on a resting hand would still read contact.
        const bool resting =
            contact.touching || s.hand_position[hi].z() - model_->contact.hand_radius < p_->decision.rest_gap;
        const double errNow = contact.touching ? err : std::hypot(s.hand_position[hi].x() - m.x, s.hand_position[hi].y() - m.y);
        const bool onMark = resting && errNow <= m.radius;
        task.contact_time = onMark ? task.contact_time + dt : 0.0;  // continuous contact
        task.max_on_time = std::max(task.max_on_time, task.contact_time);
        if (contact.touching && !onMark && task.max_on_time > 0) task.left_mark = true;
        if (!m.reached && task.contact_time >= p_->decision.touch_time) {
          m.reached = true;
          m.active = false;  // never reached twice
          m.reached_s = ctx.t;
          emit(ReachEvent::Kind::Reached, ctx.t, m, h, err);
          if (p_->decision.hold_through_stance) task.phase = TaskPhase::Holding;
        }
        if (task.phase == TaskPhase::Holding && ctx.t >= task.next_update) {
          updateGoal(ctx, h, true);
          task.next_update = ctx.t + p_->decision.update_dt;
        } else if (task.phase == TaskPhase::Contact && p_->decision.anchor_stance &&
                   !p_->decision.hold_through_stance && ctx.t >= task.next_update) {
          updateAnchorGoal(ctx, h);
          task.next_update = ctx.t + p_->decision.update_dt;
        }
        if ((m.reached || rules_.release_before_reached) && rules_.shouldRelease(ctx, m, h, task)) {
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
