// Oracle tests of the discrete primitive (eq. 5).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdint>
#include <cstring>
#include <algorithm>
#include <vector>

#include "support/Bits.h"
#include "control/DiscretePrimitive.h"

using crawlsim::advanceDiscrete;
using crawlsim::discreteDerivative;
using crawlsim::DiscretePrimitive;
using crawlsim::DiscreteState;
using crawlsim::bits;

namespace {

// Closed form of eq. 5 with g held: u(t) = g + (u0 - g + (v0 + gamma/2 (u0 - g)) t) exp(-gamma t / 2).
double closedFormU(double u0, double v0, double g, double gamma, double t) {
  return g + (u0 - g + (v0 + gamma / 2 * (u0 - g)) * t) * std::exp(-gamma * t / 2);
}
// Its time derivative, written out independently of DiscretePrimitive.h.
double closedFormV(double u0, double v0, double g, double gamma, double t) {
  const double e0 = u0 - g, a = v0 + gamma / 2 * e0;
  return (a - gamma / 2 * (e0 + a * t)) * std::exp(-gamma * t / 2);
}

DiscreteState rk4Step(const DiscreteState& s, double g, double gamma, double h) {
  auto add = [](const DiscreteState& a, const DiscreteState& d, double f) {
    return DiscreteState{a.u + f * d.u, a.v + f * d.v};
  };
  const DiscreteState k1 = discreteDerivative(s, g, gamma);
  const DiscreteState k2 = discreteDerivative(add(s, k1, h / 2), g, gamma);
  const DiscreteState k3 = discreteDerivative(add(s, k2, h / 2), g, gamma);
  const DiscreteState k4 = discreteDerivative(add(s, k3, h), g, gamma);
  return {s.u + h / 6 * (k1.u + 2 * k2.u + 2 * k3.u + k4.u),
          s.v + h / 6 * (k1.v + 2 * k2.v + 2 * k3.v + k4.v)};
}

struct Case {
  double u0, v0, g, gamma;
};
const std::vector<Case> kCases = {
    {0.0, 0.0, 0.1, 20.0},   {0.0, 0.0, -0.2, 20.0}, {0.3, -1.5, 0.1, 20.0},
    {-0.4, 2.0, 0.5, 5.0},   {0.2, 0.0, 0.0, 40.0},  {1.0, 3.0, -1.0, 12.5}};


}  // namespace

// DiscretePrimitive::step with small steps and an inactive bound follows the closed form.
TEST(Discrete, StepMatchesClosedFormOnGoalStep) {
  const double h = 0.001, T = 5.0;
  for (const Case& c : kCases) {
    DiscretePrimitive p;
    p.setState({c.u0, c.v0});
    p.setGoal(c.g);
    double maxErrU = 0, maxErrV = 0;
    const int n = static_cast<int>(std::lround(T / h));
    for (int k = 1; k <= n; ++k) {
      p.step(h, c.gamma, 1e9);
      const double t = k * h;
      maxErrU = std::max(maxErrU, std::abs(p.getState().u - closedFormU(c.u0, c.v0, c.g, c.gamma, t)));
      maxErrV = std::max(maxErrV, std::abs(p.getState().v - closedFormV(c.u0, c.v0, c.g, c.gamma, t)));
    }
    EXPECT_LT(maxErrU, 1e-6) << "u0=" << c.u0 << " v0=" << c.v0 << " g=" << c.g << " gamma=" << c.gamma;
    EXPECT_LT(maxErrV, 1e-6) << "u0=" << c.u0 << " v0=" << c.v0 << " g=" << c.g << " gamma=" << c.gamma;
    // After 5 s (>= 12 time constants for gamma >= 5) the goal is reached.
    EXPECT_NEAR(p.getState().u, c.g, 1e-4);
  }
}

// The paper's Fig. 5 goal sequence (g = 0.1 on [2,4] s, -0.2 on [4,8] s, 0 elsewhere):
// piecewise closed form, restarted at each goal change from the state reached there.
TEST(Discrete, StepMatchesClosedFormOnGoalSequence) {
  const double h = 0.001, gamma = 20;
  auto goalAt = [](double t) { return t >= 2 && t < 4 ? 0.1 : (t >= 4 && t < 8 ? -0.2 : 0.0); };
  DiscretePrimitive p;
  double segStart = 0, u0 = 0, v0 = 0, g = 0;
  double maxErr = 0, maxJumpV = 0, prevV = 0;
  for (int k = 0; k < 10000; ++k) {
    const double t = k * h;
    const double gNow = goalAt(t + 1e-9);
    if (gNow != g) {  // goal change: new closed-form segment from the current state
      segStart = t, u0 = p.getState().u, v0 = p.getState().v, g = gNow;
    }
    p.setGoal(g);
    p.step(h, gamma, 1e9);
    maxErr = std::max(maxErr, std::abs(p.getState().u - closedFormU(u0, v0, g, gamma, t + h - segStart)));
    maxJumpV = std::max(maxJumpV, std::abs(p.getState().v - prevV));
    prevV = p.getState().v;
  }
  EXPECT_LT(maxErr, 1e-6);
  // Continuous velocity: at 1 ms a goal step of 0.3 changes v by at most gamma^2/4*0.3*h.
  EXPECT_LT(maxJumpV, 20.0 * 20.0 / 4 * 0.3 * h * 1.01);
  EXPECT_NEAR(p.getState().u, 0.0, 1e-6);
}

