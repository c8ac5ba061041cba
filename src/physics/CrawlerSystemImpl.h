#pragma once
// Simbody side of CrawlerSystem: include only from physics/*.cpp and viz code.
#include <Simbody.h>

#include <array>
#include <vector>

#include "physics/CrawlerSystem.h"
#include "physics/LinearlyImplicitEuler.h"

namespace crawlsim {

// A contact sphere fixed on a body.
struct SphereSite {
  SimTK::MobilizedBodyIndex body;
  SimTK::Vec3 station;  // centre in the body frame
  double radius = 0;
  double friction = 0;  // Coulomb coefficient against the ground
};

// Sphere against the ground plane z = 0: linear spring-damper normal force clamped at
// zero; friction a stick-slip tangential spring-damper capped at the Coulomb force (or
// regularised Coulomb when contact.tangential_stiffness = 0). One function used by the
// force and the sensors.
struct SphereContact {
  bool touching = false;
  double depth = 0, normal_force = 0;
  SimTK::Vec3 point{0}, force{0};  // point on the ground plane; total force on the sphere
  SimTK::Vec3 slip_velocity{0};    // tangential velocity of the body point at the contact
  bool pressing = false;           // normal force > 0 (not clamped): its damping acts
  bool sticking = false;           // friction below the Coulomb cap: its spring and damper act
};
// `stretch` is the tangential spring's elongation (ground x, y) for stick-slip friction.
SphereContact evalSphereContact(const SimTK::SimbodyMatterSubsystem& matter, const SimTK::State& s,
                                const SphereSite& site, const ContactSpec& spec, const SimTK::Vec3& stretch);

// The palm's resistance to a planted ball hand turning against the ground (models with
// contact.palm_length > 0): a stick-slip angular spring-damper on the hand's horizontal turn
// since touchdown, k = tangential_stiffness r^2 and c = tangential_dissipation r^2 (the pad's
// tangential spring at the ball's rim), capped at palm_length / 2 x the normal force.
struct PalmTorque {
  SimTK::Vec3 torque{0};   // on the hand's body, ground frame (z = 0)
  SimTK::Vec3 turn_rate{0};  // the hand's angular velocity about the ground's x and y
  double stiffness = 0, damping = 0;
  bool sticking = false;   // below the cap: its spring and damper act
};
PalmTorque evalPalmTorque(const SimTK::SimbodyMatterSubsystem& matter, const SimTK::State& s, const SphereSite& site,
                          const ContactSpec& spec, const SphereContact& contact, const SimTK::Vec3& turn);

// Where actuated joint n lives in the multibody: crawler angle = sign * (q - offset) of
// coordinate `coordinate` of `body` (the hand-made model: sign 1, offset 0, exactly q).
struct JointSlot {
  SimTK::MobilizedBodyIndex body;
  int coordinate = 0;
  double sign = 1, offset = 0;
};

struct CrawlerSystem::Impl {
  explicit Impl(const RobotModel& model, const PhysicsOptions& opt);
  void buildHandMade();
  void buildFromUrdf(const UrdfCrawlerSpec& spec);

  RobotModel model;
  PhysicsOptions options;
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter;
  SimTK::GeneralForceSubsystem forces;
  SimTK::MobilizedBody::Free torso;
  std::array<SimTK::MobilizedBody, kNumLimbs> proximal;  // upper arms, thighs
  std::array<SimTK::MobilizedBody, kNumLimbs> distal;    // forearms, shanks
  std::array<SimTK::MobilizedBody, 2> hand;             // with a palm: each hand's body on its wrist
  std::array<JointSlot, kNumJoints> slots;
  // The torso frame on the torso body (a URDF robot's root link); identity for the hand-made.
  bool torso_is_body_frame = true;
  SimTK::Transform X_BT;
  std::array<SphereSite, kNumContactSites> sites;
  // What the physics carries from step to step besides q and u lives in the State, as
  // discrete variables of the force subsystem (each invalidates Stage::Dynamics, whose forces
  // read it), so a copy of the State is the whole physical state of a run:
  // - the held servo command: set between steps (sample and hold), read by the servo force;
  // - the first step's command (read instead at t = 0): Simbody's integrator took the first
  //   step's accelerations in initialize(), from initialize()'s first_command, so a command
  //   set before the first step acts from the second step on; the implicit integrator
  //   evaluates the first step's forces at its start, with the command set by then;
  // - the friction springs' stretch: updated at each step's end from the step's slip, held
  //   during the step; zero while a sphere is off the ground.
  // Allocated by the two force elements' realizeTopology().
  using Stretch = std::array<SimTK::Vec3, kNumContactSites>;
  SimTK::DiscreteVariableIndex command_var, first_command_var, stretch_var;
  // With a palm: each hand's turn about the ground's x and y since touchdown (its angular
  // spring's stretch), held and updated like the friction springs' stretch.
  using PalmTurn = std::array<SimTK::Vec3, 2>;
  SimTK::DiscreteVariableIndex palm_turn_var;
  const PalmTurn& getPalmTurn(const SimTK::State& s) const;
  void setPalmTurn(SimTK::State& s, const PalmTurn& t) const;
  // The command the servos hold over the step starting at s (the first step's at t = 0).
  const JointCommand& getHeldCommand(const SimTK::State& s) const;
  const JointCommand& getCommand(const SimTK::State& s) const;  // the held command variable
  void setCommand(SimTK::State& s, const JointCommand& c) const;
  void setFirstCommand(SimTK::State& s, const JointCommand& c) const;
  const Stretch& getStretch(const SimTK::State& s) const;
  void setStretch(SimTK::State& s, const Stretch& st) const;
  void updateFrictionState(double h);
  JointCommand initial_command;
  SimTK::State state;
  long steps = 0;  // steps since initialize(): time = steps * step, no drift
  // Exactly one of the two steps the state: Simbody's integrator (Integrator::
  // SemiExplicitEuler; it owns the state) or the linearly implicit Euler (on `state`).
  std::unique_ptr<SimTK::SemiExplicitEulerIntegrator> integrator;
  std::unique_ptr<LinearlyImplicitEuler> implicit;
  const SimTK::State& getState() const { return integrator ? integrator->getState() : state; }
  // The state the next step starts from, to change between steps (Simbody's integrator
  // takes each step's accelerations from it at the step's start).
  SimTK::State& updState() { return integrator ? integrator->updAdvancedState() : state; }
  // The applied forces (gravity, joints, contact) and their derivatives, for `implicit`.
  void calcForces(const SimTK::State& s, SimTK::Vector& mobility, SimTK::Vector_<SimTK::SpatialVec>& body,
                  ForceJacobians& jac) const;

  // Mobilized body and coordinate of actuated joint n.
  const SimTK::MobilizedBody& jointBody(int n) const;
  int jointCoordinate(int n) const;
  // Joint n's crawler angle and rate, and the crawler torque applied to it.
  double getJointAngle(const SimTK::State& s, int n) const;
  double getJointRate(const SimTK::State& s, int n) const;
  void setJointAngle(SimTK::State& s, int n, double angle) const;
  void applyJointTorque(const SimTK::State& s, int n, double tau, SimTK::Vector& mobility) const;
  // The torso frame in Ground, and the torso body pose that puts it at X_GT.
  SimTK::Transform getTorsoTransform(const SimTK::State& s) const;
  void setTorsoTransform(SimTK::State& s, const SimTK::Transform& X_GT) const;
};

// A snapshot is the State alone: the held command and the friction stretch are in it, and
// the step count is its time over the step.
struct PhysicsSnapshot::Data {
  SimTK::State state;
};

}  // namespace crawlsim
