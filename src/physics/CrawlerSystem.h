#pragma once
// The Simbody multibody crawler: owns the MultibodySystem, its forces (servos, joint stops,
// ground contact) and the fixed-step integrator. Simbody stays behind this pimpl so that
// the rest of crawlsim compiles without its headers.
#include <memory>
#include <string>

#include "model/RobotModel.h"
#include "model/RobotSensors.h"

namespace crawlsim {

// How a step is taken: scenario{ integrator = } by these names (bench/RESULTS.md measures
// each). The default is ImplicitContact at 3 ms (issue 14); a scenario's default is
// params/ScenarioOptions.cpp's table, which a test keeps equal to PhysicsOptions{}.
enum class Integrator {
  // Simbody's SemiExplicitEulerIntegrator driven by stepTo(): explicit forces, so every
  // damper needs c h / m < 2 (2 ms with the model's contact and servo damping).
  SemiExplicitEuler,
  // LinearlyImplicitEuler: semi-explicit Euler without the ODE bookkeeping, the damping of
  // contact (normal, sticking friction), servos and stops taken at the end of the step.
  ImplicitDamping,
  // The same, their stiffness too (contact and friction springs, servo P gains, stops).
  ImplicitSpringDamper,
  // ImplicitSpringDamper but the servos' P gains explicit (evaluated at the step's start):
  // the implicit P gain is what makes the 4-5 ms gait drift (bench/RESULTS.md: at 5 ms the
  // hands land 8.3 cm (mean) off the same integrator's 0.2 ms run, 1.9 cm with it explicit).
  // The default (issue 14): at 3 ms its 10 s travel is within 1 % of a 0.2 ms run.
  ImplicitContact,
};
// "semi-explicit-euler", "implicit-damping", "implicit-spring-damper", "implicit-contact".
const char* getIntegratorName(Integrator integrator);
// False if `name` is none of them.
bool parseIntegrator(const std::string& name, Integrator& out);

struct PhysicsOptions {
  double step = 0.003;            // s, fixed step (bench/RESULTS.md: the largest within 1 % of 0.2 ms)
  Integrator integrator = Integrator::ImplicitContact;
  double stop_stiffness = 300;    // N·m/rad, joint-limit stops
  // s/rad, Hunt-Crossley dissipation of the stops. Its damping k d p grows with the
  // penetration p: at 2 ms, 0.5 made the elbow chatter on its stop at the torque limit
  // (c h / I = 2.1 > 2 for the explicit step) and 0.3 diverged; 0.2 settles.
  double stop_dissipation = 0.2;
  double start_clearance = 0.002; // m between the lowest contact sphere and the ground at t=0
};

// Everything the physics carries from one step to the next: the Simbody State, which holds
// the held servo command and the friction springs' stretch as discrete variables (the step
// count is its time over the step). Opaque (Simbody stays behind the pimpl) and immutable,
// so copies are cheap.
class PhysicsSnapshot {
 public:
  struct Data;
  PhysicsSnapshot() = default;
  explicit PhysicsSnapshot(std::shared_ptr<const Data> data) : data_(std::move(data)) {}
  bool empty() const { return data_ == nullptr; }
  const Data& getData() const { return *data_; }

 private:
  std::shared_ptr<const Data> data_;
};

class CrawlerSystem {
 public:
  CrawlerSystem(const RobotModel& model, const PhysicsOptions& options);
  ~CrawlerSystem();
  CrawlerSystem(const CrawlerSystem&) = delete;
  CrawlerSystem& operator=(const CrawlerSystem&) = delete;

  // Puts the robot in its crawl posture, torso pitched so that hands and knees are level,
  // `start_clearance` above the ground, at rest, at t = 0.
  // `first_command` is the servo set point of the first step (default: the posture).
  void initialize();
  void initialize(const JointCommand& first_command);

  // The servo set points used from now on (held over the next steps; kept in the State).
  // With Simbody's integrator (SemiExplicitEuler) a command set before the first step acts
  // from the second on: the integrator took the first step's accelerations in initialize(),
  // with first_command.
  void setCommand(const JointCommand& command);

  // One integrator step of options().step. Throws std::runtime_error if Simbody fails.
  void step();

  double getTime() const;
  // Steps since initialize() (time = steps x step, no drift).
  long getStepCount() const;

  // The run's physical state now / put back: stepping on from a restored snapshot gives
  // the same numbers as stepping on from where it was taken.
  PhysicsSnapshot saveState() const;
  void restoreState(const PhysicsSnapshot& snapshot);
  // Reads the current state (realized to Velocity) into `out`.
  void readSensors(RobotSensors& out) const;
  // The posture angles the robot started from.
  const JointCommand& getInitialCommand() const;

  // Total mechanical energy (kinetic + gravity + contact springs), for tests.
  double calcEnergy() const;
  double calcKineticEnergy() const;
  int getNumMobilities() const;

  const RobotModel& getModel() const;
  const PhysicsOptions& getOptions() const;

  struct Impl;

 private:
  friend class CrawlerVisualizer;         // draws the Simbody system (physics layer)
  friend struct CrawlerSystemTestAccess;  // oracle tests compare with Simbody's own results
  std::unique_ptr<Impl> impl_;
};

}  // namespace crawlsim
