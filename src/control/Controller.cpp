#include "control/Controller.h"

#include <cmath>

namespace crawlsim {

Controller::Controller(const RobotModel& model, ControllerParams* params)
    : model_(&model), params_(params), cpg_(&params->cpg), decision_(model, params) {
  reset(Cpg::trotStart(params->cpg));
}

void Controller::reset(const CpgState& start) {
  cpg_state_ = start;
  for (auto& arm : discrete_)
    for (auto& d : arm) d = DiscretePrimitive{};
  decision_.reset();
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
    return posture - (isArm(limb) ? g.arm_scale : g.leg_scale) * osc.x;
  }
  if (!isArm(limb)) return posture;  // hip abduction and knee held (paper section IV)
  // Arms flex elbow and abduction at the start of swing, back to posture by its end:
  // on in swing (sigmoid of -y), fading as x travels from +mu to -mu.
  const double mu = std::max(params_->cpg.mu, 1e-6);
  const double on = 1.0 / (1.0 + std::exp(g.lift_sharpness * osc.y));
  // 1 - (1 - f)^p stays up longer than f and still ends with a finite slope at stance
  // onset (f^p with p < 1 dropped 0.12 rad in the last millisecond).
  const double f = std::clamp((osc.x + mu) / (2 * mu), 0.0, 1.0);
  const double fade = 1.0 - std::pow(1.0 - f, g.lift_shape);
  const double lift = on * fade;
  return posture + lift * (j == LimbJoint::Distal ? g.elbow_lift : g.abd_lift);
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
}

void Controller::advance(double h, const RobotSensors& sensors) {
  cpg_.step(cpg_state_, h);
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
  for (int hi = 0; hi < 2; ++hi)
    for (int j = 0; j < kJointsPerLimb; ++j) ctx.discrete_u[hi][j] = discrete_[hi][j].getState().u;
  decision_.update(ctx, h);
  calcCommand(h);
}

}  // namespace crawlsim
