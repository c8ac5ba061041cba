#include "control/ArmKinematics.h"

#include <algorithm>
#include <cmath>

namespace crawlsim {
namespace {

double wrapAngle(double a) {
  while (a > M_PI) a -= 2 * M_PI;
  while (a < -M_PI) a += 2 * M_PI;
  return a;
}

// The arm vector for given angles (see calcArmForwardKinematics), split into factors so
// that the Jacobian reuses them.
struct ArmTrig {
  double cf, sf, ca, sa, ce, se;
  explicit ArmTrig(const ArmAngles& q)
      : cf(std::cos(q.flex)), sf(std::sin(q.flex)), ca(std::cos(q.abd)), sa(std::sin(q.abd)),
        ce(std::cos(q.elbow)), se(std::sin(q.elbow)) {}
};

}  // namespace

ArmGeometry calcArmGeometry(const RobotModel& m, Hand hand) {
  ArmGeometry a;
  a.side = hand == Hand::Left ? 1.0 : -1.0;
  a.shoulder = {m.torso.shoulder_height, a.side * m.torso.shoulder_lateral, 0.0};
  a.upper = m.upper_arm.length;
  a.lower = m.contact.hand_offset;
  Limb limb = armOf(hand);
  const auto& f = m.joint(limb, LimbJoint::Flex);
  const auto& b = m.joint(limb, LimbJoint::Abd);
  const auto& e = m.joint(limb, LimbJoint::Distal);
  a.flex_min = f.min, a.flex_max = f.max;
  a.abd_min = b.min, a.abd_max = b.max;
  a.elbow_min = e.min, a.elbow_max = e.max;
  return a;
}

// Zero pose: the arm along -x of the torso. Flexion turns it about -y (toward -z, the
// chest side), abduction about the flexed -z*side axis (away from the body), the elbow
// about -y of the upper arm (forearm forward). With vx = -(L1 + L2 cos e), vz = -L2 sin e:
//   p - shoulder = (cf ca vx - sf vz, -side sa vx, sf ca vx + cf vz).
Eigen::Vector3d calcArmForwardKinematics(const ArmGeometry& arm, const ArmAngles& q) {
  ArmTrig t(q);
  double vx = -(arm.upper + arm.lower * t.ce);
  double vz = -arm.lower * t.se;
  return arm.shoulder + Eigen::Vector3d(t.cf * t.ca * vx - t.sf * vz, -arm.side * t.sa * vx,
                                        t.sf * t.ca * vx + t.cf * vz);
}

Eigen::Matrix3d calcArmJacobian(const ArmGeometry& arm, const ArmAngles& q) {
  ArmTrig t(q);
  double vx = -(arm.upper + arm.lower * t.ce);
  double vz = -arm.lower * t.se;
  double dvx = arm.lower * t.se;   // d vx / d e
  double dvz = -arm.lower * t.ce;  // d vz / d e
  Eigen::Matrix3d J;
  // column 0: d/d flex
  J(0, 0) = -t.sf * t.ca * vx - t.cf * vz;
  J(1, 0) = 0;
  J(2, 0) = t.cf * t.ca * vx - t.sf * vz;
  // column 1: d/d abd
  J(0, 1) = -t.cf * t.sa * vx;
  J(1, 1) = -arm.side * t.ca * vx;
  J(2, 1) = -t.sf * t.sa * vx;
  // column 2: d/d elbow
  J(0, 2) = t.cf * t.ca * dvx - t.sf * dvz;
  J(1, 2) = -arm.side * t.sa * dvx;
  J(2, 2) = t.sf * t.ca * dvx + t.cf * dvz;
  return J;
}

double calcArmMaxReach(const ArmGeometry& arm) {
  const double L1 = arm.upper, L2 = arm.lower;
  // cos over [elbow_min, elbow_max] is largest at a multiple of 2 pi inside it, else at an
  // end (cos has its maxima only there).
  double c = std::max(std::cos(arm.elbow_min), std::cos(arm.elbow_max));
  if (!(arm.elbow_max - arm.elbow_min < 2 * M_PI) || std::ceil(arm.elbow_min / (2 * M_PI)) * 2 * M_PI <= arm.elbow_max)
    c = 1.0;
  return std::sqrt(std::max(0.0, L1 * L1 + L2 * L2 + 2 * L1 * L2 * c));
}

ArmIkResult solveArmIk(const ArmGeometry& arm, const Eigen::Vector3d& target) {
  ArmIkResult r;
  if (!target.allFinite()) {
    r.reason = "target is not finite";
    r.excess = INFINITY;
    return r;
  }
  const Eigen::Vector3d p = target - arm.shoulder;
  const double L1 = arm.upper, L2 = arm.lower;
  r.distance = p.norm();
  const double dMax = L1 + L2, dMin = std::abs(L1 - L2);
  if (r.distance > dMax) {
    r.reason = "too far";
    r.excess = r.distance - dMax;
    return r;
  }
  if (r.distance < dMin) {
    r.reason = "too close";
    r.excess = dMin - r.distance;
    return r;
  }
  double ce = (r.distance * r.distance - L1 * L1 - L2 * L2) / (2 * L1 * L2);
  ce = std::clamp(ce, -1.0, 1.0);
  const double e = std::acos(ce);  // the positive-elbow solution
  const double vx = -(L1 + L2 * ce);
  const double vz = -L2 * std::sin(e);
  // p_y = -side sa vx = side sa (L1 + L2 ce)
  const double reachY = L1 + L2 * ce;
  double sa = reachY > 1e-12 ? arm.side * p.y() / reachY : 2.0;
  if (std::abs(sa) > 1.0) {
    r.reason = "out of the abduction plane";
    r.excess = std::abs(p.y()) - std::abs(reachY);
    return r;
  }
  auto outside = [](double v, double lo, double hi) {
    return v < lo ? lo - v : (v > hi ? v - hi : 0.0);
  };
  // Two abduction branches give the same hand position: a and pi - a (with another
  // flexion). Take the first that lies in the joint ranges, else report the closer one.
  const double a0 = std::asin(sa);
  r.excess = INFINITY;
  for (double a : {a0, M_PI - a0}) {
    const double W = std::cos(a) * vx;
    // (px, pz) is (W, vz) turned by flex in the x-z plane.
    const double f = wrapAngle(std::atan2(p.z(), p.x()) - std::atan2(vz, W));
    const double of = outside(f, arm.flex_min, arm.flex_max);
    const double oa = outside(a, arm.abd_min, arm.abd_max);
    const double oe = outside(e, arm.elbow_min, arm.elbow_max);
    const double ex = std::max({of, oa, oe});
    if (ex == 0) {
      r.angles = {f, a, e};
      r.excess = 0;
      r.reason.clear();
      r.reachable = true;
      return r;
    }
    if (ex < r.excess) {
      r.angles = {f, a, e};
      r.excess = ex;
      r.reason = of > 0 ? "joint limit: shoulder_flex" : (oa > 0 ? "joint limit: shoulder_abd" : "joint limit: elbow");
    }
  }
  return r;
}

ArmAngles solveArmIkNearest(const ArmGeometry& arm, const Eigen::Vector3d& target, ArmAngles q, int iterations) {
  constexpr double kDamping = 1e-4;  // m^2: keeps the step bounded near the straight arm
  auto clampToRanges = [&arm](ArmAngles a) {
    return ArmAngles{std::clamp(a.flex, arm.flex_min, arm.flex_max), std::clamp(a.abd, arm.abd_min, arm.abd_max),
                     std::clamp(a.elbow, arm.elbow_min, arm.elbow_max)};
  };
  q = clampToRanges(q);
  for (int i = 0; i < iterations; ++i) {
    const Eigen::Vector3d err = target - calcArmForwardKinematics(arm, q);
    if (err.norm() < 1e-7) break;
    const Eigen::Matrix3d J = calcArmJacobian(arm, q);
    const Eigen::Vector3d dq = J.transpose() * (J * J.transpose() + kDamping * Eigen::Matrix3d::Identity()).ldlt().solve(err);
    q = clampToRanges({q.flex + dq.x(), q.abd + dq.y(), q.elbow + dq.z()});
  }
  return q;
}

}  // namespace crawlsim
