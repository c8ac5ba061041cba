#include "physics/CrawlerSystem.h"

#include <cmath>
#include <map>
#include <stdexcept>

#include "physics/CrawlerSystemImpl.h"
#include "physics/UrdfMultibody.h"

using namespace SimTK;

namespace crawlsim {
namespace {

Vec3 toVec3(const Vec3d& v) { return Vec3(v.x, v.y, v.z); }

// Body frames are aligned with the torso in the zero pose; every segment points along
// -x of its body frame from its proximal joint.
Body::Rigid segmentBody(const SegmentSpec& s) {
  const double half = 0.5 * s.length;
  Vec3 com(-s.com_fraction * s.length, 0, 0);
  Inertia aboutCom = s.mass * UnitInertia::cylinderAlongX(s.radius, half);
  return Body::Rigid(MassProperties(s.mass, com, aboutCom.shiftFromMassCenter(com, s.mass)));
}

// Torso = pelvis + trunk + head welded (crawling uses no torso joints): each part an
// ellipsoid around its centre of mass, sized from its contact radius.
Body::Rigid torsoBody(const TorsoSpec& t) {
  struct Part { double m; Vec3 c; double r; };
  const Part parts[] = {{t.pelvis_mass, toVec3(t.pelvis_com), t.pelvis_radius},
                        {t.trunk_mass, toVec3(t.trunk_com), t.trunk_radius},
                        {t.head_mass, toVec3(t.head_com), t.head_radius}};
  double m = 0;
  Vec3 com(0);
  for (const auto& p : parts) { m += p.m; com += p.m * p.c; }
  com /= m;
  Inertia aboutOrigin(0);
  for (const auto& p : parts) {
    // Wider (y) than deep (z): iCub's trunk is ~0.2 m wide, ~0.12 m deep.
    Inertia ic = p.m * UnitInertia::ellipsoid(p.r, 1.3 * p.r, 0.8 * p.r);
    aboutOrigin += ic.shiftFromMassCenter(p.c, p.m);
  }
  return Body::Rigid(MassProperties(m, com, aboutOrigin));
}

// Frame whose x axis is `x` and y axis is `y` (given in the parent frame).
Rotation frameFromAxes(const Vec3& x, const Vec3& y) {
  return Rotation(UnitVec3(x), XAxis, y, YAxis);
}

// No friction spring stretched (SimTK::Vec3's default constructor leaves it undefined).
CrawlerSystem::Impl::Stretch zeroStretch() {
  CrawlerSystem::Impl::Stretch z;
  z.fill(Vec3(0));
  return z;
}

CrawlerSystem::Impl::PalmTurn zeroPalmTurn() { return {Vec3(0), Vec3(0)}; }

// --- Each actuated joint: its torque-limited PD servo toward the commanded angle and
// rate, plus its compliant limit stop. ---
struct JointTorque {
  double tau = 0;
  double damping = 0, stiffness = 0;  // -dtau/du, -dtau/dq where the law is smooth
  double servo_stiffness = 0;         // the servo's part of `stiffness` (kp while not saturated)
};
JointTorque calcJointTorque(const JointSpec& spec, double target, double target_rate, double q, double u,
                            double kStop, double dStop) {
  JointTorque r;
  double tau = spec.kp * (target - q) + spec.kd * (target_rate - u);
  if (tau > -spec.torque_limit && tau < spec.torque_limit)
    r.damping = spec.kd, r.stiffness = spec.kp, r.servo_stiffness = spec.kp;
  tau = std::clamp(tau, -spec.torque_limit, spec.torque_limit);
  // Hunt-Crossley stop, as Force::MobilityLinearStop defines it: -k x (1 + d qdot)
  // beyond the upper bound, -k x (1 - d qdot) below the lower, never pulling.
  if (q > spec.max) {
    const double stop = -kStop * (q - spec.max) * (1 + dStop * u);
    tau += std::min(0.0, stop);
    if (stop < 0) r.damping += kStop * (q - spec.max) * dStop, r.stiffness += kStop * (1 + dStop * u);
  } else if (q < spec.min) {
    const double stop = -kStop * (q - spec.min) * (1 - dStop * u);
    tau += std::max(0.0, stop);
    if (stop > 0) r.damping -= kStop * (q - spec.min) * dStop, r.stiffness += kStop * (1 - dStop * u);
  }
  r.tau = tau;
  return r;
}

// All 12 actuated joints' servos and stops as one force element: as separate
// Force::MobilityLinearStop elements the stops cost a cache lookup each per step.
class JointForce : public Force::Custom::Implementation {
 public:
  explicit JointForce(CrawlerSystem::Impl* sys) : sys_(sys) {}
  // The held servo command and the first step's, discrete variables starting at the posture.
  void realizeTopology(State& s) const override {
    sys_->command_var =
        sys_->forces.allocateDiscreteVariable(s, Stage::Dynamics, new Value<JointCommand>(sys_->initial_command));
    sys_->first_command_var =
        sys_->forces.allocateDiscreteVariable(s, Stage::Dynamics, new Value<JointCommand>(sys_->initial_command));
  }
  void calcForce(const State& s, Vector_<SpatialVec>&, Vector_<Vec3>&, Vector& mobility) const override {
    const double kStop = sys_->options.stop_stiffness, dStop = sys_->options.stop_dissipation;
    const JointCommand& command = sys_->getHeldCommand(s);
    for (int n = 0; n < kNumJoints; ++n) {
      const double q = sys_->getJointAngle(s, n);
      const double u = sys_->getJointRate(s, n);
      const JointTorque t = calcJointTorque(sys_->model.joints[n], command.target[n], command.target_rate[n], q, u,
                                            kStop, dStop);
      sys_->applyJointTorque(s, n, t.tau, mobility);
    }
  }
  // Potential of the saturated servo spring (exact while the target is held) and of the
  // stop springs; damping excluded.
  Real calcPotentialEnergy(const State& s) const override {
    const double kStop = sys_->options.stop_stiffness;
    const JointCommand& command = sys_->getHeldCommand(s);
    Real pe = 0;
    for (int n = 0; n < kNumJoints; ++n) {
      const auto& spec = sys_->model.joints[n];
      const double q = sys_->getJointAngle(s, n);
      const double x = q > spec.max ? q - spec.max : q < spec.min ? q - spec.min : 0.0;
      pe += 0.5 * kStop * x * x;
      if (spec.kp <= 0) continue;
      const double e = std::abs(command.target[n] - q);
      const double eSat = spec.torque_limit / spec.kp;
      pe += e <= eSat ? 0.5 * spec.kp * e * e : spec.torque_limit * e - 0.5 * spec.torque_limit * eSat;
    }
    return pe;
  }

