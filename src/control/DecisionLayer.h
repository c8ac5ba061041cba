#pragma once
// The decision layer (paper Fig. 2, section IV): switches the arms' discrete primitives on
// and off. Its rules are one struct (DecisionRules) so a scenario can replace each
// (issue: scriptable rules); the defaults are what the paper specifies.
#include <array>
#include <functional>
#include <optional>
#include <utility>
#include <vector>

#include "control/ArmKinematics.h"
#include "control/Cpg.h"
#include "control/Mark.h"
#include "control/MarkIndex.h"
#include "control/HandContactEdges.h"
#include "control/Parameters.h"
#include "control/SupportPolygon.h"
#include "model/RobotSensors.h"

namespace crawlsim {

// What the decision layer asks of one arm's three discrete primitives.
struct ArmGoal {
  bool active = false;
  double flex = 0, abd = 0, elbow = 0;
};

class DecisionLayer {
 public:
  enum class TaskPhase { Idle, Swing, Contact, Holding };
  struct HandTask {
    int mark = -1;             // index in marks(), -1 when idle
    TaskPhase phase = TaskPhase::Idle;
    double contact_time = 0;
    double next_update = 0;
    bool touched = false;
    double max_on_time = 0;    // longest unbroken contact on the mark so far
    bool left_mark = false;    // was on the mark, then in contact outside it
    Eigen::Vector2d anchor = Eigen::Vector2d::Zero();  // ground point where the hand touched down
    // Anchored goal's last raw value and its low-passed rate (the lead that cancels the
    // primitive's lag behind a moving goal).
    Eigen::Vector3d anchor_goal = Eigen::Vector3d::Zero(), anchor_rate = Eigen::Vector3d::Zero();
    double anchor_t = -1;
    // Torso at touchdown: the nominal frame (straight on at the smoothed velocity, the
    // touchdown's yaw) the planted hand's IK is solved in when decision.anchor_nominal = 1.
    Eigen::Vector3d anchor_p0 = Eigen::Vector3d::Zero();
    double anchor_yaw0 = 0, anchor_t0 = 0;
    ArmGoal goal;
  };
  // Everything the rules may look at.
  struct Context {
    double t = 0;
    const RobotSensors* sensors = nullptr;
    const CpgState* cpg_state = nullptr;
    const Cpg* cpg = nullptr;
    std::array<std::array<double, 3>, 2> discrete_u{};  // arms' discrete outputs (flex, abd, elbow)
    std::array<std::array<double, 3>, 2> rhythmic{};    // arms' rhythmic targets now (flex, abd, elbow)
    // The layer running the rules (set by update()): the default rules read it, never a
    // captured pointer, so a copied layer (a run's snapshot) runs its own state.
    const DecisionLayer* layer = nullptr;
    // s, the step the CPG is advanced by (the control step): the stance-onset prediction's
    // copy integrates at it, reusing its last integration (StanceOnsetPredictor). 0: 2 ms.
    double step = 0;
    // Where the hands' contacts began at this step (the controller's HandContactDetector);
    // none when null.
    const HandContactEdges* edges = nullptr;
    double crab = 0;  // rad, the crab step's sweep (CrabStep.h): the arms' abduction targets move with it
  };

  DecisionLayer(const RobotModel& model, const ControllerParams* params);

  void reset();
  int addMark(const Mark& m);
  bool removeMark(const std::string& id);
  std::vector<Mark>& marks() { return marks_; }
  const std::vector<Mark>& marks() const { return marks_; }
  // Index in marks() of the mark with this id, -1 if none; O(1) (MarkIndex).
  int findMark(const std::string& id) const;
  // Appends to `out`, ascending, the indices in marks() of the marks within r of (x, y),
  // from the spatial index: what a layer looking at marks near the robot reads (a course's
  // far marks cost it nothing).
  void findMarksNear(double x, double y, double r, std::vector<int>& out) const;

  // Runs the rules after the primitives advanced by dt to ctx.t.
  void update(const Context& ctx, double dt);

  const ArmGoal& getGoal(Hand h) const { return tasks_[static_cast<int>(h)].goal; }
  const HandTask& getTask(Hand h) const { return tasks_[static_cast<int>(h)]; }
  // Events since the last call.
  std::vector<ReachEvent> takeEvents();

