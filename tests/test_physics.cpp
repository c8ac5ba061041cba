// Oracle tests of the Simbody crawler (src/physics): free fall, static support, joint
// stops and servo saturation, energy of the conservative system. Each expected value is
// derived here from first principles, not read back from the implementation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <array>
#include <cstdio>

#include "ModelLoader.h"
#include "physics/CrawlerSystem.h"

namespace crawlsim {
namespace {

RobotModel defaultModel() { return loadRobotModel(CRAWLSIM_MODEL_DIR "/icub_crawler.lua"); }

// The model's gravity (models/icub_crawler.lua: 9.81 m/s^2), which CrawlerSystem applies.
const double kG = defaultModel().gravity;

struct Com {
  Eigen::Vector3d p, v;
};
Com calcCom(CrawlerSystem& sys) {
  RobotSensors s;
  sys.readSensors(s);
  return {s.com_position, s.com_velocity};
}

// 1. Free fall. Servo torques and joint stops are internal, so the centre of mass moves
// under gravity alone. The robot starts at rest exactly at its servo targets, so no joint
// moves and the torso does not rotate: the fall is a rigid translation. Semi-explicit
// Euler (u first, then q with the new u) gives, after n steps of h,
//   v_n = -g n h,   z_n = z0 - g h^2 n (n + 1) / 2 = z0 - g t^2 / 2 - g h t / 2,
// i.e. an O(h) position error of exactly g h t / 2 (1.47 mm at t = 0.3 s, h = 1 ms).
TEST(Physics, FreeFallCentreOfMass) {
  PhysicsOptions opt;
  opt.start_clearance = 1.0;
  opt.step = 0.001;  // the figures below are for 1 ms; the bound holds for any h
  const RobotModel model = defaultModel();
  CrawlerSystem sys(model, opt);
  sys.initialize();
  const double h = opt.step;
  const Com c0 = calcCom(sys);
  ASSERT_NEAR(c0.v.norm(), 0.0, 1e-15);
  RobotSensors sensors;
  sys.readSensors(sensors);
  for (const auto& c : sensors.contact) ASSERT_FALSE(c.touching);

  // Indexed by the integrator's own time: the step count is checked separately
  // (StepAdvancesTimeByOneStep).
  double maxDiscreteErr = 0, maxContinuousErr = 0, maxHorizontalV = 0, maxVzErr = 0;
  long n = 0;
  while (sys.getTime() < 0.3 - 0.5 * h) {
    sys.step();
    const double t = sys.getTime();
    const long k = std::lround(t / h);
    ASSERT_NEAR(t, k * h, 1e-12);
    n = k;
    const Com c = calcCom(sys);
    const double zContinuous = c0.p[2] - 0.5 * kG * t * t;
    const double zEuler = c0.p[2] - 0.5 * kG * h * h * k * (k + 1.0);
    const double errContinuous = std::abs(c.p[2] - zContinuous);
    // Analytic bound of the semi-explicit Euler error (plus round-off).
    ASSERT_LE(errContinuous, 0.5 * kG * h * t + 1e-9) << "t=" << t;
    maxContinuousErr = std::max(maxContinuousErr, errContinuous);
    maxDiscreteErr = std::max(maxDiscreteErr, std::abs(c.p[2] - zEuler));
    maxVzErr = std::max(maxVzErr, std::abs(c.v[2] + kG * t));
    maxHorizontalV = std::max({maxHorizontalV, std::abs(c.v[0]), std::abs(c.v[1])});
    // Horizontal position of the COM stays put too.
    ASSERT_NEAR(c.p[0], c0.p[0], 1e-9);
    ASSERT_NEAR(c.p[1], c0.p[1], 1e-9);
  }
  ASSERT_EQ(n, 300);
  std::printf("free fall 0.3 s: |z - (z0 - g t^2/2)| max %.6e m (g h t/2 = %.6e), |z - z_euler| max %.3e m, "
              "|vz + g t| max %.3e m/s, horizontal |v| max %.3e m/s\n",
              maxContinuousErr, 0.5 * kG * h * n * h, maxDiscreteErr, maxVzErr, maxHorizontalV);
  EXPECT_LT(maxContinuousErr, 2e-3);
  // The error is the integrator's own, not a different g or a drift: z matches the
  // discrete solution to round-off, and the velocity is exact.
  EXPECT_LT(maxDiscreteErr, 1e-9);
  EXPECT_LT(maxVzErr, 1e-9);
  EXPECT_LT(maxHorizontalV, 1e-9);
  // The robot did not touch anything during the fall.
  sys.readSensors(sensors);
  for (const auto& c : sensors.contact) EXPECT_FALSE(c.touching);
}

// Each step() advances the state by exactly one step of options().step (the header's
// contract, and what Simulation::step assumes when it advances the controller by h).
TEST(Physics, StepAdvancesTimeByOneStep) {
  CrawlerSystem sys(defaultModel(), PhysicsOptions{});
  sys.initialize();
  const double h = sys.getOptions().step;
  ASSERT_EQ(sys.getTime(), 0.0);
  for (int k = 1; k <= 5; ++k) {
    sys.step();
    EXPECT_NEAR(sys.getTime(), k * h, 1e-12) << "after step() call " << k;
  }
}

// The sensors after `seconds` of the crawl posture held by the servos (no CPG).
RobotSensors calcRestingSensors(const RobotModel& model, double seconds) {
  CrawlerSystem sys(model, PhysicsOptions{});
  sys.initialize();
  const int n = static_cast<int>(std::lround(seconds / sys.getOptions().step));
  for (int k = 0; k < n; ++k) sys.step();
  RobotSensors s;
  sys.readSensors(s);
  return s;
}

// 2. Static support: the crawl posture held by the servos, no CPG. At rest the ground
// carries the whole weight, M g = 22.55 * 9.81 = 221.2 N.
TEST(Physics, StaticSupportCarriesTheWeight) {
  const RobotModel model = defaultModel();
  const RobotSensors s = calcRestingSensors(model, 2.0);
  const double weight = model.totalMass() * kG;
  double sum = 0;
  for (int i = 0; i < kNumContactSites; ++i) {
    const auto& c = s.contact[i];
    sum += c.normal_force;
    std::printf("  %-16s touching=%d depth=%8.5f m  Fn=%8.3f N\n", std::string(kContactSiteNames[i]).c_str(),
                c.touching, c.depth, c.normal_force);
    if (!isSupportSite(static_cast<ContactSite>(i))) {
      EXPECT_FALSE(c.touching) << kContactSiteNames[i] << " touches the ground";
    }
  }
  const double speed = s.torso_velocity.norm();
  std::printf("static support after 2 s: sum Fn = %.4f N, M g = %.4f N, ratio %.5f; torso speed %.3e m/s\n",
              sum, weight, sum / weight, speed);
  EXPECT_NEAR(sum / weight, 1.0, 0.02);
  EXPECT_LT(speed, 0.01);
  // Hands and knees carry it (the crawl posture's design).
  for (ContactSite site : {ContactSite::LeftHand, ContactSite::RightHand, ContactSite::LeftKnee, ContactSite::RightKnee})
    EXPECT_TRUE(s.contact[index(site)].touching) << kContactSiteNames[index(site)];
}

// The stick-slip friction's stretch, as the sensors read it (ContactReading::stretch): the
// spring on the material point's travel since touchdown, capped at the Coulomb force. After
// each step, for a hand that touched before and after it: |stretch| <= mu fn / k, and while
// under that cap the stretch grew by exactly h times the step-end slip velocity; past it the
// stretch has the cap's length in the grown stretch's direction. The arms' shoulders are
// swung +-0.5 rad at 1.5 Hz from rest so that the hands both stick and slide.
TEST(Physics, FrictionStretchIsTheSlipSinceTouchdownCappedAtTheCoulombForce) {
  const RobotModel model = defaultModel();
  CrawlerSystem sys(model, PhysicsOptions{});
  sys.initialize();
  const double h = sys.getOptions().step, k = model.contact.tangential_stiffness;
  ASSERT_GT(k, 0);
  JointCommand cmd = sys.getInitialCommand();
  RobotSensors before, after;
  sys.readSensors(before);
  int stuck = 0, capped = 0;
  const int n = static_cast<int>(std::lround(3.0 / h));
  for (int step = 0; step < n; ++step) {
    const double t = step * h;
    for (Limb arm : {Limb::LeftArm, Limb::RightArm}) {
      const int f = jointIndex(arm, LimbJoint::Flex);
      const double w = 2 * M_PI * 1.5, on = t > 1.0 ? 1.0 : 0.0;
      cmd.target[f] = model.joints[f].posture + on * 0.5 * std::sin(w * (t - 1.0));
      cmd.target_rate[f] = on * 0.5 * w * std::cos(w * (t - 1.0));
    }
    sys.setCommand(cmd);
    sys.step();
    sys.readSensors(after);
    for (int hi = 0; hi < 2; ++hi) {
      const ContactReading &c0 = before.contact[hi], &c1 = after.contact[hi];
      if (!c1.touching) {
        EXPECT_EQ(c1.stretch.norm(), 0.0) << "hand " << hi << " off the ground at t " << after.time;
        continue;
      }
      const double cap = model.contact.friction * c1.normal_force / k;
      ASSERT_LE(c1.stretch.norm(), cap * (1 + 1e-12) + 1e-15) << "hand " << hi << " at t " << after.time;
      if (!c0.touching) continue;
      const Eigen::Vector3d grown = c0.stretch + h * c1.slip_velocity;
      if (grown.norm() <= cap) {
        ++stuck;
        EXPECT_LT((c1.stretch - grown).norm(), 1e-14) << "hand " << hi << " sticking at t " << after.time;
      } else if (cap == 0) {  // touching but not pressing (separating): no spring force, no stretch
        EXPECT_EQ(c1.stretch.norm(), 0.0) << "hand " << hi << " at t " << after.time;
      } else {
        ++capped;
        EXPECT_NEAR(c1.stretch.norm(), cap, 1e-14) << "hand " << hi << " sliding at t " << after.time;
        EXPECT_LT((c1.stretch.normalized() - grown.normalized()).norm(), 1e-12) << "hand " << hi << " at t " << after.time;
      }
    }
    before = after;
  }
  std::printf("hand steps: %d sticking, %d at the Coulomb cap\n", stuck, capped);
  EXPECT_GT(stuck, 100);   // both branches exercised
  EXPECT_GT(capped, 10);
}

// The gravity applied is the model's: the same robot in a model world of half the gravity
// rests on the ground with half the weight.
TEST(Physics, GravityIsTheModels) {
  RobotModel model = defaultModel();
  model.gravity = 0.5 * kG;
  const RobotSensors s = calcRestingSensors(model, 2.0);
  double sum = 0;
  for (const auto& c : s.contact) sum += c.normal_force;
  EXPECT_NEAR(sum / (model.totalMass() * model.gravity), 1.0, 0.02);
}

// 3. Joint stops and servo saturation. Done in free fall (start 6 m up, 1 s of fall):
// uniform gravity exerts no torque in the falling frame and the total angular momentum
// stays zero, so once the transient has died out each elbow is in exact static balance
// between its servo and its stop, with no contact or weight in the way.
//   Stop (the Hunt-Crossley stop of JointForce, at rest): torque -k_stop p, p = q - max.
//   Servo: clamp(kp (target - q), +-torque_limit).
// Left elbow, target = max + 0.5: kp (0.5 - p) >> torque_limit, so p = torque_limit / k_stop
//   = 20 / 300 = 0.0667 rad (an unclamped servo would give kp 0.5 / (kp + k_stop) = 0.167).
// Right elbow, target = max + 0.1: kp (0.1 - p) = k_stop p, p = kp 0.1 / (kp + k_stop)
//   = 0.0333 rad, servo torque 10 N·m < 20: not saturated.
struct ElbowStopRun {
  double pL = 0, pR = 0, maxOvershootL = 0, qdotL = 0, qdotR = 0;
  double minL = 1e9, maxL = -1e9;  // range of pL over the last 0.2 s
  std::array<double, kNumJoints> q{}, target{};
};
ElbowStopRun runElbowsIntoStops(const RobotModel& model, const PhysicsOptions& opt) {
  CrawlerSystem sys(model, opt);
  sys.initialize();
  const int le = jointIndex(Limb::LeftArm, LimbJoint::Distal), re = jointIndex(Limb::RightArm, LimbJoint::Distal);
  JointCommand cmd = sys.getInitialCommand();
  cmd.target[le] = model.joints[le].max + 0.5;
  cmd.target[re] = model.joints[re].max + 0.1;
  sys.setCommand(cmd);
  ElbowStopRun r;
  RobotSensors s;
  const int n = static_cast<int>(std::lround(1.0 / opt.step));
  for (int k = 0; k < n; ++k) {
    sys.step();
    sys.readSensors(s);
    const double p = s.q[le] - model.joints[le].max;
    r.maxOvershootL = std::max(r.maxOvershootL, p);
    if (k >= n - static_cast<int>(0.2 / opt.step)) {
      r.minL = std::min(r.minL, p);
      r.maxL = std::max(r.maxL, p);
    }
  }
  for (const auto& c : s.contact) EXPECT_FALSE(c.touching);  // still in the air
  r.pL = s.q[le] - model.joints[le].max;
  r.pR = s.q[re] - model.joints[re].max;
  r.qdotL = s.qdot[le];
  r.qdotR = s.qdot[re];
  r.q = s.q;
  r.target = cmd.target;
  return r;
}

// At h = 1 ms with stop dissipation 0.5 s/rad (stable there: c h / I = 1.0; the default
// 2 ms step needs the default 0.2, see the next test).
TEST(Physics, JointStopAndTorqueSaturation) {
  const RobotModel model = defaultModel();
  PhysicsOptions opt;
  opt.start_clearance = 6.0;
  opt.step = 0.001;
  opt.stop_dissipation = 0.5;
  const ElbowStopRun r = runElbowsIntoStops(model, opt);
  const int le = jointIndex(Limb::LeftArm, LimbJoint::Distal), re = jointIndex(Limb::RightArm, LimbJoint::Distal);
  const JointSpec& L = model.joints[le];
  const JointSpec& R = model.joints[re];
  const double kStop = opt.stop_stiffness;
  const double expectL = L.torque_limit / kStop;
  const double expectR = R.kp * 0.1 / (R.kp + kStop);
  std::printf("joint stops (stop_dissipation %.1f): left elbow beyond max by %.6f rad (expected %.6f, saturated; "
              "max during the move %.4f), right by %.6f rad (expected %.6f), qdot %.2e %.2e\n",
              opt.stop_dissipation, r.pL, expectL, r.maxOvershootL, r.pR, expectR, r.qdotL, r.qdotR);
  ASSERT_GT(L.kp * (0.5 - expectL), L.torque_limit);  // the premise: saturated
  ASSERT_LT(R.kp * (0.1 - expectR), R.torque_limit);  // ... and not saturated
  EXPECT_LT(r.maxOvershootL, 0.1);  // the soft stop holds during the move too
  EXPECT_NEAR(r.pL, expectL, 1e-4);
  EXPECT_NEAR(r.pR, expectR, 1e-4);
  // Steady error of the saturated servo: the stop torque it balances is the torque limit.
  EXPECT_NEAR(kStop * r.pL, L.torque_limit, 0.03);
  EXPECT_LT(std::abs(r.qdotL), 1e-3);
  EXPECT_LT(std::abs(r.qdotR), 1e-3);
  // The other joints still hold their posture (they carry no load in free fall).
  for (int j = 0; j < kNumJoints; ++j)
    if (j != le && j != re) {
      EXPECT_NEAR(r.q[j], r.target[j], 1e-3) << kJointNames[j];
    }
}

// Same with the explicit step at 2 ms (the default before issue 14). The Hunt-Crossley stop
// adds a damping k_stop d p at the saturated penetration p = 0.0667 rad; the forearm's
// inertia about the elbow is ~0.0096 kg·m² (1 kg, COM 0.082 m out, plus the cylinder). With
// d = 0.5 that is 10 N·m·s/rad and c h / I = 10 * 0.002 / 0.0096 = 2.1 > 2: the explicit
// damping term is unstable and the elbow chatters against the stop. The default d = 0.2 gives 0.8.
TEST(Physics, JointStopComesToRestWithTheExplicitStep) {
  const RobotModel model = defaultModel();
  PhysicsOptions opt;
  opt.integrator = Integrator::SemiExplicitEuler;
  opt.step = 0.002;
  opt.start_clearance = 6.0;
  const ElbowStopRun r = runElbowsIntoStops(model, opt);
  const double expectL = model.joints[jointIndex(Limb::LeftArm, LimbJoint::Distal)].torque_limit / opt.stop_stiffness;
  std::printf("joint stops (default stop_dissipation %.1f): left elbow beyond max by %.6f rad (expected %.6f), "
              "last 0.2 s in [%.5f, %.5f], max %.4f, qdot %.3f\n",
              opt.stop_dissipation, r.pL, expectL, r.minL, r.maxL, r.maxOvershootL, r.qdotL);
  // Less stop damping than above: the forearm, driven at the torque limit, overshoots
  // the 0.0667 rad rest penetration to ~0.125 rad before it settles.
  EXPECT_LT(r.maxOvershootL, 0.15);
  EXPECT_LT(r.maxL - r.minL, 1e-4) << "the elbow still moves against its stop after 0.8 s";
  EXPECT_NEAR(r.pL, expectL, 1e-3);
  EXPECT_LT(std::abs(r.qdotL), 1e-3);
}

// The default PhysicsOptions (implicit-spring-damper, 5 ms: the stop's damping and stiffness
// taken at the end of the step): the elbow comes to rest on its stop at the torque limit, no
// chatter.
TEST(Physics, JointStopComesToRestWithDefaultOptions) {
  const RobotModel model = defaultModel();
  PhysicsOptions opt;
  opt.start_clearance = 6.0;
  const ElbowStopRun r = runElbowsIntoStops(model, opt);
  const double expectL = model.joints[jointIndex(Limb::LeftArm, LimbJoint::Distal)].torque_limit / opt.stop_stiffness;
  std::printf("joint stops (%s, %.0f ms): left elbow beyond max by %.6f rad (expected %.6f), last 0.2 s in "
              "[%.5f, %.5f], max %.4f, qdot %.3f\n",
              getIntegratorName(opt.integrator), 1e3 * opt.step, r.pL, expectL, r.minL, r.maxL, r.maxOvershootL,
              r.qdotL);
  EXPECT_LT(r.maxL - r.minL, 1e-4) << "the elbow still moves against its stop after 0.8 s";
  EXPECT_NEAR(r.pL, expectL, 1e-3);
  EXPECT_LT(std::abs(r.qdotL), 1e-3);
}

// 4. Energy. Every force made conservative: frictionless undamped contact, undamped
// joint stops, servos without damping. Each potential is in calcEnergy(): gravity, the
// contact springs, the stops, and the servo springs (exact while the targets are held,
// saturation included). The robot drops 5 cm, lands and bounces.
struct EnergyRun {
  double e0 = 0, eBeforeImpact = 0, tImpact = -1, eEnd = 0, maxDevAfterImpact = 0, maxDev = 0, maxKe = 0;
};
EnergyRun runEnergy(bool servoSprings, double h, double afterImpact) {
  RobotModel model = defaultModel();
  for (auto& j : model.joints) {
    j.kd = 0;
    if (!servoSprings) j.kp = 0;
  }
  model.contact.dissipation = 0;
  model.contact.tangential_dissipation = 0;
  model.contact.friction = 0;
  model.contact.knee_friction = 0;  // separate coefficient of the knee pads
  PhysicsOptions opt;
  // Semi-explicit Euler's energy behaviour (the implicit integrators damp by design).
  opt.integrator = Integrator::SemiExplicitEuler;
  opt.step = h;
  opt.start_clearance = 0.05;
  opt.stop_dissipation = 0;
  CrawlerSystem sys(model, opt);
  sys.initialize();
  EnergyRun r;
  r.e0 = r.eBeforeImpact = sys.calcEnergy();
  RobotSensors s;
  auto record = [&] {
    const double e = sys.calcEnergy();
    r.maxDev = std::max(r.maxDev, std::abs(e - r.e0));
    r.maxKe = std::max(r.maxKe, sys.calcKineticEnergy());
    return e;
  };
  while (sys.getTime() < 1.0 && r.tImpact < 0) {  // fall until the first contact
    sys.step();
    sys.readSensors(s);
    const double e = record();
    bool touching = false;
    for (const auto& c : s.contact) touching = touching || c.touching;
    if (touching) {
      r.tImpact = sys.getTime();
    } else {
      r.eBeforeImpact = e;
    }
  }
  if (r.tImpact < 0) return r;
  while (sys.getTime() < r.tImpact + afterImpact - 0.5 * h) {
    sys.step();
    r.maxDevAfterImpact = std::max(r.maxDevAfterImpact, std::abs(record() - r.eBeforeImpact));
  }
  r.eEnd = sys.calcEnergy();
  return r;
}

// Before impact the robot falls rigidly; semi-explicit Euler's energy error is then exact:
// E_n - E_0 = -M g^2 h t / 2 (from z_n and v_n of the free-fall test). After impact the
// error stays bounded, here within 2 %.
TEST(Physics, EnergyIsConservedWithUndampedServos) {
  const double h = 0.001;
  const EnergyRun r = runEnergy(true, h, 0.5);
  ASSERT_GT(r.tImpact, 0) << "never landed";
  const double tFree = std::sqrt(2 * 0.05 / kG);  // 0.101 s
  const double mass = defaultModel().totalMass();
  const double tLast = r.tImpact - h;  // time of eBeforeImpact
  std::printf("energy, undamped servos: E0 = %.6f J, before impact (t=%.3f s) %.6f J (expected %.6f), "
              "after 0.5 s of bouncing %.6f J: drift %.4f %%, max |E - E_before| %.4f J (%.4f %%), max KE %.3f J\n",
              r.e0, tLast, r.eBeforeImpact, r.e0 - 0.5 * mass * kG * kG * h * tLast, r.eEnd,
              100 * (r.eEnd - r.eBeforeImpact) / r.eBeforeImpact, r.maxDevAfterImpact,
              100 * r.maxDevAfterImpact / r.eBeforeImpact, r.maxKe);
  EXPECT_NEAR(r.tImpact, tFree, 0.005);
  EXPECT_NEAR(r.eBeforeImpact, r.e0 - 0.5 * mass * kG * kG * h * tLast, 1e-6);
  EXPECT_NEAR(r.eEnd, r.eBeforeImpact, 0.02 * r.eBeforeImpact);
  EXPECT_LT(r.maxDevAfterImpact, 0.02 * r.eBeforeImpact);
  // The bounce actually happened (kinetic energy of the 5 cm drop: M g 0.05 = 11 J).
  EXPECT_GT(r.maxKe, 0.8 * mass * kG * 0.05);
}

// The limp robot (kp = kd = 0 too): limbs fly into their stops and the ground at up to
// several m/s. Simbody's SemiExplicitEuler is the "gamer" form u1 = u0 + h udot(q0, u0),
// not exactly symplectic for a multibody (q-dependent mass matrix, Coriolis terms), and the
// stops and contacts are stiff for 1 ms (h omega ~ 0.3), so the 2 % bound does not hold
// at h = 1 ms (measured ~5 % peak). What must hold for conservative forces is that the
// error is the integrator's: first order in h. Over the impact (to 0.15 s after it) the
// trajectories of different h stay close, so the peak error halves with h.
TEST(Physics, EnergyErrorOfTheLimpRobotIsFirstOrder) {
  const EnergyRun a = runEnergy(false, 0.001, 0.15), b = runEnergy(false, 0.0005, 0.15),
                  c = runEnergy(false, 0.00025, 0.15);
  ASSERT_GT(a.tImpact, 0);
  const EnergyRun full = runEnergy(false, 0.001, 0.5);
  std::printf("energy, limp robot: E0 = %.4f J; max |E - E0| over the impact: h=1 ms %.4f J (%.3f %%), "
              "0.5 ms %.4f J, 0.25 ms %.4f J (ratios %.3f, %.3f); 0.5 s after impact at 1 ms: E %.4f J "
              "(drift %.3f %% of E_before), max |E - E0| %.4f J (%.3f %%)\n",
              a.e0, a.maxDev, 100 * a.maxDev / a.e0, b.maxDev, c.maxDev, a.maxDev / b.maxDev, b.maxDev / c.maxDev,
              full.eEnd, 100 * (full.eEnd - full.eBeforeImpact) / full.eBeforeImpact, full.maxDev,
              100 * full.maxDev / full.e0);
  EXPECT_NEAR(a.maxDev / b.maxDev, 2.0, 0.4);
  EXPECT_NEAR(b.maxDev / c.maxDev, 2.0, 0.4);
  EXPECT_LT(c.maxDev, 0.02 * c.e0);
  EXPECT_LT(full.maxDev, 0.08 * full.e0);  // bounded: no blow-up over 0.5 s
}

}  // namespace
}  // namespace crawlsim
