#include "params/ParamRegistry.h"

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <sstream>

namespace crawlsim {

namespace {

ParamSpec number(const char* group, const char* name, const char* unit, double min, double max, const char* description,
                 double& (*ref)(ControllerParams&)) {
  ParamSpec s;
  s.group = group, s.name = name, s.kind = ParamKind::Number, s.unit = unit, s.min = min, s.max = max;
  s.description = description, s.ref = ref;
  return s;
}

ParamSpec flag(const char* group, const char* name, const char* description, bool& (*field)(ControllerParams&)) {
  ParamSpec s;
  s.group = group, s.name = name, s.kind = ParamKind::Boolean, s.min = 0, s.max = 1;
  s.description = description, s.flag = field;
  return s;
}

}  // namespace

#define CRAWLSIM_REF(path) [](ControllerParams& p) -> double& { return p.path; }
#define CRAWLSIM_FLAG(path) [](ControllerParams& p) -> bool& { return p.path; }

const std::vector<ParamSpec>& paramRegistry() {
  static const std::vector<ParamSpec> specs = {
      number("cpg", "mu", "rad", 0.02, 0.8, "oscillator amplitude: step length (eq. 2)", CRAWLSIM_REF(cpg.mu)),
      number("cpg", "k_stance", "1/s^2", 2, 400, "stance stiffness: stance lasts ~pi/sqrt(k_stance) (eq. 3)", CRAWLSIM_REF(cpg.k_stance)),
      number("cpg", "k_swing", "1/s^2", 2, 400, "swing stiffness: swing lasts ~pi/sqrt(k_swing) (eq. 3)", CRAWLSIM_REF(cpg.k_swing)),
      number("cpg", "b", "s/rad", 1, 200, "sharpness of the stance/swing switch of K (eq. 3)", CRAWLSIM_REF(cpg.b)),
      number("cpg", "k", "s/rad", 1, 200, "sharpness of the slow-down while the contralateral limb swings (eq. 3)", CRAWLSIM_REF(cpg.k)),
      number("cpg", "nu", "1", 0.01, 10, "energy damping toward the limit cycle (eq. 4)", CRAWLSIM_REF(cpg.nu)),
      number("cpg", "beta", "1", 0, 50, "extra damping near x = 0 (eq. 4)", CRAWLSIM_REF(cpg.beta)),
      number("cpg", "sigma", "1/rad^2", 0, 1000, "width of the extra damping (eq. 4)", CRAWLSIM_REF(cpg.sigma)),
      number("cpg", "c1", "1/s", 0, 20, "contralateral anti-phase coupling (eq. 2)", CRAWLSIM_REF(cpg.c1)),
      number("cpg", "c2", "1/s", 0, 20, "diagonal in-phase coupling (eq. 2)", CRAWLSIM_REF(cpg.c2)),
      number("gait", "arm_scale", "1", 0, 3, "shoulder flexion = posture - arm_scale * x", CRAWLSIM_REF(gait.arm_scale)),
      number("gait", "leg_scale", "1", 0, 3, "hip flexion = posture - leg_scale * x", CRAWLSIM_REF(gait.leg_scale)),
      number("gait", "elbow_lift", "rad", 0, 1.5, "elbow flexion added at the start of swing", CRAWLSIM_REF(gait.elbow_lift)),
      number("gait", "abd_lift", "rad", 0, 1.0, "shoulder abduction added at the start of swing", CRAWLSIM_REF(gait.abd_lift)),
      number("gait", "lift_sharpness", "s/rad", 0.1, 100, "how fast the swing lift switches on", CRAWLSIM_REF(gait.lift_sharpness)),
      number("gait", "lift_shape", "1", 1, 10, "p of the swing lift's fade 1 - (1 - f)^p (> 1: hand up longer)", CRAWLSIM_REF(gait.lift_shape)),
      number("gait", "start_amplitude", "1", 0.01, 1, "fraction of the limit cycle the oscillators start on (read at start)", CRAWLSIM_REF(gait.start_amplitude)),
      number("discrete", "gamma", "1/s", 0.5, 200, "speed of the discrete primitive (eq. 5)", CRAWLSIM_REF(discrete.gamma)),
      number("discrete", "max_delta", "rad", 0.01, 3, "bound on |u - g| (eq. 5's speed warning)", CRAWLSIM_REF(discrete.max_delta)),
      number("decision", "reach_window_start", "1", 0, 1, "swing progress before which no reach starts", CRAWLSIM_REF(decision.reach_window_start)),
      number("decision", "reach_window_end", "1", 0, 1, "swing progress after which no reach starts", CRAWLSIM_REF(decision.reach_window_end)),
      number("decision", "touch_time", "s", 0.01, 5, "continuous contact on the mark that counts as reached", CRAWLSIM_REF(decision.touch_time)),
      number("decision", "rest_gap", "m", 0, 0.02, "a hand this close above the ground still rests on its mark (the touch time goes on)", CRAWLSIM_REF(decision.rest_gap)),
      number("decision", "reach_distance", "m", 0, 0.5, "max distance from the natural landing to a reachable mark", CRAWLSIM_REF(decision.reach_distance)),
      number("decision", "press_depth", "m", 0, 0.03, "IK aims the hand this far below the ground", CRAWLSIM_REF(decision.press_depth)),
      flag("decision", "freeze_on_touchdown", "on: at touchdown the discrete goal becomes its current output", CRAWLSIM_FLAG(decision.freeze_on_touchdown)),
      flag("decision", "anchor_stance", "on: from touchdown to swing the arm keeps the hand on its touchdown point (released at swing)", CRAWLSIM_FLAG(decision.anchor_stance)),
      flag("decision", "anchor_nominal", "on: the planted hand's IK uses the torso going straight on from touchdown; off: the measured torso", CRAWLSIM_FLAG(decision.anchor_nominal)),
      number("decision", "grip", "1", 0, 2, "fraction of the friction cone a hand planted on a mark may be pushed with by its shoulder (0: off)", CRAWLSIM_REF(decision.grip)),
      number("decision", "hover_hold", "N", 0, 100, "load below which a gripped hand is held where it last rested, by its arm's IK (0: off)", CRAWLSIM_REF(decision.hover_hold)),
      flag("decision", "swing_on_unload", "on: a reached hand whose load falls below decision.hover_hold in its stance's second half starts its arm's swing", CRAWLSIM_FLAG(decision.swing_on_unload)),
      number("decision", "anchor_lead", "1", 0, 2, "fraction of the discrete primitive's lag the planted hand's goal leads by", CRAWLSIM_REF(decision.anchor_lead)),
      flag("decision", "aim_at_ground", "on: IK aims at the mark on the ground; off: at the natural landing height", CRAWLSIM_FLAG(decision.aim_at_ground)),
      number("decision", "ik_tolerance", "m", 0, 0.05, "a target the joint ranges cannot meet is aimed at the closest posture if it puts the hand this near", CRAWLSIM_REF(decision.ik_tolerance)),
      number("decision", "reach_slack", "m", 0, 0.1, "targets this far beyond the arm's reach are aimed at full reach", CRAWLSIM_REF(decision.reach_slack)),
      flag("decision", "safety_check", "on: skip reaches whose predicted support polygon would not hold the centre of mass", CRAWLSIM_FLAG(decision.safety_check)),
      number("decision", "safety_margin", "m", -0.2, 0.2, "how far inside the support polygon the predicted centre of mass must stay", CRAWLSIM_REF(decision.safety_margin)),
      number("decision", "update_dt", "s", 0.001, 0.5, "time between IK goal updates", CRAWLSIM_REF(decision.update_dt)),
      flag("decision", "landing_calibration", "on: corrects IK aims by the landing error of natural steps", CRAWLSIM_FLAG(decision.landing_calibration)),
      number("decision", "calibration_gain", "1", 0, 1, "weight of the newest natural step in the landing correction", CRAWLSIM_REF(decision.calibration_gain)),
      flag("decision", "hold_through_stance", "on: keeps the hand on the mark through stance (Fig. 9)", CRAWLSIM_FLAG(decision.hold_through_stance)),
      flag("heading", "hold", "on: always steer to heading.target; off: only while the run has marks", CRAWLSIM_FLAG(heading.hold)),
      number("heading", "target", "deg", -180, 180, "heading to hold, relative to the start (> 0: left)", CRAWLSIM_REF(heading.target)),
      number("heading", "gain", "1/rad", 0, 10, "stride asymmetry per rad of heading error", CRAWLSIM_REF(heading.gain)),
      number("heading", "max_steer", "1", 0, 0.6, "bound on the legs' left/right stride asymmetry (fraction of the amplitude)", CRAWLSIM_REF(heading.max_steer)),
      number("heading", "max_steer_rate", "1/s", 0.01, 20, "how fast the stride asymmetry may change", CRAWLSIM_REF(heading.max_steer_rate)),
      number("heading", "filter_time", "s", 0.01, 5, "low-pass of the measured heading (the trot wobbles it within a cycle)", CRAWLSIM_REF(heading.filter_time)),
      flag("heading", "keep_prior", "on: heading.target is relative to the heading of the last gait cycle before the hold engaged, not the start's", CRAWLSIM_FLAG(heading.keep_prior)),
      flag("heading", "follow_marks", "on: while marks lie ahead, steer along the course they lay out instead of to heading.target", CRAWLSIM_FLAG(heading.follow_marks)),
      number("heading", "lookahead", "m", 0.1, 3, "distance ahead of the torso the course guide aims at", CRAWLSIM_REF(heading.lookahead)),
      number("heading", "follow_gain", "1/rad", 0, 10, "stride asymmetry per rad of heading error while the course guide steers", CRAWLSIM_REF(heading.follow_gain)),
      number("heading", "hip_sway", "rad", 0, 1, "hip abduction stride per unit of steer (turns the robot through the legs' sideways push)", CRAWLSIM_REF(heading.hip_sway)),
      number("heading", "flex_stride", "1", 0, 2, "hip flexion stride asymmetry per unit of steer (0: steer by hip_sway alone)", CRAWLSIM_REF(heading.flex_stride)),
      number("heading", "crab_gain", "rad/m", 0, 50, "the crab step's abduction sweep per m the torso lies beside the next mark's line (0: off)", CRAWLSIM_REF(heading.crab_gain)),
      number("heading", "crab_max", "rad", 0, 0.4, "bound on the crab step's abduction sweep", CRAWLSIM_REF(heading.crab_max)),
      number("heading", "crab_rate", "rad/s", 0.01, 20, "how fast the crab step may change", CRAWLSIM_REF(heading.crab_rate)),
      number("heading", "crab_legs", "1", 0, 2, "the legs' share of the crab step's sweep (the arms take 1)", CRAWLSIM_REF(heading.crab_legs)),
      number("heading", "crab_outward", "m", -0.1, 0.1, "how far outward of its hand's natural track the crab step puts the next mark", CRAWLSIM_REF(heading.crab_outward)),
      number("heading", "crab", "rad", -0.4, 0.4, "a crab step held by hand (> 0: to the left), whatever the course guide says (0: the guide's)", CRAWLSIM_REF(heading.crab)),
      flag("planner", "enabled", "on: shorten the strides before a mark so the chosen hand's natural landing meets it", CRAWLSIM_FLAG(planner.enabled)),
      number("planner", "horizon", "m", 0, 5, "distance ahead of the torso from which a mark is planned for", CRAWLSIM_REF(planner.horizon)),
      number("planner", "min_scale", "1", 0.3, 1, "lowest factor the planner puts on cpg.mu", CRAWLSIM_REF(planner.min_scale)),
      number("planner", "forward_reach", "m", -0.1, 0.1, "how far beyond a natural landing the reach is left to correct", CRAWLSIM_REF(planner.forward_reach)),
      number("planner", "back_reach", "m", 0, 0.2, "how far behind a natural landing the reach is left to take a mark", CRAWLSIM_REF(planner.back_reach)),
      number("planner", "aim_behind", "m", -0.1, 0.1, "how far beyond the mark the planned landing is aimed", CRAWLSIM_REF(planner.aim_behind)),
      number("planner", "max_rate", "1/s", 0.01, 10, "fastest change of the factor on cpg.mu", CRAWLSIM_REF(planner.max_rate)),
      flag("planner", "forecast", "on: each plan is corrected by the landings a copy of the run, crawled on with its factors, shows", CRAWLSIM_FLAG(planner.forecast)),
      number("planner", "replan_period", "s", 0, 5, "with the forecast, time between plans made between touchdowns (0: at touchdowns only)", CRAWLSIM_REF(planner.replan_period)),
      number("planner", "aim_gain", "1", 0, 1, "fraction of a reach's forward touchdown error in the forecast added to its aim (0: off)", CRAWLSIM_REF(planner.aim_gain)),
  };
  return specs;
}

#undef CRAWLSIM_REF
#undef CRAWLSIM_FLAG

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

// (ParamSpec's accessors are the registry's one way to a field, non-const ones: p is not changed.)
double getParamAsNumber(const ParamSpec& spec, const ControllerParams& p) {
  ControllerParams& q = const_cast<ControllerParams&>(p);
  return spec.isBoolean() ? (spec.flag(q) ? 1.0 : 0.0) : spec.ref(q);
}

bool getParamFlag(const ParamSpec& spec, const ControllerParams& p) {
  if (!spec.isBoolean()) throw std::logic_error(spec.fullName() + " is not a boolean");
  return spec.flag(const_cast<ControllerParams&>(p));
}

std::string formatParamValue(const ParamSpec& spec, const ControllerParams& p) {
  if (spec.isBoolean()) return getParamFlag(spec, p) ? "true" : "false";
  std::ostringstream s;
  s << getParamAsNumber(spec, p);
  return s.str();
}

bool sameParams(const ControllerParams& a, const ControllerParams& b) {
  for (const auto& spec : paramRegistry()) {
    // Bit for bit, as the crawl would see them (-0.0 and 0.0 differ; a NaN never gets in).
    const double x = getParamAsNumber(spec, a), y = getParamAsNumber(spec, b);
    if (std::memcmp(&x, &y, sizeof x) != 0) return false;
  }
  return true;
}

std::string checkParamValue(const ParamSpec& spec, double value) {
  std::ostringstream msg;
  if (spec.isBoolean()) {
    msg << spec.fullName() << " is a boolean: set it to true or false, not the number " << value;
    return msg.str();
  }
  if (!std::isfinite(value)) {
    msg << spec.fullName() << " must be a finite number in [" << spec.min << ", " << spec.max << "] " << spec.unit;
    return msg.str();
  }
  if (value < spec.min || value > spec.max) {
    msg << spec.fullName() << " = " << value << " is out of range [" << spec.min << ", " << spec.max << "] " << spec.unit;
    return msg.str();
  }
  return {};
}

std::string checkParamValue(const ParamSpec& spec, bool value) {
  if (spec.isBoolean()) return {};
  std::ostringstream msg;
  msg << spec.fullName() << " is a number in [" << spec.min << ", " << spec.max << "] " << spec.unit << ", not the boolean "
      << (value ? "true" : "false");
  return msg.str();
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

std::string setParam(ControllerParams& p, const ParamSpec& spec, bool value) {
  std::string err = checkParamValue(spec, value);
  if (!err.empty()) return err;
  spec.flag(p) = value;  // no relation involves a boolean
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