 private:
  CrawlerSystem::Impl* sys_;  // non-const for realizeTopology() to record the variable's index
};

// --- Ground contact of every sphere. ---
class GroundContactForce : public Force::Custom::Implementation {
 public:
  explicit GroundContactForce(CrawlerSystem::Impl* sys) : sys_(sys) {}
  // The friction springs' stretch, a discrete variable starting at zero.
  void realizeTopology(State& s) const override {
    sys_->stretch_var =
        sys_->forces.allocateDiscreteVariable(s, Stage::Dynamics, new Value<CrawlerSystem::Impl::Stretch>(zeroStretch()));
    sys_->palm_turn_var =
        sys_->forces.allocateDiscreteVariable(s, Stage::Dynamics, new Value<CrawlerSystem::Impl::PalmTurn>(zeroPalmTurn()));
  }
  void calcForce(const State& s, Vector_<SpatialVec>& bodyForces, Vector_<Vec3>&, Vector&) const override {
    const CrawlerSystem::Impl::Stretch& stretch = sys_->getStretch(s);
    for (const auto& site : sys_->sites) {
      const int i = static_cast<int>(&site - sys_->sites.data());
      SphereContact c = evalSphereContact(sys_->matter, s, site, sys_->model.contact, stretch[i]);
      if (!c.touching) continue;
      const MobilizedBody& mb = sys_->matter.getMobilizedBody(site.body);
      const Vec3 stationOnBody = mb.getBodyTransform(s).shiftBaseStationToFrame(c.point);
      mb.applyForceToBodyPoint(s, stationOnBody, c.force, bodyForces);
      if (i < 2 && sys_->model.contact.hasPalm())
        mb.applyBodyTorque(s, evalPalmTorque(sys_->matter, s, site, sys_->model.contact, c, sys_->getPalmTurn(s)[i]).torque,
                           bodyForces);
    }
  }
  Real calcPotentialEnergy(const State& s) const override {
    Real pe = 0;
    for (const auto& site : sys_->sites) {
      const Vec3 p = sys_->matter.getMobilizedBody(site.body).findStationLocationInGround(s, site.station);
      const double depth = site.radius - p[2];
      if (depth > 0) pe += 0.5 * sys_->model.contact.stiffness * depth * depth;
    }
    return pe;
  }