// Independent oracle: a fine RK4 of discreteDerivative() agrees with the exact advance,
// both in one long advance and in steps of several sizes.
TEST(Discrete, AdvanceMatchesRk4OfDerivative) {
  const double hFine = 1e-4;
  for (const Case& c : kCases) {
    DiscreteState rk{c.u0, c.v0};
    double t = 0;
    for (double T : {0.05, 0.1, 0.24, 0.5, 1.0, 2.0, 4.0}) {
      const int n = static_cast<int>(std::lround((T - t) / hFine));
      for (int k = 0; k < n; ++k) rk = rk4Step(rk, c.g, c.gamma, hFine);
      t = T;
      const DiscreteState ex = advanceDiscrete({c.u0, c.v0}, c.g, c.gamma, T);
      EXPECT_NEAR(ex.u, rk.u, 1e-9) << "T=" << T << " gamma=" << c.gamma;
      EXPECT_NEAR(ex.v, rk.v, 1e-8) << "T=" << T << " gamma=" << c.gamma;
    }
    // Composition: many small exact advances equal one long one (semigroup property).
    DiscreteState s{c.u0, c.v0};
    for (double hs : {0.003, 0.017, 0.1, 0.0005})
      for (int k = 0; k < 40; ++k) s = advanceDiscrete(s, c.g, c.gamma, hs);
    const DiscreteState once = advanceDiscrete({c.u0, c.v0}, c.g, c.gamma, 40 * (0.003 + 0.017 + 0.1 + 0.0005));
    EXPECT_NEAR(s.u, once.u, 1e-12);
    EXPECT_NEAR(s.v, once.v, 1e-11);
  }
}

// With the bound active, the goal actually followed stays within max_delta of u (before and
// after each step), the motion is monotone without overshoot, and the velocity peak is
// smaller than the unbounded one.
TEST(Discrete, MaxDeltaBoundsGoalDistanceAndSpeed) {
  const double h = 0.001, gamma = 20, g = 1.2;
  for (double maxDelta : {0.05, 0.2, 0.6}) {
    DiscretePrimitive bounded, free;
    bounded.setGoal(g);
    free.setGoal(g);
    double peakBounded = 0, peakFree = 0, worstLag = 0, prevU = 0;
    bool monotone = true;
    for (int k = 0; k < 6000; ++k) {
      const double uBefore = bounded.getState().u;
      const double gEff = DiscretePrimitive::boundedGoal(uBefore, g, maxDelta);
      worstLag = std::max(worstLag, std::abs(uBefore - gEff));
      bounded.step(h, gamma, maxDelta);
      free.step(h, gamma, 1e9);
      // The state after the step is still within max_delta of the goal it followed.
      worstLag = std::max(worstLag, std::abs(bounded.getState().u - gEff));
      monotone = monotone && bounded.getState().u >= prevU - 1e-15 && bounded.getState().u <= g + 1e-12;
      prevU = bounded.getState().u;
      peakBounded = std::max(peakBounded, std::abs(bounded.getState().v));
      peakFree = std::max(peakFree, std::abs(free.getState().v));
    }
    std::printf("[ measured ] max_delta %.2f: worst |u - g_eff| %.6f, peak |v| %.4f (free %.4f, gamma*max_delta/4 %.4f)\n",
                maxDelta, worstLag, peakBounded, peakFree, gamma * maxDelta / 4);
    EXPECT_LE(worstLag, maxDelta * (1 + 1e-12)) << "max_delta=" << maxDelta;
    EXPECT_TRUE(monotone) << "max_delta=" << maxDelta;
    EXPECT_NEAR(bounded.getState().u, g, 1e-6) << "max_delta=" << maxDelta;
    // Unbounded critically damped step from rest: peak speed (gamma/2) |g| / e.
    EXPECT_NEAR(peakFree, gamma / 2 * g / std::exp(1.0), 1e-3);
    EXPECT_LT(peakBounded, peakFree) << "max_delta=" << maxDelta;
    // Chasing a goal max_delta ahead, the speed tends to gamma * max_delta / 4 from below.
    EXPECT_LE(peakBounded, gamma * maxDelta / 4 * (1 + 1e-9)) << "max_delta=" << maxDelta;
  }
  // A bound larger than the distance is inactive: identical to the free motion.
  DiscretePrimitive a, b;
  a.setGoal(0.3), b.setGoal(0.3);
  for (int k = 0; k < 1000; ++k) a.step(h, gamma, 0.6), b.step(h, gamma, 1e9);
  EXPECT_EQ(a.getState().u, b.getState().u);
  EXPECT_EQ(a.getState().v, b.getState().v);
}

// At rest on a zero goal the state stays exactly +0.0 (no drift, no -0.0).
TEST(Discrete, ZeroGoalFromRestStaysExactlyZero) {
  DiscretePrimitive p;
  p.setGoal(0.0);
  for (double h : {0.001, 0.0005, 0.01, 0.1, 1.0})
    for (int k = 0; k < 2000; ++k) {
      p.step(h, 20.0, 0.6);
      ASSERT_EQ(bits(p.getState().u), bits(0.0)) << "h=" << h << " k=" << k;
      ASSERT_EQ(bits(p.getState().v), bits(0.0)) << "h=" << h << " k=" << k;
    }
  EXPECT_TRUE(p.isAtRest(0.0 + 1e-300));
  const DiscreteState s = advanceDiscrete({0.0, 0.0}, 0.0, 5.0, 0.37);
  EXPECT_EQ(bits(s.u), bits(0.0));
  EXPECT_EQ(bits(s.v), bits(0.0));
}
