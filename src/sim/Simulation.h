#pragma once
// One run's data (MuJoCo's mjData habit): the physics, the controller and the metrics,
// advanced together one fixed step at a time. The model and parameters live outside.
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "control/Controller.h"
#include "physics/CrawlerSystem.h"
#include "sim/GaitMetrics.h"

namespace crawlsim {

// The simulation cannot go on (NaN, blow-up, Simbody failure). what() says when and why.
class SimulationDiverged : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Simulation;

// Everything one run changes, copied (Simulation::saveState) and put back
// (restoreState): a run can be reset, or branched from time t.
struct SimulationSnapshot {
  PhysicsSnapshot physics;
  Controller controller;  // CPG and primitive states, decision tasks, marks, calibration
  ControllerParams params;  // live parameters as they were
  RobotSensors sensors;
  GaitMetrics metrics;
};

class Simulation {
 public:
  Simulation(const RobotModel& model, ControllerParams* params, const PhysicsOptions& physics);

  // Back to t = 0: crawl posture, CPG at the trot start, marks pending.
  void initialize();
  // One physics step and one controller step. Throws SimulationDiverged.
  void step();

  double getTime() const { return sensors_.time; }
  long getStepCount() const { return physics_.getStepCount(); }

  SimulationSnapshot saveState() const;
  void restoreState(const SimulationSnapshot& snapshot);
  double getStepSize() const { return physics_.getOptions().step; }
  const RobotSensors& getSensors() const { return sensors_; }
  Controller& controller() { return controller_; }
  const Controller& controller() const { return controller_; }
  CrawlerSystem& physics() { return physics_; }
  const GaitMetrics& metrics() const { return metrics_; }
  const RobotModel& model() const { return model_; }
  // Mobilities of the multibody (summary.json model.dof).
  int physicsDof() const { return physics_.getNumMobilities(); }

  // Wall-clock split of the last steps, for the benchmark (never in logs or tests).
  struct Timing {
    double dynamics_s = 0, controller_s = 0;
    long steps = 0;
  };
  const Timing& timing() const { return timing_; }

 private:
  void checkSanity() const;
  void advance();  // one physics and controller step, no forecast
  // The step planner's forecast: the run branched here, crawled on with the plan's factors
  // until both hands have landed twice (at most kForecastHorizon), and put back.
  void forecastLandings();

  const RobotModel& model_;
  ControllerParams* params_;
  CrawlerSystem physics_;
  Controller controller_;
  RobotSensors sensors_;
  GaitMetrics metrics_;
  Timing timing_;
  double start_height_ = 0;  // torso height at t = 0 (the divergence check)
  std::vector<StepPlanner::ForecastTouchdown> touchdowns_;  // forecastLandings' scratch
};

}  // namespace crawlsim