 private:
  CrawlerSystem::Impl* sys_;  // non-const for realizeTopology() to record the variable's index
};

}  // namespace

const char* getIntegratorName(Integrator integrator) {
  switch (integrator) {
    case Integrator::SemiExplicitEuler: return "semi-explicit-euler";
    case Integrator::ImplicitDamping: return "implicit-damping";
    case Integrator::ImplicitSpringDamper: return "implicit-spring-damper";
    case Integrator::ImplicitContact: return "implicit-contact";
  }
  return "?";
}

bool parseIntegrator(const std::string& name, Integrator& out) {
  for (Integrator i : {Integrator::SemiExplicitEuler, Integrator::ImplicitDamping, Integrator::ImplicitSpringDamper,
                       Integrator::ImplicitContact})
    if (name == getIntegratorName(i)) {
      out = i;
      return true;
    }
  return false;
}

SphereContact evalSphereContact(const SimbodyMatterSubsystem& matter, const State& s,
                                const SphereSite& site, const ContactSpec& spec, const Vec3& stretch) {
  SphereContact c;
  const MobilizedBody& mb = matter.getMobilizedBody(site.body);
  const Transform& X_GB = mb.getBodyTransform(s);
  const Vec3 centre = X_GB * site.station;
  c.depth = site.radius - centre[2];
  c.point = Vec3(centre[0], centre[1], 0);
  if (c.depth <= 0) return c;
  const SpatialVec& V = mb.getBodyVelocity(s);
  const Vec3 v = V[1] + V[0] % (c.point - X_GB.p());  // velocity of the body point at contact
  c.touching = true;  // geometric contact, even while separating faster than the spring
  const double fn = std::max(0.0, spec.stiffness * c.depth - spec.dissipation * v[2]);  // never pulls
  c.normal_force = fn;
  c.pressing = fn > 0;
  const Vec3 vt(v[0], v[1], 0);
  c.slip_velocity = vt;
  Vec3 ft;
  if (spec.tangential_stiffness > 0) {
    // Stick-slip: spring on the slip since touchdown plus damping, capped at mu fn.
    ft = -spec.tangential_stiffness * stretch - spec.tangential_dissipation * vt;
    const double cap = site.friction * fn, mag = ft.norm();
    c.sticking = !(mag > cap);
    if (mag > cap) ft *= cap / mag;
  } else {
    // Regularised Coulomb: |F_t| = mu fn |v_t| / sqrt(|v_t|^2 + vs^2), opposing slip.
    const double vs = spec.transition_velocity;
    ft = -(site.friction * fn / std::sqrt(vt.normSqr() + vs * vs)) * vt;
  }
  c.force = ft + Vec3(0, 0, fn);
  return c;
}

PalmTorque evalPalmTorque(const SimbodyMatterSubsystem& matter, const State& s, const SphereSite& site,
                          const ContactSpec& spec, const SphereContact& contact, const Vec3& turn) {
  PalmTorque p;
  if (!contact.touching) return p;
  const Vec3 w = matter.getMobilizedBody(site.body).getBodyAngularVelocity(s);
  p.turn_rate = Vec3(w[0], w[1], 0);
  p.stiffness = spec.tangential_stiffness * site.radius * site.radius;
  p.damping = spec.tangential_dissipation * site.radius * site.radius;
  Vec3 t = -p.stiffness * turn - p.damping * p.turn_rate;
  const double cap = 0.5 * spec.palm_length * contact.normal_force, mag = t.norm();
  p.sticking = !(mag > cap);
  if (mag > cap) t *= cap / mag;
  p.torque = t;
  return p;
}

CrawlerSystem::Impl::Impl(const RobotModel& m, const PhysicsOptions& opt)
    : model(m), options(opt), matter(system), forces(system) {
  Force::UniformGravity(forces, matter, Vec3(0, 0, -model.gravity));
  if (model.urdf) buildFromUrdf(*model.urdf);
  else buildHandMade();

  Force::Custom(forces, new JointForce(this));
  Force::Custom(forces, new GroundContactForce(this));
  for (int n = 0; n < kNumJoints; ++n) {
    initial_command.target[n] = model.joints[n].posture;
    initial_command.target_rate[n] = 0;
  }
  system.realizeTopology();  // allocates the held command (at initial_command) and the stretch
  state = system.getDefaultState();
}

void CrawlerSystem::Impl::buildHandMade() {
  const TorsoSpec& t = model.torso;
  torso = MobilizedBody::Free(matter.Ground(), Transform(), torsoBody(t), Transform());

  for (int n = 0; n < kNumLimbs; ++n) {
    const Limb limb = limbAt(n);
    const double side = isLeft(limb) ? 1.0 : -1.0;
    const bool arm = isArm(limb);
    const Vec3 root = arm ? Vec3(t.shoulder_height, side * t.shoulder_lateral, 0)
                          : Vec3(-t.hip_depth, side * t.hip_lateral, 0);
    // Universal: flexion about -y, then abduction about -z*side (away from the body).
    const Rotation R_TF = frameFromAxes(Vec3(0, -1, 0), Vec3(0, 0, -side));
    const SegmentSpec& prox = arm ? model.upper_arm : model.thigh;
    const SegmentSpec& dist = arm ? model.forearm : model.shank;
    proximal[n] = MobilizedBody::Universal(torso, Transform(R_TF, root), segmentBody(prox),
                                           Transform(R_TF, Vec3(0)));
    // Pin about z of its frame: elbow flexes about -y (forearm forward), knee about +y.
    const Rotation R_PF = arm ? frameFromAxes(Vec3(1, 0, 0), Vec3(0, 0, 1))
                              : frameFromAxes(Vec3(1, 0, 0), Vec3(0, 0, -1));
    // With a palm the hand is a body of its own on a ball wrist at its centre: the forearm
    // keeps the rest of the mass, placed so that the two have the rigid forearm's centre.
    SegmentSpec forearmAlone = dist;
    if (arm && model.contact.hasPalm()) {
      const double mh = model.contact.hand_mass, L = model.contact.hand_offset;
      forearmAlone.mass = dist.mass - mh;
      forearmAlone.com_fraction = (dist.com_fraction * dist.length * dist.mass - mh * L) / (forearmAlone.mass * dist.length);
    }
    distal[n] = MobilizedBody::Pin(proximal[n], Transform(R_PF, Vec3(-prox.length, 0, 0)),
                                   segmentBody(forearmAlone), Transform(R_PF, Vec3(0)));
    if (arm && model.contact.hasPalm()) {
      const double mh = model.contact.hand_mass, r = model.contact.hand_radius;
      const Body::Rigid handBody(MassProperties(mh, Vec3(0), mh * UnitInertia::sphere(r)));
      hand[isLeft(limb) ? 0 : 1] = MobilizedBody::Ball(distal[n], Transform(Vec3(-model.contact.hand_offset, 0, 0)), handBody,
                                                        Transform());
    }
  }

  // Contact spheres.
  const ContactSpec& c = model.contact;
  auto site = [&](ContactSite which, const MobilizedBody& body, Vec3 station, double r) {
    const bool knee = which == ContactSite::LeftKnee || which == ContactSite::RightKnee;
    sites[index(which)] = {body.getMobilizedBodyIndex(), station, r, knee ? c.knee_friction : c.friction};
  };
  const int LA = index(Limb::LeftArm), RA = index(Limb::RightArm);
  const int LL = index(Limb::LeftLeg), RL = index(Limb::RightLeg);
  if (c.hasPalm()) {
    site(ContactSite::LeftHand, hand[0], Vec3(0), c.hand_radius);
    site(ContactSite::RightHand, hand[1], Vec3(0), c.hand_radius);
  } else {
    site(ContactSite::LeftHand, distal[LA], Vec3(-c.hand_offset, 0, 0), c.hand_radius);
    site(ContactSite::RightHand, distal[RA], Vec3(-c.hand_offset, 0, 0), c.hand_radius);
  }
  site(ContactSite::LeftKnee, proximal[LL], Vec3(-model.thigh.length, 0, 0), c.knee_radius);
  site(ContactSite::RightKnee, proximal[RL], Vec3(-model.thigh.length, 0, 0), c.knee_radius);
  site(ContactSite::LeftFoot, distal[LL], Vec3(-c.foot_offset, 0, 0), c.foot_radius);
  site(ContactSite::RightFoot, distal[RL], Vec3(-c.foot_offset, 0, 0), c.foot_radius);
  site(ContactSite::Pelvis, torso, toVec3(t.pelvis_com), t.pelvis_radius);
  site(ContactSite::Trunk, torso, toVec3(t.trunk_com), t.trunk_radius);
  site(ContactSite::Head, torso, toVec3(t.head_com), t.head_radius);
  site(ContactSite::LeftUpperArm, proximal[LA], Vec3(-0.5 * model.upper_arm.length, 0, 0), model.upper_arm.radius);
  site(ContactSite::RightUpperArm, proximal[RA], Vec3(-0.5 * model.upper_arm.length, 0, 0), model.upper_arm.radius);

  // Flexion and abduction are the universal joint's two coordinates, the distal its pin's.
  for (int n = 0; n < kNumJoints; ++n) {
    const int limb = n / kJointsPerLimb, j = n % kJointsPerLimb;
    const bool dist = j == static_cast<int>(LimbJoint::Distal);
    slots[n].body = (dist ? distal[limb] : proximal[limb]).getMobilizedBodyIndex();
    slots[n].coordinate = j == static_cast<int>(LimbJoint::Abd) ? 1 : 0;
  }
}

void CrawlerSystem::Impl::buildFromUrdf(const UrdfCrawlerSpec& spec) {
  const UrdfModel& u = spec.urdf;
  std::map<int, double> welded;
  for (const UrdfHeldJoint& h : spec.held) welded[h.joint] = h.angle;
  const std::vector<MobilizedBodyIndex> bodyIndex = addUrdfBodies(matter, u, welded);
  torso = MobilizedBody::Free::updDowncast(matter.updMobilizedBody(bodyIndex[0]));
  torso_is_body_frame = false;
  Mat33 R;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) R(i, j) = spec.R_root_torso(i, j);
  X_BT = Transform(Rotation(R), Vec3(0));
  for (int n = 0; n < kNumJoints; ++n) {
    const UrdfDrive& d = spec.drive[n];
    slots[n].body = bodyIndex.at(u.joints.at(d.joint).child_body);
    slots[n].coordinate = 0;
    slots[n].sign = d.sign;
    slots[n].offset = d.offset;
  }
  // The viewer draws each limb's proximal and distal segment from these.
  for (int l = 0; l < kNumLimbs; ++l) {
    proximal[l] = matter.getMobilizedBody(slots[jointIndex(limbAt(l), LimbJoint::Abd)].body);
    distal[l] = matter.getMobilizedBody(slots[jointIndex(limbAt(l), LimbJoint::Distal)].body);
  }
  for (int i = 0; i < kNumContactSites; ++i) {
    const UrdfSiteSpec& site = spec.sites[i];
    const UrdfFrame& f = u.frames.at(site.frame);
    const Eigen::Vector3d station = f.placement.rotation * site.offset + f.placement.position;
    sites[i] = {bodyIndex.at(f.body), Vec3(station.x(), station.y(), station.z()), site.radius, site.friction};
  }
}

