#pragma once
// A fixed-step Euler for stiff, damped force laws (contact pads, PD servos), Simbody-facing:
// include only from physics/*.cpp and tests.
//
// Velocities first, as in semi-explicit Euler, but the damping D = -df/du (and, when asked,
// the stiffness K = -(df/dq) N) of the applied forces is taken at the end of the step,
// linearised (Baraff & Witkin 1998, "Large steps in cloth simulation", eq. 6):
//   (M + h D + h^2 K) du = h (f - c) - h^2 K u,   u+ = u + du,   q+ = q + h N(q) u+
// with f the applied generalised force and c the Coriolis/gyroscopic one, both at (q, u).
// With D = K = 0 this is exactly the semi-explicit (symplectic) Euler step. The explicit
// scheme needs c h / m < 2 for each damper; here damping only adds to the diagonal-dominant
// M + h D, so it never bounds the step.
//
// No ODE bookkeeping: one inverse-dynamics pass for f - c, the n x n mass matrix from the
// mobilities' motions (the hinge columns H, summed body by body: M = sum J_b^T I_b J_b; a
// tree without constraints), the same motions for the force Jacobians, and a dense Cholesky
// factorisation per step (n = 18 here).
#include <Simbody.h>

#include <functional>
#include <vector>

namespace crawlsim {

// -df/du and -df/dq N of the applied forces, n x n row-major, symmetric, accumulated by the
// force model during LinearlyImplicitEuler::step; and the kinematics to build them with.
class ForceJacobians {
 public:
  void resize(int n, bool with_stiffness);
  void clear();
  // Row d^T J_X (1 x n) of the velocity Jacobian of the ground point X moving with body b,
  // along the ground direction d (valid during the step's force evaluation).
  void calcPointJacobianRow(SimTK::MobilizedBodyIndex b, const SimTK::Vec3& X, const SimTK::Vec3& d,
                            std::vector<double>& row) const;
  // Row d^T J_w (1 x n) of the angular velocity Jacobian of body b, about the ground
  // direction d.
  void calcAngularJacobianRow(SimTK::MobilizedBodyIndex b, const SimTK::Vec3& d, std::vector<double>& row) const;
  int size() const { return n_; }
  bool wantsStiffness() const { return with_stiffness_; }
  // A generalised force on mobility u with damping c (= -df/du) and stiffness k (= -df/dq).
  void addMobility(int u, double c, double k);
  // A force along the row J (1 x n: the force's direction times the Jacobian of its point),
  // f = -c J u - k (displacement along J); or a torque along an angular row.
  void addAlong(const std::vector<double>& J, double c, double k);
  const std::vector<double>& getDamping() const { return damping_; }
  const std::vector<double>& getStiffness() const { return stiffness_; }

 private:
  friend class LinearlyImplicitEuler;
  int n_ = 0;
  bool with_stiffness_ = false;
  std::vector<double> damping_, stiffness_;
  // Per body, the mobilities from it to Ground (its own and its ancestors'); per mobility
  // the rigid motion it gives its body and every descendant: angular velocity w and the
  // velocity v0 of the point at the ground origin (a point X moves at v0 + w x X).
  std::vector<std::vector<int>> chain_;
  std::vector<SimTK::Vec3> w_, v0_;
};

class LinearlyImplicitEuler {
 public:
  // Adds every applied force at s (realized to Velocity; gravity included) into mobility
  // (one per u) and body (one per mobilized body, Ground first), and their derivatives into
  // jac. Nothing else (Simbody's force subsystem) is evaluated by this integrator.
  using ForceModel = std::function<void(const SimTK::State& s, SimTK::Vector& mobility,
                                        SimTK::Vector_<SimTK::SpatialVec>& body, ForceJacobians& jac)>;

  // implicit_stiffness: also K (else only D is implicit; f's stiffness stays explicit).
  LinearlyImplicitEuler(const SimTK::MultibodySystem& system, ForceModel forces, double h, bool implicit_stiffness);

  // Advances s by one step h (time included); leaves it realized to Velocity. Throws
  // std::runtime_error if M + h D + h^2 K is not positive definite.
  void step(SimTK::State& s);
  // The same, with the time after the step given (steps x h, so that it never drifts).
  void step(SimTK::State& s, double t_end);
  // The mass matrix as the step forms it (for tests: against Simbody's calcM).
  std::vector<double> calcMassMatrixForTest(const SimTK::State& s);

  double getStepSize() const { return h_; }

 private:
  const SimTK::MultibodySystem& system_;
  ForceModel forces_;
  double h_;
  bool implicit_stiffness_;
  // Workspace, kept between steps (no allocation per step).
  SimTK::Vector mobility_, residual_, qdot_, zero_udot_;
  SimTK::Vector_<SimTK::SpatialVec> body_;
  ForceJacobians jac_;
  std::vector<int> quaternion_q_;  // first q of each quaternion (normalised after each step)
  void initTopology(const SimTK::State& s);
  void calcMotions(const SimTK::State& s);
  void calcMassMatrix(const SimTK::State& s);
  std::vector<double> A_, b_, u_;
};

// Adds uniform gravity g (ground frame) on every mobilized body at its mass centre.
void addGravity(const SimTK::SimbodyMatterSubsystem& matter, const SimTK::State& s, const SimTK::Vec3& g,
                SimTK::Vector_<SimTK::SpatialVec>& body);

}  // namespace crawlsim
