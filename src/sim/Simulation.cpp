#include "sim/Simulation.h"

#include <chrono>
#include <cmath>
#include <sstream>

namespace crawlsim {
namespace {
// s of the copy a forecast may crawl: both hands land twice in ~2 s (a cycle is ~1 s).
constexpr double kForecastHorizon = 2.5;
using Clock = std::chrono::steady_clock;
double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }
}  // namespace

Simulation::Simulation(const RobotModel& model, ControllerParams* params, const PhysicsOptions& physics)
    : model_(model), params_(params), physics_(model, physics), controller_(model, params) {}

SimulationSnapshot Simulation::saveState() const {
  return SimulationSnapshot{physics_.saveState(), controller_, *params_, sensors_, metrics_};
}

void Simulation::restoreState(const SimulationSnapshot& snap) {
  physics_.restoreState(snap.physics);
  controller_ = snap.controller;
  *params_ = snap.params;
  sensors_ = snap.sensors;
  metrics_ = snap.metrics;
}

void Simulation::initialize() {
  physics_.initialize();
  controller_.reset(Cpg::trotStart(controller_.params().cpg, controller_.params().gait.start_amplitude));
  physics_.setCommand(controller_.getCommand());
  physics_.readSensors(sensors_);
  start_height_ = sensors_.torso_position.z();
  metrics_ = GaitMetrics{};
  metrics_.start(sensors_);
  timing_ = {};
}

void Simulation::step() {
  advance();
  StepPlanner& planner = controller_.updPlanner();
  if (!planner.wantsForecast()) return;
  if (!controller_.decision().areRulesPure()) {
    planner.dropForecast();  // a replaced rule may act outside the run: no branch
    return;
  }
  forecastLandings();
}

void Simulation::forecastLandings() {
  const SimulationSnapshot snap = saveState();
  const Timing timing = timing_;
  controller_.updPlanner().beginForecast();
  const long steps = std::lround(kForecastHorizon / physics_.getOptions().step);
  StepPlanner::ForecastLandings seen;
  const double branchedAt = sensors_.time;
  try {
    for (long k = 0; k < steps && !controller_.planner().isForecastDone(); ++k) advance();
    seen = controller_.planner().getForecastLandings();
  } catch (const SimulationDiverged&) {
    seen = controller_.planner().getForecastLandings();  // what it saw before the copy failed
  }
  // The reaches that touched down in the branch (a mark's first touchdown is stamped then).
  touchdowns_.clear();
  const auto& marks = controller_.decision().marks();
  for (std::size_t i = 0; i < marks.size(); ++i)
    if (marks[i].touchdown_s && *marks[i].touchdown_s > branchedAt) touchdowns_.push_back({i, {marks[i].touchdown_x, marks[i].touchdown_y}});
  restoreState(snap);
  controller_.planner().correctReachAims(controller_.decision().marks(), touchdowns_);
  timing_ = timing;  // the benchmark times the run's own steps
  controller_.updPlanner().setForecast(seen);
}

void Simulation::advance() {
  const double h = physics_.getOptions().step;
  const auto t0 = Clock::now();
  try {
    physics_.step();
    physics_.readSensors(sensors_);
  } catch (const std::exception& e) {
    std::ostringstream msg;
    msg << "at t=" << sensors_.time << " s the integrator failed: " << e.what();
    throw SimulationDiverged(msg.str());
  }
  const auto t1 = Clock::now();
  checkSanity();
  controller_.advance(h, sensors_);
  physics_.setCommand(controller_.getCommand());
  metrics_.add(sensors_, h);
  const auto t2 = Clock::now();
  timing_.dynamics_s += seconds(t1 - t0);
  timing_.controller_s += seconds(t2 - t1);
  timing_.steps++;
}

// What "diverged" means: the state is no longer a robot on the ground. Never how far it
// crawled (a long course is fine).
namespace {
// Standing height of the robot (torso + thigh + shank): a torso that far above its start,
// or that far below the ground, has left the contact model's world.
double bodyHeight(const RobotModel& m) {
  return m.torso.shoulder_height + m.torso.hip_depth + m.thigh.length + m.shank.length;
}
// A crawl moves the torso at ~0.3 m/s; 20 m/s only comes from an integrator blow-up.
constexpr double kMaxTorsoSpeed = 20;  // m/s
// Servo-limited joints swing at a few rad/s; 200 rad/s is a stiff force gone unstable.
constexpr double kMaxJointRate = 200;  // rad/s
}  // namespace

void Simulation::checkSanity() const {
  const auto& s = sensors_;
  auto fail = [&](const std::string& what) {
    std::ostringstream msg;
    msg << "at t=" << s.time << " s the simulation diverged: " << what;
    throw SimulationDiverged(msg.str());
  };
  if (!s.torso_position.allFinite() || !s.torso_rotation.allFinite()) fail("torso pose is NaN");
  for (int n = 0; n < kNumJoints; ++n)
    if (!std::isfinite(s.q[n]) || !std::isfinite(s.qdot[n]))
      fail(std::string(kJointNames[n]) + " angle or rate is NaN");
  const double height = bodyHeight(model_);
  if (s.torso_position.z() > start_height_ + height || s.torso_position.z() < -height)
    fail("torso left the ground by more than a body height (" + std::to_string(height) + " m): position " +
         std::to_string(s.torso_position.x()) + ", " + std::to_string(s.torso_position.y()) + ", " +
         std::to_string(s.torso_position.z()) + " m");
  if (s.torso_velocity.norm() > kMaxTorsoSpeed) fail("torso speed " + std::to_string(s.torso_velocity.norm()) + " m/s");
  for (int n = 0; n < kNumJoints; ++n)
    if (std::abs(s.qdot[n]) > kMaxJointRate) fail(std::string(kJointNames[n]) + " rate " + std::to_string(s.qdot[n]) + " rad/s");
  for (int n = 0; n < kNumJoints; ++n)
    if (!std::isfinite(controller_.getCommand().target[n])) fail(std::string(kJointNames[n]) + " target is NaN");
}

}  // namespace crawlsim