void CrawlerSystem::Impl::calcForces(const State& s, Vector& mobility, Vector_<SpatialVec>& body,
                                     ForceJacobians& jac) const {
  addGravity(matter, s, Vec3(0, 0, -model.gravity), body);
  const double kStop = options.stop_stiffness, dStop = options.stop_dissipation;
  const JointCommand& command = getHeldCommand(s);
  for (int n = 0; n < kNumJoints; ++n) {
    const double q = getJointAngle(s, n);
    const double u = getJointRate(s, n);
    const JointTorque t = calcJointTorque(model.joints[n], command.target[n], command.target_rate[n], q, u, kStop, dStop);
    applyJointTorque(s, n, t.tau, mobility);
    // sign^2 = 1: the crawler-angle derivatives are the coordinate's. ImplicitContact
    // leaves the servo's P gain explicit (its damping and the stop stay implicit).
    const double k = t.stiffness - (options.integrator == Integrator::ImplicitContact ? t.servo_stiffness : 0.0);
    jac.addMobility(jointBody(n).getFirstUIndex(s) + jointCoordinate(n), t.damping, std::max(0.0, k));
  }
  const ContactSpec& spec = model.contact;
  const Stretch& stretch = getStretch(s);
  std::vector<double> row;
  std::array<SphereContact, 2> hands;  // the hands' contacts, for the palms below
  for (int i = 0; i < kNumContactSites; ++i) {
    const SphereSite& site = sites[i];
    SphereContact c = evalSphereContact(matter, s, site, spec, stretch[i]);
    if (i < 2) hands[i] = c;  // LeftHand, RightHand come first
    if (!c.touching) continue;
    const MobilizedBody& mb = matter.getMobilizedBody(site.body);
    const Vec3 stationOnBody = mb.getBodyTransform(s).shiftBaseStationToFrame(c.point);
    mb.applyForceToBodyPoint(s, stationOnBody, c.force, body);
    const bool friction = spec.tangential_stiffness > 0 && c.sticking;
    if (!c.pressing && !friction) continue;
    // The contact point's velocity is J u: the normal spring-damper acts along its z row,
    // the sticking friction spring (stretch grows by h v_t) and damper along x and y.
    auto along = [&](int axis, double damping, double stiffness) {
      Vec3 d(0);
      d[axis] = 1;
      jac.calcPointJacobianRow(site.body, c.point, d, row);
      jac.addAlong(row, damping, stiffness);
    };
    if (c.pressing) along(2, spec.dissipation, spec.stiffness);
    if (friction) {
      along(0, spec.tangential_dissipation, spec.tangential_stiffness);
      along(1, spec.tangential_dissipation, spec.tangential_stiffness);
    }
  }
  if (!spec.hasPalm()) return;
  const PalmTurn& turn = getPalmTurn(s);
  for (int h = 0; h < 2; ++h) {
    const SphereSite& site = sites[h];
    const SphereContact& c = hands[h];
    const PalmTorque p = evalPalmTorque(matter, s, site, spec, c, turn[h]);
    if (!c.touching) continue;
    const MobilizedBody& mb = matter.getMobilizedBody(site.body);
    mb.applyBodyTorque(s, p.torque, body);
    if (!p.sticking) continue;
    // The hand's turn about x and y is J_w u: the angular spring and damper along its rows.
    for (int axis = 0; axis < 2; ++axis) {
      Vec3 d(0);
      d[axis] = 1;
      jac.calcAngularJacobianRow(site.body, d, row);
      jac.addAlong(row, p.damping, p.stiffness);
    }
  }
}

