#include "sim/Simulation.h"

#include <chrono>
#include <cmath>
#include <sstream>

namespace crawlsim {
namespace {
using Clock = std::chrono::steady_clock;
double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }
}  // namespace

Simulation::Simulation(const RobotModel& model, ControllerParams* params, const PhysicsOptions& physics)
    : model_(model), physics_(model, physics), controller_(model, params) {}

void Simulation::initialize() {
  physics_.initialize();
  controller_.reset(Cpg::trotStart(controller_.params().cpg, controller_.params().gait.start_amplitude));
  physics_.setCommand(controller_.getCommand());
  physics_.readSensors(sensors_);
  metrics_ = GaitMetrics{};
  metrics_.start(sensors_);
  timing_ = {};
}

void Simulation::step() {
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
  if (s.torso_position.z() > 2.0 || s.torso_position.z() < -0.5 || std::abs(s.torso_position.x()) > 100 ||
      std::abs(s.torso_position.y()) > 100)
    fail("torso flew off (position " + std::to_string(s.torso_position.x()) + ", " +
         std::to_string(s.torso_position.y()) + ", " + std::to_string(s.torso_position.z()) + " m)");
  if (s.torso_velocity.norm() > 20) fail("torso speed " + std::to_string(s.torso_velocity.norm()) + " m/s");
  for (int n = 0; n < kNumJoints; ++n)
    if (std::abs(s.qdot[n]) > 200) fail(std::string(kJointNames[n]) + " rate " + std::to_string(s.qdot[n]) + " rad/s");
  for (int n = 0; n < kNumJoints; ++n)
    if (!std::isfinite(controller_.getCommand().target[n])) fail(std::string(kJointNames[n]) + " target is NaN");
}

}  // namespace crawlsim
