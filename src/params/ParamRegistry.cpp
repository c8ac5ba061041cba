#include "params/ParamRegistry.h"

#include <cmath>
#include <sstream>

namespace crawlsim {

#define CRAWLSIM_REF(path) [](ControllerParams& p) -> double& { return p.path; }

const std::vector<ParamSpec>& paramRegistry() {
  static const std::vector<ParamSpec> specs = {
      {"cpg", "mu", "rad", 0.02, 0.8, "oscillator amplitude: step length (eq. 2)", CRAWLSIM_REF(cpg.mu)},
      {"cpg", "k_stance", "1/s^2", 2, 400, "stance stiffness: stance lasts ~pi/sqrt(k_stance) (eq. 3)", CRAWLSIM_REF(cpg.k_stance)},
      {"cpg", "k_swing", "1/s^2", 2, 400, "swing stiffness: swing lasts ~pi/sqrt(k_swing) (eq. 3)", CRAWLSIM_REF(cpg.k_swing)},
      {"cpg", "b", "s/rad", 1, 200, "sharpness of the stance/swing switch of K (eq. 3)", CRAWLSIM_REF(cpg.b)},
      {"cpg", "k", "s/rad", 1, 200, "sharpness of the slow-down while the contralateral limb swings (eq. 3)", CRAWLSIM_REF(cpg.k)},
      {"cpg", "nu", "1", 0.01, 10, "energy damping toward the limit cycle (eq. 4)", CRAWLSIM_REF(cpg.nu)},
      {"cpg", "beta", "1", 0, 50, "extra damping near x = 0 (eq. 4)", CRAWLSIM_REF(cpg.beta)},
      {"cpg", "sigma", "1/rad^2", 0, 1000, "width of the extra damping (eq. 4)", CRAWLSIM_REF(cpg.sigma)},
      {"cpg", "c1", "1/s", 0, 20, "contralateral anti-phase coupling (eq. 2)", CRAWLSIM_REF(cpg.c1)},
      {"cpg", "c2", "1/s", 0, 20, "diagonal in-phase coupling (eq. 2)", CRAWLSIM_REF(cpg.c2)},
      {"gait", "arm_scale", "1", 0, 3, "shoulder flexion = posture - arm_scale * x", CRAWLSIM_REF(gait.arm_scale)},
      {"gait", "leg_scale", "1", 0, 3, "hip flexion = posture - leg_scale * x", CRAWLSIM_REF(gait.leg_scale)},
      {"gait", "elbow_lift", "rad", 0, 1.5, "elbow flexion added at the start of swing", CRAWLSIM_REF(gait.elbow_lift)},
      {"gait", "abd_lift", "rad", 0, 1.0, "shoulder abduction added at the start of swing", CRAWLSIM_REF(gait.abd_lift)},
      {"gait", "lift_sharpness", "s/rad", 0.1, 100, "how fast the swing lift switches on", CRAWLSIM_REF(gait.lift_sharpness)},
      {"gait", "lift_shape", "1", 1, 10, "p of the swing lift's fade 1 - (1 - f)^p (> 1: hand up longer)", CRAWLSIM_REF(gait.lift_shape)},
      {"gait", "start_amplitude", "1", 0.01, 1, "fraction of the limit cycle the oscillators start on (read at start)", CRAWLSIM_REF(gait.start_amplitude)},
      {"discrete", "gamma", "1/s", 0.5, 200, "speed of the discrete primitive (eq. 5)", CRAWLSIM_REF(discrete.gamma)},
      {"discrete", "max_delta", "rad", 0.01, 3, "bound on |u - g| (eq. 5's speed warning)", CRAWLSIM_REF(discrete.max_delta)},
      {"decision", "reach_window_start", "1", 0, 1, "swing progress before which no reach starts", CRAWLSIM_REF(decision.reach_window_start)},
      {"decision", "reach_window_end", "1", 0, 1, "swing progress after which no reach starts", CRAWLSIM_REF(decision.reach_window_end)},
      {"decision", "touch_time", "s", 0.01, 5, "continuous contact on the mark that counts as reached", CRAWLSIM_REF(decision.touch_time)},
      {"decision", "rest_gap", "m", 0, 0.02, "a hand this close above the ground still rests on its mark (the touch time goes on)", CRAWLSIM_REF(decision.rest_gap)},
      {"decision", "reach_distance", "m", 0, 0.5, "max distance from the natural landing to a reachable mark", CRAWLSIM_REF(decision.reach_distance)},
      {"decision", "press_depth", "m", 0, 0.03, "IK aims the hand this far below the ground", CRAWLSIM_REF(decision.press_depth)},
      {"decision", "freeze_on_touchdown", "0/1", 0, 1, "1: at touchdown the discrete goal becomes its current output", CRAWLSIM_REF(decision.freeze_on_touchdown), true},
      {"decision", "anchor_stance", "0/1", 0, 1, "1: from touchdown to swing the arm keeps the hand on its touchdown point (released at swing)", CRAWLSIM_REF(decision.anchor_stance), true},
      {"decision", "anchor_nominal", "0/1", 0, 1, "1: the planted hand's IK uses the torso going straight on from touchdown; 0: the measured torso", CRAWLSIM_REF(decision.anchor_nominal), true},
      {"decision", "anchor_lead", "1", 0, 2, "fraction of the discrete primitive's lag the planted hand's goal leads by", CRAWLSIM_REF(decision.anchor_lead)},
      {"decision", "aim_at_ground", "0/1", 0, 1, "1: IK aims at the mark on the ground; 0: at the natural landing height", CRAWLSIM_REF(decision.aim_at_ground), true},
      {"decision", "ik_tolerance", "m", 0, 0.05, "a target the joint ranges cannot meet is aimed at the closest posture if it puts the hand this near", CRAWLSIM_REF(decision.ik_tolerance)},
      {"decision", "reach_slack", "m", 0, 0.1, "targets this far beyond the arm's reach are aimed at full reach", CRAWLSIM_REF(decision.reach_slack)},
      {"decision", "safety_check", "0/1", 0, 1, "1: skip reaches whose predicted support polygon would not hold the centre of mass", CRAWLSIM_REF(decision.safety_check), true},
      {"decision", "safety_margin", "m", -0.2, 0.2, "how far inside the support polygon the predicted centre of mass must stay", CRAWLSIM_REF(decision.safety_margin)},
      {"decision", "update_dt", "s", 0.001, 0.5, "time between IK goal updates", CRAWLSIM_REF(decision.update_dt)},
      {"decision", "landing_calibration", "0/1", 0, 1, "1 corrects IK aims by the landing error of natural steps", CRAWLSIM_REF(decision.landing_calibration), true},
      {"decision", "calibration_gain", "1", 0, 1, "weight of the newest natural step in the landing correction", CRAWLSIM_REF(decision.calibration_gain)},
      {"decision", "hold_through_stance", "0/1", 0, 1, "1 keeps the hand on the mark through stance (Fig. 9)", CRAWLSIM_REF(decision.hold_through_stance), true},
      {"heading", "hold", "0/1", 0, 1, "1: always steer to heading.target; 0: only while the run has marks", CRAWLSIM_REF(heading.hold), true},
      {"heading", "target", "deg", -180, 180, "heading to hold, relative to the start (> 0: left)", CRAWLSIM_REF(heading.target)},
      {"heading", "gain", "1/rad", 0, 10, "stride asymmetry per rad of heading error", CRAWLSIM_REF(heading.gain)},
      {"heading", "max_steer", "1", 0, 0.6, "bound on the legs' left/right stride asymmetry (fraction of the amplitude)", CRAWLSIM_REF(heading.max_steer)},
      {"heading", "max_steer_rate", "1/s", 0.01, 20, "how fast the stride asymmetry may change", CRAWLSIM_REF(heading.max_steer_rate)},
      {"heading", "filter_time", "s", 0.01, 5, "low-pass of the measured heading (the trot wobbles it within a cycle)", CRAWLSIM_REF(heading.filter_time)},
      {"planner", "enabled", "0/1", 0, 1, "1: shorten the strides before a mark so the chosen hand's natural landing meets it", CRAWLSIM_REF(planner.enabled), true},
      {"planner", "horizon", "m", 0, 5, "distance ahead of the torso from which a mark is planned for", CRAWLSIM_REF(planner.horizon)},
      {"planner", "min_scale", "1", 0.3, 1, "lowest factor the planner puts on cpg.mu", CRAWLSIM_REF(planner.min_scale)},
      {"planner", "forward_reach", "m", -0.1, 0.1, "how far beyond a natural landing the reach is left to correct", CRAWLSIM_REF(planner.forward_reach)},
      {"planner", "back_reach", "m", 0, 0.2, "how far behind a natural landing the reach is left to take a mark", CRAWLSIM_REF(planner.back_reach)},
      {"planner", "aim_behind", "m", -0.1, 0.1, "how far beyond the mark the planned landing is aimed", CRAWLSIM_REF(planner.aim_behind)},
      {"planner", "max_rate", "1/s", 0.01, 10, "fastest change of the factor on cpg.mu", CRAWLSIM_REF(planner.max_rate)},
  };
  return specs;
}

#undef CRAWLSIM_REF

std::vector<std::string> paramGroups() { return {"cpg", "gait", "discrete", "decision", "heading", "planner"}; }

const ParamSpec* findParam(std::string_view group, std::string_view name) {
  for (const auto& s : paramRegistry())
    if (s.group == group && s.name == name) return &s;
  return nullptr;
}

std::vector<std::string> paramNames(std::string_view group) {
  std::vector<std::string> out;
  for (const auto& s : paramRegistry())
    if (s.group == group) out.push_back(s.name);
  return out;
}

std::string checkParamValue(const ParamSpec& spec, double value) {
  std::ostringstream msg;
  if (!std::isfinite(value)) {
    msg << spec.fullName() << " must be a finite number in [" << spec.min << ", " << spec.max << "] " << spec.unit;
    return msg.str();
  }
  if (value < spec.min || value > spec.max) {
    msg << spec.fullName() << " = " << value << " is out of range [" << spec.min << ", " << spec.max << "] " << spec.unit;
    return msg.str();
  }
  if (spec.integral && value != 0 && value != 1) {
    msg << spec.fullName() << " must be 0 or 1 (or a boolean)";
    return msg.str();
  }
  return {};
}

const std::vector<ParamRelation>& paramRelations() {
  static const std::vector<ParamRelation> relations = {
      {"decision.reach_window_start", "decision.reach_window_end", "the reach window would be empty: no reach could start"},
  };
  return relations;
}

namespace {

const ParamSpec* findFull(const std::string& full) {
  const auto dot = full.find('.');
  return findParam(std::string_view(full).substr(0, dot), std::string_view(full).substr(dot + 1));
}

// (p is not changed: ParamSpec::ref is the registry's one accessor, a non-const one.)
std::string describeBroken(const ParamRelation& r, ControllerParams& p) {
  std::ostringstream msg;
  msg << r.lower << " = " << findFull(r.lower)->ref(p) << " must not exceed " << r.upper << " = "
      << findFull(r.upper)->ref(p) << " (" << r.reason << ")";
  return msg.str();
}

bool holds(const ParamRelation& r, ControllerParams& p) { return findFull(r.lower)->ref(p) <= findFull(r.upper)->ref(p); }

}  // namespace

std::string checkParamRelations(const ControllerParams& p) {
  ControllerParams q = p;
  for (const auto& r : paramRelations())
    if (!holds(r, q)) return describeBroken(r, q);
  return {};
}

std::string setParam(ControllerParams& p, const ParamSpec& spec, double value) {
  std::string err = checkParamValue(spec, value);
  if (!err.empty()) return err;
  // Only this field's relations: one broken before (set in C++) does not block other writes.
  ControllerParams after = p;
  spec.ref(after) = value;
  for (const auto& r : paramRelations()) {
    if (r.lower != spec.fullName() && r.upper != spec.fullName()) continue;
    if (holds(r, after)) continue;
    const std::string other = r.lower == spec.fullName() ? r.upper : r.lower;
    return describeBroken(r, after) + "; to move both, set " + other + " first";
  }
  spec.ref(p) = value;
  return {};
}

}  // namespace crawlsim