const JointCommand& CrawlerSystem::Impl::getCommand(const State& s) const {
  return Value<JointCommand>::downcast(forces.getDiscreteVariable(s, command_var)).get();
}

void CrawlerSystem::Impl::setCommand(State& s, const JointCommand& c) const {
  Value<JointCommand>::updDowncast(forces.updDiscreteVariable(s, command_var)).upd() = c;
}

void CrawlerSystem::Impl::setFirstCommand(State& s, const JointCommand& c) const {
  Value<JointCommand>::updDowncast(forces.updDiscreteVariable(s, first_command_var)).upd() = c;
}

const JointCommand& CrawlerSystem::Impl::getHeldCommand(const State& s) const {
  const DiscreteVariableIndex v = s.getTime() == 0 ? first_command_var : command_var;
  return Value<JointCommand>::downcast(forces.getDiscreteVariable(s, v)).get();
}

const CrawlerSystem::Impl::Stretch& CrawlerSystem::Impl::getStretch(const State& s) const {
  return Value<Stretch>::downcast(forces.getDiscreteVariable(s, stretch_var)).get();
}

void CrawlerSystem::Impl::setStretch(State& s, const Stretch& st) const {
  Value<Stretch>::updDowncast(forces.updDiscreteVariable(s, stretch_var)).upd() = st;
}