  // --- The rules (replaceable as one struct, DecisionRules). ---
  struct Rules {
    // May a reach start now for this hand? Default: swing, inside the reach window.
    std::function<bool(const Context&, Hand)> canStartReach;
    // Which hand takes mark m? Default: the one the mark names, else the closest hand.
    std::function<Hand(const Context&, const Mark&)> chooseHand;
    // Is mark m reachable by hand h now? Default: IK solvable and within reach_distance of
    // where the rhythmic movement alone would put the hand at the next stance onset, and
    // not waiting for a later landing the step planner gave it (isPlannedForLaterLanding).
    std::function<bool(const Context&, const Mark&, Hand)> isReachable;
    // Release the goal now? Default: after the touch time, or at swing when holding.
    std::function<bool(const Context&, const Mark&, Hand, const HandTask&)> shouldRelease;
    // false (the paper): shouldRelease is consulted only once the mark is reached. A
    // replaced rule may release earlier (the mark then stays unreached).
    bool release_before_reached = false;
  };
  const Rules& getRules() const { return rules_; }
  // Replacing a rule makes the rules impure until declared pure again: a replaced rule may
  // act outside the run (a script's counter, a test's tally), so the run is not branched
  // to forecast landings (StepPlanner's forecast) unless whoever replaced them says they
  // act on the run alone (the scripting layer's wrappers while no Lua rule is set).
  Rules& updRules() { return rules_pure_ = false, rules_; }
  void setRules(Rules rules) { rules_pure_ = false, rules_ = std::move(rules); }
  void declareRulesPure() { rules_pure_ = true; }
  bool areRulesPure() const { return rules_pure_; }

  // Shared computations, public for rules and tests.
  // Torso-frame IK target of a mark (hand centre press_depth below the surface), seen
  // from the torso pose predicted at the hand's next stance onset (or the current pose).
  // corrected: the mark moved by its aim correction (Mark::aim_dx/dy), as the reach's goal
  // aims; the judgements (is the mark within the arm's reach?) use the mark itself.
  Eigen::Vector3d calcMarkInTorso(const Context& ctx, const Mark& m, Hand h, bool predicted = true, bool corrected = false) const;
  // Next stance onset of an arm's oscillator (cached for the current update).
  const Cpg::StanceOnset& stanceOnset(const Context& ctx, Hand h) const;
  // Torso position at that onset: now + smoothed ground velocity x time to onset.
  Eigen::Vector3d predictTorsoPosition(const Context& ctx, Hand h) const;
  // World position of the hand at the next stance onset with the rhythmic movement alone.
  Eigen::Vector3d predictNaturalLanding(const Context& ctx, Hand h) const;
  // Swing progress 0..1 of an arm (negative in stance).
  double calcSwingProgress(const Context& ctx, Hand h) const;
  // Rhythmic shoulder flexion at the next stance onset.
  double predictRhythmicFlexAtStanceOnset(const Context& ctx, Hand h) const;
  // The arm oscillator's x at its next stance onset (-mu when none is predicted).
  double predictArmXAtStanceOnset(const Context& ctx, Hand h) const;
  const ArmGeometry& arm(Hand h) const { return arms_[static_cast<int>(h)]; }
  // solveArmIk, tolerating targets up to decision.reach_slack beyond the arm's reach.
  ArmIkResult solveReachIk(Hand h, const Eigen::Vector3d& target) const;
  // How far from the torso's ground point a mark a scan of hand h judges can lie (a bound:
  // the landing's farthest plus the judge radius); none within it: no prediction.
  double calcCandidateRadius(const Context& ctx, Hand h) const;
  // The judge radius: a scan judges the marks within it of the predicted landing + bias.
  double calcJudgeRadius() const;
  // The step planner takes mark m with a later landing of hand h (Mark::planned_landing > 1)
  // and m lies ahead of this landing by more than planner.forward_reach: the default
  // isReachable lets it wait for that landing.
  bool isPlannedForLaterLanding(const Context& ctx, const Mark& m, Hand h) const;
  // Where the rhythm alone would land hand h, with that calibration (world x, y): the
  // natural landing a reach corrects from (this step's scan's when it made one).
  Eigen::Vector2d calcCalibratedLanding(const Context& ctx, Hand h) const;
  // Calibrated landing error of natural steps at the current swing progress.
  Eigen::Vector2d getLandingBias(const Context& ctx, Hand h) const;

