// Oracle tests of LinearlyImplicitEuler (src/physics), the optional integrator of issue 14:
// free fall against the scheme's exact discrete solution and its known O(h) error, a
// damped spring-mass against the discrete map derived here by hand, energy behaviour, the
// scheme with no damping against Simbody's own SemiExplicitEulerIntegrator, and the
// crawler at the larger step (accuracy against a 0.2 ms run, 60 s stability).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "app/ScenarioSession.h"
#include "physics/CrawlerSystemImpl.h"
#include "physics/LinearlyImplicitEuler.h"
#include "ModelLoader.h"

using namespace SimTK;

namespace crawlsim {
// The physics' Simbody objects, for this oracle test only (CrawlerSystem befriends it).
struct CrawlerSystemTestAccess {
  static CrawlerSystem::Impl& impl(CrawlerSystem& s) { return *s.impl_; }
};
}  // namespace crawlsim

namespace crawlsim {
namespace {

constexpr double kG = 9.81;

// 1. Free fall. With no forces but gravity the scheme is semi-explicit Euler:
//    v_n = v0 - g h n,  z_n = z0 + h (v0 n - g h n (n + 1) / 2),
// so z_n - z(t_n) = -g h t_n / 2 exactly (the scheme's error, first order in h).
TEST(LinearlyImplicitEuler, FreeFallIsTheSchemesExactDiscreteSolution) {
  for (bool stiff : {false, true}) {
    MultibodySystem system;
    SimbodyMatterSubsystem matter(system);
    GeneralForceSubsystem forces(system);
    Body::Rigid body(MassProperties(2.5, Vec3(0.1, 0, 0), Inertia(0.3, 0.2, 0.1)));
    MobilizedBody::Free ball(matter.Ground(), Transform(), body, Transform());
    system.realizeTopology();
    State s = system.getDefaultState();
    const double z0 = 1.0, v0 = 0.7, h = 1e-3;
    ball.setQToFitTranslation(s, Vec3(0, 0, z0));
    ball.setUToFitLinearVelocity(s, Vec3(0, 0, v0));
    LinearlyImplicitEuler euler(
        system,
        [&](const State& st, Vector&, Vector_<SpatialVec>& b, ForceJacobians&) { addGravity(matter, st, Vec3(0, 0, -kG), b); },
        h, stiff);
    const int N = 1000;
    for (int n = 1; n <= N; ++n) euler.step(s, n * h);
    const double t = N * h;
    // The body origin: its mass centre is off it, but no torque acts, so it translates.
    const double z = ball.getBodyOriginLocation(s)[2], v = ball.getBodyOriginVelocity(s)[2];
    EXPECT_NEAR(v, v0 - kG * h * N, 1e-12);
    EXPECT_NEAR(z, z0 + h * (v0 * N - kG * h * N * (N + 1) / 2.0), 1e-12);
    EXPECT_NEAR(z - (z0 + v0 * t - 0.5 * kG * t * t), -0.5 * kG * h * t, 1e-12);
    EXPECT_DOUBLE_EQ(s.getTime(), t);
  }
}

// A body on a slider along x: m x'' = -k x - c x'.
struct SpringMass {
  MultibodySystem system;
  SimbodyMatterSubsystem matter{system};
  GeneralForceSubsystem forces{system};
  MobilizedBody::Slider slider;
  double m, k, c;
  SpringMass(double mass, double stiffness, double damping) : m(mass), k(stiffness), c(damping) {
    slider = MobilizedBody::Slider(matter.Ground(), Transform(), Body::Rigid(MassProperties(m, Vec3(0), Inertia(1))),
                                   Transform());
    system.realizeTopology();
  }
  LinearlyImplicitEuler::ForceModel forceModel() {
    return [this](const State& s, Vector& mobility, Vector_<SpatialVec>&, ForceJacobians& jac) {
      const double x = slider.getOneQ(s, MobilizerQIndex(0)), v = slider.getOneU(s, MobilizerUIndex(0));
      slider.applyOneMobilityForce(s, MobilizerUIndex(0), -k * x - c * v, mobility);
      jac.addMobility(slider.getFirstUIndex(s), c, k);
    };
  }
  double energy(const State& s) const {
    const double x = slider.getOneQ(s, MobilizerQIndex(0)), v = slider.getOneU(s, MobilizerUIndex(0));
    return 0.5 * m * v * v + 0.5 * k * x * x;
  }
};

// The scheme's map for one dof, derived from (m + h c + h^2 k [stiff]) dv = h (-k x - c v) -
// h^2 k v [stiff], v+ = v + dv, x+ = x + h v+.
void discreteStep(double m, double k, double c, double h, bool stiff, double& x, double& v) {
  const double dv = stiff ? (h * (-k * x - c * v) - h * h * k * v) / (m + h * c + h * h * k)
                          : h * (-k * x - c * v) / (m + h * c);
  v += dv;
  x += h * v;
}

// 2. Damped spring-mass: the integrator follows the discrete map step for step, and the
// map converges to the continuous solution at first order.
TEST(LinearlyImplicitEuler, DampedSpringMassFollowsTheKnownDiscreteSolution) {
  const double m = 2.0, k = 50.0, c = 3.0, x0 = 0.1, h = 1e-3;
  for (bool stiff : {false, true}) {
    SpringMass sm(m, k, c);
    State s = sm.system.getDefaultState();
    sm.slider.setOneQ(s, MobilizerQIndex(0), x0);
    LinearlyImplicitEuler euler(sm.system, sm.forceModel(), h, stiff);
    double x = x0, v = 0;
    for (int n = 1; n <= 2000; ++n) {
      euler.step(s, n * h);
      discreteStep(m, k, c, h, stiff, x, v);
      ASSERT_NEAR(sm.slider.getOneQ(s, MobilizerQIndex(0)), x, 1e-13) << "step " << n << (stiff ? " stiff" : "");
      ASSERT_NEAR(sm.slider.getOneU(s, MobilizerUIndex(0)), v, 1e-12) << "step " << n << (stiff ? " stiff" : "");
    }
  }
  // Continuous solution (underdamped): x(t) = x0 e^{-zeta w t} (cos wd t + zeta w / wd sin wd t).
  const double w = std::sqrt(k / m), zeta = c / (2 * std::sqrt(k * m)), wd = w * std::sqrt(1 - zeta * zeta);
  const double T = 2.0;
  const double exact = x0 * std::exp(-zeta * w * T) * (std::cos(wd * T) + zeta * w / wd * std::sin(wd * T));
  auto error = [&](double hh) {
    double x = x0, v = 0;
    const int N = static_cast<int>(std::lround(T / hh));
    for (int n = 0; n < N; ++n) discreteStep(m, k, c, hh, false, x, v);
    return std::abs(x - exact);
  };
  const double ratio = error(2e-4) / error(1e-4);
  EXPECT_GT(ratio, 1.8);  // first order: halving h halves the error
  EXPECT_LT(ratio, 2.2);
}

// 2b. The same map through an angular row (ForceJacobians::calcAngularJacobianRow, the
// palm's turn): a wheel on a pin about the ground's x axis, a torque -k theta - c omega
// applied as a body torque and its derivatives along the row d^T J_w, d = x. It follows
// the one-dof map with the moment of inertia in place of the mass, step for step.
TEST(LinearlyImplicitEuler, TorsionalSpringThroughTheAngularRowFollowsTheDiscreteMap) {
  const double I = 0.05, k = 12.5, c = 0.03, th0 = 0.2, h = 3e-3;
  for (bool stiff : {false, true}) {
    MultibodySystem system;
    SimbodyMatterSubsystem matter(system);
    GeneralForceSubsystem forces(system);
    // The pin turns about z of its frames: the inboard one's z is the ground's x, the
    // outboard one is the body's, so the turn is about the body's z (inertia I).
    const Rotation zToX(Pi / 2, YAxis);
    MobilizedBody::Pin wheel(matter.Ground(), Transform(zToX), Body::Rigid(MassProperties(1.0, Vec3(0), Inertia(0.2, 0.3, I))),
                             Transform());
    system.realizeTopology();
    State s = system.getDefaultState();
    wheel.setOneQ(s, MobilizerQIndex(0), th0);
    std::vector<double> row;
    LinearlyImplicitEuler euler(
        system,
        [&](const State& st, Vector&, Vector_<SpatialVec>& body, ForceJacobians& jac) {
          const double th = wheel.getOneQ(st, MobilizerQIndex(0));
          const double w = dot(wheel.getBodyAngularVelocity(st), Vec3(1, 0, 0));
          wheel.applyBodyTorque(st, Vec3(-k * th - c * w, 0, 0), body);
          jac.calcAngularJacobianRow(wheel.getMobilizedBodyIndex(), Vec3(1, 0, 0), row);
          jac.addAlong(row, c, k);
        },
        h, stiff);
    double th = th0, w = 0;
    for (int n = 1; n <= 1000; ++n) {
      euler.step(s, n * h);
      discreteStep(I, k, c, h, stiff, th, w);
      ASSERT_NEAR(wheel.getOneQ(s, MobilizerQIndex(0)), th, 1e-12) << "step " << n << (stiff ? " stiff" : "");
      ASSERT_NEAR(wheel.getOneU(s, MobilizerUIndex(0)), w, 1e-11) << "step " << n << (stiff ? " stiff" : "");
    }
    EXPECT_LT(std::abs(th), 0.5 * th0);  // it did turn and decay
  }
}

// 3. The point of the scheme: a damper with c h / m = 3 (past the explicit bound 2). The
// explicit semi-Euler map at that step grows without bound (its spectral radius, computed
// here, is > 1); the linearly implicit one follows its own map and decays.
TEST(LinearlyImplicitEuler, StiffDamperBeyondTheExplicitBoundDecays) {
  const double m = 0.1, k = 2.0e4, c = 150.0, h = 0.002;  // the knee pad's numbers, c h / m = 3
  // Explicit semi-Euler: v+ = v + h/m (-k x - c v), x+ = x + h v+ -> A = [[1 - h^2 k/m, h(1 - h c/m)],
  // [-h k/m, 1 - h c/m]] in (x, v); spectral radius from its trace and determinant.
  const double a11 = 1 - h * h * k / m, a12 = h * (1 - h * c / m), a21 = -h * k / m, a22 = 1 - h * c / m;
  const double tr = a11 + a22, det = a11 * a22 - a12 * a21, disc = tr * tr / 4 - det;
  const double rho = disc >= 0 ? std::abs(tr / 2) + std::sqrt(disc) : std::sqrt(det);
  ASSERT_GT(rho, 1.0) << "the explicit step should be unstable here";
  for (bool stiff : {false, true}) {
    SpringMass sm(m, k, c);
    State s = sm.system.getDefaultState();
    sm.slider.setOneQ(s, MobilizerQIndex(0), 0.003);
    const double e0 = sm.energy(s);
    LinearlyImplicitEuler euler(sm.system, sm.forceModel(), h, stiff);
    double x = 0.003, v = 0;
    for (int n = 1; n <= 500; ++n) {
      euler.step(s, n * h);
      discreteStep(m, k, c, h, stiff, x, v);
    }
    EXPECT_NEAR(sm.slider.getOneQ(s, MobilizerQIndex(0)), x, 1e-15);
    EXPECT_LT(sm.energy(s), 1e-6 * e0) << (stiff ? "stiff" : "damping only");
  }
}

// 4. Energy. Without damping, the damping-only scheme is symplectic Euler: the energy of
// an undamped oscillator oscillates within (w h / 2) E of its start and does not drift
// (bound w h asserted over 10^5 steps). With the stiffness implicit too, the map's
// determinant is m / (m + h^2 k) < 1: it only loses energy.
TEST(LinearlyImplicitEuler, EnergyOfTheUndampedOscillator) {
  const double m = 1.0, k = 9.0, h = 0.01, w = std::sqrt(k / m);
  for (bool stiff : {false, true}) {
    SpringMass sm(m, k, 0.0);
    State s = sm.system.getDefaultState();
    sm.slider.setOneQ(s, MobilizerQIndex(0), 1.0);
    LinearlyImplicitEuler euler(sm.system, sm.forceModel(), h, stiff);
    const double e0 = sm.energy(s);
    double maxDev = 0, lastE = e0;
    for (int n = 1; n <= 100000; ++n) {
      euler.step(s, n * h);
      lastE = sm.energy(s);
      maxDev = std::max(maxDev, std::abs(lastE - e0) / e0);
    }
    if (!stiff) {
      EXPECT_LT(maxDev, w * h);
    } else {
      EXPECT_LT(lastE, e0);
      EXPECT_LT(lastE, 1e-3 * e0);  // (m / (m + h^2 k))^n = (1 / 1.0009)^1e5 ~ e^-90
    }
  }
}

// 5. Coriolis, gyroscopic terms and quaternions: a free body with a pendulum link, spinning,
// under gravity, no damping. The scheme must then be Simbody's SemiExplicitEulerIntegrator
// step for step (an independent implementation of the same method).
TEST(LinearlyImplicitEuler, WithoutDampingItIsSimbodysSemiExplicitEuler) {
  MultibodySystem system;
  SimbodyMatterSubsystem matter(system);
  GeneralForceSubsystem forces(system);
  Force::UniformGravity(forces, matter, Vec3(0, 0, -kG));
  MobilizedBody::Free base(matter.Ground(), Transform(), Body::Rigid(MassProperties(3.0, Vec3(0.05, 0, 0), Inertia(0.2, 0.3, 0.4))),
                           Transform());
  MobilizedBody::Pin link(base, Transform(Vec3(0.2, 0, 0)), Body::Rigid(MassProperties(0.8, Vec3(-0.1, 0, 0), Inertia(0.01, 0.02, 0.02))),
                          Transform());
  system.realizeTopology();
  State s0 = system.getDefaultState();
  base.setQToFitTransform(s0, Transform(Rotation(0.3, XAxis), Vec3(0, 0, 1)));
  base.setUToFitAngularVelocity(s0, Vec3(1.5, -2.0, 3.0));
  link.setOneU(s0, MobilizerUIndex(0), 4.0);
  const double h = 1e-3;

  SemiExplicitEulerIntegrator simbody(system, h);
  simbody.setAllowInterpolation(false);
  simbody.initialize(s0);
  State s = s0;
  LinearlyImplicitEuler euler(
      system,
      [&](const State& st, Vector&, Vector_<SpatialVec>& b, ForceJacobians&) { addGravity(matter, st, Vec3(0, 0, -kG), b); },
      h, false);
  for (int n = 1; n <= 500; ++n) {
    while (simbody.stepTo(n * h) == SimTK::Integrator::StartOfContinuousInterval) {
    }
    euler.step(s, n * h);
  }
  const State& ref = simbody.getState();
  ASSERT_EQ(ref.getNQ(), s.getNQ());
  // q0..3 are the base's quaternion: Simbody advances it its own way, which agrees with
  // q + h N(q) u+ (then normalised) to second order per step, (|w| h)^2 ~ 3e-5 here; the
  // other coordinates and every speed must agree to rounding.
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(s.getQ()[i], ref.getQ()[i], 1e-4) << "q" << i;
  for (int i = 4; i < s.getNQ(); ++i) EXPECT_NEAR(s.getQ()[i], ref.getQ()[i], 1e-9) << "q" << i;
  for (int i = 0; i < s.getNU(); ++i) EXPECT_NEAR(s.getU()[i], ref.getU()[i], 1e-8) << "u" << i;
}

// The mass matrix the step forms from the hinge columns equals Simbody's calcM, on the
// crawler in a crawl pose with the torso turned (all 18 mobilities, quaternion included).
TEST(LinearlyImplicitEuler, MassMatrixIsSimbodysCalcM) {
  PhysicsOptions opt;
  opt.integrator = Integrator::ImplicitSpringDamper;
  CrawlerSystem sys(loadRobotModel(CRAWLSIM_MODEL_DIR "/icub_crawler.lua"), opt);
  sys.initialize();
  CrawlerSystem::Impl& I = CrawlerSystemTestAccess::impl(sys);
  State s = I.getState();
  I.torso.setQToFitTransform(s, Transform(Rotation(BodyRotationSequence, 0.4, XAxis, -0.3, YAxis, 0.7, ZAxis), Vec3(0.1, 0.2, 0.3)));
  for (int n = 0; n < kNumJoints; ++n)
    I.jointBody(n).setOneQ(s, MobilizerQIndex(I.jointCoordinate(n)), 0.1 * (n + 1) - 0.6);
  I.system.realize(s, Stage::Position);
  Matrix M;
  I.matter.calcM(s, M);
  const std::vector<double> mine = I.implicit->calcMassMatrixForTest(s);
  const int n = s.getNU();
  ASSERT_EQ(n, 18);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) EXPECT_NEAR(mine[static_cast<std::size_t>(i) * n + j], M(i, j), 1e-12 * (1 + std::abs(M(i, j)))) << i << "," << j;
}

// 6. The crawler with the implicit options at a step past the explicit bound: the 10 s
// crawl's travel within 1 % of the same integrator at 0.2 ms (issue 14), and 60 s stable.
struct CrawlRun {
  int exit_code = -1;
  std::string error;
  double distance = 0;
  bool fell = true;
  std::vector<Touchdown> touchdowns;
};
CrawlRun runCrawl(Integrator integrator, double step, double duration) {
  ScenarioSession session("scenarios/crawl.lua");
  OpenOptions o;
  o.integrator = integrator;
  o.step = step;
  o.duration = duration;
  CrawlRun r;
  if ((r.exit_code = session.open(o, r.error)) != 0) return r;
  const RunOutcome out = session.runToEnd();
  r.exit_code = out.exit_code;
  if (out.error) r.error = *out.error;
  r.distance = session.sim().metrics().distance();
  r.fell = session.sim().metrics().fell();
  r.touchdowns = session.sim().metrics().touchdowns();
  return r;
}

// Mean distance (ground plane) from each of ref's hand touchdowns to the same hand's
// touchdown of `run` nearest in time; `matched` counts the pairs within 0.25 s.
double meanLandingDistance(const CrawlRun& run, const CrawlRun& ref, int& matched) {
  double sum = 0;
  matched = 0;
  for (const Touchdown& r : ref.touchdowns) {
    const Touchdown* best = nullptr;
    for (const Touchdown& c : run.touchdowns)
      if (c.limb == r.limb && (!best || std::abs(c.t - r.t) < std::abs(best->t - r.t))) best = &c;
    if (!best || std::abs(best->t - r.t) > 0.25) continue;
    ++matched;
    sum += std::hypot(best->x - r.x, best->y - r.y);
  }
  return matched ? sum / matched : INFINITY;
}

constexpr double kLargeStep = 0.005;  // s: the step bench/RESULTS.md proposes for implicit-spring-damper

TEST(LinearlyImplicitEuler, CrawlAtTheLargeStepWithinOnePercentOfAFineRun) {
  const CrawlRun fine = runCrawl(Integrator::ImplicitSpringDamper, 0.0002, 10);
  const CrawlRun large = runCrawl(Integrator::ImplicitSpringDamper, kLargeStep, 10);
  ASSERT_EQ(fine.exit_code, 0) << fine.error;
  ASSERT_EQ(large.exit_code, 0) << large.error;
  EXPECT_FALSE(large.fell);
  EXPECT_GT(fine.distance, 1.0);
  EXPECT_LE(std::abs(large.distance - fine.distance), 0.01 * std::abs(fine.distance))
      << "travel " << large.distance << " m at " << kLargeStep << " s vs " << fine.distance << " m at 0.2 ms";
}

TEST(LinearlyImplicitEuler, CrawlAtTheLargeStepStableFor60s) {
  const CrawlRun r = runCrawl(Integrator::ImplicitSpringDamper, kLargeStep, 60);
  ASSERT_EQ(r.exit_code, 0) << r.error;
  EXPECT_FALSE(r.fell);
  EXPECT_GT(r.distance, 6.0);  // ~0.27 m/s for 60 s; a robot stuck or thrown would not
}

// implicit-contact (the servos' P gain explicit) at the large step: the 10 s travel within
// 1 % of its 0.2 ms run, 60 s stable, and the hands land closer to where the 0.2 ms run puts
// them than implicit-spring-damper's (whose implicit P gain makes the 5 ms gait drift;
// bench/RESULTS.md).
TEST(LinearlyImplicitEuler, ImplicitContactAtTheLargeStepLandsCloserToAFineRun) {
  const CrawlRun fine = runCrawl(Integrator::ImplicitContact, 0.0002, 10);
  const CrawlRun large = runCrawl(Integrator::ImplicitContact, kLargeStep, 10);
  const CrawlRun springDamper = runCrawl(Integrator::ImplicitSpringDamper, kLargeStep, 10);
  ASSERT_EQ(fine.exit_code, 0) << fine.error;
  ASSERT_EQ(large.exit_code, 0) << large.error;
  ASSERT_EQ(springDamper.exit_code, 0) << springDamper.error;
  EXPECT_FALSE(large.fell);
  EXPECT_LE(std::abs(large.distance - fine.distance), 0.01 * std::abs(fine.distance))
      << "travel " << large.distance << " m at " << kLargeStep << " s vs " << fine.distance << " m at 0.2 ms";
  int n = 0, nSpringDamper = 0;
  const double mine = meanLandingDistance(large, fine, n);
  const double theirs = meanLandingDistance(springDamper, fine, nSpringDamper);
  std::printf("[ measured ] mean landing distance from the 0.2 ms run at 5 ms: implicit-contact %.4f m (%d), "
              "implicit-spring-damper %.4f m (%d)\n", mine, n, theirs, nSpringDamper);
  EXPECT_GE(n, 15);  // ~21 hand touchdowns in 10 s
  EXPECT_EQ(nSpringDamper, n);
  EXPECT_LT(mine, theirs);
}

TEST(LinearlyImplicitEuler, ImplicitContactAtTheLargeStepStableFor60s) {
  const CrawlRun r = runCrawl(Integrator::ImplicitContact, kLargeStep, 60);
  ASSERT_EQ(r.exit_code, 0) << r.error;
  EXPECT_FALSE(r.fell);
  EXPECT_GT(r.distance, 6.0);
}

TEST(LinearlyImplicitEuler, IntegratorNames) {
  for (Integrator i : {Integrator::SemiExplicitEuler, Integrator::ImplicitDamping, Integrator::ImplicitSpringDamper,
                       Integrator::ImplicitContact}) {
    Integrator back;
    ASSERT_TRUE(parseIntegrator(getIntegratorName(i), back));
    EXPECT_EQ(back, i);
  }
  Integrator x = Integrator::ImplicitDamping;
  EXPECT_FALSE(parseIntegrator("rk4", x));
  EXPECT_EQ(x, Integrator::ImplicitDamping);
  EXPECT_EQ(PhysicsOptions{}.integrator, Integrator::ImplicitContact);  // the default (issue 14)
}

}  // namespace
}  // namespace crawlsim