const CrawlerSystem::Impl::PalmTurn& CrawlerSystem::Impl::getPalmTurn(const State& s) const {
  return Value<PalmTurn>::downcast(forces.getDiscreteVariable(s, palm_turn_var)).get();
}

void CrawlerSystem::Impl::setPalmTurn(State& s, const PalmTurn& t) const {
  Value<PalmTurn>::updDowncast(forces.updDiscreteVariable(s, palm_turn_var)).upd() = t;
}

// The stretch after a step: it grows by h times the slip velocity at the step's end,
// capped at the Coulomb force; written into the state the next step starts from.
void CrawlerSystem::Impl::updateFrictionState(double h) {
  const ContactSpec& spec = model.contact;
  if (spec.tangential_stiffness <= 0) return;
  const State& s = getState();
  system.realize(s, Stage::Velocity);
  Stretch stretch = getStretch(s);
  std::array<SphereContact, 2> hands;  // the hands' contacts at the step's end, for the palms below
  for (int i = 0; i < kNumContactSites; ++i) {
    SphereContact c = evalSphereContact(matter, s, sites[i], spec, stretch[i]);
    if (i < 2) hands[i] = c;
    if (!c.touching) {
      stretch[i] = Vec3(0);
      continue;
    }
    stretch[i] += h * c.slip_velocity;
    // Sliding: the spring cannot hold more than the Coulomb force; its anchor follows.
    const double cap = sites[i].friction * c.normal_force / spec.tangential_stiffness;
    const double len = stretch[i].norm();
    if (len > cap) stretch[i] *= cap / len;
  }
  if (!spec.hasPalm()) {
    setStretch(updState(), stretch);
    return;
  }
  // The palms' turn, the same way: it grows by h times the hand's turn rate, capped where
  // its spring reaches the palm's torque limit; zero off the ground.
  PalmTurn turn = getPalmTurn(s);
  for (int hi = 0; hi < 2; ++hi) {
    const SphereContact& c = hands[hi];
    const PalmTorque p = evalPalmTorque(matter, s, sites[hi], spec, c, turn[hi]);
    if (!c.touching) {
      turn[hi] = Vec3(0);
      continue;
    }
    turn[hi] += h * p.turn_rate;
    const double cap = 0.5 * spec.palm_length * c.normal_force / p.stiffness, len = turn[hi].norm();
    if (len > cap) turn[hi] *= cap / len;
  }
  State& next = updState();
  setStretch(next, stretch);
  setPalmTurn(next, turn);
}

const MobilizedBody& CrawlerSystem::Impl::jointBody(int n) const { return matter.getMobilizedBody(slots[n].body); }

int CrawlerSystem::Impl::jointCoordinate(int n) const { return slots[n].coordinate; }

double CrawlerSystem::Impl::getJointAngle(const State& s, int n) const {
  const JointSlot& j = slots[n];
  return j.sign * (matter.getMobilizedBody(j.body).getOneQ(s, MobilizerQIndex(j.coordinate)) - j.offset);
}

double CrawlerSystem::Impl::getJointRate(const State& s, int n) const {
  const JointSlot& j = slots[n];
  return j.sign * matter.getMobilizedBody(j.body).getOneU(s, MobilizerUIndex(j.coordinate));
}

