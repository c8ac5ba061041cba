#pragma once
// The discrete primitive (eq. 5): a critically damped point attractor at g,
//   du/dt = v,  dv/dt = -(gamma^2/4)(u - g) - gamma v.
#include <algorithm>
#include <cmath>

namespace crawlsim {

struct DiscreteState {
  double u = 0, v = 0;
};

// Advances exactly over h with g and gamma held: eq. 5's closed form for a held goal,
// u(t) = g + (u0 - g + (v0 + gamma/2 (u0 - g)) t) exp(-gamma t / 2)
// (no integration error, so any step size keeps the movement smooth).
inline DiscreteState advanceDiscrete(DiscreteState s, double g, double gamma, double h) {
  double e0 = s.u - g;
  double a = s.v + 0.5 * gamma * e0;
  double E = std::exp(-0.5 * gamma * h);
  DiscreteState r;
  r.u = g + (e0 + a * h) * E;
  r.v = (a - 0.5 * gamma * (e0 + a * h)) * E;
  return r;
}

// The right-hand side of eq. 5, for tests that integrate it numerically.
inline DiscreteState discreteDerivative(const DiscreteState& s, double g, double gamma) {
  return {s.v, -(gamma * gamma / 4.0) * (s.u - g) - gamma * s.v};
}

class DiscretePrimitive {
 public:
  // The goal actually followed keeps |u - g| <= max_delta: the paper warns that the
  // speed grows with |u - g|, so a far goal is approached through a moving near one.
  static double boundedGoal(double u, double g, double max_delta) {
    return std::clamp(g, u - max_delta, u + max_delta);
  }

  void step(double h, double gamma, double max_delta) {
    s_ = advanceDiscrete(s_, boundedGoal(s_.u, goal_, max_delta), gamma, h);
  }
  void setGoal(double g) { goal_ = g; }
  double getGoal() const { return goal_; }
  const DiscreteState& getState() const { return s_; }
  void setState(const DiscreteState& s) { s_ = s; }
  bool isAtRest(double tol = 1e-9) const {
    return std::abs(s_.u) < tol && std::abs(s_.v) < tol && goal_ == 0.0;
  }

 private:
  DiscreteState s_;
  double goal_ = 0;
};

}  // namespace crawlsim
