#include "physics/UrdfMultibody.h"

#include <stdexcept>

namespace crawlsim {

using namespace SimTK;

namespace {

Vec3 toVec3(const Eigen::Vector3d& v) { return Vec3(v.x(), v.y(), v.z()); }

}  // namespace

Transform toSimbodyTransform(const Placement& p) {
  Mat33 R;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) R(i, j) = p.rotation(i, j);
  return Transform(Rotation(R), toVec3(p.position));
}

namespace {

// Simbody keeps a body's inertia per unit mass, so a massless body's rotational inertia
// would vanish. iCubLegacyV1 gives torso_1 and torso_2 mass 0 with an inertia (0.0028 and
// 0.0044 kg m^2 trace): such a body gets this mass, 1e-9 of the robot's in all.
constexpr double kMasslessBodyMass = 1e-9;  // kg

// Simbody wants the inertia about the body origin; the model keeps it about the COM.
Body::Rigid rigidBody(const UrdfBody& b) {
  const Inertia aboutCom(Vec3(b.inertia(0, 0), b.inertia(1, 1), b.inertia(2, 2)),
                         Vec3(b.inertia(0, 1), b.inertia(0, 2), b.inertia(1, 2)));
  const Vec3 com = toVec3(b.com);
  const double mass = b.mass == 0 && b.inertia.norm() > 0 ? kMasslessBodyMass : b.mass;
  return Body::Rigid(MassProperties(mass, com, aboutCom.shiftFromMassCenter(com, mass)));
}

}  // namespace

std::vector<MobilizedBodyIndex> addUrdfBodies(SimbodyMatterSubsystem& matter, const UrdfModel& model,
                                              const std::map<int, double>& welded) {
  if (model.bodies.empty()) throw std::invalid_argument("UrdfMultibody: a model without bodies");
  std::vector<MobilizedBodyIndex> bodyIndex(model.bodies.size());
  bodyIndex[0] =
      MobilizedBody::Free(matter.Ground(), Transform(), rigidBody(model.bodies[0]), Transform()).getMobilizedBodyIndex();
  for (size_t n = 0; n < model.joints.size(); ++n) {
    const UrdfJoint& j = model.joints[n];
    MobilizedBody& parent = matter.updMobilizedBody(bodyIndex.at(j.parent_body));
    const Body::Rigid body = rigidBody(model.bodies.at(j.child_body));
    // Pin turns about its frames' z, Slider moves along their x: align that with the URDF
    // axis on both sides so that q is the URDF joint position.
    const bool prismatic = j.type == UrdfJointType::Prismatic;
    const CoordinateAxis along = prismatic ? CoordinateAxis(XAxis) : CoordinateAxis(ZAxis);
    const Rotation R_JM(UnitVec3(toVec3(j.axis)), along);
    const Transform X_PF = toSimbodyTransform(j.origin) * Transform(R_JM);
    const Transform X_BM(R_JM);
    MobilizedBodyIndex index;
    if (const auto w = welded.find(static_cast<int>(n)); w != welded.end()) {
      // The joint's motion at the held position, between the same frames as the Pin's.
      Transform X_FM;  // set in place: GCC 12's -Warray-bounds misreads a Rotation temporary here (ASan build)
      if (prismatic) X_FM.updP() = Vec3(w->second, 0, 0);
      else X_FM.updR().setRotationFromAngleAboutZ(w->second);
      index = MobilizedBody::Weld(parent, X_PF * X_FM, body, X_BM).getMobilizedBodyIndex();
    } else {
      index = prismatic ? MobilizedBody::Slider(parent, X_PF, body, X_BM).getMobilizedBodyIndex()
                        : MobilizedBody::Pin(parent, X_PF, body, X_BM).getMobilizedBodyIndex();
    }
    bodyIndex.at(j.child_body) = index;
  }
  return bodyIndex;
}

UrdfMultibody::UrdfMultibody(const UrdfModel& model)
    : model_(model), matter_(system_), forces_(system_) {
  // A URDF states no gravity; a crawler built from one takes its overlay's (RobotModel::
  // gravity). This multibody alone (model-info, the URDF tests) uses the same 9.81 m/s^2.
  constexpr double kStandaloneGravity = 9.81;
  Force::UniformGravity(forces_, matter_, Vec3(0, 0, -kStandaloneGravity));
  bodyIndex_ = addUrdfBodies(matter_, model_, {});
  system_.realizeTopology();
}

const MobilizedBody& UrdfMultibody::getBody(int body) const {
  return matter_.getMobilizedBody(bodyIndex_.at(body));
}

const MobilizedBody& UrdfMultibody::getJointMobilizer(int joint) const {
  return getBody(model_.joints.at(joint).child_body);
}

void UrdfMultibody::setJointPosition(State& state, int joint, double q) const {
  getJointMobilizer(joint).setOneQ(state, 0, q);
}

double UrdfMultibody::getJointPosition(const State& state, int joint) const {
  return getJointMobilizer(joint).getOneQ(state, 0);
}

void UrdfMultibody::setRootTransform(State& state, const Transform& X_GR) const {
  getBody(0).setQToFitTransform(state, X_GR);
}

Transform UrdfMultibody::calcFrameTransformInGround(const State& state, int frame) const {
  const UrdfFrame& f = model_.frames.at(frame);
  return getBody(f.body).getBodyTransform(state) * toSimbodyTransform(f.placement);
}

}  // namespace crawlsim