void CrawlerSystem::Impl::setJointAngle(State& s, int n, double angle) const {
  const JointSlot& j = slots[n];
  matter.getMobilizedBody(j.body).setOneQ(s, MobilizerQIndex(j.coordinate), j.offset + j.sign * angle);
}

void CrawlerSystem::Impl::applyJointTorque(const State& s, int n, double tau, Vector& mobility) const {
  const JointSlot& j = slots[n];
  matter.getMobilizedBody(j.body).applyOneMobilityForce(s, MobilizerUIndex(j.coordinate), j.sign * tau, mobility);
}

Transform CrawlerSystem::Impl::getTorsoTransform(const State& s) const {
  if (torso_is_body_frame) return torso.getBodyTransform(s);
  return torso.getBodyTransform(s) * X_BT;
}

void CrawlerSystem::Impl::setTorsoTransform(State& s, const Transform& X_GT) const {
  if (torso_is_body_frame) torso.setQToFitTransform(s, X_GT);
  else torso.setQToFitTransform(s, X_GT * ~X_BT);
}

CrawlerSystem::CrawlerSystem(const RobotModel& model, const PhysicsOptions& options)
    : impl_(std::make_unique<Impl>(model, options)) {}
CrawlerSystem::~CrawlerSystem() = default;

void CrawlerSystem::initialize() { initialize(impl_->initial_command); }

void CrawlerSystem::initialize(const JointCommand& first_command) {
  Impl& I = *impl_;
  State s = I.system.getDefaultState();
  for (int n = 0; n < kNumJoints; ++n) I.setJointAngle(s, n, I.model.joints[n].posture);
  // Pitch (nose up about -y) that puts the lowest hand and the lowest knee at one height.
  auto lowest = [&](double pitch, ContactSite a) {
    I.setTorsoTransform(s, Transform(Rotation(-pitch, YAxis), Vec3(0)));
    I.system.realize(s, Stage::Position);
    const auto& site = I.sites[index(a)];
    return I.matter.getMobilizedBody(site.body).findStationLocationInGround(s, site.station)[2] - site.radius;
  };
  auto mismatch = [&](double pitch) {
    return lowest(pitch, ContactSite::LeftHand) - lowest(pitch, ContactSite::LeftKnee);
  };
  double lo = -0.8, hi = 0.8;
  if (mismatch(lo) * mismatch(hi) > 0)
    throw std::runtime_error(I.model.source_file + ": the crawl posture cannot put hands and knees on the ground together");
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    (mismatch(lo) * mismatch(mid) <= 0 ? hi : lo) = mid;
  }
  const double pitch = 0.5 * (lo + hi);
  I.setTorsoTransform(s, Transform(Rotation(-pitch, YAxis), Vec3(0)));
  I.system.realize(s, Stage::Position);
  double minZ = INFINITY;
  for (const auto& site : I.sites)
    minZ = std::min(minZ, I.matter.getMobilizedBody(site.body).findStationLocationInGround(s, site.station)[2] - site.radius);
  I.setTorsoTransform(s, Transform(Rotation(-pitch, YAxis), Vec3(0, 0, I.options.start_clearance - minZ)));
  s.setTime(0);
  // Before the integrator realizes its first state: Simbody's integrator takes the first
  // step's accelerations now, with this command (see setCommand()).
  I.setCommand(s, first_command);
  I.setFirstCommand(s, first_command);
  I.setStretch(s, zeroStretch());  // the default state's, said again
  I.setPalmTurn(s, zeroPalmTurn());
  I.steps = 0;
  if (I.options.integrator == Integrator::SemiExplicitEuler) {
    I.integrator = std::make_unique<SemiExplicitEulerIntegrator>(I.system, I.options.step);
    I.integrator->setAllowInterpolation(false);
    I.integrator->initialize(s);
    I.state = I.integrator->getState();
    return;
  }
  I.implicit = std::make_unique<LinearlyImplicitEuler>(
      I.system,
      [&I](const State& st, Vector& mobility, Vector_<SpatialVec>& body, ForceJacobians& jac) {
        I.calcForces(st, mobility, body, jac);
      },
      I.options.step, I.options.integrator != Integrator::ImplicitDamping);
  I.state = s;
  I.system.realize(I.state, Stage::Velocity);
}

void CrawlerSystem::setCommand(const JointCommand& command) {
  Impl& I = *impl_;
  State& s = I.updState();
  I.setCommand(s, command);
  // Simbody's integrator computed the first step's accelerations in initialize(), from
  // first_command, and takes them as they are: a command set before the first step acts
  // from the second step on (every trajectory so far was made this way). The implicit
  // integrator evaluates the first step's forces at its start: with this command.
  if (I.implicit && I.steps == 0) I.setFirstCommand(s, command);
}

