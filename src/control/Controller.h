#pragma once
// The motor layer plus the decision layer: joint target = rhythmic + discrete (paper
// section II). Advanced in lock-step with the physics, one call per physics step.
#include <array>

#include "control/CourseGuide.h"
#include "control/CrabStep.h"
#include "control/Cpg.h"
#include "control/DecisionLayer.h"
#include "control/DiscretePrimitive.h"
#include "control/HandContactEdges.h"
#include "control/HeadingControl.h"
#include "control/StanceGrip.h"
#include "control/StepPlanner.h"
#include "control/Parameters.h"
#include "model/RobotModel.h"
#include "model/RobotSensors.h"

namespace crawlsim {

class Controller {
 public:
  Controller(const RobotModel& model, ControllerParams* params);
  // Copies (run snapshots) keep their CPG on their own cpg_params_, not the original's.
  Controller(const Controller& other);
  Controller& operator=(const Controller& other);

  void reset(const CpgState& start);
  // Integrates the primitives from t to t + h, then runs the decision layer on the
  // sensors read at t + h.
  void advance(double h, const RobotSensors& sensors);
  // Joint set points for the current state (target rate by backward difference).
  const JointCommand& getCommand() const { return command_; }

  // Parts, for logs, tests and the scripting layer.
  double calcRhythmicTarget(int joint) const;
  double getDiscrete(int joint) const;  // 0 for joints without a discrete primitive
  const CpgState& getCpgState() const { return cpg_state_; }
  void setCpgState(const CpgState& s) { cpg_state_ = s; }
  const Cpg& getCpg() const { return cpg_; }
  double calcPhase(Limb l) const { return cpg_.calcPhase(cpg_state_, l); }
  const DiscretePrimitive& getDiscretePrimitive(Hand h, LimbJoint j) const {
    return discrete_[static_cast<int>(h)][static_cast<int>(j)];
  }
  const HeadingControl& heading() const { return heading_; }
  const CourseGuide& guide() const { return guide_; }
  const CrabControl& crab() const { return crab_; }
  const StepPlanner& planner() const { return planner_; }
  const StanceGrip& grip() const { return grip_; }
  StepPlanner& updPlanner() { return planner_; }
  DecisionLayer& decision() { return decision_; }
  const DecisionLayer& decision() const { return decision_; }
  const ControllerParams& params() const { return *params_; }
  double getTime() const { return t_; }

 private:
  void calcCommand(double h);
  void refreshCpgParams();

  const RobotModel* model_;  // a pointer, not a reference: the controller is copy-assignable (run snapshots)
  ControllerParams* params_;
  // What the oscillators run on: params_->cpg with the step planner's factor on mu.
  CpgParams cpg_params_;
  Cpg cpg_;
  CpgState cpg_state_{};
  std::array<std::array<DiscretePrimitive, kJointsPerLimb>, 2> discrete_{};
  DecisionLayer decision_;
  HeadingControl heading_;
  CourseGuide guide_;
  CrabControl crab_;
  StepPlanner planner_;
  StanceGrip grip_;
  HandContactDetector contact_edges_;
  JointCommand command_{};
  double t_ = 0;
  bool reached_out_ = false;  // a reach has started this run (the heading hold engages)
};

}  // namespace crawlsim
