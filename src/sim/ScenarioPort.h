#pragma once
// The one door of the scripting layer into a run: its marks, what its sensors and
// oscillators read, its metrics, the live parameters and the decision rules. bindings/
// reaches the simulation through this class only (tools/check_layers.py fails on an
// include of Simulation, Controller or DecisionLayer there), never by walking
// Simulation -> Controller -> DecisionLayer. Before a run is attached, marks wait here
// (pending) and enter the run when it is.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "control/Cpg.h"
#include "control/DecisionLayer.h"
#include "control/Mark.h"
#include "control/MarkIndex.h"
#include "control/Parameters.h"
#include "model/Limb.h"
#include "model/RobotSensors.h"
#include "sim/GaitMetrics.h"

namespace crawlsim {

class Simulation;

class ScenarioPort {
 public:
  explicit ScenarioPort(ControllerParams& params) : params_(params) {}

  // The run from now on (nullptr: none). The pending marks enter it, in their order.
  void attach(Simulation* sim);
  bool isRunning() const { return sim_ != nullptr; }
  double getTime() const;  // simulated s; 0 before the run
  double getStepSize() const;  // s, the physics step (while running only)

  // --- Marks: the run's (the decision layer's) once running, else the pending ones. ---
  const std::vector<Mark>& getMarks() const;
  const std::vector<Mark>& getPendingMarks() const { return pending_; }
  const Mark* findMark(const std::string& id) const;  // nullptr if none; O(1) (MarkIndex)
  void addMark(const Mark& m);
  // A pending mark is dropped; a mark of the run becomes inactive. false if no such id.
  bool removeMark(const std::string& id);

  // --- Sensors and oscillators (while running only: std::logic_error before). ---
  const RobotSensors& getSensors() const;
  const OscillatorState& getOscillator(Limb l) const;
  bool isInStance(Limb l) const { return Cpg::inStance(getOscillator(l)); }
  double calcPhase(Limb l) const;
  // One actuated joint (0 .. kNumJoints - 1, model/Limb.h's kJointNames): the servo's
  // commanded angle, the measured angle, and the command's rhythmic and discrete parts (rad).
  struct JointReading {
    double target = 0, angle = 0, rhythmic = 0, discrete = 0;
  };
  JointReading readJoint(int joint) const;

  // --- Metrics (while running only). ---
  const GaitMetrics& getMetrics() const;

  // --- Live parameters (the run's, and before it the ones it will start with). ---
  ControllerParams& updParams() { return params_; }

  // --- Natural landings: where a plain crawl of this scenario puts a hand. ---
  // The plain crawl (the scenario's model and step, the given parameters, no marks) is the
  // session's to run: it returns the touchdowns up to until_s.
  using PlainCrawl = std::function<std::vector<Touchdown>(const ControllerParams& params, double until_s)>;
  void setPlainCrawl(PlainCrawl run) { plain_crawl_ = std::move(run), plain_until_ = -1; }
  // The first touchdown of `limb` ("left_arm", "right_arm") after after_s in a plain crawl
  // with the parameters as set now; nullopt if none within kNaturalLandingWindow after it.
  // One crawl serves every call with the same parameters (a later one runs it longer).
  std::optional<Touchdown> findNaturalLanding(const std::string& limb, double after_s);
  static constexpr double kNaturalLandingWindow = 3.0;  // s: three cycles of the crawl

  // --- Decision rules (while running only). ---
  const DecisionRules& getRules() const;
  DecisionRules& updRules();
  // The rules as replaced act on the run alone (DecisionLayer::declareRulesPure).
  void declareRulesPure();
  // What a rule may compute with: the arm's swing progress 0..1 (negative in stance).
  double calcSwingProgress(const DecisionLayer::Context& ctx, Hand h) const;

 private:
  const Simulation& running() const;
  Simulation& running();

  ControllerParams& params_;
  Simulation* sim_ = nullptr;
  std::vector<Mark> pending_;
  mutable MarkIndex pending_index_;  // ids of pending_ (synced lazily)
  PlainCrawl plain_crawl_;
  std::vector<Touchdown> plain_touchdowns_;  // of the last plain crawl, run until plain_until_
  ControllerParams plain_params_{};
  double plain_until_ = -1;
};

}  // namespace crawlsim
