#include "control/Controller.h"

#include <cmath>

namespace crawlsim {

Controller::Controller(const RobotModel& model, ControllerParams* params)
    : model_(&model),
      params_(params),
      cpg_params_(params->cpg),
      cpg_(&cpg_params_),
      decision_(model, params),
      heading_(&params->heading),
      guide_(&params->heading),
      crab_(&params->heading),
      planner_(&params->planner),
      grip_(model) {
  reset(Cpg::trotStart(params->cpg));
}

Controller::Controller(const Controller& o)
    : model_(o.model_),
      params_(o.params_),
      cpg_params_(o.cpg_params_),
      cpg_(&cpg_params_),
      cpg_state_(o.cpg_state_),
      discrete_(o.discrete_),
      decision_(o.decision_),
      heading_(o.heading_),
      guide_(o.guide_),
      crab_(o.crab_),
      planner_(o.planner_),
      grip_(o.grip_),
      contact_edges_(o.contact_edges_),
      command_(o.command_),
      t_(o.t_),
      reached_out_(o.reached_out_) {}

Controller& Controller::operator=(const Controller& o) {
  if (this == &o) return *this;
  model_ = o.model_;
  params_ = o.params_;
  cpg_params_ = o.cpg_params_;
  cpg_ = Cpg(&cpg_params_);
  cpg_state_ = o.cpg_state_;
  discrete_ = o.discrete_;
  decision_ = o.decision_;
  heading_ = o.heading_;
  guide_ = o.guide_;
  crab_ = o.crab_;
  planner_ = o.planner_;
  grip_ = o.grip_;
  contact_edges_ = o.contact_edges_;
  command_ = o.command_;
  t_ = o.t_;
  reached_out_ = o.reached_out_;
  return *this;
}

void Controller::reset(const CpgState& start) {
  cpg_state_ = start;
  for (auto& arm : discrete_)
    for (auto& d : arm) d = DiscretePrimitive{};
  decision_.reset();
  heading_.reset();
  guide_.reset();
  crab_.reset();
  reached_out_ = false;
  planner_.reset();
  grip_.reset();
  contact_edges_.reset();
  refreshCpgParams();
  t_ = 0;
  calcCommand(0);
}

double Controller::calcRhythmicTarget(int n) const {
  const Limb limb = limbAt(n / kJointsPerLimb);
  const auto j = static_cast<LimbJoint>(n % kJointsPerLimb);
  const auto& osc = cpg_state_[index(limb)];
  const double posture = model_->joints[n].posture;
  const auto& g = params_->gait;
  if (j == LimbJoint::Flex) {
    // Stance (y > 0, x rising) moves the limb backward: flexion decreases.
    if (isArm(limb)) return posture - g.arm_scale * osc.x;
    const double steer = heading_.getSteer();
    if (steer == 0.0) return posture - g.leg_scale * osc.x;  // the plain rhythm, bit for bit
    // Heading hold: the right leg's stride longer and the left's shorter turn left.
    const double s = params_->heading.flex_stride * steer;
    return posture - g.leg_scale * (1.0 + (isLeft(limb) ? -s : s)) * osc.x;
  }
  if (!isArm(limb)) {
    // Hip abduction and knee held (paper section IV), but for the heading hold's sideways
    // stride of the legs: abducting the right hip and adducting the left through stance
    // swings the rear to the right and turns the robot left.
    const double steer = heading_.getSteer(), crab = crab_.getCrab();
    if (j != LimbJoint::Abd || (steer == 0.0 && crab == 0.0)) return posture;
    const double side = params_->heading.hip_sway * steer;
    return posture + (isLeft(limb) ? side : -side) * osc.x + calcCrabSway(limb, crab, params_->heading.crab_legs, osc.x);
  }
  // Arms flex elbow and abduction at the start of swing, back to posture by its end:
  // on in swing (sigmoid of -y), fading as x travels from +mu to -mu.
  const double mu = std::max(cpg_params_.mu, 1e-6);
  const double on = 1.0 / (1.0 + std::exp(g.lift_sharpness * osc.y));
  // 1 - (1 - f)^p stays up longer than f and still ends with a finite slope at stance
  // onset (f^p with p < 1 dropped 0.12 rad in the last millisecond).
  const double f = std::clamp((osc.x + mu) / (2 * mu), 0.0, 1.0);
  const double fade = 1.0 - std::pow(1.0 - f, g.lift_shape);
  const double lift = on * fade;
  if (j == LimbJoint::Distal) return posture + lift * g.elbow_lift;
  return posture + calcCrabSway(limb, crab_.getCrab(), 0, osc.x) + lift * g.abd_lift;  // + 0 exactly without a crab
}

double Controller::getDiscrete(int n) const {
  const Limb limb = limbAt(n / kJointsPerLimb);
  if (!isArm(limb)) return 0.0;
  return discrete_[limb == Limb::LeftArm ? 0 : 1][n % kJointsPerLimb].getState().u;
}

void Controller::calcCommand(double h) {
  for (int n = 0; n < kNumJoints; ++n) {
    const double target = calcRhythmicTarget(n) + getDiscrete(n);
    command_.target_rate[n] = h > 0 ? (target - command_.target[n]) / h : 0.0;
    command_.target[n] = target;
  }
  grip_.apply(command_);
}

void Controller::refreshCpgParams() {
  cpg_params_ = params_->cpg;  // live writes act at the next step
  const double f = planner_.getMuScale();
  if (f != 1.0) cpg_params_.mu *= f;
}

void Controller::advance(double h, const RobotSensors& sensors) {
  refreshCpgParams();
  cpg_.step(cpg_state_, h);
  if (params_->decision.swing_on_unload)
    for (Hand hand : {Hand::Left, Hand::Right})
      // Hovering: gripped, its load below decision.hover_hold; idle: its mark's task is over.
      if (grip_.isHovering(hand) && decision_.getTask(hand).phase == DecisionLayer::TaskPhase::Idle)
        Cpg::startSwing(cpg_state_[index(armOf(hand))]);
  for (int hi = 0; hi < 2; ++hi) {
    const ArmGoal& goal = decision_.getGoal(static_cast<Hand>(hi));
    const double g[3] = {goal.flex, goal.abd, goal.elbow};
    for (int j = 0; j < kJointsPerLimb; ++j) {
      auto& d = discrete_[hi][j];
      d.setGoal(goal.active ? g[j] : 0.0);
      d.step(h, params_->discrete.gamma, params_->discrete.max_delta);
    }
  }
  t_ = sensors.time;  // the physics clock (steps x h): no drift from summing h
  DecisionLayer::Context ctx{t_, &sensors, &cpg_state_, &cpg_, {}};
  ctx.step = h;
  std::array<bool, 2> inStance{};
  for (int hi = 0; hi < 2; ++hi) inStance[hi] = Cpg::inStance(cpg_state_[index(armOf(static_cast<Hand>(hi)))]);
  ctx.edges = &contact_edges_.update(sensors, inStance,
                                     [&](int hi) { return decision_.calcSwingProgress(ctx, static_cast<Hand>(hi)); });
  const double yaw = std::atan2(sensors.torso_rotation(1, 0), sensors.torso_rotation(0, 0));
  // The heading is held once a reach has disturbed it (or always, heading.hold): before
  // the first reach the run is the plain crawl, so natural landings measured on a plain
  // crawl stay where a mark laid on them expects the hand. (Held from t = 0 whenever the
  // run had marks, a cpg.mu = 0.38 mark laid on that crawl's own landing was never reached;
  // following a course from t = 0 took 47 of 240 marks on 30 seeded courses, from the first
  // reach 95.)
  std::array<bool, 2> reaching{};
  for (int hi = 0; hi < 2; ++hi)
    reaching[hi] = decision_.getTask(static_cast<Hand>(hi)).phase != DecisionLayer::TaskPhase::Idle;
  const std::optional<double> courseYaw = guide_.update(sensors, decision_, reaching, *ctx.edges);
  // The crab follows the guide from the start, not from the first reach as the heading hold
  // does: a mark beyond its arm's reach is never reached for, so nothing would engage it
  // (the widened planned sweep: 108 of 154 gated on the first reach, 143 from the start).
  crab_.update(guide_.getAcross(), h, true);
  heading_.update(yaw, h, params_->heading.hold || reached_out_, courseYaw, inStance[0]);  // cycles: the left arm's
  ctx.crab = crab_.getCrab();
  for (int hi = 0; hi < 2; ++hi)
    for (int j = 0; j < kJointsPerLimb; ++j) {
      ctx.discrete_u[hi][j] = discrete_[hi][j].getState().u;
      ctx.rhythmic[hi][j] = calcRhythmicTarget(jointIndex(armOf(static_cast<Hand>(hi)), static_cast<LimbJoint>(j)));
    }
  decision_.update(ctx, h);
  for (Hand hand : {Hand::Left, Hand::Right})
    reached_out_ = reached_out_ || decision_.getTask(hand).phase != DecisionLayer::TaskPhase::Idle;
  planner_.update(ctx, decision_, h);
  std::array<bool, 2> onMark{};
  for (int hi = 0; hi < 2; ++hi) {
    const auto phase = decision_.getTask(static_cast<Hand>(hi)).phase;
    onMark[hi] = phase == DecisionLayer::TaskPhase::Contact || phase == DecisionLayer::TaskPhase::Holding;
  }
  grip_.update(params_->decision, sensors, onMark, inStance);
  calcCommand(h);
}

}  // namespace crawlsim