  // The reach safety check (paper section V: a ZMP criterion could tell whether a reach is
  // safe). For a crawl at ~0.3 m/s the accelerations are small next to g, so the ZMP is
  // the centre of mass's ground projection. After hand h lands on the mark, the other hand
  // swings: until it comes down again, the robot stands on the mark and the knees. The
  // margin is how far inside that polygon the COM, carried on at the smoothed torso
  // velocity, lies at the other hand's next stance onset.
  struct ReachSupport {
    double margin = 0;               // m, > 0 inside (calcSupportMargin)
    Point2 com = Point2::Zero();     // predicted COM projection
    std::vector<Point2> polygon;     // counter-clockwise support polygon
    double horizon = 0;              // s from now to the other hand's stance onset
  };
  ReachSupport calcReachSupport(const Context& ctx, const Mark& m, Hand h) const;

 private:
  void startReach(const Context& ctx, Hand h, int markIndex, const std::string& detail);
  void updateGoal(const Context& ctx, Hand h, bool holding);
  // Planted hand: the goal that keeps it on its touchdown point from the current torso pose.
  void updateAnchorGoal(const Context& ctx, Hand h);
  // For the miss reason: the closest the hand's predicted natural landing came to m.
  void trackClosestLanding(const Context& ctx, Mark& m, Hand h);
  // Marks left behind unreached: "missed" event with the reason.
  void updatePassedMarks(const Context& ctx);
  void release(const Context& ctx, Hand h, const char* why);
  void emit(ReachEvent::Kind k, double t, const Mark& m, Hand h, double err = 0, std::string detail = {});

  const RobotModel* model_;  // a pointer, not a reference: the controller is copy-assignable (run snapshots)
  const ControllerParams* p_;
  std::array<ArmGeometry, 2> arms_;
  std::array<double, 2> max_reach_{};  // calcArmMaxReach of each arm
  std::array<HandTask, 2> tasks_;
  std::array<bool, 2> was_stance_{};
  // Landing calibration: where natural steps landed minus where they were predicted, per
  // tenth of swing progress (torso roll, pitch and height at touchdown are not those of
  // the moment of prediction, and the error shrinks as swing goes on).
  static constexpr int kBins = 10;
  using BinArray = std::array<Eigen::Vector2d, kBins>;
  std::array<BinArray, 2> landing_bias_{};
  std::array<BinArray, 2> pending_prediction_{};
  std::array<std::array<bool, kBins>, 2> pending_valid_{};
  std::array<std::array<double, kBins>, 2> pending_crab_{};  // the crab step's sweep when each prediction was made
  std::array<std::array<int, kBins>, 2> calibrated_steps_{};
  std::array<std::vector<int>, 2> refused_this_swing_{};  // marks the safety check refused
  static int progressBin(double progress);
  Eigen::Vector3d velocity_avg_ = Eigen::Vector3d::Zero();  // torso ground velocity, low-passed
  mutable std::array<Cpg::StanceOnset, 2> onset_cache_{};
  mutable std::array<double, 2> onset_cache_t_{{-1, -1}};
  mutable StanceOnsetPredictor onset_predictor_;
  // The marks a scan judges: within calcJudgeRadius() of the hand's predicted landing,
  // ascending (the order of a scan of all marks: ties go to the earlier mark as before).
  const std::vector<int>& findCandidates(const Context& ctx, Hand h);
  std::vector<Mark> marks_;
  mutable MarkIndex mark_index_;  // synced lazily with marks_ (marks() may append)
  MarkFront passed_front_;        // marks still to be passed (updatePassedMarks)
  std::vector<int> passed_now_;
  std::vector<int> candidates_;
  std::array<Eigen::Vector2d, 2> scan_landing_{};  // findCandidates' landing + bias, per hand at scan_t_
  std::array<double, 2> scan_t_{{-1, -1}};
  std::array<int, 2> live_witness_{{-1, -1}};  // findCandidates: a mark last found live near the hand, or -1
  std::vector<ReachEvent> events_;
  Rules rules_;
  bool rules_pure_ = true;  // the defaults
};

// The decision layer's replaceable rules: canStartReach, chooseHand, isReachable,
// shouldRelease, release_before_reached.
using DecisionRules = DecisionLayer::Rules;

}  // namespace crawlsim