void CrawlerSystem::step() {
  Impl& I = *impl_;
  ++I.steps;
  const double tEnd = static_cast<double>(I.steps) * I.options.step;
  if (I.implicit) {
    I.implicit->step(I.state, tEnd);
    I.updateFrictionState(I.options.step);
    return;
  }
  // The first stepTo() after initialize() returns StartOfContinuousInterval without
  // advancing; step until the time is really reached.
  while (I.integrator->stepTo(tEnd) == SimTK::Integrator::StartOfContinuousInterval) {
  }
  I.updateFrictionState(I.options.step);
}

double CrawlerSystem::getTime() const { return impl_->getState().getTime(); }
long CrawlerSystem::getStepCount() const { return impl_->steps; }

PhysicsSnapshot CrawlerSystem::saveState() const {
  auto d = std::make_shared<PhysicsSnapshot::Data>();
  d->state = impl_->getState();
  return PhysicsSnapshot(std::move(d));
}

void CrawlerSystem::restoreState(const PhysicsSnapshot& snapshot) {
  if (snapshot.empty()) throw std::invalid_argument("CrawlerSystem::restoreState: empty snapshot");
  Impl& I = *impl_;
  const State& saved = snapshot.getData().state;
  // The step count is the time over the step (time = steps x step, set so at every step).
  I.steps = std::lround(saved.getTime() / I.options.step);
  if (I.implicit) {  // forces are evaluated at the start of each step: nothing cached
    I.state = saved;
    I.system.realize(I.state, Stage::Velocity);
    return;
  }
  if (!I.integrator) throw std::logic_error("CrawlerSystem::restoreState before initialize()");
  // Simbody's integrator takes each step's start (q, u, the discrete variables and from
  // them the accelerations) from its advanced state, so the restored State becomes that as
  // it is. Integrator::initialize() would first project it (normalise the torso's
  // quaternion: up to 7e-5 in q after 0.8 s of a swinging crawl) and the run would not go
  // on bit for bit as it was.
  I.integrator->updAdvancedState() = saved;
}

void CrawlerSystem::readSensors(RobotSensors& out) const {
  const Impl& I = *impl_;
  const State& s = I.getState();
  I.system.realize(s, Stage::Velocity);
  out.time = s.getTime();
  const Transform X = I.getTorsoTransform(s);
  for (int r = 0; r < 3; ++r) {
    out.torso_position[r] = X.p()[r];
    for (int c = 0; c < 3; ++c) out.torso_rotation(r, c) = X.R()[r][c];
  }
  const Vec3 v = I.torso.getBodyOriginVelocity(s);
  out.torso_velocity = {v[0], v[1], v[2]};
  for (int n = 0; n < kNumJoints; ++n) {
    out.q[n] = I.getJointAngle(s, n);
    out.qdot[n] = I.getJointRate(s, n);
  }
  const Impl::Stretch& stretch = I.getStretch(s);
  for (int i = 0; i < kNumContactSites; ++i) {
    SphereContact c = evalSphereContact(I.matter, s, I.sites[i], I.model.contact, stretch[i]);
    auto& r = out.contact[i];
    r.touching = c.touching;
    r.depth = c.depth;
    r.normal_force = c.normal_force;
    r.point = {c.point[0], c.point[1], 0};
    r.slip_velocity = {c.slip_velocity[0], c.slip_velocity[1], 0};
    if (c.touching) r.stretch = {stretch[i][0], stretch[i][1], 0};
  }
  for (int h = 0; h < 2; ++h) {
    const auto& site = I.sites[h];  // LeftHand, RightHand come first
    const Vec3 p = I.matter.getMobilizedBody(site.body).findStationLocationInGround(s, site.station);
    out.hand_position[h] = {p[0], p[1], p[2]};
  }
  const Vec3 com = I.matter.calcSystemMassCenterLocationInGround(s);
  const Vec3 comV = I.matter.calcSystemMassCenterVelocityInGround(s);
  out.com_position = {com[0], com[1], com[2]};
  out.com_velocity = {comV[0], comV[1], comV[2]};
}

const JointCommand& CrawlerSystem::getInitialCommand() const { return impl_->initial_command; }

double CrawlerSystem::calcEnergy() const {
  const State& s = impl_->getState();
  impl_->system.realize(s, Stage::Dynamics);
  return impl_->system.calcEnergy(s);
}

double CrawlerSystem::calcKineticEnergy() const {
  const State& s = impl_->getState();
  impl_->system.realize(s, Stage::Velocity);
  return impl_->system.calcKineticEnergy(s);
}

int CrawlerSystem::getNumMobilities() const { return impl_->getState().getNU(); }
const RobotModel& CrawlerSystem::getModel() const { return impl_->model; }
const PhysicsOptions& CrawlerSystem::getOptions() const { return impl_->options; }

}  // namespace crawlsim
